//! The diagnosis on logs of the virtual robot whose truth it is not told (a small sample of the
//! `diagnosis_quality` bench's study), its JSON interface, its report, and its typed errors.

use ballistic_fwd::{ForwardModel, ForwardModelConfig, Stage};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use sim2real::{
    Diagnosis, DiagnosisConfig, Error, MIN_THROWS, NoiseSource, Verdict, diagnose, report_text,
};
use throw_planner::{LogEntry, ReleaseObservation, ThrowLog};
use throw_testbed::{
    CampaignConfig, Preset, StudyCase, StudySetup, VirtualRobot, exploration_logs, study_case,
};

use crate::ballistic::{source, throwbot};
use crate::first_throw::{ur5_through_its_table, vendor_planner};
use crate::planner::planner;

/// A log of `n` exploration throws of the virtual robot `preset`.
fn log(preset: &str, n: usize, seed: u64) -> ThrowLog {
    let p = planner();
    let truth = Preset::named(preset, &source()).unwrap().truth;
    let robot = VirtualRobot::new(throwbot(), ForwardModelConfig::default(), truth).unwrap();
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    exploration_logs(&p, &robot, (n, 0), &CampaignConfig::default(), &mut rng)
        .unwrap()
        .train
}

pub(crate) fn case(
    preset: &str,
    throws: usize,
    test_throws: usize,
    seed: u64,
) -> (StudyCase, Diagnosis) {
    case_with(
        preset,
        throws,
        test_throws,
        seed,
        &DiagnosisConfig::default(),
    )
}

/// [`case`] diagnosed with `config`.
fn case_with(
    preset: &str,
    throws: usize,
    test_throws: usize,
    seed: u64,
    config: &DiagnosisConfig,
) -> (StudyCase, Diagnosis) {
    let setup = StudySetup {
        throws,
        test_throws,
        seed,
        observe: false,
    };
    study_case(&planner(), preset, &setup, config).unwrap()
}

/// [`case`] with release observations and encoder traces in the training log, validated by
/// leave-one-out.
fn observed_case(preset: &str, throws: usize, seed: u64) -> (StudyCase, Diagnosis) {
    let setup = StudySetup {
        throws,
        test_throws: 0,
        seed,
        observe: true,
    };
    study_case(&planner(), preset, &setup, &DiagnosisConfig::default()).unwrap()
}

/// [`case`] on a vendor's arm (its planner from `vendor_planner`): 40 throws, validated by
/// leave-one-out (`test_throws` 0) or on a test log.
fn vendor_case(
    planner: &throw_planner::Planner,
    preset: &str,
    test_throws: usize,
    seed: u64,
) -> (StudyCase, Diagnosis) {
    let setup = StudySetup {
        throws: 40,
        test_throws,
        seed,
        observe: false,
    };
    study_case(planner, preset, &setup, &DiagnosisConfig::default()).unwrap()
}

fn paper_model() -> ForwardModel {
    ForwardModel::new(throwbot(), ForwardModelConfig::default()).unwrap()
}

#[test]
fn the_paper_s_model_with_only_noise_is_at_the_noise_floor() {
    let (c, d) = case("paper_noise", 40, 0, 1);
    assert_eq!(d.verdict, Verdict::None, "{}", report_text(&d));
    assert!(c.correct);
    // Leave-one-out: the paper's model's held-out error is the noise floor's, give or take.
    assert!(!d.tested_on_separate_log);
    assert!(
        d.baseline_held_out_rms < 1.3 * d.noise_floor,
        "{} vs floor {}",
        d.baseline_held_out_rms,
        d.noise_floor
    );
    assert_eq!(d.gap.noise_floor.source, NoiseSource::Configured);
}

#[test]
fn a_late_hand_is_identified_with_its_size_and_the_gap_shrinks_to_the_floor() {
    let (c, d) = case("release_delay", 40, 50, 2);
    assert_eq!(d.verdict, Verdict::Identified, "{}", report_text(&d));
    assert!(c.correct);
    // Checked on the test log, within noise there; no advice to log one.
    assert!(d.structure.test_excess_sigmas.unwrap() < 4.0);
    assert!(
        d.advice.iter().all(|a| !a.contains("--test")),
        "{:?}",
        d.advice
    );
    let best = &d.effects[0];
    assert_eq!(best.name, "release_delay");
    assert_eq!(best.stage, "release");
    // It explains the whole gap above the noise on the test log, and leaves noise.
    assert_eq!(d.verdict_rule, "identified");
    let e = d.explained.as_ref().expect("the share is measured");
    assert_eq!(e.throws, 50);
    assert!(e.gap_rms > 0.03 && e.gap_sigmas > 10.0, "{e:?}");
    assert!(
        e.gap_size_sigmas > 2.0,
        "a size above the noise's scatter: {e:?}"
    );
    assert!(e.share.expect("a gap") > 0.9, "{e:?}");
    assert!(e.remainder_rms < 0.3 * e.gap_rms, "{e:?}");
    assert!(e.remainder_sigmas < 4.0, "{e:?}");
    assert_eq!(best.gap_share, e.share);
    assert!(d.held_back.is_none());
    // The truth is 25 ms late; the 95 % interval holds it.
    let delay = best.parameters["release_delay.delay"];
    let [lo, hi] = best.interval["release_delay.delay"];
    assert!(lo < 0.025 && 0.025 < hi, "{delay} in [{lo}, {hi}]");
    assert!((delay - 0.025).abs() < 0.005, "{delay}");
    assert_eq!(best.units["release_delay.delay"], "s");
    let ratio = c.size_ratio.unwrap();
    assert!((ratio - 1.0).abs() <= 0.2, "size ratio {ratio}");
    // The size's interval holds the truth's, and is narrower than the size itself.
    let [lo, hi] = c.size_interval.unwrap();
    assert!(
        lo <= 1.0 && 1.0 <= hi,
        "size interval [{lo}, {hi}] of the truth's"
    );
    assert!(hi - lo < ratio, "[{lo}, {hi}]");
    let [lo_m, hi_m] = best.landing_shift_interval.unwrap();
    assert!(lo_m < best.landing_shift_rms && best.landing_shift_rms < hi_m);
    // Tested on the 50-throw test log: the effect takes the error down to the floor.
    assert!(d.tested_on_separate_log);
    assert!(
        d.baseline_held_out_rms > 1.5 * d.noise_floor,
        "{} vs floor {}",
        d.baseline_held_out_rms,
        d.noise_floor
    );
    assert!(
        d.with_effect_held_out_rms <= 1.2 * d.noise_floor,
        "{} vs floor {}",
        d.with_effect_held_out_rms,
        d.noise_floor
    );
    // What the effect leaves is noise: the residual correction on top chooses none by
    // leave-one-out, so the last figure is the effect's, and the advice says why.
    assert_eq!(d.correction_form, "none");
    assert_eq!(d.with_correction_held_out_rms, d.with_effect_held_out_rms);
    assert!(
        d.advice.iter().any(|a| a.contains("chooses none")),
        "{:?}",
        d.advice
    );
    // The paper's network, asked for instead, fits the noise: worse on the test log, and the
    // advice says to use the effect without it.
    let config = DiagnosisConfig {
        correction_method: sim2real::DiagnosisCorrection::Network,
        ..DiagnosisConfig::default()
    };
    let (_, n) = case_with("release_delay", 40, 50, 2, &config);
    assert_eq!(n.correction_form, "network");
    assert_eq!(n.with_effect_held_out_rms, d.with_effect_held_out_rms);
    assert!(n.with_correction_held_out_rms > n.with_effect_held_out_rms);
    assert!(
        n.advice
            .iter()
            .any(|a| a.contains("does worse") && a.contains("Use the effect without one")),
        "{:?}",
        n.advice
    );
    // The fitted effect, added to the paper's model, predicts the log as the diagnosis says.
    let config = ForwardModelConfig {
        effects: best.fitted.clone(),
        ..ForwardModelConfig::default()
    };
    let fitted = ForwardModel::new(throwbot(), config).unwrap();
    let train = log("release_delay", 40, 2);
    let miss = |m: &ForwardModel| {
        let s: f64 = train
            .entries()
            .iter()
            .map(|e| {
                let l = m.predict(&e.configuration).unwrap().landing;
                (l[0] - e.measured_landing[0])
                    .hypot(l[1] - e.measured_landing[1])
                    .powi(2)
            })
            .sum();
        (s / train.len() as f64).sqrt()
    };
    // It fits the log as well as the truth does (the 14 ms jitter dominates what is left), and
    // better than the paper's model.
    let truth: ForwardModelConfig =
        serde_json::from_str(r#"{"effects": [{"release_delay": {"delay": 0.025}}]}"#).unwrap();
    let truth = ForwardModel::new(throwbot(), truth).unwrap();
    let (with, without, best) = (miss(&fitted), miss(&paper_model()), miss(&truth));
    assert!(
        with <= 1.02 * best && with < 0.9 * without,
        "{with} vs {without}, truth {best}"
    );
}

#[test]
fn effects_already_in_the_user_s_model_are_kept_and_not_tried_again() {
    // The truth's lag in the user's model: the other tracking model cannot be added beside it,
    // nor the lag again, and what is left is noise.
    let truth = Preset::named("tracking_lag", &source()).unwrap().truth;
    let config = ForwardModelConfig {
        effects: truth.effects.clone(),
        ..ForwardModelConfig::default()
    };
    let model = ForwardModel::new(throwbot(), config).unwrap();
    let d = diagnose(
        &log("tracking_lag", 30, 4),
        None,
        &model,
        &DiagnosisConfig::default(),
    )
    .unwrap();
    assert_eq!(d.verdict, Verdict::None, "{}", report_text(&d));
    assert!(
        d.effects
            .iter()
            .all(|e| e.stages.iter().all(|s| s.name() != "tracking")),
        "{:?}",
        d.effects.iter().map(|e| &e.name).collect::<Vec<_>>()
    );
}

#[test]
fn a_biased_camera_is_identified_at_the_measuring_stage() {
    let (c, d) = case("vision_bias", 40, 0, 3);
    assert_eq!(d.verdict, Verdict::Identified, "{}", report_text(&d));
    assert_eq!(d.effects[0].name, "vision_bias");
    assert_eq!(d.effects[0].stage, "measuring");
    assert!(c.correct);
    assert!(d.with_effect_held_out_rms < d.baseline_held_out_rms);
    // Validated by leave-one-out only: the advice asks for a test log.
    assert!(
        d.advice.iter().any(|a| a.contains("test log (`--test`)")),
        "{:?}",
        d.advice
    );
}

#[test]
fn a_crosswind_is_named_only_with_the_remainder_it_leaves() {
    // A crosswind moves the landings by about the flight time squared; a camera's offset with a
    // slower release explains 95 % of its size on these 40 throws. It is named (the greater part
    // of the gap is explained), with what it leaves: 3.5 cm RMS, many σ above the noise, which
    // the report and the advice say — an effect outside the catalogue may be there too.
    let (c, d) = case("wind", 40, 0, 1);
    let text = report_text(&d);
    assert!(!c.correct, "{text}");
    let e = d.explained.as_ref().expect("the share is measured");
    match d.verdict {
        Verdict::Identified | Verdict::Confounded => {
            assert!(e.share.expect("a gap") >= 0.5, "{e:?}");
            assert!(e.remainder_sigmas > 4.0, "{e:?}");
            assert!(e.remainder_rms > 0.01, "{e:?}");
            let advice = d
                .advice
                .iter()
                .find(|a| a.contains("leaves") && a.contains("outside the catalogue"))
                .unwrap_or_else(|| panic!("{:?}", d.advice));
            assert!(
                advice.contains(&format!("{:.3} m RMS", e.remainder_rms)),
                "{advice}"
            );
            assert!(text.contains("HOW MUCH:"), "{text}");
        }
        _ => assert_eq!(d.verdict, Verdict::Unexplained, "{text}"),
    }
    // Throws across the workspace: no warning that the flights are too alike.
    assert!(!text.contains("flight times span only"), "{text}");
    // What the best model leaves here has no pattern left that 40 throws show: the residual
    // correction chooses none, and the last figure is the best model's.
    assert_eq!(d.correction_form, "none", "{text}");
    assert_eq!(d.with_correction_held_out_rms, d.with_effect_held_out_rms);
}

#[test]
fn a_crosswind_on_flights_all_alike_is_said_to_look_like_a_camera_s_offset() {
    // The UR5's exploration throws (seed 1) all fly 0.41-0.52 s: a crosswind then moves every
    // landing by nearly the same 12 cm, which a camera's offset explains almost to the noise
    // floor. No verdict can tell them apart from these landings; the report must say why and
    // what log would.
    let planner = ur5_through_its_table();
    let (_, d) = vendor_case(&planner, "wind", 0, 1);
    let [t0, t1] = d
        .gap
        .workspace
        .iter()
        .find(|f| f.feature == "flight_time")
        .unwrap()
        .span;
    assert!(t1 - t0 < 0.25 * 0.5 * (t0 + t1), "flight times {t0}..{t1}");
    let warning = d
        .advice
        .iter()
        .find(|a| a.contains("flight times span only"))
        .unwrap_or_else(|| panic!("{:?}", d.advice));
    assert!(
        warning.contains("wind") && warning.contains("camera"),
        "{warning}"
    );
    assert!(!warning.contains("  "), "{warning}");
}

#[test]
fn a_crosswind_that_looks_like_a_camera_s_offset_on_the_training_log_is_caught_by_the_test_log() {
    // Seed 2: on the UR5's 40 alike training throws a camera's offset leaves the noise floor's
    // χ² (within 1 σ). On 50 test throws planned across the region it explains most of the
    // crosswind's size but leaves far more than noise: the diagnosis must say that the fit does
    // not carry over (in the verdict when it is `unexplained`, in the advice when the offset is
    // named for the greater part of the gap it explains).
    let planner = ur5_through_its_table();
    let (c, d) = vendor_case(&planner, "wind", 50, 2);
    let text = report_text(&d);
    // The best is the camera's offset; the training log's own check passes, the test log's
    // fails.
    assert_eq!(d.effects[0].name, "vision_bias");
    assert!(d.structure.excess_sigmas < 4.0, "{:?}", d.structure);
    let test = d.structure.test_excess_sigmas.unwrap();
    assert!(test > 4.0, "{test}");
    let e = d.explained.as_ref().expect("the share is measured");
    assert_eq!(e.remainder_sigmas, test, "the remainder is the test log's");
    if d.verdict == Verdict::Unexplained {
        assert!(c.correct);
        assert!(
            text.contains("on the test log, which it was not fitted to"),
            "{text}"
        );
        assert!(text.contains("does not carry over"), "{text}");
    } else {
        assert!(e.share.expect("a gap") >= 0.5, "{e:?}");
        let advice = d
            .advice
            .iter()
            .find(|a| a.contains("does not carry over"))
            .unwrap_or_else(|| panic!("{:?}", d.advice));
        assert!(
            advice.contains("test log, which it was not fitted to"),
            "{advice}"
        );
    }
}

#[test]
fn the_report_says_a_fit_does_not_carry_over_only_when_the_test_log_is_what_is_worse() {
    // Seed 7: a swaying base leaves the best model far above noise on the training log already
    // (and less so on the test log): the report gives the test log's figure without claiming it
    // is what gave the verdict or the remainder.
    let (_, d) = case("base_sway", 40, 50, 7);
    let test = d.structure.test_excess_sigmas.unwrap();
    assert!(d.structure.excess_sigmas > test, "{:?}", d.structure);
    let text = report_text(&d);
    match d.verdict {
        Verdict::Unexplained => assert!(
            text.contains("on the test log, which it was not fitted to"),
            "{text}"
        ),
        _ => {
            let e = d.explained.as_ref().expect("the share is measured");
            assert!(e.remainder_sigmas > 4.0, "{e:?}");
            assert!(
                d.advice
                    .iter()
                    .any(|a| a.contains("leaves") && a.contains("σ")),
                "{:?}",
                d.advice
            );
        }
    }
    assert!(!text.contains("does not carry over"), "{text}");
}

#[test]
fn a_lag_and_a_servo_within_the_margin_are_one_tracking_explanation() {
    // Seed 3, 17 throws: a lag, a late hand and a servo all explain the log within the margin.
    // The servo's overdamped limit is the lag: the two are one explanation (the better named),
    // the late hand is the rival, and encoder traces or a release-time measurement the way out.
    let (c, d) = case("tracking_lag", 17, 50, 3);
    assert_eq!(d.verdict, Verdict::Confounded, "{}", report_text(&d));
    let best = d.effects[0].score;
    let servo = d.effects.iter().find(|e| e.name == "servo").unwrap();
    assert!(
        servo.score <= best + DiagnosisConfig::default().confounded_margin,
        "the servo fits within the margin: {} vs {best}",
        servo.score
    );
    assert_eq!(d.confounded_with.len(), 2, "{:?}", d.confounded_with);
    assert!(d.confounded_with.contains(&"tracking_lag".to_string()));
    assert!(d.confounded_with.contains(&"release_delay".to_string()));
    assert!(c.correct);
}

#[test]
fn a_lag_that_a_servo_fits_as_well_is_confounded_with_it_and_traces_are_named() {
    // Seed 11, 17 throws: the lag is best and the servo (its underdamped generalisation) is
    // within the margin, nothing else is: the log cannot tell them apart, encoder traces can.
    let (c, d) = case("tracking_lag", 17, 50, 11);
    assert_eq!(d.verdict, Verdict::Confounded, "{}", report_text(&d));
    assert_eq!(d.confounded_with, ["tracking_lag", "servo"]);
    assert!(
        d.separating_observations[0].contains("encoder traces"),
        "{:?}",
        d.separating_observations
    );
    assert!(c.correct);
}

/// The diagnosis under `config` of `throws` exploration throws and `test_throws` test throws of
/// a robot whose truth is `truth`.
fn diagnose_truth(
    truth: throw_testbed::Truth,
    (throws, test_throws): (usize, usize),
    seed: u64,
    config: &DiagnosisConfig,
) -> Diagnosis {
    let robot = VirtualRobot::new(throwbot(), ForwardModelConfig::default(), truth).unwrap();
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let logs = exploration_logs(
        &planner(),
        &robot,
        (throws, test_throws),
        &CampaignConfig::default(),
        &mut rng,
    )
    .unwrap();
    diagnose(&logs.train, logs.test.as_ref(), &paper_model(), config).unwrap()
}

/// The diagnosis of `throws` exploration throws (and 50 test throws) of a robot whose truth is
/// `effects` with the paper's noise.
fn truth_case(effects: Vec<ballistic_fwd::Effect>, throws: usize, seed: u64) -> Diagnosis {
    let truth = throw_testbed::Truth {
        effects,
        ..throw_testbed::Truth::default()
    };
    diagnose_truth(truth, (throws, 50), seed, &DiagnosisConfig::default())
}

#[test]
fn one_joint_s_offset_is_named_with_one_parameter() {
    // The elbow's encoder 0.08 rad off, the other joints right (seed 2, 17 throws): fitted over
    // all six moving joints it paid six parameters' penalty and a finger slip (three) won; the
    // elbow's offset alone is a candidate of its own now.
    let elbow = ballistic_fwd::Effect::JointOffset(ballistic_fwd::JointOffset {
        offsets: [("r_elbow".to_string(), 0.08)].into(),
    });
    let d = truth_case(vec![elbow], 17, 2);
    // Named: alone, or beside the finger slip, which moves this log's releases alike.
    let named = match d.verdict {
        Verdict::Identified => d.effects[0].effects.clone(),
        Verdict::Confounded => d.confounded_with.clone(),
        _ => Vec::new(),
    };
    assert!(
        named.len() <= 2 && named.contains(&"joint_offset".to_string()),
        "{}",
        report_text(&d)
    );
    let best = d.effects.iter().find(|e| e.name == "joint_offset").unwrap();
    assert_eq!(best.parameters.len(), 1, "{:?}", best.parameters);
    let offset = best.parameters["joint_offset.offset[r_elbow]"];
    let [lo, hi] = best.interval["joint_offset.offset[r_elbow]"];
    assert!(lo < 0.08 && 0.08 < hi, "{offset} in [{lo}, {hi}]");
    // The six-joint form is in the list too, ranked below: one explanation, not a rival.
    let all = d
        .effects
        .iter()
        .find(|e| e.name == "joint_offset" && e.parameters.len() == 6)
        .unwrap();
    assert!(all.score > best.score);
    let times = d
        .confounded_with
        .iter()
        .filter(|n| *n == "joint_offset")
        .count();
    assert!(times <= 1, "{:?}", d.confounded_with);
}

#[test]
fn a_ball_lighter_than_configured_is_named_drag_with_an_effective_coefficient() {
    // A 20 g ball with C_d 1 where the diagnosis assumes a tennis ball (57 g): its drag is that
    // of a tennis ball with C_d 3.1. With C_d searched only up to 2 (a real sphere's range)
    // drag could not explain it and a slower release with a ball offset was named instead.
    let light = ballistic_fwd::Effect::Drag(ballistic_fwd::Drag {
        diameter: 0.07,
        mass: 0.02,
        drag_coefficient: 1.0,
        air_density: 1.2,
        magnus_coefficient: 0.0,
    });
    let d = truth_case(vec![light], 40, 1);
    assert_eq!(d.verdict, Verdict::Identified, "{}", report_text(&d));
    let best = &d.effects[0];
    assert_eq!(best.name, "drag");
    // ρ C_d A / 2m of the truth over the tennis ball's A / 2m.
    let area = |dia: f64| std::f64::consts::PI * dia * dia / 4.0;
    let effective = 1.0 * area(0.07) / 0.02 / (area(0.067) / 0.057);
    let cd = best.parameters["drag.drag_coefficient"];
    assert!(
        (cd - effective).abs() < 0.1 * effective,
        "{cd} vs {effective}"
    );
    assert!(best.at_bound.is_empty());
    // The report says what such a coefficient means.
    let note = d
        .advice
        .iter()
        .find(|a| a.contains("effective coefficient"))
        .unwrap_or_else(|| panic!("{:?}", d.advice));
    assert!(
        note.contains("57 g") && note.contains("lighter or larger"),
        "{note}"
    );
}

#[test]
fn a_pair_rivals_a_single_only_with_its_occam_margin() {
    // Seed 11: the servo fits (within 2 % of the truth's ω_n and ζ), one joint's offset scores
    // 3.3 behind it, and pairs of a late hand with another effect 2.6 behind: within the
    // margin by their own scores, but a pair ranks only with `pair_margin` more. Counted by its
    // own score, a pair made the confounded set one of three.
    let (c, d) = case("servo", 40, 50, 11);
    assert_eq!(d.verdict, Verdict::Confounded, "{}", report_text(&d));
    assert!(c.correct);
    assert_eq!(d.confounded_with, ["servo", "joint_offset"]);
    let config = DiagnosisConfig::default();
    let best = d.effects[0].score;
    let close = |e: &&sim2real::CandidateResult| e.score <= best + config.confounded_margin;
    assert!(
        d.effects.iter().filter(close).any(|e| e.name.contains('+')),
        "{:?}",
        d.effects
            .iter()
            .map(|e| (&e.name, e.score))
            .collect::<Vec<_>>()
    );
}

#[test]
fn a_ball_s_drag_is_named_with_the_coefficient_a_ball_has() {
    // A tennis ball's drag moves these landings by a quarter of the noise floor, and a 1 %
    // slower release moves them alike: with C_d fitted, drag paid one parameter's penalty as
    // the slip's speed does, and seed 15 was named a finger slip with confidence. The ball's
    // drag at its configured coefficient fits nothing: air drag is known physics.
    let (c, d) = case("drag", 40, 50, 15);
    assert_eq!(d.verdict, Verdict::Identified, "{}", report_text(&d));
    assert!(c.correct);
    let best = &d.effects[0];
    assert_eq!(best.name, "drag");
    assert!(best.parameters.is_empty(), "{:?}", best.parameters);
    let ballistic_fwd::Effect::Drag(drag) = best.fitted.last().unwrap() else {
        panic!("{:?}", best.fitted)
    };
    assert_eq!(
        drag.drag_coefficient,
        DiagnosisConfig::default().ball.drag_coefficient
    );
    // Its size's interval is as wide as the log measures it (the form with C_d fitted), about
    // its own size.
    let fitted = d
        .effects
        .iter()
        .find(|e| e.name == "drag" && !e.parameters.is_empty())
        .unwrap();
    let [lo, hi] = fitted.landing_shift_interval.unwrap();
    let [blo, bhi] = best.landing_shift_interval.unwrap();
    assert!(blo < best.landing_shift_rms && best.landing_shift_rms < bhi);
    assert!(
        ((bhi - blo) - (hi - lo)).abs() < 1e-12,
        "{blo} {bhi} vs {lo} {hi}"
    );
    let text = report_text(&d);
    assert!(text.contains("nothing fitted"), "{text}");
    assert!(!text.contains("effective coefficient"), "{text}");
}

#[test]
fn a_slower_release_on_throws_all_alike_is_not_named_drag() {
    // The UR5's throws (seed 1) all fly 0.41-0.52 s: a 5 % slower release and a drag with C_d 6
    // slow them alike. With the slip fitted only in its three parameters (speed and two tilts)
    // the one-parameter drag won: `identified` drag, a confident wrong name. The speed alone is
    // a form of the slip too: the two are one parameter each, and the log cannot tell them
    // apart.
    let planner = ur5_through_its_table();
    let (c, d) = vendor_case(&planner, "finger_slip", 50, 1);
    assert_eq!(d.verdict, Verdict::Confounded, "{}", report_text(&d));
    assert!(c.correct);
    assert_eq!(d.confounded_with, ["finger_slip", "drag"]);
    let slip = &d.effects[0];
    assert_eq!(slip.name, "finger_slip");
    let speed = slip.parameters["finger_slip.speed_change"];
    assert!((speed + 0.05).abs() < 0.2 * 0.05, "{speed}");
    assert!(!slip.parameters.contains_key("finger_slip.tilt_y"));
    // Drag's coefficient is no tennis ball's, and the report says so.
    let text = report_text(&d);
    assert!(text.contains("effective coefficient"), "{text}");
}

/// The throwbot's moving joints, in chain order.
fn moving_joints() -> Vec<String> {
    source()
        .joints()
        .iter()
        .filter(|j| !matches!(j.role, ballistic_fwd::JointRole::Fixed(_)))
        .map(|j| j.name.clone())
        .collect()
}

/// Every joint lagging by 30 ms but the torso's (60 ms) and the wrist's (10 ms).
fn unequal_lags() -> ballistic_fwd::Effect {
    let joints = moving_joints();
    ballistic_fwd::Effect::TrackingLag(ballistic_fwd::TrackingLag {
        tau: 0.03,
        joints: [
            (joints[0].clone(), 0.06),
            (joints[joints.len() - 1].clone(), 0.01),
        ]
        .into(),
        delay: 0.0,
    })
}

#[test]
fn one_joint_lagging_more_is_a_tracking_lag() {
    // Joints lagging unequally (seed 4, 17 throws): with one time constant for all the servo at
    // its highest damping fitted best, then a release delay beside a finger slip. One joint's
    // own time constant beside the common one is a candidate of its own now: the wrist's, which
    // moves this log's releases more than the torso's.
    let d = truth_case(vec![unequal_lags()], 17, 4);
    assert_eq!(d.verdict, Verdict::Identified, "{}", report_text(&d));
    let best = &d.effects[0];
    assert_eq!(best.effects, ["tracking_lag"], "{}", report_text(&d));
    let joints = moving_joints();
    let wrist = format!("tracking_lag.tau[{}]", joints[joints.len() - 1]);
    assert_eq!(best.parameters.len(), 2, "{:?}", best.parameters);
    for (name, truth) in [("tracking_lag.tau", 0.03), (wrist.as_str(), 0.01)] {
        let [lo, hi] = best.interval[name];
        assert!(
            lo < truth && truth < hi,
            "{name}: {truth} not in [{lo}, {hi}]"
        );
    }
    assert!(
        d.with_effect_held_out_rms < 1.2 * d.noise_floor,
        "{}",
        report_text(&d)
    );
}

#[test]
fn a_fit_at_the_edge_of_its_range_is_said_to_be() {
    // Joints lagging by different time constants (60 ms at the torso, 10 at the wrist, 30 ms
    // the others): neither one lag nor one joint's own beside it follows them on this log, and
    // the servo fits best at its highest damping (seed 2, 17 throws). The report marks the
    // damping and says what that may mean.
    let d = truth_case(vec![unequal_lags()], 17, 2);
    let best = &d.effects[0];
    assert_eq!(best.name, "servo", "{}", report_text(&d));
    assert_eq!(best.at_bound, ["servo.zeta"], "{}", report_text(&d));
    let text = report_text(&d);
    assert!(
        text.contains("(at the edge of the range searched)"),
        "{text}"
    );
    assert!(
        d.advice
            .iter()
            .any(|a| a.contains("servo.zeta sits at the edge") && a.contains("first-order lag")),
        "{:?}",
        d.advice
    );
    // A fit inside its range (the late hand's), and one at a value meaning "no effect" (a lag
    // of 0 beside a late hand), are not marked.
    let (_, late) = case("release_delay", 40, 0, 2);
    for e in late
        .effects
        .iter()
        .filter(|e| e.name == "release_delay" || e.name == "tracking_lag")
    {
        assert!(e.at_bound.is_empty(), "{}: {:?}", e.name, e.parameters);
    }
    let lag = late
        .effects
        .iter()
        .find(|e| e.name == "tracking_lag")
        .unwrap();
    assert!(
        lag.parameters["tracking_lag.tau"] < 1e-6,
        "{:?}",
        lag.parameters
    );
}

/// The diagnosis of a log of the paper's model whose hand's opening jitter is `jitter` \[s\],
/// diagnosed with the configured (default) 14 ms.
fn jitter_case(jitter: f64, throws: usize, seed: u64) -> Diagnosis {
    diagnose_truth(
        hand_jitter(jitter),
        (throws, 0),
        seed,
        &DiagnosisConfig::default(),
    )
}

/// The paper's model with its noise but the hand's opening jitter `jitter` \[s\].
fn hand_jitter(jitter: f64) -> throw_testbed::Truth {
    let mut truth = throw_testbed::Truth::default();
    truth.noise.release_jitter = jitter;
    truth
}

#[test]
fn a_hand_that_opens_less_precisely_than_configured_is_said_to_and_its_jitter_estimated() {
    // 25 ms of jitter where 14 ms is configured: the scatter is more than the configured floor
    // allows. The jitter check finds what the scatter fits, and the verdict is reached under
    // that jitter: the paper's model at its floor (`none`), the configured jitter said not to
    // fit, so that the user measures the hand instead of hunting an effect.
    let d = jitter_case(0.025, 40, 1);
    let c = d
        .jitter_overridden
        .expect("the configured jitter is contradicted");
    assert!(c.rejects_configured(), "{c:?}");
    assert_eq!(c.configured, 0.014);
    assert!(
        (c.release_jitter - 0.025).abs() < 3.0 * c.standard_error.value().unwrap(),
        "{c:?}"
    );
    assert_eq!(d.verdict, Verdict::None, "{}", report_text(&d));
    assert_eq!(
        d.gap.noise_floor.parameters.release_jitter, c.release_jitter,
        "the floor is the jitter the log fits"
    );
    let text = report_text(&d);
    assert!(text.contains("does not fit the log, which fits"), "{text}");
    assert!(
        d.advice.iter().any(|a| a.contains("noise.release_jitter")
            && a.contains("everything above is reached under that jitter")),
        "{:?}",
        d.advice
    );
    // Told to keep the configured jitter, it says the log does not fit it, and names nothing.
    let mut keep = DiagnosisConfig::default();
    keep.noise.follow_the_log = false;
    let k = diagnose_truth(hand_jitter(0.025), (40, 0), 1, &keep);
    assert!(k.jitter_overridden.is_none());
    assert!(matches!(k.verdict, Verdict::Unexplained | Verdict::None));
    let text = report_text(&k);
    assert!(
        text.contains("What is left fits a hand jitter of"),
        "{text}"
    );
    // Told to estimate the jitter from the log, the diagnosis finds the paper's model at its
    // floor, and has nothing to check the jitter against.
    let mut config = DiagnosisConfig::default();
    config.noise.release_jitter = None;
    let e = diagnose_truth(hand_jitter(0.025), (40, 0), 1, &config);
    assert_eq!(e.verdict, Verdict::None, "{}", report_text(&e));
    assert!(e.gap.noise_floor.jitter_check.is_none());
    assert!(e.jitter_overridden.is_none());
}

#[test]
fn a_hand_that_opens_more_precisely_than_configured_is_said_to() {
    // 5 ms where 14 ms is configured: the floor the configuration sets is too high, so that
    // effects below it would be missed. The verdict is reached under the jitter the log fits.
    let d = jitter_case(0.005, 40, 2);
    assert_eq!(d.verdict, Verdict::None, "{}", report_text(&d));
    let c = d
        .jitter_overridden
        .expect("the configured jitter is contradicted");
    assert!(c.rejects_configured(), "{c:?}");
    assert!(c.release_jitter < 0.009, "{c:?}");
    assert!(d.gap.noise_floor.parameters.release_jitter < 0.009);
    // Kept, the floor stays too high, and the advice says what that hides.
    let mut keep = DiagnosisConfig::default();
    keep.noise.follow_the_log = false;
    let k = diagnose_truth(hand_jitter(0.005), (40, 0), 2, &keep);
    assert_eq!(k.verdict, Verdict::None, "{}", report_text(&k));
    assert!(
        k.advice
            .iter()
            .any(|a| a.contains("effects smaller than the noise it assumes")),
        "{:?}",
        k.advice
    );
}

#[test]
fn the_configured_jitter_is_not_rejected_when_it_is_the_hand_s() {
    for seed in 1..=3 {
        let d = jitter_case(0.014, 40, seed);
        let c = d.gap.noise_floor.jitter_check.unwrap();
        assert!(!c.rejects_configured(), "seed {seed}: {c:?}");
        assert!(
            (c.release_jitter - 0.014).abs() < 3.0 * c.standard_error.value().unwrap(),
            "{c:?}"
        );
        assert!(!d.advice.iter().any(|a| a.contains("noise.release_jitter")));
        assert!(d.jitter_overridden.is_none());
    }
}

#[test]
fn encoder_traces_tell_a_tracking_lag_from_a_late_hand() {
    let (c, d) = observed_case("tracking_lag", 17, 2);
    assert_eq!(d.verdict, Verdict::Identified, "{}", report_text(&d));
    assert_eq!(d.effects[0].name, "tracking_lag");
    assert!(c.correct);
    // The traces show the lag directly: 30 ms, within a few ms.
    let tracking = d.chain.tracking.as_ref().unwrap();
    assert!((tracking.lag - 0.03).abs() < 0.005, "{tracking:?}");
    // The release observations show the hand opening on time.
    let release = d.chain.release.as_ref().unwrap();
    assert!(release.time_offset[0].abs() < 0.01, "{release:?}");
}

#[test]
fn a_superfluous_form_of_the_lag_does_not_take_the_lag_with_it() {
    // Seed 19, 40 throws and 50 to test on, traces: a servo at its highest damping fits the landings about as well
    // as the best, so one joint's own lag is tried too; on the traces it adds nothing to the
    // common lag and goes. It took the common lag and its pairs with it (dropped by name), and
    // the verdict was `unexplained` with one joint offset left.
    let setup = StudySetup {
        throws: 40,
        test_throws: 50,
        seed: 19,
        observe: true,
    };
    let config = DiagnosisConfig::default();
    let (c, d) = study_case(&planner(), "tracking_lag", &setup, &config).unwrap();
    assert_eq!(d.verdict, Verdict::Identified, "{}", report_text(&d));
    assert_eq!(d.effects[0].effects, ["tracking_lag"]);
    assert_eq!(
        d.effects[0].parameters.len(),
        1,
        "{:?}",
        d.effects[0].parameters
    );
    assert!(c.correct);
}

#[test]
fn encoder_traces_rule_out_a_lag_for_a_servo() {
    // A servo's traces overshoot where a first-order lag cannot: no candidate with a lag is left.
    let (_, d) = observed_case("servo", 17, 2);
    let names: Vec<&str> = d.effects.iter().map(|e| e.name.as_str()).collect();
    assert!(names.iter().any(|n| n.contains("servo")), "{names:?}");
    assert!(
        !names.iter().any(|n| n.contains("tracking_lag")),
        "{names:?}"
    );
    // The lag fitted to the traces leaves far more than the encoders' noise (1e-4 rad).
    let tracking = d.chain.tracking.as_ref().unwrap();
    assert!(tracking.rms_with_lag > 1e-3, "{tracking:?}");
}

#[test]
fn a_redundant_arm_s_joint_offsets_are_sized_and_what_the_log_cannot_see_is_said() {
    // A Panda on a table: seven joints, the last turning the ball about its own axis (the ball
    // sits on the flange's z), so its offset does not move a landing, and the others are
    // partly redundant. The fit must still give the determined ones and the size intervals.
    let planner = vendor_planner("robots/panda.urdf", "panda_link0", "panda_link8");
    let (c, d) = vendor_case(&planner, "joint_offset", 0, 1);
    assert!(c.correct, "{}", report_text(&d));
    let e = d.effects.iter().find(|e| e.name == "joint_offset").unwrap();
    assert_eq!(e.undetermined, ["joint_offset.offset[panda_joint7]"]);
    let [lo, hi] = e.interval["joint_offset.offset[panda_joint7]"];
    assert_eq!([lo, hi], [-0.3, 0.3]);
    for (name, [lo, hi]) in &e.interval {
        if !e.undetermined.contains(name) {
            assert!(hi - lo < 0.5, "{name} in [{lo}, {hi}]");
        }
    }
    let [lo, hi] = c.size_interval.unwrap();
    assert!(
        lo <= 1.0 && 1.0 <= hi,
        "size interval [{lo}, {hi}] of the truth's"
    );
    assert!(report_text(&d).contains("(not determined by this log)"));
    assert!(d.advice.iter().all(|a| !a.contains("  ")), "{:?}", d.advice);
}

#[test]
fn encoder_traces_measure_a_servo_that_landings_only_roughly_size() {
    // From 40 landings a servo's size is known to about ±20 % (its lag is under the hand's
    // jitter); its traces pin its parameters, and the fit takes what they say.
    let (c, d) = observed_case("servo", 40, 1);
    assert!(c.correct, "{}", report_text(&d));
    let ratio = c.size_ratio.unwrap();
    assert!((ratio - 1.0).abs() < 0.1, "size ratio {ratio}");
    let servo = d.effects.iter().find(|e| e.name == "servo").unwrap();
    let [lo, hi] = servo.interval["servo.omega_n"];
    assert!(lo < 30.0 && 30.0 < hi, "ω_n in [{lo}, {hi}]");
    assert!(hi - lo < 10.0, "ω_n in [{lo}, {hi}]");
}

#[test]
fn observed_release_states_measure_joint_offsets() {
    // Six offsets from 40 landings are known only roughly; the observed release states (2 mm,
    // 0.02 m/s) pin them, and the fit takes what they say.
    let (c, d) = observed_case("joint_offset", 40, 1);
    assert_eq!(d.verdict, Verdict::Identified, "{}", report_text(&d));
    assert_eq!(d.effects[0].name, "joint_offset");
    let ratio = c.size_ratio.unwrap();
    assert!((ratio - 1.0).abs() < 0.1, "size ratio {ratio}");
    // Every offset within a few milliradians of the truth.
    let truth = Preset::named("joint_offset", &source()).unwrap().truth;
    let ballistic_fwd::Effect::JointOffset(offsets) = &truth.effects[0] else {
        panic!("the preset's effect: {:?}", truth.effects);
    };
    for (joint, want) in &offsets.offsets {
        let got = d.effects[0].parameters[&format!("joint_offset.offset[{joint}]")];
        assert!((got - want).abs() < 0.005, "{joint}: {got} against {want}");
    }
}

#[test]
fn observed_releases_tell_a_ball_s_drag_from_a_slip_at_the_fingers() {
    // A tennis ball's drag moves the landings by 2 cm, less than the noise: from landings alone
    // it looks much like a slower release or a ball off its assumed centre.
    // Flown from the observed releases, only a model whose flight is right lands the balls
    // where they were measured; every model that changes the throw before the release only is
    // contradicted.
    let (c, d) = observed_case("drag", 40, 1);
    assert_eq!(d.verdict, Verdict::Identified, "{}", report_text(&d));
    assert_eq!(d.effects[0].name, "drag");
    assert!(c.correct);
    // A model acting only before the release is either contradicted (dropped) or, its
    // parameters pinned by the observed release states, fitted to next to nothing: it cannot
    // stand in for the drag.
    let best = &d.effects[0];
    let margin = DiagnosisConfig::default().confounded_margin;
    for e in &d.effects {
        let after = e
            .stages
            .iter()
            .any(|s| matches!(s, Stage::Flight | Stage::Measuring));
        assert!(
            after
                || (e.landing_shift_rms < best.landing_shift_rms / 3.0
                    && e.score > best.score + margin),
            "{} stands in for drag though nothing of it acts after the release\n{}",
            e.name,
            report_text(&d)
        );
    }
    // The gap after the release is above what the observation noise leaves.
    let release = d.chain.release.as_ref().unwrap();
    assert!(
        release.after_release_rms > 1.1 * release.after_release_floor,
        "{release:?}"
    );
}

#[test]
fn observed_releases_rule_out_a_flight_effect_for_a_late_hand() {
    let (c, d) = observed_case("release_delay", 40, 1);
    assert_eq!(d.verdict, Verdict::Identified, "{}", report_text(&d));
    assert!(c.correct);
    // Drag or a camera that moved the landings would move the landings flown from the observed
    // releases too, where the measured ones are already met: what is left of them does nothing.
    let release = d.chain.release.as_ref().unwrap();
    for e in d.effects.iter().filter(|e| {
        e.stages
            .iter()
            .all(|s| matches!(s, Stage::Flight | Stage::Measuring))
    }) {
        assert!(
            e.landing_shift_rms < 0.2 * release.after_release_floor,
            "{} moves the landings {} m and was not contradicted",
            e.name,
            e.landing_shift_rms
        );
    }
}

#[test]
fn the_json_interface_has_the_documented_fields_and_round_trips() {
    let (_, d) = case("finger_slip", 17, 0, 4);
    let text = serde_json::to_string(&d).unwrap();
    // The documented fields come first, in this order (serde writes them in declaration order).
    assert!(text.starts_with(r#"{"verdict":"#), "{text}");
    let at = |k: &str| text.find(&format!(r#""{k}":"#)).unwrap();
    let order = [
        "verdict",
        "effects",
        "confounded_with",
        "separating_observations",
        "noise_floor",
        "baseline_held_out_rms",
        "with_effect_held_out_rms",
        "with_correction_held_out_rms",
    ];
    assert!(order.windows(2).all(|w| at(w[0]) < at(w[1])), "{text}");
    let json: serde_json::Value = serde_json::from_str(&text).unwrap();
    let first = json["effects"][0].as_object().unwrap();
    for k in [
        "name",
        "stage",
        "parameters",
        "interval",
        "held_out_rms",
        "landing_shift_rms",
        "landing_shift_interval",
    ] {
        assert!(first.contains_key(k), "{k} missing from {first:?}");
    }
    // Every catalogue effect was tried, each with finite figures.
    for name in ballistic_fwd::EFFECT_NAMES {
        let e = d.effects.iter().find(|e| e.name == *name).unwrap();
        assert!(e.held_out_rms.is_finite() && e.score.is_finite(), "{e:?}");
    }
    let back: Diagnosis = serde_json::from_str(&text).unwrap();
    assert_eq!(back, d);
}

#[test]
fn the_diagnosis_is_deterministic() {
    let l = log("drag", MIN_THROWS + 2, 5);
    let config = DiagnosisConfig::default();
    let a = diagnose(&l, None, &paper_model(), &config).unwrap();
    let b = diagnose(&l, None, &paper_model(), &config).unwrap();
    assert_eq!(a, b);
    // Few throws: the report says to log more.
    assert!(a.advice.iter().any(|s| s.contains("few")), "{:?}", a.advice);
}

#[test]
fn too_few_throws_say_how_many_are_needed() {
    let l = log("paper_noise", MIN_THROWS - 1, 1);
    let err = diagnose(&l, None, &paper_model(), &DiagnosisConfig::default()).unwrap_err();
    assert!(
        matches!(err, Error::TooFewThrows { got: 7, need: 8 }),
        "{err:?}"
    );
    assert!(err.to_string().contains("at least 8"), "{err}");
    let err = diagnose(
        &ThrowLog::new(),
        None,
        &paper_model(),
        &DiagnosisConfig::default(),
    )
    .unwrap_err();
    assert!(matches!(err, Error::TooFewThrows { got: 0, .. }), "{err:?}");
    // An empty test log is refused too.
    let l = log("paper_noise", MIN_THROWS, 1);
    let err = diagnose(
        &l,
        Some(&ThrowLog::new()),
        &paper_model(),
        &DiagnosisConfig::default(),
    )
    .unwrap_err();
    assert!(matches!(err, Error::TooFewThrows { got: 0, .. }), "{err:?}");
}

#[test]
fn a_release_observation_that_never_comes_down_names_its_entry() {
    // A release observed 5 m below the bin, at rest: no flight from it reaches the bin's
    // height (a mis-tracked observation). The diagnosis says which entry, instead of failing
    // without a place or leaving the observation out silently.
    let l = log("paper_noise", MIN_THROWS, 1);
    let mut broken = ThrowLog::new();
    for (i, e) in l.entries().iter().enumerate() {
        let mut e = e.clone();
        e.release = Some(ReleaseObservation {
            leave_time: 0.5,
            position: if i == 4 {
                [0.5, 0.0, -5.0]
            } else {
                [0.3, 0.0, 1.2]
            },
            velocity: if i == 4 { [0.0; 3] } else { [3.0, 0.0, 2.0] },
        });
        broken.push(e).unwrap();
    }
    let err = diagnose(&broken, None, &paper_model(), &DiagnosisConfig::default()).unwrap_err();
    assert!(
        matches!(
            err,
            Error::LogEntry {
                log: "training log",
                entry: 5,
                ..
            }
        ),
        "{err:?}"
    );
}

#[test]
fn a_log_of_another_robot_names_the_entry_that_does_not_fit() {
    let l = log("paper_noise", MIN_THROWS, 1);
    let panda = kinematics::Urdf::from_file(crate::repo("robots/panda.urdf"))
        .unwrap()
        .chain("panda_link0", "panda_link8")
        .unwrap();
    let other = ForwardModel::new(panda, ForwardModelConfig::default()).unwrap();
    let err = diagnose(&l, None, &other, &DiagnosisConfig::default()).unwrap_err();
    assert!(
        matches!(
            err,
            Error::LogEntry {
                log: "training log",
                entry: 1,
                ..
            }
        ),
        "{err:?}"
    );
    assert!(
        err.to_string().starts_with("training log, entry 1:"),
        "{err}"
    );
    // The same in the test log.
    let mut test = ThrowLog::new();
    let mut bad = l.entries()[0].clone();
    let json = source()
        .to_json()
        .unwrap()
        .replace("r_elbow", "no_such_joint");
    bad.configuration = ballistic_fwd::ThrowConfiguration::from_json(&json).unwrap();
    test.push(l.entries()[1].clone()).unwrap();
    test.push(bad).unwrap();
    let err = diagnose(&l, Some(&test), &paper_model(), &DiagnosisConfig::default()).unwrap_err();
    assert!(
        matches!(
            err,
            Error::LogEntry {
                log: "test log",
                entry: 2,
                ..
            }
        ),
        "{err:?}"
    );
}

#[test]
fn bad_settings_are_refused_before_any_work() {
    let l = log("paper_noise", MIN_THROWS, 1);
    let run = |config: DiagnosisConfig| diagnose(&l, None, &paper_model(), &config).unwrap_err();
    let err = run(DiagnosisConfig {
        candidates: vec!["release_delay".into(), "gremlins".into()],
        ..DiagnosisConfig::default()
    });
    assert!(
        matches!(&err, Error::UnknownEffect { name } if name == "gremlins"),
        "{err:?}"
    );
    assert!(err.to_string().contains("tracking_lag"), "{err}");
    let mut config = DiagnosisConfig::default();
    config.noise.measurement_noise = f64::NAN;
    assert!(matches!(run(config), Error::InvalidSetting { .. }));
    let mut config = DiagnosisConfig::default();
    config.noise.release_jitter = Some(-0.01);
    assert!(matches!(run(config), Error::InvalidSetting { .. }));
    let config = DiagnosisConfig {
        none_margin: f64::INFINITY,
        ..DiagnosisConfig::default()
    };
    assert!(matches!(run(config), Error::InvalidSetting { .. }));
    // A configuration with unknown fields is a parse error, not a silent default.
    assert!(serde_json::from_str::<DiagnosisConfig>(r#"{"noise": {"jitter": 0.01}}"#).is_err());
}

#[test]
fn a_log_entry_with_a_non_finite_landing_is_refused_when_logged() {
    let l = log("paper_noise", 1, 1);
    let mut e: LogEntry = l.entries()[0].clone();
    e.measured_landing = [f64::NAN, 0.0];
    assert!(ThrowLog::new().push(e).is_err());
}

/// docs/diagnosis.md lists the rules the diagnosis decides by exactly as the code holds them
/// (`diagnose --rules` prints the same table).
#[test]
fn the_docs_list_every_decision_rule() {
    let doc = std::fs::read_to_string(crate::repo("docs/diagnosis.md")).unwrap();
    let mut table = vec![sim2real::DECISION_RULES_HEADER.to_string()];
    table.extend(sim2real::DECISION_RULES.iter().map(|r| r.markdown_row()));
    let table = table.join("\n");
    assert!(
        doc.contains(&table),
        "docs/diagnosis.md's rule table differs from sim2real::DECISION_RULES: replace it with \
         the output of `cargo run --release --example diagnose -- --rules`"
    );
    assert!(sim2real::DECISION_RULES.len() >= 10);
}

#[test]
fn a_log_of_one_throw_repeated_or_with_a_wild_landing_has_no_infinite_figure() {
    // Ten throws of one configuration, landing 1 cm apart: the jitter's direction is the same
    // for every throw, so the log cannot tell jitter from isotropic noise.
    let base = log("paper_noise", 12, 3);
    let first = &base.entries()[0];
    let mut same = ThrowLog::new();
    for k in 0..10 {
        let dx = 0.01 * (k as f64 - 4.5);
        let m = [
            first.measured_landing[0] + dx,
            first.measured_landing[1] - 0.5 * dx,
        ];
        let mut e = first.clone();
        e.measured_landing = m;
        same.push(e).unwrap();
    }
    // A log with one vision glitch: a landing 100 m away.
    let mut wild = ThrowLog::new();
    for (i, e) in base.entries().iter().enumerate() {
        let mut e = e.clone();
        if i == 3 {
            e.measured_landing[0] += 100.0;
        }
        wild.push(e).unwrap();
    }
    // Every throw thrown again and landing within a nanometre of its first: repeats that measure
    // no scatter (a log copied with its landings rounded, say).
    let mut alike = ThrowLog::new();
    for e in base.entries() {
        alike.push(e.clone()).unwrap();
        let mut again = e.clone();
        again.measured_landing[0] += 1e-9;
        alike.push(again).unwrap();
    }
    for (what, l) in [
        ("one throw repeated", &same),
        ("a wild landing", &wild),
        ("repeats landing alike", &alike),
    ] {
        let d = diagnose(l, None, &paper_model(), &DiagnosisConfig::default()).unwrap();
        assert_eq!(d.missing_figures(), Vec::<String>::new(), "{what}");
        // A non-finite figure is caught (serde writes it as `null`).
        let mut broken = d.clone();
        broken.noise_floor = f64::NAN;
        assert_eq!(broken.missing_figures(), [".noise_floor"], "{what}");
        let text = report_text(&d);
        assert!(
            !text.contains("inf") && !text.contains("NaN"),
            "{what}: {text}"
        );
        // What is determined is finite; what is not says why.
        let nf = &d.gap.noise_floor;
        for f in [
            Some(nf.uncertainty),
            nf.jitter_check.map(|c| c.standard_error),
        ]
        .into_iter()
        .flatten()
        {
            if let Some(v) = f.value() {
                assert!(v.is_finite(), "{what}: {f:?}");
            }
        }
    }
}

#[test]
fn a_hand_jitter_of_zero_is_refused_with_what_to_give_instead() {
    let mut config = DiagnosisConfig::default();
    config.noise.release_jitter = Some(0.0);
    let e = diagnose(&log("paper_noise", 10, 1), None, &paper_model(), &config).unwrap_err();
    assert!(
        matches!(
            e,
            Error::InvalidSetting {
                what: "noise.release_jitter",
                ..
            }
        ),
        "{e:?}"
    );
    assert!(
        e.to_string().contains("0.0005") && e.to_string().contains("null"),
        "{e}"
    );
}

#[test]
fn a_candidate_named_twice_is_refused() {
    let config = DiagnosisConfig {
        candidates: vec!["drag".into(), "servo".into(), "drag".into()],
        ..DiagnosisConfig::default()
    };
    let e = diagnose(&log("paper_noise", 10, 1), None, &paper_model(), &config).unwrap_err();
    assert!(
        matches!(&e, Error::DuplicateCandidate { name } if name == "drag"),
        "{e:?}"
    );
}

#[test]
fn a_log_appended_twice_is_diagnosed_as_once_and_said() {
    let once = log("release_delay", 30, 4);
    let mut twice = once.clone();
    for e in once.entries() {
        twice.push(e.clone()).unwrap();
    }
    let model = paper_model();
    let config = DiagnosisConfig::default();
    let a = diagnose(&once, None, &model, &config).unwrap();
    let b = diagnose(&twice, None, &model, &config).unwrap();
    assert!(a.identical_records.is_empty());
    assert_eq!(b.identical_records.len(), 30);
    assert_eq!(
        (b.identical_records[0].entry, b.identical_records[0].same_as),
        (31, 1)
    );
    // The same diagnosis, and the advice says what was left out.
    assert_eq!(a.verdict, b.verdict);
    assert_eq!(a.effects[0].name, b.effects[0].name);
    assert_eq!(a.gap.noise_floor.source, b.gap.noise_floor.source);
    assert_eq!(a.gap, b.gap);
    assert!(
        b.advice[0].contains("30 records are identical"),
        "{:?}",
        b.advice
    );
}

#[test]
fn a_log_longer_than_max_throws_is_fitted_on_an_even_part_of_it_repeats_kept_and_said() {
    // 36 plans, each thrown twice or three times (90 throws), with a late hand.
    let plans = log("release_delay", 36, 7);
    let truth = Preset::named("release_delay", &source()).unwrap().truth;
    let robot = VirtualRobot::new(throwbot(), ForwardModelConfig::default(), truth).unwrap();
    let mut data = robot.make_data();
    let mut rng = ChaCha8Rng::seed_from_u64(8);
    let mut long = ThrowLog::new();
    for (k, e) in plans.entries().iter().enumerate() {
        for _ in 0..2 + k % 2 {
            let throw = robot.throw(&mut data, &e.configuration, &mut rng).unwrap();
            let entry = LogEntry::new(
                e.target,
                e.configuration.clone(),
                e.predicted_landing,
                throw.measured_landing,
            );
            long.push(entry).unwrap();
        }
    }
    assert_eq!(long.len(), 90);
    let model = paper_model();
    let config = DiagnosisConfig {
        max_throws: 40,
        ..DiagnosisConfig::default()
    };
    let d = diagnose(&long, None, &model, &config).unwrap();
    assert_eq!(d.thinned.len(), 1, "{:?}", d.thinned);
    let t = &d.thinned[0];
    assert_eq!((t.log.as_str(), t.of), ("training log", 90));
    assert!((40..=41).contains(&t.used), "{t:?}");
    assert_eq!(d.gap.throws, t.used);
    // Whole repeats are kept: the noise floor still comes from them.
    assert_eq!(d.gap.noise_floor.source, NoiseSource::Repeats);
    assert_eq!(d.effects[0].name, "release_delay", "{}", report_text(&d));
    assert!(
        d.advice[0].contains("holds 90 throws; the diagnosis fitted"),
        "{:?}",
        d.advice
    );
    assert!(report_text(&d).starts_with(&format!("THE GAP ({} of the log's 90 throws)", t.used)));
    // The default fits every throw of a log this short.
    let all = diagnose(&long, None, &model, &DiagnosisConfig::default()).unwrap();
    assert!(all.thinned.is_empty());
    assert_eq!(all.gap.throws, 90);
}

#[test]
fn every_count_of_a_diagnosis_s_settings_is_bounded() {
    let log = log("paper_noise", 10, 1);
    let model = paper_model();
    let refused = |config: DiagnosisConfig| {
        let start = std::time::Instant::now();
        let e = diagnose(&log, None, &model, &config).unwrap_err();
        // Refused before any fit.
        assert!(start.elapsed().as_secs_f64() < 1.0, "{e}");
        assert!(matches!(e, Error::InvalidSetting { .. }), "{e:?}");
    };
    for epochs in [0, 1_000_000_000, u64::MAX] {
        let mut c = DiagnosisConfig::default();
        c.correction.epochs = epochs;
        refused(c);
    }
    let mut c = DiagnosisConfig::default();
    c.correction.hidden = 10_000;
    refused(c);
    refused(DiagnosisConfig {
        pairs_of_best: sim2real::MAX_PAIRS_OF_BEST + 1,
        ..DiagnosisConfig::default()
    });
    let mut c = DiagnosisConfig::default();
    c.residual.penalties = vec![1.0; throw_planner::MAX_PENALTIES + 1];
    refused(c);
    for max_throws in [0, sim2real::MIN_THROWS - 1, sim2real::MAX_FITTED_THROWS + 1] {
        refused(DiagnosisConfig {
            max_throws,
            ..DiagnosisConfig::default()
        });
    }
    let online = sim2real::OnlineConfig {
        refit_iterations: sim2real::MAX_REFIT_ITERATIONS + 1,
        ..sim2real::OnlineConfig::default()
    };
    assert!(matches!(
        online.validate(),
        Err(Error::InvalidSetting {
            what: "refit_iterations",
            ..
        })
    ));
}

#[test]
fn a_landing_a_thousand_kilometres_away_is_reported_as_that_log_entry() {
    let mut far = ThrowLog::new();
    for (i, e) in log("paper_noise", 10, 1).entries().iter().enumerate() {
        let mut e = e.clone();
        if i == 2 {
            e.measured_landing[0] = 1e6;
        }
        far.push(e).unwrap();
    }
    let e = diagnose(&far, None, &paper_model(), &DiagnosisConfig::default()).unwrap_err();
    assert!(
        matches!(
            e,
            Error::LandingOutOfRange {
                log: "training log",
                entry: 3,
                ..
            }
        ),
        "{e:?}"
    );
    assert!(
        e.to_string().contains("entry 3") && e.to_string().contains("units"),
        "{e}"
    );
}

#[test]
fn a_bad_entry_is_named_by_its_place_in_the_log_given_whatever_was_left_out() {
    let base = log("paper_noise", 40, 2);
    let model = paper_model();
    let entry = |e: Error| match e {
        Error::LandingOutOfRange { log, entry, .. } => (log, entry),
        other => panic!("expected LandingOutOfRange, got {other:?}"),
    };
    // Records 3 and 4 the same (4 is left out as identical); record 8 is 1000 km away.
    let mut twice = ThrowLog::new();
    for (i, e) in base.entries()[..12].iter().enumerate() {
        let mut e = e.clone();
        if i == 6 {
            e.measured_landing[0] = 1e6;
        }
        twice.push(e.clone()).unwrap();
        if i == 2 {
            twice.push(e).unwrap();
        }
    }
    let config = DiagnosisConfig::default();
    let e = diagnose(&twice, None, &model, &config).unwrap_err();
    assert_eq!(entry(e), ("training log", 8));
    // A long log thinned to 10 throws: the broken record is found though it is not fitted.
    let config = DiagnosisConfig {
        max_throws: 10,
        ..DiagnosisConfig::default()
    };
    let mut long = ThrowLog::new();
    for (i, e) in base.entries().iter().enumerate() {
        let mut e = e.clone();
        if i == 32 {
            e.measured_landing[1] = -1e7;
        }
        long.push(e).unwrap();
    }
    let e = diagnose(&base, Some(&long), &model, &config).unwrap_err();
    assert_eq!(entry(e), ("test log", 33));
}

#[test]
fn landings_noisier_than_configured_with_nothing_to_explain_them_are_the_noise_the_log_fits() {
    // The paper's model, its hand's jitter as configured, but the landings measured with 2.5 cm
    // of noise where 1 cm is configured: more scatter than the configured floor, nothing in the
    // catalogue reduces it, no structure. The verdict is `none` under the noise the log fits, and
    // the report says the log is noisier than configured (was `unexplained`).
    let mut truth = throw_testbed::Truth::default();
    truth.noise.landing_noise = 0.025;
    let d = diagnose_truth(truth, (40, 50), 3, &DiagnosisConfig::default());
    assert_eq!(d.verdict, Verdict::None, "{}", report_text(&d));
    assert_eq!(d.verdict_rule, "noise_the_log_fits", "{}", report_text(&d));
    let e = d.explained.as_ref().expect("the share is measured");
    assert!(e.gap_rms > 0.01 && e.gap_sigmas > 4.0, "{e:?}");
    assert_eq!(
        e.share,
        Some(0.0),
        "the user's model explains none of its own gap"
    );
    let text = report_text(&d);
    assert!(
        text.contains("scatters more than the configured noise"),
        "{text}"
    );
    assert!(
        d.advice
            .iter()
            .any(|a| a.contains("noisier than configured")),
        "{:?}",
        d.advice
    );
    assert!(d.recommended_effects().is_empty());
}
