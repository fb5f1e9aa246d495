//! Learning from every throw: after each logged throw the fitted effects, the residual
//! correction and the template library are brought up to date, and the next throw is planned
//! with them.
//!
//! Choosing *which* effect explains the gap is the diagnosis's job and costs about a second on
//! 40 throws ([`diagnose`]); following the data once the choice is made is cheap. So an update
//! ([`OnlineLearner::update`]) moves the chosen effects' parameters a few Levenberg-Marquardt
//! steps towards their optimum on the whole log, from where they were (the fit of
//! [`refit_effects`](crate::refit_effects), each throw's opening error warm-started), refits the
//! residual on the whole log and adds the throw to the template library — milliseconds — and
//! the choice itself is revisited when the log has grown by a set factor
//! ([`OnlineConfig::diagnosis_growth`]): [`OnlineLearner::learn`] does both as
//! they fall due; a campaign that must not wait runs [`OnlineLearner::diagnose`] beside the
//! robot (it takes `&self`) and hands the result to [`OnlineLearner::adopt`].
//!
//! To resume a campaign from a log, `learn` its entries in order: the same schedule of
//! diagnoses gives the same learner.

use ballistic_fwd::Effect;
use serde::{Deserialize, Serialize};
use throw_planner::{
    LogEntry, Planner, ResidualConfig, ResidualCorrection, ResidualForm, ThrowLog,
};

use crate::diagnosis::{
    Diagnosis, DiagnosisConfig, MIN_THROWS, NoiseParameters, check_noise, diagnose, refit_warm,
};
use crate::error::{Error, check_range};

/// The most Levenberg-Marquardt steps [`OnlineConfig::refit_iterations`] may ask of an update.
pub const MAX_REFIT_ITERATIONS: usize = 100;

/// How an [`OnlineLearner`] learns.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct OnlineConfig {
    /// The diagnosis's settings (its noise prior, candidates, ball).
    pub diagnosis: DiagnosisConfig,
    /// How the residual correction is chosen on the log.
    pub residual: ResidualConfig,
    /// Throws before the first diagnosis (at least [`MIN_THROWS`]). Default: 8.
    pub first_diagnosis: usize,
    /// The diagnosis is run again once the log has grown by this factor since the last one
    /// (> 1): with the defaults at 8, 10, 13, 17, 22, 28, 35, 44, … throws. Default: 1.25.
    pub diagnosis_growth: f64,
    /// Start plans from the logged throws (the template library, §6). Default: true.
    pub templates: bool,
    /// Levenberg-Marquardt steps an update's refit may take (1 to [`MAX_REFIT_ITERATIONS`]): the effects follow the data
    /// a few steps per throw, from where they were, and the next diagnosis fits them fully.
    /// Default: 3 (a one-parameter effect settles in one or two; a servo's three
    /// correlated parameters creep along a valley for 25 and more, tens of milliseconds a step
    /// after 40 throws).
    pub refit_iterations: usize,
}

impl Default for OnlineConfig {
    fn default() -> Self {
        OnlineConfig {
            diagnosis: DiagnosisConfig::default(),
            residual: ResidualConfig::default(),
            first_diagnosis: MIN_THROWS,
            diagnosis_growth: 1.25,
            templates: true,
            refit_iterations: 3,
        }
    }
}

impl OnlineConfig {
    /// Reads settings from JSON (unknown fields are errors, missing ones take their defaults)
    /// and checks them ([`Self::validate`]); [`Error::Json`] for JSON that does not parse.
    pub fn from_json(text: &str) -> Result<OnlineConfig, Error> {
        let c: OnlineConfig = serde_json::from_str(text)?;
        c.validate()?;
        Ok(c)
    }

    /// Checks every setting (the diagnosis's too).
    pub fn validate(&self) -> Result<(), Error> {
        self.diagnosis.validate()?;
        if self.first_diagnosis < MIN_THROWS {
            return Err(Error::InvalidSetting {
                what: "first_diagnosis",
                value: self.first_diagnosis as f64,
                reason: "a diagnosis needs at least MIN_THROWS (8) throws",
            });
        }
        if !(1..=MAX_REFIT_ITERATIONS).contains(&self.refit_iterations) {
            return Err(Error::InvalidSetting {
                what: "refit_iterations",
                value: self.refit_iterations as f64,
                reason: "an update takes 1 to 100 steps",
            });
        }
        check_range(
            "diagnosis_growth",
            self.diagnosis_growth,
            (1.0 + 1e-9, 100.0),
            "must be in (1, 100]",
        )
    }
}

/// What an update did.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct OnlineUpdate {
    /// Throws in the log now.
    pub throws: usize,
    /// Whether this update ran the diagnosis (chose the effects anew) rather than only refitting
    /// them.
    pub diagnosed: bool,
    /// The effects in the forward model now, by name.
    pub effects: Vec<String>,
    /// The residual correction's form now.
    pub correction_form: ResidualForm,
}

/// A planner that learns from every throw (see the module's documentation).
///
/// It keeps the user's planner as it was given (its forward model, source, settings and
/// templates) and rebuilds from it after every update: that planner's forward model plus the
/// fitted effects, a [`ResidualCorrection`] fitted on the whole log with that model (chosen by
/// leave-one-out error: none, an offset or a ridge fit, so few throws give little or no
/// correction), and the given templates plus every logged throw at its measured landing.
#[derive(Clone, Debug)]
pub struct OnlineLearner {
    base: Planner,
    config: OnlineConfig,
    log: ThrowLog,
    effects: Vec<Effect>,
    noise: Option<NoiseParameters>,
    diagnosed_at: usize,
    diagnosis: Option<Diagnosis>,
    planner: Planner,
    /// Each throw's most likely opening error under the effects as last refitted (the warm
    /// start of the next refit).
    opening_errors: Vec<f64>,
}

impl OnlineLearner {
    /// A learner that has seen no throw: it plans as `planner` does, less any correction the
    /// planner had (the learner fits its own).
    pub fn new(planner: Planner, config: OnlineConfig) -> Result<OnlineLearner, Error> {
        config.validate()?;
        let mut current = planner.clone();
        current.set_correction(None);
        current.set_residual(None);
        Ok(OnlineLearner {
            base: current.clone(),
            config,
            log: ThrowLog::new(),
            effects: Vec::new(),
            noise: None,
            diagnosed_at: 0,
            diagnosis: None,
            planner: current,
            opening_errors: Vec::new(),
        })
    }

    /// A learner that has learnt from `log` already (throws logged before, a session's log):
    /// the log is taken whole, diagnosed once (from [`MIN_THROWS`] throws on) and the diagnosis
    /// adopted — what [`Self::learn`] on each entry in turn would reach, in one diagnosis
    /// instead of one per due point. The next diagnosis is due when the log has grown by
    /// [`OnlineConfig::diagnosis_growth`] from here.
    ///
    /// Errors: the settings, an entry whose landing lies farther than [`crate::MAX_LANDING`]
    /// (naming it), and the diagnosis's.
    pub fn from_log(
        log: &ThrowLog,
        planner: Planner,
        config: OnlineConfig,
    ) -> Result<OnlineLearner, Error> {
        let mut learner = OnlineLearner::new(planner, config)?;
        for (i, e) in log.entries().iter().enumerate() {
            if e.measured_landing
                .iter()
                .any(|v| v.abs() > crate::MAX_LANDING)
            {
                return Err(Error::LandingOutOfRange {
                    log: "the learner's log",
                    entry: i + 1,
                    landing: e.measured_landing,
                });
            }
        }
        learner.log = log.clone();
        if log.len() >= MIN_THROWS {
            let d = learner.diagnose()?;
            learner.adopt(d)?;
        } else {
            learner.planner = learner.rebuilt(log, &[])?;
        }
        Ok(learner)
    }

    /// The planner to plan the next throw with.
    pub fn planner(&self) -> &Planner {
        &self.planner
    }

    /// Every throw learnt from, in order.
    pub fn log(&self) -> &ThrowLog {
        &self.log
    }

    /// The effects added to the planner's forward model, as fitted now.
    pub fn effects(&self) -> &[Effect] {
        &self.effects
    }

    /// The last diagnosis adopted, if any.
    pub fn diagnosis(&self) -> Option<&Diagnosis> {
        self.diagnosis.as_ref()
    }

    /// The settings.
    pub fn config(&self) -> &OnlineConfig {
        &self.config
    }

    /// True when the log has grown enough since the last diagnosis for the next one
    /// ([`OnlineConfig::first_diagnosis`], [`OnlineConfig::diagnosis_growth`]).
    pub fn diagnosis_due(&self) -> bool {
        let n = self.log.len();
        if self.diagnosed_at == 0 {
            return n >= self.config.first_diagnosis;
        }
        n as f64 >= (self.diagnosed_at as f64 * self.config.diagnosis_growth).ceil()
    }

    /// Learns from one throw: [`Self::update`], then, when one is due
    /// ([`Self::diagnosis_due`]), a diagnosis of the whole log adopted at once.
    pub fn learn(&mut self, entry: LogEntry) -> Result<OnlineUpdate, Error> {
        let update = self.update(entry)?;
        if !self.diagnosis_due() {
            return Ok(update);
        }
        let d = self.diagnose()?;
        self.adopt(d)?;
        Ok(self.summary(true))
    }

    /// The cheap part of learning from one throw: the entry is logged, the chosen effects are
    /// refitted on the whole log from their current values, at most
    /// [`OnlineConfig::refit_iterations`] steps (from [`MIN_THROWS`] throws on; set by hand
    /// before that, they are kept), the residual is refitted and the throw joins the template
    /// library; the planner is rebuilt with them. No diagnosis.
    ///
    /// Errors: an entry with non-finite values (the log refuses it; the learner is unchanged),
    /// one landing farther than [`crate::MAX_LANDING`] (likewise), one whose configuration does
    /// not fit the robot.
    pub fn update(&mut self, entry: LogEntry) -> Result<OnlineUpdate, Error> {
        if entry
            .measured_landing
            .iter()
            .any(|v| v.abs() > crate::MAX_LANDING)
        {
            return Err(Error::LandingOutOfRange {
                log: "the learner's log",
                entry: self.log.len() + 1,
                landing: entry.measured_landing,
            });
        }
        let mut log = self.log.clone();
        log.push(entry.clone())?;
        let mut opening_errors = self.opening_errors.clone();
        let effects = match self.noise {
            Some(noise) if !self.effects.is_empty() && log.len() >= MIN_THROWS => refit_warm(
                &log,
                self.base.forward_model(),
                &self.effects,
                &noise,
                &self.config.diagnosis,
                &mut opening_errors,
                self.config.refit_iterations,
            )?,
            _ => self.effects.clone(),
        };
        self.planner = self.rebuilt(&log, &effects)?;
        (self.log, self.effects) = (log, effects);
        self.opening_errors = opening_errors;
        Ok(self.summary(false))
    }

    /// A diagnosis of the whole log (what [`Self::learn`] runs when one is due). It only reads
    /// the learner, so a campaign can run it on another thread while the robot throws, and
    /// [`Self::adopt`] it when done.
    pub fn diagnose(&self) -> Result<Diagnosis, Error> {
        diagnose(
            &self.log,
            None,
            self.base.forward_model(),
            &self.config.diagnosis,
        )
    }

    /// Takes the effects `diagnosis` recommends (none when its verdict is `none` or
    /// `unexplained`) and the noise it fitted them under. A diagnosis of the current log is
    /// taken as it is; one of a shorter log (the learner learnt on while it ran) is refitted on
    /// the current log. The residual and the planner are rebuilt.
    pub fn adopt(&mut self, diagnosis: Diagnosis) -> Result<(), Error> {
        let noise = diagnosis.fitted_noise();
        let recommended = diagnosis.recommended_effects().to_vec();
        let mut opening_errors = Vec::new();
        // Which log it is of: its records as given (older diagnoses' JSON: the throws fitted).
        let of = if diagnosis.records > 0 {
            diagnosis.records
        } else {
            diagnosis.gap.throws
        };
        let effects = if of == self.log.len() || recommended.is_empty() {
            recommended
        } else {
            refit_warm(
                &self.log,
                self.base.forward_model(),
                &recommended,
                &noise,
                &self.config.diagnosis,
                &mut opening_errors,
                self.config.refit_iterations,
            )?
        };
        self.planner = self.rebuilt(&self.log, &effects)?;
        self.effects = effects;
        self.noise = Some(noise);
        self.opening_errors = opening_errors;
        self.diagnosed_at = of;
        self.diagnosis = Some(diagnosis);
        Ok(())
    }

    /// Sets the effects by hand (a lab that knows its robot's lag, say), with the noise to refit
    /// them under from now on; the next diagnosis may replace them. Effects that do not fit the
    /// robot and noise that is not finite and positive are refused.
    pub fn set_effects(
        &mut self,
        effects: Vec<Effect>,
        noise: NoiseParameters,
    ) -> Result<(), Error> {
        check_noise(&noise)?;
        self.planner = self.rebuilt(&self.log, &effects)?;
        self.effects = effects;
        self.noise = Some(noise);
        self.opening_errors.clear();
        Ok(())
    }

    /// The user's planner with `effects` added to its forward model, the residual fitted on
    /// `log` with that model (none below 3 throws), and its templates plus the logged throws.
    fn rebuilt(&self, log: &ThrowLog, effects: &[Effect]) -> Result<Planner, Error> {
        let base = &self.base;
        let mut planner = if effects.is_empty() {
            base.clone()
        } else {
            base.with_added_effects(effects)?
        };
        if log.len() >= 3 {
            let residual = ResidualCorrection::fit(
                log.entries(),
                planner.forward_model(),
                &self.config.residual,
            )?;
            planner.set_residual(Some(residual));
        }
        if self.config.templates {
            let mut templates = base.templates().clone();
            templates.extend_from_log(log);
            planner.set_templates(templates)?;
        }
        Ok(planner)
    }

    fn summary(&self, diagnosed: bool) -> OnlineUpdate {
        OnlineUpdate {
            throws: self.log.len(),
            diagnosed,
            effects: self.effects.iter().map(|e| e.name().to_string()).collect(),
            correction_form: self
                .planner
                .residual()
                .map_or(ResidualForm::None, ResidualCorrection::form),
        }
    }
}
