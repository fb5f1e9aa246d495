//! Stage 6, measure how far the gap shrinks: the held-out error of the user's model, with the
//! chosen effect, and with a residual correction on top; and the noise floor they are compared
//! with (the test log's own when there is one: a throw's noise depends on its sensitivity to the
//! opening time).

use throw_planner::ThrowLog;

use crate::diagnosis::Verdict;
use crate::diagnosis::noise::floor;
use crate::diagnosis::scoring::{Context, Scored, jitter_moments, rms};
use crate::error::Error;

use super::correction::correction_rms;
use super::noise::Noise;

/// How far the gap shrinks.
pub(super) struct Shrink {
    pub(super) baseline_held_out_rms: f64,
    pub(super) with_effect_held_out_rms: f64,
    pub(super) with_correction_held_out_rms: f64,
    pub(super) correction_form: String,
    /// The training throws' noise floor with the chosen effect (the user's model's without).
    pub(super) floor_rms: f64,
    /// The held-out throws' noise floor.
    pub(super) held_out_floor: f64,
}

/// The candidate the verdict chooses: the best, unless the verdict is `none`.
pub(super) fn chosen(verdict: Verdict, scored: &[Scored]) -> Option<&Scored> {
    match verdict {
        Verdict::None => None,
        _ => scored.first(),
    }
}

/// Measures how far the gap shrinks with `chosen` (and a correction on top) against `baseline`.
pub(super) fn shrink(
    ctx: &Context<'_>,
    log: &ThrowLog,
    baseline: &Scored,
    chosen: Option<&Scored>,
    noise: &Noise,
) -> Result<Shrink, Error> {
    let model = ctx.model;
    let baseline_held_out_rms = rms(&baseline.held_out);
    let with_effect_held_out_rms = chosen.map_or(baseline_held_out_rms, |c| rms(&c.held_out));
    let (with_correction_held_out_rms, correction_form) =
        correction_rms(ctx, chosen, log, with_effect_held_out_rms)?;
    let floor_jitter = chosen.map_or(&noise.base_jitter, |c| &c.jitter);
    let floor_rms = floor(floor_jitter, noise.floor.isotropic);
    let held_out_floor = match ctx.test {
        Some(t) => {
            let effects = match chosen {
                Some(c) => c.fitted_effects()?,
                None => model.effects().clone(),
            };
            let (_, j, _) = jitter_moments(model, t, &effects, noise.floor.release_jitter);
            floor(&j, noise.floor.isotropic)
        }
        None => floor_rms,
    };
    Ok(Shrink {
        baseline_held_out_rms,
        with_effect_held_out_rms,
        with_correction_held_out_rms,
        correction_form,
        floor_rms,
        held_out_floor,
    })
}
