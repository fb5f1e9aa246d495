//! Stage 4b, how much of the gap each model explains: the held-out residuals' mean square of
//! the user's model and of each candidate above what the noise gives (the floor's jitter carried
//! through each held-out throw under the model's own effects, and the floor's isotropic part).
//! Sizes, not shapes: a scatter whose direction the noise model gets wrong is not a gap here.

use crate::diagnosis::GapShare;
use crate::diagnosis::noise::{Energy, energy};
use crate::diagnosis::scoring::{Context, Scored, jitter_moments};
use crate::error::Error;

use super::noise::Noise;

/// The held-out gap of the user's model and of every candidate, in rank order.
pub(super) struct Energies {
    pub(super) baseline: Energy,
    pub(super) candidates: Vec<Energy>,
}

impl Energies {
    /// The share of the gap candidate `k` explains.
    pub(super) fn share(&self, k: usize) -> Option<f64> {
        self.candidates.get(k)?.share_of(&self.baseline)
    }

    /// What the judged model (candidate `k`, or the user's with `None`) explains and leaves;
    /// `sigmas`: the user's model's and the judged model's excess over the noise in standard
    /// deviations (their χ² under the floor's noise, on the held-out throws).
    pub(super) fn gap_share(&self, judged: Option<usize>, sigmas: [f64; 2]) -> GapShare {
        let left = judged
            .and_then(|k| self.candidates.get(k))
            .unwrap_or(&self.baseline);
        GapShare {
            throws: self.baseline.throws,
            gap_rms: self.baseline.rms(),
            gap_size_sigmas: self.baseline.sigmas,
            gap_sigmas: sigmas[0],
            share: match judged {
                Some(_) => left.share_of(&self.baseline),
                None => (self.baseline.excess > 0.0).then_some(0.0),
            },
            excess_share: (sigmas[0] > 0.0)
                .then(|| (1.0 - sigmas[1].max(0.0) / sigmas[0]).clamp(0.0, 1.0)),
            remainder_rms: left.rms(),
            remainder_sigmas: sigmas[1],
        }
    }
}

/// Measures the held-out gap of `baseline` and of each of `scored`.
pub(super) fn energies(
    ctx: &Context<'_>,
    baseline: &Scored,
    scored: &[Scored],
    noise: &Noise,
) -> Result<Energies, Error> {
    let throws = ctx.test.unwrap_or(ctx.train);
    let one = |s: &Scored| -> Result<Energy, Error> {
        let effects = s.fitted_effects()?;
        let (_, jitter, _) =
            jitter_moments(ctx.model, throws, &effects, noise.floor.release_jitter);
        Ok(energy(&s.held_out, &jitter, noise.floor.isotropic))
    };
    Ok(Energies {
        baseline: one(baseline)?,
        candidates: scored.iter().map(one).collect::<Result<_, _>>()?,
    })
}
