//! `first_throw`: finds a robot's first throw from its URDF alone — which joints aim and swing,
//! a source throw configuration that lands in the middle of its reach, and the region of the
//! floor it can reach — and writes them for `throw_at`.
//!
//! ```text
//! cargo run --release --example first_throw -- --urdf FILE --base LINK --tip LINK
//!     [--mount X,Y,Z,ROLL,PITCH,YAW] [--ball X,Y,Z] [--aperture X,Y,Z] [--bin-height H]
//!     --out DIR [--json] [--plot FILE.svg] [--seed N] [--velocity-scale S] [--max-evaluations N]
//! ```
//!
//! With `--features rayon` the searches of the region's two sides, and each ray's nearest and
//! farthest throw, run in parallel (same results).
//!
//! `--mount`: the base link's pose in the world (metres, URDF roll-pitch-yaw in radians), e.g.
//! `0,0,0.8,0,0,0` for an arm on a 0.8 m table; the world's z is up and the bin's height is in
//! the world frame. `--ball`: the ball's centre in the tip link's frame (default its origin);
//! `--aperture`: the direction the opening hand lets the ball go, in the tip link's frame
//! (default +z, the ROS `tool0` approach axis). Without `--urdf`: the shipped robot.
//!
//! Writes `DIR/source.json` (a throw configuration, `docs/throw-configuration.md`),
//! `DIR/region.json` (`throw_planner::Region`: `{"version": 1, "polygon": [[x, y], …],
//! "bin_height": h, "origin": [x, y]}`, counter-clockwise, world frame) and
//! `DIR/templates.json` (a template library: the source and each ray's nearest and farthest
//! throw, so that `throw_at --templates` starts every plan from the one nearest its target),
//! and `DIR/cell.json`, all of these with the robot they were found for (`throw_planner::ThrowCell`:
//! the URDF, base, tip, mount, ball and aperture, the bin height, the release bounds and the
//! keep-out), which `throw_at --cell DIR/cell.json` and `diagnose --cell` take alone.
//! `--plot FILE.svg` draws the region seen from above: its polygon, each direction's nearest and
//! farthest landing, the templates' landings, the source's and the robot.
//! With `--json` it prints `{"reachable": true, "best_distance": m, "landing": [x, y],
//! "aiming_joint": name, "active_joints": [...], "region": {"polygon": [[x, y], …]},
//! "templates": n, "evaluations": n, "seconds": s}`.
//! A robot that cannot throw exits with status 2 and says how far it gets (with `--json`:
//! `{"reachable": false, "best_distance": m, "reason": "..."}`).

#[path = "common/pipe.rs"]
mod pipe;

#[path = "common/robot.rs"]
mod robot;

use std::path::PathBuf;
use std::time::Instant;

use anyhow::{Context, bail};
use ballistic_fwd::JointRole;
use serde::Serialize;
use throw_planner::{FirstThrowConfig, PlanError, ThrowCell, first_throw};

#[derive(Serialize)]
struct JsonRegion<'a> {
    polygon: &'a [[f64; 2]],
}

#[derive(Serialize)]
struct JsonOut<'a> {
    reachable: bool,
    best_distance: f64,
    landing: [f64; 2],
    aiming_joint: Option<&'a str>,
    active_joints: Vec<&'a str>,
    region: JsonRegion<'a>,
    templates: usize,
    evaluations: u64,
    seconds: f64,
}

#[derive(Serialize)]
struct JsonFailure {
    reachable: bool,
    best_distance: f64,
    reason: String,
}

fn main() -> anyhow::Result<()> {
    pipe::exit_quietly_on_broken_pipe();
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut robot = robot::RobotArgs::default();
    let (mut out, mut json) = (None::<PathBuf>, false);
    let mut plot = None::<PathBuf>;
    let mut config = FirstThrowConfig::default();
    let mut it = std::env::args().skip(1);
    while let Some(flag) = it.next() {
        let mut value = || it.next().with_context(|| format!("{flag} needs a value"));
        if robot.take(&flag, &mut value)? {
            continue;
        }
        match flag.as_str() {
            "--out" => out = Some(value()?.into()),
            "--json" => json = true,
            "--plot" => plot = Some(value()?.into()),
            "--seed" => config.seed = value()?.parse().context("--seed: not an integer")?,
            "--velocity-scale" => {
                config.velocity_scale = value()?.parse().context("--velocity-scale")?;
            }
            "--max-evaluations" => {
                config.max_evaluations = value()?.parse().context("--max-evaluations")?;
            }
            "-h" | "--help" => {
                println!(
                    "usage: first_throw {} --out DIR [--json] [--plot FILE.svg] [--seed N] \
                     [--velocity-scale S] [--max-evaluations N]",
                    robot::USAGE
                );
                return Ok(());
            }
            other => bail!("unknown argument {other:?} (try --help)"),
        }
    }
    let Some(out) = out else {
        bail!("give the output folder with --out DIR");
    };
    let (model, forward) = robot.build(root)?;
    config.bin_height = robot.bin_height();

    let clock = Instant::now();
    let found = match first_throw(&model, &forward, &config) {
        Ok(f) => f,
        Err(e @ PlanError::CannotThrow { best_distance, .. }) => {
            if json {
                let failure = JsonFailure {
                    reachable: false,
                    best_distance,
                    reason: e.to_string(),
                };
                println!("{}", serde_json::to_string(&failure)?);
            } else {
                eprintln!("{e}");
            }
            std::process::exit(2);
        }
        Err(e) => return Err(e.into()),
    };
    let seconds = clock.elapsed().as_secs_f64();
    std::fs::create_dir_all(&out).with_context(|| format!("creating {}", out.display()))?;
    let source_path = out.join("source.json");
    std::fs::write(&source_path, found.source.to_json()?)
        .with_context(|| format!("writing {}", source_path.display()))?;
    found.region.save(out.join("region.json"))?;
    found.templates.save(out.join("templates.json"))?;
    // The cell: all of it with the robot it was found for (the URDF by its absolute path, so
    // that the cell works from any folder).
    let mut setup = robot.setup(root)?;
    setup.urdf = std::fs::canonicalize(&setup.urdf)
        .with_context(|| format!("resolving {}", setup.urdf.display()))?;
    let cell_path = out.join("cell.json");
    ThrowCell::new(setup, &found, &config).save(&cell_path)?;
    if let Some(p) = &plot {
        std::fs::write(p, sim2real::plots::region_svg(&found)?)
            .with_context(|| format!("writing {}", p.display()))?;
    }

    let active: Vec<&str> = found
        .source
        .joints()
        .iter()
        .filter(|j| matches!(j.role, JointRole::Active(_)))
        .map(|j| j.name.as_str())
        .collect();
    if json {
        let o = JsonOut {
            reachable: true,
            best_distance: found.best_distance,
            landing: found.landing,
            aiming_joint: found.aiming_joint.as_deref(),
            active_joints: active,
            region: JsonRegion {
                polygon: &found.region.polygon,
            },
            templates: found.templates.len(),
            evaluations: found.evaluations,
            seconds,
        };
        println!("{}", serde_json::to_string(&o)?);
        return Ok(());
    }
    println!(
        "robot             {} ({} → {}, {} joints)",
        model.robot_name(),
        model.base(),
        model.tip(),
        model.dof()
    );
    println!(
        "aiming joint      {}",
        found
            .aiming_joint
            .as_deref()
            .unwrap_or("none (no joint turns about the vertical)")
    );
    println!("swinging joints   {}", active.join(", "));
    let mount = model.base_placement().translation;
    println!(
        "keep-out          {}",
        match (config.keep_out.table, config.keep_out.table_height) {
            (true, Some(h)) => format!("above the table at z = {h:.3} m"),
            (true, None) if *model.base_placement() != kinematics::Pose::IDENTITY => format!(
                "above the table the arm is mounted on (z = {:.3} m), every link {:.2} m clear",
                mount.z, config.keep_out.margin
            ),
            _ => "none (give --mount for an arm on a table)".to_string(),
        }
    );
    println!(
        "farthest throw    {:.3} m ahead of ({:.3}, {:.3}) m",
        found.best_distance, found.region.origin[0], found.region.origin[1]
    );
    println!(
        "source throw      lands at ({:.3}, {:.3}) m -> {}",
        found.landing[0],
        found.landing[1],
        source_path.display()
    );
    println!("reach             (azimuth: nearest .. farthest from the origin)");
    for r in &found.reach {
        println!(
            "  {:+6.1}°  {:.3} .. {:.3} m",
            r.azimuth.to_degrees(),
            r.nearest,
            r.farthest
        );
    }
    println!(
        "region            {} vertices, {:.2} m², margin {:.0} % of each ray -> {}",
        found.region.polygon.len(),
        found.region.area(),
        config.margin * 100.0,
        out.join("region.json").display()
    );
    println!(
        "templates         {} throws -> {}",
        found.templates.len(),
        out.join("templates.json").display()
    );
    println!(
        "search            {} evaluations, {:.1} s",
        found.evaluations, seconds
    );
    println!(
        "cell              robot, mount, ball, source, region, templates -> {}",
        cell_path.display()
    );
    println!(
        "next              cargo run --release --example throw_at -- --cell {} --x X --y Y",
        cell_path.display()
    );
    Ok(())
}
