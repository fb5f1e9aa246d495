//! `fuzz`: a seeded mutation fuzzer over every reader of user files, on the stable toolchain.
//!
//! ```text
//! cargo run --release --example fuzz -- --target T [--iterations N] [--seed S] [--failures DIR]
//! ```
//!
//! `T` is one of `urdf`, `config` (throw configuration JSON), `log` (throw log lines), `correction`
//! (the paper's network), `residual` (the residual correction), `templates` (template library
//! JSON), `planner` (planner configuration JSON), `plan` (a saved plan), `region` (a reachable
//! region) or `diagnose` (a `DiagnosisConfig` line and a throw log, diagnosed: a typed error or
//! finite figures, in at most 10 s). Each input is a
//! seed-corpus file (`testdata/urdf/`, `testdata/fuzz/`, the shipped robots and configurations)
//! changed by one to eight random mutations: bit flips, byte changes, deletions, duplications,
//! splices with another corpus file, truncations, and tokens or numbers chosen to break readers
//! (`1e308`, `NaN`, `-0`, `18446744073709551616`, `${x}`, `<!--`, `]]>`, deep nesting, …).
//!
//! Every input must give a typed error or an `Ok` that holds up: finite numbers, the same value
//! after a write and re-read, and — for a URDF chain, a configuration, a correction — finite
//! results when used. A panic, an `Ok` that does not hold up, or an input taking more than a
//! second is a failure: the input is written to `DIR` (default `target/fuzz-failures`) and the
//! run exits non-zero. An abort (stack overflow, allocation failure) ends the process, which a
//! caller sees as a non-zero exit too. The same seed gives the same inputs.

#[path = "common/pipe.rs"]
mod pipe;

use std::panic::{self, AssertUnwindSafe};
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

use anyhow::{Context, bail};
use ballistic_fwd::{ForwardModel, ForwardModelConfig, ThrowConfiguration};
use kinematics::{Model, Urdf};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use throw_planner::{
    Correction, PlannerConfig, Region, ResidualCorrection, TemplateLibrary, ThrowLog, ThrowPlan,
};

/// Longest time one input may take.
const HANG: Duration = Duration::from_secs(1);

const TARGETS: [&str; 10] = [
    "urdf",
    "config",
    "log",
    "correction",
    "residual",
    "templates",
    "planner",
    "plan",
    "region",
    "diagnose",
];

/// Tokens that break readers: numbers at the edges of f64 and u64, XML and JSON structure.
const TOKENS: &[&str] = &[
    "0",
    "-0",
    "1e308",
    "-1e308",
    "1e309",
    "4.9e-324",
    "NaN",
    "nan",
    "inf",
    "-inf",
    "18446744073709551615",
    "18446744073709551616",
    "-1",
    "4294967296",
    "1e-300",
    "0x10",
    "${x}",
    "$(arg a)",
    "<!--",
    "-->",
    "]]>",
    "<![CDATA[",
    "&amp;",
    "&#0;",
    "<xacro:property name=\"a\" value=\"1\"/>",
    "<joint name=\"j\" type=\"revolute\">",
    "</joint>",
    "<link name=\"l\"/>",
    "<limit lower=\"-1\" upper=\"1\" velocity=\"0\" effort=\"1\"/>",
    "<mimic joint=\"j\"/>",
    "type=\"floating\"",
    "type=\"continuous\"",
    "xyz=\"1e200 1e200 0\"",
    "\"",
    "'",
    "<",
    ">",
    "/>",
    "{",
    "}",
    "[",
    "]",
    ",",
    ":",
    "null",
    "true",
    "[]",
    "{}",
    "\"version\":",
    "\"layers\":[2,0,2]",
    "\u{feff}",
    "\r\n",
    "\n",
    "\u{0}",
    "é",
];

struct Args {
    target: String,
    iterations: u64,
    seed: u64,
    failures: PathBuf,
}

fn parse_args() -> anyhow::Result<Args> {
    let mut a = Args {
        target: String::new(),
        iterations: 10_000,
        seed: 1,
        failures: PathBuf::from("target/fuzz-failures"),
    };
    let mut args = std::env::args().skip(1);
    while let Some(flag) = args.next() {
        let mut value = || args.next().with_context(|| format!("{flag} needs a value"));
        match flag.as_str() {
            "--target" => a.target = value()?,
            "--iterations" => a.iterations = value()?.parse().context("--iterations")?,
            "--seed" => a.seed = value()?.parse().context("--seed")?,
            "--failures" => a.failures = value()?.into(),
            "--help" | "-h" => {
                println!(
                    "usage: fuzz --target {} [--iterations N] [--seed S] [--failures DIR]",
                    TARGETS.join("|")
                );
                std::process::exit(0);
            }
            other => bail!("unknown argument {other:?} (try --help)"),
        }
    }
    if !TARGETS.contains(&a.target.as_str()) {
        bail!("--target must be one of {}", TARGETS.join(", "));
    }
    Ok(a)
}

/// What the shipped robot's readers are checked against.
struct Fixture {
    forward: ForwardModel,
    /// The shipped source throw and the fuzz log's, to apply corrections to.
    throws: Vec<ThrowConfiguration>,
}

impl Fixture {
    fn new(root: &Path) -> anyhow::Result<Fixture> {
        let model =
            Urdf::from_file(root.join("robots/throwbot.urdf"))?.chain("base_link", "ball")?;
        let forward = ForwardModel::new(model, ForwardModelConfig::default())?;
        let mut throws = vec![ThrowConfiguration::from_file(
            root.join("robots/throwbot_source.json"),
        )?];
        let log = ThrowLog::read(root.join("testdata/fuzz/log.jsonl"))?;
        throws.extend(log.entries().iter().map(|e| e.configuration.clone()));
        Ok(Fixture { forward, throws })
    }
}

/// The seed corpus of a target.
fn corpus(root: &Path, target: &str) -> anyhow::Result<Vec<Vec<u8>>> {
    let files: Vec<PathBuf> = match target {
        "urdf" => {
            let mut f: Vec<PathBuf> = std::fs::read_dir(root.join("testdata/urdf"))?
                .filter_map(|e| e.ok().map(|e| e.path()))
                .filter(|p| p.extension().is_some_and(|x| x == "urdf" || x == "xacro"))
                .collect();
            f.push(root.join("robots/throwbot.urdf"));
            f.push(root.join("robots/panda.urdf"));
            f
        }
        "config" => vec![
            root.join("robots/throwbot_source.json"),
            root.join("robots/throwbot_throw.json"),
        ],
        "log" => vec![root.join("testdata/fuzz/log.jsonl")],
        "correction" => vec![root.join("testdata/fuzz/correction.json")],
        "residual" => vec![root.join("testdata/fuzz/residual.json")],
        "templates" => vec![root.join("testdata/fuzz/templates.json")],
        "planner" => vec![root.join("testdata/fuzz/planner.json")],
        "plan" => vec![root.join("testdata/fuzz/plan.json")],
        "region" => vec![root.join("testdata/fuzz/region.json")],
        "diagnose" => vec![root.join("testdata/fuzz/diagnose.jsonl")],
        _ => unreachable!("checked in parse_args"),
    };
    let mut out = Vec::new();
    for f in files {
        out.push(std::fs::read(&f).with_context(|| format!("reading {}", f.display()))?);
    }
    if target == "planner" {
        out.push(serde_json::to_vec_pretty(&PlannerConfig::default())?);
        out.push(b"{}".to_vec());
    }
    // Each log line is an input of its own too.
    if target == "log" {
        let lines: Vec<Vec<u8>> = out[0]
            .split(|&b| b == b'\n')
            .filter(|l| !l.is_empty())
            .map(<[u8]>::to_vec)
            .collect();
        out.extend(lines);
    }
    out.sort();
    Ok(out)
}

/// A random range `[a, b)` of `len` bytes, at most `max` long.
fn range(rng: &mut ChaCha8Rng, len: usize, max: usize) -> (usize, usize) {
    let a = rng.random_range(0..=len);
    let b = (a + rng.random_range(0..=max.min(len - a))).min(len);
    (a, b)
}

/// One to eight random mutations of `input`.
fn mutate(rng: &mut ChaCha8Rng, input: &[u8], corpus: &[Vec<u8>]) -> Vec<u8> {
    let mut v = input.to_vec();
    let cap = 4 * input.len() + 4096;
    // Mostly one or two mutations, so that many inputs still pass the parser.
    let n = 1 + (rng.random::<u32>().trailing_zeros() as usize).min(7);
    for _ in 0..n {
        let len = v.len();
        match rng.random_range(0..12) {
            0 if len > 0 => {
                let i = rng.random_range(0..len);
                v[i] ^= 1 << rng.random_range(0..8);
            }
            1 if len > 0 => {
                let i = rng.random_range(0..len);
                v[i] = rng.random();
            }
            2 => {
                let (a, b) = range(rng, len, 64);
                v.drain(a..b);
            }
            3 if len < cap => {
                let (a, b) = range(rng, len, 256);
                let copy = v[a..b].to_vec();
                let at = rng.random_range(0..=len);
                v.splice(at..at, copy);
            }
            4 | 5 => {
                let token = TOKENS[rng.random_range(0..TOKENS.len())].as_bytes();
                let (a, b) = if rng.random_bool(0.5) {
                    range(rng, len, 8)
                } else {
                    let at = rng.random_range(0..=len);
                    (at, at)
                };
                v.splice(a..b, token.iter().copied());
            }
            6 => replace_number(rng, &mut v, None),
            10 | 11 => {
                // A valid number of any size: structure intact, meaning checked.
                let x: f64 = rng.random_range(-1.0..1.0) * 10f64.powi(rng.random_range(-12..13));
                let text = if rng.random_bool(0.3) {
                    format!("{}", x.round() as i64)
                } else {
                    format!("{x}")
                };
                replace_number(rng, &mut v, Some(text.as_bytes()));
            }
            7 => {
                let other = &corpus[rng.random_range(0..corpus.len())];
                let (a, b) = range(rng, other.len(), 512);
                let (c, d) = range(rng, len, 512);
                v.splice(c..d, other[a..b].iter().copied());
            }
            8 if len > 0 => v.truncate(rng.random_range(0..len)),
            9 if len < cap => {
                // Deep or repeated structure.
                let unit: &[u8] =
                    [&b"<a>"[..], b"[", b"{\"a\":", b"<link name=\"x\"/>"][rng.random_range(0..4)];
                let times = 1 << rng.random_range(0..12);
                let at = rng.random_range(0..=len);
                v.splice(at..at, unit.repeat(times));
            }
            _ => {}
        }
    }
    v
}

/// Replaces one number of the text with `with`, or else with a token that breaks readers.
fn replace_number(rng: &mut ChaCha8Rng, v: &mut Vec<u8>, with: Option<&[u8]>) {
    let starts: Vec<usize> = (0..v.len())
        .filter(|&i| v[i].is_ascii_digit() && (i == 0 || !v[i - 1].is_ascii_digit()))
        .collect();
    if starts.is_empty() {
        return;
    }
    let a = starts[rng.random_range(0..starts.len())];
    let b = a + v[a..]
        .iter()
        .take_while(|c| c.is_ascii_digit() || matches!(c, b'.' | b'e' | b'E' | b'-' | b'+'))
        .count();
    let token = with.unwrap_or_else(|| TOKENS[rng.random_range(0..15)].as_bytes());
    v.splice(a..b, token.iter().copied());
}

fn finite(xs: &[f64]) -> bool {
    xs.iter().all(|x| x.is_finite())
}

fn ensure(ok: bool, what: &str) -> Result<(), String> {
    if ok { Ok(()) } else { Err(what.to_owned()) }
}

/// A hostile diagnosis: the input's first line is a `DiagnosisConfig`, the rest a throw log of
/// the shipped robot. A diagnosis must be a typed error or hold only finite figures (no `null`
/// but the documented absences: `Diagnosis::missing_figures` is empty), with a report that
/// prints none.
fn check_diagnose(input: &[u8], fx: &Fixture) -> Result<bool, String> {
    let cut = input
        .iter()
        .position(|&b| b == b'\n')
        .unwrap_or(input.len());
    let (first, rest) = input.split_at(cut);
    let Ok(config) = serde_json::from_slice::<sim2real::DiagnosisConfig>(first) else {
        return Ok(false);
    };
    let Ok(log) = ThrowLog::from_reader(rest) else {
        return Ok(false);
    };
    let Ok(d) = sim2real::diagnose(&log, None, &fx.forward, &config) else {
        return Ok(false);
    };
    let missing = d.missing_figures();
    ensure(
        missing.is_empty(),
        &format!("diagnose: non-finite {missing:?}"),
    )?;
    let text = sim2real::report_text(&d);
    for bad in ["± inf", " inf ", "NaN"] {
        ensure(!text.contains(bad), &format!("report: {bad:?}"))?;
    }
    Ok(true)
}

/// Runs one input through the target's reader; `Err` describes an `Ok` that does not hold up.
fn check(target: &str, input: &[u8], fx: &Fixture) -> Result<bool, String> {
    let text = String::from_utf8_lossy(input);
    match target {
        "urdf" => check_urdf(&text),
        "config" => {
            let Ok(c) = ThrowConfiguration::from_json(&text) else {
                return Ok(false);
            };
            let again = c.to_json().map_err(|e| format!("to_json: {e}"))?;
            ensure(
                ThrowConfiguration::from_json(&again).ok().as_ref() == Some(&c),
                "re-read differs",
            )?;
            if let Ok(p) = fx.forward.predict(&c) {
                ensure(
                    finite(&p.landing) && finite(&p.release.velocity),
                    "predict: non-finite",
                )?;
            }
            Ok(true)
        }
        "log" => {
            // The reader takes bytes: non-UTF-8 lines are its business.
            let Ok(log) = ThrowLog::from_reader(input) else {
                return Ok(false);
            };
            for e in log.entries() {
                ensure(
                    finite(&e.target)
                        && finite(&e.predicted_landing)
                        && finite(&e.measured_landing),
                    "entry: non-finite",
                )?;
            }
            let mut bytes = Vec::new();
            log.write_to(&mut bytes)
                .map_err(|e| format!("write: {e}"))?;
            ensure(
                ThrowLog::from_reader(bytes.as_slice()).ok().as_ref() == Some(&log),
                "re-read differs",
            )?;
            Ok(true)
        }
        "correction" => {
            let Ok(c) = Correction::from_json(&text) else {
                return Ok(false);
            };
            let again = c.to_json().map_err(|e| format!("to_json: {e}"))?;
            let c2 = Correction::from_json(&again).map_err(|e| format!("re-read: {e}"))?;
            // Applying may fail with a typed error (finite weights can overflow); an `Ok` must
            // be finite, and the re-read correction must do the same.
            for g in [[1.5, 0.2], [0.0, 0.0], [-3.0, 40.0]] {
                let out = c.apply(g).ok();
                ensure(out.is_none_or(|o| finite(&o)), "apply: non-finite")?;
                ensure(c2.apply(g).ok() == out, "re-read applies differently")?;
            }
            Ok(true)
        }
        "residual" => {
            let Ok(r) = ResidualCorrection::from_json(&text) else {
                return Ok(false);
            };
            let again = r.to_json().map_err(|e| format!("to_json: {e}"))?;
            let r2 = ResidualCorrection::from_json(&again).map_err(|e| format!("re-read: {e}"))?;
            ensure(r2 == r, "re-read differs")?;
            // Applied to real throws and to one far outside any range, it is finite.
            for c in &fx.throws {
                let mut p = fx.forward.predict(c).map_err(|e| format!("predict: {e}"))?;
                for _ in 0..2 {
                    let out = r.apply(&p);
                    ensure(finite(&out), "apply: non-finite")?;
                    ensure(r2.apply(&p) == out, "re-read applies differently")?;
                    p.landing = [1e4, -1e4];
                    p.release.velocity = [1e3, -1e3, 1e3];
                }
            }
            Ok(true)
        }
        "templates" => {
            let Ok(t) = TemplateLibrary::from_json(&text) else {
                return Ok(false);
            };
            for tp in t.templates() {
                ensure(finite(&tp.landing), "template landing: non-finite")?;
            }
            let again = t.to_json().map_err(|e| format!("to_json: {e}"))?;
            ensure(
                TemplateLibrary::from_json(&again).ok().as_ref() == Some(&t),
                "re-read differs",
            )?;
            if let Some((_, tp)) = t.nearest([1.5, 0.0]) {
                ensure(finite(&tp.landing), "nearest: non-finite")?;
            }
            Ok(true)
        }
        "planner" => {
            let Ok(c) = PlannerConfig::from_json(&text) else {
                return Ok(false);
            };
            let again = serde_json::to_string(&c).map_err(|e| format!("to_json: {e}"))?;
            ensure(
                PlannerConfig::from_json(&again).ok().as_ref() == Some(&c),
                "re-read differs",
            )?;
            Ok(true)
        }
        "plan" => {
            let Ok(mut p) = ThrowPlan::from_json(&text) else {
                return Ok(false);
            };
            ensure(
                finite(&p.target) && finite(&p.predicted_landing) && finite(&p.corrected_landing),
                "plan: non-finite landing",
            )?;
            let again = p.to_json().map_err(|e| format!("to_json: {e}"))?;
            ensure(
                ThrowPlan::from_json(&again).ok().as_ref() == Some(&p),
                "re-read differs",
            )?;
            // Resampling a stored plan either works with finite samples or is an error (plans of
            // a minute or more are left out: sampling them is bounded, but not within 1 s).
            let short = p
                .configuration
                .trajectory()
                .is_ok_and(|t| t.duration() <= 60.0);
            if short && p.resample(100.0).is_ok() {
                ensure(
                    p.trajectory.positions.iter().all(|v| v.is_finite()),
                    "resample: non-finite samples",
                )?;
            }
            Ok(true)
        }
        "diagnose" => check_diagnose(input, fx),
        "region" => {
            let Ok(r) = Region::from_json(&text) else {
                return Ok(false);
            };
            ensure(r.area() > 0.0, "region: not a positive area")?;
            let again = r.to_json().map_err(|e| format!("to_json: {e}"))?;
            ensure(
                Region::from_json(&again).ok().as_ref() == Some(&r),
                "re-read differs",
            )?;
            // The nearest point of the region to any point is finite and inside it.
            for p in [[0.0, 0.0], [1e6, -1e6], r.polygon[0], [1.5, 0.3]] {
                let n = r.nearest(p);
                ensure(finite(&n), "nearest: non-finite")?;
                ensure(r.contains(n), "nearest: outside the region")?;
            }
            Ok(true)
        }
        _ => unreachable!("checked in parse_args"),
    }
}

/// A URDF that loads must give finite poses and Jacobians on every chain from its root.
fn check_urdf(text: &str) -> Result<bool, String> {
    let Ok(urdf) = Urdf::from_text(text) else {
        return Ok(false);
    };
    let root = urdf.root_link().to_owned();
    let tips: Vec<String> = urdf.link_names().map(str::to_owned).collect();
    for tip in tips.iter().rev().take(16) {
        let Ok(model) = urdf.chain(&root, tip) else {
            continue;
        };
        check_chain(&model)?;
    }
    Ok(true)
}

fn check_chain(model: &Model) -> Result<(), String> {
    let q: Vec<f64> = model
        .joints()
        .iter()
        .map(|j| {
            let l = j.limits();
            if l.lower.is_finite() && l.upper.is_finite() {
                0.5 * l.lower + 0.5 * l.upper
            } else {
                0.3
            }
        })
        .collect();
    let mut data = model.make_data();
    let (pose, jac) = kinematics::forward_with_jacobian(model, &mut data, &q)
        .map_err(|e| format!("forward at mid-range: {e}"))?;
    ensure(
        pose.is_finite() && jac.iter().all(|v| v.is_finite()),
        "forward: non-finite pose or Jacobian",
    )?;
    for j in model.joints() {
        let a = j.axis();
        ensure((a.norm() - 1.0).abs() < 1e-9, "axis not unit")?;
    }
    Ok(())
}

fn main() -> anyhow::Result<()> {
    pipe::exit_quietly_on_broken_pipe();
    let args = parse_args()?;
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR"));
    let fx = Fixture::new(&root)?;
    let corpus = corpus(&root, &args.target)?;
    // Panics are counted, not printed one by one.
    panic::set_hook(Box::new(|_| {}));
    let mut rng = ChaCha8Rng::seed_from_u64(args.seed);
    let (mut accepted, mut refused, mut failures) = (0u64, 0u64, 0u64);
    let mut slowest = Duration::ZERO;
    let started = Instant::now();
    // A diagnosis fits every effect of the catalogue: 10 s an input (issue #34), a reader 1 s.
    let hang = if args.target == "diagnose" {
        Duration::from_secs(10)
    } else {
        HANG
    };
    for i in 0..args.iterations {
        let base = &corpus[rng.random_range(0..corpus.len())];
        // Every 64th input is a corpus file unchanged.
        let input = if i % 64 == 0 {
            base.clone()
        } else {
            mutate(&mut rng, base, &corpus)
        };
        let t0 = Instant::now();
        let outcome = panic::catch_unwind(AssertUnwindSafe(|| check(&args.target, &input, &fx)));
        let took = t0.elapsed();
        slowest = slowest.max(took);
        let failure = match outcome {
            Ok(Ok(_)) if took > hang => Some(format!("took {took:?}")),
            Ok(Ok(true)) => {
                accepted += 1;
                None
            }
            Ok(Ok(false)) => {
                refused += 1;
                None
            }
            Ok(Err(why)) => Some(format!("Ok that does not hold up: {why}")),
            Err(payload) => Some(format!(
                "panic: {}",
                payload
                    .downcast_ref::<&str>()
                    .map(|s| (*s).to_owned())
                    .or_else(|| payload.downcast_ref::<String>().cloned())
                    .unwrap_or_default()
            )),
        };
        match failure {
            None => {}
            Some(why) => {
                failures += 1;
                std::fs::create_dir_all(&args.failures)?;
                let file = args
                    .failures
                    .join(format!("{}-{}-{i}", args.target, args.seed));
                std::fs::write(&file, &input)?;
                eprintln!("input {i}: {why} (saved to {})", file.display());
            }
        }
    }
    println!(
        "fuzz {}: {} inputs (seed {}) in {:.1} s, slowest {:.1} ms: {accepted} accepted, \
         {refused} refused with a typed error, {failures} failures",
        args.target,
        args.iterations,
        args.seed,
        started.elapsed().as_secs_f64(),
        slowest.as_secs_f64() * 1e3
    );
    if failures > 0 {
        bail!("{failures} failures");
    }
    Ok(())
}
