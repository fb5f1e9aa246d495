//! Stage 1, prepare the log: leave out records identical to an earlier one, thin a long log to
//! the throws the diagnosis fits, check it is a log a diagnosis can use, and re-predict every
//! logged configuration with the user's forward model (the logged `predicted_landing` is not
//! used).

use std::borrow::Cow;
use std::collections::HashMap;
use std::collections::hash_map::Entry;

use ballistic_fwd::{ForwardModel, JointRole};
use throw_planner::{LogEntry, ThrowLog};

use crate::diagnosis::scoring::Throws;
use crate::diagnosis::workspace::Features;
use crate::diagnosis::{DiagnosisConfig, IdenticalRecord, MAX_LANDING, MIN_THROWS, Thinned};
use crate::error::Error;

/// A log with some of its records left out, what was said of them, and the kept records'
/// indices in the log it came from.
pub(super) type Cut<'l, T> = (Cow<'l, ThrowLog>, T, Vec<usize>);

/// A log as the diagnosis fits it: without its identical records, thinned to `max_throws`.
pub(super) struct LogToFit {
    pub(super) log: ThrowLog,
    /// Each record's number (1-based) in the log given.
    pub(super) entries: Vec<usize>,
    pub(super) identical: Vec<IdenticalRecord>,
    pub(super) thinned: Option<Thinned>,
}

/// `log` as the diagnosis fits it. Every record the thinning leaves out is still checked: a
/// broken record is an error wherever it lies.
pub(super) fn reduce(
    log: &ThrowLog,
    which: &'static str,
    model: &ForwardModel,
    config: &DiagnosisConfig,
) -> Result<LogToFit, Error> {
    let (distinct, identical, kept) = distinct(log, which)?;
    let numbers: Vec<usize> = kept.iter().map(|&k| k + 1).collect();
    let (thin, thinned, chosen) = thin(&distinct, config.max_throws, which)?;
    if thinned.is_some() {
        prepare(model, &distinct, which, Some(&numbers))?;
    }
    Ok(LogToFit {
        log: thin.into_owned(),
        entries: chosen.iter().map(|&c| numbers[c]).collect(),
        identical,
        thinned,
    })
}

/// A key equal for two configurations exactly when they are equal to the last bit (JSON writes
/// every `f64` so that it reads back to the same bits): what groups a log's records in linear
/// time.
fn configuration_key(e: &LogEntry) -> String {
    serde_json::to_string(&e.configuration).unwrap_or_default()
}

/// `log` without the records identical to an earlier one (the same configuration and the same
/// landings to the last bit), and which they were.
pub(super) fn distinct<'l>(
    log: &'l ThrowLog,
    which: &str,
) -> Result<Cut<'l, Vec<IdenticalRecord>>, Error> {
    let mut first: HashMap<(String, [u64; 4]), usize> = HashMap::with_capacity(log.len());
    let (mut kept, mut identical) = (Vec::new(), Vec::new());
    for (i, e) in log.entries().iter().enumerate() {
        let [a, b] = e.measured_landing.map(f64::to_bits);
        let [c, d] = e.predicted_landing.map(f64::to_bits);
        match first.entry((configuration_key(e), [a, b, c, d])) {
            Entry::Occupied(j) => identical.push(IdenticalRecord {
                log: which.to_string(),
                entry: i + 1,
                same_as: j.get() + 1,
            }),
            Entry::Vacant(slot) => {
                slot.insert(i);
                kept.push(i);
            }
        }
    }
    if identical.is_empty() {
        return Ok((Cow::Borrowed(log), identical, kept));
    }
    let mut out = ThrowLog::new();
    for &i in &kept {
        out.push(log.entries()[i].clone())?;
    }
    Ok((Cow::Owned(out), identical, kept))
}

/// `log` cut to about `max` throws when it holds more (the diagnosis's cost grows with the
/// throws it fits): records taken evenly over the log, in its order, each repeated
/// configuration's group kept together (at least two of its throws, so that the noise floor
/// still sees it repeated); at most one record more than `max`. `None` when the log is short
/// enough.
pub(super) fn thin<'l>(
    log: &'l ThrowLog,
    max: usize,
    which: &str,
) -> Result<Cut<'l, Option<Thinned>>, Error> {
    let n = log.len();
    if n <= max {
        return Ok((Cow::Borrowed(log), None, (0..n).collect()));
    }
    let mut chosen = Vec::with_capacity(max + 1);
    let mut seen = 0;
    for g in configuration_groups(log) {
        seen += g.len();
        // The records owed to the log up to here, evenly spread.
        let room = (seen * max / n).saturating_sub(chosen.len());
        if room > 0 {
            chosen.extend_from_slice(&g[..room.max(2).min(g.len())]);
        }
    }
    chosen.sort_unstable();
    let mut out = ThrowLog::new();
    for &i in &chosen {
        out.push(log.entries()[i].clone())?;
    }
    let thinned = Thinned {
        log: which.to_string(),
        used: chosen.len(),
        of: n,
    };
    Ok((Cow::Owned(out), Some(thinned), chosen))
}

/// The training log's and the test log's throws, prepared, after checking the logs' sizes.
pub(super) fn prepare_logs(
    (log, entries): (&ThrowLog, &[usize]),
    test: Option<(&ThrowLog, &[usize])>,
    model: &ForwardModel,
) -> Result<(Throws, Option<Throws>), Error> {
    if log.len() < MIN_THROWS {
        return Err(Error::TooFewThrows {
            got: log.len(),
            need: MIN_THROWS,
        });
    }
    if test.is_some_and(|(t, _)| t.is_empty()) {
        return Err(Error::TooFewThrows { got: 0, need: 1 });
    }
    let train = prepare(model, log, "training log", Some(entries))?;
    let test = test
        .map(|(t, e)| prepare(model, t, "test log", Some(e)))
        .transpose()?;
    Ok((train, test))
}

/// `log`'s throws prepared; `entries`: each record's number (1-based) in the log the user gave,
/// for the errors (`None`: their place in `log`).
pub(in crate::diagnosis) fn prepare(
    model: &ForwardModel,
    log: &ThrowLog,
    which: &'static str,
    entries: Option<&[usize]>,
) -> Result<Throws, Error> {
    let mut data = model.make_data();
    let n = log.len();
    let mut t = Throws {
        prepared: Vec::with_capacity(n),
        measured: Vec::with_capacity(n),
        targets: Vec::with_capacity(n),
        predicted: Vec::with_capacity(n),
        features: Vec::with_capacity(n),
        entries: (0..n)
            .map(|i| entries.and_then(|e| e.get(i).copied()).unwrap_or(i + 1))
            .collect(),
    };
    for (i, e) in log.entries().iter().enumerate() {
        let entry = t.entries[i];
        if e.measured_landing.iter().any(|v| v.abs() > MAX_LANDING) {
            return Err(Error::LandingOutOfRange {
                log: which,
                entry,
                landing: e.measured_landing,
            });
        }
        let wrap = |source: ballistic_fwd::Error| Error::LogEntry {
            log: which,
            entry,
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

/// Every configuration's records, by index, in the order of their first record.
fn configuration_groups(log: &ThrowLog) -> Vec<Vec<usize>> {
    let mut index: HashMap<String, usize> = HashMap::new();
    let mut groups: Vec<Vec<usize>> = Vec::new();
    for (i, e) in log.entries().iter().enumerate() {
        match index.entry(configuration_key(e)) {
            Entry::Occupied(g) => groups[*g.get()].push(i),
            Entry::Vacant(slot) => {
                slot.insert(groups.len());
                groups.push(vec![i]);
            }
        }
    }
    groups
}

/// Groups of identical configurations, by index, with two or more throws.
pub(super) fn repeat_groups(log: &ThrowLog) -> Vec<Vec<usize>> {
    let mut groups = configuration_groups(log);
    groups.retain(|g| g.len() > 1);
    groups
}

#[cfg(test)]
mod tests {
    use ballistic_fwd::{ActiveCurve, JointConfig, JointRole, ThrowConfiguration};

    use super::*;

    /// A log of groups of repeats, `sizes[g]` throws of plan `g` each, the groups' throws
    /// interleaved round-robin (a session that comes back to a plan).
    fn grouped(sizes: &[usize]) -> ThrowLog {
        let mut log = ThrowLog::new();
        let most = sizes.iter().copied().max().unwrap_or(0);
        for round in 0..most {
            for (g, &size) in sizes.iter().enumerate() {
                if round < size {
                    let swing = ActiveCurve {
                        start: 0.0,
                        end: 1.5,
                        t1: 0.2,
                        t2: 0.4,
                        p2: 0.3,
                        t3: 0.6,
                        p3: 1.2,
                        t4: 0.8,
                        duration: 0.6,
                    };
                    let yaw = JointConfig {
                        name: "yaw".into(),
                        role: JointRole::Aiming(g as f64 * 1e-3),
                    };
                    let shoulder = JointConfig {
                        name: "shoulder".into(),
                        role: JointRole::Active(swing),
                    };
                    let c = ThrowConfiguration::new(vec![yaw, shoulder]).unwrap();
                    let landing = [g as f64, round as f64];
                    log.push(LogEntry::new(landing, c, landing, landing))
                        .unwrap();
                }
            }
        }
        log
    }

    proptest::proptest! {
        #[test]
        fn a_thinned_log_keeps_about_max_throws_spread_over_it_with_its_repeats(
            sizes in proptest::collection::vec(1usize..6, 1..120),
            max in 8usize..100,
        ) {
            let log = grouped(&sizes);
            let (out, thinned, _) = thin(&log, max, "training log").unwrap();
            let n = log.len();
            if n <= max {
                proptest::prop_assert!(thinned.is_none());
                proptest::prop_assert_eq!(out.len(), n);
                return Ok(());
            }
            let t = thinned.unwrap();
            proptest::prop_assert_eq!((t.used, t.of), (out.len(), n));
            proptest::prop_assert!(out.len() <= max + 1, "{} of {n} for {max}", out.len());
            // In the log's order, a subsequence of it.
            let mut at = 0;
            for e in out.entries() {
                let found = log.entries()[at..].iter().position(|f| f == e);
                proptest::prop_assert!(found.is_some());
                at += found.unwrap_or(0) + 1;
            }
            // Every kept plan keeps at least two of its throws when it has them.
            for g in configuration_groups(&out) {
                let c = &out.entries()[g[0]].configuration;
                let size = log.entries().iter().filter(|e| &e.configuration == c).count();
                proptest::prop_assert!(g.len() >= size.min(2));
            }
            // Spread over the log: no stretch of the plans in order of first throw is left
            // out longer than the kept groups' spacing allows (the last plans are reached).
            let groups = configuration_groups(&log);
            let last = &log.entries()[groups[groups.len() - 1][0]].configuration;
            let kept_last = groups
                .iter()
                .rposition(|g| out.entries().iter().any(|e| e.configuration == log.entries()[g[0]].configuration))
                .unwrap_or(0);
            let step = n.div_ceil(max) * 5 + 1;
            proptest::prop_assert!(groups.len() - 1 - kept_last <= step, "{last:?}");
        }
    }
}
