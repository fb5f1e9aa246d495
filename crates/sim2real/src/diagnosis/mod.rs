//! The diagnosis of a sim-to-real gap from a throw log: where it lies, which effect causes it,
//! how far it shrinks once that effect is added.
//!
//! 1. Every logged configuration is re-predicted with the user's forward model; the residuals
//!    `m − g` are the gap. Each throw's noise is the hand's opening-time jitter carried through
//!    its own landing-versus-release-time curve (which moves some throws ten times as far as
//!    others, and shifts their mean: over ±14 ms the curve is far from straight), plus an
//!    isotropic part — from repeated throws when the log has them, else from the configured hand
//!    jitter and measurement noise, the isotropic part re-estimated from what the best model
//!    leaves.
//! 2. Each catalogue effect (and pairs of the best ones) is added to the model and fitted by
//!    weighted least squares on the prepared throws; candidates are ranked by held-out error
//!    (leave-one-out on the log, or the test log) plus a penalty per parameter.
//! 3. The verdict: `none` when no effect beats the paper's model by a margin, `unexplained` when
//!    the best leaves more than the noise floor or a structure a linear black box on the throws'
//!    features finds, `confounded` when several effects explain the log equally well (with the
//!    observation that would separate them), `identified` otherwise.

mod candidates;
mod fit;
mod noise;
mod observations;
mod pipeline;
mod refit;
mod report;
mod rules;
mod scoring;
mod workspace;

use std::collections::BTreeMap;

use ballistic_fwd::{Effect, Stage};
use serde::{Deserialize, Serialize};
use throw_planner::{CorrectionConfig, ResidualConfig};

use crate::error::Error;
pub use noise::{
    Figure, JITTER_FACTOR, JITTER_REJECTED, JitterCheck, NoiseParameters, Undetermined,
};
pub use observations::{ChainGap, ReleaseGap, TrackingGap};
pub use pipeline::diagnose;
pub use refit::refit_effects;
pub(crate) use refit::{check_noise, refit_warm};
pub use report::text as report_text;
pub use rules::{DECISION_RULES, DECISION_RULES_HEADER, DecisionRule};
pub use workspace::{FeatureDependence, ResidualPoint};

/// The range a configured jitter must lie in \[s\]: below half a millisecond the jitter moves no
/// landing measurably.
pub(crate) const CONFIGURED_JITTER: (f64, f64) = (5e-4, 0.2);

/// The fewest throws a diagnosis accepts.
pub const MIN_THROWS: usize = 8;

/// How far from the robot \[m\] a logged landing may lie along either axis: farther is no
/// throw's landing (a unit error, a glitch) and the diagnosis refuses the entry.
pub const MAX_LANDING: f64 = 1000.0;

/// The most throws [`DiagnosisConfig::max_throws`] may ask a diagnosis to fit per log.
pub const MAX_FITTED_THROWS: usize = 20_000;

/// The most effects [`DiagnosisConfig::pairs_of_best`] may pair.
pub const MAX_PAIRS_OF_BEST: usize = 10;

/// The ball, for the `drag` candidate (only `ρ C_d A / 2m` matters: a wrong ball changes the
/// fitted `C_d`, not the fit). Drag is tried in two forms: at `drag_coefficient`, nothing fitted
/// (the physics of the ball given), and with `C_d` fitted (an effective coefficient).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct BallConfig {
    /// Diameter \[m\]. Default: 0.067 (a tennis ball).
    pub diameter: f64,
    /// Mass \[kg\]. Default: 0.057.
    pub mass: f64,
    /// Air density \[kg/m³\]. Default: 1.2.
    pub air_density: f64,
    /// The ball's drag coefficient at throwing speeds (Reynolds numbers 10⁴-10⁵), in
    /// `(0, 2]`. Default: 0.5 (a smooth sphere's 0.47, a fuzzy tennis ball's 0.5-0.6).
    pub drag_coefficient: f64,
}

impl Default for BallConfig {
    fn default() -> Self {
        BallConfig {
            diameter: 0.067,
            mass: 0.057,
            air_density: 1.2,
            drag_coefficient: 0.5,
        }
    }
}

/// What is known of the noise before looking at the log.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct NoisePrior {
    /// The hand's opening-time jitter \[s\], in `[0.0005, 0.2]` (`None`: estimate it from the
    /// log). Measure it as the paper did (§7.1: 50 openings, 0.014 s). Default: 0.014.
    pub release_jitter: Option<f64>,
    /// The landing measurement's noise per coordinate \[m\]: the noise floor's isotropic part
    /// and the least the diagnosis assumes. Default: 0.01.
    pub measurement_noise: f64,
    /// A release observation's position noise per coordinate \[m\]. Default: 0.002.
    pub release_position_noise: f64,
    /// A release observation's velocity noise per coordinate \[m/s\]. Default: 0.02.
    pub release_velocity_noise: f64,
    /// When the log contradicts the configured `release_jitter` (the jitter check rejects it:
    /// [`JitterCheck::rejects_configured`]), reach the verdict under the jitter the log fits,
    /// and say so ([`Diagnosis::jitter_overridden`]); `false` keeps the configured jitter
    /// whatever the log says. Default: `true` (a hand unlike the paper's is then not diagnosed
    /// under the paper's jitter).
    pub follow_the_log: bool,
}

impl Default for NoisePrior {
    fn default() -> Self {
        NoisePrior {
            release_jitter: Some(0.014),
            measurement_noise: 0.01,
            release_position_noise: 0.002,
            release_velocity_noise: 0.02,
            follow_the_log: true,
        }
    }
}

/// How a diagnosis decides.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct DiagnosisConfig {
    /// The noise known beforehand.
    pub noise: NoisePrior,
    /// The effects tried, by catalogue name. Default: all of `ballistic_fwd::EFFECT_NAMES`.
    pub candidates: Vec<String>,
    /// Pairs of the this many best single effects are tried too (0: none), at most
    /// [`MAX_PAIRS_OF_BEST`]. Default: 4.
    pub pairs_of_best: usize,
    /// The ball, for `drag`.
    pub ball: BallConfig,
    /// The most throws of each log (training, test) the diagnosis fits, in
    /// `MIN_THROWS..=`[`MAX_FITTED_THROWS`]: a longer log is diagnosed on this many of its
    /// throws, taken evenly over it (repeats kept together), and the diagnosis says so
    /// ([`Diagnosis::thinned`]). Its cost grows with this, 10-25 ms a throw on one core (300
    /// throws: 3-8 s; more for a log whose every effect is present, whose servo fit crawls); a
    /// few hundred throws already tell effects of a centimetre apart under a centimetre's
    /// noise. Default: 300.
    pub max_throws: usize,
    /// Added to a candidate's held-out χ² per fitted parameter (`None`: `ln(2n) − 2` for `n`
    /// throws, what turns the leave-one-out χ², which already pays about 2 per parameter, into
    /// the Bayesian information criterion's `ln(2n)`). Default: `None`.
    pub parameter_penalty: Option<f64>,
    /// The paper's model stands (`none`) unless the best effect lowers the penalised held-out
    /// χ² by more than this. Default: 12.
    pub none_margin: f64,
    /// Effects whose penalised held-out χ² is within this of the best's are confounded with it.
    /// Default: 4.
    pub confounded_margin: f64,
    /// A pair of effects ranks above its better part only if its penalised held-out χ² is lower
    /// by more than this (Occam's razor beyond the parameter penalty). Default: 6.
    pub pair_margin: f64,
    /// The best model leaves more than the noise floor when its held-out χ² under the floor's
    /// noise exceeds `2n` by this many of its standard deviations `√(4n)`. Default: 4.
    pub excess_sigmas: f64,
    /// A structure is left when a linear model of the features lowers the best model's
    /// penalised held-out χ² by more than this. Default: 12.
    pub structure_margin: f64,
    /// An effect that explains at least this share of the held-out gap above the noise is named
    /// even when it leaves a remainder (its form close to the real effect's, not exact): the
    /// verdict says how much it leaves ([`GapShare`]). Default: 0.5, the greater part.
    pub explained_share: f64,
    /// Which residual correction is trained on top of the identified effect (HOW FAR IT
    /// SHRINKS). Default: [`DiagnosisCorrection::Residual`].
    pub correction_method: DiagnosisCorrection,
    /// The residual correction's settings, with [`DiagnosisCorrection::Residual`]. Default:
    /// `ResidualConfig::default()`.
    pub residual: ResidualConfig,
    /// The network's settings, with [`DiagnosisCorrection::Network`]. Default:
    /// `CorrectionConfig::default()` (a residual 2-5-2 network).
    pub correction: CorrectionConfig,
    /// Seed of the correction's initial weights.
    pub seed: u64,
}

impl Default for DiagnosisConfig {
    fn default() -> Self {
        DiagnosisConfig {
            noise: NoisePrior::default(),
            candidates: ballistic_fwd::EFFECT_NAMES
                .iter()
                .map(|n| n.to_string())
                .collect(),
            pairs_of_best: 4,
            ball: BallConfig::default(),
            max_throws: 300,
            parameter_penalty: None,
            none_margin: 12.0,
            confounded_margin: 4.0,
            pair_margin: 6.0,
            excess_sigmas: 4.0,
            structure_margin: 12.0,
            explained_share: 0.5,
            correction_method: DiagnosisCorrection::default(),
            residual: ResidualConfig::default(),
            correction: CorrectionConfig::default(),
            seed: 0,
        }
    }
}

impl DiagnosisConfig {
    /// Reads settings from JSON (unknown fields are errors, missing ones take their defaults,
    /// e.g. `{"noise": {"release_jitter": null}, "max_throws": 1000}`) and checks them:
    /// [`Error::Json`] for JSON that does not parse into the settings (with its line and
    /// column), [`Error::InvalidSetting`] and the others of [`Self::validate`] for a value out
    /// of range.
    pub fn from_json(text: &str) -> Result<DiagnosisConfig, Error> {
        let c: DiagnosisConfig = serde_json::from_str(text)?;
        c.validate()?;
        Ok(c)
    }

    /// The penalty per parameter for a log of `n` throws.
    pub fn penalty(&self, n: usize) -> f64 {
        self.parameter_penalty
            .unwrap_or(((2 * n) as f64).ln() - 2.0)
            .max(0.0)
    }

    /// Checks every setting.
    pub fn validate(&self) -> Result<(), Error> {
        let check = |what: &'static str, v: f64, lo: f64, hi: f64| {
            crate::error::check_range(what, v, (lo, hi), "outside its documented range")
        };
        if let Some(j) = self.noise.release_jitter {
            // Below half a millisecond the jitter moves no landing measurably, and at zero the
            // jitter check has nothing to scale: a very precise hand is 0.0005.
            crate::error::check_range(
                "noise.release_jitter",
                j,
                CONFIGURED_JITTER,
                "must be in [0.0005, 0.2] s: for a hand that opens very precisely give 0.0005, \
                 or null to estimate the jitter from the log",
            )?;
        }
        check(
            "noise.measurement_noise",
            self.noise.measurement_noise,
            1e-4,
            0.5,
        )?;
        check(
            "noise.release_position_noise",
            self.noise.release_position_noise,
            1e-5,
            0.5,
        )?;
        check(
            "noise.release_velocity_noise",
            self.noise.release_velocity_noise,
            1e-4,
            5.0,
        )?;
        if let Some(p) = self.parameter_penalty {
            check("parameter_penalty", p, 0.0, 100.0)?;
        }
        check("none_margin", self.none_margin, 0.0, 1e4)?;
        check("confounded_margin", self.confounded_margin, 0.0, 1e4)?;
        check("pair_margin", self.pair_margin, 0.0, 1e4)?;
        check("excess_sigmas", self.excess_sigmas, 0.0, 100.0)?;
        check("structure_margin", self.structure_margin, 0.0, 1e4)?;
        check("explained_share", self.explained_share, 0.0, 1.0)?;
        check("ball.diameter", self.ball.diameter, 1e-4, 1.0)?;
        check("ball.mass", self.ball.mass, 1e-4, 10.0)?;
        check("ball.air_density", self.ball.air_density, 1e-4, 2.0)?;
        check(
            "ball.drag_coefficient",
            self.ball.drag_coefficient,
            1e-3,
            2.0,
        )?;
        if self.pairs_of_best > MAX_PAIRS_OF_BEST {
            return Err(Error::InvalidSetting {
                what: "pairs_of_best",
                value: self.pairs_of_best as f64,
                reason: "must be in 0 to 10 (the pairs of the best k effects: k(k − 1)/2 fits)",
            });
        }
        if !(MIN_THROWS..=MAX_FITTED_THROWS).contains(&self.max_throws) {
            return Err(Error::InvalidSetting {
                what: "max_throws",
                value: self.max_throws as f64,
                reason: "must be in 8 to 20 000 (the throws of each log the diagnosis fits; \
                         10-25 ms a throw)",
            });
        }
        // The correction's own settings are checked where it trains; a budget above its bound
        // would be refused only after every candidate is fitted, so here first.
        if !(1..=throw_planner::MAX_EPOCHS).contains(&self.correction.epochs)
            || self.correction.hidden > throw_planner::MAX_HIDDEN
        {
            return Err(Error::InvalidSetting {
                what: "correction.epochs",
                value: self.correction.epochs as f64,
                reason: "the network correction takes 1 to 100 000 epochs and at most 100 hidden \
                         neurons",
            });
        }
        if self.residual.penalties.len() > throw_planner::MAX_PENALTIES {
            return Err(Error::InvalidSetting {
                what: "residual.penalties",
                value: self.residual.penalties.len() as f64,
                reason: "at most 32 ridge penalties",
            });
        }
        for (k, c) in self.candidates.iter().enumerate() {
            if !ballistic_fwd::EFFECT_NAMES.contains(&c.as_str()) {
                return Err(Error::UnknownEffect { name: c.clone() });
            }
            if self.candidates[..k].contains(c) {
                return Err(Error::DuplicateCandidate { name: c.clone() });
            }
        }
        Ok(())
    }
}

/// A record identical to an earlier one of its log.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct IdenticalRecord {
    /// `"training log"` or `"test log"`.
    pub log: String,
    /// The record, 1-based (the line of a log without blank lines).
    pub entry: usize,
    /// The earlier record it repeats, 1-based.
    pub same_as: usize,
}

/// A log longer than [`DiagnosisConfig::max_throws`], diagnosed on part of its throws.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Thinned {
    /// `"training log"` or `"test log"`.
    pub log: String,
    /// The throws the diagnosis fitted, taken evenly over the log.
    pub used: usize,
    /// The log's distinct throws.
    pub of: usize,
}

/// The correction trained on what the identified effect leaves, for the last held-out figure.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum DiagnosisCorrection {
    /// `throw_planner::ResidualCorrection`: no correction, an offset, or a ridge fit on the
    /// throw's features, whichever predicts left-out throws best (never worse than none on the
    /// log it is fitted on).
    #[default]
    Residual,
    /// The paper's network (`throw_planner::Correction`, [`DiagnosisConfig::correction`]): on
    /// 17-40 noisy throws it usually does worse on held-out throws than no correction.
    Network,
}

/// Where the noise floor comes from.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum NoiseSource {
    /// Measured from repeated throws of the same configurations in the log.
    Repeats,
    /// The configured hand jitter and measurement noise.
    Configured,
    /// The hand jitter estimated from what the best model leaves (no jitter configured).
    BestModel,
}

/// The noise floor: what noise alone would leave.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct NoiseFloor {
    /// The RMS landing error of pure noise over the log's throws \[m\].
    pub rms: f64,
    /// Its standard error \[m\] (0 when configured; not determined when the likelihood is flat,
    /// as on a log of identical throws).
    pub uncertainty: Figure,
    /// The noise's parameters.
    pub parameters: NoiseParameters,
    /// Where they come from.
    pub source: NoiseSource,
    /// The isotropic noise the best model leaves, estimated from its residuals \[m\].
    pub best_model_isotropic: f64,
    /// With a configured jitter: the jitter that what the judged model (the verdict's, or the
    /// user's for `none`) leaves fits best, and whether the configured one fits at all. A hand
    /// that opens less (or more) precisely than configured shows here; `None` when the floor
    /// comes from repeats or the jitter is estimated anyway.
    #[serde(default)]
    pub jitter_check: Option<JitterCheck>,
}

/// The gap between the user's model and the log.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Gap {
    /// Throws.
    pub throws: usize,
    /// RMS of `|measured − predicted|` \[m\].
    pub rms: f64,
    /// Mean of `measured − predicted` \[m\].
    pub mean: [f64; 2],
    /// The residuals' spread about their mean along and across their principal direction \[m\].
    pub spread: [f64; 2],
    /// The principal direction's angle from the x axis \[rad\].
    pub spread_direction: f64,
    /// The noise floor.
    pub noise_floor: NoiseFloor,
    /// How the residual depends on the throws' features.
    pub workspace: Vec<FeatureDependence>,
    /// Every throw: target, predicted and measured landing.
    pub map: Vec<ResidualPoint>,
}

/// One candidate model: an effect (or a pair) added to the user's model and fitted.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct CandidateResult {
    /// The effect's stable name, or two joined by `+`.
    pub name: String,
    /// Its stage (two joined by `+` for a pair).
    pub stage: String,
    /// The fitted parameters by name (`"<effect>.<parameter>"`), in SI units (see `units`).
    pub parameters: BTreeMap<String, f64>,
    /// Their 95 % confidence intervals, clipped to each parameter's range (the whole range for
    /// a parameter in `undetermined`).
    pub interval: BTreeMap<String, [f64; 2]>,
    /// Their units.
    pub units: BTreeMap<String, String>,
    /// The parameters the log does not determine: alone or together with others they do not
    /// move these throws' landings (a redundant arm's joint offsets, a joint turning the ball
    /// about its own axis); their values are where the fit left them, not measurements.
    #[serde(default)]
    pub undetermined: Vec<String>,
    /// The parameters whose fit sits at an end of the range searched (not at a value meaning
    /// "no effect", such as a lag of 0): the log asks for more than this form of the effect
    /// allows — another effect of the stage, or this one beyond the range (a servo at its
    /// highest damping, for one, is nearly a first-order lag).
    #[serde(default)]
    pub at_bound: Vec<String>,
    /// Held-out RMS of `|measured − predicted|` \[m\] (leave-one-out, or on the test log; the
    /// prediction is the expected landing under the hand's jitter).
    pub held_out_rms: f64,
    /// The effects' names.
    pub effects: Vec<String>,
    /// Their stages.
    pub stages: Vec<Stage>,
    /// The effects as fitted, in their serde form (`docs/effects.md`): add them to a forward
    /// model's `effects`.
    pub fitted: Vec<Effect>,
    /// Held-out `−2 log likelihood` (each throw's opening error integrated out).
    pub held_out_chi2: f64,
    /// `held_out_chi2 + penalty × parameters`: the ranking's key.
    pub score: f64,
    /// RMS over the log's throws of how far the fitted effect moves the landing \[m\]: its
    /// size, with the part the parameters' uncertainty adds removed (`√(shift² − tr GCGᵀ)`: a
    /// six-parameter fit to pure noise moves landings too).
    pub landing_shift_rms: f64,
    /// The size's 95 % confidence interval \[m\] (from the parameters' covariance, by the delta
    /// method; clipped at 0): how precisely the log measures the effect (what the log does not
    /// determine does not widen it: it does not move the landings). For a form with nothing
    /// fitted (drag at the ball's configured coefficient), as wide about its size as the same
    /// effect's with its parameters fitted: how precisely the log measures it. `None` when the fit is not finite, and in
    /// diagnoses written before it was added.
    #[serde(default)]
    pub landing_shift_interval: Option<[f64; 2]>,
    /// The share of the user's model's held-out gap above the noise that this candidate
    /// explains ([`GapShare::share`]); `None` when there is no gap above the noise, and in
    /// diagnoses written before it was added.
    #[serde(default)]
    pub gap_share: Option<f64>,
}

/// What the diagnosis concludes.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Verdict {
    /// One effect (or pair) explains the gap down to the noise floor, or the greater part of it
    /// (what it leaves: [`Diagnosis::explained`]).
    Identified,
    /// Several explain it equally well: see `confounded_with` and `separating_observations`.
    Confounded,
    /// The paper's model is already at the noise floor, or at the noise the log fits when it
    /// scatters more than configured and nothing improves on the model (the report says so).
    None,
    /// No catalogue effect explains the greater part of a gap above the noise floor, or of a
    /// structure the residual keeps.
    Unexplained,
}

/// How much of the gap above the noise the verdict's model explains, on the held-out throws
/// (the test log's, or leave-one-out): sizes as mean squares above what the noise gives
/// (`mean(|r|² − tr Σ)`, each throw's noise covariance `Σ` from the hand's jitter and the
/// isotropic part), so that a scatter shaped unlike the noise model is not taken for a gap.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct GapShare {
    /// The held-out throws it is measured on.
    pub throws: usize,
    /// The user's model's held-out RMS above the noise \[m\] (0 when at or below it).
    pub gap_rms: f64,
    /// Its mean square's excess over the noise's in standard deviations of the mean square
    /// under the noise: below about 2 the gap's size is within the noise's own scatter, and
    /// `share` is uncertain (the report says so).
    pub gap_size_sigmas: f64,
    /// Its mean square's excess over the noise's, in standard deviations under the noise.
    pub gap_sigmas: f64,
    /// The share of that gap the verdict's model explains, `1 − remainder² / gap²` in `[0, 1]`
    /// (`0` for the user's model itself); `None` when there is no gap above the noise.
    pub share: Option<f64>,
    /// The share of the gap's evidence it explains: `1 − remainder_sigmas / gap_sigmas` in
    /// `[0, 1]` (its χ² above the noise's, each throw's residual in units of its own noise:
    /// what lies across a throw's jitter counts for more than its metres say); `None` when the
    /// user's model is within noise by that measure. Reported beside `share`, which decides: a
    /// model that explains the gap's size but not its evidence leaves something the noise
    /// model says is there, and `remainder_sigmas` says how much.
    pub excess_share: Option<f64>,
    /// What the verdict's model leaves above the noise, RMS \[m\].
    pub remainder_rms: f64,
    /// Its mean square's excess over the noise's, in standard deviations under the noise (about
    /// 0 ± 1 when it leaves only noise).
    pub remainder_sigmas: f64,
}

/// The verdict's model when it is not recommended: its held-out RMS is not below the user's
/// model's (advice never makes the model worse).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct HeldBack {
    /// The candidate's name.
    pub name: String,
    /// Why.
    pub reason: String,
}

/// The residual structure the best model leaves.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Structure {
    /// The best model's held-out χ² under the noise floor's noise, and what noise alone would
    /// give (`2n`).
    pub chi2_vs_floor: [f64; 2],
    /// How many standard deviations `√(4n)` above `2n` it is.
    pub excess_sigmas: f64,
    /// With a test log: the same for the best model on its throws, under the floor's noise (the
    /// noise the best model left, when the floor is its own), each throw's χ² counted up to 16
    /// and set against what noise and the fitted parameters' own error give, in standard
    /// deviations of that. `None` without a test log.
    #[serde(default)]
    pub test_excess_sigmas: Option<f64>,
    /// Held-out χ² of the best model, and of it plus a linear model of the features.
    pub black_box_chi2: [f64; 2],
    /// How the best model's residual depends on the features.
    pub workspace: Vec<FeatureDependence>,
}

/// A diagnosis (serde): see `docs/diagnosis.md` for the fields.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Diagnosis {
    /// The conclusion.
    pub verdict: Verdict,
    /// The candidates, best first.
    pub effects: Vec<CandidateResult>,
    /// With `confounded`: the names explaining the log as well as the best (the best first).
    pub confounded_with: Vec<String>,
    /// With `confounded`: what would tell them apart.
    pub separating_observations: Vec<String>,
    /// The noise floor's RMS over the held-out throws (the test log's, or the log's) \[m\].
    pub noise_floor: f64,
    /// Held-out RMS of the user's model \[m\].
    pub baseline_held_out_rms: f64,
    /// Held-out RMS with the identified (or best) effect \[m\].
    pub with_effect_held_out_rms: f64,
    /// Held-out RMS with it and a residual correction trained on its residuals \[m\].
    pub with_correction_held_out_rms: f64,
    /// That correction's form: `none`, `offset` or `linear` (what the residual correction chose
    /// by leave-one-out), or `network`.
    #[serde(default)]
    pub correction_form: String,
    /// Whether the held-out figures come from a separate test log (else leave-one-out).
    pub tested_on_separate_log: bool,
    /// The gap.
    pub gap: Gap,
    /// Where along the chain it lies, by what the log observed (encoder traces, release
    /// observations; empty for a log of landings only).
    pub chain: ChainGap,
    /// What the best model leaves.
    pub structure: Structure,
    /// What to do next, for a person.
    pub advice: Vec<String>,
    /// Records identical to an earlier one of their log (the same plan and the same landing to
    /// the last bit: a log appended twice, a record copied): left out of the diagnosis, which
    /// would otherwise take them for repeated throws.
    #[serde(default)]
    pub identical_records: Vec<IdenticalRecord>,
    /// The logs longer than [`DiagnosisConfig::max_throws`] and how many of their throws were
    /// fitted (empty when every throw was).
    #[serde(default)]
    pub thinned: Vec<Thinned>,
    /// The training log's records as given, identical ones and those a thinning left out
    /// included (`gap.throws` counts the throws fitted): which log this diagnosis is of.
    #[serde(default)]
    pub records: usize,
    /// The rule that decided it, a name of [`DECISION_RULES`] (`""` in diagnoses written
    /// before it was added).
    #[serde(default)]
    pub verdict_rule: String,
    /// How much of the gap above the noise the verdict's model explains and what it leaves
    /// (the user's model's figures with `none`); `None` in diagnoses written before it was
    /// added.
    #[serde(default)]
    pub explained: Option<GapShare>,
    /// The verdict's model when it is named but not recommended (its held-out RMS is not below
    /// the user's model's), and why; `None` otherwise.
    #[serde(default)]
    pub held_back: Option<HeldBack>,
    /// When the log contradicted the configured jitter ([`NoisePrior::follow_the_log`]): the
    /// jitter check against the configured jitter. Everything else in this diagnosis is then
    /// reached under the jitter the log fits (its `release_jitter`, also in
    /// `gap.noise_floor.parameters`); `None` when the configured jitter stood.
    #[serde(default)]
    pub jitter_overridden: Option<JitterCheck>,
}

impl Diagnosis {
    /// The effects to add to the forward model: the winner's fitted effects when the verdict is
    /// `identified` or `confounded` (the best of the set: it explains the log as well as the
    /// others), also when it leaves a remainder ([`Diagnosis::explained`]); none when it is
    /// `none` or `unexplained`, or when the winner does worse on the held-out throws than the
    /// user's model ([`Diagnosis::held_back`] says so).
    pub fn recommended_effects(&self) -> &[Effect] {
        match (self.verdict, self.effects.first()) {
            (Verdict::Identified | Verdict::Confounded, Some(best)) if self.held_back.is_none() => {
                &best.fitted
            }
            _ => &[],
        }
    }

    /// The effects the verdict names: the identified model's effects (one, or a pair), the
    /// confounded set, or none for `none` and `unexplained`.
    pub fn named_effects(&self) -> Vec<String> {
        match self.verdict {
            Verdict::Identified => self
                .effects
                .first()
                .map(|e| e.effects.clone())
                .unwrap_or_default(),
            Verdict::Confounded => self.confounded_with.clone(),
            Verdict::None | Verdict::Unexplained => Vec::new(),
        }
    }

    /// The JSON paths (`.effects[3].gap_share`) of this diagnosis's `null`s that are not a
    /// documented absence: none unless a figure came out non-finite (serde writes a NaN or an
    /// infinity as `null`). Documented absences: no observations in the log (`chain`), no test
    /// log, no jitter configured to check, no size interval, nothing held back, the configured
    /// jitter stood, no gap above the noise to share (`docs/diagnosis.md`).
    pub fn missing_figures(&self) -> Vec<String> {
        let mut out = Vec::new();
        match serde_json::to_value(self) {
            Ok(v) => nulls(&v, "", &mut out),
            Err(e) => out.push(format!("(not serialisable: {e})")),
        }
        out.retain(|p| {
            !(p.starts_with(".chain.")
                || p.ends_with("test_excess_sigmas")
                || p.ends_with("jitter_check")
                || p.ends_with("landing_shift_interval")
                || p.ends_with("held_back")
                || p.ends_with("jitter_overridden")
                || p.ends_with("gap_share")
                || p == ".explained.share"
                || p == ".explained.excess_share")
        });
        out
    }

    /// The noise the candidates were fitted under (the floor's jitter, the isotropic noise the
    /// best model leaves): what [`refit_effects`] takes to refit the recommended effects as this
    /// diagnosis fitted them.
    pub fn fitted_noise(&self) -> NoiseParameters {
        let floor = &self.gap.noise_floor;
        NoiseParameters {
            release_jitter: floor.parameters.release_jitter,
            isotropic: floor.best_model_isotropic,
        }
    }
}

/// Every `null` in `v`, by its path from `path`.
fn nulls(v: &serde_json::Value, path: &str, out: &mut Vec<String>) {
    match v {
        serde_json::Value::Null => out.push(path.to_string()),
        serde_json::Value::Array(a) => {
            for (i, x) in a.iter().enumerate() {
                nulls(x, &format!("{path}[{i}]"), out);
            }
        }
        serde_json::Value::Object(o) => {
            for (k, x) in o {
                nulls(x, &format!("{path}.{k}"), out);
            }
        }
        _ => {}
    }
}

/// The minimum of a unimodal `f` on `[a, b]` by golden-section search, `iterations` steps.
pub(crate) fn golden(
    mut f: impl FnMut(f64) -> f64,
    mut a: f64,
    mut b: f64,
    iterations: usize,
) -> f64 {
    let r = 0.5 * (5.0_f64.sqrt() - 1.0);
    let mut c = b - r * (b - a);
    let mut d = a + r * (b - a);
    let (mut fc, mut fd) = (f(c), f(d));
    for _ in 0..iterations {
        if fc < fd {
            b = d;
            (d, fd) = (c, fc);
            c = b - r * (b - a);
            fc = f(c);
        } else {
            a = c;
            (c, fc) = (d, fd);
            d = a + r * (b - a);
            fd = f(d);
        }
    }
    0.5 * (a + b)
}
