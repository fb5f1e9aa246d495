//! The diagnosis as a pipeline of named stages, each in its own module:
//!
//! 1. [`prepare`] the log: leave out identical records, thin a long log to
//!    [`DiagnosisConfig::max_throws`], check it, re-predict every throw with the user's model;
//! 2. estimate the [`noise`]: the floor from repeats or the configuration;
//! 3. [`fit`] the candidates: every effect in each form (two passes, the second under the noise
//!    the best leaves), one joint's own lag when a servo stands in for it, the pairs of the best;
//! 4. what the [`observed`] releases and encoder traces rule out and measure, then [`rank`], and
//!    the [`share`] of the held-out gap above the noise each candidate explains;
//! 5. [`decide`]: the verdict, by the rules of [`decide::VERDICT_RULES`];
//! 6. measure how far the gap [`shrink`]s, with the effect and with a [`correction`] on top;
//! 7. the report's [`figures`] and the advice (`report::advice`).
//!
//! The rules these stages decide by are listed, with why and what measured them, in
//! [`crate::DECISION_RULES`].

mod correction;
mod decide;
mod figures;
mod fit;
mod noise;
mod observed;
mod prepare;
mod rank;
mod share;
mod shrink;

use std::sync::Mutex;

use ballistic_fwd::ForwardModel;
use throw_planner::ThrowLog;

#[cfg(test)]
pub(super) use decide::VERDICT_RULES;
pub(super) use prepare::{moving_joints, prepare};

use super::scoring::Context;
use super::{CONFIGURED_JITTER, Diagnosis, DiagnosisConfig, JitterCheck, report};
use crate::error::Error;
use crate::progress::Progress;

/// Diagnoses the gap between `model` (the user's forward model; its own effects are kept) and
/// the robot that produced `log`. With `test`, the held-out figures are measured on it (the
/// candidates are fitted on `log` only).
pub fn diagnose(
    log: &ThrowLog,
    test: Option<&ThrowLog>,
    model: &ForwardModel,
    config: &DiagnosisConfig,
) -> Result<Diagnosis, Error> {
    config.validate()?;
    let d = diagnose_under(log, test, model, config, None)?;
    // Decide under the noise the log supports: a configured jitter the log contradicts is
    // replaced by the one it fits, and the diagnosis run again under it (once).
    let contradicted = d
        .gap
        .noise_floor
        .jitter_check
        .filter(|c| config.noise.follow_the_log && c.rejects_configured());
    let Some(check) = contradicted else {
        return Ok(d);
    };
    let mut under = config.clone();
    let (lo, hi) = CONFIGURED_JITTER;
    under.noise.release_jitter = Some(check.release_jitter.clamp(lo, hi));
    diagnose_under(log, test, model, &under, Some(check))
}

/// [`diagnose`] under `config` as given (no second run); `overridden`: the check of the
/// configured jitter that `config`'s replaced.
fn diagnose_under(
    log: &ThrowLog,
    test: Option<&ThrowLog>,
    model: &ForwardModel,
    config: &DiagnosisConfig,
    overridden: Option<JitterCheck>,
) -> Result<Diagnosis, Error> {
    let records = log.len();
    // Identical records are one throw logged twice, not a repeat: left out, and said. A long
    // log is diagnosed on `max_throws` of its throws: the cost stays bounded.
    let fitted = prepare::reduce(log, "training log", model, config)?;
    let held_out = test
        .map(|t| prepare::reduce(t, "test log", model, config))
        .transpose()?;
    let mut identical = fitted.identical.clone();
    let mut thinned: Vec<_> = fitted.thinned.iter().cloned().collect();
    if let Some(t) = &held_out {
        identical.extend(t.identical.iter().cloned());
        thinned.extend(t.thinned.iter().cloned());
    }
    let log = &fitted.log;
    let test_log = held_out.as_ref().map(|t| (&t.log, &t.entries[..]));
    let (train, test_throws) = prepare::prepare_logs((log, &fitted.entries), test_log, model)?;
    let progress = Mutex::new(Progress::new(0, "diagnosis: candidate fits"));
    let ctx = Context {
        model,
        train: &train,
        test: test_throws.as_ref(),
        config,
        progress: &progress,
    };
    let groups = prepare::repeat_groups(log);
    let mut noise = noise::noise_floor(&ctx, &groups);
    let fit::Fitted {
        baseline,
        mut scored,
    } = fit::fit_candidates(&ctx, log, &mut noise)?;
    let chain = observed::observe(&ctx, log, &mut scored, &noise.fitted)?;
    rank::rank(&mut scored, config);
    let energies = share::energies(&ctx, &baseline, &scored, &noise)?;
    let mut decision = decide::decide(&ctx, &baseline, &scored, &noise, &energies)?;
    let chosen = shrink::chosen(decision.verdict, &scored);
    let shrink = shrink::shrink(&ctx, log, &baseline, chosen, &noise)?;
    let gap = figures::the_gap(&train, chosen, &noise, &mut decision, &shrink);
    let mut d = Diagnosis {
        verdict: decision.verdict,
        verdict_rule: decision.rule.to_string(),
        effects: figures::results(model, &train, &scored, &energies)?,
        structure: figures::structure(&decision),
        confounded_with: decision.confounded_with,
        separating_observations: decision.separating_observations,
        noise_floor: shrink.held_out_floor,
        baseline_held_out_rms: shrink.baseline_held_out_rms,
        with_effect_held_out_rms: shrink.with_effect_held_out_rms,
        with_correction_held_out_rms: shrink.with_correction_held_out_rms,
        correction_form: shrink.correction_form,
        tested_on_separate_log: held_out.is_some(),
        gap,
        chain,
        advice: Vec::new(),
        identical_records: identical,
        thinned,
        records,
        held_back: decision.held_back.take(),
        explained: Some(decision.explained.clone()),
        jitter_overridden: overridden,
    };
    d.advice = report::advice(&d, groups.len());
    Ok(d)
}
