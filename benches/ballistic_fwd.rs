//! The forward model `g(c)` on the shipped robot's source configuration: the refined release
//! search (default) and the paper's (4 × 100 Hz, best sample, velocities from `J q'` or from
//! differencing), the Eq. 10 penalty, and each catalogue effect's cost beside the paper's model:
//! a whole prediction with the effect, a re-prediction of a prepared throw (what a fitter of
//! effects repeats), and the sensitivities.
//!
//! ```text
//! cargo bench --bench ballistic_fwd
//! ```

#![allow(clippy::expect_used)] // bench setup on shipped files: a failure should stop the bench

use std::hint::black_box;

use ballistic_fwd::{
    Differentiation, EFFECT_NAMES, Effect, Encoding, EncodingConfig, ForwardModel,
    ForwardModelConfig, PeakSearch, PenaltyWeights, ThrowConfiguration,
};
use criterion::{Criterion, criterion_group, criterion_main};
use kinematics::Urdf;

fn root(path: &str) -> std::path::PathBuf {
    std::path::Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/..")).join(path)
}

fn bench(c: &mut Criterion) {
    let model = Urdf::from_file(root("robots/throwbot.urdf"))
        .expect("shipped robot")
        .chain("base_link", "ball")
        .expect("throwing chain");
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

    // Each effect at its typical size, alone.
    let with = |names: &[&str]| {
        let effects = names
            .iter()
            .filter_map(|n| Effect::typical(n, &["r_elbow", "r_shoulder_pitch"]))
            .collect();
        let config = ForwardModelConfig {
            effects,
            ..Default::default()
        };
        ForwardModel::new(model.clone(), config).expect("forward model")
    };
    let mut g = c.benchmark_group("ballistic_fwd_effects");
    for name in std::iter::once("none").chain(EFFECT_NAMES) {
        let fm = with(&[name]);
        let mut data = fm.make_data();
        g.bench_function(format!("predict/{name}"), |b| {
            b.iter(|| {
                fm.predict_encoded(&mut data, &enc, black_box(&x))
                    .expect("lands")
            })
        });
        let throw = fm.prepare_encoded(&mut data, &enc, &x).expect("prepare");
        g.bench_function(format!("predict_prepared/{name}"), |b| {
            b.iter(|| {
                fm.predict_prepared(&mut data, black_box(&throw), fm.effects())
                    .expect("lands")
            })
        });
    }
    // Sensitivities with four effects at once (tracking lag, release delay, ball offset, drag).
    let fm = with(&["tracking_lag", "release_delay", "ball_offset", "drag"]);
    let mut data = fm.make_data();
    let throw = fm.prepare_encoded(&mut data, &enc, &x).expect("prepare");
    let mut fx = fm.effects().clone();
    let mut out = vec![[0.0; 2]; fx.parameters().len()];
    g.bench_function("release_time_sensitivity/4_effects", |b| {
        b.iter(|| {
            fm.release_time_sensitivity(&mut data, black_box(&throw), fm.effects())
                .expect("lands")
        })
    });
    g.bench_function("effect_sensitivities/4_effects_7_parameters", |b| {
        b.iter(|| {
            fm.effect_sensitivities_into(&mut data, black_box(&throw), &mut fx, &mut out)
                .expect("lands")
        })
    });
    g.bench_function("sensitivities/4_effects_38_parameters", |b| {
        b.iter(|| {
            fm.sensitivities(&mut data, &enc, black_box(&x))
                .expect("lands")
        })
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
