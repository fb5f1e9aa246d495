//! The diagnosis checked on withheld-effect data: for every preset of the virtual robot (one
//! catalogue effect each at a plausible size, the paper's model, and the two effects outside the
//! catalogue; all with the paper's noise), logs of 17 and 40 exploration throws and a test log of
//! 50, over `DIAGNOSIS_SEEDS` seeds (default 20) from `DIAGNOSIS_FIRST_SEED` (default 1); prints
//! the confusion matrix (truth × verdict) and the rates the issue asks for, as Markdown.
//! `DIAGNOSIS_OBSERVE=1` logs the release observations and 500 Hz encoder traces too;
//! `DIAGNOSIS_VERBOSE=1` prints each run's verdict, names, held-out RMS, flight-time span,
//! structure checks and jitter check to stderr. Below each table: in how many runs the
//! diagnosis's jitter check said the configured jitter (14 ms) does not fit the log.
//!
//! The held-out columns compare the test-log RMS of the model with the diagnosed effect against
//! the noise floor: per run (how often it is within 1.2 × the floor; with 50 test throws of
//! heavy-tailed noise a single run's RMS scatters by about ±15 %, so even the true model misses
//! that bound now and then) and pooled over the seeds (√(mean square) over √(mean floor²)).
//! `true shift / floor`: how far the truth's catalogue effects move the training landings (RMS,
//! pooled like the held-out column) over the noise floor — how visible the truth is at all.
//!
//! The size columns: how often the named effect's size (its RMS landing shift) is within 20 % of
//! the truth's; how often an unbiased estimator as precise as the fit's own covariance says it
//! is would be (`… at the bound`: Σ erf(0.2 / (σ√2)) over the named runs, σ the size's standard
//! error over the truth's — what the log's information allows); and how often the size's 95 %
//! interval holds the truth (the interval's calibration).
//!
//! ```text
//! cargo bench --bench diagnosis_quality
//! DIAGNOSIS_SEEDS=5 DIAGNOSIS_THROWS=40 DIAGNOSIS_PRESETS=servo,wind cargo bench --bench diagnosis_quality
//! DIAGNOSIS_OBSERVE=1 DIAGNOSIS_THROWS=40 DIAGNOSIS_PRESETS=servo cargo bench --bench diagnosis_quality
//! DIAGNOSIS_ROBOT=ur5 DIAGNOSIS_THROWS=40 cargo bench --bench diagnosis_quality
//! ```
//!
//! `DIAGNOSIS_ROBOT` (`throwbot`, the default; `panda`; `ur5`) checks the diagnosis on a vendor's
//! arm it was not tuned on: mounted on a table, its source throw and region from `first_throw`.
//! `DIAGNOSIS_TRUTHS=FILE` (a JSON object of named `throw_testbed::Truth`s, the path from the
//! workspace root) runs those truths instead of the presets, e.g.
//! `testdata/diagnosis/off_preset_truths.json`: effects at sizes and in forms the presets do not
//! have, and another hand's jitter.

#![allow(clippy::expect_used)] // bench setup on shipped files: a failure should stop the bench

use ballistic_fwd::{ForwardModelConfig, ThrowConfiguration};
use kinematics::{Pose, Urdf};
use sim2real::{Diagnosis, DiagnosisConfig, Verdict};
use throw_planner::{FirstThrowConfig, Planner, PlannerConfig, first_throw};
use throw_testbed::{PRESET_NAMES, Preset, StudyCase, StudySetup, Truth, study_truth};

fn root(path: &str) -> std::path::PathBuf {
    std::path::Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/..")).join(path)
}

/// The verdict's column in the confusion matrix.
fn column(c: &StudyCase) -> usize {
    match c.verdict {
        Verdict::Identified if c.correct => 0,
        Verdict::Identified => 1,
        Verdict::Confounded if c.correct => 2,
        Verdict::Confounded => 3,
        Verdict::None => 4,
        Verdict::Unexplained => 5,
    }
}

const COLUMNS: [&str; 6] = [
    "identified (true)",
    "identified (other)",
    "confounded ∋ true (≤ 2)",
    "confounded (other)",
    "none",
    "unexplained",
];

/// The chance that an unbiased estimator as precise as this fit (its standard error from the
/// 95 % interval's upper half, `hi − ratio = 1.96 σ`) lands within 20 % of the truth:
/// `erf(0.2 / (σ √2))` — what the Cramér-Rao bound allows on this log.
fn within_20_percent(ratio: f64, hi: f64) -> f64 {
    let sigma = (hi - ratio) / 1.96;
    if sigma <= 0.0 {
        return 1.0;
    }
    erf(0.2 / (sigma * std::f64::consts::SQRT_2))
}

/// The error function, Abramowitz & Stegun 7.1.26 (absolute error below 1.5e-7), for x ≥ 0.
fn erf(x: f64) -> f64 {
    let t = 1.0 / (1.0 + 0.327_591_1 * x);
    let poly = t
        * (0.254_829_592
            + t * (-0.284_496_736
                + t * (1.421_413_741 + t * (-1.453_152_027 + t * 1.061_405_429))));
    1.0 - poly * (-x * x).exp()
}

/// The study's robot: the shipped throwbot with its source throw, or a vendor's arm (`panda`,
/// `ur5`) mounted on a 0.8 m table, a ball 12 cm out along the flange's z (which is also the way
/// the hand opens), its source throw and region found from the URDF alone by `first_throw`.
fn planner(robot: &str) -> Planner {
    if robot == "throwbot" {
        let model = Urdf::from_file(root("robots/throwbot.urdf"))
            .expect("shipped robot")
            .chain("base_link", "ball")
            .expect("throwing chain");
        let source = ThrowConfiguration::from_file(root("robots/throwbot_source.json"))
            .expect("source configuration");
        return Planner::new(
            model,
            ForwardModelConfig::default(),
            source,
            PlannerConfig::default(),
        )
        .expect("the shipped robot's planner");
    }
    let (file, base, tip) = match robot {
        "panda" => ("robots/panda.urdf", "panda_link0", "panda_link8"),
        "ur5" => ("robots/ur5.urdf", "base", "tool0"),
        other => panic!("DIAGNOSIS_ROBOT: throwbot, panda or ur5, not {other}"),
    };
    let model = Urdf::from_file(root(file))
        .expect("shipped vendor URDF")
        .chain(base, tip)
        .expect("the arm's chain")
        .with_tool(Pose::from_xyz_rpy([0.0, 0.0, 0.12], [0.0; 3]))
        .expect("tool")
        .with_base(Pose::from_xyz_rpy([0.0, 0.0, 0.8], [0.0; 3]))
        .expect("table");
    let scene = ForwardModelConfig {
        aperture_axis: [0.0, 0.0, 1.0],
        ..ForwardModelConfig::default()
    };
    let first = FirstThrowConfig {
        seed: 1,
        ..FirstThrowConfig::default()
    };
    let found = first_throw(&model, &scene, &first).expect("a first throw");
    let config = PlannerConfig {
        region: Some(found.region.clone()),
        ..PlannerConfig::default()
    };
    Planner::new(model, scene, found.source, config)
        .expect("the arm's planner")
        .with_templates(found.templates)
        .expect("templates")
}

/// One run's line for `DIAGNOSIS_VERBOSE=1`.
fn print_case(c: &StudyCase, d: &Diagnosis) {
    let flights = d
        .gap
        .workspace
        .iter()
        .find(|f| f.feature == "flight_time")
        .map_or([f64::NAN; 2], |f| f.span);
    let s = &d.structure;
    let share = d.explained.as_ref().map_or(String::new(), |e| {
        format!(
            " [{}: gap {:.1} cm {:+.1} σ, explained {} ({} of its χ²), left {:.1} cm {:+.1} σ]",
            d.verdict_rule,
            100.0 * e.gap_rms,
            e.gap_sigmas,
            e.share
                .map_or("–".to_string(), |x| format!("{:.0} %", 100.0 * x)),
            e.excess_share
                .map_or("–".to_string(), |x| format!("{:.0} %", 100.0 * x)),
            100.0 * e.remainder_rms,
            e.remainder_sigmas
        )
    });
    eprintln!(
        "{} seed {}: {:?} {:?} (right: {}){share}, held-out {:.1}/{:.1}/{:.1} cm (paper/effect/floor), \
         flights {:.2}-{:.2} s, excess {:.1} σ (test log {:.1} σ), loo χ² {:.1} vs black box {:.1}, \
         jitter {:.1} ms (LR {:.1}), best {:?} {:?}, then {}",
        c.preset,
        c.seed,
        c.verdict,
        c.named,
        c.correct,
        100.0 * c.held_out[0],
        100.0 * c.held_out[1],
        100.0 * c.held_out[2],
        flights[0],
        flights[1],
        s.excess_sigmas,
        s.test_excess_sigmas.unwrap_or(f64::NAN),
        s.black_box_chi2[0],
        s.black_box_chi2[1],
        d.gap
            .noise_floor
            .jitter_check
            .map_or(f64::NAN, |j| 1e3 * j.release_jitter),
        d.gap
            .noise_floor
            .jitter_check
            .map_or(f64::NAN, |j| j.likelihood_ratio),
        d.effects.first().map(|e| (&e.effects, e.score)),
        d.effects.first().map(|e| &e.parameters),
        d.effects
            .iter()
            .skip(1)
            .take(5)
            .map(|e| format!("{} {:.1}", e.name, e.score))
            .collect::<Vec<_>>()
            .join(", "),
    );
}

fn main() {
    let first: u64 = std::env::var("DIAGNOSIS_FIRST_SEED").ok().map_or(1, |v| {
        v.parse().expect("DIAGNOSIS_FIRST_SEED: a positive integer")
    });
    let seeds: u64 = std::env::var("DIAGNOSIS_SEEDS").ok().map_or(20, |v| {
        v.parse().expect("DIAGNOSIS_SEEDS: a positive integer")
    });
    let sizes: Vec<usize> = std::env::var("DIAGNOSIS_THROWS")
        .ok()
        .map_or(vec![17, 40], |v| {
            v.split(',')
                .map(|x| {
                    x.parse()
                        .expect("DIAGNOSIS_THROWS: comma-separated integers")
                })
                .collect()
        });
    let robot = std::env::var("DIAGNOSIS_ROBOT").unwrap_or_else(|_| "throwbot".into());
    let planner = planner(&robot);
    let config = DiagnosisConfig::default();
    // With the release observations and encoder traces in the log (version 2).
    let observe = std::env::var("DIAGNOSIS_OBSERVE").is_ok_and(|v| v == "1");
    let verbose = std::env::var("DIAGNOSIS_VERBOSE").is_ok_and(|v| v == "1");
    let only: Option<Vec<String>> = std::env::var("DIAGNOSIS_PRESETS")
        .ok()
        .map(|v| v.split(',').map(str::to_string).collect());
    // The rows: the presets, or the truths of DIAGNOSIS_TRUTHS (a JSON object of named truths).
    let rows: Vec<(String, Truth)> = match std::env::var("DIAGNOSIS_TRUTHS") {
        Ok(path) => {
            let text = std::fs::read_to_string(root(&path)).expect("DIAGNOSIS_TRUTHS: a file");
            let named: std::collections::BTreeMap<String, Truth> = serde_json::from_str(&text)
                .expect("DIAGNOSIS_TRUTHS: a JSON object of named truths");
            named
                .into_iter()
                .filter(|(k, _)| only.as_ref().is_none_or(|o| o.contains(k)))
                .collect()
        }
        Err(_) => PRESET_NAMES
            .iter()
            .copied()
            .filter(|p| *p != "ideal" && *p != "paper_like")
            .filter(|p| only.as_ref().is_none_or(|o| o.iter().any(|x| x == p)))
            .map(|p| {
                let truth = Preset::named(p, planner.source()).expect("a preset").truth;
                (p.to_string(), truth)
            })
            .collect(),
    };
    for &n in &sizes {
        println!(
            "\n### {robot}: {n} training throws{}, 50 test throws, seeds {first}-{}\n",
            if observe {
                " with release observations and encoder traces"
            } else {
                ""
            },
            first + seeds - 1
        );
        println!(
            "| truth | {} | right | size within 20 % | … at the bound | size interval ∋ truth | held-out ≤ 1.2 × floor | pooled held-out / floor | true shift / floor | s per case |",
            COLUMNS.join(" | ")
        );
        println!(
            "|---|{}---|---|---|---|---|---|---|---|",
            "---|".repeat(COLUMNS.len())
        );
        let mut rejected = Vec::new();
        for (p, truth) in &rows {
            let mut counts = [0usize; 6];
            let (mut right, mut sized, mut named, mut held) = (0, 0, 0, 0);
            let (mut covered, mut intervals) = (0, 0);
            let mut attainable = 0.0;
            let mut seconds = 0.0;
            let (mut held_sq, mut floor_sq, mut shift_sq) = (0.0, 0.0, 0.0);
            for seed in first..first + seeds {
                let clock = std::time::Instant::now();
                let setup = StudySetup {
                    throws: n,
                    test_throws: 50,
                    seed,
                    observe,
                };
                let (c, d) =
                    study_truth(&planner, p, truth, &setup, &config).expect("a study case");
                seconds += clock.elapsed().as_secs_f64();
                if verbose {
                    print_case(&c, &d);
                }
                // Rejected: the verdict was then reached under the jitter the log fits.
                if d.jitter_overridden.is_some() {
                    rejected.push(format!("`{p}` seed {seed}"));
                }
                counts[column(&c)] += 1;
                right += usize::from(c.correct);
                if c.size_ratio.is_some() {
                    named += 1;
                    sized += usize::from(c.size_ratio.is_some_and(|r| (r - 1.0).abs() <= 0.2));
                }
                if let (Some(r), Some([lo, hi])) = (c.size_ratio, c.size_interval) {
                    covered += usize::from(lo <= 1.0 && 1.0 <= hi);
                    intervals += 1;
                    attainable += within_20_percent(r, hi);
                }
                held += usize::from(c.held_out[1] <= 1.2 * c.held_out[2]);
                held_sq += c.held_out[1].powi(2);
                floor_sq += c.held_out[2].powi(2);
                shift_sq += c.true_shift.powi(2);
            }
            let (size, bound, cover) = if named > 0 {
                (
                    format!("{sized}/{named}"),
                    format!("{attainable:.1}/{intervals}"),
                    format!("{covered}/{intervals}"),
                )
            } else {
                ("–".to_string(), "–".to_string(), "–".to_string())
            };
            println!(
                "| `{p}` | {} | {right}/{seeds} | {size} | {bound} | {cover} | {held}/{seeds} | {:.2} | {:.2} | {:.2} |",
                counts.map(|c| c.to_string()).join(" | "),
                (held_sq / floor_sq).sqrt(),
                (shift_sq / floor_sq).sqrt(),
                seconds / seeds as f64
            );
        }
        println!(
            "\nThe configured jitter (14 ms) said not to fit what the judged model leaves \
             (`jitter_check`; the verdict then reached under the jitter the log fits, \
             `jitter_overridden`) in {} of {} runs{}{}.",
            rejected.len(),
            seeds as usize * rows.len(),
            if rejected.is_empty() { "" } else { ": " },
            rejected.join(", ")
        );
    }
}
