//! The noise model of a log's throws: the hand's opening-time jitter `σ_t` carried through each
//! throw's own landing-versus-release-time curve, plus an isotropic part `σ_m` (measurement and
//! everything else). Over ±14 ms the landing is far from linear in the release time (the hand's
//! aperture axis turns fast near the speed peak), so the jitter's effect is not `σ_t·∂landing/∂t`
//! but its moments, by Gauss-Hermite quadrature: the jitter moves the *expected* landing by about
//! `½σ_t² ∂²landing/∂t²` and spreads it by a covariance `Jᵢ`; a throw's covariance is
//! `Σᵢ = Jᵢ + σ_m² I`.

use ballistic_fwd::{Effects, ForwardData, ForwardModel, PreparedThrow};
use serde::{Deserialize, Serialize};

use super::golden;

/// A 2×2 matrix, rows first.
pub(crate) type Mat2 = [[f64; 2]; 2];

/// The noise's parameters.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct NoiseParameters {
    /// The hand's opening-time jitter \[s\].
    pub release_jitter: f64,
    /// The isotropic part, per coordinate \[m\].
    pub isotropic: f64,
}

/// The 3-point Gauss-Hermite rule for a normal variable: nodes `0, ±√3 σ`, weights `2/3, 1/6,
/// 1/6`; exact for polynomials of degree 5, so for the mean of a landing curved to fourth order
/// and the covariance of one curved to second.
const NODES: [(f64, f64); 3] = [
    (0.0, 2.0 / 3.0),
    (-1.732_050_807_568_877_2, 1.0 / 6.0),
    (1.732_050_807_568_877_2, 1.0 / 6.0),
];

/// A throw's landing under jitter: its expected value and the jitter's covariance.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Moments {
    pub(crate) mean: [f64; 2],
    pub(crate) jitter: Mat2,
}

/// The landing's moments for a prepared throw under `effects` with the opening time jittered by
/// `σ_t`.
pub(crate) fn moments(
    model: &ForwardModel,
    data: &mut ForwardData,
    throw: &PreparedThrow,
    effects: &Effects,
    sigma_t: f64,
) -> Result<Moments, ballistic_fwd::Error> {
    if sigma_t == 0.0 {
        let l = model.predict_prepared(data, throw, effects)?.landing;
        return Ok(Moments {
            mean: l,
            jitter: [[0.0; 2]; 2],
        });
    }
    let mut l = [[0.0; 2]; 3];
    for (k, (x, _)) in NODES.iter().enumerate() {
        l[k] = model
            .predict_prepared_shifted(data, throw, effects, x * sigma_t)?
            .landing;
    }
    let mut mean = [0.0; 2];
    for (k, (_, w)) in NODES.iter().enumerate() {
        mean[0] += w * l[k][0];
        mean[1] += w * l[k][1];
    }
    let mut c = [[0.0; 2]; 2];
    for (k, (_, w)) in NODES.iter().enumerate() {
        let d = [l[k][0] - mean[0], l[k][1] - mean[1]];
        for i in 0..2 {
            for j in 0..2 {
                c[i][j] += w * d[i] * d[j];
            }
        }
    }
    Ok(Moments { mean, jitter: c })
}

/// `(J + m² I)^(−1/2)` for a symmetric positive semi-definite `J`: `ẽ = W e` has unit
/// covariance.
pub(crate) fn whitener(jitter: &Mat2, isotropic: f64) -> Mat2 {
    let m2 = isotropic * isotropic;
    let (a, b, d) = (
        jitter[0][0] + m2,
        0.5 * (jitter[0][1] + jitter[1][0]),
        jitter[1][1] + m2,
    );
    // Eigen-decomposition of [[a, b], [b, d]].
    let mean = 0.5 * (a + d);
    let r = (0.25 * (a - d) * (a - d) + b * b).sqrt();
    let (l1, l2) = (mean + r, (mean - r).max(m2.max(1e-300)));
    let theta = 0.5 * (2.0 * b).atan2(a - d);
    let (s, c) = theta.sin_cos();
    let (w1, w2) = (1.0 / l1.sqrt(), 1.0 / l2.sqrt());
    // W = w1 u uᵀ + w2 v vᵀ with u = (c, s), v = (−s, c).
    [
        [w1 * c * c + w2 * s * s, (w1 - w2) * c * s],
        [(w1 - w2) * c * s, w1 * s * s + w2 * c * c],
    ]
}

pub(crate) fn apply(w: &Mat2, e: [f64; 2]) -> [f64; 2] {
    [
        w[0][0] * e[0] + w[0][1] * e[1],
        w[1][0] * e[0] + w[1][1] * e[1],
    ]
}

/// The expected squared landing error of one throw, `tr(J + m² I)` \[m²\].
pub(crate) fn variance(jitter: &Mat2, isotropic: f64) -> f64 {
    jitter[0][0] + jitter[1][1] + 2.0 * isotropic * isotropic
}

/// The noise floor: the RMS landing error pure noise leaves over throws with jitter
/// covariances `jitter` \[m\].
pub(crate) fn floor(jitter: &[Mat2], isotropic: f64) -> f64 {
    (jitter.iter().map(|j| variance(j, isotropic)).sum::<f64>() / jitter.len().max(1) as f64).sqrt()
}

/// How far residuals' mean square lies above what their noise gives: `excess` =
/// `mean(|rᵢ|² − tr Σᵢ)` \[m²\] with `Σᵢ = Jᵢ + m² I`, and that in standard deviations of the
/// mean under the noise, `Σ(|rᵢ|² − tr Σᵢ) / √(Σ 2 tr Σᵢ²)`. It compares sizes only, not shapes:
/// a scatter whose direction the noise model gets wrong (a ball seated differently each throw,
/// beside the jitter's own direction) is not taken for a gap as a χ² would take it. Throws whose
/// residual is not finite are left out.
pub(crate) fn energy(residuals: &[[f64; 2]], jitter: &[Mat2], isotropic: f64) -> Energy {
    let m2 = isotropic * isotropic;
    let (mut sum, mut var, mut n) = (0.0, 0.0, 0usize);
    for (r, j) in residuals.iter().zip(jitter) {
        if !(r[0].is_finite() && r[1].is_finite()) {
            continue;
        }
        let (a, d, b) = (j[0][0] + m2, j[1][1] + m2, 0.5 * (j[0][1] + j[1][0]));
        sum += r[0] * r[0] + r[1] * r[1] - (a + d);
        var += 2.0 * (a * a + 2.0 * b * b + d * d);
        n += 1;
    }
    if n == 0 {
        return Energy {
            excess: 0.0,
            sigmas: 0.0,
            throws: 0,
        };
    }
    Energy {
        excess: sum / n as f64,
        sigmas: sum / var.sqrt().max(1e-300),
        throws: n,
    }
}

/// What [`energy`] measures.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Energy {
    /// The residuals' mean square above the noise's \[m²\] (negative when below it).
    pub(crate) excess: f64,
    /// That, in standard deviations of the mean square under the noise.
    pub(crate) sigmas: f64,
    /// The throws counted.
    pub(crate) throws: usize,
}

impl Energy {
    /// The RMS above the noise, `√max(excess, 0)` \[m\].
    pub(crate) fn rms(&self) -> f64 {
        self.excess.max(0.0).sqrt()
    }

    /// The share of `gap`'s excess this leaves unexplained taken away: `1 − max(excess, 0) /
    /// gap.excess` in `[0, 1]`; `None` when `gap` lies at or below its noise (no gap to share).
    pub(crate) fn share_of(&self, gap: &Energy) -> Option<f64> {
        (gap.excess > 0.0).then(|| (1.0 - self.excess.max(0.0) / gap.excess).clamp(0.0, 1.0))
    }
}

/// `−log likelihood` (up to a constant) of residuals `e` with covariances
/// `factor·(k² Jᵢ + m² I)`.
fn nll(k: f64, m: f64, e: &[[f64; 2]], jitter: &[Mat2], factors: &[f64]) -> f64 {
    let mut total = 0.0;
    for ((ei, ji), f) in e.iter().zip(jitter).zip(factors) {
        let a = f * (k * k * ji[0][0] + m * m);
        let b = f * k * k * 0.5 * (ji[0][1] + ji[1][0]);
        let d = f * (k * k * ji[1][1] + m * m);
        let det = (a * d - b * b).max(1e-300);
        let q = (d * ei[0] * ei[0] - 2.0 * b * ei[0] * ei[1] + a * ei[1] * ei[1]) / det;
        total += 0.5 * (det.ln() + q);
    }
    total
}

/// Maximum-likelihood noise for residuals `e` whose jitter covariances are `jitter` at the
/// jitter `at`: the isotropic part (at least `floor`) and, unless `jitter_known`, the jitter (its
/// covariances scaled by `(σ_t/at)²`). `factors` scale each residual's covariance (1, or
/// `1 − 1/n` for deviations from a group mean). Also returns the standard errors.
pub(crate) fn estimate(
    e: &[[f64; 2]],
    jitter: &[Mat2],
    at: f64,
    factors: &[f64],
    jitter_known: bool,
    floor: f64,
) -> (NoiseParameters, [f64; 2]) {
    let eval = |lm: f64, k: f64| nll(k, lm.exp().max(floor), e, jitter, factors);
    let (lm_lo, lm_hi) = (floor.max(1e-4).ln(), 2.0_f64.ln());
    let k_hi = if jitter_known {
        1.0
    } else {
        0.2 / at.max(1e-6)
    };
    let (nm, nk) = (60, if jitter_known { 1 } else { 41 });
    let mut best = (f64::INFINITY, lm_lo, 1.0);
    for i in 0..nm {
        let lm = lm_lo + (lm_hi - lm_lo) * i as f64 / (nm - 1) as f64;
        for j in 0..nk {
            let k = if nk == 1 {
                1.0
            } else {
                k_hi * j as f64 / (nk - 1) as f64
            };
            let v = eval(lm, k);
            if v < best.0 {
                best = (v, lm, k);
            }
        }
    }
    let (mut lm, mut k) = (best.1, best.2);
    let (mut dm, mut dk) = ((lm_hi - lm_lo) / (nm - 1) as f64, k_hi / 40.0);
    for _ in 0..4 {
        lm = golden(
            |x| eval(x, k),
            (lm - dm).max(lm_lo),
            (lm + dm).min(lm_hi),
            40,
        );
        if !jitter_known {
            k = golden(|x| eval(lm, x), (k - dk).max(0.0), (k + dk).min(k_hi), 40);
        }
        dm *= 0.5;
        dk *= 0.5;
    }
    let m = lm.exp().max(floor);
    let p = NoiseParameters {
        release_jitter: k * at,
        isotropic: m,
    };
    // Standard errors from the likelihood's curvature in (σ_t, σ_m).
    let f = |kk: f64, mm: f64| nll(kk.max(0.0), mm.max(1e-6), e, jitter, factors);
    let curvature = |h: f64, dir: [f64; 2]| {
        let g = |s: f64| f(k + s * h * dir[0], m + s * h * dir[1]);
        (g(1.0) - 2.0 * g(0.0) + g(-1.0)) / (h * h)
    };
    let se = |c: f64| {
        if c > 0.0 {
            1.0 / c.sqrt()
        } else {
            f64::INFINITY
        }
    };
    let se_t = if jitter_known {
        0.0
    } else {
        at * se(curvature(1e-3 + 1e-3 * k, [1.0, 0.0]))
    };
    let se_m = se(curvature(1e-3 * m, [0.0, 1.0]));
    (p, [se_t, se_m])
}

/// `−log likelihood` (up to a constant) of residuals `e` under the noise `p`, their jitter
/// covariances `jitter` computed at the jitter `at` (scaled by `(σ_t/at)²`).
pub(crate) fn neg_log_likelihood(
    p: NoiseParameters,
    at: f64,
    e: &[[f64; 2]],
    jitter: &[Mat2],
    factors: &[f64],
) -> f64 {
    nll(p.release_jitter / at, p.isotropic, e, jitter, factors)
}

/// A figure the log may leave undetermined: its value, or why there is none (in JSON a number,
/// or `{"not_determined": "flat_likelihood"}`). Never a non-finite number.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(untagged)]
pub enum Figure {
    /// The figure.
    Value(f64),
    /// The log does not determine it.
    NotDetermined {
        /// Why.
        not_determined: Undetermined,
    },
}

/// Why a [`Figure`] is not determined.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Undetermined {
    /// The likelihood is not curved about its best value in that direction, so its standard
    /// error is unbounded: the log's throws are identical or nearly so, or a few far outliers
    /// dominate it (a vision glitch, scrambled landings).
    FlatLikelihood,
}

impl Figure {
    /// `value` when finite, else not determined for `why`.
    pub fn of(value: f64, why: Undetermined) -> Figure {
        if value.is_finite() {
            Figure::Value(value)
        } else {
            Figure::NotDetermined {
                not_determined: why,
            }
        }
    }

    /// The value, when determined.
    pub fn value(&self) -> Option<f64> {
        match self {
            Figure::Value(v) => Some(*v),
            Figure::NotDetermined { .. } => None,
        }
    }
}

impl Undetermined {
    /// What it means, in words.
    pub fn reason(&self) -> &'static str {
        match self {
            Undetermined::FlatLikelihood => {
                "not determined: the log's throws are alike or a few far outliers dominate it"
            }
        }
    }
}

/// What residuals say of the hand's jitter beside a configured one.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct JitterCheck {
    /// The configured jitter \[s\].
    pub configured: f64,
    /// The opening-time jitter that fits them best (maximum likelihood, the isotropic part free
    /// too) \[s\].
    pub release_jitter: f64,
    /// Its standard error \[s\] (not determined when the likelihood is flat there).
    pub standard_error: Figure,
    /// `2 Δ log L` of that jitter over the configured one, each with its own best isotropic
    /// part.
    pub likelihood_ratio: f64,
}

/// A configured jitter is said not to fit the log when the best jitter's `2 Δ log L` over it
/// exceeds this (one parameter: about 3σ)...
pub const JITTER_REJECTED: f64 = 9.0;
/// ...and the best is more than this factor off it. The likelihood ratio alone rejects the
/// right jitter too often: a landing's scatter under the jitter is heavier-tailed than the
/// Gaussian it is judged with (under the right jitter the ratio averages about 3.5, not 1; 2 of
/// 20 logs of 40 throws exceed 9), while the best jitter stays within ±35 % of the truth there.
pub const JITTER_FACTOR: f64 = 1.5;

impl JitterCheck {
    /// Whether the configured jitter does not fit the log: rejected by the likelihood ratio and
    /// more than [`JITTER_FACTOR`] off the best.
    pub fn rejects_configured(&self) -> bool {
        let ratio = self.release_jitter / self.configured;
        self.likelihood_ratio > JITTER_REJECTED
            && !(1.0 / JITTER_FACTOR..=JITTER_FACTOR).contains(&ratio)
    }
}

/// The jitter a model's residuals fit best, against `configured`, the isotropic part at least
/// `floor` and `params` the model's fitted parameters; `at(σ_t)` gives the residuals from the
/// expected landings and their jitter covariances at the jitter `σ_t`. The covariances are
/// recomputed at each new estimate (a landing is not linear in the opening time over ±3σ_t, so
/// scaling those at the configured jitter would misjudge another).
pub(crate) fn check_jitter(
    configured: f64,
    floor: f64,
    params: usize,
    mut at: impl FnMut(f64) -> (Vec<[f64; 2]>, Vec<Mat2>),
) -> JitterCheck {
    let (mut e, mut j) = at(configured);
    // A model fitted to the residuals leaves them a little smaller than the noise: by
    // `1 − p/2n` in variance.
    let n = e.len().max(1) as f64;
    let factors = vec![(1.0 - params as f64 / (2.0 * n)).max(0.1); e.len()];
    let (known, _) = estimate(&e, &j, configured, &factors, true, floor);
    let nll_known = neg_log_likelihood(known, configured, &e, &j, &factors);
    let (mut sigma, mut se, mut nll_free) = (configured, 0.0, nll_known);
    for round in 0..4 {
        if round > 0 {
            (e, j) = at(sigma);
        }
        let (p, s) = estimate(&e, &j, sigma, &factors, false, floor);
        nll_free = neg_log_likelihood(p, sigma, &e, &j, &factors);
        let step = (p.release_jitter - sigma).abs();
        (sigma, se) = (p.release_jitter.max(MIN_JITTER), s[0]);
        if step < 0.01 * sigma {
            break;
        }
    }
    JitterCheck {
        configured,
        release_jitter: sigma,
        standard_error: Figure::of(se, Undetermined::FlatLikelihood),
        likelihood_ratio: (2.0 * (nll_known - nll_free)).max(0.0),
    }
}

/// The least jitter [`check_jitter`] recomputes the covariances at \[s\] (0.5 ms: below it the
/// jitter moves no landing measurably).
const MIN_JITTER: f64 = 5e-4;

/// A test throw's χ² counts at most this much in [`test_excess_sigmas`]: noise alone exceeds it
/// once in 3000 throws (`e⁻⁸`, two degrees of freedom), a landing's nonlinear response to the
/// opening time more often, and one such throw must not decide the verdict.
const TEST_CHI2_CLIP: f64 = 16.0;

/// How many standard deviations the test throws' χ² parts `each`, each clipped at
/// [`TEST_CHI2_CLIP`], lie above what noise alone gives a model with `params` parameters fitted
/// on `n` other throws: for `X ~ χ²₂ = 2E`, `E ~ Exp(1)` and `a = clip/2`, `E[min(X, 2a)] =
/// 2(1 − e⁻ᵃ)` and `Var = 4(2 − 2e⁻ᵃ(1 + a) − (1 − e⁻ᵃ)²)`; the fitted parameters' own error
/// adds about `params/n` per throw (a linear model's prediction variance on throws like those
/// it was fitted on).
pub(crate) fn test_excess_sigmas(each: &[f64], params: usize, n: usize) -> f64 {
    let m = each.len() as f64;
    let (mean, var) = clipped_chi2_moments();
    let sum: f64 = each.iter().map(|c| c.min(TEST_CHI2_CLIP)).sum();
    let expected = m * (mean + params as f64 / n.max(1) as f64);
    (sum - expected) / (m * var).sqrt()
}

/// Mean and variance of `min(X, TEST_CHI2_CLIP)` for `X ~ χ²₂` (see [`test_excess_sigmas`]).
fn clipped_chi2_moments() -> (f64, f64) {
    let a = 0.5 * TEST_CHI2_CLIP;
    let tail = (-a).exp();
    (
        2.0 * (1.0 - tail),
        4.0 * (2.0 - 2.0 * tail * (1.0 + a) - (1.0 - tail).powi(2)),
    )
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;
    use rand::SeedableRng;
    use rand_distr::{Distribution, StandardNormal};

    /// Residuals drawn from `N(0, J + m² I)` per throw, each throw's `J` elongated along its
    /// own direction.
    fn noisy(rng: &mut rand_chacha::ChaCha8Rng, n: usize, m: f64) -> (Vec<[f64; 2]>, Vec<Mat2>) {
        let (mut e, mut j) = (Vec::new(), Vec::new());
        for i in 0..n {
            let th = 0.37 * i as f64;
            let (s, c) = th.sin_cos();
            let l = 0.03 + 0.001 * (i % 7) as f64;
            let ji = [
                [l * l * c * c, l * l * c * s],
                [l * l * c * s, l * l * s * s],
            ];
            let (z1, z2, z3): (f64, f64, f64) = (
                StandardNormal.sample(rng),
                StandardNormal.sample(rng),
                StandardNormal.sample(rng),
            );
            e.push([l * z1 * c + m * z2, l * z1 * s + m * z3]);
            j.push(ji);
        }
        (e, j)
    }

    #[test]
    fn energy_of_pure_noise_is_a_standard_normal_and_a_gap_adds_its_mean_square() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(3);
        let m = 0.01;
        let z: Vec<f64> = (0..300)
            .map(|_| {
                let (e, j) = noisy(&mut rng, 60, m);
                energy(&e, &j, m).sigmas
            })
            .collect();
        let mean = z.iter().sum::<f64>() / z.len() as f64;
        let sd = (z.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / z.len() as f64).sqrt();
        assert!(mean.abs() < 0.15, "mean {mean}");
        assert!((0.85..1.15).contains(&sd), "sd {sd}");
        // A 4 cm offset on every throw: the excess is its square, the share a model that
        // removes it explains is 1, one that halves it explains 3/4.
        let (e, j) = noisy(&mut rng, 2000, m);
        let gap: Vec<[f64; 2]> = e.iter().map(|r| [r[0] + 0.04, r[1]]).collect();
        let half: Vec<[f64; 2]> = e.iter().map(|r| [r[0] + 0.02, r[1]]).collect();
        let (g, h, f) = (energy(&gap, &j, m), energy(&half, &j, m), energy(&e, &j, m));
        assert_relative_eq!(g.excess, 0.0016, max_relative = 0.1);
        assert_relative_eq!(g.rms(), 0.04, max_relative = 0.05);
        assert!(g.sigmas > 20.0, "{}", g.sigmas);
        assert_relative_eq!(h.share_of(&g).expect("a gap"), 0.75, epsilon = 0.05);
        assert!(f.share_of(&g).expect("a gap") > 0.95);
        assert_eq!(g.share_of(&f), None, "no gap above noise: nothing to share");
        // Non-finite residuals are left out.
        let mut bad = e.clone();
        bad[0] = [f64::NAN, 0.0];
        assert_eq!(energy(&bad, &j, m).throws, e.len() - 1);
    }

    #[test]
    fn the_whitener_is_the_inverse_square_root_of_the_covariance() {
        let j = [[4e-4, -1.5e-4], [-1.5e-4, 2e-4]];
        let m = 0.01;
        let w = whitener(&j, m);
        let sigma = |i: usize, k: usize| j[i][k] + if i == k { m * m } else { 0.0 };
        for i in 0..2 {
            for l in 0..2 {
                let mut v = 0.0;
                for a in 0..2 {
                    for b in 0..2 {
                        v += w[i][a] * sigma(a, b) * w[l][b];
                    }
                }
                assert_relative_eq!(v, if i == l { 1.0 } else { 0.0 }, epsilon = 1e-12);
            }
        }
        assert_relative_eq!(variance(&j, m), 6e-4 + 2e-4, epsilon = 1e-15);
    }

    #[test]
    fn maximum_likelihood_recovers_the_noise_of_simulated_residuals() {
        // 400 throws whose jitter spreads vary tenfold, σ_t = 14 ms, σ_m = 2 cm.
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(3);
        let (mut e, mut j) = (Vec::new(), Vec::new());
        for k in 0..400 {
            let a = 0.3 * (k % 10 + 1) as f64;
            let s = [a, 0.3 * a];
            let z: [f64; 3] = std::array::from_fn(|_| StandardNormal.sample(&mut rng));
            e.push([
                0.02 * z[0] + 0.014 * s[0] * z[2],
                0.02 * z[1] + 0.014 * s[1] * z[2],
            ]);
            // The jitter covariance at σ_t = 10 ms: the estimate scales it.
            j.push([
                [1e-4 * s[0] * s[0], 1e-4 * s[0] * s[1]],
                [1e-4 * s[0] * s[1], 1e-4 * s[1] * s[1]],
            ]);
        }
        let ones = vec![1.0; e.len()];
        let (p, se) = estimate(&e, &j, 0.01, &ones, false, 1e-3);
        assert!(
            (p.release_jitter - 0.014).abs() < 3.0 * se[0],
            "{p:?} ± {se:?}"
        );
        assert!((p.isotropic - 0.02).abs() < 3.0 * se[1], "{p:?} ± {se:?}");
        assert!(se[0] < 0.003 && se[1] < 0.002, "{se:?}");
        // With the jitter known, only the isotropic part is estimated, never below its floor.
        let (q, _) = estimate(&e, &j, 0.014, &ones, true, 0.05);
        assert_eq!(q.release_jitter, 0.014);
        assert!(q.isotropic >= 0.05 && q.isotropic - 0.05 < 1e-9, "{q:?}");
    }

    /// Landings of 200 throws curved in the opening error δ, `L = g δ + h δ²` (g varying
    /// tenfold between throws), under the jitter `truth` and 1 cm of isotropic noise, checked
    /// against the configured 14 ms.
    fn jitter_check_of(truth: f64, seed: u64) -> JitterCheck {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
        let (mut measured, mut curves) = (Vec::new(), Vec::new());
        for k in 0..200 {
            let a = 0.4 * (k % 10 + 1) as f64;
            let (g, h) = ([a, 0.3 * a], [-40.0 * a, 8.0 * a]);
            let z: [f64; 3] = std::array::from_fn(|_| StandardNormal.sample(&mut rng));
            let d = truth * z[2];
            measured.push([
                g[0] * d + h[0] * d * d + 0.01 * z[0],
                g[1] * d + h[1] * d * d + 0.01 * z[1],
            ]);
            curves.push((g, h));
        }
        // The moments at σ: mean h σ², covariance g gᵀ σ² + 2 h hᵀ σ⁴ (δ symmetric).
        check_jitter(0.014, 0.01, 0, |sigma| {
            let s2 = sigma * sigma;
            measured
                .iter()
                .zip(&curves)
                .map(|(m, (g, h))| {
                    let e = [m[0] - h[0] * s2, m[1] - h[1] * s2];
                    let c = |i: usize, j: usize| g[i] * g[j] * s2 + 2.0 * h[i] * h[j] * s2 * s2;
                    (e, [[c(0, 0), c(0, 1)], [c(1, 0), c(1, 1)]])
                })
                .unzip()
        })
    }

    #[test]
    fn the_jitter_check_finds_a_hand_s_jitter_and_rejects_a_wrong_configured_one() {
        for (truth, rejected) in [(0.025, true), (0.006, true), (0.014, false)] {
            let c = jitter_check_of(truth, 5);
            assert_eq!(c.configured, 0.014);
            assert!(
                (c.release_jitter - truth).abs() < 3.0 * c.standard_error.value().unwrap(),
                "{truth}: {c:?}"
            );
            assert!(c.standard_error.value().unwrap() < 0.15 * truth, "{c:?}");
            assert_eq!(c.rejects_configured(), rejected, "{truth}: {c:?}");
        }
        // The likelihood ratio alone is not enough: a jitter within the factor is not rejected.
        let c = JitterCheck {
            configured: 0.014,
            release_jitter: 0.018,
            standard_error: Figure::Value(0.001),
            likelihood_ratio: 30.0,
        };
        assert!(!c.rejects_configured());
    }

    #[test]
    fn a_test_log_of_pure_noise_is_not_in_excess_and_one_wild_throw_counts_as_clipped() {
        // χ²₂ draws (|z|² of two standard normals) for a model with no fitted parameters.
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(3);
        let draws = |rng: &mut rand_chacha::ChaCha8Rng, m: usize| -> Vec<f64> {
            (0..m)
                .map(|_| {
                    let (a, b): (f64, f64) = (
                        StandardNormal.sample(&mut *rng),
                        StandardNormal.sample(&mut *rng),
                    );
                    a * a + b * b
                })
                .collect()
        };
        let (mut sum, mut sq) = (0.0, 0.0);
        let runs = 400;
        for _ in 0..runs {
            let z = test_excess_sigmas(&draws(&mut rng, 50), 0, 40);
            sum += z;
            sq += z * z;
        }
        // Standardised: mean 0, variance 1 (within the sampling error of 400 runs).
        let mean = sum / runs as f64;
        let var = sq / runs as f64 - mean * mean;
        assert!(mean.abs() < 0.2, "{mean}");
        assert!((var - 1.0).abs() < 0.25, "{var}");
        // The clipped moments against the χ²₂ density ½e^(−x/2) integrated numerically
        // (midpoint rule up to the clip, the tail's mass at the clip).
        let (mean_each, var) = clipped_chi2_moments();
        let steps = 200_000;
        let h = TEST_CHI2_CLIP / steps as f64;
        let (mut m1, mut m2) = (0.0, 0.0);
        for k in 0..steps {
            let x = (k as f64 + 0.5) * h;
            let p = 0.5 * (-0.5 * x).exp() * h;
            m1 += x * p;
            m2 += x * x * p;
        }
        let tail = (-0.5 * TEST_CHI2_CLIP).exp();
        m1 += TEST_CHI2_CLIP * tail;
        m2 += TEST_CHI2_CLIP * TEST_CHI2_CLIP * tail;
        assert_relative_eq!(mean_each, m1, max_relative = 1e-8);
        assert_relative_eq!(var, m2 - m1 * m1, max_relative = 1e-8);
        // One throw of χ² 1000 among 49 of exactly the clipped mean counts as the clip.
        let mut each = vec![mean_each; 50];
        each[7] = 1000.0;
        let want = (TEST_CHI2_CLIP - mean_each) / (50.0 * var).sqrt();
        assert_relative_eq!(test_excess_sigmas(&each, 0, 40), want, max_relative = 1e-12);
        // Fitted parameters raise what noise gives: 4 parameters on 20 throws, 0.2 per throw.
        let each = vec![mean_each + 0.2; 50];
        assert!(test_excess_sigmas(&each, 4, 20).abs() < 1e-12);
        assert!(test_excess_sigmas(&each, 0, 20) > 0.0);
    }
}
