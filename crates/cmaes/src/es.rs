//! The (μ/μ_w, λ)-CMA-ES state and its ask/tell steps.

use std::collections::VecDeque;

use faer::diag::Diag;
use faer::dyn_stack::{MemBuffer, MemStack};
use faer::linalg::evd::{
    ComputeEigenvectors, SelfAdjointEvdParams, self_adjoint_evd, self_adjoint_evd_scratch,
};
use faer::{Mat, MatRef, Par, Spec};
use rand::Rng;
use rand_distr::StandardNormal;
use serde::{Deserialize, Serialize};

use crate::bounds::transform;
use crate::config::{BoundHandling, CmaesConfig};
use crate::eigen;
use crate::error::Error;
use crate::params::Params;

/// Why a run stopped ([`Cmaes::should_stop`]). Reaching one is an outcome, not an error.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[non_exhaustive]
pub enum Termination {
    /// The evaluation budget is used up.
    MaxEvaluations,
    /// The generation budget is used up.
    MaxGenerations,
    /// A fitness at or below the target was told.
    TargetF,
    /// Recent fitness values span less than `tol_fun`.
    TolFun,
    /// The history of best values spans less than `tol_hist_fun`.
    TolHistFun,
    /// Every coordinate's standard deviation is below `tol_x`.
    TolX,
    /// σ grew by more than `tol_up_sigma` relative to σ₀.
    TolUpSigma,
    /// No progress in the best or median fitness over a long window.
    Stagnation,
    /// The condition number of C exceeds `tol_condition`.
    ConditionCov,
    /// A step of 0.1σ along a principal axis does not change the mean.
    NoEffectAxis,
    /// A step of 0.2σ√Cᵢᵢ in a coordinate does not change the mean.
    NoEffectCoord,
}

/// The proof of one `ask`, consumed by the matching `tell`. Each ask draws a fresh random
/// identifier from the caller's RNG, so a token from an earlier (discarded) ask or from another
/// optimiser is refused.
#[derive(Debug, PartialEq, Eq)]
pub struct Generation {
    id: u64,
    number: u64,
}

impl Generation {
    /// The generation number this token belongs to (0-based).
    pub fn number(&self) -> u64 {
        self.number
    }
}

/// Per-generation figures, for observers.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GenerationInfo {
    /// Generations completed.
    pub generation: u64,
    /// Evaluations told so far.
    pub evaluations: u64,
    /// Best fitness of this generation (+∞ if none was finite).
    pub best_f: f64,
    /// Best fitness so far.
    pub best_ever_f: f64,
    /// Step size σ.
    pub sigma: f64,
    /// Axis ratio `max D / min D` (square root of C's condition number).
    pub axis_ratio: f64,
}

/// Scratch buffers: never serialised, rebuilt on first use after a resume.
#[derive(Default)]
struct Work {
    /// z ~ N(0, I), λ×n, row per candidate.
    z: Vec<f64>,
    /// y = B·D·z, λ×n.
    y: Vec<f64>,
    /// Columns of y scaled by the rank-μ weights.
    y_scaled: Vec<f64>,
    /// Candidates as handed out (full dimension, bounds applied), λ×n_full.
    x: Vec<f64>,
    order: Vec<usize>,
    /// Stagnation: the first and the last `k` entries of the best and the median history, each
    /// kept sorted as the histories slide, so that their medians cost nothing per generation.
    /// Rebuilt when not `windows_valid` (first full history, after a resume).
    windows: [SortedWindow; 4],
    windows_valid: bool,
    tmp: Vec<f64>,
    tmp2: Vec<f64>,
    tmp3: Vec<f64>,
    /// Scratch of the small-n eigensolver (n×n and n).
    eig_work: Vec<f64>,
    eig_off: Vec<f64>,
    evd_u: Option<Mat<f64>>,
    evd_s: Option<Diag<f64>>,
    evd_buf: Option<MemBuffer>,
}

impl std::fmt::Debug for Work {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Work").finish_non_exhaustive()
    }
}

impl Clone for Work {
    fn clone(&self) -> Self {
        Work::default()
    }
}

/// A CMA-ES run: strategy parameters and the whole adaptive state (mean, σ, C and its
/// eigendecomposition, evolution paths, counters, histories), serialisable so that a resumed run
/// (with the caller's RNG serialised alongside) is bit-identical.
///
/// The caller owns the loop: [`Cmaes::ask`] draws a generation, [`Cmaes::candidates`] exposes it,
/// [`Cmaes::tell`] takes the fitness values (lower is better).
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct Cmaes {
    config: CmaesConfig,
    params: Params,
    n_full: usize,
    /// Indices of the free variables in the full vector.
    free: Vec<usize>,
    /// Full-length template holding the fixed values.
    template: Vec<f64>,
    /// Bounds restricted to the free variables (±∞ when none).
    #[serde(with = "crate::serde_f64::seq")]
    lower: Vec<f64>,
    #[serde(with = "crate::serde_f64::seq")]
    upper: Vec<f64>,
    mean: Vec<f64>,
    sigma: f64,
    sigma0: f64,
    /// Covariance, column-major n×n.
    cov: Vec<f64>,
    /// Square roots of C's eigenvalues.
    d: Vec<f64>,
    /// B·diag(D), column-major.
    bd: Vec<f64>,
    /// B: C's orthonormal eigenvectors as columns, column-major.
    b: Vec<f64>,
    p_sigma: Vec<f64>,
    p_c: Vec<f64>,
    generation: u64,
    evaluations: u64,
    non_finite: u64,
    eigen_generation: u64,
    /// Times C was not positive definite at a decomposition and was repaired.
    #[serde(default)]
    repairs: u64,
    /// The generation handed out by `ask` and not yet told. Not serialised: a resumed run
    /// starts with a fresh `ask`.
    #[serde(skip)]
    pending: Option<u64>,
    best_x: Vec<f64>,
    #[serde(with = "crate::serde_f64::one")]
    best_f: f64,
    /// Best fitness of each recent generation (for TolFun, TolHistFun, Stagnation).
    #[serde(with = "crate::serde_f64::seq")]
    best_history: VecDeque<f64>,
    #[serde(with = "crate::serde_f64::seq")]
    median_history: VecDeque<f64>,
    #[serde(with = "crate::serde_f64::one")]
    last_range: f64,
    termination: Option<Termination>,
    #[serde(skip)]
    work: Work,
}

fn check_finite(what: &'static str, v: &[f64]) -> Result<(), Error> {
    match v.iter().position(|x| !x.is_finite()) {
        Some(index) => Err(Error::NonFinite { what, index }),
        None => Ok(()),
    }
}

impl Cmaes {
    /// A run from mean `x0` (full dimension, fixed variables included) with step size `sigma0`.
    pub fn new(config: &CmaesConfig, x0: &[f64], sigma0: f64) -> Result<Cmaes, Error> {
        Cmaes::build(config, x0, sigma0, None)
    }

    /// A warm start from a mean, a step size and a covariance matrix (over the free variables,
    /// column-major, symmetric positive definite), e.g. from a template throw.
    pub fn with_covariance(
        config: &CmaesConfig,
        mean: &[f64],
        sigma: f64,
        covariance: &[f64],
    ) -> Result<Cmaes, Error> {
        Cmaes::build(config, mean, sigma, Some(covariance))
    }

    fn build(
        config: &CmaesConfig,
        x0: &[f64],
        sigma0: f64,
        cov: Option<&[f64]>,
    ) -> Result<Cmaes, Error> {
        let n_full = x0.len();
        config.validate(n_full)?;
        check_finite("x0", x0)?;
        if !(sigma0.is_finite() && sigma0 > 0.0) {
            return Err(Error::InvalidSigma(sigma0));
        }
        let mut template = x0.to_vec();
        let mut is_fixed = vec![false; n_full];
        for &(i, v) in &config.fixed {
            template[i] = v;
            is_fixed[i] = true;
        }
        if let (Some(b), BoundHandling::Transform) = (&config.bounds, config.bound_handling) {
            let outside = (0..n_full).find(|&i| !(b.lower[i]..=b.upper[i]).contains(&template[i]));
            if let Some(i) = outside {
                return Err(Error::StartOutsideBounds {
                    index: i,
                    value: template[i],
                    lower: b.lower[i],
                    upper: b.upper[i],
                });
            }
        }
        let free: Vec<usize> = (0..n_full).filter(|&i| !is_fixed[i]).collect();
        let n = free.len();
        let mut params = Params::new(n, config.population_size, config.active, config.defaults);
        if let Some(gap) = config.eigen_interval {
            params.eigen_gap = gap;
        }
        let (lower, upper) = match &config.bounds {
            Some(b) => (
                free.iter().map(|&i| b.lower[i]).collect(),
                free.iter().map(|&i| b.upper[i]).collect(),
            ),
            None => (vec![f64::NEG_INFINITY; n], vec![f64::INFINITY; n]),
        };
        let mean: Vec<f64> = free.iter().map(|&i| x0[i]).collect();
        let mut c = vec![0.0; n * n];
        match cov {
            Some(m) => {
                if m.len() != n * n {
                    return Err(Error::DimensionMismatch {
                        what: "covariance",
                        expected: n * n,
                        got: m.len(),
                    });
                }
                check_finite("covariance", m)?;
                for i in 0..n {
                    for j in 0..n {
                        if (m[i * n + j] - m[j * n + i]).abs()
                            > 1e-12 * (m[i * n + i].abs() + m[j * n + j].abs())
                        {
                            return Err(Error::InvalidCovariance);
                        }
                    }
                }
                c.copy_from_slice(m);
            }
            None => {
                for (k, &i) in free.iter().enumerate() {
                    let s = config.sigma_scaling.as_ref().map_or(1.0, |s| s[i]);
                    c[k * n + k] = s * s;
                }
            }
        }
        let mut es = Cmaes {
            config: config.clone(),
            params,
            n_full,
            free,
            template,
            lower,
            upper,
            mean,
            sigma: sigma0,
            sigma0,
            cov: c,
            d: vec![1.0; n],
            bd: vec![0.0; n * n],
            b: vec![0.0; n * n],
            p_sigma: vec![0.0; n],
            p_c: vec![0.0; n],
            generation: 0,
            evaluations: 0,
            non_finite: 0,
            eigen_generation: 0,
            repairs: 0,
            pending: None,
            best_x: x0.to_vec(),
            best_f: f64::INFINITY,
            best_history: VecDeque::new(),
            median_history: VecDeque::new(),
            last_range: f64::INFINITY,
            termination: None,
            work: Work::default(),
        };
        let min_ev = es.decompose()?;
        if min_ev.is_nan() || min_ev <= 0.0 {
            return Err(Error::InvalidCovariance);
        }
        Ok(es)
    }

    /// Strategy parameters in use.
    pub fn params(&self) -> &Params {
        &self.params
    }
    /// Population size λ.
    pub fn population_size(&self) -> usize {
        self.params.lambda
    }
    /// Full problem dimension (fixed variables included).
    pub fn dim(&self) -> usize {
        self.n_full
    }
    /// Current mean, full dimension, as a phenotype (bounds applied).
    pub fn mean(&self) -> Vec<f64> {
        let mut x = self.template.clone();
        for (k, &i) in self.free.iter().enumerate() {
            x[i] = self.phenotype(k, self.mean[k]);
        }
        x
    }
    /// Step size σ.
    pub fn sigma(&self) -> f64 {
        self.sigma
    }
    /// Covariance matrix over the free variables, column-major.
    pub fn covariance(&self) -> &[f64] {
        &self.cov
    }
    /// Generations completed.
    pub fn generation(&self) -> u64 {
        self.generation
    }
    /// Evaluations told.
    pub fn evaluations(&self) -> u64 {
        self.evaluations
    }
    /// Non-finite fitness values told (failed evaluations), ranked worst.
    pub fn non_finite_evaluations(&self) -> u64 {
        self.non_finite
    }
    /// Times C had lost positive definiteness at a decomposition and was repaired by adding its
    /// previous smallest eigenvalue to the diagonal (as pycma does). Zero in a healthy run.
    pub fn covariance_repairs(&self) -> u64 {
        self.repairs
    }
    /// Generation of the last eigendecomposition of C (the sampling basis in use).
    pub fn eigen_generation(&self) -> u64 {
        self.eigen_generation
    }
    /// Best candidate told so far and its fitness (+∞ before any finite one).
    pub fn best(&self) -> (&[f64], f64) {
        (&self.best_x, self.best_f)
    }
    /// Axis ratio `max D / min D`.
    pub fn axis_ratio(&self) -> f64 {
        let (mut lo, mut hi) = (f64::INFINITY, 0.0_f64);
        for &v in &self.d {
            lo = lo.min(v);
            hi = hi.max(v);
        }
        hi / lo
    }
    /// The reason to stop, once one holds.
    pub fn should_stop(&self) -> Option<Termination> {
        self.termination
    }

    fn phenotype(&self, k: usize, g: f64) -> f64 {
        phenotype(self.config.bound_handling, g, self.lower[k], self.upper[k])
    }

    fn ensure_work(&mut self) {
        let (n, l) = (self.params.n, self.params.lambda);
        if self.work.z.len() != n * l {
            self.work.z = vec![0.0; n * l];
            self.work.y = vec![0.0; n * l];
            self.work.y_scaled = vec![0.0; n * l];
            self.work.x = vec![0.0; self.n_full * l];
            self.work.order = (0..l).collect();
            let cap = self.stagnation_window() as usize + 1;
            let k = self.stagnation_k();
            for w in &mut self.work.windows {
                w.values = Vec::with_capacity(k + 1);
            }
            self.work.windows_valid = false;
            // The histories grow to `cap` entries: reserve now, not during `tell`.
            for h in [&mut self.best_history, &mut self.median_history] {
                h.reserve(cap.saturating_sub(h.len()));
            }
            self.work.tmp = vec![0.0; n];
            self.work.tmp2 = vec![0.0; n];
            self.work.tmp3 = vec![0.0; n];
        }
    }

    /// Draws a generation of λ candidates (\[Hansen2016\] eq. (38)-(40)):
    /// `zₖ ~ N(0, I)`, `yₖ = B·D·zₖ`, `xₖ = m + σ·yₖ`, then bounds and fixed values applied.
    /// Read them with [`Self::candidates`]. Asking again before telling discards the pending
    /// generation. Allocation-free after the first call.
    pub fn ask<R: Rng + ?Sized>(&mut self, rng: &mut R) -> Generation {
        self.ensure_work();
        let (n, l) = (self.params.n, self.params.lambda);
        for v in self.work.z.iter_mut() {
            *v = rng.sample(StandardNormal);
        }
        // Y = (B·D)·Z (candidates are columns of the n×λ matrices).
        gemm(
            &mut self.work.y,
            &self.bd,
            &self.work.z,
            n,
            n,
            l,
            false,
            false,
        );
        for k in 0..l {
            let y = &self.work.y[k * n..(k + 1) * n];
            let x = &mut self.work.x[k * self.n_full..(k + 1) * self.n_full];
            x.copy_from_slice(&self.template);
            for (kk, &i) in self.free.iter().enumerate() {
                let g = self.mean[kk] + self.sigma * y[kk];
                x[i] = phenotype(
                    self.config.bound_handling,
                    g,
                    self.lower[kk],
                    self.upper[kk],
                );
            }
        }
        let id = rng.next_u64();
        self.pending = Some(id);
        Generation {
            id,
            number: self.generation,
        }
    }

    /// The candidates of the pending generation: λ rows of the full dimension, row-major.
    pub fn candidates(&self) -> &[f64] {
        &self.work.x
    }

    /// Candidate `k` of the pending generation.
    pub fn candidate(&self, k: usize) -> &[f64] {
        &self.work.x[k * self.n_full..(k + 1) * self.n_full]
    }

    /// Updates the distribution from the fitness of the pending generation (lower is better;
    /// NaN or ±∞ counts as a failed evaluation and ranks worst). \[Hansen2016\] eq. (41)-(47) with
    /// active weights; the eigendecomposition is refreshed every `params().eigen_gap` generations.
    pub fn tell(&mut self, token: Generation, fitness: &[f64]) -> Result<(), Error> {
        if self.pending != Some(token.id) {
            return Err(Error::WrongToken {
                pending: self.pending.is_some(),
                generation: token.number,
            });
        }
        let p = &self.params;
        let (n, l) = (p.n, p.lambda);
        if fitness.len() != l {
            return Err(Error::DimensionMismatch {
                what: "fitness",
                expected: l,
                got: fitness.len(),
            });
        }
        self.pending = None;
        let key = |f: f64| if f.is_finite() { f } else { f64::INFINITY };
        let order = &mut self.work.order;
        for (i, o) in order.iter_mut().enumerate() {
            *o = i;
        }
        // Stable: ties keep candidate order.
        order.sort_by(|&a, &b| key(fitness[a]).total_cmp(&key(fitness[b])));
        self.non_finite += fitness.iter().filter(|f| !f.is_finite()).count() as u64;
        self.evaluations += l as u64;
        self.generation += 1;
        let gen_best = key(fitness[order[0]]);
        if gen_best < self.best_f {
            self.best_f = gen_best;
            let k = order[0];
            self.best_x
                .copy_from_slice(&self.work.x[k * self.n_full..(k + 1) * self.n_full]);
        }
        let gen_median = key(fitness[order[l / 2]]);
        let worst = key(fitness[order[l - 1]]);
        self.last_range = worst - gen_best;

        // ⟨y⟩_w = Σ_{i≤μ} wᵢ y_{i:λ}, eq. (41).
        let yw = &mut self.work.tmp;
        yw.fill(0.0);
        for (&k, &w) in order.iter().zip(&p.weights).take(p.mu) {
            let y = &self.work.y[k * n..(k + 1) * n];
            for (a, &b) in yw.iter_mut().zip(y) {
                *a += w * b;
            }
        }
        // m ← m + c_m σ ⟨y⟩_w, eq. (42).
        for (m, &y) in self.mean.iter_mut().zip(yw.iter()) {
            *m += p.c_m * self.sigma * y;
        }
        // p_σ ← (1 − c_σ) p_σ + √(c_σ(2 − c_σ)μ_eff) C^{-1/2} ⟨y⟩_w, eq. (43). Every yₖ was
        // drawn as B·D·zₖ from the decomposition C^{-1/2} = B·D⁻¹·Bᵀ comes from, so
        // C^{-1/2} ⟨y⟩_w = B·Σ wᵢ z_{i:λ}: one matrix-vector product, no C^{-1/2} matrix.
        let z_mean = &mut self.work.tmp3;
        z_mean.fill(0.0);
        for (&k, &w) in order.iter().zip(&p.weights).take(p.mu) {
            let z = &self.work.z[k * n..(k + 1) * n];
            for (a, &b) in z_mean.iter_mut().zip(z) {
                *a += w * b;
            }
        }
        let zw = &mut self.work.tmp2;
        mat_vec(&self.b, n, z_mean, zw);
        let cs = (p.c_sigma * (2.0 - p.c_sigma) * p.mu_eff).sqrt();
        for (ps, &z) in self.p_sigma.iter_mut().zip(zw.iter()) {
            *ps = (1.0 - p.c_sigma) * *ps + cs * z;
        }
        let ps_norm = self.p_sigma.iter().map(|v| v * v).sum::<f64>().sqrt();
        // h_σ (the stall of the rank-one path while ‖p_σ‖ is large), below eq. (45).
        let g = self.generation as f64;
        let h_sigma = ps_norm / (1.0 - (1.0 - p.c_sigma).powf(2.0 * g)).sqrt()
            < (1.4 + 2.0 / (n as f64 + 1.0)) * p.chi_n;
        let h = if h_sigma { 1.0 } else { 0.0 };
        // p_c ← (1 − c_c) p_c + h_σ √(c_c(2 − c_c)μ_eff) ⟨y⟩_w, eq. (45).
        let cc = (p.c_c * (2.0 - p.c_c) * p.mu_eff).sqrt();
        for (pc, &y) in self.p_c.iter_mut().zip(yw.iter()) {
            *pc = (1.0 - p.c_c) * *pc + h * cc * y;
        }
        // C ← (1 + c₁δ(h_σ) − c₁ − c_μ Σwⱼ) C + c₁ p_c p_cᵀ + c_μ Σ wᵢ° yᵢ yᵢᵀ, eq. (47),
        // with wᵢ° = wᵢ · (1 if wᵢ ≥ 0 else n / ‖C^{-1/2} y_{i:λ}‖²), eq. (46).
        let delta = (1.0 - h) * p.c_c * (2.0 - p.c_c);
        let wsum: f64 = p.weights.iter().sum();
        let decay = 1.0 + p.c_1 * delta - p.c_1 - p.c_mu * wsum;
        for v in self.cov.iter_mut() {
            *v *= decay;
        }
        rank_one(&mut self.cov, n, p.c_1, &self.p_c);
        // Rank-μ part as one product C += (Y·diag(c_μ wᵢ°))·Yᵀ. For the negative weights,
        // ‖C^{-1/2} yₖ‖ = ‖B zₖ‖ = ‖zₖ‖, since yₖ = B·D·zₖ was sampled from the same
        // decomposition that C^{-1/2} comes from.
        let yw_scaled = &mut self.work.y_scaled;
        for (&k, &w) in order.iter().zip(&p.weights) {
            let col = &mut yw_scaled[k * n..(k + 1) * n];
            let y = &self.work.y[k * n..(k + 1) * n];
            let w_circ = if w >= 0.0 {
                w
            } else {
                let z = &self.work.z[k * n..(k + 1) * n];
                let norm2 = z.iter().map(|v| v * v).sum::<f64>();
                w * n as f64 / norm2
            };
            for (c, &v) in col.iter_mut().zip(y) {
                *c = p.c_mu * w_circ * v;
            }
        }
        gemm(&mut self.cov, yw_scaled, &self.work.y, n, l, n, true, true);
        // The products above round the two triangles differently; C stays exactly symmetric
        // between decompositions too.
        symmetrize(&mut self.cov, n);
        // σ ← σ exp((c_σ/d_σ)(‖p_σ‖/E‖N(0,I)‖ − 1)), eq. (44); the exponent capped at 1 as in
        // pycma, so one generation changes σ by at most a factor e.
        let expo = (p.c_sigma / p.d_sigma) * (ps_norm / p.chi_n - 1.0);
        self.sigma *= expo.min(1.0).exp();

        if self.generation - self.eigen_generation >= self.params.eigen_gap {
            self.decompose_positive_definite()?;
        }
        self.record_history(gen_best, gen_median);
        self.termination = self.check_termination(fitness);
        Ok(())
    }

    fn record_history(&mut self, best: f64, median: f64) {
        let window = self.stagnation_window() as usize;
        let cap = window + 1;
        let k = self.stagnation_k();
        // The windows are kept only where the Stagnation criterion looks at them.
        let track = window >= 10;
        let w = &mut self.work;
        let valid = track && w.windows_valid;
        let [best_old, best_recent, median_old, median_recent] = &mut w.windows;
        for (h, v, old, recent) in [
            (&mut self.best_history, best, best_old, best_recent),
            (&mut self.median_history, median, median_old, median_recent),
        ] {
            if h.len() == cap {
                // Sliding by one: the oldest entry leaves the first k and entry k joins them;
                // entry cap − k leaves the last k and the new value joins them.
                if valid {
                    old.replace(h[0], h[k]);
                    recent.replace(h[cap - k], v);
                }
                h.pop_front();
            }
            h.push_back(v);
        }
        let full = self.best_history.len() == cap;
        if track && full && !valid {
            w.windows[0].fill(self.best_history.iter().take(k));
            w.windows[1].fill(self.best_history.iter().skip(cap - k));
            w.windows[2].fill(self.median_history.iter().take(k));
            w.windows[3].fill(self.median_history.iter().skip(cap - k));
        }
        w.windows_valid = track && full;
    }

    /// Entries at each end of the history compared by the Stagnation criterion.
    fn stagnation_k(&self) -> usize {
        (0.2 * self.stagnation_window() as f64).ceil() as usize
    }

    fn stagnation_window(&self) -> u64 {
        let n = self.params.n as f64;
        self.config
            .stop
            .tol_stagnation
            .unwrap_or((100.0 + 100.0 * n.powf(1.5) / self.params.lambda as f64) as u64)
    }

    /// [`Self::decompose`], and if C has lost positive definiteness (rounding, or negative
    /// updates normalised by a sampling basis several generations old), pycma's repair
    /// (`GaussFullSampler._decompose_C`): the smallest previous eigenvalue is added to C's
    /// diagonal and C decomposed again.
    fn decompose_positive_definite(&mut self) -> Result<(), Error> {
        let old_min = self.d.iter().copied().fold(f64::INFINITY, f64::min);
        let n = self.params.n;
        for _ in 0..4 {
            let min_ev = self.decompose()?;
            if min_ev > 0.0 {
                return Ok(());
            }
            let shift = (old_min * old_min).max(-2.0 * min_ev);
            for i in 0..n {
                self.cov[i * n + i] += shift;
            }
            self.repairs += 1;
        }
        Err(Error::Eigen)
    }

    /// Eigendecomposition of C (symmetrised first): B, D and B·D. Small C (n ≤
    /// [`eigen::SMALL_MAX`]) goes to this crate's tridiagonal QL solver, larger to faer's.
    /// Returns the smallest eigenvalue before flooring.
    fn decompose(&mut self) -> Result<f64, Error> {
        let n = self.params.n;
        symmetrize(&mut self.cov, n);
        // Eigenvalues go to `d` first, their square roots replace them below.
        if n <= eigen::SMALL_MAX {
            let w = &mut self.work;
            if w.eig_work.len() != n * n {
                w.eig_work = vec![0.0; n * n];
                w.eig_off = vec![0.0; n];
            }
            if !eigen::decompose(
                &self.cov,
                n,
                &mut self.b,
                &mut self.d,
                &mut w.eig_work,
                &mut w.eig_off,
            ) {
                return Err(Error::Eigen);
            }
        } else {
            self.faer_decompose()?;
        }
        let max_ev = self.d.iter().copied().fold(0.0_f64, f64::max);
        let min_ev = self.d.iter().copied().fold(f64::INFINITY, f64::min);
        for i in 0..n {
            // Eigenvalues below rounding of the largest are floored: C stays positive definite.
            let ev = self.d[i].max(max_ev * 1e-300).max(f64::MIN_POSITIVE);
            self.d[i] = ev.sqrt();
            for r in 0..n {
                self.bd[i * n + r] = self.b[i * n + r] * self.d[i];
            }
        }
        self.eigen_generation = self.generation;
        Ok(min_ev)
    }

    /// faer's self-adjoint eigendecomposition of `cov` into `b` (vectors) and `d` (values).
    fn faer_decompose(&mut self) -> Result<(), Error> {
        let n = self.params.n;
        let params: Spec<SelfAdjointEvdParams, f64> = Default::default();
        let w = &mut self.work;
        if w.evd_buf.is_none() {
            w.evd_buf = Some(MemBuffer::new(self_adjoint_evd_scratch::<f64>(
                n,
                ComputeEigenvectors::Yes,
                Par::Seq,
                params,
            )));
            w.evd_u = Some(Mat::zeros(n, n));
            w.evd_s = Some(Diag::zeros(n));
        }
        let (Some(buf), Some(u), Some(s)) =
            (w.evd_buf.as_mut(), w.evd_u.as_mut(), w.evd_s.as_mut())
        else {
            return Err(Error::Eigen);
        };
        let a = MatRef::from_column_major_slice(&self.cov, n, n);
        self_adjoint_evd(
            a,
            s.as_mut(),
            Some(u.as_mut()),
            Par::Seq,
            MemStack::new(buf),
            params,
        )
        .map_err(|_| Error::Eigen)?;
        let s = s.as_ref().column_vector();
        for i in 0..n {
            self.d[i] = s[i];
            for r in 0..n {
                self.b[i * n + r] = u[(r, i)];
            }
        }
        Ok(())
    }

    fn check_termination(&mut self, fitness: &[f64]) -> Option<Termination> {
        let s = &self.config.stop;
        let p = &self.params;
        let n = p.n;
        if let Some(t) = s.target_f {
            if self.best_f <= t {
                return Some(Termination::TargetF);
            }
        }
        if let Some(m) = s.max_evaluations {
            if self.evaluations >= m {
                return Some(Termination::MaxEvaluations);
            }
        }
        if let Some(m) = s.max_generations {
            if self.generation >= m {
                return Some(Termination::MaxGenerations);
            }
        }
        // pycma keeps `10 + 30n/λ` best values at most, so ⌊·⌋ of them (the tutorial writes ⌈·⌉).
        let hist_len = 10 + (30.0 * n as f64 / p.lambda as f64).floor() as usize;
        let recent = self.best_history.iter().rev().take(hist_len);
        let (lo, hi) = recent.fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &v| {
            (a.min(v), b.max(v))
        });
        let full_history = self.best_history.len() >= hist_len;
        if let Some(tol) = s.tol_fun {
            let all_finite = fitness.iter().all(|f| f.is_finite());
            if full_history && all_finite && hi - lo < tol && self.last_range < tol {
                return Some(Termination::TolFun);
            }
        }
        if let Some(tol) = s.tol_hist_fun {
            if full_history && hi - lo < tol {
                return Some(Termination::TolHistFun);
            }
        }
        if let Some(tol) = s.tol_x {
            let small = (0..n).all(|i| {
                self.sigma * self.cov[i * n + i].sqrt() < tol
                    && self.sigma * self.p_c[i].abs() < tol
            });
            if small {
                return Some(Termination::TolX);
            }
        }
        let max_d = self.d.iter().copied().fold(0.0_f64, f64::max);
        if let Some(tol) = s.tol_up_sigma {
            if self.sigma / self.sigma0 > tol * max_d {
                return Some(Termination::TolUpSigma);
            }
        }
        if let Some(tol) = s.tol_condition {
            let min_d = self.d.iter().copied().fold(f64::INFINITY, f64::min);
            if (max_d / min_d).powi(2) > tol {
                return Some(Termination::ConditionCov);
            }
        }
        let window = self.stagnation_window() as usize;
        if self.best_history.len() > window && window >= 10 {
            // Kept sorted by `record_history`: the medians are single lookups.
            let w = &self.work.windows;
            let stuck = self.work.windows_valid
                && w[1].median() >= w[0].median()
                && w[3].median() >= w[2].median();
            if stuck {
                return Some(Termination::Stagnation);
            }
        }
        if s.no_effect {
            let i = (self.generation as usize) % n;
            let axis_no_effect = (0..n).all(|r| {
                let m = self.mean[r];
                m + 0.1 * self.sigma * self.bd[i * n + r] == m
            });
            if axis_no_effect {
                return Some(Termination::NoEffectAxis);
            }
            let coord_no_effect = (0..n).any(|r| {
                let m = self.mean[r];
                m + 0.2 * self.sigma * self.cov[r * n + r].sqrt() == m
            });
            if coord_no_effect {
                return Some(Termination::NoEffectCoord);
            }
        }
        None
    }
}

/// A multiset of f64 kept sorted (by `total_cmp`), for sliding medians without allocation.
#[derive(Clone, Debug, Default)]
struct SortedWindow {
    values: Vec<f64>,
}

impl SortedWindow {
    fn fill<'a>(&mut self, values: impl Iterator<Item = &'a f64>) {
        self.values.clear();
        self.values.extend(values);
        self.values.sort_by(f64::total_cmp);
    }

    /// Replaces one copy of `out` (which must be present) by `into`.
    fn replace(&mut self, out: f64, into: f64) {
        let i = self
            .values
            .partition_point(|v| v.total_cmp(&out) == std::cmp::Ordering::Less);
        let j = self
            .values
            .partition_point(|v| v.total_cmp(&into) == std::cmp::Ordering::Less);
        // Shift the block between the two positions by one instead of a remove and an insert.
        if j > i {
            self.values.copy_within(i + 1..j, i);
            self.values[j - 1] = into;
        } else {
            self.values.copy_within(j..i, j + 1);
            self.values[j] = into;
        }
    }

    /// The median (upper of the two middle values for an even count), as `select_nth(len / 2)`.
    fn median(&self) -> f64 {
        self.values[self.values.len() / 2]
    }
}

/// Below this dimension plain loops beat faer's blocked product (measured by
/// `benches/cmaes_speed.rs`).
const GEMM_MIN_DIM: usize = 24;

/// `out (+)= A·B` or `A·Bᵀ` (`transpose_b`), column-major: `A` is m×k, `B` is k×p (or p×k),
/// `out` m×p; `add` accumulates instead of overwriting.
#[allow(clippy::too_many_arguments)]
fn gemm(
    out: &mut [f64],
    a: &[f64],
    b: &[f64],
    m: usize,
    k: usize,
    p: usize,
    transpose_b: bool,
    add: bool,
) {
    if m >= GEMM_MIN_DIM {
        let rhs = if transpose_b {
            MatRef::from_column_major_slice(b, p, k).transpose()
        } else {
            MatRef::from_column_major_slice(b, k, p)
        };
        faer::linalg::matmul::matmul(
            faer::MatMut::from_column_major_slice_mut(out, m, p),
            if add {
                faer::Accum::Add
            } else {
                faer::Accum::Replace
            },
            MatRef::from_column_major_slice(a, m, k),
            rhs,
            1.0,
            Par::Seq,
        );
        return;
    }
    #[cfg(target_arch = "x86_64")]
    if std::arch::is_x86_feature_detected!("avx2") {
        // SAFETY: the CPU supports AVX2, checked just above.
        unsafe { small_gemm_avx2(out, a, b, m, k, p, transpose_b, add) };
        return;
    }
    small_gemm(out, a, b, m, k, p, transpose_b, add);
}

/// [`small_gemm`] compiled for AVX2: the same operations in the same order, so bit-identical.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
#[allow(clippy::too_many_arguments)]
fn small_gemm_avx2(
    out: &mut [f64],
    a: &[f64],
    b: &[f64],
    m: usize,
    k: usize,
    p: usize,
    transpose_b: bool,
    add: bool,
) {
    small_gemm(out, a, b, m, k, p, transpose_b, add);
}

/// [`gemm`] by plain loops (column `j` of `out` accumulates `A[:, l]·B[l, j]`).
#[inline(always)]
#[allow(clippy::too_many_arguments)]
fn small_gemm(
    out: &mut [f64],
    a: &[f64],
    b: &[f64],
    m: usize,
    k: usize,
    p: usize,
    transpose_b: bool,
    add: bool,
) {
    if !add {
        out.fill(0.0);
    }
    for j in 0..p {
        let col = &mut out[j * m..(j + 1) * m];
        for l in 0..k {
            let blj = if transpose_b {
                b[l * p + j]
            } else {
                b[j * k + l]
            };
            if blj == 0.0 {
                continue;
            }
            for (o, &ail) in col.iter_mut().zip(&a[l * m..(l + 1) * m]) {
                *o += ail * blj;
            }
        }
    }
}

/// The candidate handed out for genotype coordinate `g` with bounds `[lo, hi]`.
#[inline]
fn phenotype(handling: BoundHandling, g: f64, lo: f64, hi: f64) -> f64 {
    match handling {
        BoundHandling::Transform => transform(g, lo, hi),
        BoundHandling::Penalty => g,
    }
}

/// `out = A·v` for a column-major n×n `A`.
fn mat_vec(a: &[f64], n: usize, v: &[f64], out: &mut [f64]) {
    out.fill(0.0);
    for (j, &vj) in v.iter().enumerate() {
        for (o, &aij) in out.iter_mut().zip(&a[j * n..(j + 1) * n]) {
            *o += aij * vj;
        }
    }
}

/// Averages the two triangles of the n×n `c`, so that it is exactly symmetric.
fn symmetrize(c: &mut [f64], n: usize) {
    for i in 0..n {
        for j in 0..i {
            let v = 0.5 * (c[i * n + j] + c[j * n + i]);
            c[i * n + j] = v;
            c[j * n + i] = v;
        }
    }
}

/// `C += w·v·vᵀ`.
fn rank_one(c: &mut [f64], n: usize, w: f64, v: &[f64]) {
    for (j, &vj) in v.iter().enumerate() {
        let f = w * vj;
        for (cij, &vi) in c[j * n..(j + 1) * n].iter_mut().zip(v) {
            *cij += f * vi;
        }
    }
}

#[cfg(test)]
mod window_tests {
    use super::SortedWindow;
    use proptest::prelude::*;

    proptest! {
        /// Sliding a window over a sequence by `replace` keeps exactly the sorted window, and
        /// its median is `select_nth_unstable(len / 2)`'s.
        #[test]
        fn sliding_replace_matches_sorting(
            seq in proptest::collection::vec(prop_oneof![
                -5i32..5, // many ties
                Just(i32::MAX),
            ], 8..80),
            k in 1usize..8,
        ) {
            let seq: Vec<f64> = seq.iter().map(|&v| if v == i32::MAX { f64::INFINITY } else { f64::from(v) * 0.5 }).collect();
            let mut w = SortedWindow::default();
            w.fill(seq[..k].iter());
            for start in 1..=seq.len() - k {
                w.replace(seq[start - 1], seq[start + k - 1]);
                let mut want = seq[start..start + k].to_vec();
                want.sort_by(f64::total_cmp);
                prop_assert_eq!(&w.values, &want);
                let mut sel = seq[start..start + k].to_vec();
                let mid = sel.len() / 2;
                prop_assert_eq!(w.median(), *sel.select_nth_unstable_by(mid, f64::total_cmp).1);
            }
        }
    }
}

#[cfg(test)]
mod repair_tests {
    #![allow(clippy::unwrap_used)]
    use super::*;

    /// A C that has lost positive definiteness (one eigenvalue −0.5) is repaired at the next
    /// decomposition as pycma does it: the smallest previous eigenvalue (here 1) is added to the
    /// diagonal, which leaves the eigenvectors and shifts every eigenvalue by 1.
    #[test]
    fn a_covariance_that_lost_positive_definiteness_is_repaired() {
        let mut es = Cmaes::new(&CmaesConfig::default(), &[0.0; 3], 1.0).unwrap();
        // C = Q·diag(2, 1, −0.5)·Qᵀ for a rotation Q about z by 0.3 rad.
        let (s, c) = 0.3f64.sin_cos();
        let q = [c, s, 0.0, -s, c, 0.0, 0.0, 0.0, 1.0]; // columns
        let ev = [2.0, 1.0, -0.5];
        for i in 0..3 {
            for j in 0..3 {
                es.cov[j * 3 + i] = (0..3).map(|k| q[k * 3 + i] * ev[k] * q[k * 3 + j]).sum();
            }
        }
        es.decompose_positive_definite().unwrap();
        assert_eq!(es.covariance_repairs(), 1);
        let mut got: Vec<f64> = es.d.iter().map(|d| d * d).collect();
        got.sort_by(f64::total_cmp);
        for (g, w) in got.iter().zip([0.5, 2.0, 3.0]) {
            assert!((g - w).abs() < 1e-12, "{got:?}");
        }
        // A healthy C is left alone.
        es.decompose_positive_definite().unwrap();
        assert_eq!(es.covariance_repairs(), 1);
    }
}
