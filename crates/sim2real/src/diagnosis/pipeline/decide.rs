//! Stage 5, decide: does the best candidate beat the user's model, does what it leaves sit at
//! the noise floor (on the log and on the test log), does a structure remain, how much of the
//! gap does it explain, and does anything rival it? The evidence is measured here; the verdict
//! is the first of [`VERDICT_RULES`] that holds.

use crate::diagnosis::candidates::separating_observation;
use crate::diagnosis::fit::{profile_chi2, profile_chi2_each};
use crate::diagnosis::noise::{JitterCheck, check_jitter, test_excess_sigmas};
use crate::diagnosis::scoring::{Context, Scored, chi2, errors, jitter_moments, rms, whiteners};
use crate::diagnosis::workspace::{Features, black_box_loo};
use crate::diagnosis::{DiagnosisConfig, GapShare, HeldBack, NoiseSource, Verdict};
use crate::error::Error;

use super::noise::Noise;
use super::rank::rivals;
use super::share::Energies;

/// What the verdict is decided on.
#[derive(Clone, Copy)]
pub(super) struct Evidence {
    /// The best candidate beats the user's model by more than `none_margin`.
    pub(super) improves: bool,
    /// Where the noise floor comes from.
    pub(super) source: NoiseSource,
    /// The judged model's χ² under the floor's noise, in standard deviations above noise's.
    pub(super) excess: f64,
    /// The same on the test log (`None` without one).
    pub(super) test_excess: Option<f64>,
    /// The judged model's leave-one-out χ² (with its parameter penalty) less a linear black
    /// box's on the throws' features.
    pub(super) structure: f64,
    /// How many other explanations fit within `confounded_margin` of the best.
    pub(super) rivals: usize,
    /// The share of the held-out gap's size above the noise the judged model explains (`None`:
    /// no gap in size).
    pub(super) share: Option<f64>,
}

impl Evidence {
    /// The best candidate improves on the user's model and explains the greater part of the
    /// gap's size above the noise (or there is no gap in size: a χ² excess is then the noise's
    /// shape, not something left to explain).
    fn explains_most(&self, c: &DiagnosisConfig) -> bool {
        self.improves && self.share.is_none_or(|s| s >= c.explained_share)
    }

    /// What the user's model leaves exceeds the configured noise.
    fn exceeds_noise(&self, c: &DiagnosisConfig) -> bool {
        (self.source != NoiseSource::BestModel && self.excess > c.excess_sigmas)
            || self.test_excess.is_some_and(|x| x > c.excess_sigmas)
    }
}

/// One rule of the verdict: the first whose test holds decides. Each rule's `name` is a row of
/// [`crate::diagnosis::DECISION_RULES`] (why it is so, what measured it).
pub(in crate::diagnosis) struct VerdictRule {
    /// Its row of `DECISION_RULES` (checked by a test there).
    pub(in crate::diagnosis) name: &'static str,
    pub(super) verdict: Verdict,
    pub(super) holds: fn(&Evidence, &DiagnosisConfig) -> bool,
}

/// The verdict's rules, in the order they are tried.
pub(in crate::diagnosis) const VERDICT_RULES: &[VerdictRule] = &[
    VerdictRule {
        name: "noise_the_log_fits",
        verdict: Verdict::None,
        holds: |e, c| !e.improves && e.structure <= c.structure_margin && e.exceeds_noise(c),
    },
    VerdictRule {
        name: "excess_over_floor",
        verdict: Verdict::Unexplained,
        holds: |e, c| {
            e.source != NoiseSource::BestModel && e.excess > c.excess_sigmas && !e.explains_most(c)
        },
    },
    VerdictRule {
        name: "excess_on_test_log",
        verdict: Verdict::Unexplained,
        holds: |e, c| e.test_excess.is_some_and(|x| x > c.excess_sigmas) && !e.explains_most(c),
    },
    VerdictRule {
        name: "structure_left",
        verdict: Verdict::Unexplained,
        holds: |e, c| e.structure > c.structure_margin && !e.explains_most(c),
    },
    VerdictRule {
        name: "none_margin",
        verdict: Verdict::None,
        holds: |e, _| !e.improves,
    },
    VerdictRule {
        name: "confounded_margin",
        verdict: Verdict::Confounded,
        holds: |e, _| e.rivals > 0,
    },
    VerdictRule {
        name: "identified",
        verdict: Verdict::Identified,
        holds: |_, _| true,
    },
];

/// The verdict and what it was decided on, with the figures the report shows of the judged
/// model (the best candidate when it improves, else the user's).
pub(super) struct Decision {
    pub(super) verdict: Verdict,
    /// The rule that decided it.
    pub(super) rule: &'static str,
    pub(super) confounded_with: Vec<String>,
    pub(super) separating_observations: Vec<String>,
    /// `[χ² under the floor's noise, what noise alone gives]`.
    pub(super) chi2_vs_floor: [f64; 2],
    pub(super) excess: f64,
    pub(super) test_excess: Option<f64>,
    /// `[the judged model's leave-one-out χ², a linear black box's]`, each with its penalty.
    pub(super) black_box_chi2: [f64; 2],
    /// The throws' features at the judged model's landings, and its residuals.
    pub(super) features: Vec<Features>,
    pub(super) residuals: Vec<[f64; 2]>,
    pub(super) jitter_check: Option<JitterCheck>,
    /// How much of the gap the judged model explains.
    pub(super) explained: GapShare,
    /// The named model, when its held-out RMS is not below the user's model's (not recommended).
    pub(super) held_back: Option<HeldBack>,
}

/// Decides on `scored` (ranked, best first) against `baseline`, the user's model.
pub(super) fn decide(
    ctx: &Context<'_>,
    baseline: &Scored,
    scored: &[Scored],
    noise: &Noise,
    energies: &Energies,
) -> Result<Decision, Error> {
    let (model, train, config) = (ctx.model, ctx.train, ctx.config);
    let n = train.prepared.len();
    let best = scored.first();
    let improves = best.is_some_and(|b| baseline.score - b.score > config.none_margin);
    let judged = (if improves { best } else { None }).unwrap_or(baseline);
    let j_params = if improves { judged.fit.free.len() } else { 0 };
    let effects = judged.fitted_effects()?;
    // Is what it leaves at the noise floor? Its χ² under the floor's noise (each throw's
    // opening error profiled; 2 per throw expected, less the fitted parameters)...
    let excess_of = |effects: &ballistic_fwd::Effects, params: usize| {
        let (_, chi2_floor) = profile_chi2(&ctx.problem(train, &noise.floor), effects);
        let expected = 2.0 * n as f64 - params as f64;
        let excess = (chi2_floor - expected) / (4.0 * n as f64).sqrt();
        // ...and on the test log, under the floor's noise (or, when the floor is the best
        // model's own, the noise it left on the training log).
        let test_excess = ctx.test.map(|t| {
            let judged_noise = match noise.source {
                NoiseSource::BestModel => &noise.fitted,
                _ => &noise.floor,
            };
            let each = profile_chi2_each(&ctx.problem(t, judged_noise), effects);
            test_excess_sigmas(&each, params, n)
        });
        (chi2_floor, expected, excess, test_excess)
    };
    let (chi2_floor, expected, excess, test_excess) = excess_of(&effects, j_params);
    // The gap's and the remainder's size in standard deviations, on the held-out throws.
    let held_out_sigmas = |excess: f64, test: Option<f64>| test.unwrap_or(excess);
    let remainder_sigmas = held_out_sigmas(excess, test_excess);
    let gap_sigmas = if improves {
        let (_, _, e, t) = excess_of(ctx.model.effects(), 0);
        held_out_sigmas(e, t)
    } else {
        remainder_sigmas
    };
    // ...and is there a structure left, that a linear model of the throws' features finds? Both
    // compared as Gaussian residuals, each throw weighted by its jitter's spread.
    let features: Vec<Features> = judged
        .expected
        .iter()
        .zip(&train.features)
        .map(|(p, f)| Features {
            landing: if p[0].is_finite() { *p } else { f.landing },
            ..*f
        })
        .collect();
    let w = whiteners(&judged.jitter, noise.fitted.isotropic);
    let residuals = errors(&train.measured, &judged.expected, None);
    let loo = errors(
        &train.measured,
        &judged.expected,
        Some(&judged.fit.loo_shift),
    );
    let penalty = config.penalty(n);
    let model_chi2 = chi2(&loo, &w) + penalty * j_params as f64;
    let (bb_chi2, bb_params) = black_box_loo(&features, &residuals, &w);
    let bb_score = bb_chi2 + penalty * (j_params + bb_params) as f64;
    // Does the configured jitter fit what the judged model leaves? (A hand that opens less
    // precisely than configured looks like an effect outside the catalogue; one that opens more
    // precisely hides small effects below a floor set too high.)
    let jitter_check = (noise.source == NoiseSource::Configured).then(|| {
        check_jitter(
            noise.fitted.release_jitter,
            config.noise.measurement_noise,
            j_params,
            |sigma| {
                let (mean, jitter, _) = jitter_moments(model, train, &effects, sigma);
                mean.iter()
                    .zip(&jitter)
                    .zip(&train.measured)
                    .filter(|((p, _), _)| p[0].is_finite() && p[1].is_finite())
                    .map(|((p, j), m)| ([m[0] - p[0], m[1] - p[1]], *j))
                    .unzip()
            },
        )
    });
    let rivals = if improves {
        rivals(scored, config)
    } else {
        Vec::new()
    };
    let explained = energies.gap_share(improves.then_some(0), [gap_sigmas, remainder_sigmas]);
    let evidence = Evidence {
        improves,
        source: noise.source,
        excess,
        test_excess,
        structure: model_chi2 - bb_score,
        rivals: rivals.len(),
        share: explained.share,
    };
    let rule = VERDICT_RULES
        .iter()
        .find(|r| (r.holds)(&evidence, config))
        .unwrap_or(&VERDICT_RULES[VERDICT_RULES.len() - 1]);
    let verdict = rule.verdict;
    // Advice never makes the model worse: a named model whose held-out RMS is not below the
    // user's model's is not recommended (the likelihood, efficient when the noise model is
    // right, and the plain error, robust when it is not, disagree), and the diagnosis says so.
    let named = matches!(verdict, Verdict::Identified | Verdict::Confounded);
    let held_back = best
        .filter(|b| named && rms(&b.held_out) >= rms(&baseline.held_out))
        .map(|b| HeldBack {
            name: b.model.name(),
            reason: format!(
                "its held-out RMS, {:.4} m, is not below the user's model's {:.4} m ({}), \
                 although it lowers the held-out −2 log likelihood by {:.1}",
                rms(&b.held_out),
                rms(&baseline.held_out),
                if ctx.test.is_some() {
                    "on the test log"
                } else {
                    "leave-one-out"
                },
                baseline.score - b.score,
            ),
        });
    let (mut confounded_with, mut separating_observations) = (Vec::new(), Vec::new());
    if verdict == Verdict::Confounded {
        let best = &scored[0].model;
        confounded_with.push(best.name());
        for r in rivals {
            confounded_with.push(r.model.name());
            let sep = separating_observation(&best.parts[0], &r.model.parts[0]);
            if !separating_observations.contains(&sep) {
                separating_observations.push(sep);
            }
        }
    }
    Ok(Decision {
        verdict,
        rule: rule.name,
        confounded_with,
        separating_observations,
        chi2_vs_floor: [chi2_floor, expected],
        excess,
        test_excess,
        black_box_chi2: [model_chi2, bb_score],
        features,
        residuals,
        jitter_check,
        explained,
        held_back,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A candidate that improves on the model, explains the whole gap and leaves only noise.
    fn clean() -> Evidence {
        Evidence {
            improves: true,
            source: NoiseSource::Configured,
            excess: 0.0,
            test_excess: Some(0.0),
            structure: 0.0,
            rivals: 0,
            share: Some(1.0),
        }
    }

    fn decided(e: &Evidence) -> (Verdict, &'static str) {
        let c = DiagnosisConfig::default();
        let r = VERDICT_RULES
            .iter()
            .find(|r| (r.holds)(e, &c))
            .expect("the last rule always holds");
        (r.verdict, r.name)
    }

    #[test]
    fn an_effect_explaining_most_of_the_gap_is_named_and_a_gap_no_candidate_mostly_explains_is_not()
    {
        assert_eq!(decided(&clean()), (Verdict::Identified, "identified"));
        // Close but not exact: 80 % of the gap explained, 6 σ left on both logs.
        let close = Evidence {
            excess: 9.0,
            test_excess: Some(9.0),
            share: Some(0.8),
            ..clean()
        };
        assert_eq!(decided(&close), (Verdict::Identified, "identified"));
        assert_eq!(
            decided(&Evidence { rivals: 1, ..close }),
            (Verdict::Confounded, "confounded_margin")
        );
        // The same remainder where the best explains only 30 %: outside the catalogue.
        let outside = Evidence {
            share: Some(0.3),
            ..close
        };
        assert_eq!(
            decided(&outside),
            (Verdict::Unexplained, "excess_over_floor")
        );
        assert_eq!(
            decided(&Evidence {
                source: NoiseSource::BestModel,
                ..outside
            }),
            (Verdict::Unexplained, "excess_on_test_log")
        );
        assert_eq!(
            decided(&Evidence {
                excess: 0.0,
                test_excess: None,
                structure: 20.0,
                ..outside
            }),
            (Verdict::Unexplained, "structure_left")
        );
        // A χ² excess where the model's error is no larger than the noise's (the noise's
        // shape, not a gap): named.
        assert_eq!(
            decided(&Evidence {
                share: None,
                ..outside
            }),
            (Verdict::Identified, "identified")
        );
    }

    #[test]
    fn when_nothing_improves_a_scatter_without_structure_is_the_noise_the_log_fits() {
        let nothing = Evidence {
            improves: false,
            share: Some(0.0),
            ..clean()
        };
        assert_eq!(decided(&nothing), (Verdict::None, "none_margin"));
        let noisier = Evidence {
            excess: 7.0,
            test_excess: Some(6.7),
            ..nothing
        };
        assert_eq!(decided(&noisier), (Verdict::None, "noise_the_log_fits"));
        // With a structure left, it is a gap nothing explains.
        assert_eq!(
            decided(&Evidence {
                structure: 20.0,
                ..noisier
            }),
            (Verdict::Unexplained, "excess_over_floor")
        );
        assert_eq!(
            decided(&Evidence {
                structure: 20.0,
                ..nothing
            }),
            (Verdict::Unexplained, "structure_left")
        );
    }
}
