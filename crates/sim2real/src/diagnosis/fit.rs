//! Weighted nonlinear least squares of effect parameters on a log's prepared throws, with each
//! throw's opening-time error as a latent variable.
//!
//! A throw's landing is `L(θ, δ) + ε`: the model with effect parameters `θ`, the hand opening
//! `δ ~ N(0, σ_t²)` late, a measurement error `ε ~ N(0, σ_m² I)`. Over ±14 ms the landing is far
//! from linear in `δ` (the aperture axis turns fast near the speed peak), so the jitter is not a
//! Gaussian landing error; instead every throw gets its own `δᵢ`, integrated out by Laplace's
//! method: `−2 log p(mᵢ | θ) ≈ |mᵢ − L(θ, δᵢ*)|²/σ_m² + δᵢ*²/σ_t² + log(1 + σ_t²|∂L/∂δ|²/σ_m²)`
//! with `δᵢ*` the most likely opening error (Gauss-Newton in one variable). The last term matters:
//! without it the fit would prefer models whose landing moves faster with the opening time,
//! since they explain each throw with a smaller `δᵢ`. Each throw's four terms are residual
//! components, so `θ` is fitted by Levenberg-Marquardt with box bounds and a forward-difference
//! Jacobian at the current `δ*` (variable projection). Leave-one-out residuals come from the
//! linearisation (the hat matrix's blocks).

use ballistic_fwd::{Effects, ForwardData, ForwardModel, PreparedThrow};
use kinematics::nalgebra::{DMatrix, DVector, Matrix4, Vector4};

/// Residual components of a throw whose prediction failed (the hand never released, the ball
/// never came down): far beyond any real miss, so the fit steps away.
const FAILED: f64 = 1e3;
/// The latent opening error is kept within this many `σ_t`.
const DELTA_LIMIT: f64 = 5.0;

/// What the fit works on.
pub(crate) struct Problem<'a> {
    pub(crate) model: &'a ForwardModel,
    pub(crate) throws: &'a [PreparedThrow],
    pub(crate) measured: &'a [[f64; 2]],
    /// The hand's jitter \[s\].
    pub(crate) sigma_t: f64,
    /// The isotropic noise per coordinate \[m\].
    pub(crate) sigma_m: f64,
}

/// A fitted set of effects.
#[derive(Clone, Debug)]
pub(crate) struct Fit {
    /// Every value of the effect set (free and fixed), in its parameter order.
    pub(crate) values: Vec<f64>,
    /// The free parameters' indices in the effect set.
    pub(crate) free: Vec<usize>,
    /// The χ² at the optimum: the landing and opening-error components, without the Laplace
    /// term (`2n − p` expected when the model and the noise are right).
    pub(crate) quadratic: f64,
    /// The leave-one-out `Σ |rᵢ|²` (linearised).
    pub(crate) loo_chi2: f64,
    /// Each throw's leave-one-out parameter shift's effect on its landing \[m\] (to be added to a
    /// prediction at the fitted parameters to predict it without the throw).
    pub(crate) loo_shift: Vec<[f64; 2]>,
    /// Covariance of the free parameters, `p × p`: the information's pseudo-inverse, exact for
    /// whatever the log determines (a combination of parameters the landings do not move has
    /// no variance here; see `identifiable`).
    pub(crate) covariance: DMatrix<f64>,
    /// Per free parameter: whether the log determines it (false when it, alone or with others,
    /// does not move the landings: its variance is unbounded).
    pub(crate) identifiable: Vec<bool>,
    /// The mean over the throws of the landing's variance from the parameters' uncertainty,
    /// `tr(Gᵢ C Gᵢᵀ)` with `Gᵢ = ∂landingᵢ/∂θ` at fixed opening error \[m²\]: how much of a
    /// fitted effect's size is noise.
    pub(crate) landing_variance: f64,
    /// Each throw's landing derivatives in the free parameters at fixed opening error, `2n × p`
    /// (rows x, y of throw `i` at `2i`, `2i + 1`) \[m per parameter unit\]: how the parameters'
    /// uncertainty reaches the effect's size.
    pub(crate) landing_jacobian: DMatrix<f64>,
}

/// What another observation says of the free parameters, as a Gaussian: `−2 log p(θ) =
/// (θ − mean)ᵀ information (θ − mean)` (encoder traces' fit of a tracking model, by its Laplace
/// approximation). It joins the landings' likelihood in the fit.
#[derive(Clone, Debug)]
pub(crate) struct Prior {
    /// The free parameters' most likely values.
    pub(crate) mean: Vec<f64>,
    /// Their information matrix (inverse covariance), `p × p`.
    pub(crate) information: DMatrix<f64>,
}

impl Prior {
    /// `(θ − mean)` for the free values of `values`.
    fn offset(&self, values: &[f64], free: &[usize]) -> DVector<f64> {
        DVector::from_iterator(
            free.len(),
            free.iter().zip(&self.mean).map(|(&i, m)| values[i] - m),
        )
    }

    /// `−2 log p` of the free values of `values`.
    fn cost(&self, values: &[f64], free: &[usize]) -> f64 {
        let d = self.offset(values, free);
        (d.transpose() * &self.information * &d)[(0, 0)]
    }
}

/// Residual components per throw: the landing's two, the opening error's, the curve's speed.
const R: usize = 4;

/// A throw's residual, its landing at the profiled opening error and the landing's speed in the
/// opening time there.
#[derive(Clone, Copy, Debug)]
struct Profiled {
    r: [f64; R],
    landing: [f64; 2],
    /// `∂L/∂δ` (x, y) and the Laplace term's `∂r₄/∂δ`.
    speed: [f64; 3],
}

/// The Laplace term as a residual component: `√log(1 + σ_t²|g|²/σ_m²)` for the landing's speed
/// `g` in the opening time.
fn speed_term(g: [f64; 2], st: f64, sm: f64) -> f64 {
    (1.0 + st * st * (g[0] * g[0] + g[1] * g[1]) / (sm * sm))
        .ln()
        .sqrt()
}

impl Problem<'_> {
    /// Throw `i`'s residual under `effects`, profiling its opening error from `delta`.
    fn profile_one(
        &self,
        data: &mut ForwardData,
        effects: &Effects,
        i: usize,
        delta: &mut f64,
    ) -> Profiled {
        let (st, sm) = (self.sigma_t, self.sigma_m);
        let m = self.measured[i];
        let t = &self.throws[i];
        let failed = Profiled {
            r: [FAILED; R],
            landing: [f64::NAN; 2],
            speed: [0.0; 3],
        };
        let at = |data: &mut ForwardData, d: f64| {
            self.model
                .predict_prepared_shifted(data, t, effects, d)
                .map(|p| p.landing)
        };
        if st == 0.0 {
            return match at(data, 0.0) {
                Ok(l) => Profiled {
                    r: [(l[0] - m[0]) / sm, (l[1] - m[1]) / sm, 0.0, 0.0],
                    landing: l,
                    speed: [0.0; 3],
                },
                Err(_) => failed,
            };
        }
        let limit = DELTA_LIMIT * st;
        let h = 0.02 * st;
        let cost = |l: [f64; 2], d: f64| {
            ((l[0] - m[0]).powi(2) + (l[1] - m[1]).powi(2)) / (sm * sm) + (d / st).powi(2)
        };
        // Gauss-Newton in δ with backtracking, from `d`: the local minimum and its cost.
        let descend = |data: &mut ForwardData, mut d: f64| -> Option<(f64, [f64; 2], f64)> {
            let mut l = at(data, d).ok()?;
            let mut c = cost(l, d);
            for _ in 0..8 {
                let Ok(l1) = at(data, d + h) else { break };
                let g = [(l1[0] - l[0]) / h, (l1[1] - l[1]) / h];
                let e = [l[0] - m[0], l[1] - m[1]];
                let num = (g[0] * e[0] + g[1] * e[1]) / (sm * sm) + d / (st * st);
                let den = (g[0] * g[0] + g[1] * g[1]) / (sm * sm) + 1.0 / (st * st);
                let mut step = -num / den;
                let mut moved = false;
                for _ in 0..5 {
                    let next = (d + step).clamp(-limit, limit);
                    if let Ok(ln) = at(data, next) {
                        let cn = cost(ln, next);
                        if cn < c {
                            (d, l, c) = (next, ln, cn);
                            moved = true;
                            break;
                        }
                    }
                    step *= 0.5;
                }
                if !moved || step.abs() < 1e-4 * st {
                    break;
                }
            }
            Some((d, l, c))
        };
        let mut best = descend(data, delta.clamp(-limit, limit));
        // A curved landing can have its best opening error far from the warm start: when the
        // throw still misses by more than three standard deviations, try across the prior.
        if best.is_none_or(|(_, _, c)| c > 9.0) {
            for k in [-3.0, -1.5, 0.0, 1.5, 3.0] {
                if let Some(b) = descend(data, k * st) {
                    if best.is_none_or(|(_, _, c)| b.2 < c) {
                        best = Some(b);
                    }
                }
            }
        }
        let Some((d, l, _)) = best else {
            *delta = 0.0;
            return failed;
        };
        *delta = d;
        // The landing's speed in the opening time at δ*, and how the Laplace term changes with δ
        // there (its share of the parameters' effect through δ*).
        let (g, r4_slope) = match (at(data, d + h), at(data, d + 2.0 * h)) {
            (Ok(l1), Ok(l2)) => {
                let g = [(l1[0] - l[0]) / h, (l1[1] - l[1]) / h];
                let g2 = [(l2[0] - l1[0]) / h, (l2[1] - l1[1]) / h];
                (g, (speed_term(g2, st, sm) - speed_term(g, st, sm)) / h)
            }
            _ => ([0.0; 2], 0.0),
        };
        Profiled {
            r: [
                (l[0] - m[0]) / sm,
                (l[1] - m[1]) / sm,
                d / st,
                speed_term(g, st, sm),
            ],
            landing: l,
            speed: [g[0], g[1], r4_slope],
        }
    }

    /// Every throw's profiled residual under `effects` (opening errors warm-started from and
    /// written to `delta`, the landing's speeds in the opening time to `speed`); returns
    /// `Σ |r|²`.
    fn profile(
        &self,
        data: &mut ForwardData,
        effects: &Effects,
        delta: &mut [f64],
        speed: &mut [[f64; 3]],
        out: &mut [[f64; R]],
    ) -> f64 {
        let mut chi2 = 0.0;
        for i in 0..self.throws.len() {
            let p = self.profile_one(data, effects, i, &mut delta[i]);
            out[i] = p.r;
            speed[i] = p.speed;
            chi2 += p.r.iter().map(|v| v * v).sum::<f64>();
        }
        chi2
    }

    /// The Jacobian of the profiled residuals in the free parameters (`4n × p`): by forward
    /// differences (backward at an upper bound, steps of 1e-4 of each parameter's typical size)
    /// at fixed opening errors, then each throw's rows projected off the direction its opening
    /// error absorbs, `a = ∂r/∂δ` (variable projection: `J ← (I − a aᵀ/|a|²) J`), so that the step
    /// follows the profiled objective.
    #[allow(clippy::too_many_arguments)]
    fn jacobian(
        &self,
        data: &mut ForwardData,
        effects: &mut Effects,
        free: &[usize],
        bounds: &[(f64, f64)],
        delta: &[f64],
        speed: &[[f64; 3]],
        r0: &[[f64; R]],
    ) -> DMatrix<f64> {
        let mut jac = self.raw_jacobian(data, effects, free, bounds, delta, r0);
        self.project(&mut jac, speed);
        jac
    }

    /// Projects each throw's rows of `jac` off the direction its opening error absorbs: the
    /// opening error follows the parameters, `∂δ*/∂θ = −aᵀJ/|a|²` for `a = ∂(r₁, r₂, r₃)/∂δ`
    /// (it minimises the first three components), so those rows lose `a aᵀJ/|a|²` and the
    /// Laplace term's row gains `∂r₄/∂δ · ∂δ*/∂θ`. Without that last part the step does not
    /// follow the objective: fits stalled short of their optimum (a servo at its start, six
    /// joint offsets at twice the noise's χ² on a few throws).
    fn project(&self, jac: &mut DMatrix<f64>, speed: &[[f64; 3]]) {
        let (st, sm) = (self.sigma_t, self.sigma_m);
        if st <= 0.0 {
            return;
        }
        for (t, g) in speed.iter().enumerate() {
            let a = [g[0] / sm, g[1] / sm, 1.0 / st];
            let a2: f64 = a.iter().map(|x| x * x).sum();
            for k in 0..jac.ncols() {
                let dot: f64 = (0..3).map(|c| a[c] * jac[(R * t + c, k)]).sum();
                let d_delta = -dot / a2;
                for c in 0..3 {
                    jac[(R * t + c, k)] += a[c] * d_delta;
                }
                jac[(R * t + 3, k)] += g[2] * d_delta;
            }
        }
    }

    /// The Jacobian of the residuals at fixed opening errors, unprojected.
    fn raw_jacobian(
        &self,
        data: &mut ForwardData,
        effects: &mut Effects,
        free: &[usize],
        bounds: &[(f64, f64)],
        delta: &[f64],
        r0: &[[f64; R]],
    ) -> DMatrix<f64> {
        let n = self.throws.len();
        let mut jac = DMatrix::zeros(R * n, free.len());
        let (st, sm) = (self.sigma_t, self.sigma_m);
        let dh = 0.02 * st.max(1e-4);
        for (k, &i) in free.iter().enumerate() {
            let typical = effects.parameters()[i].typical;
            let v = effects.values()[i];
            let mut h = 1e-4 * typical;
            if v + h > bounds[k].1 {
                h = -h;
            }
            if effects.set_value(i, v + h).is_err() {
                continue;
            }
            for t in 0..n {
                if r0[t][0] == FAILED {
                    continue;
                }
                let m = self.measured[t];
                let throw = &self.throws[t];
                let Ok(p) = self
                    .model
                    .predict_prepared_shifted(data, throw, effects, delta[t])
                else {
                    continue;
                };
                jac[(R * t, k)] = ((p.landing[0] - m[0]) / sm - r0[t][0]) / h;
                jac[(R * t + 1, k)] = ((p.landing[1] - m[1]) / sm - r0[t][1]) / h;
                if st > 0.0 {
                    if let Ok(q) =
                        self.model
                            .predict_prepared_shifted(data, throw, effects, delta[t] + dh)
                    {
                        let g = [
                            (q.landing[0] - p.landing[0]) / dh,
                            (q.landing[1] - p.landing[1]) / dh,
                        ];
                        jac[(R * t + 3, k)] = (speed_term(g, st, sm) - r0[t][3]) / h;
                    }
                }
            }
            effects.set_value(i, v).ok();
        }
        jac
    }
}

/// Each throw's profiled `|rᵢ|²` under `effects` and the squared speed `|∂L/∂δ|²` \[m²/s²\] of its
/// landing in the opening time at `δᵢ*` (opening errors warm-started from and written to
/// `delta`): the terms of the likelihood's Laplace approximation.
pub(crate) fn profile_terms(
    problem: &Problem<'_>,
    effects: &Effects,
    delta: &mut [f64],
) -> Vec<(f64, f64)> {
    let mut data = problem.model.make_data();
    let h = 0.02 * problem.sigma_t.max(1e-4);
    (0..problem.throws.len())
        .map(|i| {
            let p = problem.profile_one(&mut data, effects, i, &mut delta[i]);
            let c = p.r[..3].iter().map(|v| v * v).sum::<f64>();
            let slope = problem
                .model
                .predict_prepared_shifted(&mut data, &problem.throws[i], effects, delta[i] + h)
                .map_or(0.0, |q| {
                    ((q.landing[0] - p.landing[0]).powi(2) + (q.landing[1] - p.landing[1]).powi(2))
                        / (h * h)
                });
            (c, slope)
        })
        .collect()
}

/// Every throw's profiled residuals under `effects` (each opening error at its optimum).
fn profiled_residuals(problem: &Problem<'_>, effects: &Effects) -> Vec<[f64; R]> {
    let mut data = problem.model.make_data();
    let n = problem.throws.len();
    let (mut delta, mut speed, mut r) = (vec![0.0; n], vec![[0.0; 3]; n], vec![[0.0; R]; n]);
    problem.profile(&mut data, effects, &mut delta, &mut speed, &mut r);
    r
}

/// A throw's χ² part: its landing and opening-error terms.
fn chi2_part(r: &[f64; R]) -> f64 {
    r[0] * r[0] + r[1] * r[1] + r[2] * r[2]
}

/// Every throw's `−2 log p` under `effects` (opening errors integrated out), summed, without the
/// constant, `Σᵢ |rᵢ|²`; and its χ² part (the landing and opening-error terms, two degrees of
/// freedom per throw when the model and the noise are right).
pub(crate) fn profile_chi2(problem: &Problem<'_>, effects: &Effects) -> (f64, f64) {
    let r = profiled_residuals(problem, effects);
    let total = r.iter().map(|x| x.iter().map(|v| v * v).sum::<f64>()).sum();
    (total, r.iter().map(chi2_part).sum())
}

/// Each throw's χ² part of [`profile_chi2`], in order.
pub(crate) fn profile_chi2_each(problem: &Problem<'_>, effects: &Effects) -> Vec<f64> {
    profiled_residuals(problem, effects)
        .iter()
        .map(chi2_part)
        .collect()
}

/// Fits the `free` parameters of `effects` within `bounds` (one per free parameter), starting
/// from each of `starts` (the free values), with what `prior` says of them added to the
/// landings' likelihood; the other parameters keep their values. Returns the best fit, with
/// `effects` set to it.
pub(crate) fn fit(
    problem: &Problem<'_>,
    effects: &mut Effects,
    free: &[usize],
    bounds: &[(f64, f64)],
    starts: &[Vec<f64>],
    prior: Option<&Prior>,
) -> Fit {
    let n = problem.throws.len();
    let mut data = problem.model.make_data();
    let base = effects.values().to_vec();
    let mut best: Option<(f64, Vec<f64>, Vec<f64>)> = None;
    for start in starts {
        let Some(mut values) = set_start(effects, &base, free, bounds, start) else {
            continue;
        };
        let mut delta = vec![0.0; n];
        let v = levenberg_marquardt(
            problem,
            &mut data,
            effects,
            free,
            bounds,
            &mut values,
            &mut delta,
            FIT_ITERATIONS,
            prior,
        );
        if best.as_ref().is_none_or(|(b, _, _)| v < *b) {
            best = Some((v, values, delta));
        }
    }
    let (_, values, mut delta) = best.unwrap_or((0.0, base, vec![0.0; n]));
    // The set was built from these values, so they are in range.
    effects.set_values(&values).ok();
    let (mut r, mut speed) = (vec![[0.0; R]; n], vec![[0.0; 3]; n]);
    problem.profile(&mut data, effects, &mut delta, &mut speed, &mut r);
    let quadratic = r
        .iter()
        .map(|x| x[0] * x[0] + x[1] * x[1] + x[2] * x[2])
        .sum();
    let raw = problem.raw_jacobian(&mut data, effects, free, bounds, &delta, &r);
    let mut jac = raw.clone();
    problem.project(&mut jac, &speed);
    let p = free.len();
    let mut information = jac.transpose() * &jac;
    if let Some(prior) = prior {
        information += &prior.information;
    }
    let (covariance, identifiable) = pseudo_inverse(&information);
    // Leave-one-out: r₍ᵢ₎ = (I − Hᵢᵢ)⁻¹ rᵢ with Hᵢᵢ = Jᵢ (JᵀJ)⁻¹ Jᵢᵀ, and the parameters'
    // shift Δθᵢ = −(JᵀJ)⁻¹ Jᵢᵀ r₍ᵢ₎.
    let mut loo_terms = Vec::with_capacity(n);
    let mut loo_shift = Vec::with_capacity(n);
    let usable = p > 0 && covariance.iter().all(|v| v.is_finite());
    let mut landing_variance = 0.0;
    let mut landing_jacobian = DMatrix::zeros(2 * n, p);
    for i in 0..n {
        for c in 0..2 {
            for k in 0..p {
                landing_jacobian[(2 * i + c, k)] = raw[(R * i + c, k)] * problem.sigma_m;
            }
        }
    }
    if usable {
        // The landing itself, not its part the opening error cannot absorb: the raw rows.
        for i in 0..n {
            let g = raw.rows(R * i, 2);
            let v = g * &covariance * g.transpose();
            landing_variance += (v[(0, 0)] + v[(1, 1)]) * problem.sigma_m * problem.sigma_m;
        }
        landing_variance /= n as f64;
    }
    for (i, &ri) in r.iter().enumerate() {
        let ri = Vector4::from(ri);
        if !usable {
            loo_terms.push(ri.norm_squared());
            loo_shift.push([0.0; 2]);
            continue;
        }
        let ji = jac.rows(R * i, R);
        let h = ji * &covariance * ji.transpose();
        let mut ih = Matrix4::identity();
        for a in 0..R {
            for b in 0..R {
                ih[(a, b)] -= h[(a, b)];
            }
        }
        let rl = ih.try_inverse().map_or(ri * 1e3, |inv| inv * ri);
        loo_terms.push(rl.norm_squared());
        let shift = -(&covariance * ji.transpose()) * DVector::from_column_slice(rl.as_slice());
        let dl = ji * shift;
        // Landing rows are residuals over σ_m: the landing moves by σ_m times them.
        loo_shift.push([dl[0] * problem.sigma_m, dl[1] * problem.sigma_m]);
    }
    Fit {
        values,
        free: free.to_vec(),
        quadratic,
        loo_chi2: loo_terms.iter().sum(),
        loo_shift,
        covariance,
        identifiable,
        landing_variance,
        landing_jacobian,
    }
}

/// Eigenvalues of the scaled information below this share of its largest are directions the
/// log does not determine.
const NULL_EIGENVALUE: f64 = 1e-10;

/// The pseudo-inverse of a symmetric positive semi-definite information matrix, and per
/// parameter whether it is determined (no part of its unit vector lies in the null space).
/// Scaled to unit diagonal first, so that the null space does not depend on the parameters'
/// units; a parameter whose diagonal is zero (the landings do not depend on it) is left out.
/// Not finite input gives an infinite covariance and no determined parameter.
pub(crate) fn pseudo_inverse(information: &DMatrix<f64>) -> (DMatrix<f64>, Vec<bool>) {
    let p = information.nrows();
    if p == 0 {
        return (DMatrix::zeros(0, 0), Vec::new());
    }
    if !information.iter().all(|v| v.is_finite()) {
        return (DMatrix::from_element(p, p, f64::INFINITY), vec![false; p]);
    }
    let scale: Vec<f64> = (0..p)
        .map(|k| {
            let d = information[(k, k)];
            if d > 0.0 { 1.0 / d.sqrt() } else { 0.0 }
        })
        .collect();
    let scaled = DMatrix::from_fn(p, p, |a, b| information[(a, b)] * scale[a] * scale[b]);
    let eigen = scaled.symmetric_eigen();
    let largest = eigen.eigenvalues.iter().fold(0.0_f64, |m, v| m.max(*v));
    let mut inverse = DMatrix::zeros(p, p);
    let mut null = vec![0.0; p];
    for (i, &lambda) in eigen.eigenvalues.iter().enumerate() {
        let v = eigen.eigenvectors.column(i);
        if lambda > NULL_EIGENVALUE * largest {
            inverse += v * v.transpose() / lambda;
        } else {
            for k in 0..p {
                null[k] += v[k] * v[k];
            }
        }
    }
    let covariance = DMatrix::from_fn(p, p, |a, b| inverse[(a, b)] * scale[a] * scale[b]);
    let identifiable = (0..p).map(|k| scale[k] > 0.0 && null[k] < 1e-6).collect();
    (covariance, identifiable)
}

/// Refits the `free` parameters of `effects` within `bounds` from `start`, the opening errors
/// warm-started from `delta` (resized to the throws, new ones at 0) and left where the fit ends:
/// Levenberg-Marquardt alone, at most `iterations` steps, without the statistics of [`fit`]
/// (what learning from every throw needs, fast). Returns `Σ|r|²` with `effects` set to where it
/// ends.
#[allow(clippy::too_many_arguments)]
pub(crate) fn refit(
    problem: &Problem<'_>,
    effects: &mut Effects,
    free: &[usize],
    bounds: &[(f64, f64)],
    start: &[f64],
    delta: &mut Vec<f64>,
    iterations: usize,
) -> f64 {
    let mut data = problem.model.make_data();
    delta.resize(problem.throws.len(), 0.0);
    let base = effects.values().to_vec();
    let Some(mut values) = set_start(effects, &base, free, bounds, start) else {
        return f64::INFINITY;
    };
    levenberg_marquardt(
        problem,
        &mut data,
        effects,
        free,
        bounds,
        &mut values,
        delta,
        iterations,
        None,
    )
}

/// `base` with the `free` values from `start` (clamped into `bounds`), set on `effects`; `None`
/// when the set refuses them.
fn set_start(
    effects: &mut Effects,
    base: &[f64],
    free: &[usize],
    bounds: &[(f64, f64)],
    start: &[f64],
) -> Option<Vec<f64>> {
    let mut values = base.to_vec();
    for (k, &i) in free.iter().enumerate() {
        values[i] = start[k].clamp(bounds[k].0, bounds[k].1);
    }
    effects.set_values(&values).ok()?;
    Some(values)
}

/// Levenberg-Marquardt steps a fit may take.
pub(crate) const FIT_ITERATIONS: usize = 25;

/// Levenberg-Marquardt from `values` (in range), at most `iterations` steps; returns the final
/// `Σ|r|²` (plus the prior's `−2 log p`) and leaves the optimum in `values`, `effects` and
/// `delta`.
#[allow(clippy::too_many_arguments)]
fn levenberg_marquardt(
    problem: &Problem<'_>,
    data: &mut ForwardData,
    effects: &mut Effects,
    free: &[usize],
    bounds: &[(f64, f64)],
    values: &mut [f64],
    delta: &mut [f64],
    iterations: usize,
    prior: Option<&Prior>,
) -> f64 {
    let n = problem.throws.len();
    let (mut r, mut speed) = (vec![[0.0; R]; n], vec![[0.0; 3]; n]);
    let prior_cost = |v: &[f64]| prior.map_or(0.0, |p| p.cost(v, free));
    let mut chi2 = problem.profile(data, effects, delta, &mut speed, &mut r) + prior_cost(values);
    if free.is_empty() {
        return chi2;
    }
    let p = free.len();
    let mut mu = 1e-3;
    let (mut trial_r, mut trial_speed) = (vec![[0.0; R]; n], vec![[0.0; 3]; n]);
    let mut trial_delta = delta.to_vec();
    for _ in 0..iterations {
        let jac = problem.jacobian(data, effects, free, bounds, delta, &speed, &r);
        let rv = DVector::from_iterator(R * n, r.iter().flat_map(|x| *x));
        let mut a = jac.transpose() * &jac;
        let mut g = jac.transpose() * rv;
        if let Some(prior) = prior {
            a += &prior.information;
            g += &prior.information * prior.offset(values, free);
        }
        let mut improved = false;
        for _ in 0..6 {
            let mut m = a.clone();
            for k in 0..p {
                m[(k, k)] += mu * a[(k, k)].max(1e-12);
            }
            let Some(step) = m.lu().solve(&(-&g)) else {
                mu *= 10.0;
                continue;
            };
            let mut trial = values.to_vec();
            for (k, &i) in free.iter().enumerate() {
                trial[i] = (values[i] + step[k]).clamp(bounds[k].0, bounds[k].1);
            }
            if effects.set_values(&trial).is_err() {
                mu *= 10.0;
                continue;
            }
            trial_delta.copy_from_slice(delta);
            let c = problem.profile(
                data,
                effects,
                &mut trial_delta,
                &mut trial_speed,
                &mut trial_r,
            ) + prior_cost(&trial);
            if c < chi2 {
                let gain = chi2 - c;
                values.copy_from_slice(&trial);
                delta.copy_from_slice(&trial_delta);
                std::mem::swap(&mut r, &mut trial_r);
                std::mem::swap(&mut speed, &mut trial_speed);
                chi2 = c;
                mu = (mu / 3.0).max(1e-12);
                improved = true;
                // Converged: a gain far below the noise's χ² per throw (of order 1).
                if gain < 1e-4 {
                    return chi2;
                }
                break;
            }
            mu *= 8.0;
        }
        if !improved {
            break;
        }
    }
    effects.set_values(values).ok();
    chi2
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_pseudo_inverse_of_a_full_rank_information_is_its_inverse() {
        // Parameters in very different units: the scaling must not lose the small one.
        let info = DMatrix::from_row_slice(3, 3, &[4e6, 1e3, 0.0, 1e3, 2.0, 0.01, 0.0, 0.01, 1e-4]);
        let (c, ok) = pseudo_inverse(&info);
        assert_eq!(ok, vec![true; 3]);
        let id = &info * &c;
        for a in 0..3 {
            for b in 0..3 {
                let want = if a == b { 1.0 } else { 0.0 };
                assert!((id[(a, b)] - want).abs() < 1e-9, "{id}");
            }
        }
    }

    #[test]
    fn a_parameter_the_landings_do_not_move_is_not_determined_and_leaves_the_others_alone() {
        // θ₂ has no effect (zero row and column), θ₁ and θ₃ are measured independently.
        let info = DMatrix::from_row_slice(3, 3, &[4.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.25]);
        let (c, ok) = pseudo_inverse(&info);
        assert_eq!(ok, vec![true, false, true]);
        assert!(
            (c[(0, 0)] - 0.25).abs() < 1e-12 && (c[(2, 2)] - 4.0).abs() < 1e-12,
            "{c}"
        );
        assert_eq!(c[(1, 1)], 0.0);
    }

    #[test]
    fn two_parameters_seen_only_through_their_sum_give_the_sum_its_variance() {
        // One reading of θ₁ + θ₂ with unit variance, and one of θ₃ with variance ¼.
        let j = DMatrix::from_row_slice(2, 3, &[1.0, 1.0, 0.0, 0.0, 0.0, 2.0]);
        let (c, ok) = pseudo_inverse(&(j.transpose() * &j));
        assert_eq!(ok, vec![false, false, true]);
        let g = DVector::from_column_slice(&[1.0, 1.0, 0.0]);
        let var_sum = (g.transpose() * &c * &g)[(0, 0)];
        assert!((var_sum - 1.0).abs() < 1e-9, "{var_sum}");
        assert!((c[(2, 2)] - 0.25).abs() < 1e-12, "{c}");
        // And the hat matrix of the leave-one-out is still a projection: J C Jᵀ = I here.
        let h = &j * &c * j.transpose();
        assert!(
            (h[(0, 0)] - 1.0).abs() < 1e-9 && (h[(1, 1)] - 1.0).abs() < 1e-9,
            "{h}"
        );
    }

    #[test]
    fn no_parameter_gives_an_empty_covariance() {
        let (c, ok) = pseudo_inverse(&DMatrix::zeros(0, 0));
        assert_eq!((c.nrows(), ok.len()), (0, 0));
    }

    #[test]
    fn a_non_finite_information_determines_nothing() {
        let info = DMatrix::from_row_slice(2, 2, &[1.0, f64::NAN, f64::NAN, 1.0]);
        let (c, ok) = pseudo_inverse(&info);
        assert_eq!(ok, vec![false; 2]);
        assert!(c.iter().all(|v| v.is_infinite()));
    }
}
