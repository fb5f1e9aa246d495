//! The virtual robot on the shipped robot: determinism, the ideal preset's exactness, every
//! preset's effect in its landings, campaigns into logs, the noise ceiling, and typed errors.

use ballistic_fwd::{ForwardModel, ForwardModelConfig};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use throw_planner::ThrowLog;
use throw_testbed::{
    CampaignConfig, CorrectionMethod, Error, ExperimentConfig, HIDDEN_NAMES, NoiseModel,
    PRESET_NAMES, Preset, Truth, VirtualRobot, hit_fraction, noise_ceiling, run_campaign,
    run_paper_experiment,
};

use crate::ballistic::{source, throwbot};
use crate::planner::planner;

fn robot(preset: &str) -> VirtualRobot {
    let p = Preset::named(preset, &source()).unwrap();
    VirtualRobot::new(throwbot(), ForwardModelConfig::default(), p.truth).unwrap()
}

fn rng(seed: u64) -> ChaCha8Rng {
    ChaCha8Rng::seed_from_u64(seed)
}

#[test]
fn the_ideal_robot_lands_exactly_where_the_forward_model_says() {
    let r = robot("ideal");
    let paper = ForwardModel::new(throwbot(), ForwardModelConfig::default()).unwrap();
    let want = paper.predict(&source()).unwrap();
    let mut data = r.make_data();
    for seed in 0..3 {
        let t = r.throw(&mut data, &source(), &mut rng(seed)).unwrap();
        assert_eq!(t.measured_landing, want.landing);
        assert_eq!(t.true_landing, want.landing);
        assert_eq!(t.true_release, want.release);
        assert_eq!(t.opening_error, 0.0);
    }
}

#[test]
fn the_same_seed_gives_the_same_throws() {
    let r = robot("paper_like");
    let mut data = r.make_data();
    let throws = |seed| {
        let mut g = rng(seed);
        let mut data = r.make_data();
        (0..4)
            .map(|_| r.throw(&mut data, &source(), &mut g).unwrap())
            .collect::<Vec<_>>()
    };
    assert_eq!(throws(11), throws(11));
    assert_ne!(throws(11), throws(12));
    // Repeated throws of one configuration scatter.
    let mut g = rng(3);
    let a = r.throw(&mut data, &source(), &mut g).unwrap();
    let b = r.throw(&mut data, &source(), &mut g).unwrap();
    assert_ne!(a.measured_landing, b.measured_landing);
}

/// The mean measured landing of `n` throws of the source configuration.
fn mean_landing(r: &VirtualRobot, n: usize, seed: u64) -> [f64; 2] {
    let mut data = r.make_data();
    let mut g = rng(seed);
    let mut sum = [0.0; 2];
    for _ in 0..n {
        let t = r.throw(&mut data, &source(), &mut g).unwrap();
        sum[0] += t.measured_landing[0];
        sum[1] += t.measured_landing[1];
    }
    [sum[0] / n as f64, sum[1] / n as f64]
}

#[test]
fn every_preset_s_effect_shows_in_its_landings() {
    let ideal = mean_landing(&robot("ideal"), 1, 0);
    // `paper_noise` is the paper's model with its noise: no effect to show.
    for name in PRESET_NAMES
        .iter()
        .filter(|n| **n != "ideal" && **n != "paper_noise")
    {
        let m = mean_landing(&robot(name), 30, 5);
        let shift = (m[0] - ideal[0]).hypot(m[1] - ideal[1]);
        // The paper's noise scatters single throws by about 4 cm; the mean of 30 by under 1 cm.
        assert!(shift > 0.02, "{name}: mean landing moved only {shift} m");
    }
    // The crosswind blows to the left (+y).
    let wind = mean_landing(&robot("wind"), 30, 5);
    assert!(wind[1] - ideal[1] > 0.02, "{wind:?}");
}

#[test]
fn hidden_effects_are_outside_the_catalogue() {
    for name in HIDDEN_NAMES {
        let p = Preset::named(name, &source()).unwrap();
        assert!(p.truth.effects.is_empty(), "{name}");
        assert_eq!(p.truth.hidden[0].name(), name);
    }
}

#[test]
fn an_encoder_trace_records_the_executed_motion() {
    let r = robot("tracking_lag").with_encoder_trace(500.0).unwrap();
    let mut data = r.make_data();
    let t = r.throw(&mut data, &source(), &mut rng(1)).unwrap();
    let trace = t.encoder_trace.unwrap();
    let dof = trace.joint_names.len();
    assert_eq!(dof, 11);
    assert_eq!(trace.positions.len(), trace.time.len() * dof);
    // The lagging elbow is behind its command in the middle of the swing.
    let elbow = trace
        .joint_names
        .iter()
        .position(|n| n == "r_elbow")
        .unwrap();
    let k = trace.time.iter().position(|&x| x >= 0.5).unwrap();
    let commanded = source().trajectory().unwrap().joints()[elbow]
        .state_at(0.5)
        .q;
    let executed = trace.positions[k * dof + elbow];
    assert!(
        (executed - commanded).abs() > 0.01,
        "{executed} vs {commanded}"
    );
    // The release observation is the true release plus a few millimetres of noise.
    let d: f64 = (0..3)
        .map(|i| (t.release.position[i] - t.true_release.position[i]).powi(2))
        .sum::<f64>()
        .sqrt();
    assert!(d < 0.02);
    assert_eq!(t.release.leave_time, t.true_release.leave_time);
}

#[test]
fn campaign_logs_read_back() {
    let p = planner();
    let r = robot("release_delay");
    let mut log = ThrowLog::new();
    let targets = [[1.5, 0.2], [2.0, -0.4]];
    let config = CampaignConfig {
        repeats: 2,
        ..CampaignConfig::default()
    };
    let out = run_campaign(&p, &r, &targets, &config, &mut log, &mut rng(2)).unwrap();
    assert_eq!(out.len(), 2);
    assert_eq!(log.len(), 4);
    let dir = std::env::temp_dir().join(format!("throwkit-campaign-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("campaign.jsonl");
    log.save(&path).unwrap();
    let back = ThrowLog::read(&path).unwrap();
    assert_eq!(back, log);
    for (e, c) in back.entries().iter().zip(
        out.iter()
            .flat_map(|c| c.throws.iter().map(move |t| (c, t))),
    ) {
        assert_eq!(e.measured_landing, c.1.measured_landing);
        assert_eq!(e.predicted_landing, c.0.plan.predicted_landing);
        assert_eq!(e.target, c.0.target);
    }
    std::fs::remove_dir_all(&dir).ok();
    // Empty campaigns are refused.
    assert!(matches!(
        run_campaign(&p, &r, &[], &config, &mut log, &mut rng(2)),
        Err(Error::NoTargets { .. })
    ));
    // So are unbounded ones, before any throw.
    let endless = CampaignConfig {
        repeats: usize::MAX,
        ..config
    };
    assert!(matches!(
        run_campaign(&p, &r, &[[1.5, 0.0]], &endless, &mut log, &mut rng(2)),
        Err(Error::InvalidSetting {
            what: "repeats",
            ..
        })
    ));
}

#[test]
fn every_count_of_the_testbed_s_settings_is_bounded() {
    let too_many = throw_testbed::MAX_COUNT + 1;
    let what = |e: Result<(), Error>| match e {
        Err(Error::InvalidSetting { what, .. }) => what,
        other => panic!("expected InvalidSetting, got {other:?}"),
    };
    let experiment = throw_testbed::ExperimentConfig::default;
    for (name, config) in [
        (
            "training_throws",
            throw_testbed::ExperimentConfig {
                training_throws: too_many,
                ..experiment()
            },
        ),
        (
            "targets",
            throw_testbed::ExperimentConfig {
                targets: too_many,
                ..experiment()
            },
        ),
        (
            "throws_per_target",
            throw_testbed::ExperimentConfig {
                throws_per_target: usize::MAX,
                ..experiment()
            },
        ),
        (
            "ceiling_samples",
            throw_testbed::ExperimentConfig {
                ceiling_samples: too_many,
                ..experiment()
            },
        ),
    ] {
        assert_eq!(what(config.validate()), name);
    }
    let curve = throw_testbed::CurveConfig::default;
    for (name, config) in [
        (
            "checkpoints",
            throw_testbed::CurveConfig {
                checkpoints: vec![0, too_many],
                ..curve()
            },
        ),
        (
            "targets",
            throw_testbed::CurveConfig {
                targets: too_many,
                ..curve()
            },
        ),
        (
            "throws_per_target",
            throw_testbed::CurveConfig {
                throws_per_target: too_many,
                ..curve()
            },
        ),
    ] {
        assert_eq!(what(config.validate()), name);
    }
    assert!(experiment().validate().is_ok() && curve().validate().is_ok());
}

#[test]
fn the_noise_ceiling_of_isotropic_noise_is_its_closed_form() {
    // Only an isotropic scatter σ of the true landing: the hit probability within R is the
    // Rayleigh distribution's 1 − exp(−R²/2σ²).
    let sigma = 0.06;
    let truth = Truth {
        noise: NoiseModel {
            landing_scatter: sigma,
            ..NoiseModel::none()
        },
        ..Truth::default()
    };
    let r = VirtualRobot::new(throwbot(), ForwardModelConfig::default(), truth).unwrap();
    let plan = planner().plan([1.8, 0.3]).unwrap();
    let radius = 0.14 - 0.0335;
    let n = 4000;
    let ceiling = noise_ceiling(&r, &plan, radius, n, &mut rng(4)).unwrap();
    let exact = 1.0 - (-radius * radius / (2.0 * sigma * sigma)).exp();
    // Binomial standard error √(p(1 − p)/n) ≈ 0.0064: allow four of them.
    assert!((ceiling - exact).abs() < 0.026, "{ceiling} vs {exact}");
    // Without noise every throw of a perfect plan hits.
    let ideal = robot("ideal");
    assert_eq!(
        noise_ceiling(&ideal, &plan, radius, 10, &mut rng(4)).unwrap(),
        1.0
    );
    assert_eq!(hit_fraction(&[[0.1, 0.0], [0.0, 0.2]], 0.15), 0.5);
    assert_eq!(hit_fraction(&[], 0.15), 0.0);
}

#[test]
fn bad_settings_are_typed_errors() {
    assert!(matches!(
        Preset::named("gale", &source()),
        Err(Error::UnknownPreset { .. })
    ));
    let nan = Truth {
        noise: NoiseModel {
            release_jitter: f64::NAN,
            ..NoiseModel::paper()
        },
        ..Truth::default()
    };
    assert!(matches!(
        VirtualRobot::new(throwbot(), ForwardModelConfig::default(), nan),
        Err(Error::InvalidSetting {
            what: "release_jitter",
            ..
        })
    ));
    let negative = Truth {
        noise: NoiseModel {
            landing_noise: -0.01,
            ..NoiseModel::paper()
        },
        ..Truth::default()
    };
    assert!(VirtualRobot::new(throwbot(), ForwardModelConfig::default(), negative).is_err());
    let scene = ForwardModelConfig {
        effects: vec![ballistic_fwd::Effect::typical("drag", &[]).unwrap()],
        ..ForwardModelConfig::default()
    };
    assert!(matches!(
        VirtualRobot::new(throwbot(), scene, Truth::default()),
        Err(Error::InvalidSetting { .. })
    ));
    assert!(Truth::from_json(r#"{"noise": {"jitter": 0.1}}"#).is_err());
    let t = Truth::from_json(r#"{"hidden": [{"wind": {"velocity": [1.0, 0.0]}}]}"#).unwrap();
    assert_eq!(t.noise, NoiseModel::paper());
    let config = ExperimentConfig {
        targets: 0,
        ..ExperimentConfig::default()
    };
    assert!(matches!(
        run_paper_experiment("ideal", &planner(), &robot("ideal"), &config, &mut rng(0)),
        Err(Error::NoTargets { .. })
    ));
}

#[test]
fn a_small_paper_experiment_runs_and_scores_its_bins() {
    let config = ExperimentConfig {
        training_throws: 6,
        targets: 2,
        throws_per_target: 3,
        ceiling_samples: 50,
        ..ExperimentConfig::default()
    };
    let r = robot("ideal");
    let report = run_paper_experiment("ideal", &planner(), &r, &config, &mut rng(9)).unwrap();
    assert_eq!(report.training_log.len(), 6);
    // Without effects or noise the raw model is right: no gap, every throw hits, the ceiling is
    // one.
    assert!(report.training_rms_before < 1e-9);
    assert_eq!(report.success_rate_uncorrected, 1.0);
    assert_eq!(report.noise_ceiling, 1.0);
    assert_eq!(report.targets.len(), 2);
    for t in &report.targets_uncorrected {
        assert_eq!((t.hits, t.throws), (3, 3));
        assert!(t.spread < 1e-12);
    }
}

#[test]
fn a_paper_experiment_on_an_arm_with_a_region_puts_its_throws_and_bins_inside_it() {
    // The UR5's region from `first_throw` (a fan from 0.2 to 1.8 m) is not the default
    // operating range (1-2.5 m ahead): targets drawn from the range would lie partly outside
    // what the arm can reach.
    let planner = crate::first_throw::vendor_planner("robots/ur5.urdf", "base", "tool0");
    let region = planner.config().region.clone().unwrap();
    let truth = Truth {
        noise: NoiseModel::none(),
        ..Truth::default()
    };
    let fm = planner.forward_model();
    let r = VirtualRobot::new(fm.model().clone(), fm.config().clone(), truth).unwrap();
    let config = ExperimentConfig {
        training_throws: 6,
        targets: 3,
        throws_per_target: 2,
        ceiling_samples: 20,
        ..ExperimentConfig::default()
    };
    let report = run_paper_experiment("ideal", &planner, &r, &config, &mut rng(3)).unwrap();
    for t in report.targets.iter().chain(&report.targets_uncorrected) {
        assert!(region.contains(t.target), "bin at {:?}", t.target);
    }
    for e in report.training_log.entries() {
        assert!(region.contains(e.target), "training target {:?}", e.target);
    }
    assert_eq!(report.success_rate_uncorrected, 1.0);
}

#[test]
fn the_residual_and_effects_methods_leave_a_right_model_alone_and_fix_a_late_hand() {
    let small = ExperimentConfig {
        training_throws: 12,
        targets: 2,
        throws_per_target: 3,
        ceiling_samples: 50,
        ..ExperimentConfig::default()
    };
    // Without a gap nothing is added and the correction is none: every throw hits.
    for method in [
        CorrectionMethod::Residual,
        CorrectionMethod::Effects,
        CorrectionMethod::Robust,
    ] {
        let config = ExperimentConfig {
            method,
            ..small.clone()
        };
        let r = robot("ideal");
        let report = run_paper_experiment("ideal", &planner(), &r, &config, &mut rng(4)).unwrap();
        assert_eq!(report.method, method.name());
        assert!(
            report.effects_added.is_empty(),
            "{:?}",
            report.effects_added
        );
        assert_eq!(report.correction_form, "none");
        assert_eq!(report.success_rate, 1.0);
    }
    // A late hand without noise: the diagnosis finds it and the planner throws with it.
    let config = ExperimentConfig {
        method: CorrectionMethod::Effects,
        training_throws: 10,
        ..small
    };
    let truth = Truth {
        noise: NoiseModel::none(),
        ..robot("release_delay").truth().clone()
    };
    let r = VirtualRobot::new(throwbot(), ForwardModelConfig::default(), truth).unwrap();
    let report = run_paper_experiment("late hand", &planner(), &r, &config, &mut rng(5)).unwrap();
    assert_eq!(report.effects_added, ["release_delay"]);
    assert!(report.training_rms_before > 0.05);
    assert!(report.miss_rms < 0.01, "{}", report.miss_rms);
    assert_eq!(report.success_rate, 1.0);
}

#[test]
fn too_few_exploration_throws_say_how_many_were_found_and_what_to_try() {
    // An operating range of 2 cm square far to the side: hardly a draw lands in it.
    let planner = throw_planner::Planner::new(
        throwbot(),
        ForwardModelConfig::default(),
        source(),
        throw_planner::PlannerConfig {
            range: throw_planner::OperatingRange {
                x: [1.0, 1.02],
                y: [0.98, 1.0],
            },
            ..throw_planner::PlannerConfig::default()
        },
    )
    .unwrap();
    match throw_testbed::explore(&planner, 3, &mut rng(1)) {
        Err(e @ throw_testbed::Error::TooFewExplorationThrows { .. }) => {
            let throw_testbed::Error::TooFewExplorationThrows {
                found,
                wanted,
                draws,
                ..
            } = &e
            else {
                unreachable!()
            };
            assert!(*found < 3 && *wanted == 3 && *draws == 3000, "{e}");
            let text = e.to_string();
            assert!(
                text.contains("operating range") && text.contains("templates"),
                "{text}"
            );
        }
        other => panic!("{other:?}"),
    }
}
