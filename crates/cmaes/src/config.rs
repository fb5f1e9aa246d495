//! Run configuration: population, active update, bounds, fixed variables, stopping.

use serde::{Deserialize, Serialize};

/// Largest population accepted (a population is held in memory, `λ × n` numbers, and evaluated
/// every generation). IPOP and BIPOP restarts grow the population up to this and no further.
pub const MAX_POPULATION: usize = 1 << 20;

use crate::error::Error;
use crate::params::Defaults;

/// How box bounds are enforced.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum BoundHandling {
    /// Every candidate handed out is mapped into the box by a smooth, piecewise linear-quadratic
    /// periodic transformation (in the manner of pycma's `BoundTransform`); the search
    /// distribution lives in the unbounded space. No candidate is ever outside the box.
    #[default]
    Transform,
    /// Candidates are handed out as sampled; the caller adds a penalty for leaving the box to the
    /// fitness (the paper's Eq. 10 approach; see [`Bounds::penalty`]).
    Penalty,
}

/// Box bounds `lower[i] ≤ x[i] ≤ upper[i]`; `±∞` leaves a side open.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Bounds {
    /// Lower bounds, length n (`-inf`, written as the string "-inf", leaves a side open).
    #[serde(with = "crate::serde_f64::seq")]
    pub lower: Vec<f64>,
    /// Upper bounds, length n (`inf`, written as "inf", leaves a side open).
    #[serde(with = "crate::serde_f64::seq")]
    pub upper: Vec<f64>,
}

impl Bounds {
    /// Weighted absolute distance of `x` outside the box, `Σ αᵢ·dist(xᵢ, [lᵢ, uᵢ])`
    /// (the paper's Eq. 10 penalty); `weights` of length n.
    pub fn penalty(&self, x: &[f64], weights: &[f64]) -> f64 {
        x.iter()
            .zip(&self.lower)
            .zip(&self.upper)
            .zip(weights)
            .map(|(((&v, &lo), &hi), &w)| w * ((lo - v).max(0.0) + (v - hi).max(0.0)))
            .sum()
    }
}

/// When to stop; each criterion with its pycma / tutorial meaning. `None` disables one.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct StopConfig {
    /// Stop once this many objective evaluations were told. Default: none.
    pub max_evaluations: Option<u64>,
    /// Stop after this many generations. Default: none.
    pub max_generations: Option<u64>,
    /// Stop once a fitness ≤ this value was told. Default: none.
    pub target_f: Option<f64>,
    /// TolFun: the range of the best fitness over the last `10 + ⌊30n/λ⌋` generations and of all
    /// fitness values of the current generation is below this. Default: 1e-11.
    pub tol_fun: Option<f64>,
    /// TolHistFun: the range of the best fitness over that history is below this. Default: 1e-12.
    pub tol_hist_fun: Option<f64>,
    /// TolX: every standard deviation `σ·√Cᵢᵢ` and every `σ·|p_c,i|` is below this (a length in
    /// x units, not a variance). Default: 1e-11.
    pub tol_x: Option<f64>,
    /// TolUpSigma: `σ/σ₀ > tol_up_sigma·√λ_max(C)`, a sign of a diverging or badly scaled
    /// problem. Default: 1e20.
    pub tol_up_sigma: Option<f64>,
    /// Stagnation: over the last `tol_stagnation` generations (at least), the medians of the best
    /// and of the median fitness in the most recent 20% are no better than in the oldest 20%.
    /// Default: `100 + 100·n^1.5/λ` generations (pycma's).
    pub tol_stagnation: Option<u64>,
    /// ConditionCov: the condition number of C exceeds this. Default: 1e14.
    pub tol_condition: Option<f64>,
    /// NoEffectAxis / NoEffectCoord: stop when adding 0.1σ along a principal axis, or 0.2σ·√Cᵢᵢ
    /// to a coordinate, leaves the mean unchanged. Default: true.
    pub no_effect: bool,
}

impl Default for StopConfig {
    fn default() -> Self {
        StopConfig {
            max_evaluations: None,
            max_generations: None,
            target_f: None,
            tol_fun: Some(1e-11),
            tol_hist_fun: Some(1e-12),
            tol_x: Some(1e-11),
            tol_up_sigma: Some(1e20),
            tol_stagnation: None,
            tol_condition: Some(1e14),
            no_effect: true,
        }
    }
}

impl StopConfig {
    /// The default with every convergence tolerance off (TolFun, TolHistFun, TolX, TolUpSigma,
    /// ConditionCov, NoEffectAxis/NoEffectCoord): a run then ends only by the budgets, the target
    /// or Stagnation. For benchmarks and for callers that decide convergence themselves.
    pub fn without_tolerances() -> StopConfig {
        StopConfig {
            tol_fun: None,
            tol_hist_fun: None,
            tol_x: None,
            tol_up_sigma: None,
            tol_condition: None,
            no_effect: false,
            ..StopConfig::default()
        }
    }
}

/// Configuration of one CMA-ES run. The defaults are \[Hansen2016\]'s with pycma 4.x's
/// departures from it ([`Defaults`]).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct CmaesConfig {
    /// Population size λ. Default: `4 + ⌊3 ln n⌋` (\[Hansen2016\] eq. (48)).
    pub population_size: Option<usize>,
    /// Active CMA: negative recombination weights for the worst λ−μ candidates in the covariance
    /// update (\[Hansen2016\] eq. (53), (46)). Default: true, as in pycma.
    pub active: bool,
    /// Per-coordinate initial standard deviations as multiples of σ₀ (C₀ = diag(scalingᵢ²)).
    /// Default: none (all 1).
    pub sigma_scaling: Option<Vec<f64>>,
    /// Box bounds. Default: none.
    pub bounds: Option<Bounds>,
    /// How bounds are enforced. Default: [`BoundHandling::Transform`].
    pub bound_handling: BoundHandling,
    /// Variables held at a value: `(index, value)` pairs. The search runs over the others.
    /// Default: none.
    pub fixed: Vec<(usize, f64)>,
    /// Generations between eigendecompositions of C. Default: none, meaning
    /// `max(1, ⌊1/(n·(c₁ + c_μ))⌋)`: ten times the interval of \[Hansen2016\] App. B.2 (which pycma
    /// uses), twice that of Hansen's `purecma.py` and the `cmaes` crate 0.2.2. That is 2, 3, 5 and
    /// 11 generations at n = 10, 20, 40 and 100 with the default λ, and every generation once
    /// λ is large (IPOP restarts). Between decompositions C is still updated every generation;
    /// only the sampling basis B·D is older. `Some(1)` decomposes every generation.
    /// The crate README shows what the interval costs in evaluations and gains in time.
    pub eigen_interval: Option<u64>,
    /// Whose step-size control: [`Defaults::Pycma`] (default) or \[Hansen2016\]'s
    /// [`Defaults::Tutorial`].
    pub defaults: Defaults,
    /// Stopping criteria.
    pub stop: StopConfig,
}

impl Default for CmaesConfig {
    fn default() -> Self {
        CmaesConfig {
            population_size: None,
            active: true,
            sigma_scaling: None,
            bounds: None,
            bound_handling: BoundHandling::Transform,
            fixed: Vec::new(),
            eigen_interval: None,
            defaults: Defaults::Pycma,
            stop: StopConfig::default(),
        }
    }
}

impl CmaesConfig {
    /// Checks the configuration against a problem of dimension `n`.
    pub fn validate(&self, n: usize) -> Result<(), Error> {
        if n == 0 {
            return Err(Error::EmptyProblem);
        }
        if let Some(l) = self.population_size {
            if l < 2 {
                return Err(Error::InvalidConfig {
                    field: "population_size",
                    reason: "must be at least 2",
                });
            }
            if l > MAX_POPULATION {
                return Err(Error::InvalidConfig {
                    field: "population_size",
                    reason: "must be at most MAX_POPULATION (2^20)",
                });
            }
        }
        if let Some(s) = &self.sigma_scaling {
            check_len("sigma_scaling", s.len(), n)?;
            if s.iter().any(|v| !(v.is_finite() && *v > 0.0)) {
                return Err(Error::InvalidConfig {
                    field: "sigma_scaling",
                    reason: "entries must be finite and > 0",
                });
            }
        }
        if let Some(b) = &self.bounds {
            check_len("bounds.lower", b.lower.len(), n)?;
            check_len("bounds.upper", b.upper.len(), n)?;
            for (i, (&lo, &hi)) in b.lower.iter().zip(&b.upper).enumerate() {
                if lo.is_nan() || hi.is_nan() || lo >= hi {
                    return Err(Error::InvalidBounds {
                        index: i,
                        lower: lo,
                        upper: hi,
                    });
                }
            }
        }
        let mut seen = vec![false; n];
        for &(i, v) in &self.fixed {
            if i >= n || seen[i] {
                return Err(Error::InvalidConfig {
                    field: "fixed",
                    reason: "index out of range or repeated",
                });
            }
            seen[i] = true;
            if !v.is_finite() {
                return Err(Error::NonFinite {
                    what: "fixed value",
                    index: i,
                });
            }
            if let Some(b) = &self.bounds {
                if v < b.lower[i] || v > b.upper[i] {
                    return Err(Error::InvalidConfig {
                        field: "fixed",
                        reason: "a fixed value lies outside its bounds",
                    });
                }
            }
        }
        if self.eigen_interval == Some(0) {
            return Err(Error::InvalidConfig {
                field: "eigen_interval",
                reason: "must be at least 1",
            });
        }
        if self.fixed.len() == n {
            return Err(Error::EmptyProblem);
        }
        Ok(())
    }
}

fn check_len(what: &'static str, got: usize, expected: usize) -> Result<(), Error> {
    if got == expected {
        Ok(())
    } else {
        Err(Error::DimensionMismatch {
            what,
            expected,
            got,
        })
    }
}
