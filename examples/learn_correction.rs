//! `learn_correction`: the paper's learning loop (§5-7) on the shipped robot: plan throws, log
//! where they really land, train the correction from the log, and plan again through it.
//!
//! ```text
//! cargo run --release --example learn_correction -- [LOG.jsonl] [--out DIR]
//! ```
//!
//! With a throw log (`docs/throw-log.md`) it trains the correction on it and writes
//! `correction.json` and `templates.json` to `DIR` (default `target/`). Without one it first
//! makes a log: 17 throws to random targets of the operating range (as in §7.3), "executed" by a
//! stand-in for the real robot. The stand-in is the same robot with a miscalibrated hand: the
//! ball leaves along an axis tilted 6° down and 3° sideways from the one the planner's model
//! assumes. The log goes to `DIR/learn_correction_log.jsonl`. Then it plans five new targets with
//! and without the correction and prints where the stand-in lands.

#[path = "common/pipe.rs"]
mod pipe;

use std::path::PathBuf;

use anyhow::Context;
use ballistic_fwd::{ForwardModel, ForwardModelConfig, ThrowConfiguration};
use kinematics::{Model, Urdf};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use throw_planner::{
    Correction, CorrectionConfig, LogEntry, Planner, PlannerConfig, TemplateLibrary, ThrowLog,
};

fn distance(a: [f64; 2], b: [f64; 2]) -> f64 {
    (a[0] - b[0]).hypot(a[1] - b[1])
}

/// The stand-in robot: where `configuration` really lands.
fn execute(robot: &ForwardModel, configuration: &ThrowConfiguration) -> anyhow::Result<[f64; 2]> {
    Ok(robot.predict(configuration)?.landing)
}

/// The stand-in's aperture axis in the hand (tool) frame: x tilted 6° down and 3° sideways.
fn tilted_axis() -> [f64; 3] {
    let (down, side) = (6f64.to_radians(), 3f64.to_radians());
    [down.cos() * side.cos(), side.sin(), -down.sin()]
}

fn main() -> anyhow::Result<()> {
    pipe::exit_quietly_on_broken_pipe();
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut log_path: Option<PathBuf> = None;
    let mut out = root.join("target");
    let mut args = std::env::args().skip(1);
    while let Some(a) = args.next() {
        match a.as_str() {
            "--out" => out = args.next().context("--out needs a directory")?.into(),
            _ => log_path = Some(a.into()),
        }
    }
    std::fs::create_dir_all(&out)?;
    let model: Model =
        Urdf::from_file(root.join("robots/throwbot.urdf"))?.chain("base_link", "ball")?;
    let source = ThrowConfiguration::from_file(root.join("robots/throwbot_source.json"))?;
    let config = PlannerConfig::default();
    let forward = ForwardModelConfig {
        bin_height: config.bin_height,
        ..ForwardModelConfig::default()
    };
    let robot = ForwardModel::new(
        model.clone(),
        ForwardModelConfig {
            aperture_axis: tilted_axis(),
            ..forward.clone()
        },
    )?;
    let planner = Planner::new(model, forward, source, config)?;

    let log = match &log_path {
        Some(p) => ThrowLog::read(p).with_context(|| format!("reading {}", p.display()))?,
        None => {
            let path = out.join("learn_correction_log.jsonl");
            let _ = std::fs::remove_file(&path);
            let mut rng = ChaCha8Rng::seed_from_u64(17);
            let range = planner.config().range;
            for _ in 0..17 {
                let target = [
                    rng.random_range(range.x[0]..=range.x[1]),
                    rng.random_range(range.y[0]..=range.y[1]),
                ];
                let plan = planner.plan(target)?;
                let measured = execute(&robot, &plan.configuration)?;
                let entry = LogEntry::new(
                    target,
                    plan.configuration.clone(),
                    plan.predicted_landing,
                    measured,
                );
                ThrowLog::append_to_file(&path, &entry)?;
            }
            println!(
                "17 throws by the stand-in robot logged to {}",
                path.display()
            );
            ThrowLog::read(&path)?
        }
    };

    let correction = Correction::train(
        log.entries(),
        &CorrectionConfig::default(),
        &mut ChaCha8Rng::seed_from_u64(1),
    )?;
    let r = correction
        .report()
        .context("a trained correction has a report")?;
    println!("correction trained on {} throws:", r.samples);
    println!(
        "  RMS error, forward model alone:   {:.3} m",
        r.uncorrected_rms
    );
    println!("  RMS error, corrected, training:   {:.3} m", r.train_rms);
    if let Some(loo) = r.leave_one_out_rms {
        println!("  RMS error, corrected, held out:   {loo:.3} m (leave-one-out)");
    }
    let paper = Correction::train(
        log.entries(),
        &CorrectionConfig::paper(),
        &mut ChaCha8Rng::seed_from_u64(1),
    )?;
    if let Some(p) = paper.report() {
        println!(
            "  (the paper's form, n(g) with tanh outputs: {:.3} m training, {} held out)",
            p.train_rms,
            p.leave_one_out_rms
                .map_or("-".to_string(), |v| format!("{v:.3} m"))
        );
    }
    correction.save(out.join("correction.json"))?;
    let templates = TemplateLibrary::from_log(&log);
    templates.save(out.join("templates.json"))?;
    println!(
        "wrote {} and {}",
        out.join("correction.json").display(),
        out.join("templates.json").display()
    );

    if log_path.is_none() {
        let corrected = planner
            .clone()
            .with_correction(correction)
            .with_templates(templates)?;
        println!("new targets, where the stand-in robot lands (miss distance):");
        let mut rng = ChaCha8Rng::seed_from_u64(99);
        let (mut plain_sq, mut corr_sq) = (0.0, 0.0);
        for _ in 0..5 {
            let target = [rng.random_range(1.2..=2.3), rng.random_range(-0.8..=0.8)];
            let a = execute(&robot, &planner.plan(target)?.configuration)?;
            let b = execute(&robot, &corrected.plan(target)?.configuration)?;
            let (da, db) = (distance(a, target), distance(b, target));
            plain_sq += da * da;
            corr_sq += db * db;
            println!(
                "  target ({:.2}, {:+.2}): without correction {:5.1} cm, with {:5.1} cm",
                target[0],
                target[1],
                da * 100.0,
                db * 100.0
            );
        }
        println!(
            "  RMS miss: {:.1} cm without, {:.1} cm with the correction",
            (plain_sq / 5.0).sqrt() * 100.0,
            (corr_sq / 5.0).sqrt() * 100.0
        );
    }
    Ok(())
}
