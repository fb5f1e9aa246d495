//! The diagnosis's vocabulary: a log's throws prepared, a candidate model ready to fit, a fitted
//! and scored candidate, and what candidates are scored against. The stages that use them are
//! in [`super::pipeline`].

use std::sync::Mutex;

use ballistic_fwd::{Effects, ForwardModel, PreparedThrow, Stage};

use super::candidates::Candidate;
use super::fit::{Fit, Prior, Problem, fit, profile_chi2};
use super::noise::{Mat2, apply, moments, whitener};
use super::observations::ObservationFit;
use super::workspace::Features;
use super::{DiagnosisConfig, NoiseParameters};
use crate::error::Error;
use crate::progress::Progress;

/// Jitter assumed for the first fits when none is configured \[s\] (the paper's, §7.1).
pub(super) const DEFAULT_JITTER: f64 = 0.014;

/// The throws of a log, prepared.
pub(super) struct Throws {
    pub(super) prepared: Vec<PreparedThrow>,
    pub(super) measured: Vec<[f64; 2]>,
    pub(super) targets: Vec<[f64; 2]>,
    /// The user's model's plain predictions (no jitter).
    pub(super) predicted: Vec<[f64; 2]>,
    pub(super) features: Vec<Features>,
    /// Each throw's record number (1-based) in the log the user gave (identical records and a
    /// long log's thinning leave some out): what an error names.
    pub(super) entries: Vec<usize>,
}

/// Each throw's expected landing, jitter covariance and jitter bias (expected minus
/// jitter-free landing) under `effects`; a throw that cannot be predicted gets a NaN landing, a
/// huge covariance and no bias.
pub(super) fn jitter_moments(
    model: &ForwardModel,
    throws: &Throws,
    effects: &Effects,
    sigma_t: f64,
) -> (Vec<[f64; 2]>, Vec<Mat2>, Vec<[f64; 2]>) {
    let mut data = model.make_data();
    let mut out = (Vec::new(), Vec::new(), Vec::new());
    for p in &throws.prepared {
        let m = moments(model, &mut data, p, effects, sigma_t);
        let plain = model.predict_prepared(&mut data, p, effects);
        match (m, plain) {
            (Ok(m), Ok(q)) => {
                out.0.push(m.mean);
                out.1.push(m.jitter);
                out.2
                    .push([m.mean[0] - q.landing[0], m.mean[1] - q.landing[1]]);
            }
            _ => {
                out.0.push([f64::NAN; 2]);
                out.1.push([[1.0, 0.0], [0.0, 1.0]]);
                out.2.push([0.0; 2]);
            }
        }
    }
    out
}

/// A candidate model ready to fit: the effect set (the user's effects plus the candidates') and
/// the free parameters' indices in it, with their bounds and starting points.
pub(super) struct Model {
    pub(super) parts: Vec<Candidate>,
    pub(super) effects: Effects,
    pub(super) free: Vec<usize>,
    pub(super) bounds: Vec<(f64, f64)>,
    pub(super) starts: Vec<Vec<f64>>,
    /// What the encoder traces say of the free parameters (a tracking model in a log with
    /// traces).
    pub(super) prior: Option<Prior>,
}

impl Model {
    pub(super) fn new(base: &ForwardModel, parts: Vec<Candidate>) -> Result<Model, Error> {
        let mut list = base.effects().effects().to_vec();
        list.extend(parts.iter().map(|c| c.effect.clone()));
        let effects = Effects::new(base.model(), list)?;
        let mut free = Vec::new();
        let mut bounds = Vec::new();
        for c in &parts {
            for (name, b) in c.free.iter().zip(&c.bounds) {
                if let Some(i) = effects.parameters().iter().position(|p| &p.name == name) {
                    let p = &effects.parameters()[i];
                    let (lo, hi) = b.unwrap_or((p.lower, p.upper));
                    free.push(i);
                    bounds.push((lo.max(p.lower), hi.min(p.upper)));
                }
            }
        }
        // Starting points: every combination of the parts' starts.
        let mut starts = vec![Vec::new()];
        for c in &parts {
            starts = starts
                .iter()
                .flat_map(|s| {
                    c.starts.iter().map(move |t| {
                        let mut v = s.clone();
                        v.extend_from_slice(t);
                        v
                    })
                })
                .collect();
        }
        Ok(Model {
            parts,
            effects,
            free,
            bounds,
            starts,
            prior: None,
        })
    }

    /// `like` (its parts, unfitted) with `fit` — what an observation says of its free
    /// parameters — as its prior, starting from the observation's values; `None` when the fit
    /// has no values or not finite ones (a degenerate observation says nothing).
    pub(super) fn with_prior(
        base: &ForwardModel,
        like: &Model,
        fit: ObservationFit,
    ) -> Result<Option<Model>, Error> {
        let finite = fit
            .values
            .iter()
            .chain(fit.information.iter())
            .all(|v| v.is_finite());
        if fit.values.len() != like.free.len() || !finite {
            return Ok(None);
        }
        let mut m = Model::new(base, like.parts.clone())?;
        m.starts = vec![fit.values.clone()];
        m.prior = Some(Prior {
            mean: fit.values,
            information: fit.information,
        });
        Ok(Some(m))
    }

    pub(super) fn name(&self) -> String {
        self.parts
            .iter()
            .map(|c| c.name)
            .collect::<Vec<_>>()
            .join("+")
    }

    /// Whether one of the parts gives the explanation `c` gives: `c` itself, or for a tracking
    /// model the other one (a joint follows one response, and a lag is a servo's overdamped
    /// limit: when both fit, they are one explanation at two resolutions).
    pub(super) fn covers(&self, c: &Candidate) -> bool {
        self.parts
            .iter()
            .any(|p| p.name == c.name || (p.stage == Stage::Tracking && c.stage == Stage::Tracking))
    }
}

/// A fitted candidate with its held-out residuals.
pub(super) struct Scored {
    pub(super) model: Model,
    pub(super) fit: Fit,
    /// Held-out residuals `m − E[pred]` \[m\] (leave-one-out, or on the test log).
    pub(super) held_out: Vec<[f64; 2]>,
    /// Held-out `Σ|r|²` of the profiled residuals.
    pub(super) held_out_chi2: f64,
    pub(super) score: f64,
    /// Each training throw's expected landing under the jitter at the fitted effects \[m\].
    pub(super) expected: Vec<[f64; 2]>,
    /// Each training throw's jitter covariance under the fitted effects.
    pub(super) jitter: Vec<Mat2>,
}

impl Scored {
    pub(super) fn free_values(&self) -> Vec<f64> {
        self.fit.free.iter().map(|&i| self.fit.values[i]).collect()
    }

    pub(super) fn fitted_effects(&self) -> Result<Effects, Error> {
        let mut fx = self.model.effects.clone();
        fx.set_values(&self.fit.values)?;
        Ok(fx)
    }

    /// The free parameters fitted at an end of the range searched that is not "no effect" (a
    /// lag of 0, no drag): the log asks for more than this form allows. `effects`: its fitted
    /// effects.
    pub(super) fn at_bound(&self, effects: &Effects) -> Vec<String> {
        let mut out = Vec::new();
        for (k, &i) in self.fit.free.iter().enumerate() {
            let (p, v) = (&effects.parameters()[i], self.fit.values[i]);
            if let Some(&(lo, hi)) = self.model.bounds.get(k) {
                let edge = 1e-6 * (hi - lo);
                let at = |b: f64| (v - b).abs() <= edge && p.neutral != Some(b);
                if at(lo) || at(hi) {
                    out.push(p.name.clone());
                }
            }
        }
        out
    }

    /// The score the candidates are ranked by: a pair's with Occam's `pair_margin` on top.
    pub(super) fn ranked(&self, config: &DiagnosisConfig) -> f64 {
        let occam = if self.model.parts.len() > 1 {
            config.pair_margin
        } else {
            0.0
        };
        self.score + occam
    }

    /// A servo alone at its highest damping: nearly a first-order lag, standing in for one
    /// that the lag's form cannot follow (joints lagging unequally).
    pub(super) fn servo_damped(&self) -> Result<bool, Error> {
        if self.model.parts.len() != 1 || self.model.parts[0].name != "servo" {
            return Ok(false);
        }
        let effects = self.fitted_effects()?;
        let zeta = effects
            .parameters()
            .iter()
            .position(|p| p.name == "servo.zeta");
        Ok(self.at_bound(&effects).iter().any(|n| n == "servo.zeta")
            && zeta.is_some_and(|i| self.fit.values[i] > 1.0))
    }
}

/// What the candidates are scored against.
pub(super) struct Context<'a> {
    pub(super) model: &'a ForwardModel,
    pub(super) train: &'a Throws,
    pub(super) test: Option<&'a Throws>,
    pub(super) config: &'a DiagnosisConfig,
    /// The candidate fits done and to do, drawn on stderr once the diagnosis has run a second.
    pub(super) progress: &'a Mutex<Progress>,
}

impl Context<'_> {
    pub(super) fn problem<'p>(
        &'p self,
        throws: &'p Throws,
        noise: &NoiseParameters,
    ) -> Problem<'p> {
        Problem {
            model: self.model,
            throws: &throws.prepared,
            measured: &throws.measured,
            sigma_t: noise.release_jitter,
            sigma_m: noise.isotropic,
        }
    }

    /// Fits `m` (each throw with its own opening error, profiled) and scores it on held-out
    /// throws.
    pub(super) fn score(&self, mut m: Model, noise: &NoiseParameters) -> Result<Scored, Error> {
        let (model, train) = (self.model, self.train);
        let problem = self.problem(train, noise);
        let fit = fit(
            &problem,
            &mut m.effects,
            &m.free,
            &m.bounds,
            &m.starts,
            m.prior.as_ref(),
        );
        let (expected, jitter, _) = jitter_moments(model, train, &m.effects, noise.release_jitter);
        let (held_out, held_out_chi2) = match self.test {
            Some(t) => {
                let (c, _) = profile_chi2(&self.problem(t, noise), &m.effects);
                let (mean, _, _) = jitter_moments(model, t, &m.effects, noise.release_jitter);
                (errors(&t.measured, &mean, None), c)
            }
            None => (
                errors(&train.measured, &expected, Some(&fit.loo_shift)),
                fit.loo_chi2,
            ),
        };
        let selection: f64 = m.parts.iter().map(|c| c.selection).sum();
        let score = held_out_chi2
            + self.config.penalty(train.prepared.len()) * m.free.len() as f64
            + selection;
        Ok(Scored {
            model: m,
            fit,
            held_out,
            held_out_chi2,
            score,
            expected,
            jitter,
        })
    }

    /// [`Context::score`] of each model, in order; in parallel with the `rayon` feature (the
    /// same results: every fit is independent and deterministic).
    pub(super) fn score_all(
        &self,
        models: Vec<Model>,
        noise: &NoiseParameters,
    ) -> Result<Vec<Scored>, Error> {
        self.lock_progress().add(models.len());
        let score = |m: Model| {
            let s = self.score(m, noise);
            self.lock_progress().step();
            s
        };
        #[cfg(feature = "rayon")]
        {
            use rayon::prelude::*;
            models.into_par_iter().map(score).collect()
        }
        #[cfg(not(feature = "rayon"))]
        {
            models.into_iter().map(score).collect()
        }
    }

    /// The progress counter (a fit that panicked elsewhere leaves it usable: it only counts).
    fn lock_progress(&self) -> std::sync::MutexGuard<'_, Progress> {
        self.progress
            .lock()
            .unwrap_or_else(std::sync::PoisonError::into_inner)
    }
}

/// `m − (p + shift)` per throw (a failed prediction gives a large error).
pub(super) fn errors(
    measured: &[[f64; 2]],
    predicted: &[[f64; 2]],
    shift: Option<&[[f64; 2]]>,
) -> Vec<[f64; 2]> {
    measured
        .iter()
        .zip(predicted)
        .enumerate()
        .map(|(i, (m, p))| {
            if !p[0].is_finite() {
                return [1e3; 2];
            }
            let d = shift.map_or([0.0; 2], |s| s[i]);
            [m[0] - p[0] - d[0], m[1] - p[1] - d[1]]
        })
        .collect()
}

pub(super) fn whiteners(jitter: &[Mat2], isotropic: f64) -> Vec<Mat2> {
    jitter.iter().map(|j| whitener(j, isotropic)).collect()
}

pub(super) fn rms(e: &[[f64; 2]]) -> f64 {
    (e.iter().map(|r| r[0] * r[0] + r[1] * r[1]).sum::<f64>() / e.len().max(1) as f64).sqrt()
}

pub(super) fn chi2(e: &[[f64; 2]], w: &[Mat2]) -> f64 {
    e.iter()
        .zip(w)
        .map(|(e, w)| {
            let f = apply(w, *e);
            f[0] * f[0] + f[1] * f[1]
        })
        .sum()
}
