//! Stage 6's correction on top: a residual correction (or the paper's network) trained on what
//! the chosen effect leaves, and its held-out error.

use ballistic_fwd::Prediction;
use rand::SeedableRng;
use throw_planner::{Correction, LogEntry, ResidualCorrection, ResidualForm, ThrowLog};

use crate::diagnosis::DiagnosisCorrection;
use crate::diagnosis::scoring::{Context, DEFAULT_JITTER, Scored, jitter_moments, rms};
use crate::error::Error;

/// Held-out RMS with the chosen effect and a residual correction trained on its residuals, and
/// the correction's form; `with_effect` is the chosen model's own held-out RMS (the figure when
/// the correction chooses none).
pub(super) fn correction_rms(
    ctx: &Context<'_>,
    chosen: Option<&Scored>,
    log: &ThrowLog,
    with_effect: f64,
) -> Result<(f64, String), Error> {
    match ctx.config.correction_method {
        DiagnosisCorrection::Residual => residual_correction_rms(ctx, chosen, with_effect),
        DiagnosisCorrection::Network => {
            network_correction_rms(ctx, chosen, log).map(|r| (r, "network".to_string()))
        }
    }
}

/// [`correction_rms`] with `throw_planner::ResidualCorrection`: fitted on the training throws'
/// features with each landing the chosen model's expected one (under the hand's jitter, as the
/// held-out figures are), and applied the same way to the test throws; without a test log, its
/// exact leave-one-out RMS. When it chooses no correction the figure is `with_effect`, the
/// model's own (whose leave-one-out refits the effect too).
fn residual_correction_rms(
    ctx: &Context<'_>,
    chosen: Option<&Scored>,
    with_effect: f64,
) -> Result<(f64, String), Error> {
    let (model, train, config) = (ctx.model, ctx.train, ctx.config);
    let effects = match chosen {
        Some(c) => c.fitted_effects()?,
        None => model.effects().clone(),
    };
    let expected = chosen.map_or(&train.predicted, |c| &c.expected);
    let mut data = model.make_data();
    let (mut predicted, mut measured) = (Vec::new(), Vec::new());
    for ((throw, g), m) in train.prepared.iter().zip(expected).zip(&train.measured) {
        if let (Ok(p), true) = (
            model.predict_prepared(&mut data, throw, &effects),
            g[0].is_finite() && g[1].is_finite(),
        ) {
            predicted.push(Prediction { landing: *g, ..p });
            measured.push(*m);
        }
    }
    let c = ResidualCorrection::fit_predicted(&predicted, &measured, &config.residual)?;
    let form = c.form().name().to_string();
    if c.form() == ResidualForm::None {
        return Ok((with_effect, form));
    }
    let Some(t) = ctx.test else {
        let loo = c
            .report()
            .map_or(f64::NAN, |r| r.chosen().leave_one_out_rms);
        return Ok((loo, form));
    };
    let sigma = config.noise.release_jitter.unwrap_or(DEFAULT_JITTER);
    let (mean, _, _) = jitter_moments(model, t, &effects, sigma);
    let mut e = Vec::with_capacity(t.prepared.len());
    for ((throw, g), m) in t.prepared.iter().zip(&mean).zip(&t.measured) {
        let corrected = match model.predict_prepared(&mut data, throw, &effects) {
            Ok(p) if g[0].is_finite() && g[1].is_finite() => {
                c.apply(&Prediction { landing: *g, ..p })
            }
            _ => [f64::INFINITY; 2],
        };
        e.push([m[0] - corrected[0], m[1] - corrected[1]]);
    }
    Ok((rms(&e), form))
}

/// [`correction_rms`] with the paper's network (`throw_planner::Correction`).
fn network_correction_rms(
    ctx: &Context<'_>,
    chosen: Option<&Scored>,
    log: &ThrowLog,
) -> Result<f64, Error> {
    let (model, train, config) = (ctx.model, ctx.train, ctx.config);
    let effects = match chosen {
        Some(c) => c.fitted_effects()?,
        None => model.effects().clone(),
    };
    let predicted = chosen.map_or(&train.predicted, |c| &c.expected);
    // The log's throws with the chosen model's predictions (a failed prediction is left out).
    let entries: Vec<LogEntry> = log
        .entries()
        .iter()
        .zip(predicted)
        .filter(|(_, p)| p[0].is_finite() && p[1].is_finite())
        .map(|(e, p)| LogEntry {
            predicted_landing: *p,
            ..e.clone()
        })
        .collect();
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(config.seed);
    let mut cc = config.correction.clone();
    cc.leave_one_out = ctx.test.is_none();
    let c = Correction::train(&entries, &cc, &mut rng)?;
    let Some(t) = ctx.test else {
        return Ok(c
            .report()
            .and_then(|r| r.leave_one_out_rms)
            .unwrap_or(f64::NAN));
    };
    let sigma = config.noise.release_jitter.unwrap_or(DEFAULT_JITTER);
    let (mean, _, _) = jitter_moments(model, t, &effects, sigma);
    let mut e = Vec::with_capacity(t.prepared.len());
    for (g, m) in mean.iter().zip(&t.measured) {
        let corrected = if g[0].is_finite() {
            c.apply(*g).map_err(|_| Error::InvalidSetting {
                what: "residual correction",
                value: f64::NAN,
                reason: "its network could not be evaluated",
            })?
        } else {
            [f64::INFINITY; 2]
        };
        e.push([m[0] - corrected[0], m[1] - corrected[1]]);
    }
    Ok(rms(&e))
}
