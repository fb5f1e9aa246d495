//! Bézier trajectory evaluation: one joint by time (exact inversion), the exact limit maxima, and
//! sampling the shipped 11-joint, 1.1 s throw and a 1.5 s trajectory at 100 Hz.
//!
//! ```text
//! cargo bench --bench bezier_traj
//! ```

#![allow(clippy::expect_used)] // bench setup on shipped files: a failure should stop the bench

use std::hint::black_box;

use bezier_traj::{JointCurve, JointMotion, Trajectory};
use criterion::{Criterion, criterion_group, criterion_main};

fn curve() -> JointCurve {
    JointCurve::zero_end_velocity([0.0, 0.3, 0.45, 0.7, 0.85, 1.05], 0.6, 0.8, -1.1, -1.5)
        .expect("valid curve")
        .with_time_scale(1.4)
        .expect("valid scale")
}

fn bench(c: &mut Criterion) {
    let curve = curve();
    let mut g = c.benchmark_group("bezier");
    let times: Vec<f64> = (0..97).map(|k| k as f64 * 0.015).collect();
    let mut i = 0;
    g.bench_function("state_at_time", |b| {
        b.iter(|| {
            i = (i + 1) % times.len();
            black_box(curve.state_at(black_box(times[i])))
        })
    });
    g.bench_function("max_abs_velocity", |b| {
        b.iter(|| black_box(black_box(&curve).max_abs_velocity()))
    });
    g.bench_function("max_abs_acceleration", |b| {
        b.iter(|| black_box(black_box(&curve).max_abs_acceleration()))
    });

    // 1.5 s, 7 joints (4 curves, 3 constants), 100 Hz: 151 ticks.
    let joints = (0..7)
        .map(|j| {
            if j % 2 == 0 {
                JointMotion::Curve(curve.clone())
            } else {
                JointMotion::Constant(0.1 * j as f64)
            }
        })
        .collect();
    let traj = Trajectory::new(1.5, joints).expect("valid trajectory");
    let mut s = traj.make_samples(100.0).expect("valid rate");
    g.bench_function("sample_1.5s_7joints_100Hz/exact", |b| {
        b.iter(|| traj.sample_into(black_box(100.0), &mut s).expect("sized"))
    });
    g.bench_function("sample_1.5s_7joints_100Hz/paper_4x", |b| {
        b.iter(|| {
            traj.sample_paper_into(black_box(100.0), 4, &mut s)
                .expect("sized")
        })
    });

    let text = std::fs::read_to_string(
        std::path::Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/.."))
            .join("robots/throwbot_throw.json"),
    )
    .expect("shipped motion");
    let throw: Trajectory = serde_json::from_str(&text).expect("valid motion");
    let mut s = throw.make_samples(400.0).expect("valid rate");
    g.bench_function("sample_shipped_throw_400Hz", |b| {
        b.iter(|| throw.sample_into(black_box(400.0), &mut s).expect("sized"))
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
