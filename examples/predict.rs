//! `predict`: where a throw configuration lands, by the paper's forward model (§3).
//!
//! ```text
//! cargo run --release --example predict -- [CONFIG.json] [--json] [--out DIR]
//!     [--urdf FILE --base LINK --tip LINK] [--mount X,Y,Z,R,P,Y] [--ball X,Y,Z]
//!     [--aperture X,Y,Z] [--bin-height M] [--rate HZ] [--effects EFFECTS.json]
//! ```
//!
//! Loads the robot (default: the shipped `robots/throwbot.urdf`, chain `base_link` → `ball`, the
//! ball's link at `(0.045, 0, −0.07)` of `r_hand` with its axes, whose x axis is the aperture
//! axis; the robot options are those of `first_throw` and `throw_at`, `--tool` another name of
//! `--ball`) and a throw configuration (default: `robots/throwbot_source.json`), prints the release
//! state and the landing point at the bin height (default 0.34 m), and writes the hand trajectory
//! (`predict_hand.csv`: `time,x,y,z,vx,vy,vz,ax,ay,az,speed_along_axis`) and the joint trajectory
//! at the control rate (`predict_joints.csv`: `time,<joint>.q,<joint>.qd,<joint>.qdd`, default
//! 100 Hz) to `DIR` (default `target/`).
//!
//! `--effects EFFECTS.json` adds unmodelled effects to the paper's model: a JSON list of effects in
//! their serde form (`docs/effects.md`; one example per effect in `robots/effects/`), e.g.
//! `[{"release_delay": {"delay": 0.02}}, {"drag": {"diameter": 0.067, "mass": 0.057,
//! "drag_coefficient": 0.55}}]`. The release state and landing printed are then the ones with the
//! effects applied, beside the paper model's landing.
//!
//! With `--json` it prints instead one JSON object and writes no files:
//! `{"gravity": g, "bin_height": h, "release": {"time": t, "position": [x, y, z],
//! "velocity": [vx, vy, vz], "planned_time": t, "spin": [wx, wy, wz]}, "flight_time": t,
//! "landing": [x, y], "effects": [names]}` (SI units, world frame; with the effects applied:
//! `release.time` is when the ball leaves the hand — `ReleaseState::leave_time` —, `planned_time` the planned release instant, not when to command the hand open: `throw_at` gives that as `open_command_time`). This
//! interface is stable: scripts rely on it, and fields are only ever added at the end.

#[path = "common/pipe.rs"]
mod pipe;

#[path = "common/robot.rs"]
mod robot;

use std::path::PathBuf;

use anyhow::{Context, bail};
use ballistic_fwd::{ForwardModel, ForwardModelConfig, ThrowConfiguration, read_effects};
use serde::Serialize;

/// The `--json` output, fields in the documented order.
#[derive(Serialize)]
struct JsonOut {
    gravity: f64,
    bin_height: f64,
    release: JsonRelease,
    flight_time: f64,
    landing: [f64; 2],
    effects: Vec<&'static str>,
}

#[derive(Serialize)]
struct JsonRelease {
    time: f64,
    position: [f64; 3],
    velocity: [f64; 3],
    planned_time: f64,
    spin: [f64; 3],
}

struct Args {
    config: PathBuf,
    json: bool,
    out: PathBuf,
    robot: robot::RobotArgs,
    rate: f64,
    effects: Option<PathBuf>,
}

fn parse_args() -> anyhow::Result<Args> {
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR"));
    let mut a = Args {
        config: root.join("robots/throwbot_source.json"),
        json: false,
        out: root.join("target"),
        robot: robot::RobotArgs::default(),
        rate: 100.0,
        effects: None,
    };
    let mut it = std::env::args().skip(1);
    let value = |name: &str, it: &mut dyn Iterator<Item = String>| {
        it.next().with_context(|| format!("{name} needs a value"))
    };
    while let Some(arg) = it.next() {
        let taken = {
            let mut next = || value(&arg, &mut it);
            a.robot.take(&arg, &mut next)?
        };
        if taken {
            continue;
        }
        match arg.as_str() {
            "--json" => a.json = true,
            "--out" => a.out = value("--out", &mut it)?.into(),
            "--rate" => a.rate = value("--rate", &mut it)?.parse()?,
            "--effects" => a.effects = Some(value("--effects", &mut it)?.into()),
            "-h" | "--help" => {
                println!(
                    "usage: predict [CONFIG.json] [--json] [--out DIR] {} [--rate HZ] [--effects EFFECTS.json]",
                    robot::USAGE
                );
                std::process::exit(0);
            }
            other if other.starts_with("--") => bail!("unknown option {other:?} (try --help)"),
            path => a.config = path.into(),
        }
    }
    Ok(a)
}

fn main() -> anyhow::Result<()> {
    pipe::exit_quietly_on_broken_pipe();
    let a = parse_args()?;
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
    let (model, paper) = a.robot.build(root)?;
    let effects = match &a.effects {
        Some(path) => read_effects(path)?,
        None => Vec::new(),
    };
    let config = ForwardModelConfig {
        effects,
        ..paper.clone()
    };
    let g = ForwardModel::new(model.clone(), config)?;
    let cfg = ThrowConfiguration::from_file(&a.config)?;
    let p = g.predict(&cfg)?;
    let r = &p.release;
    let names: Vec<&'static str> = g.effects().effects().iter().map(|e| e.name()).collect();
    if a.json {
        let out = JsonOut {
            gravity: g.config().gravity,
            bin_height: g.config().bin_height,
            release: JsonRelease {
                time: r.leave_time,
                position: r.position,
                velocity: r.velocity,
                planned_time: r.planned_time,
                spin: r.spin,
            },
            flight_time: p.flight.time,
            landing: p.landing,
            effects: names,
        };
        println!("{}", serde_json::to_string(&out)?);
        return Ok(());
    }
    let v = |x: [f64; 3]| format!("({:+.3}, {:+.3}, {:+.3})", x[0], x[1], x[2]);
    println!(
        "{}: {} joints ({} → {}), throw of {:.3} s",
        a.config.display(),
        g.model().dof(),
        g.model().base(),
        g.model().tip(),
        cfg.duration()
    );
    if !names.is_empty() {
        let without = ForwardModel::new(model, paper)?.predict(&cfg)?.landing;
        println!(
            "effects {}: planned release at t = {:.4} s; without them it lands at ({:.3}, {:.3}) m",
            names.join(", "),
            r.planned_time,
            without[0],
            without[1]
        );
    }
    println!(
        "ball leaves the hand at t = {:.4} s: at {} m, velocity {} m/s ({:.3} m/s along the aperture axis {})",
        r.leave_time,
        v(r.position),
        v(r.velocity),
        r.speed_along_axis,
        v(r.aperture_axis)
    );
    println!(
        "flight {:.3} s, apex {} m; lands at z = {} m at (x, y) = ({:.3}, {:.3}) m",
        p.flight.time,
        v(p.flight.apex),
        g.config().bin_height,
        p.landing[0],
        p.landing[1]
    );

    std::fs::create_dir_all(&a.out)?;
    let hand = a.out.join("predict_hand.csv");
    let mut data = g.make_data();
    let trace = g.hand_trace(&mut data, &cfg, a.rate)?;
    trace.write_csv(std::io::BufWriter::new(std::fs::File::create(&hand)?))?;
    let joints = a.out.join("predict_joints.csv");
    let samples = cfg.trajectory()?.sample(a.rate)?;
    samples.write_csv(std::io::BufWriter::new(std::fs::File::create(&joints)?))?;
    println!(
        "wrote {} and {} ({} ticks at {} Hz)",
        hand.display(),
        joints.display(),
        samples.len(),
        a.rate
    );
    Ok(())
}
