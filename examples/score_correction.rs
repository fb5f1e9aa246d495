//! `score_correction`: how well a learned correction predicts throws it was not trained on.
//!
//! ```text
//! cargo run --release --example score_correction -- --log HELD_OUT.jsonl
//!     (--correction CORRECTION.json | --residual RESIDUAL.json) [--config PLANNER.json] [--json]
//! ```
//!
//! For every throw of the log it compares the measured landing with the forward model's landing
//! as logged (uncorrected) and with the correction's: a network correction (`Correction`, the
//! paper's Eq. 11-12, applied to the logged prediction) or a residual correction
//! (`ResidualCorrection`, which reads the whole prediction, recomputed for the shipped robot at
//! the bin height of `--config`, default 0.34 m). It prints the RMS miss of both and how many
//! throws each would have put in the paper's bin (a miss below 14 cm less a tennis ball's
//! radius). With `--json`: `{"throws": n, "rms_uncorrected": m, "rms_corrected": m,
//! "hits_uncorrected": k, "hits_corrected": k}` (fields only ever added at the end).

#[path = "common/pipe.rs"]
mod pipe;

use std::path::PathBuf;

use anyhow::{Context, bail};
use ballistic_fwd::{ForwardModel, ForwardModelConfig};
use kinematics::Urdf;
use serde::Serialize;
use throw_planner::{Correction, PlannerConfig, ResidualCorrection, ThrowLog};

/// The paper's bin (Ø 28 cm) less a tennis ball's radius: the largest miss that is a hit \[m\].
const HIT_RADIUS: f64 = 0.14 - 0.0335;

#[derive(Serialize)]
struct JsonOut {
    throws: usize,
    rms_uncorrected: f64,
    rms_corrected: f64,
    hits_uncorrected: usize,
    hits_corrected: usize,
}

enum Which {
    Network(Correction),
    Residual(Box<ResidualCorrection>, Box<ForwardModel>),
}

fn main() -> anyhow::Result<()> {
    pipe::exit_quietly_on_broken_pipe();
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
    let (mut log, mut correction, mut residual, mut config, mut json) =
        (None, None, None, None, false);
    let mut it = std::env::args().skip(1);
    while let Some(flag) = it.next() {
        let mut value = || it.next().with_context(|| format!("{flag} needs a value"));
        match flag.as_str() {
            "--log" => log = Some(PathBuf::from(value()?)),
            "--correction" => correction = Some(PathBuf::from(value()?)),
            "--residual" => residual = Some(PathBuf::from(value()?)),
            "--config" => config = Some(PathBuf::from(value()?)),
            "--json" => json = true,
            "-h" | "--help" => {
                println!(
                    "usage: score_correction --log HELD_OUT.jsonl (--correction FILE.json | \
                     --residual FILE.json) [--config PLANNER.json] [--json]"
                );
                return Ok(());
            }
            other => bail!("unknown argument {other:?} (try --help)"),
        }
    }
    let Some(log) = log else {
        bail!("give the held-out log with --log FILE.jsonl (try --help)");
    };
    let log = ThrowLog::read(&log)?;
    if log.is_empty() {
        bail!("the log has no throws to score");
    }
    let which = match (correction, residual) {
        (Some(c), None) => Which::Network(Correction::load(c)?),
        (None, Some(r)) => {
            let planner = match config {
                Some(p) => PlannerConfig::from_json(
                    &std::fs::read_to_string(&p)
                        .with_context(|| format!("reading {}", p.display()))?,
                )?,
                None => PlannerConfig::default(),
            };
            let model =
                Urdf::from_file(root.join("robots/throwbot.urdf"))?.chain("base_link", "ball")?;
            let forward = ForwardModel::new(
                model,
                ForwardModelConfig {
                    bin_height: planner.bin_height,
                    ..ForwardModelConfig::default()
                },
            )?;
            Which::Residual(Box::new(ResidualCorrection::load(r)?), Box::new(forward))
        }
        _ => bail!("give exactly one of --correction FILE.json and --residual FILE.json"),
    };
    let (mut sq0, mut sq1, mut hits0, mut hits1) = (0.0, 0.0, 0, 0);
    for (line, e) in log.entries().iter().enumerate() {
        let corrected = match &which {
            Which::Network(c) => c.apply(e.predicted_landing)?,
            Which::Residual(r, forward) => {
                let p = forward
                    .predict(&e.configuration)
                    .with_context(|| format!("throw {}: predicting its configuration", line + 1))?;
                r.apply(&p)
            }
        };
        let miss = |a: [f64; 2]| (a[0] - e.measured_landing[0]).hypot(a[1] - e.measured_landing[1]);
        let (m0, m1) = (miss(e.predicted_landing), miss(corrected));
        sq0 += m0 * m0;
        sq1 += m1 * m1;
        hits0 += usize::from(m0 < HIT_RADIUS);
        hits1 += usize::from(m1 < HIT_RADIUS);
    }
    let n = log.len();
    let out = JsonOut {
        throws: n,
        rms_uncorrected: (sq0 / n as f64).sqrt(),
        rms_corrected: (sq1 / n as f64).sqrt(),
        hits_uncorrected: hits0,
        hits_corrected: hits1,
    };
    if json {
        println!("{}", serde_json::to_string(&out)?);
    } else {
        println!(
            "{n} held-out throws: RMS miss {:.1} cm uncorrected, {:.1} cm corrected; \
             in the paper's bin {hits0} uncorrected, {hits1} corrected",
            out.rms_uncorrected * 100.0,
            out.rms_corrected * 100.0
        );
    }
    Ok(())
}
