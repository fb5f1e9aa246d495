//! The diagnosis checked on the physics robot (`throw-physics`): logs of a robot made of
//! rigid-body physics, not of the catalogue's formulas. For every case of
//! `throw_physics::CASE_NAMES` (six physical effects alone, two pairs, the noise alone, a
//! compliant mount and wind; sizes drawn from the case's seed; the paper's noise on all), logs
//! of `PHYSICS_THROWS` (default 17) exploration throws and a test log of 50, over
//! `PHYSICS_SEEDS` seeds (default 20) from `PHYSICS_FIRST_SEED` (default 7001, the blind seeds:
//! see crates/throw-physics/README.md), diagnosed in the three ways a user runs it:
//!
//! - `default`: `DiagnosisConfig::default()`, out of the box;
//! - `measured`: the noise the user measured (the hand's 14 ms jitter, 5 mm of landing noise:
//!   1.5 px through the default camera) and the ball (7 cm, 57 g);
//! - `estimated`: as `measured`, the jitter estimated from the log (`release_jitter: null`).
//!
//! Prints, per way, each case's right / confident-wrong / other counts and the pooled rates the
//! issue asks for (right names ≥ 90 %, confident wrong ≤ 3 %, `none` on the noise ≥ 95 %,
//! outside effects `unexplained` ≥ 90 %), as Markdown. `PHYSICS_VERBOSE=1` prints each run: its
//! score, verdict, names, held-out RMS, and the verdict's rule with how much of the gap the
//! verdict's model explains (in size, and of the χ² above the noise) and what it leaves.
//!
//! ```text
//! cargo bench --bench physics_diagnosis
//! PHYSICS_SEEDS=5 PHYSICS_CASES=servo,noise PHYSICS_WAYS=default cargo bench --bench physics_diagnosis
//! PHYSICS_FIRST_SEED=4001 cargo bench --bench physics_diagnosis    # the tuning seeds
//! ```

#![allow(clippy::expect_used)] // bench setup on shipped files: a failure should stop the bench

use ballistic_fwd::{ForwardModelConfig, ReleaseRule, ReleaseVelocity, ThrowConfiguration};
use kinematics::Urdf;
use sim2real::DiagnosisConfig;
use throw_physics::{CASE_NAMES, Score, physics_case, study_physics};
use throw_planner::{Planner, PlannerConfig};
use throw_testbed::StudySetup;

fn root(path: &str) -> std::path::PathBuf {
    std::path::Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/..")).join(path)
}

fn env<T: std::str::FromStr>(name: &str, default: T) -> T {
    std::env::var(name)
        .ok()
        .map(|v| {
            v.parse()
                .ok()
                .unwrap_or_else(|| panic!("{name}={v}: not a number"))
        })
        .unwrap_or(default)
}

/// The diagnosis configuration of each way of running it.
fn way(name: &str) -> DiagnosisConfig {
    let mut c = DiagnosisConfig::default();
    if name == "default" {
        return c;
    }
    c.noise.release_jitter = if name == "estimated" {
        None
    } else {
        Some(0.014)
    };
    c.noise.measurement_noise = 0.005;
    c.ball.diameter = 0.07;
    c.ball.mass = 0.057;
    c
}

fn main() {
    // `cargo bench` passes `--bench`; this is not a criterion bench.
    let urdf = Urdf::from_file(root("robots/throwbot.urdf")).expect("shipped robot");
    let model = urdf.chain("base_link", "ball").expect("throwing chain");
    // A physical hand lets the ball go with the hand's whole velocity: the model is told so
    // (the paper's along-the-axis rule is ~10 cm off on the physics robot, its own test).
    let source = ThrowConfiguration::from_file(root("robots/throwbot_source.json"))
        .expect("source")
        .with_release(ReleaseRule {
            velocity: ReleaseVelocity::HandVelocity,
        });
    let planner = Planner::new(
        model,
        ForwardModelConfig::default(),
        source,
        PlannerConfig::default(),
    )
    .expect("planner");
    let seeds: u64 = env("PHYSICS_SEEDS", 20);
    let first: u64 = env("PHYSICS_FIRST_SEED", 7001);
    let throws: usize = env("PHYSICS_THROWS", 17);
    let verbose = std::env::var("PHYSICS_VERBOSE").is_ok();
    let cases: Vec<String> = std::env::var("PHYSICS_CASES")
        .map(|v| v.split(',').map(str::to_string).collect())
        .unwrap_or_else(|_| CASE_NAMES.iter().map(|s| s.to_string()).collect());
    let ways: Vec<String> = std::env::var("PHYSICS_WAYS")
        .map(|v| v.split(',').map(str::to_string).collect())
        .unwrap_or_else(|_| {
            ["default", "measured", "estimated"]
                .map(String::from)
                .to_vec()
        });
    println!(
        "physics robot (throwbot), {throws} training + 50 test throws, seeds {first}-{}\n",
        first + seeds - 1
    );
    for w in &ways {
        let config = way(w);
        println!(
            "### {w}\n\n| case | right | confident wrong | other | runs |\n|---|---|---|---|---|"
        );
        let mut pooled = [[0usize; 3]; 3]; // effects / noise / outside × right, confident, other
        for name in &cases {
            let mut counts = [0usize; 3];
            for s in first..first + seeds {
                let case = physics_case(name, s).expect("case");
                let setup = StudySetup {
                    throws,
                    test_throws: 50,
                    seed: s + 100_000,
                    observe: false,
                };
                let (c, d) = study_physics(&planner, &urdf, &case, &setup, &config).expect("study");
                let k = match c.score {
                    Score::Right => 0,
                    Score::ConfidentWrong => 1,
                    Score::Wrong => 2,
                };
                counts[k] += 1;
                let group = match name.as_str() {
                    "noise" => 1,
                    "mount" | "wind" => 2,
                    _ => 0,
                };
                pooled[group][k] += 1;
                if verbose {
                    let share = d.explained.as_ref().map_or(String::new(), |e| {
                        format!(
                            " [{}] gap {:.4} m ({:+.1} σ), explained {} ({} of its χ²), left {:.4} m ({:+.1} σ)",
                            d.verdict_rule,
                            e.gap_rms,
                            e.gap_sigmas,
                            e.share.map_or("–".into(), |s| format!("{:.0} %", 100.0 * s)),
                            e.excess_share
                                .map_or("–".into(), |s| format!("{:.0} %", 100.0 * s)),
                            e.remainder_rms,
                            e.remainder_sigmas
                        )
                    });
                    let share = match &d.jitter_overridden {
                        Some(j) => format!(
                            "{share}, decided under the log's jitter {:.1} ms",
                            1e3 * j.release_jitter
                        ),
                        None => share,
                    };
                    eprintln!(
                        "{w} {name} seed {s}: {:?} {:?} {:?} held-out {:.4}/{:.4} floor {:.4}{share}",
                        c.score, c.verdict, c.named, c.held_out[0], c.held_out[1], c.held_out[2]
                    );
                }
            }
            let n = counts.iter().sum::<usize>();
            println!(
                "| {name} | {} | {} | {} | {n} |",
                counts[0], counts[1], counts[2]
            );
        }
        let rate = |g: [usize; 3], k: usize| {
            let n = g.iter().sum::<usize>();
            if n == 0 {
                "–".to_string()
            } else {
                format!("{:.0} % of {n}", 100.0 * g[k] as f64 / n as f64)
            }
        };
        let all = [0, 1, 2].map(|k| pooled.iter().map(|g| g[k]).sum::<usize>());
        println!(
            "\neffects named right: {}; confident wrong (all cases): {}; `none` on the noise: {}; \
             outside effects `unexplained`: {}\n",
            rate(pooled[0], 0),
            rate(all, 1),
            rate(pooled[1], 0),
            rate(pooled[2], 0)
        );
    }
}
