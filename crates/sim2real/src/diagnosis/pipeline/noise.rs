//! Stage 2, estimate the noise: the noise floor from repeated throws (the scatter of one
//! configuration thrown again, no model needed) or else from the configured hand jitter and
//! measurement noise; and, once the best single effect is known (stage 3), the noise it leaves.

use crate::diagnosis::fit::profile_terms;
use crate::diagnosis::golden;
use crate::diagnosis::noise::{Mat2, estimate};
use crate::diagnosis::scoring::{Context, DEFAULT_JITTER, jitter_moments};
use crate::diagnosis::{NoiseParameters, NoiseSource};
use ballistic_fwd::Effects;

/// The noise the verdict works with.
pub(super) struct Noise {
    pub(super) source: NoiseSource,
    /// The noise floor's parameters.
    pub(super) floor: NoiseParameters,
    pub(super) floor_se: [f64; 2],
    /// The noise pass 2 was fitted with.
    pub(super) fitted: NoiseParameters,
    pub(super) best_model_isotropic: f64,
    /// The user's model's jitter covariances at the floor's jitter.
    pub(super) base_jitter: Vec<Mat2>,
}

/// The noise floor of the training log (its groups of repeated configurations `groups`): from six or more
/// repeat deviations when it has them, else the configured noise (the jitter estimated later,
/// from what the best model leaves, when none is configured).
pub(super) fn noise_floor(ctx: &Context<'_>, groups: &[Vec<usize>]) -> Noise {
    let (model, train, config) = (ctx.model, ctx.train, ctx.config);
    let measurement = config.noise.measurement_noise;
    let prior_jitter = config.noise.release_jitter.unwrap_or(DEFAULT_JITTER);
    let (_, base_jitter, _) = jitter_moments(model, train, model.effects(), prior_jitter);
    let deviations: usize = groups.iter().map(|g| g.len() - 1).sum();
    let (source, noise, floor_se) = if deviations >= 6 {
        let (mut e, mut j, mut f) = (Vec::new(), Vec::new(), Vec::new());
        for g in groups {
            let k = g.len() as f64;
            let mean = [
                g.iter().map(|&i| train.measured[i][0]).sum::<f64>() / k,
                g.iter().map(|&i| train.measured[i][1]).sum::<f64>() / k,
            ];
            for &i in g {
                e.push([
                    train.measured[i][0] - mean[0],
                    train.measured[i][1] - mean[1],
                ]);
                j.push(base_jitter[i]);
                f.push(1.0 - 1.0 / k);
            }
        }
        let (p, se) = estimate(&e, &j, prior_jitter, &f, false, 1e-3);
        (NoiseSource::Repeats, p, se)
    } else {
        let source = if config.noise.release_jitter.is_some() {
            NoiseSource::Configured
        } else {
            NoiseSource::BestModel
        };
        let p = NoiseParameters {
            release_jitter: prior_jitter,
            isotropic: measurement,
        };
        (source, p, [0.0; 2])
    };
    Noise {
        source,
        floor: noise,
        floor_se,
        fitted: noise,
        best_model_isotropic: noise.isotropic,
        base_jitter,
    }
}

/// Stage 2 again after stage 3's first pass: the noise the best single model (`effects`, with
/// `fitted` parameters) leaves becomes the noise the candidates are fitted with, never below
/// the measurement noise; with no jitter configured, its jitter is the floor's.
pub(super) fn after_best(ctx: &Context<'_>, noise: &mut Noise, effects: &Effects, fitted: usize) {
    let known = noise.source != NoiseSource::BestModel;
    let left = estimate_noise(
        ctx,
        effects,
        noise.fitted,
        known,
        noise.fitted.isotropic,
        fitted,
    );
    noise.best_model_isotropic = left.isotropic;
    if noise.source == NoiseSource::BestModel {
        noise.floor.release_jitter = left.release_jitter;
    }
    noise.fitted = left;
}

/// The isotropic noise (and, unless `jitter_known`, the jitter) that maximises the likelihood
/// of the log under `effects`, each throw's opening error profiled with the Laplace
/// approximation: `−log p = Σᵢ ½|rᵢ|² + 2 log σ_m + ½ log(1 + σ_t²|∂L/∂δ|²/σ_m²)` (the prior's
/// normalisation is in the last term), the isotropic part at least `floor`. `dof` corrects for the fitted parameters.
pub(super) fn estimate_noise(
    ctx: &Context<'_>,
    effects: &Effects,
    start: NoiseParameters,
    jitter_known: bool,
    floor: f64,
    fitted: usize,
) -> NoiseParameters {
    let n = ctx.train.prepared.len() as f64;
    let reml = 2.0 * n / (2.0 * n - fitted as f64).max(1.0);
    let mut delta = vec![0.0; ctx.train.prepared.len()];
    let mut nll = |p: NoiseParameters| -> f64 {
        let problem = ctx.problem(ctx.train, &p);
        profile_terms(&problem, effects, &mut delta)
            .iter()
            .map(|&(c, slope2)| {
                let (st, sm) = (p.release_jitter, p.isotropic);
                0.5 * c / reml + 2.0 * sm.ln() + 0.5 * (1.0 + st * st * slope2 / (sm * sm)).ln()
            })
            .sum()
    };
    let mut p = start;
    let rounds = if jitter_known { 1 } else { 3 };
    for _ in 0..rounds {
        let lm = golden(
            |x| {
                nll(NoiseParameters {
                    isotropic: x.exp(),
                    ..p
                })
            },
            floor.max(1e-4).ln(),
            1.0_f64.ln(),
            24,
        );
        p.isotropic = lm.exp().max(floor);
        if !jitter_known {
            p.release_jitter = golden(
                |t| {
                    nll(NoiseParameters {
                        release_jitter: t,
                        ..p
                    })
                },
                1e-4,
                0.1,
                24,
            );
        }
    }
    p
}
