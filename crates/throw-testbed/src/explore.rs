//! Exploration throws: configurations spread over the operating range around a planner's source
//! configuration, without planning — the quick way to a training or test log.

use ballistic_fwd::{ParameterKind, ThrowConfiguration};
use rand::Rng;
use throw_planner::{Planner, ThrowLog};

use crate::campaign::{CampaignConfig, throw_configurations};
use crate::error::Error;
use crate::experiment::in_operating_area;
use crate::robot::Robot;

/// How far exploration moves each kind of parameter from the source: aiming angles by up to
/// ±0.6 rad, active joints' end positions by ±0.35 rad (at most half the joint's sweep) and
/// durations by ±25 %.
const AIM: f64 = 0.6;
const END: f64 = 0.35;
const DURATION: f64 = 0.25;

/// The flat indices of one active joint's start, end and inner control points.
struct Sweep {
    start: usize,
    end: usize,
    inner: [usize; 2],
}

/// Every active joint's [`Sweep`], from the encoding's parameter names (`joint.start`, …).
fn sweeps(names: &[&str]) -> Vec<Sweep> {
    let find = |name: String| names.iter().position(|n| **n == name);
    names
        .iter()
        .filter_map(|n| n.strip_suffix(".end"))
        .filter_map(|joint| {
            Some(Sweep {
                start: find(format!("{joint}.start"))?,
                end: find(format!("{joint}.end"))?,
                inner: [find(format!("{joint}.p2"))?, find(format!("{joint}.p3"))?],
            })
        })
        .collect()
}

/// `n` throw configurations of the planner's family, each drawn around its source — or around
/// one of its templates, picked at random, when it has any (`first_throw`'s reach across the
/// region: near and far throws, so that the log's flights differ) — and kept when it is feasible
/// (zero Eq. 10 penalty) and the planner's model predicts a landing where the planner takes
/// targets (its reachable region when set, else its operating range): a spread of throws like
/// the paper's training throws (§7.3), with no CMA-ES. Each draw moves the aiming angles, the
/// active joints' end positions and the durations uniformly within fixed spans (an end by at
/// most half its joint's sweep, so that no joint turns back) and keeps the shape of each
/// joint's motion: its inner control points follow its end, scaled about its start, so a
/// monotonic sweep stays monotonic. Fails when fewer than `n` are found in `1000 n` draws.
pub fn explore<R: Rng + ?Sized>(
    planner: &Planner,
    n: usize,
    rng: &mut R,
) -> Result<Vec<ThrowConfiguration>, Error> {
    let enc = planner.encoding();
    let mut bases = vec![enc.encode(planner.source())?];
    for t in planner.templates().templates() {
        bases.push(enc.encode(&t.configuration)?);
    }
    let params = enc.parameters();
    let names: Vec<&str> = params.iter().map(|p| p.name.as_str()).collect();
    let joints = sweeps(&names);
    let mut scratch = planner.make_data();
    let mut out = Vec::with_capacity(n);
    let mut x = bases[0].clone();
    let draws = 1000 * n.max(1);
    for _ in 0..draws {
        if out.len() == n {
            break;
        }
        let source = match bases.len() {
            1 => &bases[0],
            k => &bases[rng.random_range(0..k)],
        };
        for (k, p) in params.iter().enumerate() {
            let u: f64 = 2.0 * rng.random::<f64>() - 1.0;
            let v = source[k];
            x[k] = match p.kind {
                ParameterKind::AimAngle => v + AIM * u,
                ParameterKind::Duration => v * (1.0 + DURATION * u),
                ParameterKind::Position if p.name.ends_with(".end") => u,
                _ => v,
            };
        }
        for j in &joints {
            let (start, end) = (source[j.start], source[j.end]);
            let sweep = end - start;
            let moved = end + x[j.end] * END.min(0.5 * sweep.abs());
            x[j.end] = moved;
            if sweep != 0.0 {
                let scale = (moved - start) / sweep;
                for &i in &j.inner {
                    x[i] = start + (source[i] - start) * scale;
                }
            }
        }
        let score = planner.objective(&mut scratch, [0.0, 0.0], &x)?;
        let l = score.landing;
        if score.penalty == 0.0 && l[0].is_finite() && in_operating_area(planner, l) {
            out.push(enc.decode(&x)?);
        }
    }
    if out.len() < n {
        let templates = bases.len() - 1;
        return Err(Error::TooFewExplorationThrows {
            found: out.len(),
            wanted: n,
            draws,
            around: match templates {
                0 => "the source".to_string(),
                k => format!("the source and its {k} templates"),
            },
            area: match planner.config().region {
                Some(_) => "reachable region",
                None => "operating range",
            },
            hint: match templates {
                0 => ", or give the planner templates that land across it (first_throw's)",
                _ => ", or draw around the source alone (without the templates)",
            },
        });
    }
    Ok(out)
}

/// A training log of exploration throws of a virtual robot, and optionally a test log of more.
#[derive(Clone, Debug)]
pub struct ExplorationLogs {
    /// The training throws' configurations, in the log's order.
    pub configurations: Vec<ThrowConfiguration>,
    /// The training log.
    pub train: ThrowLog,
    /// The test log (`None` without test throws).
    pub test: Option<ThrowLog>,
}

/// [`explore`]s `throws + test_throws` configurations and throws them with `robot` into a
/// training log of the first `throws` and a test log of the rest, each entry with what
/// `campaign` says to log (observations); every draw from `rng`, in that order.
pub fn exploration_logs<B: Robot + ?Sized, R: Rng + ?Sized>(
    planner: &Planner,
    robot: &B,
    (throws, test_throws): (usize, usize),
    campaign: &CampaignConfig,
    rng: &mut R,
) -> Result<ExplorationLogs, Error> {
    let mut configurations = explore(planner, throws + test_throws, rng)?;
    let tests = configurations.split_off(throws);
    let mut train = ThrowLog::new();
    throw_configurations(planner, robot, &configurations, campaign, &mut train, rng)?;
    let test = if tests.is_empty() {
        None
    } else {
        let mut test = ThrowLog::new();
        throw_configurations(planner, robot, &tests, campaign, &mut test, rng)?;
        Some(test)
    };
    Ok(ExplorationLogs {
        configurations,
        train,
        test,
    })
}
