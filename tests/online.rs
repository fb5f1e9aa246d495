//! Learning from every throw: the online learner's updates against a full retrain, its schedule
//! of diagnoses, its errors, and the learning curve.

use ballistic_fwd::{Effect, ForwardModelConfig, ReleaseDelay};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use sim2real::{
    DiagnosisConfig, Error, NoiseParameters, OnlineConfig, OnlineLearner, diagnose, refit_effects,
};
use throw_planner::{LogEntry, ResidualConfig, ResidualCorrection, TemplateLibrary, ThrowLog};
use throw_testbed::{
    CampaignConfig, CurveConfig, Preset, VirtualRobot, exploration_logs, learning_curve,
};

use crate::ballistic::{source, throwbot};
use crate::planner::{nominal_planner, planner};

fn robot(preset: &str) -> VirtualRobot {
    let truth = Preset::named(preset, &source()).unwrap().truth;
    VirtualRobot::new(throwbot(), ForwardModelConfig::default(), truth).unwrap()
}

/// `n` exploration throws of the virtual robot `preset`.
fn log(preset: &str, n: usize, seed: u64) -> ThrowLog {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    exploration_logs(
        &planner(),
        &robot(preset),
        (n, 0),
        &CampaignConfig::default(),
        &mut rng,
    )
    .unwrap()
    .train
}

fn prefix(log: &ThrowLog, n: usize) -> ThrowLog {
    let mut out = ThrowLog::new();
    for e in &log.entries()[..n] {
        out.push(e.clone()).unwrap();
    }
    out
}

fn delay(effects: &[Effect]) -> f64 {
    match effects {
        [Effect::ReleaseDelay(d)] => d.delay,
        other => panic!("expected one release delay, got {other:?}"),
    }
}

#[test]
fn incremental_updates_equal_a_full_retrain_where_they_should() {
    let full = log("release_delay", 24, 2);
    let mut learner = OnlineLearner::new(planner(), OnlineConfig::default()).unwrap();
    let mut diagnosed = Vec::new();
    for (i, e) in full.entries().iter().enumerate() {
        let u = learner.learn(e.clone()).unwrap();
        assert_eq!(u.throws, i + 1);
        if u.diagnosed {
            diagnosed.push(u.throws);
        }
        // At every step: the log, the templates and the residual are what a full retrain on
        // the log so far gives, exactly.
        let so_far = prefix(&full, i + 1);
        assert_eq!(learner.log(), &so_far);
        assert_eq!(
            learner.planner().templates(),
            &TemplateLibrary::from_log(&so_far)
        );
        if i + 1 >= 3 {
            let r = ResidualCorrection::fit(
                so_far.entries(),
                learner.planner().forward_model(),
                &ResidualConfig::default(),
            )
            .unwrap();
            assert_eq!(learner.planner().residual(), Some(&r));
        } else {
            assert!(learner.planner().residual().is_none());
        }
    }
    // The schedule: 8 throws, then each time the log has grown by a quarter.
    assert_eq!(diagnosed, [8, 10, 13, 17, 22]);
    // After a diagnosis the effects are the diagnosis's, exactly.
    let at22 = prefix(&full, 22);
    let fm = planner().forward_model().clone();
    let d22 = diagnose(&at22, None, &fm, &DiagnosisConfig::default()).unwrap();
    let mut replay = OnlineLearner::new(planner(), OnlineConfig::default()).unwrap();
    for e in at22.entries() {
        replay.learn(e.clone()).unwrap();
    }
    assert_eq!(replay.effects(), d22.recommended_effects());
    assert_eq!(replay.diagnosis(), Some(&d22));
    // The truth is 25 ms late.
    let d = delay(replay.effects());
    assert!((d - 0.025).abs() < 0.006, "{d}");
    // Refitting on the log it was chosen on, under its noise, changes nothing beyond the fit's
    // tolerance.
    let same = refit_effects(
        &at22,
        &fm,
        d22.recommended_effects(),
        &d22.fitted_noise(),
        &DiagnosisConfig::default(),
    )
    .unwrap();
    assert!((delay(&same) - d).abs() < 2e-4, "{} vs {d}", delay(&same));
    // Two updates later the warm refit is the optimum a cold fit from no delay finds under
    // the same noise.
    let warm = delay(learner.effects());
    let cold = refit_effects(
        &full,
        &fm,
        &[Effect::ReleaseDelay(ReleaseDelay { delay: 0.0 })],
        &d22.fitted_noise(),
        &DiagnosisConfig::default(),
    )
    .unwrap();
    assert!(
        (delay(&cold) - warm).abs() < 2e-4,
        "{} vs {warm}",
        delay(&cold)
    );
    // And it lies within the interval a full diagnosis of the 24 throws gives.
    let d24 = diagnose(&full, None, &fm, &DiagnosisConfig::default()).unwrap();
    let [lo, hi] = d24.effects[0].interval["release_delay.delay"];
    assert!(lo <= warm && warm <= hi, "{warm} outside [{lo}, {hi}]");
}

#[test]
fn learning_from_every_throw_brings_the_planner_to_its_targets() {
    let robot = robot("release_delay");
    // The paper's planner, whose throws a late hand moves most (robust plans forgive much of
    // it without learning: tests/robust.rs).
    let plain = nominal_planner();
    let mut learner = OnlineLearner::new(plain.clone(), OnlineConfig::default()).unwrap();
    let mut rng = ChaCha8Rng::seed_from_u64(4);
    let targets = [
        [1.4, 0.3],
        [2.0, -0.4],
        [1.7, 0.6],
        [1.2, -0.6],
        [2.3, 0.2],
        [1.6, -0.1],
        [1.9, 0.5],
        [1.3, 0.0],
        [2.1, -0.7],
        [1.5, 0.7],
    ];
    let mut data = robot.make_data();
    for t in targets {
        let plan = learner.planner().plan(t).unwrap();
        let thrown = robot.throw_plan(&mut data, &plan, &mut rng).unwrap();
        let e = LogEntry::new(
            t,
            plan.configuration.clone(),
            plan.predicted_landing,
            thrown.measured_landing,
        );
        learner.learn(e).unwrap();
    }
    assert!(!learner.effects().is_empty());
    // New targets: the learnt planner's throws land (without noise) far nearer than the
    // paper's model's.
    let miss = |p: &throw_planner::Planner, t: [f64; 2], data: &mut _| {
        let plan = p.plan(t).unwrap();
        let l = robot
            .noise_free_landing(data, &plan.configuration)
            .unwrap()
            .true_landing;
        (l[0] - t[0]).hypot(l[1] - t[1])
    };
    for t in [[1.8, 0.0], [1.45, -0.35]] {
        let (ours, theirs) = (
            miss(learner.planner(), t, &mut data),
            miss(&plain, t, &mut data),
        );
        assert!(
            ours < 0.02 && ours < 0.25 * theirs,
            "{t:?}: {ours} vs {theirs}"
        );
    }
}

#[test]
fn bad_entries_and_settings_are_refused_and_leave_the_learner_as_it_was() {
    let full = log("paper_noise", 9, 1);
    let mut learner = OnlineLearner::new(planner(), OnlineConfig::default()).unwrap();
    for e in &full.entries()[..5] {
        learner.learn(e.clone()).unwrap();
    }
    let before = learner.planner().residual().cloned();
    let mut bad = full.entries()[5].clone();
    bad.measured_landing[0] = f64::NAN;
    assert!(matches!(learner.learn(bad), Err(Error::Data(_))));
    assert_eq!(learner.log().len(), 5);
    assert_eq!(learner.planner().residual().cloned(), before);
    for config in [
        OnlineConfig {
            first_diagnosis: 3,
            ..OnlineConfig::default()
        },
        OnlineConfig {
            diagnosis_growth: 1.0,
            ..OnlineConfig::default()
        },
        OnlineConfig {
            diagnosis_growth: f64::NAN,
            ..OnlineConfig::default()
        },
        OnlineConfig {
            refit_iterations: 0,
            ..OnlineConfig::default()
        },
    ] {
        assert!(
            matches!(
                OnlineLearner::new(planner(), config.clone()),
                Err(Error::InvalidSetting { .. })
            ),
            "{config:?}"
        );
    }
    let fm = planner().forward_model().clone();
    let lag = [Effect::ReleaseDelay(ReleaseDelay { delay: 0.01 })];
    let noise = NoiseParameters {
        release_jitter: 0.014,
        isotropic: 0.01,
    };
    let short = prefix(&full, 5);
    assert!(matches!(
        refit_effects(&short, &fm, &lag, &noise, &DiagnosisConfig::default()),
        Err(Error::TooFewThrows { got: 5, need: 8 })
    ));
    for bad in [
        NoiseParameters {
            isotropic: 0.0,
            ..noise
        },
        NoiseParameters {
            release_jitter: f64::INFINITY,
            ..noise
        },
    ] {
        assert!(matches!(
            refit_effects(&full, &fm, &lag, &bad, &DiagnosisConfig::default()),
            Err(Error::InvalidSetting { .. })
        ));
        assert!(learner.set_effects(lag.to_vec(), bad).is_err());
    }
    // Set by hand, the effect is refitted from the next throw on.
    learner.set_effects(lag.to_vec(), noise).unwrap();
    for e in &full.entries()[5..] {
        learner.update(e.clone()).unwrap();
    }
    // No late hand on this robot: the refit takes the delay back towards zero.
    let d = delay(learner.effects());
    assert!(d.abs() < 0.005, "{d}");
}

#[test]
fn a_refit_keeps_the_form_of_the_effects_it_is_given() {
    // Forms with fewer parameters than their effect's catalogue candidate — one joint's offset,
    // a slip's speed alone, the ball's drag at its coefficient — are refitted in what they have
    // and nothing else: a one-joint offset refitted over every joint is another model.
    let full = log("finger_slip", 24, 3);
    let fm = planner().forward_model().clone();
    let noise = NoiseParameters {
        release_jitter: 0.014,
        isotropic: 0.01,
    };
    let config = DiagnosisConfig::default();
    let refit = |e: Effect| {
        let mut out = refit_effects(&full, &fm, &[e], &noise, &config).unwrap();
        assert_eq!(out.len(), 1);
        out.remove(0)
    };
    let joint = source()
        .joints()
        .iter()
        .find(|j| !matches!(j.role, ballistic_fwd::JointRole::Fixed(_)))
        .unwrap()
        .name
        .clone();
    let one = Effect::JointOffset(ballistic_fwd::JointOffset {
        offsets: [(joint.clone(), 0.01)].into(),
    });
    match refit(one) {
        Effect::JointOffset(o) => {
            assert_eq!(o.offsets.keys().collect::<Vec<_>>(), [&joint]);
            assert_ne!(o.offsets[&joint], 0.01);
        }
        other => panic!("{other:?}"),
    }
    let speed = Effect::FingerSlip(ballistic_fwd::FingerSlip {
        speed_change: 0.0,
        tilt: [0.0; 3],
        spin: [0.0; 3],
    });
    match refit(speed) {
        // The truth: 5 % slower, tilted 0.04 and 0.02 rad.
        Effect::FingerSlip(f) => {
            assert_eq!((f.tilt, f.spin), ([0.0; 3], [0.0; 3]));
            assert!((-0.08..-0.02).contains(&f.speed_change), "{f:?}");
        }
        other => panic!("{other:?}"),
    }
    let ball = config.ball;
    let drag = Effect::Drag(ballistic_fwd::Drag {
        diameter: ball.diameter,
        mass: ball.mass,
        drag_coefficient: ball.drag_coefficient,
        air_density: ball.air_density,
        magnus_coefficient: 0.0,
    });
    assert_eq!(refit(drag.clone()), drag);
}

#[test]
fn the_learning_curve_measures_both_methods_on_the_same_throws() {
    // An effect the robust plans cannot forgive (a late hand they mostly do: on `release_delay`
    // they hit at once, and eight throws say little about the delay).
    const PRESET: &str = "ball_offset";
    let robot = robot(PRESET);
    let config = CurveConfig {
        checkpoints: vec![0, 8],
        targets: 2,
        throws_per_target: 3,
        ..CurveConfig::default()
    };
    let run = |seed| {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        learning_curve(PRESET, &planner(), &robot, &config, &mut rng).unwrap()
    };
    let c = run(3);
    assert_eq!(c, run(3));
    let throws: Vec<usize> = c.online.iter().map(|p| p.throws).collect();
    assert_eq!(throws, [0, 8]);
    // With no throw learnt the paper's method is the uncorrected planner.
    assert_eq!(c.paper[0].correction, "none");
    assert_eq!(c.paper[1].correction, "network");
    // Eight throws take ours from the model's miss to the jitter's.
    assert!(
        c.online[1].miss_rms < 0.5 * c.online[0].miss_rms,
        "{:?}",
        c.online
    );
    assert_eq!(c.online[1].effects, [PRESET]);
    let bad = CurveConfig {
        checkpoints: vec![8, 4],
        ..config.clone()
    };
    let mut rng = ChaCha8Rng::seed_from_u64(1);
    assert!(matches!(
        learning_curve("x", &planner(), &robot, &bad, &mut rng),
        Err(throw_testbed::Error::InvalidSetting { .. })
    ));
}

#[test]
fn a_learner_starts_from_a_log_in_one_diagnosis() {
    let full = log("release_delay", 30, 3);
    let learner = OnlineLearner::from_log(&full, planner(), OnlineConfig::default()).unwrap();
    assert_eq!(learner.log(), &full);
    let d = learner.diagnosis().expect("a diagnosis of the whole log");
    assert_eq!((d.records, d.gap.throws), (30, 30));
    assert!(
        (delay(learner.effects()) - 0.025).abs() < 0.01,
        "{:?}",
        learner.effects()
    );
    assert!(learner.planner().residual().is_some());
    // Not due again until the log has grown by the configured share.
    assert!(!learner.diagnosis_due());
    // The same effects as a diagnosis of the log adopted by hand.
    let mut by_hand = OnlineLearner::new(planner(), OnlineConfig::default()).unwrap();
    for e in full.entries() {
        by_hand.update(e.clone()).unwrap();
    }
    let again = by_hand.diagnose().unwrap();
    by_hand.adopt(again).unwrap();
    assert_eq!(by_hand.effects(), learner.effects());

    // Too few throws to diagnose: the residual and the templates only.
    let short = prefix(&full, 5);
    let early = OnlineLearner::from_log(&short, planner(), OnlineConfig::default()).unwrap();
    assert!(early.diagnosis().is_none() && early.effects().is_empty());
    assert!(early.planner().residual().is_some());

    // A landing 1000 km away names its entry.
    let mut far = full.clone();
    let mut bad = full.entries()[0].clone();
    bad.measured_landing[0] = 1e6;
    far.push(bad).unwrap();
    assert!(matches!(
        OnlineLearner::from_log(&far, planner(), OnlineConfig::default()),
        Err(Error::LandingOutOfRange { entry: 31, .. })
    ));
}

#[test]
fn a_diagnosis_of_a_thinned_log_counts_the_whole_log_for_the_next_one() {
    // The diagnosis fits 10 of the 20 throws: the learner still knows it diagnosed 20.
    let mut config = OnlineConfig::default();
    config.diagnosis.max_throws = 10;
    let full = log("release_delay", 20, 4);
    let learner = OnlineLearner::from_log(&full, planner(), config).unwrap();
    let d = learner.diagnosis().unwrap();
    assert_eq!((d.records, d.gap.throws), (20, 10));
    assert!(
        !learner.diagnosis_due(),
        "a diagnosis at every throw from here"
    );
}

#[test]
fn every_user_setting_reads_from_json_refusing_unknown_fields_and_bad_values() {
    use throw_planner::{FirstThrowConfig, PlanError};
    // Missing fields take defaults; a round trip gives the same settings.
    let d =
        DiagnosisConfig::from_json(r#"{"max_throws": 1000, "noise": {"release_jitter": null}}"#)
            .unwrap();
    assert_eq!((d.max_throws, d.noise.release_jitter), (1000, None));
    let back = DiagnosisConfig::from_json(&serde_json::to_string(&d).unwrap()).unwrap();
    assert_eq!(back, d);
    let o = OnlineConfig::from_json(r#"{"refit_iterations": 5}"#).unwrap();
    assert_eq!(o.refit_iterations, 5);
    let f = FirstThrowConfig::from_json(r#"{"velocity_scale": 0.5}"#).unwrap();
    assert_eq!(f.velocity_scale, 0.5);
    let m = ForwardModelConfig::from_json(r#"{"bin_height": 0.5}"#).unwrap();
    assert_eq!(m.bin_height, 0.5);
    // A misspelt field is an error naming it, with its place.
    let e = DiagnosisConfig::from_json(r#"{"max_throw": 10}"#).unwrap_err();
    assert!(
        matches!(e, Error::Json(_)) && e.to_string().contains("max_throw"),
        "{e}"
    );
    let e = OnlineConfig::from_json("{\n  \"refit\": 5}").unwrap_err();
    assert!(e.to_string().contains("line 2"), "{e}");
    let e = FirstThrowConfig::from_json(r#"{"velocity": 0.5}"#).unwrap_err();
    assert!(matches!(e, PlanError::ConfigJson(_)), "{e:?}");
    let e = ForwardModelConfig::from_json(r#"{"bin": 0.5}"#).unwrap_err();
    assert!(
        matches!(e, ballistic_fwd::Error::ModelConfigJson(_)),
        "{e:?}"
    );
    // A value out of range is refused as the setting it is.
    let e = DiagnosisConfig::from_json(r#"{"max_throws": 0}"#).unwrap_err();
    assert!(
        matches!(
            e,
            Error::InvalidSetting {
                what: "max_throws",
                ..
            }
        ),
        "{e:?}"
    );
    let e = OnlineConfig::from_json(r#"{"refit_iterations": 1000000}"#).unwrap_err();
    assert!(matches!(e, Error::InvalidSetting { .. }), "{e:?}");
    let e = FirstThrowConfig::from_json(r#"{"velocity_scale": 2.0}"#).unwrap_err();
    assert!(
        matches!(
            e,
            PlanError::InvalidConfig {
                what: "velocity_scale",
                ..
            }
        ),
        "{e:?}"
    );
    assert!(ForwardModelConfig::from_json(r#"{"gravity": -9.81}"#).is_err());
}
