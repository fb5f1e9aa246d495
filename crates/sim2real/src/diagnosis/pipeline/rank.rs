//! Stage 4b, rank: by score (held-out `−2 log L` plus a penalty per parameter and the forms'
//! selection terms), a pair with Occam's `pair_margin` on top (rule `pair_margin`); and which
//! candidates are rivals of the best (rules `one_explanation`, `lag_or_servo`).

use ballistic_fwd::Stage;

use crate::diagnosis::DiagnosisConfig;
use crate::diagnosis::scoring::{Model, Scored};

/// Sorts `scored` best first as the candidates rank: by score, then by the ranked score (a pair
/// ranks above its better part only if it beats it by `pair_margin`).
pub(super) fn rank(scored: &mut [Scored], config: &DiagnosisConfig) {
    scored.sort_by(|a, b| a.score.total_cmp(&b.score));
    scored.sort_by(|a, b| a.ranked(config).total_cmp(&b.ranked(config)));
}

/// True when `b` is only a part or an extension of `a` (the same explanation, not a rival; the
/// two tracking models count as one, [`Model::covers`]).
fn nested(a: &Model, b: &Model) -> bool {
    a.parts.iter().all(|c| b.covers(c)) || b.parts.iter().all(|c| a.covers(c))
}

/// The candidates that explain the log as well as the best (within `confounded_margin`, each
/// scored as ranked: a pair with `pair_margin` more) and are
/// other explanations: not the best's parts or extensions, not a single that a better rival
/// already gives (the servo after the lag, or the lag after the servo), and not pairs whose
/// parts are already rivals (a pair of two equal explanations adds none). When the best is a
/// tracking model and nothing else is close, the other tracking model within the margin is the
/// rival: the log cannot tell a lag from a servo then, and encoder traces can.
pub(super) fn rivals<'s>(scored: &'s [Scored], config: &DiagnosisConfig) -> Vec<&'s Scored> {
    let Some(best) = scored.first() else {
        return Vec::new();
    };
    let within = |s: &&Scored| s.ranked(config) <= best.ranked(config) + config.confounded_margin;
    let others = distinct_rivals(best, scored.iter().skip(1).filter(within));
    if !others.is_empty() || best.model.parts.len() != 1 {
        return others;
    }
    let tracking = |s: &&Scored| {
        s.model.parts.len() == 1
            && s.model.parts[0].stage == Stage::Tracking
            && best.model.parts[0].stage == Stage::Tracking
            && s.model.parts[0].name != best.model.parts[0].name
    };
    scored
        .iter()
        .skip(1)
        .filter(within)
        .find(tracking)
        .into_iter()
        .collect()
}

/// [`rivals`] among `close`, the candidates within the margin of `best` (best first).
fn distinct_rivals<'s>(
    best: &'s Scored,
    close: impl Iterator<Item = &'s Scored>,
) -> Vec<&'s Scored> {
    let mut out: Vec<&Scored> = Vec::new();
    let close = close.filter(|s| !nested(&best.model, &s.model));
    // Singles first, so that a pair of rivals is recognised.
    let (singles, pairs): (Vec<&Scored>, Vec<&Scored>) =
        close.partition(|s| s.model.parts.len() == 1);
    for s in singles {
        if !out.iter().any(|o| nested(&o.model, &s.model)) {
            out.push(s);
        }
    }
    for p in pairs {
        let covered = p
            .model
            .parts
            .iter()
            .any(|c| best.model.covers(c) || out.iter().any(|o| o.model.covers(c)));
        if !covered {
            out.push(p);
        }
    }
    out
}
