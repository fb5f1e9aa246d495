//! CMA-ES: the covariance matrix adaptation evolution strategy, (μ/μ_w, λ) with active
//! covariance update, for derivative-free minimisation of `f: ℝⁿ → ℝ`.
//!
//! The defaults follow \[Hansen2016\] (population size, recombination weights including the
//! negative ones of active CMA, learning rates, the h_σ stall) and, where pycma 4.x departs from
//! it, pycma ([`Defaults::Pycma`]: step-size cumulation and damping, c_μ, IPOP's populations);
//! [`Defaults::Tutorial`] gives the tutorial's formulas. C is decomposed every
//! [`Params::eigen_gap`] generations, ten times the tutorial's interval. The caller owns the loop: [`Cmaes::ask`] draws a
//! generation from the caller's seeded RNG, [`Cmaes::tell`] takes its fitness values — so one
//! evaluation may be one physical experiment. Box bounds are kept by a smooth transformation
//! (no candidate ever leaves the box) or left to a caller-supplied penalty; variables can be
//! fixed; runs can be warm-started from a mean, σ and covariance; [`minimize`] and
//! [`minimize_with_restarts`] (IPOP, BIPOP) drive whole runs. Non-finite fitness values (a failed
//! throw) rank worst and are counted; they never end a run. The whole state is serde-serialisable.
//!
//! It knows nothing about robots: it sees `&[f64]` candidates and `f64` fitness values.
//!
//! ```
//! use cmaes::{CmaesConfig, minimize};
//! use rand::SeedableRng;
//! # fn main() -> Result<(), cmaes::Error> {
//! let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(1);
//! let mut config = CmaesConfig::default();
//! config.stop.target_f = Some(1e-10);
//! let sphere = |x: &[f64]| x.iter().map(|v| v * v).sum::<f64>();
//! let report = minimize(&config, &[3.0; 5], 2.0, &mut rng, sphere)?;
//! assert!(report.best_f < 1e-10);
//! # Ok(())
//! # }
//! ```
//!
//! # Features
//! - `rayon`: `minimize_parallel` evaluates each generation in parallel, bit-identical to the
//!   serial run.
//!
//! # References
//! - `[Hansen2016]` N. Hansen, *The CMA Evolution Strategy: A Tutorial*, arXiv:1604.00772 (2016);
//!   equation numbers are those of that text.
//! - `[Auger2005]` A. Auger, N. Hansen, *A restart CMA evolution strategy with increasing
//!   population size*, CEC 2005 (IPOP).
//! - `[Hansen2009]` N. Hansen, *Benchmarking a BI-population CMA-ES on the BBOB-2009 function
//!   testbed*, GECCO 2009 (BIPOP).

mod bounds;
mod config;
mod driver;
mod eigen;
mod error;
mod es;
mod params;
mod serde_f64;
pub mod test_functions;

pub use config::{BoundHandling, Bounds, CmaesConfig, MAX_POPULATION, StopConfig};
#[cfg(feature = "rayon")]
pub use driver::minimize_parallel;
pub use driver::{Report, Restarts, minimize, minimize_observed, minimize_with_restarts, run};
pub use error::Error;
pub use es::{Cmaes, Generation, GenerationInfo, Termination};
pub use params::{Defaults, Params};
