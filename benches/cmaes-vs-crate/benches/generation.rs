//! µs per CMA-ES generation on the sphere: this workspace's `cmaes` against the `cmaes` crate
//! 0.2.2 (crates.io), each with its default settings (population `4 + ⌊3 ln n⌋`, active weights,
//! its own eigendecomposition schedule and stopping rules). A generation is sampling, the
//! objective (`Σ xᵢ²`), and the update; a run that stops is rebuilt from its start outside the
//! timed part, so every timed generation is a working one.
//!
//! ```text
//! cd benches/cmaes-vs-crate && cargo bench
//! ```
//!
//! After criterion's figures it prints the ratio of the two from interleaved pairs (200
//! generations of one, then 200 of the other, 41 pairs, alternating which goes first), whose
//! median does not move with the machine's speed the way separate measurements do.
//! `CMAES_VS_PAIRS_ONLY=1` prints only those; `CMAES_VS_EIGEN_INTERVAL=k` runs throwkit's with
//! C decomposed every k generations instead of its default schedule.

#![allow(clippy::expect_used, clippy::unwrap_used)] // bench setup: a failure should stop the bench

use std::hint::black_box;
use std::time::{Duration, Instant};

use cmaes::{Cmaes, CmaesConfig};
use cmaes_crate::{CMAES, CMAESOptions, DVector};
use criterion::Criterion;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

const DIMS: [usize; 4] = [10, 20, 40, 100];

fn sphere(x: &[f64]) -> f64 {
    x.iter().map(|v| v * v).sum()
}

/// This workspace's optimiser with its fitness buffer and RNG.
struct Ours {
    n: usize,
    seed: u64,
    es: Cmaes,
    rng: ChaCha8Rng,
    fitness: Vec<f64>,
}

impl Ours {
    fn new(n: usize) -> Ours {
        // `CMAES_VS_EIGEN_INTERVAL=k`: decompose every k generations instead of the default.
        let interval = std::env::var("CMAES_VS_EIGEN_INTERVAL")
            .ok()
            .map(|v| v.parse().expect("a number of generations"));
        let config = CmaesConfig {
            eigen_interval: interval,
            ..CmaesConfig::default()
        };
        let es = Cmaes::new(&config, &vec![1.0; n], 0.5).expect("valid");
        let fitness = vec![0.0; es.population_size()];
        Ours {
            n,
            seed: 1,
            es,
            rng: ChaCha8Rng::seed_from_u64(1),
            fitness,
        }
    }

    fn restart_if_stopped(&mut self) {
        if self.es.should_stop().is_some() {
            self.seed += 1;
            *self = Ours {
                seed: self.seed,
                rng: ChaCha8Rng::seed_from_u64(self.seed),
                ..Ours::new(self.n)
            };
        }
    }

    fn generation(&mut self) {
        let t = self.es.ask(&mut self.rng);
        for (k, f) in self.fitness.iter_mut().enumerate() {
            *f = sphere(self.es.candidate(k));
        }
        self.es
            .tell(t, black_box(&self.fitness))
            .expect("valid tell");
    }
}

/// The objective as the `cmaes` crate takes it.
type Objective = Box<dyn FnMut(&DVector<f64>) -> f64>;
type Theirs = CMAES<Objective>;

/// The `cmaes` crate 0.2.2.
struct Crate {
    n: usize,
    seed: u64,
    es: Theirs,
    stopped: bool,
}

impl Crate {
    fn build(n: usize, seed: u64) -> Theirs {
        let f: Objective = Box::new(|x| sphere(x.as_slice()));
        CMAESOptions::new(vec![1.0; n], 0.5)
            .seed(seed)
            .build(f)
            .expect("valid")
    }

    fn new(n: usize) -> Crate {
        Crate {
            n,
            seed: 1,
            es: Crate::build(n, 1),
            stopped: false,
        }
    }

    fn restart_if_stopped(&mut self) {
        if self.stopped {
            self.seed += 1;
            self.es = Crate::build(self.n, self.seed);
            self.stopped = false;
        }
    }

    fn generation(&mut self) {
        self.stopped = black_box(self.es.next()).is_some();
    }
}

/// Time of `iters` working generations, restarts excluded.
fn timed(iters: u64, mut restart: impl FnMut(), mut step: impl FnMut()) -> Duration {
    let mut total = Duration::ZERO;
    for _ in 0..iters {
        restart();
        let t = Instant::now();
        step();
        total += t.elapsed();
    }
    total
}

fn ours_time(o: &mut Ours, iters: u64) -> Duration {
    let o = std::cell::RefCell::new(o);
    timed(
        iters,
        || o.borrow_mut().restart_if_stopped(),
        || o.borrow_mut().generation(),
    )
}

fn crate_time(c: &mut Crate, iters: u64) -> Duration {
    let c = std::cell::RefCell::new(c);
    timed(
        iters,
        || c.borrow_mut().restart_if_stopped(),
        || c.borrow_mut().generation(),
    )
}

fn criterion_benches(c: &mut Criterion) {
    let mut g = c.benchmark_group("sphere_generation");
    for n in DIMS {
        let mut ours = Ours::new(n);
        g.bench_function(format!("throwkit/n={n}"), |b| {
            b.iter_custom(|iters| ours_time(&mut ours, iters))
        });
        let mut theirs = Crate::new(n);
        g.bench_function(format!("cmaes-0.2.2/n={n}"), |b| {
            b.iter_custom(|iters| crate_time(&mut theirs, iters))
        });
    }
    g.finish();
}

fn median(v: &mut [f64]) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

/// Interleaved pairs: the ratio throwkit / 0.2.2 of µs per generation.
fn interleaved() {
    const PAIRS: usize = 41;
    const BLOCK: u64 = 200;
    println!("\ninterleaved pairs ({PAIRS} × {BLOCK} generations each), medians:");
    println!("| n | throwkit µs | cmaes 0.2.2 µs | ratio |");
    println!("|---|---|---|---|");
    for n in DIMS {
        let mut ours = Ours::new(n);
        let mut theirs = Crate::new(n);
        // Warm both up (first-generation allocations, caches).
        ours_time(&mut ours, BLOCK);
        crate_time(&mut theirs, BLOCK);
        let (mut a, mut b, mut r) = (Vec::new(), Vec::new(), Vec::new());
        for k in 0..PAIRS {
            let (ta, tb) = if k % 2 == 0 {
                let ta = ours_time(&mut ours, BLOCK);
                (ta, crate_time(&mut theirs, BLOCK))
            } else {
                let tb = crate_time(&mut theirs, BLOCK);
                (ours_time(&mut ours, BLOCK), tb)
            };
            let (ta, tb) = (
                ta.as_secs_f64() * 1e6 / BLOCK as f64,
                tb.as_secs_f64() * 1e6 / BLOCK as f64,
            );
            a.push(ta);
            b.push(tb);
            r.push(ta / tb);
        }
        println!(
            "| {n} | {:.2} | {:.2} | {:.3} |",
            median(&mut a),
            median(&mut b),
            median(&mut r)
        );
    }
}

fn main() {
    // `CMAES_VS_PAIRS_ONLY=1`: only the interleaved pairs.
    if std::env::var_os("CMAES_VS_PAIRS_ONLY").is_none() {
        let mut c = Criterion::default().configure_from_args();
        criterion_benches(&mut c);
        c.final_summary();
    }
    interleaved();
}
