//! Planning latency over 50 seeded targets of the paper's operating range (1-2.5 m ahead, ±1 m
//! to the sides), for the shipped robot and source configuration:
//!
//! - **cold**: from the source configuration, single thread;
//! - **warm**: from a template library of 20 throws (planned cold for a 5 × 4 grid over the
//!   range), single thread;
//! - **parallel** (with `--features rayon`): cold, each CMA-ES generation evaluated on rayon's
//!   pool;
//! - **robust** (the planner's default): cold, then searching on for the throw that forgives the
//!   hand's 14 ms jitter (`PlannerConfig::robust`); **robust warm**: the same from the template
//!   library. The other lines plan the paper's way (`robust: None`).
//!
//! Each line also gives the median jitter spread of the plans (`ThrowPlan::jitter_spread` at
//! 14 ms) and their median hit probability in the paper's bin (ball centre within 0.1065 m).
//!
//! Prints median and p95 latency and evaluations per plan (each plan timed as the best of 3
//! runs, since a plan is deterministic), then runs criterion on one cold, one warm and one robust
//! plan.
//!
//! ```text
//! cargo bench --bench throw_planner [--features rayon]
//! THROW_PLANNER_CONFIG=planner.json cargo bench --bench throw_planner   # other settings
//! ```

#![allow(clippy::expect_used)] // bench setup: a failure should stop the bench

use std::hint::black_box;
use std::time::Instant;

use ballistic_fwd::{ForwardModelConfig, ThrowConfiguration};
use criterion::Criterion;
use kinematics::Urdf;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use throw_planner::{Planner, PlannerConfig, RobustConfig, TemplateLibrary};

fn planner(parallel: bool) -> Planner {
    planner_with(parallel, false)
}

fn planner_with(parallel: bool, robust: bool) -> Planner {
    let root = std::path::Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/.."));
    let model = Urdf::from_file(root.join("robots/throwbot.urdf"))
        .expect("shipped URDF")
        .chain("base_link", "ball")
        .expect("chain");
    let source =
        ThrowConfiguration::from_file(root.join("robots/throwbot_source.json")).expect("source");
    let mut config = match std::env::var("THROW_PLANNER_CONFIG") {
        Ok(path) => PlannerConfig::from_json(
            &std::fs::read_to_string(root.join(path)).expect("config file"),
        )
        .expect("valid planner configuration"),
        Err(_) => PlannerConfig::default(),
    };
    config.search.parallel = parallel;
    // The robust line keeps the file's robust settings when it gives them; the others plan
    // nominally.
    if !robust {
        config.robust = None;
    } else if config.robust.is_none() {
        config.robust = Some(RobustConfig::default());
    }
    Planner::new(model, ForwardModelConfig::default(), source, config).expect("planner")
}

fn targets() -> Vec<[f64; 2]> {
    let mut rng = ChaCha8Rng::seed_from_u64(2026);
    (0..50)
        .map(|_| [rng.random_range(1.0..=2.5), rng.random_range(-1.0..=1.0)])
        .collect()
}

fn library(p: &Planner) -> TemplateLibrary {
    let mut lib = TemplateLibrary::new();
    for i in 0..5 {
        for j in 0..4 {
            let t = [1.0 + 1.5 * i as f64 / 4.0, -1.0 + 2.0 * j as f64 / 3.0];
            let plan = p.plan(t).expect("grid target");
            lib.add(plan.configuration, plan.corrected_landing)
                .expect("finite");
        }
    }
    lib
}

fn percentile(sorted: &[f64], q: f64) -> f64 {
    if sorted.is_empty() {
        return f64::NAN;
    }
    let i = ((sorted.len() - 1) as f64 * q).round() as usize;
    sorted[i]
}

fn sweep(label: &str, p: &Planner, targets: &[[f64; 2]]) {
    let mut ms = Vec::new();
    let mut evals = Vec::new();
    let mut failures = 0;
    let (mut spreads, mut hits) = (Vec::new(), Vec::new());
    for &t in targets {
        let mut best = f64::INFINITY;
        let mut e = 0;
        for _ in 0..3 {
            let clock = Instant::now();
            let r = p.plan(black_box(t));
            best = best.min(clock.elapsed().as_secs_f64() * 1e3);
            match r {
                Ok(plan) => {
                    e = plan.evaluations;
                    spreads.push(plan.jitter_spread(0.014));
                    hits.push(plan.hit_probability(0.14 - 0.0335, 0.014));
                }
                Err(_) => e = 0,
            }
        }
        if e == 0 {
            failures += 1;
        }
        ms.push(best);
        evals.push(e as f64);
    }
    ms.sort_by(f64::total_cmp);
    evals.sort_by(f64::total_cmp);
    spreads.sort_by(f64::total_cmp);
    hits.sort_by(f64::total_cmp);
    println!(
        "{label:<11} latency median {:7.1} ms  p95 {:7.1} ms | evaluations median {:6.0}  p95 {:6.0} | failed {failures}/{} | jitter spread median {:.3} m, hit probability median {:.2}",
        percentile(&ms, 0.5),
        percentile(&ms, 0.95),
        percentile(&evals, 0.5),
        percentile(&evals, 0.95),
        targets.len(),
        percentile(&spreads, 0.5),
        percentile(&hits, 0.5),
    );
}

fn main() {
    let targets = targets();
    let cold = planner(false);
    let warm = cold
        .clone()
        .with_templates(library(&cold))
        .expect("templates");
    println!("throw planning over {} seeded targets", targets.len());
    sweep("cold", &cold, &targets);
    sweep("warm", &warm, &targets);
    if cfg!(feature = "rayon") {
        sweep("parallel", &planner(true), &targets);
    }
    let robust = planner_with(false, true);
    let robust_warm = robust
        .clone()
        .with_templates(library(&cold))
        .expect("templates");
    sweep("robust", &robust, &targets);
    sweep("robust warm", &robust_warm, &targets);

    if std::env::var_os("THROW_PLANNER_SWEEP_ONLY").is_some() {
        return;
    }
    let mut c = Criterion::default().configure_from_args().sample_size(20);
    c.bench_function("plan/cold/(1.8, 0.4)", |b| {
        b.iter(|| cold.plan(black_box([1.8, 0.4])).expect("plan"))
    });
    c.bench_function("plan/warm/(1.8, 0.4)", |b| {
        b.iter(|| warm.plan(black_box([1.8, 0.4])).expect("plan"))
    });
    c.bench_function("plan/robust/(1.8, 0.4)", |b| {
        b.iter(|| robust.plan(black_box([1.8, 0.4])).expect("plan"))
    });
    c.final_summary();
}
