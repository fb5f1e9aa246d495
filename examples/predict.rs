//! `predict`: where a throw configuration lands, by the paper's forward model (§3).
//!
//! ```text
//! cargo run --release --example predict -- [CONFIG.json] [--json] [--out DIR]
//!     [--urdf FILE --base LINK --tip LINK --tool X,Y,Z[,ROLL,PITCH,YAW]]
//!     [--bin-height M] [--rate HZ] [--effects EFFECTS.json]
//! ```
//!
//! Loads the robot (default: the shipped `robots/throwbot.urdf`, chain `base_link` → `ball`, the
//! ball's link at `(0.045, 0, −0.07)` of `r_hand` with its axes, whose x axis is the aperture
//! axis) and a throw configuration (default: `robots/throwbot_source.json`), prints the release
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
//! `release.time` is when the ball leaves, `planned_time` the planned release instant). This
//! interface is stable: scripts rely on it, and fields are only ever added at the end.

use std::path::PathBuf;

use anyhow::{Context, bail};
use ballistic_fwd::{ForwardModel, ForwardModelConfig, ThrowConfiguration, read_effects};
use kinematics::{Pose, Urdf};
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
    urdf: PathBuf,
    base: String,
    tip: String,
    tool: Pose,
    bin_height: f64,
    rate: f64,
    effects: Option<PathBuf>,
}

fn parse_args() -> anyhow::Result<Args> {
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR"));
    let mut a = Args {
        config: root.join("robots/throwbot_source.json"),
        json: false,
        out: root.join("target"),
        urdf: root.join("robots/throwbot.urdf"),
        base: "base_link".into(),
        tip: "ball".into(),
        tool: Pose::IDENTITY,
        bin_height: ForwardModelConfig::default().bin_height,
        rate: 100.0,
        effects: None,
    };
    let mut it = std::env::args().skip(1);
    let value = |name: &str, it: &mut dyn Iterator<Item = String>| {
        it.next().with_context(|| format!("{name} needs a value"))
    };
    while let Some(arg) = it.next() {
        match arg.as_str() {
            "--json" => a.json = true,
            "--out" => a.out = value("--out", &mut it)?.into(),
            "--urdf" => a.urdf = value("--urdf", &mut it)?.into(),
            "--base" => a.base = value("--base", &mut it)?,
            "--tip" => a.tip = value("--tip", &mut it)?,
            "--tool" => {
                let v: Vec<f64> = value("--tool", &mut it)?
                    .split(',')
                    .map(str::parse)
                    .collect::<Result<_, _>>()
                    .context("--tool takes X,Y,Z[,ROLL,PITCH,YAW] in m and rad")?;
                let rpy = match v.len() {
                    3 => [0.0; 3],
                    6 => [v[3], v[4], v[5]],
                    n => bail!("--tool takes 3 or 6 numbers, got {n}"),
                };
                a.tool = Pose::from_xyz_rpy([v[0], v[1], v[2]], rpy);
            }
            "--bin-height" => a.bin_height = value("--bin-height", &mut it)?.parse()?,
            "--rate" => a.rate = value("--rate", &mut it)?.parse()?,
            "--effects" => a.effects = Some(value("--effects", &mut it)?.into()),
            "-h" | "--help" => {
                println!(
                    "usage: predict [CONFIG.json] [--json] [--out DIR] [--urdf FILE --base LINK --tip LINK --tool X,Y,Z[,R,P,Y]] [--bin-height M] [--rate HZ] [--effects EFFECTS.json]"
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
    let a = parse_args()?;
    let model = Urdf::from_file(&a.urdf)?
        .chain(&a.base, &a.tip)?
        .with_tool(a.tool)?;
    let effects = match &a.effects {
        Some(path) => read_effects(path)?,
        None => Vec::new(),
    };
    let paper = ForwardModelConfig {
        bin_height: a.bin_height,
        ..Default::default()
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
                time: r.time,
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
        a.base,
        a.tip,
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
        "release at t = {:.4} s: ball at {} m, velocity {} m/s ({:.3} m/s along the aperture axis {})",
        r.time,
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
