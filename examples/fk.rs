//! `fk`: forward kinematics of a URDF chain from the command line, for debugging a URDF.
//!
//! ```text
//! cargo run --release --example fk -- --urdf FILE --base LINK --tip LINK [--joints]
//! ```
//!
//! Reads joint vectors as JSON arrays, one per line on stdin, in chain order, and prints one JSON
//! object per line: `{"position":[x,y,z],"rotation":[[..],[..],[..]],"jacobian":[[..] x6]}`, the
//! tip link's pose in the base link's frame (rotation row-major) and the geometric Jacobian of the
//! tip origin in base-frame axes, rows `[vx vy vz wx wy wz]`, one column per chain joint.
//! A line that is not a valid joint vector prints `{"error": "..."}` and the tool goes on.
//! `--joints` prints the chain's joint names and limits (one JSON object per joint) and exits.
//! This interface is stable.

#[path = "common/pipe.rs"]
mod pipe;

use std::io::{BufRead, Write};

use anyhow::{Context, bail};
use kinematics::{JointKind, Model, forward_with_jacobian};
use serde::Serialize;
use serde_json::json;

/// One output line, fields in the documented order.
#[derive(Serialize)]
struct FkLine {
    position: [f64; 3],
    rotation: [[f64; 3]; 3],
    jacobian: Vec<Vec<f64>>,
}

struct Args {
    urdf: String,
    base: String,
    tip: String,
    joints: bool,
}

fn parse_args() -> anyhow::Result<Args> {
    let (mut urdf, mut base, mut tip, mut joints) = (None, None, None, false);
    let mut it = std::env::args().skip(1);
    while let Some(a) = it.next() {
        match a.as_str() {
            "--urdf" => urdf = it.next(),
            "--base" => base = it.next(),
            "--tip" => tip = it.next(),
            "--joints" => joints = true,
            "-h" | "--help" => {
                println!(
                    "usage: fk --urdf FILE --base LINK --tip LINK [--joints] < joint vectors (JSON arrays, one per line)"
                );
                std::process::exit(0);
            }
            other => bail!("unknown argument {other:?} (try --help)"),
        }
    }
    Ok(Args {
        urdf: urdf.context("--urdf FILE is required")?,
        base: base.context("--base LINK is required")?,
        tip: tip.context("--tip LINK is required")?,
        joints,
    })
}

fn finite_or_null(v: f64) -> serde_json::Value {
    if v.is_finite() {
        json!(v)
    } else {
        serde_json::Value::Null
    }
}

fn main() -> anyhow::Result<()> {
    pipe::exit_quietly_on_broken_pipe();
    pipe::ended_by_closed_pipe(run())
}

fn run() -> anyhow::Result<()> {
    let args = parse_args()?;
    let model = Model::from_urdf_file(&args.urdf, &args.base, &args.tip).with_context(|| {
        format!(
            "loading chain {} -> {} from {}",
            args.base, args.tip, args.urdf
        )
    })?;
    let stdout = std::io::stdout();
    let mut out = stdout.lock();
    if args.joints {
        for j in model.joints() {
            let l = j.limits();
            let kind = match j.kind() {
                JointKind::Revolute => "revolute",
                JointKind::Continuous => "continuous",
                JointKind::Prismatic => "prismatic",
            };
            let row = json!({
                "name": j.name(), "type": kind,
                "lower": finite_or_null(l.lower), "upper": finite_or_null(l.upper),
                "velocity": finite_or_null(l.velocity), "effort": finite_or_null(l.effort),
            });
            writeln!(out, "{row}")?;
        }
        return Ok(());
    }
    let mut data = model.make_data();
    for bytes in std::io::stdin().lock().split(b'\n') {
        // A line that is not UTF-8 is an error line like any other unreadable one.
        let Ok(line) = String::from_utf8(bytes?) else {
            writeln!(out, "{}", json!({"error": "the line is not UTF-8"}))?;
            continue;
        };
        if line.trim().is_empty() {
            continue;
        }
        let result = serde_json::from_str::<Vec<f64>>(&line)
            .map_err(anyhow::Error::from)
            .and_then(|q| Ok(forward_with_jacobian(&model, &mut data, &q)?));
        match result {
            Ok((pose, jac)) => {
                let r = &pose.rotation;
                let t = &pose.translation;
                let line = FkLine {
                    position: [t.x, t.y, t.z],
                    rotation: [0, 1, 2].map(|i| [r[(i, 0)], r[(i, 1)], r[(i, 2)]]),
                    jacobian: (0..6)
                        .map(|i| (0..model.dof()).map(|k| jac[(i, k)]).collect())
                        .collect(),
                };
                writeln!(out, "{}", serde_json::to_string(&line)?)?;
            }
            Err(e) => writeln!(out, "{}", json!({"error": format!("{e:#}")}))?,
        }
    }
    Ok(())
}
