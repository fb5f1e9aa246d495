//! `paper_experiment`: the paper's experiment (§7.3-7.4, Table 1) on a virtual robot.
//!
//! ```text
//! cargo run --release --example paper_experiment -- [--preset NAME] [--seed N] [--json]
//!     [--out DIR] [--training-throws N] [--targets N] [--throws N] [--method paper|residual|effects|robust|online]
//! ```
//!
//! The shipped robot (`robots/throwbot.urdf`, its source throw `robots/throwbot_source.json`)
//! is the virtual robot, with the hidden truth of the preset (default `paper_like`: a mixture of
//! effects and noise tuned to the paper's robot; `--preset` takes any of
//! `throw_testbed::PRESET_NAMES`). The planner knows only the paper's model. With the seed (default
//! 1) everything is reproducible.
//!
//! 1. 17 training throws (`--training-throws`) at random targets over the operating range are
//!    planned, thrown and logged; the paper's correction (2-5-2, tanh outputs) is trained on them
//!    and a template library grown from them; with `--method residual` the planner uses instead
//!    a residual on the throw's features chosen by leave-one-out error
//!    (`throw_planner::ResidualCorrection`: no correction, an offset or a ridge fit), and with
//!    `--method effects` first adds the effect the diagnosis identifies to its forward model;
//!    `--method robust` also plans throws that forgive the hand's 14 ms opening-time jitter;
//!    `--method online` also learns from every training throw as it is thrown (each is planned
//!    with what the ones before it taught: `sim2real::OnlineLearner`);
//! 2. 5 bins (`--targets`) at random places are located by the robot's vision system; each gets
//!    a plan from the corrected planner and one from the uncorrected planner, each thrown 10
//!    times (`--throws`);
//! 3. it prints Table 1 (per bin: mean landing, spread, hits) beside the paper's numbers, the
//!    success rates and the noise ceiling (the hit probability of a perfect plan with this
//!    noise), and writes to `DIR` (default `target/paper_experiment/`): the training log
//!    (`training.jsonl`), the SVG plots `landings.svg` (Fig. 7b), `correction.svg` (Fig. 8) and
//!    `joint_curves.svg` (Fig. 3, the first bin's corrected plan).
//!
//! With `--json` it prints one JSON object instead (and writes no files):
//! `{"preset": name, "training_rms_before": m, "training_rms_after": m, "loo_rms": m,
//! "success_rate": r, "success_rate_uncorrected": r, "noise_ceiling": r, "repeat_spread": m,
//! "targets": [{"target": [x, y], "measured_target": [x, y], "mean_landing": [x, y],
//! "spread": m, "hits": n, "throws": n, "plan_miss": m}, ...]}` (SI units; `targets` is the
//! corrected planner's; a hit is a ball centre within 0.14 − 0.0335 m of the bin's centre where
//! it crosses the rim's plane; `plan_miss` is how far the plan itself aimed from the located bin,
//! non-zero when the planner could not reach it and its closest plan was thrown), then
//! `"method": name, "effects_added": [names], "correction_form": "network"|"none"|"offset"|"linear",
//! "miss_rms": m, "miss_rms_uncorrected": m` (the RMS distance of the evaluation throws from
//! their bins: the held-out error). This interface is stable: fields are only ever added.

#[path = "common/pipe.rs"]
mod pipe;

use std::path::PathBuf;
use std::time::Instant;

use anyhow::{Context, bail};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use serde::Serialize;
use throw_testbed::{
    CorrectionMethod, ExperimentConfig, ExperimentReport, PRESET_NAMES, TargetResult,
    run_paper_experiment,
};

#[path = "common/virtual_robot.rs"]
mod virtual_robot;
use virtual_robot::{Shipped, shipped};

struct Args {
    preset: String,
    seed: u64,
    json: bool,
    out: PathBuf,
    config: ExperimentConfig,
}

fn parse_args(root: &std::path::Path) -> anyhow::Result<Args> {
    let mut a = Args {
        preset: "paper_like".into(),
        seed: 1,
        json: false,
        out: root.join("target/paper_experiment"),
        config: ExperimentConfig::default(),
    };
    let mut it = std::env::args().skip(1);
    while let Some(flag) = it.next() {
        let mut value = || it.next().with_context(|| format!("{flag} needs a value"));
        match flag.as_str() {
            "--preset" => a.preset = value()?,
            "--seed" => a.seed = value()?.parse().context("--seed: not an integer")?,
            "--json" => a.json = true,
            "--out" => a.out = value()?.into(),
            "--training-throws" => {
                a.config.training_throws = value()?.parse().context("--training-throws")?
            }
            "--targets" => a.config.targets = value()?.parse().context("--targets")?,
            "--throws" => a.config.throws_per_target = value()?.parse().context("--throws")?,
            "--method" => {
                a.config.method = match value()?.as_str() {
                    "paper" => CorrectionMethod::Paper,
                    "residual" => CorrectionMethod::Residual,
                    "effects" => CorrectionMethod::Effects,
                    "robust" => CorrectionMethod::Robust,
                    "online" => CorrectionMethod::Online,
                    other => {
                        bail!(
                            "--method: {other:?} is not one of paper, residual, effects, robust, online"
                        )
                    }
                }
            }
            "-h" | "--help" => {
                println!(
                    "usage: paper_experiment [--preset NAME] [--seed N] [--json] [--out DIR] \
                     [--training-throws N] [--targets N] [--throws N] \
                     [--method paper|residual|effects|robust|online]\npresets: {}",
                    PRESET_NAMES.join(", ")
                );
                std::process::exit(0);
            }
            other => bail!("unknown argument {other:?} (try --help)"),
        }
    }
    Ok(a)
}

/// The `--json` output's per-bin object, fields in the documented order.
#[derive(Serialize)]
struct JsonTarget {
    target: [f64; 2],
    measured_target: [f64; 2],
    mean_landing: [f64; 2],
    spread: f64,
    hits: usize,
    throws: usize,
    plan_miss: f64,
}

/// The `--json` output, fields in the documented order.
#[derive(Serialize)]
struct JsonOut<'a> {
    preset: &'a str,
    training_rms_before: f64,
    training_rms_after: f64,
    loo_rms: Option<f64>,
    success_rate: f64,
    success_rate_uncorrected: f64,
    noise_ceiling: f64,
    repeat_spread: f64,
    targets: Vec<JsonTarget>,
    method: &'a str,
    effects_added: &'a [String],
    correction_form: &'a str,
    miss_rms: f64,
    miss_rms_uncorrected: f64,
}

fn json_targets(targets: &[TargetResult]) -> Vec<JsonTarget> {
    targets
        .iter()
        .map(|t| JsonTarget {
            target: t.target,
            measured_target: t.measured_target,
            mean_landing: t.mean_landing,
            spread: t.spread,
            hits: t.hits,
            throws: t.throws,
            plan_miss: t.plan_miss,
        })
        .collect()
}

fn print_table(title: &str, targets: &[TargetResult]) {
    println!("{title}");
    println!("  bin   target (x, y) m    mean landing (x, y) m   spread m   hits / throws");
    for (k, t) in targets.iter().enumerate() {
        let aimed = if t.plan_miss > 0.01 {
            format!(
                "   (unreachable: its closest plan aimed {:.2} m off)",
                t.plan_miss
            )
        } else {
            String::new()
        };
        println!(
            "  {}     ({:.2}, {:+.2})       ({:.3}, {:+.3})          {:.3}      {} / {}{aimed}",
            k + 1,
            t.target[0],
            t.target[1],
            t.mean_landing[0],
            t.mean_landing[1],
            t.spread,
            t.hits,
            t.throws
        );
    }
}

fn print_report(r: &ExperimentReport, description: &str, config: &ExperimentConfig, seconds: f64) {
    println!("virtual robot: preset {} ({description})", r.preset);
    println!(
        "training: {} throws; RMS |measured − predicted| {:.3} m → {:.3} m after the correction \
         (leave-one-out {}); the paper: 0.388 → 0.088 m",
        r.training_log.len(),
        r.training_rms_before,
        r.training_rms_after,
        r.loo_rms
            .map_or("not measured".to_string(), |v| format!("{v:.3} m")),
    );
    let added = if r.effects_added.is_empty() {
        String::new()
    } else {
        format!("the effects {} added, ", r.effects_added.join(" + "))
    };
    println!(
        "method {}: {added}correction form {}",
        r.method, r.correction_form
    );
    print_table("with the correction:", &r.targets);
    print_table("without it:", &r.targets_uncorrected);
    println!(
        "success rate {:.2} with the correction, {:.2} without (the paper: 0.46); noise ceiling \
         {:.2} (a perfect plan's hit probability with this noise, bin Ø {:.2} m, ball Ø {:.3} m)",
        r.success_rate,
        r.success_rate_uncorrected,
        r.noise_ceiling,
        2.0 * config.bin_radius,
        2.0 * config.ball_radius
    );
    println!(
        "held-out miss RMS {:.3} m with the correction, {:.3} m without; repeated throws of one \
         plan scatter by {:.3} m RMS (the paper: 0.08 m); {:.1} s",
        r.miss_rms, r.miss_rms_uncorrected, r.repeat_spread, seconds
    );
}

fn main() -> anyhow::Result<()> {
    pipe::exit_quietly_on_broken_pipe();
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
    let args = parse_args(root)?;
    let Shipped {
        preset,
        robot,
        planner,
    } = shipped(root, &args.preset)?;
    let mut rng = ChaCha8Rng::seed_from_u64(args.seed);
    let clock = Instant::now();
    let report = run_paper_experiment(preset.name, &planner, &robot, &args.config, &mut rng)?;
    let seconds = clock.elapsed().as_secs_f64();
    if args.json {
        let out = JsonOut {
            preset: &report.preset,
            training_rms_before: report.training_rms_before,
            training_rms_after: report.training_rms_after,
            loo_rms: report.loo_rms,
            success_rate: report.success_rate,
            success_rate_uncorrected: report.success_rate_uncorrected,
            noise_ceiling: report.noise_ceiling,
            repeat_spread: report.repeat_spread,
            targets: json_targets(&report.targets),
            method: &report.method,
            effects_added: &report.effects_added,
            correction_form: &report.correction_form,
            miss_rms: report.miss_rms,
            miss_rms_uncorrected: report.miss_rms_uncorrected,
        };
        println!("{}", serde_json::to_string(&out)?);
        return Ok(());
    }
    print_report(&report, preset.description, &args.config, seconds);
    std::fs::create_dir_all(&args.out)
        .with_context(|| format!("creating {}", args.out.display()))?;
    report.training_log.save(args.out.join("training.jsonl"))?;
    let plots = [
        (
            "landings.svg",
            throw_testbed::plots::landings_svg(&report, args.config.bin_radius)?,
        ),
        (
            "correction.svg",
            sim2real::plots::correction_svg(
                &report.correction,
                &planner.config().range,
                &report.training_log,
            )?,
        ),
        (
            "joint_curves.svg",
            sim2real::plots::joint_curves_svg(
                &report.plans[0].configuration,
                Some(report.plans[0].prediction.release.planned_time),
            )?,
        ),
    ];
    for (name, svg) in plots {
        let path = args.out.join(name);
        std::fs::write(&path, svg).with_context(|| format!("writing {}", path.display()))?;
    }
    println!(
        "wrote {}/training.jsonl, landings.svg, correction.svg, joint_curves.svg",
        args.out.display()
    );
    Ok(())
}
