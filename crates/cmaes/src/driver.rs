//! Convenience drivers on top of ask/tell: one run, and IPOP / BIPOP restarts.

use rand::Rng;
use serde::{Deserialize, Serialize};

use crate::config::{CmaesConfig, MAX_POPULATION};
use crate::error::Error;
use crate::es::{Cmaes, GenerationInfo, Termination};

/// The outcome of a run (or of all restarts).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Report {
    /// Best candidate evaluated (full dimension).
    pub best_x: Vec<f64>,
    /// Its fitness.
    pub best_f: f64,
    /// Evaluations used.
    pub evaluations: u64,
    /// Generations run.
    pub generations: u64,
    /// Non-finite fitness values seen.
    pub non_finite: u64,
    /// Why the (last) run stopped.
    pub termination: Termination,
    /// Restarts performed (0 for a single run).
    pub restarts: u32,
}

/// Minimises `f` from `x0` with step size `sigma0`, until a stopping criterion of
/// `config.stop` holds. `f` sees full-dimension candidates. A run without any finite stopping
/// criterion would never end, so at least TolX or a budget must be set (the defaults are).
pub fn minimize<R, F>(
    config: &CmaesConfig,
    x0: &[f64],
    sigma0: f64,
    rng: &mut R,
    f: F,
) -> Result<Report, Error>
where
    R: Rng + ?Sized,
    F: FnMut(&[f64]) -> f64,
{
    minimize_observed(config, x0, sigma0, rng, f, |_| {})
}

/// [`minimize`] with an observer called after every generation.
pub fn minimize_observed<R, F, O>(
    config: &CmaesConfig,
    x0: &[f64],
    sigma0: f64,
    rng: &mut R,
    mut f: F,
    mut observer: O,
) -> Result<Report, Error>
where
    R: Rng + ?Sized,
    F: FnMut(&[f64]) -> f64,
    O: FnMut(&GenerationInfo),
{
    let mut es = Cmaes::new(config, x0, sigma0)?;
    run(&mut es, rng, &mut f, &mut observer)
}

/// [`minimize`] evaluating each generation's candidates in parallel (rayon). Candidates are drawn
/// sequentially and fitness values collected in candidate order, so the run is bit-identical to
/// the serial one whatever the thread count.
#[cfg(feature = "rayon")]
pub fn minimize_parallel<R, F>(
    config: &CmaesConfig,
    x0: &[f64],
    sigma0: f64,
    rng: &mut R,
    f: F,
) -> Result<Report, Error>
where
    R: Rng + ?Sized,
    F: Fn(&[f64]) -> f64 + Sync,
{
    use rayon::prelude::*;
    let mut es = Cmaes::new(config, x0, sigma0)?;
    let mut fitness = vec![0.0; es.population_size()];
    loop {
        let token = es.ask(rng);
        fitness
            .par_iter_mut()
            .enumerate()
            .for_each(|(k, fk)| *fk = f(es.candidate(k)));
        es.tell(token, &fitness)?;
        if let Some(termination) = es.should_stop() {
            return Ok(report(&es, termination));
        }
    }
}

fn report(es: &Cmaes, termination: Termination) -> Report {
    let (x, f) = es.best();
    Report {
        best_x: x.to_vec(),
        best_f: f,
        evaluations: es.evaluations(),
        generations: es.generation(),
        non_finite: es.non_finite_evaluations(),
        termination,
        restarts: 0,
    }
}

/// Runs `es` until it stops.
pub fn run<R, F, O>(
    es: &mut Cmaes,
    rng: &mut R,
    f: &mut F,
    observer: &mut O,
) -> Result<Report, Error>
where
    R: Rng + ?Sized,
    F: FnMut(&[f64]) -> f64,
    O: FnMut(&GenerationInfo),
{
    let mut fitness = vec![0.0; es.population_size()];
    loop {
        let token = es.ask(rng);
        for (k, fk) in fitness.iter_mut().enumerate() {
            *fk = f(es.candidate(k));
        }
        es.tell(token, &fitness)?;
        let best_f = fitness
            .iter()
            .copied()
            .filter(|v| v.is_finite())
            .fold(f64::INFINITY, f64::min);
        observer(&GenerationInfo {
            generation: es.generation(),
            evaluations: es.evaluations(),
            best_f,
            best_ever_f: es.best().1,
            sigma: es.sigma(),
            axis_ratio: es.axis_ratio(),
        });
        if let Some(termination) = es.should_stop() {
            return Ok(report(es, termination));
        }
    }
}

/// Restart strategies (\[Auger2005\] IPOP, \[Hansen2009\] BIPOP). Every restart starts from the
/// caller's `x0` and `σ0`.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Restarts {
    /// IPOP: each restart multiplies λ by `factor` (default 2). As in pycma's `fmin`, the
    /// unrounded default `4 + 3 ln n` is multiplied and then rounded down (10, 21, 43, 87, 174,
    /// … at n = 10), not the rounded λ (10, 20, 40, …).
    Ipop {
        /// Restarts after the first run.
        max_restarts: u32,
        /// λ multiplier per restart.
        factor: f64,
    },
    /// BIPOP: interleaves IPOP runs ("large" regime, λ doubling) with runs of small random λ
    /// and σ ("small" regime), always continuing the regime that has used fewer evaluations.
    Bipop {
        /// Restarts after the first run.
        max_restarts: u32,
    },
}

/// Minimises `f` with restarts. Stops at `config.stop.target_f` (if set), when the overall
/// `config.stop.max_evaluations` is used up, or after the last restart; returns the best overall.
pub fn minimize_with_restarts<R, F>(
    config: &CmaesConfig,
    x0: &[f64],
    sigma0: f64,
    restarts: Restarts,
    rng: &mut R,
    mut f: F,
) -> Result<Report, Error>
where
    R: Rng + ?Sized,
    F: FnMut(&[f64]) -> f64,
{
    let base = Cmaes::new(config, x0, sigma0)?;
    let lambda0 = base.population_size();
    // The population restarts grow from: the caller's λ, or the unrounded default (pycma's).
    let lambda_base = match config.population_size {
        Some(l) => l as f64,
        None => 4.0 + 3.0 * (base.params().n as f64).ln(),
    };
    let budget = config.stop.max_evaluations;
    let max_restarts = match restarts {
        Restarts::Ipop { max_restarts, .. } | Restarts::Bipop { max_restarts } => max_restarts,
    };
    let mut best: Option<Report> = None;
    let (mut used, mut used_large, mut used_small) = (0u64, 0u64, 0u64);
    let mut large_runs = 0u32;
    for r in 0..=max_restarts {
        let mut cfg = config.clone();
        let mut s0 = sigma0;
        let mut large = true;
        match restarts {
            Restarts::Ipop { factor, .. } => {
                cfg.population_size = Some(grown(lambda_base, factor, r));
            }
            Restarts::Bipop { .. } => {
                // First run and every large-regime run: λ = λ0·2^k.
                large = r == 0 || used_large <= used_small;
                if large {
                    cfg.population_size = Some(grown(lambda_base, 2.0, large_runs));
                    large_runs += 1;
                } else {
                    let lambda_large = grown(lambda_base, 2.0, large_runs.saturating_sub(1)) as f64;
                    let u: f64 = rng.random();
                    let lambda_s = (lambda0 as f64
                        * (0.5 * lambda_large / lambda0 as f64).powf(u * u))
                    .floor() as usize;
                    cfg.population_size = Some(lambda_s.max(lambda0));
                    s0 = sigma0 * 10f64.powf(-2.0 * rng.random::<f64>());
                }
            }
        }
        if let Some(b) = budget {
            cfg.stop.max_evaluations = Some(b.saturating_sub(used));
        }
        let mut rep = minimize(&cfg, x0, s0, rng, &mut f)?;
        used += rep.evaluations;
        if large {
            used_large += rep.evaluations;
        } else {
            used_small += rep.evaluations;
        }
        rep.restarts = r;
        let done = rep.termination == Termination::TargetF
            || rep.termination == Termination::MaxEvaluations;
        best = Some(match best {
            Some(mut b) if b.best_f <= rep.best_f => {
                b.evaluations = used;
                b.restarts = r;
                b.termination = rep.termination;
                b
            }
            _ => Report {
                evaluations: used,
                ..rep
            },
        });
        if done {
            break;
        }
    }
    best.ok_or(Error::EmptyProblem)
}

/// `⌊base·factor^k⌋`, at least 2 and at most [`MAX_POPULATION`].
fn grown(base: f64, factor: f64, k: u32) -> usize {
    let l = (base * factor.powf(f64::from(k))).floor();
    if l.is_nan() || l >= MAX_POPULATION as f64 {
        MAX_POPULATION
    } else {
        (l as usize).max(2)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn restart_populations_grow_to_the_cap_and_never_overflow() {
        // pycma's sequence at n = 10: the unrounded 4 + 3 ln 10 doubled, then rounded down.
        let base = 4.0 + 3.0 * 10f64.ln();
        let seq: Vec<usize> = (0..6).map(|k| grown(base, 2.0, k)).collect();
        assert_eq!(seq, [10, 21, 43, 87, 174, 349]);
        assert_eq!(grown(10.0, 2.0, 3), 80);
        // λ0·2^k past the cap, past usize, and past the shift width (after 64 BIPOP restarts).
        for k in [17, 40, 63, 64, 100, u32::MAX] {
            assert_eq!(grown(base, 2.0, k), MAX_POPULATION, "k = {k}");
        }
    }

    #[test]
    fn a_population_beyond_the_cap_is_refused() {
        let config = CmaesConfig {
            population_size: Some(MAX_POPULATION + 1),
            ..CmaesConfig::default()
        };
        assert!(matches!(
            Cmaes::new(&config, &[0.0, 0.0], 1.0),
            Err(Error::InvalidConfig {
                field: "population_size",
                ..
            })
        ));
    }
}
