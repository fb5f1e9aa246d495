//! Stage 3, fit the candidates: every catalogue effect in each of its forms, fitted on the log
//! with each throw's opening error profiled (pass 1 under the floor's noise, pass 2 under the
//! noise the best leaves); one joint's own lag when a servo at its highest damping stands in for
//! it; then the pairs of the best four.

use ballistic_fwd::Stage;
use throw_planner::ThrowLog;

use super::noise::{Noise, after_best};
use super::prepare::moving_joints;
use crate::diagnosis::candidates::{
    Candidate, ball_drag, candidate, single_joint_lags, single_joint_offsets, speed_only_slip,
};
use crate::diagnosis::scoring::{Context, Model, Scored};
use crate::error::Error;

/// The user's model refitted under the final noise (`baseline`, the "no effect" candidate) and
/// every candidate, best score first.
pub(super) struct Fitted {
    pub(super) baseline: Scored,
    pub(super) scored: Vec<Scored>,
}

/// Fits every candidate of `log`; updates `noise` with what the best single leaves.
pub(super) fn fit_candidates(
    ctx: &Context<'_>,
    log: &ThrowLog,
    noise: &mut Noise,
) -> Result<Fitted, Error> {
    let moving = moving_joints(ctx.model, log);
    let singles = singles(ctx, &moving);
    let pass1 = pass_one(ctx, &singles, noise)?;
    let mut scored = pass_two(ctx, &singles, pass1, noise)?;
    let baseline = scored.remove(0);
    scored.sort_by(|a, b| a.score.total_cmp(&b.score));
    if stands_in(&scored, ctx)? && singles.iter().any(|c| c.name == "tracking_lag") {
        scored.extend(one_joint_lags(ctx, &scored, &moving, noise)?);
        scored.sort_by(|a, b| a.score.total_cmp(&b.score));
    }
    let pairs = pairs(ctx, &scored)?;
    scored.extend(ctx.score_all(pairs, &noise.fitted)?);
    Ok(Fitted { baseline, scored })
}

/// The single candidates: the configured catalogue effects the user's model does not have
/// already (and no second tracking model beside the user's: rule `one_response_per_joint`),
/// with the joints' offsets also one joint at a time, the slip's speed alone and the ball's
/// drag at its coefficient.
fn singles(ctx: &Context<'_>, moving: &[String]) -> Vec<Candidate> {
    let (model, config) = (ctx.model, ctx.config);
    let present: Vec<&str> = model.effects().effects().iter().map(|e| e.name()).collect();
    let tracked = model
        .effects()
        .effects()
        .iter()
        .any(|e| e.stage() == Stage::Tracking);
    let mut singles: Vec<Candidate> = config
        .candidates
        .iter()
        .filter(|c| !present.contains(&c.as_str()))
        .filter_map(|c| candidate(c, moving, &config.ball))
        .filter(|c| !(tracked && c.stage == Stage::Tracking))
        .collect();
    if singles.iter().any(|c| c.name == "joint_offset") {
        singles.extend(single_joint_offsets(moving));
    }
    if singles.iter().any(|c| c.name == "finger_slip") {
        singles.push(speed_only_slip());
    }
    if singles.iter().any(|c| c.name == "drag") {
        singles.push(ball_drag(&config.ball));
    }
    singles
}

/// Pass 1 under the floor's noise: which effect fits best? Not the servo: its response costs
/// ten times a lag's, and the lag stands in for it here. The user's model first. Then the noise
/// the best leaves (stage 2 again).
fn pass_one(
    ctx: &Context<'_>,
    singles: &[Candidate],
    noise: &mut Noise,
) -> Result<Vec<Scored>, Error> {
    let mut models = vec![Model::new(ctx.model, Vec::new())?];
    for c in singles.iter().filter(|c| c.name != "servo") {
        models.push(Model::new(ctx.model, vec![c.clone()])?);
    }
    let pass1 = ctx.score_all(models, &noise.fitted)?;
    let best1 = pass1
        .iter()
        .min_by(|a, b| a.score.total_cmp(&b.score))
        .ok_or(Error::Empty { what: "candidates" })?;
    after_best(ctx, noise, &best1.fitted_effects()?, best1.fit.free.len());
    Ok(pass1)
}

/// Pass 2 under the noise the best leaves: every single again from its pass-1 optimum, and the
/// servo; the user's model first.
fn pass_two(
    ctx: &Context<'_>,
    singles: &[Candidate],
    pass1: Vec<Scored>,
    noise: &Noise,
) -> Result<Vec<Scored>, Error> {
    let mut models = Vec::with_capacity(pass1.len() + 1);
    for s in &pass1 {
        let mut parts = s.model.parts.clone();
        if let Some(c) = parts.first_mut() {
            c.starts = vec![s.free_values()];
        }
        models.push(Model::new(ctx.model, parts)?);
    }
    for c in singles.iter().filter(|c| c.name == "servo") {
        models.push(Model::new(ctx.model, vec![c.clone()])?);
    }
    ctx.score_all(models, &noise.fitted)
}

/// Rule `servo_stands_in_for_a_lag`: a servo at its highest damping, nearly a first-order lag, fits within
/// `confounded_margin` of the best single (`scored`, best first).
fn stands_in(scored: &[Scored], ctx: &Context<'_>) -> Result<bool, Error> {
    let mut damped = false;
    for s in scored {
        if s.score > scored[0].score + ctx.config.confounded_margin {
            break;
        }
        damped = damped || s.servo_damped()?;
    }
    Ok(damped)
}

/// One joint lagging otherwise than the others, each joint in turn, from the common lag's
/// optimum.
fn one_joint_lags(
    ctx: &Context<'_>,
    scored: &[Scored],
    moving: &[String],
    noise: &Noise,
) -> Result<Vec<Scored>, Error> {
    let common = scored
        .iter()
        .find(|s| s.model.parts[0].name == "tracking_lag")
        .map(Scored::free_values);
    let lags = single_joint_lags(moving);
    let mut models = Vec::with_capacity(lags.len());
    for mut c in lags {
        if let Some(&tau) = common.as_ref().and_then(|v| v.first()) {
            c.starts = vec![vec![tau, tau]];
        }
        models.push(Model::new(ctx.model, vec![c])?);
    }
    ctx.score_all(models, &noise.fitted)
}

/// The pairs of the `pairs_of_best` best effects (one form of each: the best-scoring), from
/// their parts' optima (rule `pairs_of_the_best`): never the servo, never two tracking models,
/// never more parameters than a quarter of the log's coordinates.
fn pairs(ctx: &Context<'_>, scored: &[Scored]) -> Result<Vec<Model>, Error> {
    let n = ctx.train.prepared.len();
    let mut top: Vec<usize> = Vec::new();
    for (k, s) in scored.iter().enumerate() {
        if top.len() == ctx.config.pairs_of_best {
            break;
        }
        let name = s.model.parts[0].name;
        if name != "servo" && !top.iter().any(|&t| scored[t].model.parts[0].name == name) {
            top.push(k);
        }
    }
    let mut pairs = Vec::new();
    for (i, &a) in top.iter().enumerate() {
        for &b in &top[i + 1..] {
            let (sa, sb) = (&scored[a], &scored[b]);
            let (ca, cb) = (&sa.model.parts[0], &sb.model.parts[0]);
            let both_tracking = ca.stage == Stage::Tracking && cb.stage == Stage::Tracking;
            if both_tracking || 2 * (sa.fit.free.len() + sb.fit.free.len()) >= n {
                continue;
            }
            let (mut pa, mut pb) = (ca.clone(), cb.clone());
            pa.starts = vec![sa.free_values()];
            pb.starts = vec![sb.free_values()];
            pairs.push(Model::new(ctx.model, vec![pa, pb])?);
        }
    }
    Ok(pairs)
}
