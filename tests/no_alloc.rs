//! Hot paths allocate nothing: a counting global allocator around each kernel call.

#![allow(clippy::unwrap_used, clippy::expect_used)] // test code: a failed unwrap is a failed test

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;

use bezier_traj::{JointCurve, JointMotion, Trajectory};
use kinematics::nalgebra::Point3;
use kinematics::{
    Urdf, forward, forward_with_jacobian, jacobian_at_point, link_poses, point_velocity,
};

struct Counting;

thread_local! {
    static COUNT: Cell<usize> = const { Cell::new(0) };
}

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        COUNT.with(|c| c.set(c.get() + 1));
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        COUNT.with(|c| c.set(c.get() + 1));
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

/// Allocations made by `f` on this thread.
fn allocations(f: impl FnOnce()) -> usize {
    let before = COUNT.with(|c| c.get());
    f();
    COUNT.with(|c| c.get()) - before
}

fn repo(path: &str) -> std::path::PathBuf {
    std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join(path)
}

#[test]
fn kinematics_kernels_do_not_allocate() {
    let model = Urdf::from_file(repo("robots/throwbot.urdf"))
        .unwrap()
        .chain("base_link", "r_hand")
        .unwrap();
    let mut data = model.make_data();
    let q = [0.1, 0.2, -0.1, 0.05, -1.0, -0.3, 0.4, -0.8, 0.3, 0.2, -0.1];
    let qd = [0.5; 11];
    let p = Point3::new(0.045, 0.0, -0.07);
    // Sanity: the counter sees allocations.
    assert!(allocations(|| drop(std::hint::black_box(vec![1u8; 16]))) >= 1);
    let n = allocations(|| {
        for _ in 0..10 {
            std::hint::black_box(forward(&model, &mut data, &q).unwrap());
            std::hint::black_box(forward_with_jacobian(&model, &mut data, &q).unwrap());
            std::hint::black_box(jacobian_at_point(&model, &mut data, &q, &p).unwrap());
            std::hint::black_box(point_velocity(&model, &mut data, &q, &qd, &p).unwrap());
            let acc = kinematics::point_acceleration(&model, &mut data, &q, &qd, &qd, &p);
            std::hint::black_box(acc.unwrap());
            std::hint::black_box(link_poses(&model, &mut data, &q).unwrap());
        }
    });
    assert_eq!(n, 0);
}

#[test]
fn trajectory_evaluation_and_sampling_do_not_allocate() {
    let c = JointCurve::zero_end_velocity([0.0, 0.3, 0.45, 0.7, 0.85, 1.05], 0.6, 0.8, -1.1, -1.5)
        .unwrap()
        .with_time_scale(0.9)
        .unwrap();
    let traj = Trajectory::new(
        1.0,
        vec![JointMotion::Curve(c.clone()), JointMotion::Constant(0.3)],
    )
    .unwrap();
    let mut samples = traj.make_samples(100.0).unwrap();
    let (mut q, mut qd, mut qdd) = ([0.0; 2], [0.0; 2], [0.0; 2]);
    let n = allocations(|| {
        std::hint::black_box(c.state_at(0.4));
        std::hint::black_box(c.max_abs_velocity());
        std::hint::black_box(c.max_abs_acceleration());
        std::hint::black_box(c.position_range());
        traj.state_into(0.4, &mut q, &mut qd, &mut qdd).unwrap();
        traj.sample_into(100.0, &mut samples).unwrap();
        traj.sample_paper_into(100.0, 4, &mut samples).unwrap();
    });
    assert_eq!(n, 0);
}

/// The shipped robot's throwing chain with the tool frame at the ball (robots/README.md).
fn throwbot_with_ball() -> kinematics::Model {
    Urdf::from_file(repo("robots/throwbot.urdf"))
        .unwrap()
        .chain("base_link", "ball")
        .unwrap()
}

#[test]
fn forward_model_and_penalty_do_not_allocate_after_the_first_call() {
    use ballistic_fwd::{
        Differentiation, Encoding, EncodingConfig, ForwardModel, ForwardModelConfig, PeakSearch,
        PenaltyWeights, ThrowConfiguration,
    };
    let model = throwbot_with_ball();
    let cfg = ThrowConfiguration::from_file(repo("robots/throwbot_source.json")).unwrap();
    let enc = Encoding::new(&model, &cfg, &EncodingConfig::default()).unwrap();
    let x = enc.encode(&cfg).unwrap();
    let mut values = vec![0.0; enc.constraints().len()];
    let w = PenaltyWeights::default();
    for search in [
        PeakSearch::default(),
        PeakSearch::paper(Differentiation::Jacobian),
        PeakSearch::paper(Differentiation::Differencing),
    ] {
        let config = ForwardModelConfig {
            search,
            ..Default::default()
        };
        let g = ForwardModel::new(model.clone(), config).unwrap();
        let mut data = g.make_data();
        // The first call sizes the search buffers.
        g.predict_encoded(&mut data, &enc, &x).unwrap();
        let n = allocations(|| {
            for _ in 0..5 {
                std::hint::black_box(g.predict_encoded(&mut data, &enc, &x).unwrap());
                std::hint::black_box(g.predict_with(&mut data, &cfg).unwrap());
                std::hint::black_box(enc.penalty(&x, &w).unwrap());
                enc.constraint_values_into(&x, &mut values).unwrap();
            }
        });
        assert_eq!(n, 0, "{search:?}");
    }
}

#[test]
fn the_forward_model_with_every_effect_does_not_allocate_after_the_first_call() {
    use ballistic_fwd::{
        EFFECT_NAMES, Effect, Encoding, EncodingConfig, ForwardModel, ForwardModelConfig,
        ThrowConfiguration,
    };
    let model = throwbot_with_ball();
    let cfg = ThrowConfiguration::from_file(repo("robots/throwbot_source.json")).unwrap();
    let enc = Encoding::new(&model, &cfg, &EncodingConfig::default()).unwrap();
    let x = enc.encode(&cfg).unwrap();
    for tracking in ["tracking_lag", "servo"] {
        let effects = EFFECT_NAMES
            .iter()
            .filter(|n| (**n != "tracking_lag" && **n != "servo") || **n == tracking)
            .map(|n| Effect::typical(n, &["r_elbow", "r_shoulder_pitch"]).unwrap())
            .collect();
        let config = ForwardModelConfig {
            effects,
            ..Default::default()
        };
        let g = ForwardModel::new(model.clone(), config).unwrap();
        let mut data = g.make_data();
        g.predict_encoded(&mut data, &enc, &x).unwrap();
        let throw = g.prepare_encoded(&mut data, &enc, &x).unwrap();
        let mut fx = g.effects().clone();
        let mut d = vec![[0.0; 2]; fx.parameters().len()];
        let values = fx.values().to_vec();
        let n = allocations(|| {
            for _ in 0..3 {
                std::hint::black_box(g.predict_encoded(&mut data, &enc, &x).unwrap());
                std::hint::black_box(g.predict_prepared(&mut data, &throw, &fx).unwrap());
                fx.set_values(&values).unwrap();
                g.effect_sensitivities_into(&mut data, &throw, &mut fx, &mut d)
                    .unwrap();
                std::hint::black_box(g.release_time_sensitivity(&mut data, &throw, &fx).unwrap());
                std::hint::black_box(
                    g.predict_encoded_with_release_sensitivity(&mut data, &enc, &x)
                        .unwrap(),
                );
            }
        });
        assert_eq!(n, 0, "{tracking}");
    }
}

#[test]
fn the_planners_objective_does_not_allocate_after_the_first_call() {
    use ballistic_fwd::{ForwardModelConfig, ThrowConfiguration};
    use throw_planner::{Correction, Planner, PlannerConfig};
    let model = throwbot_with_ball();
    let cfg = ThrowConfiguration::from_file(repo("robots/throwbot_source.json")).unwrap();
    let plain = Planner::new(
        model,
        ForwardModelConfig::default(),
        cfg.clone(),
        PlannerConfig::default(),
    )
    .unwrap();
    let mut net = rprop_mlp::Mlp::new(&[2, 5, 2], rprop_mlp::OutputActivation::Linear).unwrap();
    net.init_uniform(
        0.1,
        &mut <rand_chacha::ChaCha8Rng as rand::SeedableRng>::seed_from_u64(2),
    )
    .unwrap();
    let corrected = plain
        .clone()
        .with_correction(Correction::from_network(net, true).unwrap());
    let x = plain.encoding().encode(&cfg).unwrap();
    let mut far = x.clone();
    far[0] += 0.3; // another throw
    for p in [&plain, &corrected] {
        let mut scratch = p.make_data();
        let first = p.objective(&mut scratch, [1.8, 0.4], &x).unwrap();
        assert!(first.f.is_finite() && first.penalty == 0.0);
        let n = allocations(|| {
            for _ in 0..5 {
                std::hint::black_box(p.objective(&mut scratch, [1.8, 0.4], &x).unwrap());
                std::hint::black_box(p.objective(&mut scratch, [2.1, -0.3], &far).unwrap());
            }
        });
        assert_eq!(n, 0);
    }
}

#[test]
fn cmaes_ask_tell_do_not_allocate_after_the_first_generation() {
    use rand::SeedableRng;
    let config = cmaes::CmaesConfig::default();
    for n in [10, 40] {
        let mut es = cmaes::Cmaes::new(&config, &vec![1.0; n], 0.5).unwrap();
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(1);
        let mut fit = vec![0.0; es.population_size()];
        let mut generation = |es: &mut cmaes::Cmaes| {
            let t = es.ask(&mut rng);
            for (k, f) in fit.iter_mut().enumerate() {
                *f = es.candidate(k).iter().map(|v| v * v).sum();
            }
            es.tell(t, &fit).unwrap();
        };
        generation(&mut es);
        let gap = es.params().eigen_gap;
        // Enough generations to pass several eigendecompositions.
        let count = allocations(|| {
            for _ in 0..(3 * gap + 5) {
                generation(&mut es);
            }
        });
        assert_eq!(count, 0, "n = {n}");
    }
}

#[test]
fn rprop_epoch_does_not_allocate() {
    use rand::SeedableRng;
    let inputs: Vec<f64> = (0..34).map(|i| (i as f64 * 0.37).sin()).collect();
    let targets: Vec<f64> = (0..34).map(|i| 0.5 * (i as f64 * 0.11).cos()).collect();
    let data = rprop_mlp::Dataset::new(2, 2, inputs, targets).unwrap();
    let mut net = rprop_mlp::Mlp::new(&[2, 5, 2], rprop_mlp::OutputActivation::Tanh).unwrap();
    net.init_uniform(0.1, &mut rand_chacha::ChaCha8Rng::seed_from_u64(1))
        .unwrap();
    let mut trainer = rprop_mlp::Rprop::new(&rprop_mlp::RpropConfig::default(), &net).unwrap();
    let mut ws = net.make_data();
    let mut out = [0.0; 2];
    // Fewer than BATCH_MIN samples: the per-sample path, allocation-free from the first epoch.
    let small = data.filter(|i| i < rprop_mlp::BATCH_MIN - 1);
    let n = allocations(|| {
        for _ in 0..20 {
            trainer.step(&mut net, &mut ws, &small).unwrap();
        }
        net.predict(&mut ws, &[0.1, 0.2], &mut out).unwrap();
    });
    assert_eq!(n, 0);
    // 17 samples: the batched path sizes its buffers on the first epoch, then allocates nothing.
    trainer.step(&mut net, &mut ws, &data).unwrap();
    let n = allocations(|| {
        for _ in 0..20 {
            trainer.step(&mut net, &mut ws, &data).unwrap();
        }
    });
    assert_eq!(n, 0);
    // The batched path (k ≥ BATCH_MIN) sizes its buffers on the first epoch, then allocates
    // nothing (faer's products included).
    let k = 3 * rprop_mlp::BATCH_MIN;
    let inputs: Vec<f64> = (0..2 * k).map(|i| (i as f64 * 0.37).sin()).collect();
    let targets: Vec<f64> = (0..2 * k).map(|i| 0.5 * (i as f64 * 0.11).cos()).collect();
    let big = rprop_mlp::Dataset::new(2, 2, inputs, targets).unwrap();
    let mut net = rprop_mlp::Mlp::new(&[2, 16, 8, 2], rprop_mlp::OutputActivation::Tanh).unwrap();
    net.init_uniform(0.3, &mut rand_chacha::ChaCha8Rng::seed_from_u64(2))
        .unwrap();
    let mut trainer = rprop_mlp::Rprop::new(&rprop_mlp::RpropConfig::default(), &net).unwrap();
    let mut ws = net.make_data();
    trainer.step(&mut net, &mut ws, &big).unwrap();
    let n = allocations(|| {
        for _ in 0..5 {
            trainer.step(&mut net, &mut ws, &big).unwrap();
        }
    });
    assert_eq!(n, 0);
}
