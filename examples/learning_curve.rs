//! `learning_curve`: success rate and held-out error against the number of real throws, the
//! paper's method against learning from every throw, on a virtual robot.
//!
//! ```text
//! cargo run --release --example learning_curve -- [--preset NAME] [--seeds 1-10]
//!     [--checkpoints 0,4,8,12,17,25,35,50] [--jobs N] [--json] [--svg FILE]
//! ```
//!
//! The shipped robot (`robots/throwbot.urdf`) is the virtual robot with the hidden truth of the
//! preset (default `paper_like`). For each seed (default 1-5; `--seeds 3`, `1-10` or `1,4,9`)
//! both methods throw at the same random training targets with the same noise
//! (`throw_testbed::learning_curve`): the paper's plans them with its uncorrected model and trains
//! its network on the first N; ours plans each throw to forgive the hand's 14 ms jitter with
//! what the throws before it taught (`sim2real::OnlineLearner`). After each checkpoint's N
//! both are evaluated on the same 5 bins × 10 throws, which teach neither.
//!
//! It prints a table of the mean success rate and miss RMS per checkpoint and when ours first
//! reaches the paper's 0.46 and 0.9, and writes the plot (`--svg`, default
//! `target/learning_curve/learning_curve.svg`). With `--json` it prints one object instead:
//! `{"preset": name, "seeds": [..], "checkpoints": [..], "paper": {"success_rate": [..],
//! "miss_rms": [..]}, "online": {...}, "runs": [throw_testbed::LearningCurve, ..]}` (means over the
//! seeds; SI units) and writes the plot only if `--svg` is given. `--jobs N` runs N seeds at once (default 1).

#[path = "common/pipe.rs"]
mod pipe;

use std::path::PathBuf;
use std::time::Instant;

use anyhow::{Context, bail};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use serde::Serialize;
use throw_testbed::{CurveConfig, LearningCurve, PRESET_NAMES, learning_curve};

#[path = "common/virtual_robot.rs"]
mod virtual_robot;
use virtual_robot::{Shipped, shipped};

struct Args {
    preset: String,
    seeds: Vec<u64>,
    jobs: usize,
    json: bool,
    svg: PathBuf,
    /// `--svg` given: the plot is written with `--json` too.
    svg_given: bool,
    config: CurveConfig,
}

/// `3`, `1-10` or `1,4,9`.
fn parse_seeds(text: &str) -> anyhow::Result<Vec<u64>> {
    let mut out = Vec::new();
    for part in text.split(',') {
        match part.split_once('-') {
            Some((a, b)) => {
                let (a, b): (u64, u64) = (a.trim().parse()?, b.trim().parse()?);
                if a > b {
                    bail!("--seeds: {a}-{b} is empty");
                }
                out.extend(a..=b);
            }
            None => out.push(part.trim().parse()?),
        }
    }
    Ok(out)
}

fn parse_args(root: &std::path::Path) -> anyhow::Result<Args> {
    let mut a = Args {
        preset: "paper_like".into(),
        seeds: (1..=5).collect(),
        jobs: 1,
        json: false,
        svg: root.join("target/learning_curve/learning_curve.svg"),
        svg_given: false,
        config: CurveConfig::default(),
    };
    let mut it = std::env::args().skip(1);
    while let Some(flag) = it.next() {
        let mut value = || it.next().with_context(|| format!("{flag} needs a value"));
        match flag.as_str() {
            "--preset" => a.preset = value()?,
            "--seeds" => {
                a.seeds = parse_seeds(&value()?).context("--seeds: N, A-B or a list A,B,C")?
            }
            "--checkpoints" => {
                a.config.checkpoints = value()?
                    .split(',')
                    .map(|v| v.trim().parse())
                    .collect::<Result<_, _>>()
                    .context("--checkpoints: a list of throw counts, e.g. 0,8,17")?
            }
            "--jobs" => a.jobs = value()?.parse().context("--jobs: not an integer")?,
            "--json" => a.json = true,
            "--svg" => {
                a.svg = value()?.into();
                a.svg_given = true;
            }
            "-h" | "--help" => {
                println!(
                    "usage: learning_curve [--preset NAME] [--seeds 1-10] \
                     [--checkpoints 0,4,8,12,17,25,35,50] [--jobs N] [--json] [--svg FILE]\n\
                     presets: {}",
                    PRESET_NAMES.join(", ")
                );
                std::process::exit(0);
            }
            other => bail!("unknown argument {other:?} (try --help)"),
        }
    }
    if a.seeds.is_empty() || a.jobs == 0 {
        bail!("--seeds and --jobs need at least one");
    }
    Ok(a)
}

/// One method's means over the seeds, per checkpoint.
#[derive(Serialize)]
struct Means {
    success_rate: Vec<f64>,
    miss_rms: Vec<f64>,
}

fn means(runs: &[LearningCurve], online: bool) -> Means {
    let points = |c: &LearningCurve| {
        if online {
            c.online.clone()
        } else {
            c.paper.clone()
        }
    };
    let k = runs.first().map_or(0, |c| points(c).len());
    let mean = |f: &dyn Fn(&throw_testbed::CurvePoint) -> f64| -> Vec<f64> {
        (0..k)
            .map(|i| runs.iter().map(|c| f(&points(c)[i])).sum::<f64>() / runs.len() as f64)
            .collect()
    };
    Means {
        success_rate: mean(&|p| p.success_rate),
        miss_rms: mean(&|p| p.miss_rms),
    }
}

#[derive(Serialize)]
struct JsonOut<'a> {
    preset: &'a str,
    seeds: &'a [u64],
    checkpoints: &'a [usize],
    paper: Means,
    online: Means,
    runs: &'a [LearningCurve],
}

fn main() -> anyhow::Result<()> {
    pipe::exit_quietly_on_broken_pipe();
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
    let args = parse_args(root)?;
    let Shipped {
        preset,
        robot,
        planner,
    } = shipped(root, &args.preset)?;
    let clock = Instant::now();
    let run = |seed: u64| {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        learning_curve(preset.name, &planner, &robot, &args.config, &mut rng)
            .with_context(|| format!("seed {seed}"))
    };
    // Seeds in `jobs` interleaved groups, each on its own thread; results in seed order.
    let mut runs: Vec<Option<LearningCurve>> = vec![None; args.seeds.len()];
    std::thread::scope(|s| -> anyhow::Result<()> {
        let handles: Vec<_> = (0..args.jobs.min(args.seeds.len()))
            .map(|j| {
                let (seeds, run) = (&args.seeds, &run);
                s.spawn(move || {
                    (j..seeds.len())
                        .step_by(args.jobs)
                        .map(|i| run(seeds[i]).map(|c| (i, c)))
                        .collect::<anyhow::Result<Vec<_>>>()
                })
            })
            .collect();
        for h in handles {
            let done = h
                .join()
                .map_err(|_| anyhow::anyhow!("a worker thread panicked"))??;
            for (i, c) in done {
                runs[i] = Some(c);
            }
        }
        Ok(())
    })?;
    let runs: Vec<LearningCurve> = runs.into_iter().flatten().collect();
    let (paper, online) = (means(&runs, false), means(&runs, true));
    let checkpoints = &args.config.checkpoints;
    if args.json {
        let out = JsonOut {
            preset: preset.name,
            seeds: &args.seeds,
            checkpoints,
            paper,
            online,
            runs: &runs,
        };
        println!("{}", serde_json::to_string(&out)?);
        if args.svg_given {
            write_svg(&args.svg, &runs)?;
        }
        return Ok(());
    }
    println!(
        "learning curve on the virtual robot {} ({}), seeds {:?}: {} bins × {} throws at each \
         checkpoint, a hit within {:.4} m of the bin's centre",
        preset.name,
        preset.description,
        args.seeds,
        args.config.targets,
        args.config.throws_per_target,
        args.config.bin_radius - args.config.ball_radius
    );
    println!("| real throws | paper: success / miss RMS | ours (online): success / miss RMS |");
    println!("|---|---|---|");
    for (k, n) in checkpoints.iter().enumerate() {
        println!(
            "| {n} | {:.2} / {:.3} m | {:.2} / {:.3} m |",
            paper.success_rate[k], paper.miss_rms[k], online.success_rate[k], online.miss_rms[k]
        );
    }
    let first = |m: &Means, goal: f64| {
        checkpoints
            .iter()
            .zip(&m.success_rate)
            .find(|(_, r)| **r >= goal)
            .map_or("not within the checkpoints".to_string(), |(n, _)| {
                format!("after {n} throws")
            })
    };
    for goal in [0.46, 0.9] {
        println!(
            "success ≥ {goal}: ours {}, the paper's method {}",
            first(&online, goal),
            first(&paper, goal)
        );
    }
    println!("{:.1} s", clock.elapsed().as_secs_f64());
    write_svg(&args.svg, &runs)?;
    println!("wrote {}", args.svg.display());
    Ok(())
}

fn write_svg(path: &std::path::Path, runs: &[LearningCurve]) -> anyhow::Result<()> {
    if let Some(dir) = path.parent() {
        std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
    }
    std::fs::write(path, throw_testbed::plots::learning_curve_svg(runs)?)
        .with_context(|| format!("writing {}", path.display()))
}
