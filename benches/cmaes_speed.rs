//! CMA-ES optimiser time per generation (ask + tell), objective excluded: the fitness values are
//! a fixed random permutation, so selection is neutral and the state stays stationary.
//! Eigendecompositions are included at the default lazy schedule (`Params::eigen_gap`).
//!
//! ```text
//! cargo bench --bench cmaes_speed
//! ```

#![allow(clippy::expect_used)] // bench setup: a failure should stop the bench

use std::hint::black_box;

use cmaes::{Cmaes, CmaesConfig};
use criterion::{Criterion, criterion_group, criterion_main};
use rand::SeedableRng;
use rand::seq::SliceRandom;
use rand_chacha::ChaCha8Rng;

fn bench(c: &mut Criterion) {
    let mut g = c.benchmark_group("cmaes_generation");
    // `u64::MAX`: C is never decomposed again, which isolates what the rest of a generation costs.
    for (n, gap) in [
        (10usize, None),
        (10, Some(u64::MAX)),
        (40, None),
        (100, None),
        (100, Some(10)),
        (100, Some(u64::MAX)),
    ] {
        // Neutral selection never converges; keep the run going whatever the criteria say.
        let config = CmaesConfig {
            eigen_interval: gap,
            stop: cmaes::StopConfig::without_tolerances(),
            ..Default::default()
        };
        let mut es = Cmaes::new(&config, &vec![0.0; n], 1.0).expect("valid");
        let mut rng = ChaCha8Rng::seed_from_u64(3);
        let lambda = es.population_size();
        let perms: Vec<Vec<f64>> = (0..64)
            .map(|_| {
                let mut v: Vec<f64> = (0..lambda).map(|i| i as f64).collect();
                v.shuffle(&mut rng);
                v
            })
            .collect();
        let mut i = 0;
        let label = match gap {
            None => format!("n={n}"),
            Some(u64::MAX) => format!("n={n}/eigen_never"),
            Some(k) => format!("n={n}/eigen_every_{k}"),
        };
        g.bench_function(label, |b| {
            b.iter(|| {
                let t = es.ask(&mut rng);
                i = (i + 1) % perms.len();
                es.tell(t, black_box(&perms[i])).expect("valid tell");
            })
        });
    }
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
