//! The forward model `g(c)` on the shipped robot's source configuration: the refined release
//! search (default) and the paper's (4 × 100 Hz, best sample, velocities from `J q'` or from
//! differencing), plus the Eq. 10 penalty.
//!
//! ```text
//! cargo bench --bench ballistic_fwd
//! ```

#![allow(clippy::expect_used)] // bench setup on shipped files: a failure should stop the bench

use std::hint::black_box;

use ballistic_fwd::{
    Differentiation, Encoding, EncodingConfig, ForwardModel, ForwardModelConfig, PeakSearch,
    PenaltyWeights, ThrowConfiguration,
};
use criterion::{Criterion, criterion_group, criterion_main};
use kinematics::{Pose, Urdf};

fn root(path: &str) -> std::path::PathBuf {
    std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join(path)
}

fn bench(c: &mut Criterion) {
    let model = Urdf::from_file(root("robots/throwbot.urdf"))
        .expect("shipped robot")
        .chain("base_link", "r_hand")
        .expect("throwing chain")
        .with_tool(Pose::from_xyz_rpy([0.045, 0.0, -0.07], [0.0; 3]))
        .expect("tool");
    let cfg = ThrowConfiguration::from_file(root("robots/throwbot_source.json"))
        .expect("source configuration");
    let enc = Encoding::new(&model, &cfg, &EncodingConfig::default()).expect("encoding");
    let x = enc.encode(&cfg).expect("encode");
    let mut g = c.benchmark_group("ballistic_fwd");
    for (name, search) in [
        ("predict/refined", PeakSearch::default()),
        (
            "predict/paper_4x100Hz_jacobian",
            PeakSearch::paper(Differentiation::Jacobian),
        ),
        (
            "predict/paper_4x100Hz_differencing",
            PeakSearch::paper(Differentiation::Differencing),
        ),
    ] {
        let config = ForwardModelConfig {
            search,
            ..Default::default()
        };
        let fm = ForwardModel::new(model.clone(), config).expect("forward model");
        let mut data = fm.make_data();
        g.bench_function(name, |b| {
            b.iter(|| {
                fm.predict_encoded(&mut data, &enc, black_box(&x))
                    .expect("lands")
            })
        });
    }
    let w = PenaltyWeights::default();
    g.bench_function("penalty_eq10", |b| {
        b.iter(|| enc.penalty(black_box(&x), &w).expect("finite"))
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
