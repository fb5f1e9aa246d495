//! The diagnosis checked on withheld-effect data: for every preset of the virtual robot (one
//! catalogue effect each at a plausible size, the paper's model, and the two effects outside the
//! catalogue; all with the paper's noise), logs of 17 and 40 exploration throws and a test log of
//! 50, over `DIAGNOSIS_SEEDS` seeds (default 20) from `DIAGNOSIS_FIRST_SEED` (default 1); prints the confusion matrix (truth × verdict) and
//! the rates the issue asks for, as Markdown.
//!
//! The held-out columns compare the test-log RMS of the model with the diagnosed effect against
//! the noise floor: per run (how often it is within 1.2 × the floor; with 50 test throws of
//! heavy-tailed noise a single run's RMS scatters by about ±15 %, so even the true model misses
//! that bound now and then) and pooled over the seeds (√(mean square) over √(mean floor²)).
//!
//! ```text
//! cargo bench --bench diagnosis_quality
//! DIAGNOSIS_SEEDS=5 DIAGNOSIS_THROWS=40 DIAGNOSIS_PRESETS=servo,wind cargo bench --bench diagnosis_quality
//! ```

#![allow(clippy::expect_used)] // bench setup on shipped files: a failure should stop the bench

use ballistic_fwd::ThrowConfiguration;
use kinematics::Urdf;
use sim2real::{DiagnosisConfig, PRESET_NAMES, StudyCase, StudySetup, Verdict, study_case};

fn root(path: &str) -> std::path::PathBuf {
    std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join(path)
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
    let model = Urdf::from_file(root("robots/throwbot.urdf"))
        .expect("shipped robot")
        .chain("base_link", "ball")
        .expect("throwing chain");
    let source = ThrowConfiguration::from_file(root("robots/throwbot_source.json"))
        .expect("source configuration");
    let config = DiagnosisConfig::default();
    let only: Option<Vec<String>> = std::env::var("DIAGNOSIS_PRESETS")
        .ok()
        .map(|v| v.split(',').map(str::to_string).collect());
    let presets: Vec<&str> = PRESET_NAMES
        .iter()
        .copied()
        .filter(|p| *p != "ideal" && *p != "paper_like")
        .filter(|p| only.as_ref().is_none_or(|o| o.iter().any(|x| x == p)))
        .collect();
    for &n in &sizes {
        println!(
            "\n### {n} training throws, 50 test throws, seeds {first}-{}\n",
            first + seeds - 1
        );
        println!(
            "| truth | {} | right | size within 20 % | held-out ≤ 1.2 × floor | pooled held-out / floor | s per case |",
            COLUMNS.join(" | ")
        );
        println!("|---|{}---|---|---|---|---|", "---|".repeat(COLUMNS.len()));
        for p in &presets {
            let mut counts = [0usize; 6];
            let (mut right, mut sized, mut named, mut held) = (0, 0, 0, 0);
            let mut seconds = 0.0;
            let (mut held_sq, mut floor_sq) = (0.0, 0.0);
            for seed in first..first + seeds {
                let clock = std::time::Instant::now();
                let setup = StudySetup {
                    throws: n,
                    test_throws: 50,
                    seed,
                    observe: false,
                };
                let (c, _) = study_case(&model, &source, p, &setup, &config)
                    .expect("a study case of a shipped preset");
                seconds += clock.elapsed().as_secs_f64();
                counts[column(&c)] += 1;
                right += usize::from(c.correct);
                if c.size_ratio.is_some() {
                    named += 1;
                    sized += usize::from(c.size_ratio.is_some_and(|r| (r - 1.0).abs() <= 0.2));
                }
                held += usize::from(c.held_out[1] <= 1.2 * c.held_out[2]);
                held_sq += c.held_out[1].powi(2);
                floor_sq += c.held_out[2].powi(2);
            }
            let size = if named > 0 {
                format!("{sized}/{named}")
            } else {
                "–".to_string()
            };
            println!(
                "| `{p}` | {} | {right}/{seeds} | {size} | {held}/{seeds} | {:.2} | {:.2} |",
                counts.map(|c| c.to_string()).join(" | "),
                (held_sq / floor_sq).sqrt(),
                seconds / seeds as f64
            );
        }
    }
}
