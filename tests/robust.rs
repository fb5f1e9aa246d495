//! Jitter-robust planning: plans that still hit, whose landing moves less when the hand opens
//! early or late, and the hit probability a plan reports against a Monte-Carlo of the jitter.

use ballistic_fwd::ForwardModelConfig;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, Normal};
use throw_planner::{Planner, PlannerConfig, RobustConfig, ThrowPlan};

use crate::ballistic::{source, throwbot};
use crate::planner::{nominal_planner, planner};

fn distance(a: [f64; 2], b: [f64; 2]) -> f64 {
    (a[0] - b[0]).hypot(a[1] - b[1])
}

const TARGETS: [[f64; 2]; 6] = [
    [1.6, 0.2],
    [2.1, -0.5],
    [1.3, 0.7],
    [2.4, 0.0],
    [1.1, -0.8],
    [1.9, 0.9],
];

#[test]
fn default_plans_still_hit_and_forgive_the_jitter_better_than_the_paper_s() {
    let (nominal, robust) = (nominal_planner(), planner());
    assert_eq!(robust.config().robust, Some(RobustConfig::default()));
    let sigma = RobustConfig::default().release_jitter;
    let (mut nominal_sum, mut robust_sum) = (0.0, 0.0);
    for target in TARGETS {
        let a = nominal.plan(target).unwrap();
        let b = robust.plan(target).unwrap();
        for p in [&a, &b] {
            assert!(distance(p.corrected_landing, target) <= 1e-3, "{target:?}");
            assert!(p.feasibility.is_feasible(), "{target:?}");
        }
        let (sa, sb) = (a.jitter_spread(sigma), b.jitter_spread(sigma));
        assert!(sb <= sa, "{target:?}: {sb} vs nominal {sa}");
        nominal_sum += sa;
        robust_sum += sb;
    }
    // Over these targets it finds far better throws, not only the same ones.
    assert!(
        robust_sum < 0.5 * nominal_sum,
        "spread {robust_sum} vs nominal {nominal_sum}"
    );
}

#[test]
fn a_near_throw_is_pulled_onto_the_target_without_waiting_for_the_search() {
    // With a robust search of one evaluation, what is left is the hand-over: the nominal
    // search's first feasible throw within 10 cm, pulled onto the target by Gauss-Newton steps.
    let config = PlannerConfig {
        robust: Some(RobustConfig {
            max_evaluations: 1,
            ..RobustConfig::default()
        }),
        ..PlannerConfig::default()
    };
    let pulled = Planner::new(throwbot(), ForwardModelConfig::default(), source(), config).unwrap();
    let nominal = nominal_planner();
    let (mut fewer, mut total_pulled, mut total_nominal) = (0, 0, 0);
    for target in TARGETS {
        let a = nominal.plan(target).unwrap();
        let b = pulled.plan(target).unwrap();
        assert!(distance(b.corrected_landing, target) <= 1e-3, "{target:?}");
        assert!(b.feasibility.is_feasible(), "{target:?}");
        fewer += usize::from(b.evaluations < a.evaluations);
        total_pulled += b.evaluations;
        total_nominal += a.evaluations;
    }
    assert!(fewer >= 5, "{fewer} of 6 in fewer evaluations");
    assert!(
        2 * total_pulled < total_nominal,
        "{total_pulled} evaluations against {total_nominal}"
    );
}

/// The fraction of `n` jittered throws of `plan` (the forward model with the hand opening
/// `δ ~ N(0, σ²)` late) that land within `radius` of its target.
fn monte_carlo_hits(planner: &Planner, plan: &ThrowPlan, radius: f64, sigma: f64, n: usize) -> f64 {
    let g = planner.forward_model();
    let mut data = g.make_data();
    let throw = g.prepare(&mut data, &plan.configuration).unwrap();
    let normal = Normal::new(0.0, sigma).unwrap();
    let mut rng = ChaCha8Rng::seed_from_u64(3);
    let mut hits = 0;
    for _ in 0..n {
        let shift = normal.sample(&mut rng);
        let p = g
            .predict_prepared_shifted(&mut data, &throw, g.effects(), shift)
            .unwrap();
        if distance(p.landing, plan.target) <= radius {
            hits += 1;
        }
    }
    hits as f64 / n as f64
}

#[test]
fn the_reported_hit_probability_matches_a_monte_carlo_of_the_jitter() {
    let p = nominal_planner();
    let sigma = 0.014;
    for (target, radius) in [
        ([1.6, 0.2], 0.1065),
        ([2.1, -0.5], 0.05),
        ([1.3, 0.7], 0.1065),
    ] {
        let plan = p.plan(target).unwrap();
        let want = plan.hit_probability(radius, sigma);
        let n = 4000;
        let got = monte_carlo_hits(&p, &plan, radius, sigma, n);
        let se = (want * (1.0 - want) / n as f64).sqrt().max(1e-3);
        assert!(
            (got - want).abs() < 4.0 * se + 0.01,
            "{target:?}: reported {want}, Monte-Carlo {got}"
        );
        assert!(want > 0.05 && want < 1.0, "{target:?}: {want}");
    }
}

#[test]
fn the_hit_probability_has_its_closed_forms() {
    let mut plan = nominal_planner().plan([1.6, 0.2]).unwrap();
    // On target and to first order: P(|s|·|δ| ≤ R) = erf(R / (√2·σ·|s|)); at R = σ|s| that is
    // 0.682689….
    plan.corrected_landing = plan.target;
    assert!(plan.release_time_curvature[0].abs() > 0.0);
    plan.release_time_curvature = [0.0; 2];
    let sigma = 0.014;
    let spread = plan.jitter_spread(sigma);
    assert!((plan.hit_probability(spread, sigma) - 0.682_689_492).abs() < 1e-3);
    assert!((plan.hit_probability(2.0 * spread, sigma) - 0.954_499_736).abs() < 1e-3);
    // No jitter: inside or not.
    assert_eq!(plan.hit_probability(1e-9, 0.0), 1.0);
    plan.corrected_landing[0] += 0.01;
    assert_eq!(plan.hit_probability(0.005, 0.0), 0.0);
    // Off target by more than the radius across the jitter's line: never a hit.
    let s = plan.release_time_sensitivity;
    let n = [-s[1] / s[0].hypot(s[1]), s[0] / s[0].hypot(s[1])];
    plan.corrected_landing = [plan.target[0] + 0.2 * n[0], plan.target[1] + 0.2 * n[1]];
    assert_eq!(plan.hit_probability(0.1, sigma), 0.0);
}

#[test]
fn robust_settings_are_checked() {
    for bad in [
        RobustConfig {
            release_jitter: -0.01,
            ..RobustConfig::default()
        },
        RobustConfig {
            release_jitter: f64::NAN,
            ..RobustConfig::default()
        },
        RobustConfig {
            max_evaluations: 0,
            ..RobustConfig::default()
        },
        RobustConfig {
            sigma: 0.0,
            ..RobustConfig::default()
        },
    ] {
        let config = PlannerConfig {
            robust: Some(bad.clone()),
            ..PlannerConfig::default()
        };
        assert!(config.validate().is_err(), "{bad:?}");
    }
    let json = r#"{"robust": {"release_jitter": 0.01}}"#;
    let c = PlannerConfig::from_json(json).unwrap();
    assert_eq!(c.robust.unwrap().max_evaluations, 1000);
    // A planner switched either way plans as one built so (a bad setting refused as by `new`).
    let switched = planner().with_robust(None).unwrap();
    assert_eq!(
        switched.plan([1.6, 0.2]).unwrap(),
        nominal_planner().plan([1.6, 0.2]).unwrap()
    );
    let back = switched.with_robust(Some(RobustConfig::default())).unwrap();
    assert_eq!(
        back.plan([1.6, 0.2]).unwrap(),
        planner().plan([1.6, 0.2]).unwrap()
    );
    let bad = RobustConfig {
        sigma: 0.0,
        ..RobustConfig::default()
    };
    assert!(matches!(
        planner().with_robust(Some(bad)),
        Err(throw_planner::PlanError::InvalidConfig { .. })
    ));
    // On by default; `null` is the paper's planner.
    assert!(PlannerConfig::from_json("{}").unwrap().robust.is_some());
    assert!(
        PlannerConfig::from_json(r#"{"robust": null}"#)
            .unwrap()
            .robust
            .is_none()
    );
}
