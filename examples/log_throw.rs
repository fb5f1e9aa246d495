//! `log_throw`: appends one real throw to a throw log — the plan that was thrown (written by
//! `throw_at --plan-out`) and where the ball was measured to land.
//!
//! ```text
//! cargo run --release --example log_throw -- --plan PLAN.json --landing X,Y --log LOG.jsonl
//!     [--notes TEXT]
//! ```
//!
//! The record (`docs/throw-log.md`) holds the target, the configuration, the forward model's
//! landing from the plan and the measured landing \[m, world frame, at the bin's height\]. The
//! append is one write on a line of its own, flushed to disk (`ThrowLog::append_to_file`), so a
//! crash never leaves half a record glued to the next. It prints the log's length and the miss.

#[path = "common/pipe.rs"]
mod pipe;

use std::path::PathBuf;

use anyhow::{Context, bail};
use throw_planner::{LogEntry, ThrowLog, ThrowPlan};

struct Args {
    plan: PathBuf,
    landing: [f64; 2],
    log: PathBuf,
    notes: Option<String>,
}

fn parse_pair(text: &str) -> anyhow::Result<[f64; 2]> {
    let v: Vec<f64> = text
        .split(',')
        .map(|s| s.trim().parse::<f64>())
        .collect::<Result<_, _>>()
        .with_context(|| format!("--landing {text:?}: expected X,Y in metres"))?;
    match v[..] {
        [x, y] if x.is_finite() && y.is_finite() => Ok([x, y]),
        _ => bail!("--landing {text:?}: expected two finite numbers X,Y in metres"),
    }
}

fn parse_args() -> anyhow::Result<Args> {
    let (mut plan, mut landing, mut log, mut notes) = (None, None, None, None);
    let mut it = std::env::args().skip(1);
    while let Some(flag) = it.next() {
        let mut value = || it.next().with_context(|| format!("{flag} needs a value"));
        match flag.as_str() {
            "--plan" => plan = Some(PathBuf::from(value()?)),
            "--landing" => landing = Some(parse_pair(&value()?)?),
            "--log" => log = Some(PathBuf::from(value()?)),
            "--notes" => notes = Some(value()?),
            "-h" | "--help" => {
                println!(
                    "usage: log_throw --plan PLAN.json --landing X,Y --log LOG.jsonl [--notes TEXT]"
                );
                std::process::exit(0);
            }
            other => bail!("unknown argument {other:?} (try --help)"),
        }
    }
    match (plan, landing, log) {
        (Some(plan), Some(landing), Some(log)) => Ok(Args {
            plan,
            landing,
            log,
            notes,
        }),
        _ => bail!("give --plan PLAN.json, --landing X,Y and --log LOG.jsonl (try --help)"),
    }
}

fn main() -> anyhow::Result<()> {
    pipe::exit_quietly_on_broken_pipe();
    let args = parse_args()?;
    let plan = ThrowPlan::load(&args.plan)?;
    let mut entry = LogEntry::new(
        plan.target,
        plan.configuration.clone(),
        plan.predicted_landing,
        args.landing,
    );
    if let Some(n) = args.notes {
        entry = entry.with_notes(n);
    }
    ThrowLog::append_to_file(&args.log, &entry)?;
    let count = ThrowLog::read(&args.log)?.len();
    let miss = |a: [f64; 2]| (a[0] - args.landing[0]).hypot(a[1] - args.landing[1]);
    println!(
        "logged throw {count} to {}: target ({:.3}, {:.3}) m, predicted ({:.3}, {:.3}) m, measured ({:.3}, {:.3}) m; \
         the prediction missed by {:.1} cm, the plan's corrected landing by {:.1} cm",
        args.log.display(),
        plan.target[0],
        plan.target[1],
        plan.predicted_landing[0],
        plan.predicted_landing[1],
        args.landing[0],
        args.landing[1],
        miss(plan.predicted_landing) * 100.0,
        miss(plan.corrected_landing) * 100.0,
    );
    Ok(())
}
