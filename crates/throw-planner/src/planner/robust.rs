//! The jitter-robust search (beyond the paper, [`crate::RobustConfig`]): from a throw that hits,
//! search on along the throws that hit for the one whose landing the hand's opening-time jitter
//! moves least.
//!
//! The throws that hit the target form a thin set — two equations, `landing(x) = d`, in the
//! encoding's 10-20 coordinates — and a plain CMA-ES on the spread with a penalty for missing
//! spends most of its evaluations learning that set's orientation. Instead, at the hit the
//! landing's Jacobian `J` (2 × free coordinates, central differences) gives the set's tangent
//! space: the search starts with its covariance there (and `ε` = [`ACROSS_VARIANCE`] of it
//! across), and each candidate is pulled back onto the set — first onto its linearisation
//! (`x ← x − J⁺J(x − x₀)`, `x₀` the hit where `J` was taken: no evaluation), then by
//! Gauss-Newton steps `x ← x − J⁺(landing(x) − d)` (`J⁺` minimal-norm in the step-size scales)
//! — so nearly every candidate is a hit and the search compares hits with hits.

use cmaes::Cmaes;
use rand::Rng;

use super::{FAILED_THROW, ON_TARGET_WEIGHT, Planner, PlannerData, clamp_into};
use crate::config::RobustConfig;
use crate::correction::distance2;
use crate::error::PlanError;

/// Share of the step-size variance the robust search starts with across the hitting set (along
/// the Jacobian's rows), against 1 along it.
const ACROSS_VARIANCE: f64 = 0.01;

/// Gauss-Newton steps at most per candidate to pull it onto the hitting set.
const NEWTON_STEPS: usize = 2;

/// Gauss-Newton steps at most to pull the nominal search's near candidate onto the target.
const LANDING_STEPS: usize = 4;

/// Generations between two estimates of the Jacobian (at the best hit so far).
const JACOBIAN_INTERVAL: u64 = 10;

/// Central-difference step of the Jacobian, as a share of each coordinate's step-size scale.
const JACOBIAN_STEP: f64 = 1e-3;

/// The coordinates `mask` leaves free (all with `None`).
fn free_coordinates(n: usize, mask: Option<&Vec<bool>>) -> Vec<usize> {
    (0..n).filter(|&i| mask.is_none_or(|m| m[i])).collect()
}

/// One throw as the robust search sees it.
#[derive(Clone, Copy)]
struct Seen {
    /// Mean squared shift of the landing under the jitter \[m²\] (∞: the throw failed).
    spread2: f64,
    landing: [f64; 2],
    penalty: f64,
}

/// The landing's Jacobian over the free coordinates, and the minimal-norm step that undoes a
/// landing residual.
pub(super) struct Tangent {
    /// `∂landing/∂x_free`, row-major 2 × k.
    j: Vec<f64>,
    /// `(J S² Jᵀ)⁻¹`, 2 × 2 (`S`: the step-size scales).
    inv: [[f64; 2]; 2],
}

impl Tangent {
    /// The tangent of the Jacobian `j` (row-major 2 × `free.len()`) with the step-size scales
    /// `scale`; `None` when the landing does not move in two independent directions.
    fn from_jacobian(j: Vec<f64>, free: &[usize], scale: &[f64]) -> Option<Tangent> {
        let k = free.len();
        // A = J S² Jᵀ.
        let mut a = [[0.0; 2]; 2];
        for (c, &i) in free.iter().enumerate() {
            let s2 = scale[i] * scale[i];
            for r in 0..2 {
                for q in 0..2 {
                    a[r][q] += j[r * k + c] * s2 * j[q * k + c];
                }
            }
        }
        let det = a[0][0] * a[1][1] - a[0][1] * a[1][0];
        if !(det.is_finite() && det > 1e-12 * (a[0][0] * a[1][1]).max(f64::MIN_POSITIVE)) {
            return None;
        }
        let inv = [
            [a[1][1] / det, -a[0][1] / det],
            [-a[1][0] / det, a[0][0] / det],
        ];
        Some(Tangent { j, inv })
    }

    /// `x − S² Jᵀ (J S² Jᵀ)⁻¹ r` over the free coordinates.
    fn pull(&self, x: &mut [f64], free: &[usize], scale: &[f64], r: [f64; 2]) {
        let k = free.len();
        let a = [
            self.inv[0][0] * r[0] + self.inv[0][1] * r[1],
            self.inv[1][0] * r[0] + self.inv[1][1] * r[1],
        ];
        for (c, &i) in free.iter().enumerate() {
            let s2 = scale[i] * scale[i];
            x[i] -= s2 * (self.j[c] * a[0] + self.j[k + c] * a[1]);
        }
    }

    /// `J (x − at)` over the free coordinates: the landing's change from `at`, to first order.
    fn predicted(&self, x: &[f64], at: &[f64], free: &[usize]) -> [f64; 2] {
        let k = free.len();
        let mut r = [0.0; 2];
        for (c, &i) in free.iter().enumerate() {
            r[0] += self.j[c] * (x[i] - at[i]);
            r[1] += self.j[k + c] * (x[i] - at[i]);
        }
        r
    }

    /// The starting covariance over the free coordinates (column-major k × k):
    /// `S (P + ε(I − P)) S`, `P` the projector onto the tangent space in scaled coordinates.
    fn covariance(&self, free: &[usize], scale: &[f64]) -> Vec<f64> {
        let k = free.len();
        // Rows of J in scaled coordinates: u_r = J_r S.
        let u = |r: usize, c: usize| self.j[r * k + c] * scale[free[c]];
        let mut cov = vec![0.0; k * k];
        for a in 0..k {
            for b in 0..k {
                // (Jᵤᵀ (Jᵤ Jᵤᵀ)⁻¹ Jᵤ)_ab: the projector across.
                let mut across = 0.0;
                for r in 0..2 {
                    for q in 0..2 {
                        across += u(r, a) * self.inv[r][q] * u(q, b);
                    }
                }
                let identity = if a == b { 1.0 } else { 0.0 };
                let p = (identity - across) + ACROSS_VARIANCE * across;
                cov[b * k + a] = scale[free[a]] * p * scale[free[b]];
            }
        }
        // Exact symmetry (the sum above is symmetric up to rounding).
        for a in 0..k {
            for b in 0..a {
                let m = 0.5 * (cov[b * k + a] + cov[a * k + b]);
                cov[b * k + a] = m;
                cov[a * k + b] = m;
            }
        }
        cov
    }
}

impl Planner {
    /// The spread, landing and penalty of `x` (allocation-free with a used `scratch`).
    fn seen(&self, scratch: &mut PlannerData, x: &[f64], var: f64) -> Result<Seen, PlanError> {
        let penalty = self.encoding.penalty(x, &self.config.penalty)?;
        match self.forward.predict_encoded_with_release_sensitivity(
            &mut scratch.data,
            &self.encoding,
            x,
        ) {
            Ok((p, d, c)) => {
                let landing = self.correct(&mut scratch.ws, &p)?;
                // E|g′·δ + ½g″·δ²|² for δ ~ N(0, σ²): σ²|g′|² + ¾σ⁴|g″|².
                let spread2 = var * (d[0] * d[0] + d[1] * d[1])
                    + 0.75 * var * var * (c[0] * c[0] + c[1] * c[1]);
                let penalty =
                    penalty + self.release_violation(&p) + self.keep_out_violation(scratch)?;
                Ok(Seen {
                    spread2,
                    landing,
                    penalty,
                })
            }
            Err(e) if e.is_failed_throw() => Ok(Seen {
                spread2: f64::INFINITY,
                landing: [f64::NAN; 2],
                penalty,
            }),
            Err(e) => Err(e.into()),
        }
    }

    /// The landing's Jacobian at `x` over `free` by central differences (`None` when a
    /// neighbour fails or the landing does not move in two independent directions); counts its
    /// evaluations.
    fn tangent(
        &self,
        scratch: &mut PlannerData,
        x: &[f64],
        free: &[usize],
        evaluations: &mut u64,
    ) -> Result<Option<Tangent>, PlanError> {
        let k = free.len();
        let mut j = vec![0.0; 2 * k];
        let mut probe = x.to_vec();
        for (c, &i) in free.iter().enumerate() {
            let h = JACOBIAN_STEP * self.scale[i];
            let hi = (x[i] + h).min(self.upper[i]);
            let lo = (x[i] - h).max(self.lower[i]);
            if hi <= lo {
                return Ok(None);
            }
            probe[i] = hi;
            let up = self.score(scratch, [0.0; 2], &probe)?;
            probe[i] = lo;
            let down = self.score(scratch, [0.0; 2], &probe)?;
            probe[i] = x[i];
            *evaluations += 2;
            if !(up.miss2.is_finite() && down.miss2.is_finite()) {
                return Ok(None);
            }
            for r in 0..2 {
                j[r * k + c] = (up.landing[r] - down.landing[r]) / (hi - lo);
            }
        }
        Ok(Tangent::from_jacobian(j, free, &self.scale))
    }

    /// Pulls the feasible candidate `x` onto the target by Gauss-Newton steps along the
    /// landing's Jacobian (at most [`LANDING_STEPS`]): the throw within the tolerance, feasible
    /// and clear of the keep-out, with the Jacobian, or `None`; counts its evaluations.
    pub(super) fn land(
        &self,
        target: [f64; 2],
        x: &[f64],
        mask: Option<&Vec<bool>>,
        evaluations: &mut u64,
    ) -> Result<Option<(Vec<f64>, Tangent)>, PlanError> {
        let tol2 = self.config.tolerance * self.config.tolerance;
        let free = free_coordinates(x.len(), mask);
        let mut scratch = self.make_data();
        let Some(tangent) = self.tangent(&mut scratch, x, &free, evaluations)? else {
            return Ok(None);
        };
        let mut pulled = x.to_vec();
        let mut seen = self.score(&mut scratch, target, &pulled)?;
        *evaluations += 1;
        for _ in 0..LANDING_STEPS {
            if !seen.miss2.is_finite() || seen.penalty > 0.0 {
                return Ok(None);
            }
            if seen.miss2 <= 0.25 * tol2 {
                break;
            }
            let r = [seen.landing[0] - target[0], seen.landing[1] - target[1]];
            tangent.pull(&mut pulled, &free, &self.scale, r);
            clamp_into(&mut pulled, &self.lower, &self.upper);
            seen = self.score(&mut scratch, target, &pulled)?;
            *evaluations += 1;
        }
        let hit = seen.miss2 <= tol2 && seen.penalty == 0.0 && self.clear_at_ticks(&pulled)?;
        Ok(hit.then_some((pulled, tangent)))
    }

    /// From the hit `x` (with the landing's Jacobian there when known), searches (CMA-ES,
    /// `robust.max_evaluations`) for the feasible throw within the tolerance whose landing
    /// moves least when the hand opens `σₜ` early or late:
    /// minimises the jitter's mean squared shift to second order, `σₜ²|g′|² + ¾σₜ⁴|g″|²`
    /// (`g′`, `g″`: the landing's first and second derivative in the release time), plus the
    /// penalty and `W·|landing − d|²` (`W` = [`ON_TARGET_WEIGHT`], to keep the candidates on the
    /// target), each candidate pulled onto the throws that hit first (module docs), and returns
    /// the best candidate that is feasible and within the tolerance (`x` itself when none is
    /// better).
    pub(super) fn forgive_jitter<R: Rng + ?Sized>(
        &self,
        target: [f64; 2],
        (x, tangent): (Vec<f64>, Option<Tangent>),
        mask: Option<&Vec<bool>>,
        robust: &RobustConfig,
        rng: &mut R,
        (evaluations, generations): (&mut u64, &mut u64),
    ) -> Result<Vec<f64>, PlanError> {
        let tol2 = self.config.tolerance * self.config.tolerance;
        let var = robust.release_jitter * robust.release_jitter;
        let free = free_coordinates(x.len(), mask);
        let mut scratch = self.make_data();
        let mut used = 0u64;
        let mut best_spread = self.seen(&mut scratch, &x, var)?.spread2;
        used += 1;
        let mut best = x;
        let mut tangent = match tangent {
            Some(t) => Some(t),
            None => self.tangent(&mut scratch, &best, &free, &mut used)?,
        };
        let config = self.cmaes_config(robust.max_evaluations, &best, mask);
        let mut es = match &tangent {
            Some(t) => Cmaes::with_covariance(
                &config,
                &best,
                robust.sigma,
                &t.covariance(&free, &self.scale),
            )?,
            None => Cmaes::new(&config, &best, robust.sigma)?,
        };
        let mut fitness = vec![0.0; es.population_size()];
        let mut pulled = best.clone();
        // Where the Jacobian was taken: a hit, so the landing there is the target.
        let mut tangent_at = best.clone();
        while used < robust.max_evaluations {
            let token = es.ask(rng);
            for (k, f) in fitness.iter_mut().enumerate() {
                pulled.copy_from_slice(es.candidate(k));
                if let Some(t) = &tangent {
                    // Onto the set as the Jacobian sees it, for free, then by real steps.
                    let r = t.predicted(&pulled, &tangent_at, &free);
                    t.pull(&mut pulled, &free, &self.scale, r);
                    clamp_into(&mut pulled, &self.lower, &self.upper);
                }
                let mut seen = self.seen(&mut scratch, &pulled, var)?;
                used += 1;
                if let Some(t) = &tangent {
                    for _ in 0..NEWTON_STEPS {
                        let miss2 = distance2(seen.landing, target);
                        if !(seen.spread2.is_finite() && miss2 > 0.25 * tol2) {
                            break;
                        }
                        let r = [seen.landing[0] - target[0], seen.landing[1] - target[1]];
                        t.pull(&mut pulled, &free, &self.scale, r);
                        clamp_into(&mut pulled, &self.lower, &self.upper);
                        seen = self.seen(&mut scratch, &pulled, var)?;
                        used += 1;
                    }
                }
                let miss2 = distance2(seen.landing, target);
                *f = if seen.spread2.is_finite() {
                    seen.spread2 + seen.penalty + ON_TARGET_WEIGHT * miss2
                } else {
                    FAILED_THROW + seen.penalty
                };
                if seen.penalty == 0.0
                    && miss2 <= tol2
                    && seen.spread2 < best_spread
                    && self.clear_at_ticks(&pulled)?
                {
                    best_spread = seen.spread2;
                    best.copy_from_slice(&pulled);
                }
            }
            *generations += 1;
            es.tell(token, &fitness)?;
            if es.should_stop().is_some() {
                break;
            }
            if tangent.is_some() && *generations % JACOBIAN_INTERVAL == 0 {
                if let Some(t) = self.tangent(&mut scratch, &best, &free, &mut used)? {
                    tangent = Some(t);
                    tangent_at.copy_from_slice(&best);
                }
            }
        }
        *evaluations += used;
        Ok(best)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A Jacobian over 4 free coordinates of a 5-coordinate vector (coordinate 2 fixed), with
    /// unequal step-size scales.
    fn example() -> (Tangent, Vec<usize>, Vec<f64>) {
        let free = vec![0, 1, 3, 4];
        let scale = vec![0.5, 2.0, 7.0, 1.0, 0.1];
        let j = vec![
            0.3, -1.2, 0.8, 2.0, //
            1.1, 0.4, -0.6, 0.0,
        ];
        let t = Tangent::from_jacobian(j, &free, &scale).unwrap();
        (t, free, scale)
    }

    fn landing_change(t: &Tangent, free: &[usize], dx: &[f64]) -> [f64; 2] {
        let k = free.len();
        let mut out = [0.0; 2];
        for (c, &i) in free.iter().enumerate() {
            for (r, o) in out.iter_mut().enumerate() {
                *o += t.j[r * k + c] * dx[i];
            }
        }
        out
    }

    #[test]
    fn one_pull_undoes_a_residual_of_a_linear_landing_with_the_smallest_scaled_step() {
        let (t, free, scale) = example();
        let r = [0.07, -0.03];
        let mut x = vec![1.0, 2.0, 3.0, 4.0, 5.0];
        let before = x.clone();
        t.pull(&mut x, &free, &scale, r);
        let dx: Vec<f64> = x.iter().zip(&before).map(|(a, b)| a - b).collect();
        // The landing moves by exactly −r, the fixed coordinate does not move…
        let moved = landing_change(&t, &free, &dx);
        assert!((moved[0] + r[0]).abs() < 1e-12 && (moved[1] + r[1]).abs() < 1e-12);
        assert_eq!(dx[2], 0.0);
        // …and the step is the smallest that does in the scaled norm: in scaled coordinates
        // (u = x / s) it is orthogonal to every step that leaves the landing where it is.
        let k = free.len();
        let ju = |r: usize, c: usize| t.j[r * k + c] * scale[free[c]];
        for e in 0..k {
            // (I − Jᵤᵀ A⁻¹ Jᵤ) eₑ: a scaled step along the set.
            let null: Vec<f64> = (0..k)
                .map(|a| {
                    let mut across = 0.0;
                    for r in 0..2 {
                        for q in 0..2 {
                            across += ju(r, a) * t.inv[r][q] * ju(q, e);
                        }
                    }
                    f64::from(u8::from(a == e)) - across
                })
                .collect();
            let stays: Vec<f64> = {
                let mut d = vec![0.0; 5];
                for (c, &i) in free.iter().enumerate() {
                    d[i] = null[c] * scale[i];
                }
                d
            };
            let m = landing_change(&t, &free, &stays);
            assert!(m[0].abs() < 1e-12 && m[1].abs() < 1e-12);
            let dot: f64 = free
                .iter()
                .enumerate()
                .map(|(c, &i)| dx[i] / scale[i] * null[c])
                .sum();
            assert!(dot.abs() < 1e-12, "{dot}");
        }
    }

    #[test]
    fn the_starting_covariance_lies_along_the_hitting_set() {
        let (t, free, scale) = example();
        let k = free.len();
        let cov = t.covariance(&free, &scale);
        // Symmetric, and positive definite (a Cholesky factorisation exists).
        let mut l = vec![0.0; k * k];
        for a in 0..k {
            for b in 0..k {
                assert_eq!(cov[b * k + a], cov[a * k + b]);
            }
            for b in 0..=a {
                let mut s = cov[b * k + a];
                for m in 0..b {
                    s -= l[a * k + m] * l[b * k + m];
                }
                if a == b {
                    assert!(s > 0.0, "not positive definite at {a}");
                    l[a * k + a] = s.sqrt();
                } else {
                    l[a * k + b] = s / l[b * k + b];
                }
            }
        }
        // J C Jᵀ = ε J S² Jᵀ: across the set only ε of the plain variance…
        let mut jcj = [[0.0; 2]; 2];
        let mut js2j = [[0.0; 2]; 2];
        for r in 0..2 {
            for q in 0..2 {
                for a in 0..k {
                    js2j[r][q] += t.j[r * k + a] * scale[free[a]].powi(2) * t.j[q * k + a];
                    for b in 0..k {
                        jcj[r][q] += t.j[r * k + a] * cov[b * k + a] * t.j[q * k + b];
                    }
                }
            }
        }
        for r in 0..2 {
            for q in 0..2 {
                let want = ACROSS_VARIANCE * js2j[r][q];
                assert!((jcj[r][q] - want).abs() < 1e-9 * js2j[r][q].abs().max(1.0));
            }
        }
        // …and the trace: the plain variance along the k − 2 directions of the set, ε across.
        let trace: f64 = (0..k)
            .map(|a| cov[a * k + a] / scale[free[a]].powi(2))
            .sum();
        assert!(
            (trace - ((k - 2) as f64 + 2.0 * ACROSS_VARIANCE)).abs() < 1e-9,
            "{trace}"
        );
    }
}
