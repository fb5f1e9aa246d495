//! Speed of the sim-to-real tools on the shipped robot, one core:
//!
//! - one throw of the virtual robot (`paper_like`: every catalogue effect and the paper's noise);
//! - diagnoses of 40-throw logs over the whole catalogue (every single effect, pairs of the
//!   best four), for logs with an effect (`release_delay`) and without (`paper_noise`),
//!   leave-one-out validation: four logs of each (seeds 1-4), all four per iteration (divide by
//!   four), each also timed once and printed; the issue asks for ≤ 2 s a diagnosis;
//! - the diagnosis's cost over the log's length (`paper_like` logs of 100 to 10 000 throws,
//!   each timed once and printed) and the diagnosis of a 10 000-throw log (the issue asks for
//!   ≤ 10 s on one core: the log is fitted on `max_throws` of its throws, 300 by default);
//! - learning from one throw (`OnlineLearner`) after 39 of `paper_like`: the update (the chosen
//!   effects refitted, the residual refitted, the templates, the planner rebuilt; the issue asks
//!   for ≤ 50 ms) and the diagnosis that re-chooses the effects when one is due.
//!
//! ```text
//! cargo bench --bench sim2real
//! ```

#![allow(clippy::expect_used)] // bench setup on shipped files: a failure should stop the bench

/// Logs per preset in the diagnosis bench.
const LOGS: u64 = 4;

use std::hint::black_box;

use ballistic_fwd::{Effect, ForwardModelConfig, Servo, ThrowConfiguration};
use criterion::BatchSize;
use criterion::Criterion;
use kinematics::{Model, Urdf};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use sim2real::{DiagnosisConfig, OnlineConfig, OnlineLearner, diagnose, refit_effects};
use throw_planner::{Planner, PlannerConfig};
use throw_testbed::{CampaignConfig, Preset, VirtualRobot, exploration_logs};

fn root(path: &str) -> std::path::PathBuf {
    std::path::Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/..")).join(path)
}

fn shipped() -> (Model, ThrowConfiguration) {
    let model = Urdf::from_file(root("robots/throwbot.urdf"))
        .expect("shipped robot")
        .chain("base_link", "ball")
        .expect("throwing chain");
    let source = ThrowConfiguration::from_file(root("robots/throwbot_source.json"))
        .expect("source configuration");
    (model, source)
}

fn robot(model: &Model, source: &ThrowConfiguration, preset: &str) -> VirtualRobot {
    let truth = Preset::named(preset, source).expect("preset").truth;
    VirtualRobot::new(model.clone(), ForwardModelConfig::default(), truth).expect("robot")
}

fn main() {
    let (model, source) = shipped();
    let planner = Planner::new(
        model.clone(),
        ForwardModelConfig::default(),
        source.clone(),
        PlannerConfig::default(),
    )
    .expect("planner");
    let mut c = Criterion::default().configure_from_args();

    let paper_like = robot(&model, &source, "paper_like");
    let mut data = paper_like.make_data();
    let mut rng = ChaCha8Rng::seed_from_u64(1);
    c.bench_function("virtual robot: one paper_like throw", |b| {
        b.iter(|| {
            paper_like
                .throw(&mut data, black_box(&source), &mut rng)
                .expect("throw")
        })
    });

    let config = DiagnosisConfig::default();
    // The diagnosis's cost depends on the log (0.4-1.9 s over twelve paper_noise logs): four
    // logs per preset, each timed once here, all four per iteration.
    for preset in ["release_delay", "paper_noise"] {
        let r = robot(&model, &source, preset);
        let logs: Vec<_> = (1..=LOGS)
            .map(|seed| {
                let mut rng = ChaCha8Rng::seed_from_u64(seed);
                exploration_logs(&planner, &r, (40, 0), &CampaignConfig::default(), &mut rng)
                    .expect("exploration throws")
                    .train
            })
            .collect();
        let times: Vec<String> = logs
            .iter()
            .map(|log| {
                let clock = std::time::Instant::now();
                diagnose(log, None, planner.forward_model(), &config).expect("diagnosis");
                format!("{:.2} s", clock.elapsed().as_secs_f64())
            })
            .collect();
        println!(
            "{preset}: one diagnosis of each log (seeds 1-{LOGS}): {}",
            times.join(", ")
        );
        let mut group = c.benchmark_group("diagnosis");
        group.sample_size(10);
        group.bench_function(format!("40 throws, {preset}, {LOGS} logs"), |b| {
            b.iter(|| {
                for log in &logs {
                    diagnose(black_box(log), None, planner.forward_model(), &config)
                        .expect("diagnosis");
                }
            })
        });
        group.finish();
    }
    // A long log: what it costs grows with the throws up to `max_throws`, not beyond.
    let r = robot(&model, &source, "paper_like");
    let mut rng = ChaCha8Rng::seed_from_u64(6);
    let long = exploration_logs(
        &planner,
        &r,
        (10_000, 0),
        &CampaignConfig::default(),
        &mut rng,
    )
    .expect("exploration throws")
    .train;
    let mut times = Vec::new();
    for n in [100, 300, 1_000, 10_000] {
        let mut part = throw_planner::ThrowLog::new();
        for e in &long.entries()[..n] {
            part.push(e.clone()).expect("a logged throw");
        }
        let clock = std::time::Instant::now();
        diagnose(&part, None, planner.forward_model(), &config).expect("diagnosis");
        times.push(format!("{n}: {:.2} s", clock.elapsed().as_secs_f64()));
    }
    println!(
        "paper_like: one diagnosis by log length: {}",
        times.join(", ")
    );
    let mut group = c.benchmark_group("diagnosis");
    group.sample_size(10);
    group.bench_function("10000 throws, paper_like", |b| {
        b.iter(|| diagnose(black_box(&long), None, planner.forward_model(), &config))
    });
    group.finish();

    for preset in ["paper_like", "release_delay", "servo"] {
        let r = robot(&model, &source, preset);
        let mut rng = ChaCha8Rng::seed_from_u64(5);
        let log = exploration_logs(&planner, &r, (40, 0), &CampaignConfig::default(), &mut rng)
            .expect("exploration throws")
            .train;
        let mut learner =
            OnlineLearner::new(planner.clone(), OnlineConfig::default()).expect("learner");
        let (first, last) = log.entries().split_at(39);
        for e in first {
            learner.learn(e.clone()).expect("learning");
        }
        println!(
            "{preset}: online learner after 39 throws: effects {:?}, residual {:?}",
            learner
                .effects()
                .iter()
                .map(|e| e.name())
                .collect::<Vec<_>>(),
            learner.planner().residual().map(|r| r.form())
        );
        let mut group = c.benchmark_group("online");
        group.sample_size(20);
        group.bench_function(format!("update after 39 throws, {preset}"), |b| {
            b.iter_batched(
                || learner.clone(),
                |mut l| l.update(black_box(last[0].clone())).expect("update"),
                BatchSize::LargeInput,
            )
        });
        if preset == "servo" {
            // The costliest refit: a servo (its response is a convolution), fitted to 38
            // throws (refitted until it settles) and set by hand, then updated with the 39th,
            // so that the update measured is a steady one: one more throw moves the optimum a
            // little, and the throws' opening errors start from the last update's.
            let mut l =
                OnlineLearner::new(planner.clone(), OnlineConfig::default()).expect("learner");
            for e in &first[..38] {
                l.learn(e.clone()).expect("learning");
            }
            // The noise the last diagnosis fitted under (what adopting it would have set).
            let noise = l
                .diagnosis()
                .expect("a diagnosis at 35 throws")
                .fitted_noise();
            println!("noise: {noise:?}");
            let mut servo = vec![Effect::Servo(Servo {
                omega_n: 30.0,
                zeta: 0.6,
                feed_forward: 0.7,
            })];
            for _ in 0..6 {
                servo = refit_effects(l.log(), planner.forward_model(), &servo, &noise, &config)
                    .expect("servo fit");
            }
            println!("servo fitted to 38 throws: {servo:?}");
            l.set_effects(servo, noise).expect("servo");
            l.update(first[38].clone()).expect("update");
            group.bench_function("update after 39 throws, servo, refitting a servo", |b| {
                b.iter_batched(
                    || l.clone(),
                    |mut l| l.update(black_box(last[0].clone())).expect("update"),
                    BatchSize::LargeInput,
                )
            });
        }
        if preset == "paper_like" {
            group.sample_size(10);
            group.bench_function(format!("diagnosis when due, 40 throws, {preset}"), |b| {
                let mut l = learner.clone();
                l.update(last[0].clone()).expect("update");
                b.iter(|| l.diagnose().expect("diagnosis"))
            });
        }
        group.finish();
    }
    c.final_summary();
}
