//! Speed of the sim-to-real tools on the shipped robot, one core:
//!
//! - one throw of the virtual robot (`paper_like`: every catalogue effect and the paper's noise);
//! - one diagnosis of a 40-throw log over the whole catalogue (every single effect, pairs of
//!   the best four), for a log with an effect (`release_delay`) and one without
//!   (`paper_noise`), leave-one-out validation; the issue asks for ≤ 2 s.
//!
//! ```text
//! cargo bench --bench sim2real
//! ```

#![allow(clippy::expect_used)] // bench setup on shipped files: a failure should stop the bench

use std::hint::black_box;

use ballistic_fwd::{ForwardModelConfig, ThrowConfiguration};
use criterion::Criterion;
use kinematics::{Model, Urdf};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use sim2real::{CampaignConfig, DiagnosisConfig, Preset, VirtualRobot, diagnose, exploration_logs};
use throw_planner::{Planner, PlannerConfig};

fn root(path: &str) -> std::path::PathBuf {
    std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join(path)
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
    for preset in ["release_delay", "paper_noise"] {
        let r = robot(&model, &source, preset);
        let mut rng = ChaCha8Rng::seed_from_u64(3);
        let log = exploration_logs(&planner, &r, (40, 0), &CampaignConfig::default(), &mut rng)
            .expect("exploration throws")
            .train;
        let mut group = c.benchmark_group("diagnosis");
        group.sample_size(10);
        group.bench_function(format!("40 throws, {preset}"), |b| {
            b.iter(|| {
                diagnose(black_box(&log), None, planner.forward_model(), &config)
                    .expect("diagnosis")
            })
        });
        group.finish();
    }
    c.final_summary();
}
