//! Stage 4a, what the observations say (a log of version 2): the release states observed and
//! the flights from them rule out the models they contradict and measure the others' parameters;
//! encoder traces do the same for the tracking models. Never every candidate goes.

use ballistic_fwd::{Effects, Stage};
use throw_planner::ThrowLog;

use crate::diagnosis::NoiseParameters;
use crate::diagnosis::observations::{
    ChainGap, ObservationFit, ReleaseCheck, Releases, Traces, chain_gap,
};
use crate::diagnosis::scoring::{Context, Model, Scored};
use crate::error::Error;

/// Applies the observations of `log` to `scored` (fitted under `noise`): contradicted models
/// go, observed stages are refitted with what the observations say; returns what the
/// observations show of the chain.
pub(super) fn observe(
    ctx: &Context<'_>,
    log: &ThrowLog,
    scored: &mut Vec<Scored>,
    noise: &NoiseParameters,
) -> Result<ChainGap, Error> {
    let (model, config) = (ctx.model, ctx.config);
    let traces = Traces::from_log(model, log)?;
    let throws = (&ctx.train.prepared[..], &ctx.train.entries[..]);
    let releases = Releases::from_log(model, log, throws, &config.noise)?;
    let chain = chain_gap(model, traces.as_ref(), releases.as_ref())?;
    // The observed release states measure the stages up to the release: each single model of
    // the kinematics or the release is fitted again with what they say of its parameters.
    if let Some(r) = &releases {
        let stages = [Stage::Kinematics, Stage::Release];
        refit_observed(ctx, scored, &stages, noise, |e, f, b, s| {
            r.fit(model, e, f, b, s, ReleaseCheck::State)
        })?;
    }
    // After the release: each model's flight and camera, flown from the observed releases, must
    // land the balls where they were measured about as well as the best model's do.
    let after: Vec<f64> = match &releases {
        Some(r) => scored
            .iter()
            .map(|s| Ok(r.chi2(model, &s.fitted_effects()?, ReleaseCheck::Flight)))
            .collect::<Result<_, Error>>()?,
        None => vec![0.0; scored.len()],
    };
    let observed = releases.as_ref().map_or(0, Releases::len);
    let after_ok = within_observation_noise(&after, ReleaseCheck::Flight.dof() * observed);
    // Up to the release: each model's release state at the observed instant must match the
    // observed one about as well as the best model's does. Tracking models are left to the
    // encoder traces: fitted to landings alone, a servo's three parameters miss the observed
    // states though the servo is right.
    let tracking = |s: &Scored| s.model.parts.iter().any(|c| c.stage == Stage::Tracking);
    let up_to: Vec<f64> = match &releases {
        Some(r) => scored
            .iter()
            .map(|s| {
                if tracking(s) {
                    return Ok(f64::INFINITY);
                }
                Ok(r.chi2(model, &s.fitted_effects()?, ReleaseCheck::State))
            })
            .collect::<Result<_, Error>>()?,
        None => vec![0.0; scored.len()],
    };
    let up_to_ok = within_observation_noise(&up_to, ReleaseCheck::State.dof() * observed);
    let agreed: Vec<bool> = scored
        .iter()
        .zip(after_ok.iter().zip(&up_to_ok))
        .map(|(s, (&a, &b))| {
            a && (b || tracking(s))
                && s.model
                    .parts
                    .iter()
                    .all(|c| chain.supports(c.name, c.stage) != Some(false))
        })
        .collect();
    if agreed.iter().any(|&a| a) {
        let mut keep = agreed.iter();
        scored.retain(|_| keep.next().copied().unwrap_or(true));
    }
    // The flights from the observed releases also measure a flight or camera model: each is
    // fitted again with what they say of its parameters added to the landings' likelihood.
    if let Some(r) = &releases {
        let stages = [Stage::Flight, Stage::Measuring];
        refit_observed(ctx, scored, &stages, noise, |e, f, b, s| {
            r.fit(model, e, f, b, s, ReleaseCheck::Flight)
        })?;
    }
    if let Some(traces) = &traces {
        check_traces(ctx, traces, scored, noise)?;
    }
    Ok(chain)
}

/// Encoder traces also tell tracking models apart. Each tracking model is fitted to the
/// traces (from its start and from its fit to the landings): one that cannot explain them
/// within twice the best one's RMS (and 1e-4, an encoder's noise) is contradicted by them;
/// one that explains them no better than a model with fewer parameters (a servo's
/// overdamped limit is a lag) adds nothing the traces can see. The others are fitted again
/// with what the traces say of their parameters added to the landings' likelihood: the
/// traces measure a tracking model far better than landings do.
fn check_traces(
    ctx: &Context<'_>,
    traces: &Traces,
    scored: &mut Vec<Scored>,
    noise: &NoiseParameters,
) -> Result<(), Error> {
    let model = ctx.model;
    let mut family: Vec<(usize, ObservationFit, usize)> = Vec::new();
    for (k, s) in scored.iter().enumerate() {
        let c = &s.model.parts[0];
        if s.model.parts.len() != 1 || c.stage != Stage::Tracking {
            continue;
        }
        let mut starts = s.model.starts.clone();
        starts.push(s.free_values());
        let (effects, free, bounds) = (&s.model.effects, &s.model.free, &s.model.bounds);
        let f = traces.fit(model, effects, free, bounds, &starts)?;
        family.push((k, f, free.len()));
    }
    let best = family.iter().map(|f| f.1.rms).fold(f64::INFINITY, f64::min);
    let ranks: Vec<(f64, usize)> = family.iter().map(|f| (f.1.rms, f.2)).collect();
    let (mut dropped, mut kept, mut refits) = (Vec::new(), Vec::new(), Vec::new());
    for (k, fit, p) in family {
        let contradicted = fit.rms > 2.0 * best + 1e-4;
        let superfluous = ranks.iter().any(|g| g.1 < p && g.0 <= 1.1 * fit.rms + 1e-6);
        if contradicted || superfluous {
            dropped.push(k);
            continue;
        }
        kept.push(scored[k].model.parts[0].name);
        if let Some(m) = Model::with_prior(model, &scored[k].model, fit)? {
            refits.push((k, m));
        }
    }
    // An effect goes with its last form (one joint's own lag beside the common one is
    // superfluous where the common lag explains the traces): the pairs with it too.
    let gone: Vec<&str> = dropped
        .iter()
        .map(|&k| scored[k].model.parts[0].name)
        .filter(|n| !kept.contains(n))
        .collect();
    rescore(ctx, scored, refits, noise)?;
    let mut k = 0;
    scored.retain(|s| {
        let keep = !dropped.contains(&k) && !s.model.parts.iter().any(|c| gone.contains(&c.name));
        k += 1;
        keep
    });
    Ok(())
}

/// How far (in the standard deviations of a χ² of its degrees of freedom) a model's χ² of the
/// landings flown from the observed releases may exceed the best model's before the
/// observations contradict it.
const AFTER_RELEASE_SIGMAS: f64 = 3.0;

/// Which models' observation χ² (`dof` degrees of freedom each) is within
/// [`AFTER_RELEASE_SIGMAS`] of its own standard deviation `√(2 dof)` of the best model's, the
/// noise scaled up by what the best model leaves when that is more than `dof` (an observation
/// noisier than configured must not contradict every model but the best).
fn within_observation_noise(chi2: &[f64], dof: usize) -> Vec<bool> {
    let best = chi2.iter().copied().fold(f64::INFINITY, f64::min);
    let scale = (best / dof.max(1) as f64).max(1.0);
    let tolerance = AFTER_RELEASE_SIGMAS * (2.0 * dof as f64).sqrt();
    chi2.iter()
        .map(|&c| (c - best) / scale <= tolerance)
        .collect()
}

/// Fits each single model of one of `stages` again with what an observation says of its
/// parameters (`observe(effects, free, bounds, starts)`, from the model's starts and its fit
/// to the landings) as its prior, in place.
fn refit_observed(
    ctx: &Context<'_>,
    scored: &mut [Scored],
    stages: &[Stage],
    noise: &NoiseParameters,
    observe: impl Fn(&Effects, &[usize], &[(f64, f64)], &[Vec<f64>]) -> Result<ObservationFit, Error>,
) -> Result<(), Error> {
    let mut refits = Vec::new();
    for (k, s) in scored.iter().enumerate() {
        let fitted = !s.model.free.is_empty();
        if s.model.parts.len() != 1 || !stages.contains(&s.model.parts[0].stage) || !fitted {
            continue;
        }
        let mut starts = s.model.starts.clone();
        starts.push(s.free_values());
        let f = observe(&s.model.effects, &s.model.free, &s.model.bounds, &starts)?;
        if let Some(m) = Model::with_prior(ctx.model, &s.model, f)? {
            refits.push((k, m));
        }
    }
    rescore(ctx, scored, refits, noise)
}

/// Scores each `(index, model)` of `refits` under `noise` and puts it in `scored` at its index.
fn rescore(
    ctx: &Context<'_>,
    scored: &mut [Scored],
    refits: Vec<(usize, Model)>,
    noise: &NoiseParameters,
) -> Result<(), Error> {
    let (at, models): (Vec<usize>, Vec<Model>) = refits.into_iter().unzip();
    for (k, s) in at.into_iter().zip(ctx.score_all(models, noise)?) {
        scored[k] = s;
    }
    Ok(())
}
