//! The physics robot (`throw-physics`): one throw of the shipped robot's source configuration in
//! the rigid-body engine, from the motion's start to the landing's report, for the default truth
//! (a stiff robot in a vacuum), with air and the paper's noise, and on a compliant mount.
//! Throws a second on one core is 1 / the time a throw.
//!
//! ```text
//! cargo bench --bench physics_robot
//! ```

#![allow(clippy::expect_used)] // bench setup on shipped files: a failure should stop the bench

use std::hint::black_box;

use ballistic_fwd::{ForwardModelConfig, ThrowConfiguration};
use criterion::{Criterion, criterion_group, criterion_main};
use kinematics::Urdf;
use rand::SeedableRng;
use throw_physics::{PhysicsNoise, PhysicsRobot, PhysicsTruth};

fn root(path: &str) -> std::path::PathBuf {
    std::path::Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/..")).join(path)
}

fn bench(c: &mut Criterion) {
    let urdf = Urdf::from_file(root("robots/throwbot.urdf")).expect("shipped robot");
    let model = urdf.chain("base_link", "ball").expect("throwing chain");
    let config = ThrowConfiguration::from_file(root("robots/throwbot_source.json"))
        .expect("source configuration");
    let mut g = c.benchmark_group("physics_robot");
    g.sample_size(30);
    for (name, truth) in [
        ("throw/default", PhysicsTruth::default()),
        (
            "throw/air_and_paper_noise",
            PhysicsTruth {
                air: throw_physics::Air::sea_level(),
                noise: PhysicsNoise::paper(),
                ..PhysicsTruth::default()
            },
        ),
        (
            "throw/compliant_mount",
            PhysicsTruth::from_json(r#"{"mount": {"frequency_hz": 4, "damping": 0.1}}"#)
                .expect("truth"),
        ),
    ] {
        let robot = PhysicsRobot::new(&urdf, model.clone(), ForwardModelConfig::default(), truth)
            .expect("physics robot");
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(1);
        g.bench_function(name, |b| {
            b.iter(|| black_box(robot.throw(black_box(&config), &mut rng).expect("throw")))
        });
    }
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
