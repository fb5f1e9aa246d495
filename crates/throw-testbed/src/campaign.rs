//! Campaigns: plan and throw a list of targets with the virtual robot, logging every throw as a
//! real run would.

use rand::Rng;
use serde::{Deserialize, Serialize};
use throw_planner::{LogEntry, PlanError, Planner, ThrowLog, ThrowPlan};

use crate::error::Error;
use crate::robot::{Robot, VirtualThrow};
use sim2real::OnlineLearner;
use sim2real::progress::Progress;

/// How a campaign throws.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct CampaignConfig {
    /// Throws of each plan, 1 to [`MAX_COUNT`](crate::MAX_COUNT). Default: 1.
    pub repeats: usize,
    /// When the planner cannot reach a target within its tolerance, throw its closest feasible
    /// plan if that lands within this distance of the target \[m\], as an operator would (a
    /// centimetre is well inside a bin); farther, the campaign fails. Default: 0.02.
    pub accept_within: f64,
    /// Log each throw's release observation (what an instrumented lab records; log version 2).
    /// Default: false.
    pub log_release: bool,
    /// Log each throw's encoder trace, if the robot records one
    /// ([`VirtualRobot::with_encoder_trace`](crate::VirtualRobot::with_encoder_trace)).
    /// Default: false.
    pub log_encoders: bool,
}

impl Default for CampaignConfig {
    fn default() -> Self {
        CampaignConfig {
            repeats: 1,
            accept_within: 0.02,
            log_release: false,
            log_encoders: false,
        }
    }
}

/// One target of a campaign: its plan and every throw of it.
#[derive(Clone, Debug)]
pub struct CampaignTarget {
    /// The target \[m\].
    pub target: [f64; 2],
    /// The plan thrown.
    pub plan: ThrowPlan,
    /// How far the plan's (corrected) landing is from the target \[m\]: within the planner's
    /// tolerance, or up to [`CampaignConfig::accept_within`] for a closest plan.
    pub plan_miss: f64,
    /// The throws, in order.
    pub throws: Vec<VirtualThrow>,
}

/// Plans every target with `planner` and throws each plan `config.repeats` times with `robot`,
/// appending one [`LogEntry`] per throw to `log` (the plan's configuration, its predicted landing
/// — the planner's forward model, as a real run would log it — and the measured landing), as a
/// real run would. The noise is drawn from `rng`.
///
/// With the `progress` feature a progress bar is shown on stderr once the campaign has taken
/// longer than a second (and only on a terminal).
pub fn run_campaign<B: Robot + ?Sized, R: Rng + ?Sized>(
    planner: &Planner,
    robot: &B,
    targets: &[[f64; 2]],
    config: &CampaignConfig,
    log: &mut ThrowLog,
    rng: &mut R,
) -> Result<Vec<CampaignTarget>, Error> {
    campaign(planner, robot, targets, config, log, rng, false)
}

/// [`run_campaign`] for scoring a method: a target its planner cannot reach within
/// `accept_within` is thrown with its closest feasible plan however far that lands (the method's
/// throws at that bin all miss, and count), not an error; a target with no feasible plan at all
/// still is.
pub(crate) fn run_scored_campaign<B: Robot + ?Sized, R: Rng + ?Sized>(
    planner: &Planner,
    robot: &B,
    targets: &[[f64; 2]],
    config: &CampaignConfig,
    log: &mut ThrowLog,
    rng: &mut R,
) -> Result<Vec<CampaignTarget>, Error> {
    campaign(planner, robot, targets, config, log, rng, true)
}

fn campaign<B: Robot + ?Sized, R: Rng + ?Sized>(
    planner: &Planner,
    robot: &B,
    targets: &[[f64; 2]],
    config: &CampaignConfig,
    log: &mut ThrowLog,
    rng: &mut R,
    throw_closest: bool,
) -> Result<Vec<CampaignTarget>, Error> {
    if targets.is_empty() || config.repeats == 0 {
        return Err(Error::NoTargets { what: "campaign" });
    }
    crate::error::check_count("repeats", config.repeats)?;
    crate::error::check_range(
        "accept_within",
        config.accept_within,
        (0.0, 1.0),
        "must be in [0, 1] m",
    )?;
    let mut progress = Progress::new(targets.len(), "targets planned and thrown");
    let mut out = Vec::with_capacity(targets.len());
    for &target in targets {
        let plan = match planner.plan_within(target, config.accept_within) {
            Err(PlanError::Unreachable {
                closest_plan: Some(closest),
                ..
            }) if throw_closest => *closest,
            other => other?,
        };
        let plan_miss = plan.landing_error();
        let mut throws = Vec::with_capacity(config.repeats);
        for _ in 0..config.repeats {
            let t = robot.execute(&plan.configuration, &mut &mut *rng)?;
            log.push(entry(
                target,
                &plan.configuration,
                plan.predicted_landing,
                &t,
                config,
            ))?;
            throws.push(t);
        }
        out.push(CampaignTarget {
            target,
            plan,
            plan_miss,
            throws,
        });
        progress.step();
    }
    progress.finish();
    Ok(out)
}

/// Plans each target with what `learner` has learnt so far, throws it once with `robot`, appends
/// the throw to `log` and has `learner` learn from it ([`OnlineLearner::learn`]), in order: a
/// campaign that learns from every throw. The noise is drawn from `rng`.
pub(crate) fn run_online_campaign<B: Robot + ?Sized, R: Rng + ?Sized>(
    learner: &mut OnlineLearner,
    robot: &B,
    targets: &[[f64; 2]],
    config: &CampaignConfig,
    log: &mut ThrowLog,
    rng: &mut R,
) -> Result<(), Error> {
    let once = CampaignConfig {
        repeats: 1,
        ..*config
    };
    for target in targets {
        let mut one = ThrowLog::new();
        run_campaign(learner.planner(), robot, &[*target], &once, &mut one, rng)?;
        for e in one.entries() {
            log.push(e.clone())?;
            learner.learn(e.clone())?;
        }
    }
    Ok(())
}

/// Throws each configuration once with `robot`, without planning (exploration throws, a test
/// log), appending one [`LogEntry`] per throw to `log`: the planner's predicted landing as the
/// target and the prediction, the measured landing, and the observations `config` asks for
/// (`repeats` and `accept_within` are not used). The noise is drawn from `rng`.
pub fn throw_configurations<B: Robot + ?Sized, R: Rng + ?Sized>(
    planner: &Planner,
    robot: &B,
    configurations: &[ballistic_fwd::ThrowConfiguration],
    config: &CampaignConfig,
    log: &mut ThrowLog,
    rng: &mut R,
) -> Result<Vec<VirtualThrow>, Error> {
    let mut out = Vec::with_capacity(configurations.len());
    for c in configurations {
        let (predicted, _) = planner.predict(c)?;
        let t = robot.execute(c, &mut &mut *rng)?;
        log.push(entry(predicted.landing, c, predicted.landing, &t, config))?;
        out.push(t);
    }
    Ok(out)
}

/// The log entry of a throw, with the observations `config` asks for.
pub(crate) fn entry(
    target: [f64; 2],
    configuration: &ballistic_fwd::ThrowConfiguration,
    predicted: [f64; 2],
    throw: &VirtualThrow,
    config: &CampaignConfig,
) -> LogEntry {
    let mut e = LogEntry::new(
        target,
        configuration.clone(),
        predicted,
        throw.measured_landing,
    );
    if config.log_release {
        e = e.with_release(throw.release);
    }
    if config.log_encoders {
        if let Some(trace) = &throw.encoder_trace {
            e = e.with_encoders(trace.clone());
        }
    }
    e
}
