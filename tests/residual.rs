//! The residual correction on the throw's features: found where the gap has structure, not
//! where it is noise, never worse than no correction on its own leave-one-out error, and planned
//! through.

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, Normal};
use throw_planner::{
    LogEntry, Planner, ResidualConfig, ResidualCorrection, ResidualForm, ThrowLog, features,
};

use crate::planner::planner;

fn distance(a: [f64; 2], b: [f64; 2]) -> f64 {
    (a[0] - b[0]).hypot(a[1] - b[1])
}

/// A robot whose landings differ from the model's by a smooth function of the release: a lower
/// release lands shorter, a throw to the left drifts further left.
fn truth(p: &ballistic_fwd::Prediction) -> [f64; 2] {
    let f = features(p);
    [
        p.landing[0] + 0.05 + 0.25 * (f[7] - 1.0),
        p.landing[1] + 0.08 * f[4],
    ]
}

/// 20 plans over the operating range: their targets, configurations and predictions.
fn plans(planner: &Planner) -> Vec<(LogEntry, ballistic_fwd::Prediction)> {
    let mut out = Vec::new();
    for i in 0..5 {
        for j in 0..4 {
            let target = [1.05 + 1.4 * i as f64 / 4.0, -0.95 + 1.9 * j as f64 / 3.0];
            let plan = planner.plan(target).unwrap();
            let p = planner
                .forward_model()
                .predict(&plan.configuration)
                .unwrap();
            let e = LogEntry::new(
                target,
                plan.configuration,
                plan.predicted_landing,
                p.landing,
            );
            out.push((e, p));
        }
    }
    out
}

/// The plans' log, landed by `land`.
fn log_of(
    plans: &[(LogEntry, ballistic_fwd::Prediction)],
    land: &mut dyn FnMut(&ballistic_fwd::Prediction) -> [f64; 2],
) -> ThrowLog {
    let mut log = ThrowLog::new();
    for (e, p) in plans {
        let mut e = e.clone();
        e.measured_landing = land(p);
        log.push(e).unwrap();
    }
    log
}

/// The correction of `log` with the default settings, for `planner`'s forward model.
fn fit(log: &ThrowLog, planner: &Planner) -> ResidualCorrection {
    ResidualCorrection::fit(
        log.entries(),
        planner.forward_model(),
        &ResidualConfig::default(),
    )
    .unwrap()
}

#[test]
fn a_gap_with_structure_is_corrected_and_planned_through() {
    let plain = planner();
    let log = log_of(&plans(&plain), &mut truth);
    let r = fit(&log, &plain);
    let report = r.report().unwrap();
    assert_eq!(report.samples, 20);
    assert!(
        matches!(r.form(), ResidualForm::Linear { .. }),
        "{report:?}"
    );
    let (none, chosen) = (report.uncorrected(), report.chosen());
    assert!(none.leave_one_out_rms > 0.03, "{report:?}");
    assert!(
        chosen.leave_one_out_rms < 0.25 * none.leave_one_out_rms,
        "{report:?}"
    );
    // Stored and read back, it is the same.
    let back = ResidualCorrection::from_json(&r.to_json().unwrap()).unwrap();
    assert_eq!(back, r);
    let corrected = plain.clone().with_residual(back);
    assert!(corrected.correction().is_none() && corrected.residual().is_some());
    for target in [[1.6, 0.2], [2.1, -0.5], [1.3, 0.7]] {
        let plan = corrected.plan(target).unwrap();
        assert!(distance(plan.corrected_landing, target) <= 1e-3);
        let p = corrected
            .forward_model()
            .predict(&plan.configuration)
            .unwrap();
        assert_eq!(plan.corrected_landing, r.apply(&p));
        // The robot lands near the target; the uncorrected plan does not.
        let miss = distance(truth(&p), target);
        let p0 = plain
            .forward_model()
            .predict(&plain.plan(target).unwrap().configuration)
            .unwrap();
        let miss0 = distance(truth(&p0), target);
        assert!(
            miss < 0.01 && miss0 > 0.02,
            "target {target:?}: {miss} vs {miss0} uncorrected"
        );
    }
}

#[test]
fn a_gap_of_noise_alone_is_left_alone() {
    let plain = planner();
    let plans = plans(&plain);
    // Leave-one-out picks among eight forms, so now and then noise alone looks like structure
    // by more than the 5 % margin: allowed in at most 2 of 16 logs.
    let mut linear = Vec::new();
    for seed in 0..16 {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let noise = Normal::new(0.0, 0.02).unwrap();
        let log = log_of(&plans, &mut |p| {
            [
                p.landing[0] + noise.sample(&mut rng),
                p.landing[1] + noise.sample(&mut rng),
            ]
        });
        let r = fit(&log, &plain);
        let report = r.report().unwrap();
        if !matches!(r.form(), ResidualForm::None | ResidualForm::Offset) {
            linear.push((seed, report.clone()));
        }
        assert!(report.chosen().leave_one_out_rms <= report.uncorrected().leave_one_out_rms);
    }
    assert!(linear.len() <= 2, "{linear:?}");
}

#[test]
fn bad_settings_and_too_few_throws_are_typed_errors() {
    let plain = planner();
    let log = log_of(&plans(&plain)[..4], &mut truth);
    let fm = plain.forward_model();
    assert!(ResidualCorrection::fit(&log.entries()[..2], fm, &ResidualConfig::default()).is_err());
    for bad in [
        ResidualConfig {
            margin: 1.0,
            ..ResidualConfig::default()
        },
        ResidualConfig {
            penalties: vec![0.0],
            ..ResidualConfig::default()
        },
        ResidualConfig {
            penalties: vec![f64::NAN],
            ..ResidualConfig::default()
        },
    ] {
        assert!(
            ResidualCorrection::fit(log.entries(), fm, &bad).is_err(),
            "{bad:?}"
        );
    }
}
