//! Forward kinematics and Jacobian: throwkit's `kinematics` against the `k` crate, same URDF, same
//! configurations, same run.
//!
//! ```text
//! cargo bench --bench kinematics
//! ```
//!
//! After the criterion run it prints ours / k's median time and the ratio for every case.

#![allow(clippy::expect_used)] // bench setup on shipped files: a failure should stop the bench

use std::hint::black_box;

use criterion::{Criterion, criterion_group};
use kinematics::{Model, forward, forward_with_jacobian};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

const ROBOTS: [(&str, &str, &str, &str, &str); 2] = [
    // (label, urdf, base link, tip link, k's end joint)
    (
        "throwbot_11dof",
        "robots/throwbot.urdf",
        "base_link",
        "r_hand",
        "r_hand_joint",
    ),
    (
        "panda_7dof",
        "robots/panda.urdf",
        "panda_link0",
        "panda_link8",
        "panda_joint8",
    ),
];

fn repo(path: &str) -> std::path::PathBuf {
    std::path::Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/..")).join(path)
}

/// 64 seeded configurations within the joint limits.
fn configurations(model: &Model) -> Vec<Vec<f64>> {
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    (0..64)
        .map(|_| {
            model
                .joints()
                .iter()
                .map(|j| rng.random_range(j.limits().lower..=j.limits().upper))
                .collect()
        })
        .collect()
}

fn bench(c: &mut Criterion) {
    for (label, urdf, base, tip, k_end) in ROBOTS {
        let model = Model::from_urdf_file(repo(urdf), base, tip).expect("shipped URDF");
        let qs = configurations(&model);
        let mut data = model.make_data();
        let k_chain = k::Chain::<f64>::from_urdf_file(repo(urdf)).expect("k loads the URDF");
        let k_arm = k::SerialChain::from_end(k_chain.find(k_end).expect("k end joint"));
        assert_eq!(k_arm.dof(), model.dof());
        // Both must agree before they are timed.
        for q in &qs {
            k_arm.set_joint_positions_unchecked(q);
            let theirs = k_arm.end_transform().translation.vector;
            let ours = forward(&model, &mut data, q).expect("valid q").translation;
            // k uses another nalgebra version: compare component by component.
            for r in 0..3 {
                assert!(
                    (theirs[r] - ours[r]).abs() < 1e-12,
                    "k and throwkit disagree"
                );
            }
        }

        let mut g = c.benchmark_group(format!("fk/{label}"));
        let mut i = 0;
        g.bench_function("pose/throwkit", |b| {
            b.iter(|| {
                i = (i + 1) % qs.len();
                black_box(
                    forward(&model, &mut data, black_box(&qs[i]))
                        .expect("valid q")
                        .translation,
                )
            })
        });
        g.bench_function("pose/k", |b| {
            b.iter(|| {
                i = (i + 1) % qs.len();
                k_arm.set_joint_positions_unchecked(black_box(&qs[i]));
                black_box(k_arm.end_transform().translation)
            })
        });
        g.bench_function("pose_jacobian/throwkit", |b| {
            b.iter(|| {
                i = (i + 1) % qs.len();
                let (p, j) =
                    forward_with_jacobian(&model, &mut data, black_box(&qs[i])).expect("valid q");
                black_box((p.translation, j[(0, 0)]))
            })
        });
        let qd = vec![0.7; model.dof()];
        let tool_point = kinematics::nalgebra::Point3::new(0.045, 0.0, -0.07);
        g.bench_function("point_velocity/throwkit", |b| {
            b.iter(|| {
                i = (i + 1) % qs.len();
                let v = kinematics::point_velocity(
                    &model,
                    &mut data,
                    black_box(&qs[i]),
                    &qd,
                    &tool_point,
                );
                black_box(v.expect("valid q").linear)
            })
        });
        g.bench_function("point_acceleration/throwkit", |b| {
            b.iter(|| {
                i = (i + 1) % qs.len();
                let a = kinematics::point_acceleration(
                    &model,
                    &mut data,
                    black_box(&qs[i]),
                    &qd,
                    &qd,
                    &tool_point,
                );
                black_box(a.expect("valid q").linear)
            })
        });
        g.bench_function("pose_jacobian/k", |b| {
            b.iter(|| {
                i = (i + 1) % qs.len();
                k_arm.set_joint_positions_unchecked(black_box(&qs[i]));
                let t = k_arm.end_transform();
                let j = k::jacobian(&k_arm);
                black_box((t.translation, j[(0, 0)]))
            })
        });
        g.finish();
    }
}

criterion_group!(benches, bench);

/// Median of a finished criterion benchmark [ns], read from its estimates file.
fn median_ns(group: &str, name: &str) -> Option<f64> {
    let target = std::env::var("CARGO_TARGET_DIR")
        .map(std::path::PathBuf::from)
        .unwrap_or_else(|_| repo("target"));
    let path = target
        .join("criterion")
        .join(group.replace('/', "_"))
        .join(name.replace('/', "_"))
        .join("new/estimates.json");
    let v: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(path).ok()?).ok()?;
    v["median"]["point_estimate"].as_f64()
}

fn main() {
    benches();
    Criterion::default().configure_from_args().final_summary();
    println!(
        "\n{:<34} {:>12} {:>12} {:>8}",
        "case", "throwkit", "k 0.32", "k/ours"
    );
    for (label, ..) in ROBOTS {
        for case in ["pose", "pose_jacobian"] {
            let group = format!("fk/{label}");
            let ours = median_ns(&group, &format!("{case}/throwkit"));
            let theirs = median_ns(&group, &format!("{case}/k"));
            if let (Some(a), Some(b)) = (ours, theirs) {
                println!(
                    "{:<34} {:>9.1} ns {:>9.1} ns {:>7.2}x",
                    format!("{label} {case}"),
                    a,
                    b,
                    b / a
                );
            }
        }
    }
}
