//! Refitting chosen effects on a grown log: what learning from every throw does between
//! diagnoses (the choice of effect stays, its parameters follow the data).

use ballistic_fwd::{Effect, Effects, ForwardModel};
use throw_planner::ThrowLog;

use super::candidates::form_of;
use super::fit::{FIT_ITERATIONS, Problem, refit};
use super::pipeline::{moving_joints, prepare};
use super::scoring::Model;
use super::{DiagnosisConfig, MIN_THROWS, NoiseParameters};
use crate::error::{Error, check_range};

/// Refits the parameters of `effects` — a diagnosis's
/// [`recommended_effects`](super::Diagnosis::recommended_effects), or effects set by hand — on
/// `log`, under the noise `noise`, starting from their current values; returns them refitted,
/// in the same order.
///
/// The fit is the diagnosis's own (each throw's opening error profiled, the same free
/// parameters and bounds as its candidate form — one joint's offset stays one joint's, the
/// ball's drag at its coefficient has nothing to refit — `config.ball` for drag), from one
/// start: so on the
/// log a diagnosis chose the effects on, and with the noise it fitted them under
/// ([`Diagnosis::fitted_noise`](super::Diagnosis::fitted_noise)), it returns them unchanged up
/// to the fit's convergence tolerance; on a grown log it moves them to the new optimum near the
/// old one. It does not choose between effects — that is [`diagnose`](super::diagnose)'s part.
///
/// Errors: `log` shorter than [`MIN_THROWS`], an effect outside the catalogue, non-finite or
/// non-positive noise, entries that do not fit `model`.
pub fn refit_effects(
    log: &ThrowLog,
    model: &ForwardModel,
    effects: &[Effect],
    noise: &NoiseParameters,
    config: &DiagnosisConfig,
) -> Result<Vec<Effect>, Error> {
    refit_warm(
        log,
        model,
        effects,
        noise,
        config,
        &mut Vec::new(),
        FIT_ITERATIONS,
    )
}

/// [`refit_effects`] with each throw's opening error warm-started from `opening_errors` (throws
/// beyond its length from 0) and left where the fit ends, and at most `iterations`
/// Levenberg-Marquardt steps: a refit after one more throw then costs a few profiles instead of
/// a cold start's.
pub(crate) fn refit_warm(
    log: &ThrowLog,
    model: &ForwardModel,
    effects: &[Effect],
    noise: &NoiseParameters,
    config: &DiagnosisConfig,
    opening_errors: &mut Vec<f64>,
    iterations: usize,
) -> Result<Vec<Effect>, Error> {
    config.validate()?;
    check_noise(noise)?;
    if effects.is_empty() {
        return Ok(Vec::new());
    }
    if log.len() < MIN_THROWS {
        return Err(Error::TooFewThrows {
            got: log.len(),
            need: MIN_THROWS,
        });
    }
    let train = prepare(model, log, "training log", None)?;
    let moving = moving_joints(model, log);
    let mut parts = Vec::with_capacity(effects.len());
    for e in effects {
        let mut c = form_of(e, &moving, &config.ball).ok_or(Error::UnknownEffect {
            name: e.name().to_string(),
        })?;
        let own = Effects::new(model.model(), vec![e.clone()])?;
        let default = c.starts.first().cloned().unwrap_or_default();
        let start = c
            .free
            .iter()
            .enumerate()
            .map(|(k, name)| own.value(name).or(default.get(k).copied()).unwrap_or(0.0))
            .collect();
        c.starts = vec![start];
        parts.push(c);
    }
    let mut m = Model::new(model, parts)?;
    let problem = Problem {
        model,
        throws: &train.prepared,
        measured: &train.measured,
        sigma_t: noise.release_jitter,
        sigma_m: noise.isotropic,
    };
    let start = m.starts.first().cloned().unwrap_or_default();
    refit(
        &problem,
        &mut m.effects,
        &m.free,
        &m.bounds,
        &start,
        opening_errors,
        iterations,
    );
    let base = model.effects().effects().len();
    Ok(m.effects.effects()[base..].to_vec())
}

/// Checks noise to fit under: a jitter in [0, 1] s, an isotropic part in (0, 10] m.
pub(crate) fn check_noise(noise: &NoiseParameters) -> Result<(), Error> {
    check_range(
        "noise.release_jitter",
        noise.release_jitter,
        (0.0, 1.0),
        "must be in [0, 1] s",
    )?;
    check_range(
        "noise.isotropic",
        noise.isotropic,
        (1e-9, 10.0),
        "must be in (0, 10] m",
    )
}
