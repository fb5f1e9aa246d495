//! `diagnose`: what makes a robot miss — the sim-to-real gap of a throw log, where it lies, which
//! effect causes it and how far it shrinks once that effect is added.
//!
//! ```text
//! cargo run --release --example diagnose -- TRAIN.jsonl [--test TEST.jsonl]
//!     [--urdf FILE --base LINK --tip LINK] [--mount X,Y,Z,R,P,Y] [--tool X,Y,Z] [--aperture X,Y,Z]
//!     [--bin-height H] [--model MODEL.json]
//!     [--source CONFIG.json] [--config DIAGNOSIS.json] [--json] [--plots DIR]
//! cargo run --release --example diagnose -- --virtual PRESET [--throws N] [--test-throws N]
//!     [--observe] [--seed N] [--save-logs DIR] [--region REGION.json] [--templates LIBRARY.json]
//!     [--json] [--plots DIR]
//! cargo run --release --example diagnose -- --rules
//! ```
//!
//! Reads a throw log (`docs/throw-log.md`) of the robot — by default the shipped one
//! (`robots/throwbot.urdf`, chain `base_link` → `ball`, the ball's link in the hand); the robot
//! options are those of `first_throw` and `throw_at` (`--tool` is `--ball`: the ball's centre in
//! the tip link's frame) — re-predicts every throw with the paper's model — or with `--model`, a
//! `ballistic_fwd::ForwardModelConfig` (JSON: `gravity`, `bin_height`, `aperture_axis`, `search`,
//! and `effects` you already model, which are then not tried again; not with `--aperture` or
//! `--bin-height`) — and fits every effect of the catalogue to it
//! (`docs/effects.md`); prints the report (`docs/diagnosis.md`). With `--virtual PRESET` it first
//! throws `--throws` (default 40) exploration throws with a virtual robot whose truth is the
//! preset (`throw_testbed::PRESET_NAMES`), and `--test-throws` (default 0) more for a test log, and
//! says at the end what the truth was; with `--observe` its log also holds what an instrumented
//! lab records (encoder traces at 500 Hz, release observations); `--save-logs DIR` writes the
//! logs there (`train.jsonl`, `test.jsonl`), to diagnose again as a file. For another robot,
//! give what `first_throw` wrote for it — its `--cell` alone, or `--source`, `--region` and
//! `--templates` with the robot options — so that
//! the exploration throws land in its reachable region and spread from near to far (without
//! them they land in the default operating range, 1-2.5 m ahead). `--config` reads a
//! `sim2real::DiagnosisConfig` (JSON; e.g. `{"noise": {"release_jitter": 0.005}}` for a hand
//! that opens to within 5 ms).
//!
//! With `--json` it prints the `Diagnosis` as one JSON object instead, whose first fields are
//! `verdict`, `effects` (ranked: each with `name`, `stage`, `parameters`, `interval`, `units`,
//! `held_out_rms`, …), `confounded_with`, `separating_observations`, `noise_floor`,
//! `baseline_held_out_rms`, `with_effect_held_out_rms`, `with_correction_held_out_rms`
//! (SI units; `docs/diagnosis.md`). `--plots DIR` writes `residual_map.svg`, `candidates.svg` and `landings.svg`.
//! `--rules` prints the rules the diagnosis decides by (`sim2real::DECISION_RULES`) as the table
//! of `docs/diagnosis.md`.

#[path = "common/pipe.rs"]
mod pipe;

#[path = "common/robot.rs"]
mod robot;

use std::path::PathBuf;
use std::time::Instant;

use anyhow::{Context, bail};
use ballistic_fwd::{ForwardModel, ForwardModelConfig, ThrowConfiguration};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use sim2real::{DiagnosisConfig, diagnose, report_text};
use throw_planner::{Planner, PlannerConfig, Region, TemplateLibrary, ThrowLog};
use throw_testbed::{CampaignConfig, ExplorationLogs, Preset, VirtualRobot, exploration_logs};

struct Args {
    train: Option<PathBuf>,
    test: Option<PathBuf>,
    robot: robot::RobotArgs,
    model: Option<PathBuf>,
    source: PathBuf,
    source_given: bool,
    config: Option<PathBuf>,
    json: bool,
    plots: Option<PathBuf>,
    virtual_preset: Option<String>,
    throws: usize,
    test_throws: usize,
    observe: bool,
    seed: u64,
    save_logs: Option<PathBuf>,
    region: Option<PathBuf>,
    templates: Option<PathBuf>,
    cell: Option<PathBuf>,
}

fn parse_args(root: &std::path::Path) -> anyhow::Result<Args> {
    let mut a = Args {
        train: None,
        test: None,
        robot: robot::RobotArgs::default(),
        model: None,
        source: root.join("robots/throwbot_source.json"),
        source_given: false,
        config: None,
        json: false,
        plots: None,
        virtual_preset: None,
        throws: 40,
        test_throws: 0,
        observe: false,
        seed: 1,
        save_logs: None,
        region: None,
        templates: None,
        cell: None,
    };
    let mut it = std::env::args().skip(1);
    while let Some(flag) = it.next() {
        let mut value = || it.next().with_context(|| format!("{flag} needs a value"));
        if a.robot.take(&flag, &mut value)? {
            continue;
        }
        match flag.as_str() {
            "--test" => a.test = Some(value()?.into()),
            "--model" => a.model = Some(value()?.into()),
            "--source" => {
                a.source = value()?.into();
                a.source_given = true;
            }
            "--config" => a.config = Some(value()?.into()),
            "--json" => a.json = true,
            "--plots" => a.plots = Some(value()?.into()),
            "--virtual" => a.virtual_preset = Some(value()?),
            "--throws" => a.throws = value()?.parse().context("--throws")?,
            "--test-throws" => a.test_throws = value()?.parse().context("--test-throws")?,
            "--seed" => a.seed = value()?.parse().context("--seed")?,
            "--observe" => a.observe = true,
            "--save-logs" => a.save_logs = Some(value()?.into()),
            "--region" => a.region = Some(value()?.into()),
            "--templates" => a.templates = Some(value()?.into()),
            "--cell" => a.cell = Some(value()?.into()),
            "--rules" => {
                // The rules the diagnosis decides by, as docs/diagnosis.md lists them.
                println!("{}", sim2real::DECISION_RULES_HEADER);
                for r in sim2real::DECISION_RULES {
                    println!("{}", r.markdown_row());
                }
                std::process::exit(0);
            }
            "-h" | "--help" => {
                println!(
                    "usage: diagnose TRAIN.jsonl [--test TEST.jsonl] {} [--model MODEL.json] \
                     [--source CONFIG.json] [--config DIAGNOSIS.json] [--json] [--plots DIR]\n       diagnose --virtual PRESET [--throws N] \
                     [--test-throws N] [--observe] [--seed N] [--save-logs DIR] [--region REGION.json] \
                     [--templates LIBRARY.json] [--cell CELL.json] [--json] [--plots DIR]\n       diagnose --rules",
                    robot::USAGE
                );
                std::process::exit(0);
            }
            other if other.starts_with("--") => bail!("unknown option {other:?} (try --help)"),
            path => a.train = Some(path.into()),
        }
    }
    Ok(a)
}

fn main() -> anyhow::Result<()> {
    pipe::exit_quietly_on_broken_pipe();
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
    let args = parse_args(root)?;
    if args.virtual_preset.is_none() && (args.region.is_some() || args.templates.is_some()) {
        bail!(
            "--region and --templates place the virtual robot's exploration throws: only with --virtual"
        );
    }
    // A cell holds the robot with its source, region and templates.
    let cell = match &args.cell {
        Some(p) => {
            if args.region.is_some() || args.templates.is_some() || args.source_given {
                bail!("--cell holds the source, the region and the templates: give it alone");
            }
            Some(args.robot.cell(p)?)
        }
        None => None,
    };
    let (model, robot_forward) = match &cell {
        Some(c) => c.robot.build(c.bin_height)?,
        None => args.robot.build(root)?,
    };
    let config = match &args.config {
        Some(p) => DiagnosisConfig::from_json(
            &std::fs::read_to_string(p).with_context(|| format!("reading {}", p.display()))?,
        )
        .with_context(|| format!("{}: not a diagnosis configuration", p.display()))?,
        None => DiagnosisConfig::default(),
    };
    let model_config: ForwardModelConfig = match &args.model {
        Some(p) => {
            if args.robot.aperture.is_some() || args.robot.bin_height.is_some() {
                bail!(
                    "--model {} sets the aperture axis and the bin height: not with --aperture \
                     or --bin-height",
                    p.display()
                );
            }
            ForwardModelConfig::from_json(
                &std::fs::read_to_string(p).with_context(|| format!("reading {}", p.display()))?,
            )
            .with_context(|| format!("{}: not a forward model configuration", p.display()))?
        }
        None => robot_forward,
    };
    // The scene without the effects: what a virtual robot and its planner throw in.
    let scene = ForwardModelConfig {
        effects: Vec::new(),
        ..model_config.clone()
    };
    let paper = ForwardModel::new(model.clone(), model_config)?;
    let (train, test, truth) = match (&args.virtual_preset, &args.train) {
        (Some(name), _) => {
            let source = match &cell {
                Some(c) => c.source.clone(),
                None => ThrowConfiguration::from_file(&args.source)?,
            };
            let preset = Preset::named(name, &source)?;
            let mut robot = VirtualRobot::new(model.clone(), scene.clone(), preset.truth.clone())?;
            if args.observe {
                robot = robot.with_encoder_trace(500.0)?;
            }
            let mut planner_config = PlannerConfig::default();
            if let Some(p) = &args.region {
                let region = Region::load(p)?;
                if region.bin_height != scene.bin_height {
                    bail!(
                        "{} is a region at the bin height {} m, but the throws are for {} m \
                         (--bin-height)",
                        p.display(),
                        region.bin_height,
                        scene.bin_height
                    );
                }
                planner_config.region = Some(region);
            }
            if let Some(c) = &cell {
                planner_config = c.planner_config(planner_config);
            }
            let mut planner = Planner::new(model.clone(), scene, source, planner_config)?;
            if let Some(p) = &args.templates {
                planner.set_templates(TemplateLibrary::load(p)?)?;
            }
            if let Some(c) = &cell {
                planner.set_templates(c.templates.clone())?;
            }
            let mut rng = ChaCha8Rng::seed_from_u64(args.seed);
            let campaign = CampaignConfig {
                log_release: args.observe,
                log_encoders: args.observe,
                ..CampaignConfig::default()
            };
            let ExplorationLogs { train, test, .. } = exploration_logs(
                &planner,
                &robot,
                (args.throws, args.test_throws),
                &campaign,
                &mut rng,
            )?;
            if let Some(dir) = &args.save_logs {
                std::fs::create_dir_all(dir)
                    .with_context(|| format!("creating {}", dir.display()))?;
                let logs = [("train.jsonl", Some(&train)), ("test.jsonl", test.as_ref())];
                for (name, log) in logs {
                    if let Some(log) = log {
                        let path = dir.join(name);
                        let file = std::fs::File::create(&path)
                            .with_context(|| format!("creating {}", path.display()))?;
                        log.write_to(std::io::BufWriter::new(file))?;
                    }
                }
            }
            (train, test, Some(preset))
        }
        (None, Some(path)) => {
            let read =
                |p: &PathBuf| ThrowLog::read(p).with_context(|| format!("reading {}", p.display()));
            let train = read(path)?;
            let test = args.test.as_ref().map(read).transpose()?;
            (train, test, None)
        }
        (None, None) => bail!("give a throw log (or --virtual PRESET; try --help)"),
    };
    let clock = Instant::now();
    // An error names a record by its log ("training log", "test log") and number: say which
    // files those are.
    let logs = match (&args.train, &args.test) {
        (Some(t), Some(h)) => format!(" (training log {}, test log {})", t.display(), h.display()),
        (Some(t), None) => format!(" (training log {})", t.display()),
        _ => String::new(),
    };
    let d = diagnose(&train, test.as_ref(), &paper, &config)
        .map_err(|e| anyhow::anyhow!("{e}{logs}"))?;
    let seconds = clock.elapsed().as_secs_f64();
    if args.json {
        println!("{}", serde_json::to_string(&d)?);
    } else {
        print!("{}", report_text(&d));
        println!("\n(diagnosed in {seconds:.2} s)");
        if let Some(p) = &truth {
            println!("the virtual robot's truth: {} — {}", p.name, p.description);
        }
    }
    if let Some(dir) = &args.plots {
        std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
        for (name, svg) in sim2real::plots::diagnosis_svgs(&d)? {
            let path = dir.join(name);
            std::fs::write(&path, svg).with_context(|| format!("writing {}", path.display()))?;
        }
    }
    Ok(())
}
