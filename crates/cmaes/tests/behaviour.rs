//! Convergence, invariance, bounds, restarts, protocol errors, resumability.

#![allow(clippy::unwrap_used, clippy::expect_used)] // test code: a failed unwrap is a failed test

use cmaes::test_functions::{ellipsoid, rastrigin, rosenbrock, sphere};
use cmaes::{
    BoundHandling, Bounds, Cmaes, CmaesConfig, Error, Restarts, Termination, minimize,
    minimize_with_restarts,
};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

/// An objective.
type Objective = fn(&[f64]) -> f64;

fn target(t: f64, budget: u64) -> CmaesConfig {
    let mut c = CmaesConfig::default();
    c.stop.target_f = Some(t);
    c.stop.max_evaluations = Some(budget);
    c
}

fn rng(seed: u64) -> ChaCha8Rng {
    ChaCha8Rng::seed_from_u64(seed)
}

#[test]
fn sphere_ellipsoid_rosenbrock_converge_within_budgets() {
    // Budgets: about 2x the median evaluations measured by benches/cmaes_quality.rs.
    let cases: [(Objective, usize, u64); 3] = [
        (sphere, 10, 3_000),
        (ellipsoid, 10, 9_000),
        (rosenbrock, 10, 11_000),
    ];
    for (f, n, budget) in cases {
        let r = minimize(&target(1e-10, budget), &vec![3.0; n], 2.0, &mut rng(3), f).unwrap();
        assert_eq!(r.termination, Termination::TargetF, "{r:?}");
        assert!(r.best_f < 1e-10 && r.evaluations <= budget);
    }
}

#[test]
fn same_seed_same_run_bit_for_bit() {
    let a = minimize(
        &target(1e-10, 5000),
        &[1.0; 6],
        0.5,
        &mut rng(9),
        rosenbrock,
    )
    .unwrap();
    let b = minimize(
        &target(1e-10, 5000),
        &[1.0; 6],
        0.5,
        &mut rng(9),
        rosenbrock,
    )
    .unwrap();
    assert_eq!(a, b);
}

#[test]
fn invariant_under_strictly_monotone_transformation_of_f() {
    // Only ranks matter: the same seed gives the identical sequence of candidates.
    let mut c = CmaesConfig::default();
    c.stop.max_generations = Some(60);
    c.stop.tol_fun = None;
    c.stop.tol_hist_fun = None;
    let run = |g: &dyn Fn(f64) -> f64| {
        let mut es = Cmaes::new(&c, &[2.0; 5], 1.0).unwrap();
        let mut r = rng(4);
        let mut xs = Vec::new();
        while es.should_stop().is_none() {
            let t = es.ask(&mut r);
            let f: Vec<f64> = (0..es.population_size())
                .map(|k| g(ellipsoid(es.candidate(k))))
                .collect();
            xs.extend_from_slice(es.candidates());
            es.tell(t, &f).unwrap();
        }
        xs
    };
    let plain = run(&|v| v);
    let transformed = run(&|v: f64| (v + 1.0).ln() * 3.0 - 7.0);
    assert_eq!(plain, transformed);
}

#[test]
fn rotated_ellipsoid_costs_the_same_as_axis_parallel() {
    // A fixed random rotation (Gram-Schmidt of a seeded matrix).
    let n = 8;
    let mut r = rng(77);
    let mut q: Vec<Vec<f64>> = (0..n)
        .map(|_| {
            (0..n)
                .map(|_| rand::Rng::sample(&mut r, rand_distr::StandardNormal))
                .collect()
        })
        .collect();
    for i in 0..n {
        for j in 0..i {
            let d: f64 = (0..n).map(|k| q[i][k] * q[j][k]).sum();
            let qj = q[j].clone();
            for (a, b) in q[i].iter_mut().zip(&qj) {
                *a -= d * b;
            }
        }
        let norm: f64 = q[i].iter().map(|v| v * v).sum::<f64>().sqrt();
        q[i].iter_mut().for_each(|v| *v /= norm);
    }
    let rotated = |x: &[f64]| {
        let y: Vec<f64> = (0..n)
            .map(|i| (0..n).map(|k| q[i][k] * x[k]).sum())
            .collect();
        ellipsoid(&y)
    };
    let seeds = 10;
    let mean_evals = |f: &dyn Fn(&[f64]) -> f64| {
        (0..seeds)
            .map(|s| {
                minimize(&target(1e-8, 100_000), &[3.0; 8], 2.0, &mut rng(100 + s), f)
                    .unwrap()
                    .evaluations as f64
            })
            .sum::<f64>()
            / seeds as f64
    };
    let a = mean_evals(&ellipsoid);
    let b = mean_evals(&rotated);
    // Rotation invariance: equal in distribution; 10 seeds each agree within 10 %.
    assert!((a / b - 1.0).abs() < 0.10, "axis-parallel {a}, rotated {b}");
}

#[test]
fn optimum_on_a_bound_is_found_and_no_candidate_leaves_the_box() {
    let n = 4;
    let mut c = target(1e-12, 20_000);
    c.bounds = Some(Bounds {
        lower: vec![1.0, -5.0, -5.0, 0.5],
        upper: vec![5.0, 5.0, -2.0, 1.5],
    });
    let mut es = Cmaes::new(&c, &[3.0, 0.0, -3.0, 1.0], 1.0).unwrap();
    let mut r = rng(5);
    // Shifted sphere whose unconstrained optimum (0, 1, 0, 2) lies outside: the constrained one
    // is (1, 1, -2, 1.5) with f = 1 + 4 + 0.25.
    let f = |x: &[f64]| x[0] * x[0] + (x[1] - 1.0).powi(2) + x[2] * x[2] + (x[3] - 2.0).powi(2);
    let b = c.bounds.clone().unwrap();
    while es.should_stop().is_none() && es.evaluations() < 20_000 {
        let t = es.ask(&mut r);
        let fit: Vec<f64> = (0..es.population_size())
            .map(|k| {
                let x = es.candidate(k);
                for i in 0..n {
                    assert!(x[i] >= b.lower[i] && x[i] <= b.upper[i], "{x:?}");
                }
                f(x)
            })
            .collect();
        es.tell(t, &fit).unwrap();
    }
    let (x, fb) = es.best();
    assert!((fb - 5.25).abs() < 1e-9, "{fb} at {x:?}");
    assert!((x[0] - 1.0).abs() < 1e-6 && (x[2] + 2.0).abs() < 1e-6 && (x[3] - 1.5).abs() < 1e-6);
}

#[test]
fn penalty_mode_hands_out_raw_candidates_for_the_callers_penalty() {
    let mut c = target(1e-9, 20_000);
    let bounds = Bounds {
        lower: vec![1.0; 3],
        upper: vec![4.0; 3],
    };
    c.bounds = Some(bounds.clone());
    c.bound_handling = BoundHandling::Penalty;
    let w = [1e3; 3];
    let f = |x: &[f64]| sphere(x) - 3.0 + bounds.penalty(x, &w);
    let r = minimize(&c, &[2.0; 3], 1.0, &mut rng(6), f).unwrap();
    assert!(
        r.best_x.iter().all(|&v| (v - 1.0).abs() < 1e-4),
        "{:?}",
        r.best_x
    );
}

#[test]
fn fixed_variables_stay_fixed_and_work_with_bounds() {
    let mut c = target(1e-10, 20_000);
    c.fixed = vec![(1, 0.5)];
    c.bounds = Some(Bounds {
        lower: vec![-1.0, 0.0, 0.2],
        upper: vec![1.0, 1.0, 3.0],
    });
    let f = |x: &[f64]| {
        assert_eq!(x[1], 0.5);
        x[0] * x[0] + (x[2] - 0.2).powi(2)
    };
    let r = minimize(&c, &[0.5, 0.9, 1.0], 0.3, &mut rng(8), f).unwrap();
    assert_eq!(r.best_x[1], 0.5);
    assert!(r.best_f < 1e-10);
}

#[test]
fn non_finite_fitness_ranks_worst_and_is_counted() {
    // Half the space "fails" (a throw that never lands): NaN there.
    let f = |x: &[f64]| if x[0] > 2.5 { f64::NAN } else { sphere(x) };
    let r = minimize(
        &target(1e-10, 20_000),
        &[2.4, 1.0, 1.0],
        1.0,
        &mut rng(2),
        f,
    )
    .unwrap();
    assert!(r.non_finite > 0);
    assert!(r.best_f < 1e-10, "{r:?}");
    // An all-failing generation does not poison the state.
    let mut es = Cmaes::new(&CmaesConfig::default(), &[1.0; 3], 1.0).unwrap();
    let t = es.ask(&mut rng(1));
    es.tell(t, &vec![f64::INFINITY; es.population_size()])
        .unwrap();
    assert!(es.sigma().is_finite() && es.covariance().iter().all(|v| v.is_finite()));
    assert_eq!(es.non_finite_evaluations(), es.population_size() as u64);
}

#[test]
fn ipop_solves_rastrigin_10d_in_most_seeds() {
    let mut ok = 0;
    for seed in 0..5 {
        let r = minimize_with_restarts(
            &target(1e-8, 1_000_000),
            &[3.0; 10],
            2.0,
            Restarts::Ipop {
                max_restarts: 10,
                factor: 2.0,
            },
            &mut rng(seed),
            rastrigin,
        )
        .unwrap();
        if r.best_f < 1e-8 {
            ok += 1;
        }
    }
    assert!(ok >= 4, "{ok}/5");
}

#[test]
fn bipop_finds_the_sphere() {
    let r = minimize_with_restarts(
        &target(1e-10, 50_000),
        &[3.0; 5],
        2.0,
        Restarts::Bipop { max_restarts: 4 },
        &mut rng(1),
        sphere,
    )
    .unwrap();
    assert!(r.best_f < 1e-10);
}

#[test]
fn protocol_errors_are_typed() {
    let mut es = Cmaes::new(&CmaesConfig::default(), &[1.0; 4], 1.0).unwrap();
    let mut r = rng(1);
    let t = es.ask(&mut r);
    assert!(matches!(
        es.tell(t, &[0.0; 3]),
        Err(Error::DimensionMismatch { .. })
    ));
    let stale = es.ask(&mut r);
    let fresh = es.ask(&mut r); // re-asking discards the pending generation
    let l = es.population_size();
    assert!(matches!(
        es.tell(stale, &vec![1.0; l]),
        Err(Error::WrongToken { pending: true, .. })
    ));
    es.tell(fresh, &vec![1.0; l]).unwrap();
    let mut other = Cmaes::new(&CmaesConfig::default(), &[1.0; 4], 1.0).unwrap();
    let foreign = other.ask(&mut r);
    assert!(matches!(
        es.tell(foreign, &vec![1.0; l]),
        Err(Error::WrongToken { pending: false, .. })
    ));
    let t = es.ask(&mut r);
    assert_eq!(t.number(), 1);
    es.tell(t, &vec![1.0; l]).unwrap();
}

#[test]
fn bad_inputs_are_typed_errors() {
    let c = CmaesConfig::default();
    assert!(matches!(Cmaes::new(&c, &[], 1.0), Err(Error::EmptyProblem)));
    assert!(matches!(
        Cmaes::new(&c, &[1.0], 0.0),
        Err(Error::InvalidSigma(_))
    ));
    assert!(matches!(
        Cmaes::new(&c, &[f64::NAN], 1.0),
        Err(Error::NonFinite { .. })
    ));
    let mut b = c.clone();
    b.bounds = Some(Bounds {
        lower: vec![1.0],
        upper: vec![0.0],
    });
    assert!(matches!(
        Cmaes::new(&b, &[0.5], 1.0),
        Err(Error::InvalidBounds { .. })
    ));
    let mut f = c.clone();
    f.fixed = vec![(0, 1.0)];
    assert!(matches!(
        Cmaes::new(&f, &[0.5], 1.0),
        Err(Error::EmptyProblem)
    ));
    // A start outside the box would be folded into it by the transformation: refused, with
    // the coordinate, in either direction; on the bound is inside. Penalty mode starts anywhere.
    let mut boxed = c.clone();
    boxed.bounds = Some(Bounds {
        lower: vec![0.0, -1.0],
        upper: vec![1.0, 1.0],
    });
    assert!(matches!(
        Cmaes::new(&boxed, &[0.5, 1.5], 1.0),
        Err(Error::StartOutsideBounds { index: 1, value, .. }) if value == 1.5
    ));
    assert!(matches!(
        Cmaes::new(&boxed, &[-0.1, 0.0], 1.0),
        Err(Error::StartOutsideBounds { index: 0, .. })
    ));
    assert!(Cmaes::new(&boxed, &[0.0, 1.0], 1.0).is_ok());
    boxed.bound_handling = BoundHandling::Penalty;
    assert!(Cmaes::new(&boxed, &[0.5, 1.5], 1.0).is_ok());
    let not_spd = [1.0, 2.0, 2.0, 1.0];
    assert!(matches!(
        Cmaes::with_covariance(&c, &[0.0; 2], 1.0, &not_spd),
        Err(Error::InvalidCovariance)
    ));
    let asym = [1.0, 0.5, 0.0, 1.0];
    assert!(matches!(
        Cmaes::with_covariance(&c, &[0.0; 2], 1.0, &asym),
        Err(Error::InvalidCovariance)
    ));
}

#[test]
fn warm_start_from_covariance_converges_faster() {
    // A covariance shaped like the ellipsoid's inverse Hessian.
    let n = 6;
    let mut cov = vec![0.0; n * n];
    for i in 0..n {
        cov[i * n + i] = 1.0 / 1e6f64.powf(i as f64 / (n as f64 - 1.0));
    }
    // Start where every coordinate contributes equally: the warm start then faces a sphere,
    // the cold one must first learn the condition number 1e6.
    let x0: Vec<f64> = (0..n).map(|i| cov[i * n + i].sqrt()).collect();
    let c = target(1e-10, 50_000);
    let cold = minimize(&c, &x0, 1.0, &mut rng(3), ellipsoid).unwrap();
    let mut es = Cmaes::with_covariance(&c, &x0, 1.0, &cov).unwrap();
    let warm = cmaes::run(&mut es, &mut rng(3), &mut ellipsoid, &mut |_| {}).unwrap();
    assert!(warm.best_f < 1e-10);
    // Measured: warm 1044, cold 2016 evaluations.
    assert!(
        warm.evaluations * 3 < cold.evaluations * 2,
        "warm {} cold {}",
        warm.evaluations,
        cold.evaluations
    );
}

#[test]
fn resumed_run_is_bit_identical() {
    let c = target(1e-10, 10_000);
    let drive = |es: &mut Cmaes, r: &mut ChaCha8Rng, gens: usize| {
        for _ in 0..gens {
            let t = es.ask(r);
            let f: Vec<f64> = (0..es.population_size())
                .map(|k| rosenbrock(es.candidate(k)))
                .collect();
            es.tell(t, &f).unwrap();
        }
    };
    let mut a = Cmaes::new(&c, &[0.0; 5], 0.5).unwrap();
    let mut ra = rng(11);
    drive(&mut a, &mut ra, 30);
    // Serialise optimiser and RNG, resume both.
    let saved = serde_json::to_string(&(&a, &ra)).unwrap();
    drive(&mut a, &mut ra, 40);
    let (mut b, mut rb): (Cmaes, ChaCha8Rng) = serde_json::from_str(&saved).unwrap();
    drive(&mut b, &mut rb, 40);
    assert_eq!(a.mean(), b.mean());
    assert_eq!(a.sigma().to_bits(), b.sigma().to_bits());
    assert_eq!(a.covariance(), b.covariance());
    assert_eq!(a.best().1.to_bits(), b.best().1.to_bits());
}

#[test]
fn covariance_stays_symmetric_positive_definite() {
    let mut es = Cmaes::new(&CmaesConfig::default(), &[3.0; 7], 2.0).unwrap();
    let mut r = rng(21);
    for _ in 0..300 {
        let t = es.ask(&mut r);
        let f: Vec<f64> = (0..es.population_size())
            .map(|k| ellipsoid(es.candidate(k)))
            .collect();
        es.tell(t, &f).unwrap();
        let c = es.covariance();
        for i in 0..7 {
            assert!(c[i * 7 + i] > 0.0);
            for j in 0..7 {
                assert!(
                    (c[i * 7 + j] - c[j * 7 + i]).abs() <= 1e-12 * (c[i * 7 + i] + c[j * 7 + j])
                );
            }
        }
        assert!(es.axis_ratio().is_finite() && es.axis_ratio() >= 1.0);
        if es.should_stop().is_some() {
            break;
        }
    }
}

/// Whether the column-major n×n `c` is positive definite (a Cholesky factorisation succeeds).
fn positive_definite(c: &[f64], n: usize) -> bool {
    let mut l = vec![0.0; n * n];
    for j in 0..n {
        let mut d = c[j * n + j];
        for k in 0..j {
            d -= l[k * n + j] * l[k * n + j];
        }
        if d.is_nan() || d <= 0.0 {
            return false;
        }
        let d = d.sqrt();
        l[j * n + j] = d;
        for i in j + 1..n {
            let mut v = c[j * n + i];
            for k in 0..j {
                v -= l[k * n + i] * l[k * n + j];
            }
            l[j * n + i] = v / d;
        }
    }
    true
}

/// Runs `es` on `f` until it stops, checking after every generation that C is exactly symmetric
/// and that the sampling basis is refreshed every `eigen_gap` generations, and at every
/// decomposition that C is positive definite.
fn check_covariance_until_stop(es: &mut Cmaes, f: impl Fn(&[f64]) -> f64, seed: u64) {
    let n = es.dim();
    let gap = es.params().eigen_gap;
    let mut r = rng(seed);
    while es.should_stop().is_none() {
        let t = es.ask(&mut r);
        let fit: Vec<f64> = (0..es.population_size())
            .map(|k| f(es.candidate(k)))
            .collect();
        es.tell(t, &fit).unwrap();
        let g = es.generation();
        assert_eq!(
            es.eigen_generation(),
            g - g % gap,
            "generation {g}, gap {gap}"
        );
        let c = es.covariance();
        for i in 0..n {
            for j in 0..i {
                assert_eq!(c[i * n + j], c[j * n + i], "generation {g}");
            }
        }
        // C as it was decomposed (between decompositions it only feeds the diagonal tests).
        if g.is_multiple_of(gap) {
            assert!(
                positive_definite(c, n),
                "C not positive definite at generation {g}"
            );
        }
    }
}

/// The default decomposes C only every `⌊1/(n(c₁+c_μ))⌋` generations (11 at n = 100). Started
/// from the inverse Hessian of the ellipsoid of condition 1e6 at n = 100 (so C is that
/// ill-conditioned from the first generation on), C stays exactly symmetric, is positive
/// definite at every decomposition, never needs a repair, and the run reaches the target with
/// C's conditioning kept.
#[test]
fn lazy_schedule_keeps_c_sound_on_the_100d_ellipsoid() {
    let n = 100;
    let mut cov = vec![0.0; n * n];
    for i in 0..n {
        cov[i * n + i] = 1e6f64.powf(-(i as f64) / (n as f64 - 1.0));
    }
    let config = target(1e-8, 100_000);
    let mut es = Cmaes::with_covariance(&config, &vec![1.0; n], 1.0, &cov).unwrap();
    check_covariance_until_stop(&mut es, ellipsoid, 5);
    assert_eq!(es.params().eigen_gap, 11);
    assert_eq!(
        es.should_stop(),
        Some(Termination::TargetF),
        "{}",
        es.best().1
    );
    assert_eq!(es.covariance_repairs(), 0);
    assert!(
        es.axis_ratio() > 300.0,
        "C kept the ellipsoid's shape: {}",
        es.axis_ratio()
    );
}

/// A Hessian of condition 1e20 drives C past condition 1e14 (ConditionCov) with the lazy
/// schedule, and C is symmetric positive definite all the way there.
#[test]
fn lazy_schedule_keeps_c_sound_up_to_condition_1e14() {
    let n = 20;
    let ill = |x: &[f64]| {
        x.iter()
            .enumerate()
            .map(|(i, v)| 1e20f64.powf(i as f64 / (n as f64 - 1.0)) * v * v)
            .sum::<f64>()
    };
    let config = CmaesConfig {
        stop: cmaes::StopConfig {
            tol_condition: Some(1e14),
            max_evaluations: Some(400_000),
            ..cmaes::StopConfig::without_tolerances()
        },
        ..CmaesConfig::default()
    };
    let mut es = Cmaes::new(&config, &vec![1.0; n], 1.0).unwrap();
    check_covariance_until_stop(&mut es, ill, 3);
    assert!(es.params().eigen_gap > 1);
    assert_eq!(es.should_stop(), Some(Termination::ConditionCov));
    assert_eq!(es.covariance_repairs(), 0);
}

/// Above 128 dimensions C is decomposed by faer's solver instead of the crate's own: the run
/// still makes progress and keeps C symmetric with a finite axis ratio.
#[test]
fn large_dimensions_use_the_other_eigensolver_soundly() {
    let n = 140;
    let mut es = Cmaes::new(&CmaesConfig::default(), &vec![1.0; n], 0.5).unwrap();
    let mut r = rng(8);
    let start = sphere(&vec![1.0; n]);
    for _ in 0..15 {
        let t = es.ask(&mut r);
        let f: Vec<f64> = (0..es.population_size())
            .map(|k| sphere(es.candidate(k)))
            .collect();
        es.tell(t, &f).unwrap();
    }
    assert!(es.best().1 < 0.8 * start, "{} vs {start}", es.best().1);
    let c = es.covariance();
    for i in 0..n {
        for j in 0..i {
            assert_eq!(c[i * n + j], c[j * n + i]);
        }
    }
    assert!(es.axis_ratio().is_finite() && es.axis_ratio() >= 1.0);
}

#[cfg(feature = "rayon")]
#[test]
fn parallel_evaluation_is_identical_to_serial() {
    let c = target(1e-10, 20_000);
    let serial = minimize(&c, &[1.0; 8], 0.5, &mut rng(13), rosenbrock).unwrap();
    let parallel = cmaes::minimize_parallel(&c, &[1.0; 8], 0.5, &mut rng(13), rosenbrock).unwrap();
    assert_eq!(serial, parallel);
}

/// Runs `f` to its end with the given stopping configuration.
fn stop_reason(f: impl Fn(&[f64]) -> f64, stop: cmaes::StopConfig, seed: u64) -> Termination {
    let c = CmaesConfig {
        stop,
        ..Default::default()
    };
    minimize(&c, &[1.0; 4], 0.5, &mut rng(seed), f)
        .unwrap()
        .termination
}

#[test]
fn each_stopping_criterion_fires() {
    use cmaes::StopConfig;
    let none = StopConfig::without_tolerances();
    let budget = StopConfig {
        max_evaluations: Some(800),
        ..none.clone()
    };
    assert_eq!(stop_reason(sphere, budget, 1), Termination::MaxEvaluations);
    let gens = StopConfig {
        max_generations: Some(7),
        ..none.clone()
    };
    assert_eq!(stop_reason(sphere, gens, 1), Termination::MaxGenerations);
    assert_eq!(
        stop_reason(sphere, StopConfig::default(), 1),
        Termination::TolFun
    );
    let hist = StopConfig {
        tol_hist_fun: Some(1e-12),
        ..none.clone()
    };
    assert_eq!(stop_reason(sphere, hist, 1), Termination::TolHistFun);
    let tolx = StopConfig {
        tol_x: Some(1e-11),
        ..none.clone()
    };
    assert_eq!(stop_reason(sphere, tolx, 1), Termination::TolX);
    // A linear function without minimum: σ grows without bound.
    let up = StopConfig {
        tol_up_sigma: Some(1e20),
        ..none.clone()
    };
    assert_eq!(
        stop_reason(|x: &[f64]| -x[0], up, 1),
        Termination::TolUpSigma
    );
    // Condition 1e20 of the Hessian drives C's condition past 1e14.
    let cond = StopConfig {
        tol_condition: Some(1e14),
        ..none.clone()
    };
    let ill = |x: &[f64]| x[0] * x[0] + 1e20 * x[1] * x[1] + x[2] * x[2] + x[3] * x[3];
    assert_eq!(stop_reason(ill, cond, 1), Termination::ConditionCov);
    // Pure noise: neither the best nor the median fitness improves.
    let stag = StopConfig {
        tol_stagnation: Some(40),
        max_generations: Some(5000),
        ..none.clone()
    };
    let noise = |x: &[f64]| ((x[0] * 1e4).sin() * 1e6).fract();
    assert_eq!(stop_reason(noise, stag, 1), Termination::Stagnation);
    // Converged to the resolution of f64: adding steps no longer moves the mean.
    let effect = StopConfig {
        no_effect: true,
        tol_stagnation: Some(50_000),
        max_generations: Some(20_000),
        ..none
    };
    let r = stop_reason(sphere, effect, 1);
    assert!(
        matches!(r, Termination::NoEffectAxis | Termination::NoEffectCoord),
        "{r:?}"
    );
}

/// Stagnation stops at the first generation where, over a window of `w` generations, the median
/// of the last 20 % of both the best and the median fitness history is no better than the median
/// of the first 20 %, checked here against a brute-force recomputation on fitness values the test
/// chooses (a slow drift with noise, so that the criterion holds late and only for a while).
#[test]
fn stagnation_stops_where_the_brute_force_medians_say() {
    use cmaes::StopConfig;
    use rand::Rng;
    for (window, seed) in [(40u64, 1u64), (57, 2), (200, 3)] {
        let stop = StopConfig {
            tol_stagnation: Some(window),
            max_generations: Some(3000),
            ..StopConfig::without_tolerances()
        };
        let config = CmaesConfig {
            stop,
            ..Default::default()
        };
        let mut es = Cmaes::new(&config, &[0.0; 5], 1.0).unwrap();
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let lambda = es.population_size();
        let (mut best, mut median) = (Vec::new(), Vec::new());
        let mut fitness = vec![0.0; lambda];
        let mut expected = None;
        while es.should_stop().is_none() {
            let t = es.ask(&mut rng);
            let g = best.len() as f64;
            for f in fitness.iter_mut() {
                // Improving slowly for a while, then flat, plus noise and a failed evaluation.
                *f = (300.0 - g).max(0.0) * 0.02 + rng.random_range(0.0..1.0);
            }
            fitness[0] = f64::NAN;
            es.tell(t, &fitness).unwrap();
            let mut sorted: Vec<f64> = fitness
                .iter()
                .map(|&f| if f.is_finite() { f } else { f64::INFINITY })
                .collect();
            sorted.sort_by(f64::total_cmp);
            best.push(sorted[0]);
            median.push(sorted[lambda / 2]);
            let w = window as usize;
            if expected.is_none() && best.len() > w {
                let k = (0.2 * window as f64).ceil() as usize;
                let med = |h: &[f64]| {
                    let mut v = h.to_vec();
                    v.sort_by(f64::total_cmp);
                    v[v.len() / 2]
                };
                let stuck = |h: &[f64]| {
                    let span = &h[h.len() - w - 1..];
                    med(&span[span.len() - k..]) >= med(&span[..k])
                };
                if stuck(&best) && stuck(&median) {
                    expected = Some(best.len() as u64);
                }
            }
        }
        assert_eq!(
            es.should_stop(),
            Some(Termination::Stagnation),
            "window {window}"
        );
        assert_eq!(Some(es.generation()), expected, "window {window}");
        // It held late, not at the first full window: the sliding windows were exercised.
        assert!(
            es.generation() > 2 * window,
            "window {window}: {}",
            es.generation()
        );
    }
}
