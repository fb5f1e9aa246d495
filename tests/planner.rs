//! throw-planner on the shipped robot: planning to random targets of the paper's operating
//! range, the learned correction against a known analytic map, the template library, and every
//! `PlanError`.

use ballistic_fwd::{ForwardModel, ForwardModelConfig, JointRole, ThrowConfiguration};
use bezier_traj::JointMotion;
use proptest::prelude::*;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use throw_planner::{
    Correction, CorrectionConfig, LimitKind, LogEntry, PlanError, Planner, PlannerConfig,
    ReleaseBounds, Start, TemplateLibrary, ThrowLog, ThrowPlan,
};

use crate::ballistic::{source, throwbot};

/// The shipped robot's planner with the default settings (shared by the integration tests).
pub(crate) fn planner() -> Planner {
    Planner::new(
        throwbot(),
        ForwardModelConfig::default(),
        source(),
        PlannerConfig::default(),
    )
    .unwrap()
}

/// The paper's planner (the first throw that hits), not the robust default.
pub(crate) fn nominal_planner() -> Planner {
    let config = PlannerConfig {
        robust: None,
        ..PlannerConfig::default()
    };
    Planner::new(throwbot(), ForwardModelConfig::default(), source(), config).unwrap()
}

fn distance(a: [f64; 2], b: [f64; 2]) -> f64 {
    (a[0] - b[0]).hypot(a[1] - b[1])
}

/// Checks a plan independently of the planner's own report: the forward model (built anew)
/// lands within the tolerance, every joint stays within its limits over the whole trajectory
/// (exactly and at every control tick), and the throw starts and ends at rest.
fn check_plan(planner: &Planner, plan: &ThrowPlan, target: [f64; 2], corrected: bool) {
    let g = ForwardModel::new(
        throwbot(),
        ForwardModelConfig {
            bin_height: planner.config().bin_height,
            ..ForwardModelConfig::default()
        },
    )
    .unwrap();
    let p = g.predict(&plan.configuration).unwrap();
    assert_eq!(p.landing, plan.predicted_landing, "re-predicted landing");
    if !corrected {
        assert_eq!(plan.corrected_landing, plan.predicted_landing);
    }
    assert!(
        distance(plan.corrected_landing, target) <= planner.config().tolerance,
        "landing {:?} for target {target:?}",
        plan.corrected_landing
    );
    assert!(plan.feasibility.is_feasible(), "{:?}", plan.feasibility);
    let model = throwbot();
    for ((joint, cfg), margins) in model
        .joints()
        .iter()
        .zip(plan.configuration.joints())
        .zip(&plan.feasibility.joints)
    {
        let lim = joint.limits();
        assert_eq!(margins.name, cfg.name);
        let (lo, hi, peak) = match cfg.role.motion().unwrap() {
            JointMotion::Curve(c) => {
                let (lo, hi) = c.position_range();
                (lo, hi, c.max_abs_velocity().value)
            }
            JointMotion::Constant(q) => (q, q, 0.0),
        };
        assert!(
            lo >= lim.lower && hi <= lim.upper,
            "{}: [{lo}, {hi}]",
            cfg.name
        );
        assert!(peak <= lim.velocity, "{}: peak |q'| {peak}", cfg.name);
        assert_eq!(margins.position_range, [lo, hi]);
        assert_eq!(margins.peak_velocity, peak);
    }
    let s = &plan.trajectory;
    assert_eq!(s.rate_hz, planner.config().control_rate_hz);
    assert!(s.len() >= 2);
    for k in 0..s.len() {
        for (j, joint) in model.joints().iter().enumerate() {
            let lim = joint.limits();
            let (q, qd) = (s.positions_at(k)[j], s.velocities_at(k)[j]);
            assert!(
                q >= lim.lower && q <= lim.upper,
                "tick {k} joint {j}: q = {q}"
            );
            assert!(qd.abs() <= lim.velocity, "tick {k} joint {j}: q' = {qd}");
        }
    }
    assert!(
        s.velocities_at(0).iter().all(|&v| v == 0.0),
        "starts at rest"
    );
    let traj = plan.configuration.trajectory().unwrap();
    for m in traj.joints() {
        let end = m.state_at(traj.duration());
        assert!(end.qd.abs() < 1e-12, "ends at rest: {end:?}");
        assert!(m.state_at(0.0).qd.abs() < 1e-12, "starts at rest");
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 12, ..ProptestConfig::default() })]

    #[test]
    fn plans_hit_random_targets_of_the_operating_range_feasibly_and_reproducibly(
        x in 1.0..=2.5f64,
        y in -1.0..=1.0f64,
    ) {
        let planner = planner();
        let plan = planner.plan([x, y]).unwrap();
        check_plan(&planner, &plan, [x, y], false);
        prop_assert_eq!(plan.start, Start::Source);
        // Same seed, same plan, bit for bit (also from a clone: nothing is carried between plans).
        let again = planner.clone().plan([x, y]).unwrap();
        prop_assert_eq!(&again, &plan);
        prop_assert_eq!(again.configuration.to_json().unwrap(), plan.configuration.to_json().unwrap());
    }
}

#[test]
fn a_planner_can_be_shared_between_threads() {
    fn shared<T: Send + Sync + Clone>() {}
    shared::<Planner>();
    shared::<ThrowPlan>();
    let p = planner();
    let plans: Vec<ThrowPlan> = std::thread::scope(|s| {
        let handles: Vec<_> = [[1.4, 0.5], [2.2, -0.2]]
            .into_iter()
            .map(|t| {
                let p = &p;
                s.spawn(move || p.plan(t).unwrap())
            })
            .collect();
        handles.into_iter().map(|h| h.join().unwrap()).collect()
    });
    assert_eq!(plans[0], p.plan([1.4, 0.5]).unwrap());
    assert_eq!(plans[1], p.plan([2.2, -0.2]).unwrap());
}

#[test]
fn another_seed_gives_another_plan_to_the_same_target() {
    let a = planner();
    let config = PlannerConfig {
        seed: 99,
        ..PlannerConfig::default()
    };
    let b = Planner::new(throwbot(), ForwardModelConfig::default(), source(), config).unwrap();
    let (pa, pb) = (a.plan([1.7, -0.3]).unwrap(), b.plan([1.7, -0.3]).unwrap());
    check_plan(&b, &pb, [1.7, -0.3], false);
    assert_ne!(pa.configuration, pb.configuration);
}

#[cfg(feature = "rayon")]
#[test]
fn parallel_evaluation_gives_the_serial_plan() {
    let serial = planner();
    let mut config = PlannerConfig::default();
    config.search.parallel = true;
    let parallel =
        Planner::new(throwbot(), ForwardModelConfig::default(), source(), config).unwrap();
    for t in [[1.8, 0.4], [1.1, -0.9]] {
        assert_eq!(serial.plan(t).unwrap(), parallel.plan(t).unwrap());
    }
}

#[test]
fn the_papers_full_parameter_set_also_plans() {
    let mut config = PlannerConfig::default();
    config.search.free = vec!["*".into()];
    let p = Planner::new(throwbot(), ForwardModelConfig::default(), source(), config).unwrap();
    let plan = p.plan([2.2, 0.6]).unwrap();
    check_plan(&p, &plan, [2.2, 0.6], false);
}

/// Synthetic logs of a "real robot" whose landings are a fixed affine map of the forward
/// model's: `measured = A·g + b` with a scale and an offset.
fn affine(g: [f64; 2]) -> [f64; 2] {
    [0.93 * g[0] + 0.06, 1.05 * g[1] - 0.04]
}

fn affine_inverse(m: [f64; 2]) -> [f64; 2] {
    [(m[0] - 0.06) / 0.93, (m[1] + 0.04) / 1.05]
}

fn synthetic_log(planner: &Planner) -> ThrowLog {
    let mut log = ThrowLog::new();
    for i in 0..5 {
        for j in 0..4 {
            let target = [1.05 + 1.4 * i as f64 / 4.0, -0.95 + 1.9 * j as f64 / 3.0];
            let plan = planner.plan(target).unwrap();
            log.push(LogEntry::new(
                target,
                plan.configuration.clone(),
                plan.predicted_landing,
                affine(plan.predicted_landing),
            ))
            .unwrap();
        }
    }
    log
}

#[test]
fn a_learnt_affine_correction_is_hit_and_the_uncorrected_prediction_is_off_by_the_map() {
    let plain = planner();
    let log = synthetic_log(&plain);
    let mut rng = ChaCha8Rng::seed_from_u64(5);
    let config = CorrectionConfig {
        epochs: 1500,
        ..CorrectionConfig::default()
    };
    let correction = Correction::train(log.entries(), &config, &mut rng).unwrap();
    let report = *correction.report().unwrap();
    assert_eq!(report.samples, 20);
    assert!(report.uncorrected_rms > 0.05, "{report:?}");
    assert!(report.train_rms < 5e-3, "{report:?}");
    assert!(report.leave_one_out_rms.unwrap() < 0.03, "{report:?}");
    // Saved and loaded, it is the same correction.
    let loaded = Correction::from_json(&correction.to_json().unwrap()).unwrap();
    assert_eq!(loaded, correction);

    let corrected = plain.clone().with_correction(loaded);
    for target in [[1.6, 0.2], [2.1, -0.5], [1.3, 0.7]] {
        let plan = corrected.plan(target).unwrap();
        check_plan(&corrected, &plan, target, true);
        // n(g) hits the target; g itself sits where the known map says the robot needs it.
        assert!(distance(plan.corrected_landing, target) <= 1e-3);
        let want = affine_inverse(target);
        let off = distance(plan.predicted_landing, want);
        assert!(
            off < 1e-2,
            "g = {:?}, A⁻¹(d − b) = {want:?}",
            plan.predicted_landing
        );
        // (The map moves these targets by 3-11 cm, so this is not the identity passing.)
        assert!(distance(want, target) > 0.03);
        // And the real robot (the map) lands near the target.
        assert!(distance(affine(plan.predicted_landing), target) < 1e-2);
    }
}

#[test]
fn warm_starts_come_from_the_nearest_template_and_still_hit() {
    let p = planner();
    let mut lib = TemplateLibrary::new();
    for t in [[1.2, -0.6], [2.0, 0.5], [2.3, -0.8]] {
        lib.add_plan(&p.plan(t).unwrap()).unwrap();
    }
    let lib = TemplateLibrary::from_json(&lib.to_json().unwrap()).unwrap();
    let warm = p.clone().with_templates(lib).unwrap();
    let plan = warm.plan([1.9, 0.35]).unwrap();
    check_plan(&warm, &plan, [1.9, 0.35], false);
    match plan.start {
        Start::Template { index, landing } => {
            assert_eq!(index, 1);
            assert!(distance(landing, [2.0, 0.5]) <= 1e-3);
        }
        Start::Source => panic!("expected a template start"),
    }
    let cold = p.plan([1.9, 0.35]).unwrap();
    assert!(
        plan.evaluations < cold.evaluations,
        "warm {} vs cold {}",
        plan.evaluations,
        cold.evaluations
    );
}

#[test]
fn the_library_grows_from_logs() {
    let p = planner();
    let log = synthetic_log(&p);
    let text = {
        let mut buf = Vec::new();
        log.write_to(&mut buf).unwrap();
        String::from_utf8(buf).unwrap()
    };
    let read = ThrowLog::parse(&text).unwrap();
    assert_eq!(read, log);
    let lib = TemplateLibrary::from_log(&read);
    assert_eq!(lib.len(), 20);
    // The nearest template is the logged throw whose *measured* landing is nearest.
    let target = affine([1.8, 0.1]);
    let (i, t) = lib.nearest(target).unwrap();
    let best = log
        .entries()
        .iter()
        .map(|e| distance(e.measured_landing, target))
        .fold(f64::INFINITY, f64::min);
    assert_eq!(distance(t.landing, target), best);
    assert_eq!(t.configuration, log.entries()[i].configuration);
    p.clone().with_templates(lib).unwrap();
}

fn expect_err(r: Result<ThrowPlan, PlanError>) -> PlanError {
    match r {
        Ok(p) => panic!("expected an error, got a plan to {:?}", p.target),
        Err(e) => e,
    }
}

#[test]
fn bad_targets_get_their_own_errors() {
    let p = planner();
    for t in [[f64::NAN, 0.0], [1.5, f64::INFINITY]] {
        assert!(matches!(
            expect_err(p.plan(t)),
            PlanError::NonFiniteTarget { .. }
        ));
    }
    for t in [[0.0, 0.0], [-1.5, 0.2]] {
        assert!(matches!(
            expect_err(p.plan(t)),
            PlanError::BehindRobot { .. }
        ));
    }
    for t in [[0.5, 0.0], [3.0, 0.0], [1.5, 1.2]] {
        let e = expect_err(p.plan(t));
        assert!(matches!(e, PlanError::OutOfRange { .. }), "{e}");
        assert!(e.to_string().contains("operating range"));
    }
}

#[test]
fn an_unreachable_target_reports_the_closest_landing() {
    // A range that reaches far beyond the arm's throw.
    let mut config = PlannerConfig::default();
    config.range.x = [1.0, 12.0];
    config.search.max_evaluations = 1500;
    let p = Planner::new(throwbot(), ForwardModelConfig::default(), source(), config).unwrap();
    match expect_err(p.plan([10.0, 0.0])) {
        PlanError::Unreachable {
            target,
            closest: Some(c),
            distance: d,
            evaluations,
            closest_plan: Some(plan),
        } => {
            assert_eq!(target, [10.0, 0.0]);
            assert!(c[0] > 2.0 && c[0] < 10.0, "closest {c:?}");
            assert!((distance(c, target) - d).abs() < 1e-12);
            assert!(evaluations <= 1500 + 20);
            // The closest throw comes as a feasible plan that lands there.
            assert_eq!(plan.corrected_landing, c);
            assert!(plan.feasibility.is_feasible());
            // The near-miss policy takes that plan when it lands close enough, not otherwise.
            let near = p.plan_within([10.0, 0.0], 1.0);
            if d <= 1.0 {
                assert_eq!(near.unwrap().corrected_landing, c);
            } else {
                assert!(matches!(near, Err(PlanError::Unreachable { .. })));
            }
        }
        e => panic!("expected Unreachable, got {e}"),
    }
    // Within the reach a plan hits to the tolerance as from `plan`.
    let hit = p.plan_within([1.6, 0.2], 0.02).unwrap();
    assert_eq!(
        hit.corrected_landing,
        p.plan([1.6, 0.2]).unwrap().corrected_landing
    );
    assert!(matches!(
        p.plan_within([1.6, 0.2], f64::NAN),
        Err(PlanError::InvalidConfig {
            what: "accept_within",
            ..
        })
    ));
}

#[test]
fn a_near_miss_within_the_user_s_distance_is_taken() {
    // A tolerance no search of 300 evaluations meets: every target is a near miss. (The
    // paper's planner: the robust one pulls its near candidates onto the target by Gauss-Newton
    // steps, which meet even a nanometre.)
    let mut config = PlannerConfig {
        tolerance: 1e-9,
        robust: None,
        ..PlannerConfig::default()
    };
    config.search.max_evaluations = 300;
    let p = Planner::new(throwbot(), ForwardModelConfig::default(), source(), config).unwrap();
    let target = [1.6, 0.2];
    let Err(PlanError::Unreachable { distance, .. }) = p.plan(target) else {
        panic!("a nanometre in 300 evaluations");
    };
    assert!(distance > 1e-9 && distance < 0.5, "{distance}");
    let plan = p.plan_within(target, distance + 1e-12).unwrap();
    assert!((plan.landing_error() - distance).abs() < 1e-9);
    assert!(plan.feasibility.is_feasible());
    assert!(matches!(
        p.plan_within(target, 0.5 * distance),
        Err(PlanError::Unreachable { .. })
    ));
}

#[test]
fn bad_settings_are_typed_errors() {
    let bad = |edit: &dyn Fn(&mut PlannerConfig)| {
        let mut c = PlannerConfig::default();
        edit(&mut c);
        match Planner::new(throwbot(), ForwardModelConfig::default(), source(), c) {
            Err(PlanError::InvalidConfig { what, .. }) => what,
            Err(e) => panic!("expected InvalidConfig, got {e}"),
            Ok(_) => panic!("accepted a bad setting"),
        }
    };
    assert_eq!(bad(&|c| c.tolerance = 0.0), "tolerance");
    assert_eq!(bad(&|c| c.bin_height = f64::NAN), "bin_height");
    assert_eq!(bad(&|c| c.range.x = [2.0, 1.0]), "range.x");
    assert_eq!(bad(&|c| c.range.x = [-1.0, 1.0]), "range.x");
    assert_eq!(bad(&|c| c.search.sigma = 2.0), "search.sigma");
    assert_eq!(
        bad(&|c| c.search.max_evaluations = 0),
        "search.max_evaluations"
    );
    assert_eq!(bad(&|c| c.control_rate_hz = -5.0), "control_rate_hz");
    // Settings whose work no robot needs: refused before any is done.
    assert_eq!(bad(&|c| c.control_rate_hz = 1e9), "control_rate_hz");
    assert_eq!(
        bad(&|c| c.search.population_size = Some(100_000_000)),
        "search.population_size"
    );
    assert_eq!(
        bad(&|c| c.search.population_size = Some(usize::MAX)),
        "search.population_size"
    );
    assert_eq!(
        bad(&|c| c.search.max_evaluations = u64::MAX),
        "search.max_evaluations"
    );
    assert_eq!(
        bad(&|c| c.search.max_evaluations = throw_planner::MAX_PLAN_EVALUATIONS + 1),
        "search.max_evaluations"
    );
    assert_eq!(bad(&|c| c.search.restarts = u32::MAX), "search.restarts");
    assert_eq!(bad(&|c| c.opening_delay = -0.1), "opening_delay");
    assert_eq!(bad(&|c| c.opening_delay = f64::NAN), "opening_delay");
    assert_eq!(bad(&|c| c.penalty.velocity = 0.0), "penalty.velocity");
    assert_eq!(
        bad(&|c| c.search.free = vec!["no_such_joint.end".into()]),
        "search.free"
    );
    // A source the search could not start from: outside its joint's limits.
    let text = std::fs::read_to_string(crate::repo("robots/throwbot_source.json"))
        .unwrap()
        .replace(r#""end": 0.2769"#, r#""end": 40.0"#);
    let outside = ThrowConfiguration::from_json(&text).unwrap();
    match Planner::new(
        throwbot(),
        ForwardModelConfig::default(),
        outside,
        PlannerConfig::default(),
    ) {
        Err(PlanError::InvalidConfig { what, reason }) => {
            assert_eq!(what, "source");
            assert!(
                reason.contains("torso_pitch") && reason.contains("40"),
                "{reason}"
            );
        }
        other => panic!("expected the source to be refused, got {:?}", other.err()),
    }
    // JSON that is not the settings: serde's error, structured, with where it is.
    match PlannerConfig::from_json("{\n  \"tolerance\": 0.002,\n  \"bogus\": 1\n}") {
        Err(PlanError::ConfigJson(e)) => {
            assert_eq!(e.line(), 3, "{e}");
            assert!(e.to_string().contains("bogus"), "{e}");
        }
        other => panic!("{other:?}"),
    }
    assert!(matches!(
        PlannerConfig::from_json(r#"{"tolerance": "small"}"#),
        Err(PlanError::ConfigJson(_))
    ));
    assert!(matches!(
        PlannerConfig::from_json(r#"{"tolerance": -1.0}"#),
        Err(PlanError::InvalidConfig {
            what: "tolerance",
            ..
        })
    ));
    let c = PlannerConfig::from_json(r#"{"tolerance": 0.002}"#).unwrap();
    assert_eq!(c.tolerance, 0.002);
    assert_eq!(c.range, PlannerConfig::default().range);
}

#[cfg(not(feature = "rayon"))]
#[test]
fn parallel_without_the_feature_is_refused() {
    let mut config = PlannerConfig::default();
    config.search.parallel = true;
    let p = Planner::new(throwbot(), ForwardModelConfig::default(), source(), config).unwrap();
    assert!(matches!(
        expect_err(p.plan([1.5, 0.0])),
        PlanError::InvalidConfig {
            what: "search.parallel",
            ..
        }
    ));
}

#[test]
fn model_errors_pass_through() {
    // A source configuration for another chain.
    let other = ThrowConfiguration::from_json(
        r#"{"joints": [{"name": "swing", "active": {"start": 0.5, "end": -1.5, "t1": 0.2,
        "t2": 0.4, "p2": 0.2, "t3": 0.6, "p3": -1.2, "t4": 0.8, "duration": 0.8}}]}"#,
    )
    .unwrap();
    let e = Planner::new(
        throwbot(),
        ForwardModelConfig::default(),
        other.clone(),
        PlannerConfig::default(),
    )
    .err()
    .unwrap();
    assert!(matches!(e, PlanError::Model(_)), "{e}");
    // A template of another family.
    let mut lib = TemplateLibrary::new();
    lib.add(other, [1.0, 0.0]).unwrap();
    assert!(matches!(
        planner().with_templates(lib).err().unwrap(),
        PlanError::Model(_)
    ));
    // A bad forward-model setting.
    let e = Planner::new(
        throwbot(),
        ForwardModelConfig {
            gravity: -1.0,
            ..ForwardModelConfig::default()
        },
        source(),
        PlannerConfig::default(),
    )
    .err()
    .unwrap();
    assert!(matches!(e, PlanError::Model(_)), "{e}");
}

#[test]
fn trajectory_exports_have_one_row_per_control_tick() {
    let p = planner();
    let plan = p.plan([1.8, 0.4]).unwrap();
    let mut csv = Vec::new();
    plan.write_trajectory_csv(&mut csv).unwrap();
    let text = String::from_utf8(csv).unwrap();
    let lines: Vec<&str> = text.lines().collect();
    assert_eq!(lines.len(), plan.trajectory.len() + 1);
    assert!(lines[0].starts_with("time,torso_yaw.q,torso_yaw.qd,torso_yaw.qdd"));
    let ticks = (plan.configuration.duration() * p.config().control_rate_hz).ceil() as usize + 1;
    assert_eq!(plan.trajectory.len(), ticks);
    let mut json = Vec::new();
    plan.write_trajectory_json(&mut json).unwrap();
    let v: serde_json::Value = serde_json::from_slice(&json).unwrap();
    assert_eq!(v["points"].as_array().unwrap().len(), plan.trajectory.len());
    // The plan itself serialises (without the samples).
    let v: serde_json::Value = serde_json::to_value(&plan).unwrap();
    assert_eq!(v["target"], serde_json::json!([1.8, 0.4]));
    assert!(v.get("trajectory").is_none());
}

#[test]
fn the_open_command_goes_out_one_opening_delay_before_the_planned_release() {
    let config = PlannerConfig {
        opening_delay: 0.357, // AILA's hand, §7.1
        ..PlannerConfig::default()
    };
    let p = Planner::new(throwbot(), ForwardModelConfig::default(), source(), config).unwrap();
    let plan = p.plan([1.8, 0.4]).unwrap();
    let planned = plan.prediction.release.planned_time;
    assert_eq!(planned, plan.prediction.release.leave_time);
    assert_eq!(plan.opening_delay, 0.357);
    assert_eq!(plan.open_command_time, planned - 0.357);
    // The exports carry it: the CSV's last column flags the first tick at or after it.
    let mut csv = Vec::new();
    plan.write_trajectory_csv(&mut csv).unwrap();
    let text = String::from_utf8(csv).unwrap();
    assert!(text.lines().next().unwrap().ends_with(",open_hand"));
    let flagged: Vec<f64> = text
        .lines()
        .skip(1)
        .filter(|l| l.ends_with(",1"))
        .map(|l| l.split(',').next().unwrap().parse().unwrap())
        .collect();
    assert_eq!(flagged.len(), 1);
    let tick = 1.0 / p.config().control_rate_hz;
    let lead = flagged[0] - plan.open_command_time;
    assert!((0.0..tick).contains(&lead) || plan.open_command_time < 0.0 && flagged[0] == 0.0);
    let mut json = Vec::new();
    plan.write_trajectory_json(&mut json).unwrap();
    let v: serde_json::Value = serde_json::from_slice(&json).unwrap();
    assert_eq!(v["events"][0]["name"], "open_hand");
    assert_eq!(v["events"][0]["time"], plan.open_command_time);
    let v: serde_json::Value = serde_json::to_value(&plan).unwrap();
    assert_eq!(v["open_command_time"], plan.open_command_time);
}

#[test]
fn the_readme_shows_the_default_settings() {
    let text = std::fs::read_to_string(crate::repo("crates/throw-planner/README.md")).unwrap();
    let start = text.find("```json\n").unwrap() + "```json\n".len();
    let end = start + text[start..].find("```").unwrap();
    let block: String = text[start..end].lines().map(str::trim_start).collect();
    let documented = PlannerConfig::from_json(&block).unwrap();
    assert_eq!(documented, PlannerConfig::default());
    // Every field is written out: the block parses as the full serialisation.
    let full: serde_json::Value = serde_json::to_value(PlannerConfig::default()).unwrap();
    let shown: serde_json::Value = serde_json::from_str(&block).unwrap();
    assert_eq!(shown, full);
}

#[test]
fn the_public_objective_is_the_one_the_plan_minimised() {
    let p = planner();
    let plan = p.plan([1.6, -0.4]).unwrap();
    let x = p.encoding().encode(&plan.configuration).unwrap();
    let mut scratch = p.make_data();
    let s = p.objective(&mut scratch, [1.6, -0.4], &x).unwrap();
    assert_eq!(s.penalty, 0.0);
    assert!(distance(s.landing, plan.corrected_landing) < 1e-12);
    assert!((s.f - s.miss2).abs() == 0.0 && s.miss2.sqrt() <= 1e-3);
    // The source throw lands 2 m ahead: far from this target, and so scored.
    let src = p.encoding().encode(p.source()).unwrap();
    let s = p.objective(&mut scratch, [1.6, -0.4], &src).unwrap();
    assert!(s.miss2 > 0.1 && s.f == s.miss2 + s.penalty);
}

/// A plan written to a file reads back equal (everything but the samples, which `resample`
/// rebuilds exactly as the planner made them); a broken or tampered file is an error.
#[test]
fn a_plan_is_saved_and_loaded_back() {
    let p = planner();
    let plan = p.plan([1.7, 0.3]).unwrap();
    let path = std::env::temp_dir().join(format!("throwkit-plan-{}.json", std::process::id()));
    plan.save(&path).unwrap();
    let mut back = ThrowPlan::load(&path).unwrap();
    assert!(back.trajectory.time.is_empty());
    assert_eq!(
        ThrowPlan {
            trajectory: plan.trajectory.clone(),
            ..back.clone()
        },
        plan
    );
    back.resample(PlannerConfig::default().control_rate_hz)
        .unwrap();
    assert_eq!(back, plan);
    // Errors: a missing file names it, an unknown field, an infinite target, a broken motion.
    let missing = std::env::temp_dir().join("throwkit-no-such-plan.json");
    let e = ThrowPlan::load(&missing).unwrap_err().to_string();
    assert!(e.contains("throwkit-no-such-plan.json"), "{e}");
    let text = plan.to_json().unwrap();
    let extra = text.replacen('{', r#"{"bogus": 1, "#, 1);
    assert!(ThrowPlan::from_json(&extra).is_err());
    let v: serde_json::Value = serde_json::from_str(&text).unwrap();
    let mut far = v.clone();
    far["target"] = serde_json::json!(["TARGET", 0.0]);
    let far = far.to_string().replace(r#""TARGET""#, "1e999");
    assert!(ThrowPlan::from_json(&far).is_err());
    let mut broken = v.clone();
    broken["configuration"]["joints"][1]["active"]["duration"] = serde_json::json!(-1.0);
    let e = ThrowPlan::from_json(&broken.to_string()).unwrap_err();
    assert!(e.to_string().contains("torso_pitch"), "{e}");
    std::fs::remove_file(&path).ok();
}

/// When the ball leaves the hand and when to tell the hand to open have names no one can take
/// for each other; a plan saved before the first was named `leave_time` still loads.
#[test]
fn the_ball_s_leave_time_and_the_open_command_are_told_apart() {
    let config = PlannerConfig {
        opening_delay: 0.05,
        ..PlannerConfig::default()
    };
    let forward = ForwardModelConfig {
        effects: vec![ballistic_fwd::Effect::ReleaseDelay(
            ballistic_fwd::ReleaseDelay { delay: 0.03 },
        )],
        ..ForwardModelConfig::default()
    };
    let p = Planner::new(throwbot(), forward, source(), config).unwrap();
    let plan = p.plan([1.7, 0.3]).unwrap();
    let r = &plan.prediction.release;
    // The ball leaves 30 ms after the planned instant; the command goes 50 ms before it.
    assert!((r.leave_time - r.planned_time - 0.03).abs() < 1e-12);
    assert!((plan.open_command_time - (r.planned_time - 0.05)).abs() < 1e-12);
    let v: serde_json::Value = serde_json::from_str(&plan.to_json().unwrap()).unwrap();
    let release = &v["prediction"]["release"];
    assert_eq!(release["leave_time"], r.leave_time);
    assert!(release.get("time").is_none());
    assert_eq!(v["open_command_time"], plan.open_command_time);
    // A file of before: `"time"`.
    let old = plan
        .to_json()
        .unwrap()
        .replace(r#""leave_time""#, r#""time""#);
    assert_ne!(old, plan.to_json().unwrap());
    assert_eq!(
        ThrowPlan::from_json(&old).unwrap(),
        ThrowPlan::from_json(&plan.to_json().unwrap()).unwrap()
    );
}

#[test]
fn default_plans_keep_a_five_percent_velocity_margin() {
    let p = planner();
    assert_eq!(p.config().encoding.velocity_scale, 0.95);
    for target in [[1.2, -0.8], [1.8, 0.4], [2.4, 0.9]] {
        let plan = p.plan(target).unwrap();
        // The tightest joint is the one with the smallest relative margin, and its binding
        // limit is the one that margin was taken from.
        let (j, limit) = plan.feasibility.tightest().unwrap();
        assert_eq!(j.relative_margin, plan.feasibility.min_relative_margin);
        let velocity_share = j.velocity_margin / j.velocity_limit;
        let expected = if velocity_share == j.relative_margin {
            LimitKind::Velocity
        } else {
            LimitKind::Position
        };
        assert_eq!(limit, expected, "{j:?}");
        for j in &plan.feasibility.joints {
            assert!(
                j.peak_velocity <= 0.95 * j.velocity_limit + 1e-9,
                "{target:?}: {} at {} of {}",
                j.name,
                j.peak_velocity,
                j.velocity_limit
            );
        }
    }
}

/// The moving joints' smallest distance to a position limit, as a fraction of the range.
fn position_share(plan: &ThrowPlan) -> f64 {
    plan.feasibility
        .joints
        .iter()
        .zip(plan.configuration.joints())
        .filter(|(_, c)| !matches!(c.role, JointRole::Fixed(_)))
        .map(|(j, _)| j.position_margin / (j.position_limits[1] - j.position_limits[0]))
        .fold(f64::INFINITY, f64::min)
}

#[test]
fn plans_keep_the_position_margin() {
    assert_eq!(PlannerConfig::default().encoding.position_margin, 0.01);
    let target = [1.8, 0.4];
    let at_limits = |margin| {
        let mut config = PlannerConfig::default();
        config.encoding.position_margin = margin;
        Planner::new(throwbot(), ForwardModelConfig::default(), source(), config).unwrap()
    };
    let free = position_share(&at_limits(0.0).plan(target).unwrap());
    // A margin the unconstrained plan breaks: the plan moves inside it.
    let margin = (1.5 * free).min(0.25);
    assert!(margin > free, "{free}");
    let p = at_limits(margin);
    let plan = p.plan(target).unwrap();
    assert!(plan.landing_error() <= 1e-3 && plan.feasibility.penalty == 0.0);
    let kept = position_share(&plan);
    assert!(kept >= margin - 1e-9, "{kept} < {margin} (free: {free})");
    // Out of range: a typed error.
    let mut config = PlannerConfig::default();
    config.encoding.position_margin = 0.3;
    assert!(Planner::new(throwbot(), ForwardModelConfig::default(), source(), config).is_err());
}

#[test]
fn release_bounds_hold_in_every_plan_and_a_bound_nothing_meets_fails() {
    let free = planner().plan([1.8, 0.4]).unwrap();
    let (speed, elevation, height) = (
        free.release_speed(),
        free.release_elevation(),
        free.prediction.release.position[2],
    );
    // Bounds that the unbounded plan breaks (elevation at least 5° above its own), and loose
    // speed and height bounds.
    let bounds = ReleaseBounds {
        elevation: Some([elevation + 0.09, 1.2]),
        speed: Some([0.0, speed * 1.5]),
        height: Some([height - 0.3, height + 0.3]),
    };
    let p = Planner::new(
        throwbot(),
        ForwardModelConfig::default(),
        source(),
        PlannerConfig {
            release: bounds,
            ..PlannerConfig::default()
        },
    )
    .unwrap();
    let plan = p.plan([1.8, 0.4]).unwrap();
    assert!(plan.landing_error() <= 1e-3);
    let e = plan.release_elevation();
    assert!(
        e >= elevation + 0.09 - 1e-12 && e <= 1.2,
        "{e} vs {elevation}"
    );
    assert!(plan.release_speed() <= speed * 1.5);
    let h = plan.prediction.release.position[2];
    assert!((h - height).abs() <= 0.3 + 1e-12, "{h} vs {height}");
    assert_eq!(
        bounds.violation(
            plan.prediction.release.position,
            plan.prediction.release.velocity
        ),
        0.0
    );
    // The jitter-robust search keeps to them too.
    let robust = Planner::new(
        throwbot(),
        ForwardModelConfig::default(),
        source(),
        PlannerConfig {
            release: bounds,
            robust: Some(throw_planner::RobustConfig::default()),
            ..PlannerConfig::default()
        },
    )
    .unwrap()
    .plan([1.8, 0.4])
    .unwrap();
    let r = &robust.prediction.release;
    assert_eq!(bounds.violation(r.position, r.velocity), 0.0, "{r:?}");
    assert!(robust.landing_error() <= 1e-3);
    // A release faster than any this robot can throw: no plan, and the error says so.
    let impossible = Planner::new(
        throwbot(),
        ForwardModelConfig::default(),
        source(),
        PlannerConfig {
            release: ReleaseBounds {
                speed: Some([40.0, 50.0]),
                ..ReleaseBounds::default()
            },
            search: throw_planner::SearchConfig {
                max_evaluations: 2000,
                ..Default::default()
            },
            ..PlannerConfig::default()
        },
    )
    .unwrap();
    assert!(matches!(
        impossible.plan([1.8, 0.4]),
        Err(PlanError::Unreachable { closest: None, .. })
    ));
    // Contradictory bounds are a typed error.
    let bad = PlannerConfig {
        release: ReleaseBounds {
            elevation: Some([1.0, 0.5]),
            ..ReleaseBounds::default()
        },
        ..PlannerConfig::default()
    };
    assert!(matches!(
        bad.validate(),
        Err(PlanError::InvalidConfig {
            what: "release.elevation",
            ..
        })
    ));
}

#[test]
fn a_source_without_aiming_joints_plans_with_the_default_settings() {
    // The shipped source with its two aiming joints held: the default "*.angle" pattern
    // matches nothing and is left out; a pattern the caller chose must still match.
    let text = source()
        .to_json()
        .unwrap()
        .replace("\"aiming\"", "\"fixed\"");
    let still = ThrowConfiguration::from_json(&text).unwrap();
    let p = Planner::new(
        throwbot(),
        ForwardModelConfig::default(),
        still.clone(),
        PlannerConfig::default(),
    )
    .unwrap();
    let plan = p.plan([2.1, 0.0]).unwrap();
    assert!(plan.landing_error() <= 1e-3);
    let chosen = PlannerConfig {
        search: throw_planner::SearchConfig {
            free: vec!["*.angle".into(), "*.end".into()],
            ..Default::default()
        },
        ..PlannerConfig::default()
    };
    match Planner::new(throwbot(), ForwardModelConfig::default(), still, chosen) {
        Err(PlanError::InvalidConfig { what, reason }) => {
            assert_eq!(what, "search.free");
            assert!(reason.contains("*.angle"), "{reason}");
        }
        other => panic!("{:?}", other.err()),
    }
}
