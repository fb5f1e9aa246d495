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
fn the_correction_is_held_constant_beyond_its_data() {
    let plain = planner();
    let plans = plans(&plain);
    let log = log_of(&plans, &mut truth);
    let r = fit(&log, &plain);
    assert!(matches!(r.form(), ResidualForm::Linear { .. }));
    // The range is the fitted throws' widened by a quarter of it on each side.
    let range = *r.feature_range().unwrap();
    let heights: Vec<f64> = plans.iter().map(|(_, p)| features(p)[7]).collect();
    let lo = heights.iter().copied().fold(f64::INFINITY, f64::min);
    let hi = heights.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    let reach = ResidualConfig::default().extrapolation * (hi - lo);
    assert!(
        (range[7][0] - (lo - reach)).abs() < 1e-12 && (range[7][1] - (hi + reach)).abs() < 1e-12
    );
    // Moving the release up: the correction follows its slope up to the range's edge, then
    // stays as it is there.
    let p = &plans[0].1;
    let correction = |z: f64| {
        let mut q = *p;
        q.release.position[2] = z;
        let c = r.apply(&q);
        [c[0] - q.landing[0], c[1] - q.landing[1]]
    };
    let edge = correction(range[7][1]);
    assert_eq!(correction(range[7][1] + 0.5), edge);
    assert_eq!(correction(range[7][1] + 50.0), edge);
    let inside = correction(range[7][1] - 0.1);
    // The truth's slope in the height is 0.25 m/m; the ridge fit shares it with the features
    // that vary with the height (and shrinks it), but follows it.
    let slope = (edge[0] - inside[0]) / 0.1;
    assert!(slope > 0.1 && slope < 0.35, "slope {slope}");
    // The correction never leaves the range of the residuals it was fitted on, widened alike.
    let [cx, cy] = *r.correction_range().unwrap();
    let ys: Vec<[f64; 2]> = plans
        .iter()
        .map(|(_, p)| {
            let t = truth(p);
            [t[0] - p.landing[0], t[1] - p.landing[1]]
        })
        .collect();
    for (k, c) in [cx, cy].iter().enumerate() {
        let lo = ys.iter().map(|y| y[k]).fold(f64::INFINITY, f64::min);
        let hi = ys.iter().map(|y| y[k]).fold(f64::NEG_INFINITY, f64::max);
        let reach = 0.25 * (hi - lo);
        assert!((c[0] - (lo - reach)).abs() < 1e-12 && (c[1] - (hi + reach)).abs() < 1e-12);
    }
    // Far from every throw fitted on, in a direction the features' box allows (every feature at
    // an edge of its range at once), the correction stays in that range.
    let mut far = *p;
    far.landing = [range[0][1], range[1][0]];
    far.release.position = [range[5][0], range[6][1], range[7][1]];
    let c = r.apply(&far);
    let d = [c[0] - far.landing[0], c[1] - far.landing[1]];
    assert!(
        cx[0] <= d[0] && d[0] <= cx[1] && cy[0] <= d[1] && d[1] <= cy[1],
        "{d:?}"
    );
    // A file without ranges (written before they were kept) is read and not clamped.
    let mut json: serde_json::Value = serde_json::from_str(&r.to_json().unwrap()).unwrap();
    let fields = json.as_object_mut().unwrap();
    assert!(fields.remove("range").is_some() && fields.remove("correction_range").is_some());
    let stripped = json.to_string();
    let old = ResidualCorrection::from_json(&stripped).unwrap();
    assert!(old.feature_range().is_none() && old.correction_range().is_none());
    let mut q = *p;
    q.release.position[2] = range[7][1] + 0.5;
    assert!(old.apply(&q)[0] - q.landing[0] > edge[0] + 0.04);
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
        ResidualConfig {
            extrapolation: f64::INFINITY,
            ..ResidualConfig::default()
        },
        ResidualConfig {
            extrapolation: -0.1,
            ..ResidualConfig::default()
        },
    ] {
        assert!(
            ResidualCorrection::fit(log.entries(), fm, &bad).is_err(),
            "{bad:?}"
        );
    }
}

#[test]
fn a_correction_of_throws_already_predicted_is_the_same_and_checks_its_input() {
    // fit_predicted on the model's own predictions is fit; with the landings shifted (another
    // prediction of them, e.g. the expected landing under jitter) it corrects from those.
    let plain = planner();
    let plans = plans(&plain);
    let log = log_of(&plans, &mut truth);
    let config = ResidualConfig::default();
    let predicted: Vec<ballistic_fwd::Prediction> = plans.iter().map(|(_, p)| *p).collect();
    let measured: Vec<[f64; 2]> = log.entries().iter().map(|e| e.measured_landing).collect();
    let a = fit(&log, &plain);
    let b = ResidualCorrection::fit_predicted(&predicted, &measured, &config).unwrap();
    assert_eq!(a, b);
    let shifted: Vec<ballistic_fwd::Prediction> = predicted
        .iter()
        .map(|p| ballistic_fwd::Prediction {
            landing: [p.landing[0] - 0.1, p.landing[1]],
            ..*p
        })
        .collect();
    let c = ResidualCorrection::fit_predicted(&shifted, &measured, &config).unwrap();
    for (p, m) in shifted.iter().zip(&measured) {
        // The shift is a constant, so the correction learns it too: it lands as close.
        let got = c.apply(p);
        assert!(distance(got, *m) < 0.02, "{got:?} vs {m:?}");
    }
    // One prediction short, or a non-finite one: typed errors.
    assert!(ResidualCorrection::fit_predicted(&predicted[1..], &measured, &config).is_err());
    let mut bad = predicted.clone();
    bad[3].landing[1] = f64::NAN;
    assert!(ResidualCorrection::fit_predicted(&bad, &measured, &config).is_err());
}
