//! CMA-ES quality against pycma's figures: median evaluations to reach f < 1e-8 from
//! x0 = 3·1, σ0 = 2, default λ, active weights, over 21 seeds (`CMAES_SEEDS=k` for k); and Rastrigin
//! 10-D with IPOP.
//!
//! ```text
//! cargo bench --bench cmaes_quality
//! ```
//! (`tools/cmaes_pycma.py` runs pycma with the same protocol.) With `CMAES_EIGEN_INTERVAL=k` in the
//! environment, the non-restart rows decompose C every k generations (the quality cost of a lazier
//! eigendecomposition). With `CMAES_RASTRIGIN_LAMBDAS=1` it also prints, per population size, how
//! often a single run on Rastrigin 10-D succeeds over 30 seeds: the stages of IPOP, for comparison
//! with `tools/cmaes_rastrigin_lambdas.py`.

#![allow(clippy::expect_used)] // bench setup: a failure should stop the bench

use cmaes::test_functions::{ellipsoid, rastrigin, rosenbrock, sphere};
use cmaes::{Cmaes, CmaesConfig, Restarts, minimize_with_restarts};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

/// An objective.
type Objective = fn(&[f64]) -> f64;

/// Evaluations at the end of the generation that first reaches f < 1e-8 (None: not reached).
fn evaluations_to_target(f: Objective, n: usize, seed: u64) -> Option<u64> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    // CMAES_EIGEN_INTERVAL=k decomposes C every k generations instead of the default schedule.
    let config = CmaesConfig {
        eigen_interval: std::env::var("CMAES_EIGEN_INTERVAL")
            .ok()
            .map(|v| v.parse().expect("CMAES_EIGEN_INTERVAL: a positive integer")),
        ..CmaesConfig::default()
    };
    let mut es = Cmaes::new(&config, &vec![3.0; n], 2.0).ok()?;
    let mut fit = vec![0.0; es.population_size()];
    while es.evaluations() < 1_000_000 {
        let g = es.ask(&mut rng);
        for (k, v) in fit.iter_mut().enumerate() {
            *v = f(es.candidate(k));
        }
        es.tell(g, &fit).ok()?;
        if fit.iter().any(|&v| v < 1e-8) {
            return Some(es.evaluations());
        }
        if es.should_stop().is_some() {
            return None;
        }
    }
    None
}

fn median(mut v: Vec<u64>) -> u64 {
    v.sort_unstable();
    v[v.len() / 2]
}

fn main() {
    // The protocol's 21 seeds; CMAES_SEEDS=k for more (the medians of Rosenbrock, whose runs
    // sometimes end in its local optimum, move by several per cent between seed sets).
    let seeds: u64 = std::env::var("CMAES_SEEDS")
        .ok()
        .map_or(21, |v| v.parse().expect("CMAES_SEEDS: a positive integer"));
    let anchors: [(&str, Objective, [u64; 3]); 3] = [
        ("sphere", sphere, [1480, 2808, 5280]),
        ("ellipsoid", ellipsoid, [4140, 13032, 48525]),
        ("rosenbrock", rosenbrock, [5390, 16848, 61815]),
    ];
    println!("median evaluations to f < 1e-8 over {seeds} seeds (pycma 4.6.0 over seeds 1-21)");
    println!(
        "{:<12} {:>4} {:>9} {:>9} {:>8} {:>6}",
        "f", "n", "throwkit", "pycma", "ratio", "fails"
    );
    for (name, f, pycma) in anchors {
        for (k, n) in [10usize, 20, 40].into_iter().enumerate() {
            let runs: Vec<Option<u64>> =
                (0..seeds).map(|s| evaluations_to_target(f, n, s)).collect();
            let fails = runs.iter().filter(|r| r.is_none()).count();
            let ok: Vec<u64> = runs.into_iter().flatten().collect();
            if ok.is_empty() {
                println!(
                    "{name:<12} {n:>4} {:>9} {:>9} {:>8} {fails:>6}",
                    "-", pycma[k], "-"
                );
                continue;
            }
            let m = median(ok);
            println!(
                "{name:<12} {n:>4} {m:>9} {:>9} {:>8.3} {fails:>6}",
                pycma[k],
                m as f64 / pycma[k] as f64
            );
        }
    }
    // Rastrigin 10-D with IPOP (pycma 4.6.0, seeds 1-21: 21/21, median 60,796; seeds 1-101:
    // see the README). CMAES_RASTRIGIN_SEEDS=k for another number of seeds.
    let rastrigin_seeds: u64 = std::env::var("CMAES_RASTRIGIN_SEEDS")
        .ok()
        .map_or(seeds, |v| {
            v.parse()
                .expect("CMAES_RASTRIGIN_SEEDS: a positive integer")
        });
    // CMAES_RASTRIGIN_EACH=1 prints every run's evaluations too (for a test of the whole
    // distribution against pycma's: tools/cmaes_ipop_compare.py).
    let each = std::env::var_os("CMAES_RASTRIGIN_EACH").is_some();
    let mut evals = Vec::new();
    let mut successes = 0;
    for seed in 0..rastrigin_seeds {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let mut config = CmaesConfig::default();
        config.stop.target_f = Some(1e-8);
        config.stop.max_evaluations = Some(2_000_000);
        let rep = minimize_with_restarts(
            &config,
            &[3.0; 10],
            2.0,
            Restarts::Ipop {
                max_restarts: 12,
                factor: 2.0,
            },
            &mut rng,
            rastrigin,
        )
        .expect("valid configuration");
        if rep.best_f < 1e-8 {
            successes += 1;
            evals.push(rep.evaluations);
        }
        if each {
            println!(
                "rastrigin-10 IPOP seed {seed}: {} evaluations, f {:e}",
                rep.evaluations, rep.best_f
            );
        }
    }
    evals.sort_unstable();
    let at = |q: f64| evals.get((q * (evals.len() as f64 - 1.0)).round() as usize);
    println!(
        "rastrigin-10 IPOP: {successes}/{rastrigin_seeds} successes, median {:?} evaluations, quartiles {:?} / {:?} (pycma: median 60796 over seeds 1-21, 63160 over seeds 1-400)",
        at(0.5).copied().unwrap_or(0),
        at(0.25).copied().unwrap_or(0),
        at(0.75).copied().unwrap_or(0),
    );
    if std::env::var_os("CMAES_RASTRIGIN_LAMBDAS").is_some() {
        rastrigin_by_population();
    }
}

/// Single runs on Rastrigin 10-D at each population size IPOP passes through (30 seeds each):
/// successes and mean evaluations of the successful and the failed runs.
fn rastrigin_by_population() {
    for lambda in [10usize, 21, 43, 87, 174, 349] {
        let (mut ok, mut failed) = (Vec::new(), Vec::new());
        for s in 0..30u64 {
            let mut config = CmaesConfig {
                population_size: Some(lambda),
                ..CmaesConfig::default()
            };
            config.stop.target_f = Some(1e-8);
            let mut rng = ChaCha8Rng::seed_from_u64(1000 + s);
            let r = cmaes::minimize(&config, &[3.0; 10], 2.0, &mut rng, rastrigin)
                .expect("valid configuration");
            if r.best_f < 1e-8 {
                &mut ok
            } else {
                &mut failed
            }
            .push(r.evaluations as f64);
        }
        let mean = |v: &[f64]| {
            if v.is_empty() {
                0.0
            } else {
                v.iter().sum::<f64>() / v.len() as f64
            }
        };
        let p = cmaes::Params::new(10, Some(lambda), true, cmaes::Defaults::default());
        println!(
            "rastrigin-10 λ = {lambda:3}: {:2}/30 single runs succeed; mean evaluations {:6.0} (successes), {:6.0} (failures); c_sigma {:.4}, d_sigma {:.4}, c_1 {:.5}, c_mu {:.5}",
            ok.len(),
            mean(&ok),
            mean(&failed),
            p.c_sigma,
            p.d_sigma,
            p.c_1,
            p.c_mu
        );
    }
}
