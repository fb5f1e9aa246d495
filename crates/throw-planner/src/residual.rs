//! A residual correction on features of the throw, chosen by leave-one-out error so that it is
//! never worse than no correction on the log it was fitted on (beyond the paper, §8).
//!
//! The paper's `n(g)` sees only the predicted landing, so two throws that the model sends to the
//! same point are corrected alike although the robot lands them apart; and a 2-5-2 network on 17
//! noisy throws extrapolates badly (on the virtual robot it lowers the success rate wherever the
//! gap is small). This correction is linear in standardised features of the whole throw — the
//! predicted landing, the release speed, elevation and azimuth, the release point — fitted by
//! ridge regression with the intercept free, and *chosen*: no correction, a constant offset, or
//! the features at one of several penalties, whichever predicts left-out throws best (exact
//! leave-one-out residuals `eᵢ/(1 − hᵢᵢ)`), preferring the simpler one unless the richer one is
//! better by a margin. With few throws or no structure that is no correction, or an offset.

use std::path::Path;

use ballistic_fwd::{ForwardModel, Prediction};
use serde::{Deserialize, Serialize};

use crate::error::DataError;
use crate::files;
use crate::log::LogEntry;

/// Number of features of a throw ([`features`]).
pub const FEATURES: usize = 8;

/// Names of the features, in order.
pub const FEATURE_NAMES: [&str; FEATURES] = [
    "landing_x",
    "landing_y",
    "release_speed",
    "release_elevation",
    "release_azimuth",
    "release_x",
    "release_y",
    "release_z",
];

/// The largest magnitude a stored mean, weight or range may have (and the square root of the
/// widest scale).
const LIMIT: f64 = 1e6;

/// Version of the residual correction's JSON format.
pub const RESIDUAL_VERSION: u32 = 1;

/// The features of a predicted throw: the landing `g` \[m\], the release speed \[m/s\], its
/// elevation and azimuth \[rad\], and the release point \[m\].
pub fn features(p: &Prediction) -> [f64; FEATURES] {
    let v = p.release.velocity;
    let r = p.release.position;
    [
        p.landing[0],
        p.landing[1],
        (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt(),
        v[2].atan2(v[0].hypot(v[1])),
        v[1].atan2(v[0]),
        r[0],
        r[1],
        r[2],
    ]
}

/// The most ridge penalties a [`ResidualConfig`] may try.
pub const MAX_PENALTIES: usize = 32;

/// How the correction is chosen.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ResidualConfig {
    /// A richer candidate is chosen only when its leave-one-out RMS is below `1 − margin` times
    /// the simpler one's. Default: 0.05.
    pub margin: f64,
    /// Ridge penalties tried, per throw (the penalty is `λ·n` on standardised features); at
    /// most [`MAX_PENALTIES`].
    /// Default: 0.03, 0.1, 0.3, 1, 3, 10.
    pub penalties: Vec<f64>,
    /// How far beyond the fitted throws' range of each feature the correction's slopes still
    /// apply, as a fraction of that range (beyond, the correction is held constant:
    /// [`ResidualCorrection::feature_range`]), and how far beyond the range of their residuals
    /// the correction may go ([`ResidualCorrection::correction_range`]); `f64::INFINITY` is not
    /// allowed, a large value extrapolates freely. Default: 0.25 (on the virtual robot's `paper_like`, seeds 1-10,
    /// 0.1-0.25 did best; without a limit the planner found throws where the slopes cancelled
    /// a miss they did not predict, 1 m off in one run).
    pub extrapolation: f64,
}

impl Default for ResidualConfig {
    fn default() -> Self {
        ResidualConfig {
            margin: 0.05,
            penalties: vec![0.03, 0.1, 0.3, 1.0, 3.0, 10.0],
            extrapolation: 0.25,
        }
    }
}

/// Which form was chosen.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ResidualForm {
    /// No correction: the forward model as it is.
    None,
    /// A constant offset (the mean residual).
    Offset,
    /// Linear in the features, ridge penalty `λ·n`.
    Linear {
        /// `λ`.
        penalty: f64,
    },
}

impl ResidualForm {
    /// The form's name: `none`, `offset` or `linear`.
    pub fn name(self) -> &'static str {
        match self {
            ResidualForm::None => "none",
            ResidualForm::Offset => "offset",
            ResidualForm::Linear { .. } => "linear",
        }
    }
}

/// One candidate's figures \[m\].
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ResidualCandidate {
    /// The form.
    pub form: ResidualForm,
    /// RMS distance of the corrected predictions from the measured landings.
    pub train_rms: f64,
    /// The same with each throw left out of the fit (exact).
    pub leave_one_out_rms: f64,
}

/// What was tried and what was chosen.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ResidualReport {
    /// Throws fitted on.
    pub samples: usize,
    /// Every candidate, simplest first.
    pub candidates: Vec<ResidualCandidate>,
    /// The index of the chosen one in `candidates`.
    pub chosen: usize,
}

impl ResidualReport {
    /// The chosen candidate.
    pub fn chosen(&self) -> &ResidualCandidate {
        &self.candidates[self.chosen]
    }

    /// The candidate without correction.
    pub fn uncorrected(&self) -> &ResidualCandidate {
        &self.candidates[0]
    }
}

/// The residual correction: corrected landing = `g + W·[1, z(features)]`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ResidualCorrection {
    version: u32,
    form: ResidualForm,
    /// Feature means and scales of the standardisation `z = (f − mean)/scale`.
    mean: [f64; FEATURES],
    scale: [f64; FEATURES],
    /// Per landing coordinate: intercept, then one weight per standardised feature.
    weights: [[f64; FEATURES + 1]; 2],
    /// Where the correction's slopes apply, per feature `[lowest, highest]`: the range of the
    /// throws fitted on, widened by [`ResidualConfig::extrapolation`]. A throw's features are
    /// clamped into it, so that the correction does not extrapolate its slopes far beyond the
    /// data (a planner would otherwise find throws where a linear correction cancels any miss).
    /// Absent in files written before it was added: no clamping.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    range: Option<[[f64; 2]; FEATURES]>,
    /// The range of the correction itself, per landing coordinate `[lowest, highest]`: the
    /// fitted throws' residuals `m − g`, widened by [`ResidualConfig::extrapolation`]. Inside
    /// the features' box a combination of features never seen together can still drive a linear
    /// fit far; the correction is clamped into what the data showed. Absent in files written
    /// before it was added: no clamping.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    correction_range: Option<[[f64; 2]; 2]>,
    report: Option<ResidualReport>,
}

impl ResidualCorrection {
    /// No correction.
    pub fn none() -> ResidualCorrection {
        ResidualCorrection {
            version: RESIDUAL_VERSION,
            form: ResidualForm::None,
            mean: [0.0; FEATURES],
            scale: [1.0; FEATURES],
            weights: [[0.0; FEATURES + 1]; 2],
            range: None,
            correction_range: None,
            report: None,
        }
    }

    /// Fits and chooses the correction on logged throws, each re-predicted by `forward` (the
    /// model the correction will be used with, e.g. with fitted effects). Needs 3 throws.
    pub fn fit(
        entries: &[LogEntry],
        forward: &ForwardModel,
        config: &ResidualConfig,
    ) -> Result<ResidualCorrection, DataError> {
        let mut data = forward.make_data();
        let predicted: Vec<Prediction> = entries
            .iter()
            .map(|e| forward.predict_with(&mut data, &e.configuration))
            .collect::<Result<_, _>>()?;
        let measured: Vec<[f64; 2]> = entries.iter().map(|e| e.measured_landing).collect();
        ResidualCorrection::fit_predicted(&predicted, &measured, config)
    }

    /// [`fit`](Self::fit) on throws already predicted: `predicted[i]` is the model's prediction
    /// of the throw that landed at `measured[i]` (its `landing` may be any prediction of the
    /// landing the correction is to be added to, e.g. the expected landing under the hand's
    /// jitter). Needs 3 throws, as many predictions as landings, all finite.
    pub fn fit_predicted(
        predicted: &[Prediction],
        measured: &[[f64; 2]],
        config: &ResidualConfig,
    ) -> Result<ResidualCorrection, DataError> {
        if !(config.margin.is_finite() && (0.0..1.0).contains(&config.margin)) {
            return Err(DataError::InvalidConfig {
                what: "margin",
                reason: "must be in [0, 1)",
            });
        }
        if !(config.extrapolation.is_finite() && config.extrapolation >= 0.0) {
            return Err(DataError::InvalidConfig {
                what: "extrapolation",
                reason: "must be finite and ≥ 0",
            });
        }
        if config
            .penalties
            .iter()
            .any(|l| !(l.is_finite() && *l > 0.0))
        {
            return Err(DataError::InvalidConfig {
                what: "penalties",
                reason: "must be finite and > 0",
            });
        }
        if config.penalties.len() > MAX_PENALTIES {
            return Err(DataError::InvalidConfig {
                what: "penalties",
                reason: "at most 32 penalties (each is a ridge fit with its leave-one-out error)",
            });
        }
        if predicted.len() != measured.len() {
            return Err(DataError::InvalidConfig {
                what: "predicted",
                reason: "must hold one prediction per measured landing",
            });
        }
        let n = measured.len();
        if n < 3 {
            return Err(DataError::NotEnoughData { got: n, need: 3 });
        }
        let phi: Vec<[f64; FEATURES]> = predicted.iter().map(features).collect();
        let y: Vec<[f64; 2]> = measured
            .iter()
            .zip(predicted)
            .map(|(m, p)| [m[0] - p.landing[0], m[1] - p.landing[1]])
            .collect();
        let finite = phi.iter().flatten().chain(y.iter().flatten());
        if !finite.into_iter().all(|v| v.is_finite()) {
            return Err(DataError::InvalidConfig {
                what: "predicted",
                reason: "every feature and residual must be finite",
            });
        }
        let (mean, scale) = standardisation(&phi);
        let range = std::array::from_fn(|k| {
            let [lo, hi] = phi.iter().fold([f64::INFINITY, f64::NEG_INFINITY], |r, f| {
                [r[0].min(f[k]), r[1].max(f[k])]
            });
            let reach = config.extrapolation * (hi - lo);
            [lo - reach, hi + reach]
        });
        let z: Vec<[f64; FEATURES]> = phi
            .iter()
            .map(|f| std::array::from_fn(|k| (f[k] - mean[k]) / scale[k]))
            .collect();
        let mut candidates = Vec::new();
        let mut fits = Vec::new();
        // None.
        let rms = |e: &[[f64; 2]]| {
            (e.iter().map(|r| r[0] * r[0] + r[1] * r[1]).sum::<f64>() / e.len() as f64).sqrt()
        };
        candidates.push(ResidualCandidate {
            form: ResidualForm::None,
            train_rms: rms(&y),
            leave_one_out_rms: rms(&y),
        });
        fits.push([[0.0; FEATURES + 1]; 2]);
        // Offset: the mean, left out exactly.
        let ybar = [
            y.iter().map(|r| r[0]).sum::<f64>() / n as f64,
            y.iter().map(|r| r[1]).sum::<f64>() / n as f64,
        ];
        let train: Vec<[f64; 2]> = y.iter().map(|r| [r[0] - ybar[0], r[1] - ybar[1]]).collect();
        let k = n as f64 / (n as f64 - 1.0);
        let loo: Vec<[f64; 2]> = train.iter().map(|r| [r[0] * k, r[1] * k]).collect();
        candidates.push(ResidualCandidate {
            form: ResidualForm::Offset,
            train_rms: rms(&train),
            leave_one_out_rms: rms(&loo),
        });
        let mut w = [[0.0; FEATURES + 1]; 2];
        w[0][0] = ybar[0];
        w[1][0] = ybar[1];
        fits.push(w);
        // Linear, from the most penalised down.
        let mut penalties = config.penalties.clone();
        penalties.sort_by(|a, b| b.total_cmp(a));
        for &penalty in &penalties {
            if let Some((w, train, loo)) = ridge(&z, &y, penalty * n as f64) {
                candidates.push(ResidualCandidate {
                    form: ResidualForm::Linear { penalty },
                    train_rms: rms(&train),
                    leave_one_out_rms: rms(&loo),
                });
                fits.push(w);
            }
        }
        // Simplest first: move on only when clearly better than the current choice.
        let mut chosen = 0;
        for (i, c) in candidates.iter().enumerate().skip(1) {
            if c.leave_one_out_rms < (1.0 - config.margin) * candidates[chosen].leave_one_out_rms {
                chosen = i;
            }
        }
        let out = ResidualCorrection {
            version: RESIDUAL_VERSION,
            form: candidates[chosen].form,
            mean,
            scale,
            weights: fits[chosen],
            range: Some(range),
            correction_range: Some(std::array::from_fn(|k| {
                let [lo, hi] = y.iter().fold([f64::INFINITY, f64::NEG_INFINITY], |r, v| {
                    [r[0].min(v[k]), r[1].max(v[k])]
                });
                let reach = config.extrapolation * (hi - lo);
                [lo - reach, hi + reach]
            })),
            report: Some(ResidualReport {
                samples: n,
                candidates,
                chosen,
            }),
        };
        out.check()?;
        Ok(out)
    }

    /// The chosen form.
    pub fn form(&self) -> ResidualForm {
        self.form
    }

    /// Where the correction's slopes apply, per feature `[lowest, highest]` in the order of
    /// [`FEATURE_NAMES`]: the range of the throws fitted on, widened by
    /// [`ResidualConfig::extrapolation`]; [`Self::apply`] holds the correction constant beyond
    /// it. `None` for
    /// [`Self::none`] and for files written before ranges were kept.
    pub fn feature_range(&self) -> Option<&[[f64; 2]; FEATURES]> {
        self.range.as_ref()
    }

    /// The range the correction itself is clamped into, per landing coordinate
    /// `[lowest, highest]` \[m\]: the fitted throws' residuals widened by
    /// [`ResidualConfig::extrapolation`]. `None` for [`Self::none`] and for files written before
    /// it was kept.
    pub fn correction_range(&self) -> Option<&[[f64; 2]; 2]> {
        self.correction_range.as_ref()
    }

    /// What fitting measured (`None` for [`Self::none`]).
    pub fn report(&self) -> Option<&ResidualReport> {
        self.report.as_ref()
    }

    /// The correction of a predicted throw: its corrected landing \[m\]. The throw's features
    /// are first clamped into the range of the throws fitted on ([`Self::feature_range`]), and
    /// the correction into the range of their residuals ([`Self::correction_range`]).
    pub fn apply(&self, p: &Prediction) -> [f64; 2] {
        let mut f = features(p);
        if let Some(range) = &self.range {
            for (v, r) in f.iter_mut().zip(range) {
                *v = v.clamp(r[0], r[1]);
            }
        }
        let mut out = p.landing;
        for (k, (o, w)) in out.iter_mut().zip(&self.weights).enumerate() {
            let mut c = w[0]
                + (0..FEATURES)
                    .map(|j| w[j + 1] * (f[j] - self.mean[j]) / self.scale[j])
                    .sum::<f64>();
            if let Some(r) = &self.correction_range {
                c = c.clamp(r[k][0], r[k][1]);
            }
            *o += c;
        }
        out
    }

    /// The correction as JSON.
    pub fn to_json(&self) -> Result<String, DataError> {
        Ok(serde_json::to_string_pretty(self)?)
    }

    /// Reads a correction written by [`Self::to_json`] (checked: version, finite numbers within
    /// ±1e6, scales within [1e-12, 1e12], ordered ranges: `apply` is then finite for any throw).
    pub fn from_json(text: &str) -> Result<ResidualCorrection, DataError> {
        let c: ResidualCorrection = serde_json::from_str(text)?;
        c.check()?;
        Ok(c)
    }

    /// Writes the correction to a file, atomically.
    pub fn save(&self, path: impl AsRef<Path>) -> Result<(), DataError> {
        files::write_atomically(path.as_ref(), self.to_json()?.as_bytes())
    }

    /// Reads a correction file.
    pub fn load(path: impl AsRef<Path>) -> Result<ResidualCorrection, DataError> {
        ResidualCorrection::from_json(&files::read_to_string(path.as_ref())?)
    }

    fn check(&self) -> Result<(), DataError> {
        if self.version != RESIDUAL_VERSION {
            return Err(DataError::UnsupportedFileVersion {
                what: "residual correction",
                version: self.version,
                supported: RESIDUAL_VERSION,
            });
        }
        let finite = self.mean.iter().chain(self.weights.iter().flatten());
        let ranged = self.range.iter().flatten().flatten();
        let corrections = self.correction_range.iter().flatten().flatten();
        if !finite
            .chain(ranged)
            .chain(corrections)
            .all(|v| v.is_finite())
        {
            return Err(DataError::NonFinite {
                what: "residual correction".into(),
            });
        }
        // Bounds far beyond any throw's (metres, radians, metres per second) that keep `apply`
        // finite whatever a file says.
        let within = |v: &f64| v.abs() <= LIMIT;
        let ranged = self.range.iter().flatten().flatten();
        let corrections = self.correction_range.iter().flatten().flatten();
        if !(self.mean.iter().all(within)
            && self.weights.iter().flatten().all(within)
            && ranged.chain(corrections).all(within))
        {
            return Err(DataError::InvalidConfig {
                what: "residual correction",
                reason: "means, weights and ranges must be within ±1e6",
            });
        }
        let ranges = self.range.iter().flatten();
        if ranges
            .chain(self.correction_range.iter().flatten())
            .any(|r| r[0] > r[1])
        {
            return Err(DataError::InvalidConfig {
                what: "residual correction range",
                reason: "each feature's lowest value must not exceed its highest",
            });
        }
        if !self
            .scale
            .iter()
            .all(|s| (1.0 / LIMIT.powi(2)..=LIMIT.powi(2)).contains(s))
        {
            return Err(DataError::InvalidConfig {
                what: "residual correction scale",
                reason: "must be within [1e-12, 1e12]",
            });
        }
        Ok(())
    }
}

/// Means and scales of the features; a feature that does not vary gets scale 1 (and, being
/// constant, only moves the intercept).
fn standardisation(phi: &[[f64; FEATURES]]) -> ([f64; FEATURES], [f64; FEATURES]) {
    let n = phi.len() as f64;
    let mean: [f64; FEATURES] = std::array::from_fn(|k| phi.iter().map(|f| f[k]).sum::<f64>() / n);
    let scale = std::array::from_fn(|k| {
        let sd = (phi.iter().map(|f| (f[k] - mean[k]).powi(2)).sum::<f64>() / n).sqrt();
        if sd > 1e-9 * (1.0 + mean[k].abs()) {
            sd
        } else {
            1.0
        }
    });
    (mean, scale)
}

type Fit = ([[f64; FEATURES + 1]; 2], Vec<[f64; 2]>, Vec<[f64; 2]>);

/// Ridge regression of `y` on `[1, z]` with penalty `lambda` on the feature weights (not the
/// intercept): the weights, the training residuals and the exact leave-one-out residuals
/// `eᵢ/(1 − hᵢᵢ)`. `None` when the system is singular or a throw has leverage 1.
fn ridge(z: &[[f64; FEATURES]], y: &[[f64; 2]], lambda: f64) -> Option<Fit> {
    const D: usize = FEATURES + 1;
    let row = |f: &[f64; FEATURES]| -> [f64; D] {
        std::array::from_fn(|k| if k == 0 { 1.0 } else { f[k - 1] })
    };
    let mut a = [[0.0; D]; D];
    let mut b = [[0.0; D]; 2];
    for (f, t) in z.iter().zip(y) {
        let x = row(f);
        for i in 0..D {
            for j in 0..D {
                a[i][j] += x[i] * x[j];
            }
            b[0][i] += x[i] * t[0];
            b[1][i] += x[i] * t[1];
        }
    }
    for (i, r) in a.iter_mut().enumerate().skip(1) {
        r[i] += lambda;
    }
    let l = cholesky(&a)?;
    let w = [solve(&l, &b[0]), solve(&l, &b[1])];
    let mut train = Vec::with_capacity(z.len());
    let mut loo = Vec::with_capacity(z.len());
    for (f, t) in z.iter().zip(y) {
        let x = row(f);
        let fit = |w: &[f64; D]| x.iter().zip(w).map(|(a, b)| a * b).sum::<f64>();
        let r = [t[0] - fit(&w[0]), t[1] - fit(&w[1])];
        let h = x
            .iter()
            .zip(&solve(&l, &x))
            .map(|(a, b)| a * b)
            .sum::<f64>();
        if 1.0 - h < 1e-9 {
            return None;
        }
        train.push(r);
        loo.push([r[0] / (1.0 - h), r[1] / (1.0 - h)]);
    }
    Some((w, train, loo))
}

/// Lower Cholesky factor of a symmetric positive definite matrix.
fn cholesky<const D: usize>(a: &[[f64; D]; D]) -> Option<[[f64; D]; D]> {
    let mut l = [[0.0; D]; D];
    for i in 0..D {
        for j in 0..=i {
            let s = a[i][j] - (0..j).map(|k| l[i][k] * l[j][k]).sum::<f64>();
            if i == j {
                if s <= 1e-12 * a[i][i].abs().max(1e-300) {
                    return None;
                }
                l[i][i] = s.sqrt();
            } else {
                l[i][j] = s / l[j][j];
            }
        }
    }
    Some(l)
}

/// Solves `L Lᵀ x = b`.
fn solve<const D: usize>(l: &[[f64; D]; D], b: &[f64; D]) -> [f64; D] {
    let mut y = [0.0; D];
    for i in 0..D {
        y[i] = (b[i] - (0..i).map(|k| l[i][k] * y[k]).sum::<f64>()) / l[i][i];
    }
    let mut x = [0.0; D];
    for i in (0..D).rev() {
        x[i] = (y[i] - (i + 1..D).map(|k| l[k][i] * x[k]).sum::<f64>()) / l[i][i];
    }
    x
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    fn data(n: usize, seed: u64) -> (Vec<[f64; FEATURES]>, Vec<[f64; 2]>) {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let z: Vec<[f64; FEATURES]> = (0..n)
            .map(|_| std::array::from_fn(|_| rng.random_range(-1.0..1.0)))
            .collect();
        let y = z
            .iter()
            .map(|f| {
                [
                    0.3 * f[2] - 0.1 * f[5] + 0.02 + 0.01 * rng.random_range(-1.0..1.0),
                    -0.2 * f[0] + 0.01 * rng.random_range(-1.0..1.0),
                ]
            })
            .collect();
        (z, y)
    }

    #[test]
    fn exact_leave_one_out_equals_refitting_without_each_throw() {
        let (z, y) = data(17, 1);
        for lambda in [0.05, 1.0, 40.0] {
            let (_, _, loo) = ridge(&z, &y, lambda).unwrap();
            for i in 0..z.len() {
                let (zi, yi): (Vec<_>, Vec<_>) = z
                    .iter()
                    .zip(&y)
                    .enumerate()
                    .filter(|(j, _)| *j != i)
                    .map(|(_, (a, b))| (*a, *b))
                    .unzip();
                let (w, _, _) = ridge(&zi, &yi, lambda).unwrap();
                let x: Vec<f64> = std::iter::once(1.0).chain(z[i]).collect();
                for o in 0..2 {
                    let pred: f64 = x.iter().zip(&w[o]).map(|(a, b)| a * b).sum();
                    let e = y[i][o] - pred;
                    assert!(
                        (e - loo[i][o]).abs() < 1e-10,
                        "λ {lambda}, throw {i}: {e} vs {}",
                        loo[i][o]
                    );
                }
            }
        }
    }

    #[test]
    fn ridge_without_penalty_recovers_a_linear_map() {
        let (z, _) = data(30, 2);
        let y: Vec<[f64; 2]> = z.iter().map(|f| [0.5 + 2.0 * f[1], -f[7]]).collect();
        let (w, train, _) = ridge(&z, &y, 1e-9).unwrap();
        assert!((w[0][0] - 0.5).abs() < 1e-6 && (w[0][2] - 2.0).abs() < 1e-6);
        assert!((w[1][8] + 1.0).abs() < 1e-6);
        assert!(train.iter().all(|r| r[0].abs() < 1e-6 && r[1].abs() < 1e-6));
    }

    #[test]
    fn a_stored_correction_is_checked() {
        let c = ResidualCorrection::none();
        let back = ResidualCorrection::from_json(&c.to_json().unwrap()).unwrap();
        assert_eq!(back, c);
        let mut v: serde_json::Value = serde_json::from_str(&c.to_json().unwrap()).unwrap();
        v["scale"][3] = serde_json::json!(5e-324);
        assert!(ResidualCorrection::from_json(&v.to_string()).is_err());
        v["scale"][3] = serde_json::json!(1.0);
        v["version"] = serde_json::json!(9);
        assert!(matches!(
            ResidualCorrection::from_json(&v.to_string()),
            Err(DataError::UnsupportedFileVersion { version: 9, .. })
        ));
    }
}
