//! `throw_at`: plans a throw of the shipped robot to a target on the floor (§4-6) and writes the
//! joint trajectory at the control rate — the README's main command.
//!
//! ```text
//! cargo run --release --example throw_at -- --x 1.8 --y 0.4
//!     [--json] [--out FILE.csv] [--seed N] [--config PLANNER.json]
//!     [--correction CORRECTION.json] [--templates LIBRARY.json] [--nominal] [--plan-out PLAN.json]
//!     [--urdf FILE --base LINK --tip LINK] [--mount X,Y,Z,ROLL,PITCH,YAW] [--ball X,Y,Z]
//!     [--aperture X,Y,Z] [--bin-height H] [--source SOURCE.json] [--region REGION.json]
//!     [--cell CELL.json] [--accept-within M]
//! ```
//!
//! Plans for `robots/throwbot.urdf` (chain `base_link` → `ball`, the ball in the hand) from
//! the source configuration `robots/throwbot_source.json`, or for any robot with the options of
//! `first_throw` and the `--source` (and `--region`, which becomes the operating range) it
//! wrote — or, in one option, the `--cell` it wrote (robot, mount, ball, source, region,
//! templates, release bounds and keep-out; robot options given with it must agree); prints the plan summary (landing
//! error, release speed and angle, when to send the open command, limit margins, time taken) and
//! writes the trajectory (`time,<joint>.q,<joint>.qd,<joint>.qdd,…,open_hand`) to `FILE.csv`
//! (default `target/throw_at_trajectory.csv`).
//!
//! With `--json` it prints one JSON object instead (and writes no file):
//! `{"target": [x, y], "predicted_landing": [x, y], "corrected_landing": [x, y],
//! "release": {"time": t, "position": [x, y, z], "velocity": [vx, vy, vz]},
//! "evaluations": n, "plan_seconds": s, "min_limit_margin": m, "open_command_time": t}` (SI
//! units; `min_limit_margin` is the smallest margin to a position or velocity limit as a fraction
//! of that limit; `open_command_time` is when to send the hand's open command, the planned
//! release instant minus the planner's `opening_delay`), then `"jitter_spread": m,
//! "hit_probability": p, "clearance": c` (the landing's RMS shift under the hand's opening-time jitter — the
//! planner's `robust.release_jitter`, else the paper's 14 ms — and the probability of a hit in the
//! paper's bin, Ø 28 cm for a tennis ball, under that jitter alone; `clearance` is where the arm
//! comes nearest to its table or another keep-out plane over the trajectory,
//! `{"distance": m, "margin": m, "link": name, "plane": name, "time": s}`, or `null` without
//! one). Plans forgive the jitter by default (`PlannerConfig::robust`, the paper's 14 ms unless
//! the `--config` file sets it); `--nominal` plans the paper's way, the first throw that hits
//! (as `"robust": null` in the `--config` file; `--robust`, the default, is still accepted). `--plan-out PLAN.json` also writes the whole plan (configuration, prediction, margins;
//! `ThrowPlan::save`), which `log_throw` turns into a log record once the landing is measured;
//! `--ros2-out GOAL.json` the trajectory as a ROS 2 `FollowJointTrajectory` goal
//! (docs/trajectory-export.md). `--accept-within M` takes the closest feasible throw when the
//! planner cannot reach the target to its tolerance but that throw lands within `M` m of it
//! (`Planner::plan_within`; the landing error says by how much; default 0: none).
//! This interface is stable: scripts rely on it, and fields are only ever added at the end. A target that cannot be planned for exits
//! non-zero with the error on stderr.

#[path = "common/pipe.rs"]
mod pipe;

use std::path::PathBuf;
use std::time::Instant;

use anyhow::{Context, bail};
use ballistic_fwd::ThrowConfiguration;
use serde::Serialize;
use throw_planner::{
    Clearance, Correction, LimitKind, Planner, PlannerConfig, Region, Start, TemplateLibrary,
    ThrowPlan,
};

#[path = "common/robot.rs"]
mod robot;

/// The `--json` output, fields in the documented order.
#[derive(Serialize)]
struct JsonOut {
    target: [f64; 2],
    predicted_landing: [f64; 2],
    corrected_landing: [f64; 2],
    release: JsonRelease,
    evaluations: u64,
    plan_seconds: f64,
    min_limit_margin: f64,
    open_command_time: f64,
    jitter_spread: f64,
    hit_probability: f64,
    clearance: Option<Clearance>,
}

/// The paper's hand's opening-time jitter \[s\] (§7.1), when the planner states none.
const PAPER_JITTER: f64 = 0.014;
/// The paper's bin (Ø 28 cm) less a tennis ball's radius: the largest miss that is a hit \[m\].
const HIT_RADIUS: f64 = 0.14 - 0.0335;

#[derive(Serialize)]
struct JsonRelease {
    time: f64,
    position: [f64; 3],
    velocity: [f64; 3],
}

struct Args {
    x: Option<f64>,
    y: Option<f64>,
    json: bool,
    out: PathBuf,
    seed: Option<u64>,
    config: Option<PathBuf>,
    correction: Option<PathBuf>,
    templates: Option<PathBuf>,
    nominal: bool,
    plan_out: Option<PathBuf>,
    ros2_out: Option<PathBuf>,
    robot: robot::RobotArgs,
    source: Option<PathBuf>,
    region: Option<PathBuf>,
    cell: Option<PathBuf>,
    accept_within: f64,
}

fn parse_args(root: &std::path::Path) -> anyhow::Result<Args> {
    let mut a = Args {
        x: None,
        y: None,
        json: false,
        out: root.join("target/throw_at_trajectory.csv"),
        seed: None,
        config: None,
        correction: None,
        templates: None,
        nominal: false,
        plan_out: None,
        ros2_out: None,
        robot: robot::RobotArgs::default(),
        source: None,
        region: None,
        cell: None,
        accept_within: 0.0,
    };
    let mut it = std::env::args().skip(1);
    while let Some(flag) = it.next() {
        let mut value = || it.next().with_context(|| format!("{flag} needs a value"));
        if a.robot.take(&flag, &mut value)? {
            continue;
        }
        match flag.as_str() {
            "--source" => a.source = Some(value()?.into()),
            "--region" => a.region = Some(value()?.into()),
            "--cell" => a.cell = Some(value()?.into()),
            "--x" => a.x = Some(value()?.parse().context("--x: not a number")?),
            "--y" => a.y = Some(value()?.parse().context("--y: not a number")?),
            "--json" => a.json = true,
            "--out" => a.out = value()?.into(),
            "--seed" => a.seed = Some(value()?.parse().context("--seed: not an integer")?),
            "--config" => a.config = Some(value()?.into()),
            "--correction" => a.correction = Some(value()?.into()),
            "--templates" => a.templates = Some(value()?.into()),
            // Robust plans are the default; the flag stays for scripts written before.
            "--robust" => a.nominal = false,
            "--nominal" => a.nominal = true,
            "--plan-out" => a.plan_out = Some(value()?.into()),
            "--ros2-out" => a.ros2_out = Some(value()?.into()),
            "--accept-within" => {
                a.accept_within = value()?.parse().context("--accept-within: not a number")?;
            }
            "-h" | "--help" => {
                println!(
                    "usage: throw_at --x M --y M [--json] [--out FILE.csv] [--seed N] \
                     [--config PLANNER.json] [--correction FILE.json] [--templates FILE.json] [--nominal] \
                     [--plan-out PLAN.json] [--ros2-out GOAL.json] {} [--source SOURCE.json] \
                     [--region REGION.json] [--cell CELL.json] [--accept-within M]",
                    robot::USAGE
                );
                std::process::exit(0);
            }
            other => bail!("unknown argument {other:?} (try --help)"),
        }
    }
    Ok(a)
}

fn main() -> anyhow::Result<()> {
    pipe::exit_quietly_on_broken_pipe();
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
    let args = parse_args(root)?;
    let (Some(x), Some(y)) = (args.x, args.y) else {
        bail!("give the target with --x M --y M (e.g. --x 1.8 --y 0.4)");
    };
    let planner = build_planner(&args, root)?;
    let jitter = planner
        .config()
        .robust
        .as_ref()
        .map_or(PAPER_JITTER, |r| r.release_jitter);

    let clock = Instant::now();
    // A near miss within --accept-within (m) is thrown as an operator would: the report's
    // landing error says by how much.
    let plan = planner.plan_within([x, y], args.accept_within)?;
    let seconds = clock.elapsed().as_secs_f64();
    if let Some(p) = &args.plan_out {
        plan.save(p)?;
    }
    if let Some(p) = &args.ros2_out {
        let file = std::fs::File::create(p).with_context(|| format!("creating {}", p.display()))?;
        plan.write_ros2_goal_json(std::io::BufWriter::new(file))?;
    }
    if args.json {
        print_json(&plan, seconds, jitter)?;
        return Ok(());
    }
    print_report(&planner, &plan, seconds, jitter);
    if let Some(dir) = args.out.parent() {
        std::fs::create_dir_all(dir)?;
    }
    plan.write_trajectory_csv(std::io::BufWriter::new(
        std::fs::File::create(&args.out)
            .with_context(|| format!("creating {}", args.out.display()))?,
    ))?;
    println!(
        "trajectory        {} ticks at {} Hz -> {}",
        plan.trajectory.len(),
        plan.trajectory.rate_hz,
        args.out.display()
    );
    Ok(())
}

/// The planner the options describe: robot, source, settings, region, correction, templates.
fn build_planner(args: &Args, root: &std::path::Path) -> anyhow::Result<Planner> {
    let mut config = match &args.config {
        Some(p) => PlannerConfig::from_json(
            &std::fs::read_to_string(p).with_context(|| format!("reading {}", p.display()))?,
        )?,
        None => PlannerConfig::default(),
    };
    if let Some(seed) = args.seed {
        config.seed = seed;
    }
    if args.nominal {
        config.robust = None;
    }
    if let Some(path) = &args.cell {
        if args.source.is_some() || args.region.is_some() {
            bail!("--cell holds the source and the region: give it without --source and --region");
        }
        let cell = args.robot.cell(path)?;
        let mut planner = cell
            .planner(config)
            .with_context(|| format!("the planner of the cell {}", path.display()))?;
        if let Some(p) = &args.correction {
            planner.set_correction(Some(Correction::load(p)?));
        }
        if let Some(p) = &args.templates {
            planner.set_templates(TemplateLibrary::load(p)?)?;
        }
        return Ok(planner);
    }
    let (model, forward) = args.robot.build(root)?;
    let source = match (&args.source, args.robot.urdf.is_some()) {
        (Some(p), _) => ThrowConfiguration::from_file(p)?,
        (None, false) => ThrowConfiguration::from_file(root.join("robots/throwbot_source.json"))?,
        (None, true) => bail!(
            "--urdf needs --source SOURCE.json: a throw configuration for that robot \
             (`first_throw` writes one)"
        ),
    };
    if let Some(h) = args.robot.bin_height {
        config.bin_height = h;
    }
    if let Some(p) = &args.region {
        let region = Region::load(p)?;
        if region.bin_height != config.bin_height {
            bail!(
                "{} is a region at the bin height {} m, but the plan is for {} m (--bin-height)",
                p.display(),
                region.bin_height,
                config.bin_height
            );
        }
        config.region = Some(region);
    }
    let mut planner = Planner::new(model, forward, source, config)?;
    if let Some(p) = &args.correction {
        planner.set_correction(Some(Correction::load(p)?));
    }
    if let Some(p) = &args.templates {
        planner.set_templates(TemplateLibrary::load(p)?)?;
    }
    Ok(planner)
}

/// The `--json` summary.
fn print_json(plan: &ThrowPlan, seconds: f64, jitter: f64) -> anyhow::Result<()> {
    let r = &plan.prediction.release;
    let out = JsonOut {
        target: plan.target,
        predicted_landing: plan.predicted_landing,
        corrected_landing: plan.corrected_landing,
        release: JsonRelease {
            time: r.leave_time,
            position: r.position,
            velocity: r.velocity,
        },
        evaluations: plan.evaluations,
        plan_seconds: seconds,
        min_limit_margin: plan.feasibility.min_relative_margin,
        open_command_time: plan.open_command_time,
        jitter_spread: plan.jitter_spread(jitter),
        hit_probability: plan.hit_probability(HIT_RADIUS, jitter),
        clearance: plan.feasibility.clearance.clone(),
    };
    println!("{}", serde_json::to_string(&out)?);
    Ok(())
}

/// The report for people: where it lands, the release, the jitter, the limit margins.
fn print_report(planner: &Planner, plan: &ThrowPlan, seconds: f64, jitter: f64) {
    let r = &plan.prediction.release;
    let [x, y] = plan.target;
    println!("target            ({x:.3}, {y:.3}) m");
    println!(
        "start             {}",
        match plan.start {
            Start::Source => "source configuration".to_string(),
            Start::Template { index, landing } => format!(
                "template {index} (landed at ({:.3}, {:.3}) m)",
                landing[0], landing[1]
            ),
        }
    );
    println!(
        "predicted landing ({:.4}, {:.4}) m; corrected ({:.4}, {:.4}) m",
        plan.predicted_landing[0],
        plan.predicted_landing[1],
        plan.corrected_landing[0],
        plan.corrected_landing[1]
    );
    println!(
        "landing error     {:.2} mm (tolerance {:.2} mm)",
        plan.landing_error() * 1e3,
        planner.config().tolerance * 1e3
    );
    println!(
        "ball leaves       t = {:.3} s at ({:.3}, {:.3}, {:.3}) m, {:.2} m/s, {:.1}° above horizontal",
        r.leave_time,
        r.position[0],
        r.position[1],
        r.position[2],
        plan.release_speed(),
        plan.release_elevation().to_degrees()
    );
    println!(
        "open command      at t = {:.3} s (opening delay {:.3} s)",
        plan.open_command_time, plan.opening_delay
    );
    println!(
        "flight            {:.3} s, apex {:.3} m",
        plan.prediction.flight.time, plan.prediction.flight.apex[2]
    );
    println!(
        "jitter            ±{:.0} ms opening time moves the landing {:.1} cm RMS; hit probability \
         {:.2} in the paper's bin (Ø 28 cm, tennis ball){}",
        jitter * 1e3,
        plan.jitter_spread(jitter) * 1e2,
        plan.hit_probability(HIT_RADIUS, jitter),
        if planner.config().robust.is_some() {
            " — planned to forgive it"
        } else {
            " (without --nominal the plan forgives it)"
        }
    );
    println!(
        "limit margins     (position: rad to the nearer limit; velocity: rad/s below the limit)"
    );
    for j in &plan.feasibility.joints {
        println!(
            "  {:<17} position {:+.3} .. {:+.3} (margin {:.3}), peak |q'| {:.2} of {:.2} (margin {:.2})",
            j.name,
            j.position_range[0],
            j.position_range[1],
            j.position_margin,
            j.peak_velocity,
            j.velocity_limit,
            j.velocity_margin
        );
    }
    if let Some((j, limit)) = plan.feasibility.tightest() {
        let velocity = limit == LimitKind::Velocity;
        println!(
            "smallest margin   {:.1} % of its limit ({}'s {} limit)",
            plan.feasibility.min_relative_margin * 100.0,
            j.name,
            if velocity { "velocity" } else { "position" }
        );
        if velocity && plan.feasibility.min_relative_margin < 0.01 {
            println!(
                "                  (for a safety margin, set encoding.velocity_scale below 1 \
                 in a --config file)"
            );
        }
    }
    match &plan.feasibility.clearance {
        Some(c) => println!(
            "clearance         {} comes {:.3} m from the {} at t = {:.3} s (keeps {:.3} m)",
            c.link, c.distance, c.plane, c.time, c.margin
        ),
        None => {
            println!("clearance         no keep-out (an arm given --mount keeps above its table)")
        }
    }
    println!(
        "search            {} evaluations, {} generations, {} restarts, {:.1} ms",
        plan.evaluations,
        plan.generations,
        plan.restarts,
        seconds * 1e3
    );
}
