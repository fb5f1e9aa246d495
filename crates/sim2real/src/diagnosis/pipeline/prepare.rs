//! Stage 1, prepare the log: leave out records identical to an earlier one, check it is a log a
//! diagnosis can use, and re-predict every logged configuration with the user's forward model
//! (the logged `predicted_landing` is not used).

use std::borrow::Cow;

use ballistic_fwd::{ForwardModel, JointRole};
use throw_planner::{LogEntry, ThrowLog};

use crate::diagnosis::scoring::Throws;
use crate::diagnosis::workspace::Features;
use crate::diagnosis::{IdenticalRecord, MAX_LANDING, MIN_THROWS};
use crate::error::Error;

/// `log` without the records identical to an earlier one (the same configuration and the same
/// landings to the last bit), and which they were.
pub(super) fn distinct<'l>(
    log: &'l ThrowLog,
    which: &str,
) -> Result<(Cow<'l, ThrowLog>, Vec<IdenticalRecord>), Error> {
    let (mut kept, mut identical): (Vec<(usize, &LogEntry)>, Vec<IdenticalRecord>) =
        (Vec::new(), Vec::new());
    let same = |a: &LogEntry, b: &LogEntry| {
        let bits = |p: [f64; 2]| p.map(f64::to_bits);
        bits(a.measured_landing) == bits(b.measured_landing)
            && bits(a.predicted_landing) == bits(b.predicted_landing)
            && a.configuration == b.configuration
    };
    for (i, e) in log.entries().iter().enumerate() {
        match kept.iter().find(|(_, k)| same(k, e)) {
            Some(&(j, _)) => identical.push(IdenticalRecord {
                log: which.to_string(),
                entry: i + 1,
                same_as: j + 1,
            }),
            None => kept.push((i, e)),
        }
    }
    if identical.is_empty() {
        return Ok((Cow::Borrowed(log), identical));
    }
    let mut out = ThrowLog::new();
    for (_, e) in kept {
        out.push(e.clone())?;
    }
    Ok((Cow::Owned(out), identical))
}

/// The training log's and the test log's throws, prepared, after checking the logs' sizes.
pub(super) fn prepare_logs(
    log: &ThrowLog,
    test: Option<&ThrowLog>,
    model: &ForwardModel,
) -> Result<(Throws, Option<Throws>), Error> {
    if log.len() < MIN_THROWS {
        return Err(Error::TooFewThrows {
            got: log.len(),
            need: MIN_THROWS,
        });
    }
    if test.is_some_and(ThrowLog::is_empty) {
        return Err(Error::TooFewThrows { got: 0, need: 1 });
    }
    let train = prepare(model, log, "training log")?;
    let test = test.map(|t| prepare(model, t, "test log")).transpose()?;
    Ok((train, test))
}

pub(in crate::diagnosis) fn prepare(
    model: &ForwardModel,
    log: &ThrowLog,
    which: &'static str,
) -> Result<Throws, Error> {
    let mut data = model.make_data();
    let n = log.len();
    let mut t = Throws {
        prepared: Vec::with_capacity(n),
        measured: Vec::with_capacity(n),
        targets: Vec::with_capacity(n),
        predicted: Vec::with_capacity(n),
        features: Vec::with_capacity(n),
    };
    for (i, e) in log.entries().iter().enumerate() {
        if e.measured_landing.iter().any(|v| v.abs() > MAX_LANDING) {
            return Err(Error::LandingOutOfRange {
                log: which,
                entry: i + 1,
                landing: e.measured_landing,
            });
        }
        let wrap = |source: ballistic_fwd::Error| Error::LogEntry {
            log: which,
            entry: i + 1,
            source,
        };
        let p = model.prepare(&mut data, &e.configuration).map_err(wrap)?;
        let pred = model
            .predict_prepared(&mut data, &p, model.effects())
            .map_err(wrap)?;
        t.prepared.push(p);
        t.measured.push(e.measured_landing);
        t.targets.push(e.target);
        t.predicted.push(pred.landing);
        t.features.push(Features::of(&pred));
    }
    Ok(t)
}

/// The joints that move or aim in any logged configuration, in chain order.
pub(in crate::diagnosis) fn moving_joints(model: &ForwardModel, log: &ThrowLog) -> Vec<String> {
    model
        .model()
        .joints()
        .iter()
        .enumerate()
        .filter(|(k, _)| {
            log.entries().iter().any(|e: &LogEntry| {
                !matches!(e.configuration.joints()[*k].role, JointRole::Fixed(_))
            })
        })
        .map(|(_, j)| j.name().to_string())
        .collect()
}

/// Groups of identical configurations, by index, with two or more throws.
pub(super) fn repeat_groups(log: &ThrowLog) -> Vec<Vec<usize>> {
    let mut groups: Vec<Vec<usize>> = Vec::new();
    for (i, e) in log.entries().iter().enumerate() {
        match groups
            .iter_mut()
            .find(|g| log.entries()[g[0]].configuration == e.configuration)
        {
            Some(g) => g.push(i),
            None => groups.push(vec![i]),
        }
    }
    groups.retain(|g| g.len() > 1);
    groups
}
