//! Plans random targets over the shipped robot's operating range with the default planner and
//! throws each plan once with the physics robot, writing the throw log a lab would write.
//!
//! ```text
//! cargo run --release -p throw-physics --example physics_log -- \
//!     [--truth JSON|FILE] [--throws N] [--seed S] [--release-rule hand_velocity|along_aperture] \
//!     [--log-release] [--log-encoders] --out LOG.jsonl
//! ```
//!
//! Then `cargo run --release --example diagnose -- LOG.jsonl` diagnoses it as any lab's log.

use ballistic_fwd::ReleaseVelocity;
use rand::{Rng, SeedableRng};
use throw_physics::{PhysicsRobot, PhysicsTruth};
use throw_planner::{LogEntry, PlanError, ThrowLog};

mod common;

const USAGE: &str = "usage: physics_log [--truth JSON|FILE] [--throws N] [--seed S] \
    [--release-rule hand_velocity|along_aperture] [--log-release] [--log-encoders] --out LOG";

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mut args = std::env::args().skip(1);
    let (mut truth, mut throws, mut seed, mut out) = (PhysicsTruth::default(), 17usize, 1u64, None);
    let (mut rule, mut log_release, mut log_encoders) = ("hand_velocity".to_string(), false, false);
    while let Some(a) = args.next() {
        let mut value = || {
            args.next()
                .ok_or_else(|| format!("{a} needs a value; {USAGE}"))
        };
        match a.as_str() {
            "--truth" => {
                let v = value()?;
                let text = if v.trim_start().starts_with('{') {
                    v
                } else {
                    std::fs::read_to_string(&v)?
                };
                truth = PhysicsTruth::from_json(&text)?;
            }
            "--throws" => throws = value()?.parse()?,
            "--seed" => seed = value()?.parse()?,
            "--out" => out = Some(value()?),
            "--release-rule" => rule = value()?,
            "--log-release" => log_release = true,
            "--log-encoders" => log_encoders = true,
            _ => return Err(format!("unknown argument {a:?}; {USAGE}").into()),
        }
    }
    let out = out.ok_or(USAGE)?;
    let velocity = match rule.as_str() {
        "hand_velocity" => ReleaseVelocity::HandVelocity,
        "along_aperture" => ReleaseVelocity::AlongAperture,
        other => return Err(format!("--release-rule {other:?}; {USAGE}").into()),
    };
    let common::Throwbot {
        urdf,
        model,
        planner,
    } = common::throwbot(velocity)?;
    let scene = planner.forward_model().config().clone();
    let mut robot = PhysicsRobot::new(&urdf, model, scene, truth)?;
    if log_encoders {
        robot = robot.with_encoder_trace(100.0)?;
    }
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
    let range = planner.config().range;
    let mut log = ThrowLog::new();
    while log.len() < throws {
        let target = [
            range.x[0] + (range.x[1] - range.x[0]) * rng.random::<f64>(),
            range.y[0] + (range.y[1] - range.y[0]) * rng.random::<f64>(),
        ];
        let plan = match planner.plan_with_rng(target, &mut rng) {
            Ok(p) => p,
            Err(PlanError::Unreachable { .. }) => continue,
            Err(e) => return Err(e.into()),
        };
        let t = robot.throw_plan(&plan, &mut rng)?;
        let mut e = LogEntry::new(
            target,
            plan.configuration.clone(),
            plan.predicted_landing,
            t.measured_landing,
        );
        if log_release {
            e = e.with_release(t.release);
        }
        if let (true, Some(trace)) = (log_encoders, t.encoder_trace) {
            e = e.with_encoders(trace);
        }
        log.push(e)?;
    }
    log.save(&out)?;
    eprintln!("{throws} throws written to {out}");
    Ok(())
}
