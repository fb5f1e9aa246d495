//! The learning curve: success rate and held-out error against the number of real throws, for
//! the paper's method and for learning from every throw.

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};
use throw_planner::{
    Correction, CorrectionConfig, Planner, ResidualCorrection, ResidualForm, RobustConfig,
    TemplateLibrary, ThrowLog,
};

use crate::campaign::{CampaignConfig, run_campaign, run_online_campaign, run_scored_campaign};
use crate::error::{Error, check_count, check_range};
use crate::experiment::{Bins, check_bin, draw_bins, miss_rms, random_target, rate, score};
use crate::robot::Robot;
use sim2real::{OnlineConfig, OnlineLearner};

/// The learning curve's settings; the evaluation's defaults are the paper's experiment's.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct CurveConfig {
    /// After how many real throws each method is evaluated, increasing, at most
    /// [`MAX_COUNT`](crate::MAX_COUNT). Default: 0, 4, 8, 12,
    /// 17, 25, 35, 50.
    pub checkpoints: Vec<usize>,
    /// Evaluation bins, at random places over the operating range, the same at every checkpoint
    /// and for both methods, 1 to [`MAX_COUNT`](crate::MAX_COUNT). Default: 5.
    pub targets: usize,
    /// Throws of each evaluation plan, 1 to [`MAX_COUNT`](crate::MAX_COUNT). Default: 10.
    pub throws_per_target: usize,
    /// The bin's inner radius \[m\]. Default: 0.14 (the paper's).
    pub bin_radius: f64,
    /// The ball's radius \[m\]. Default: 0.0335.
    pub ball_radius: f64,
    /// How far from its target a plan the planner cannot reach may land and still be thrown
    /// \[m\] (as in [`crate::ExperimentConfig::accept_within`]). Default: 1.
    pub accept_within: f64,
    /// The paper's correction. Default: [`CorrectionConfig::paper`].
    pub correction: CorrectionConfig,
    /// How the online learner learns. Default: [`OnlineConfig::default`].
    pub online: OnlineConfig,
    /// The jitter the online method's plans forgive. Default: [`RobustConfig::default`] (14 ms).
    pub robust: RobustConfig,
}

impl Default for CurveConfig {
    fn default() -> Self {
        CurveConfig {
            checkpoints: vec![0, 4, 8, 12, 17, 25, 35, 50],
            targets: 5,
            throws_per_target: 10,
            bin_radius: 0.14,
            ball_radius: 0.0335,
            accept_within: 1.0,
            correction: CorrectionConfig::paper(),
            online: OnlineConfig::default(),
            robust: RobustConfig::default(),
        }
    }
}

impl CurveConfig {
    /// Checks every setting.
    pub fn validate(&self) -> Result<(), Error> {
        if self.checkpoints.is_empty() || self.targets == 0 || self.throws_per_target == 0 {
            return Err(Error::NoTargets {
                what: "learning curve (checkpoints, targets or throws)",
            });
        }
        if self.checkpoints.windows(2).any(|w| w[0] >= w[1]) {
            return Err(Error::InvalidSetting {
                what: "checkpoints",
                value: f64::NAN,
                reason: "must increase",
            });
        }
        check_count("checkpoints", self.checkpoints.last().copied().unwrap_or(0))?;
        check_count("targets", self.targets)?;
        check_count("throws_per_target", self.throws_per_target)?;
        check_bin(self.bin_radius, self.ball_radius)?;
        check_range(
            "accept_within",
            self.accept_within,
            (0.0, 1.0),
            "must be in [0, 1] m",
        )?;
        Ok(self.online.validate()?)
    }
}

/// One method after a number of real throws.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct CurvePoint {
    /// Real throws learnt from.
    pub throws: usize,
    /// Hits over evaluation throws.
    pub success_rate: f64,
    /// RMS distance of the evaluation throws' true landings from their bins \[m\].
    pub miss_rms: f64,
    /// The effects added to the forward model (the online method's; empty for the paper's).
    pub effects: Vec<String>,
    /// The correction in use: `none`, `network`, or the residual's `offset` / `linear`.
    pub correction: String,
}

/// Both methods' curves on one virtual robot and one seed.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct LearningCurve {
    /// The virtual robot's preset (or a name for its truth).
    pub preset: String,
    /// The paper's method: the training throws planned with the uncorrected model, then its
    /// network `n(g)` trained on them and a template library grown from them (§7.3).
    pub paper: Vec<CurvePoint>,
    /// Ours: every throw planned to forgive the hand's jitter with what the throws before it
    /// taught ([`OnlineLearner`]: effects diagnosed and refitted, the residual, the templates).
    pub online: Vec<CurvePoint>,
}

/// Measures the learning curve of both methods on `robot`, starting from `planner` (the
/// user's forward model, uncorrected), all randomness from `rng`.
///
/// Both methods throw at the same random training targets over the operating range, with the
/// same noise draws; after each checkpoint's number of throws each is evaluated as in the
/// paper's experiment (§7.4) — the same `targets` bins located by the vision system, each
/// planned once and thrown `throws_per_target` times with the same noise draws at every
/// checkpoint — and the evaluation throws teach neither method. The paper's method below the
/// throws its network needs plans uncorrected.
pub fn learning_curve<B: Robot + ?Sized, R: Rng + ?Sized>(
    preset: &str,
    planner: &Planner,
    robot: &B,
    config: &CurveConfig,
    rng: &mut R,
) -> Result<LearningCurve, Error> {
    config.validate()?;
    let most = config.checkpoints.last().copied().unwrap_or(0);
    let training: Vec<[f64; 2]> = (0..most).map(|_| random_target(planner, rng)).collect();
    let Bins {
        centres: bins,
        located: measured,
    } = draw_bins(planner, robot, config.targets, rng)?;
    let (train_seed, eval_seed): (u64, u64) = (rng.random(), rng.random());
    let once = CampaignConfig {
        repeats: 1,
        accept_within: config.accept_within,
        ..CampaignConfig::default()
    };
    let radius = config.bin_radius - config.ball_radius;
    let evaluate = |p: &Planner, throws: usize, effects: Vec<String>, correction: String| {
        let repeated = CampaignConfig {
            repeats: config.throws_per_target,
            ..once
        };
        let mut eval_rng = ChaCha8Rng::seed_from_u64(eval_seed);
        let mut scratch = ThrowLog::new();
        // A bin a method's planner cannot reach is thrown at with its closest plan: it misses.
        let c = run_scored_campaign(p, robot, &measured, &repeated, &mut scratch, &mut eval_rng)?;
        let results = score(&c, &bins, &measured, radius);
        Ok::<_, Error>(CurvePoint {
            throws,
            success_rate: rate(&results),
            miss_rms: miss_rms(&results),
            effects,
            correction,
        })
    };

    // The paper's: uncorrected throws of the paper's planner (the first throw that hits, whatever
    // the planner given does by default), the network trained on each prefix.
    let planner = &planner.clone().with_robust(None)?;
    let mut log = ThrowLog::new();
    let mut train_rng = ChaCha8Rng::seed_from_u64(train_seed);
    run_campaign(planner, robot, &training, &once, &mut log, &mut train_rng)?;
    let mut paper = Vec::with_capacity(config.checkpoints.len());
    for &n in &config.checkpoints {
        let mut prefix = ThrowLog::new();
        for e in &log.entries()[..n] {
            prefix.push(e.clone())?;
        }
        let mut net_rng = ChaCha8Rng::seed_from_u64(train_seed ^ n as u64);
        let point = match Correction::train(prefix.entries(), &config.correction, &mut net_rng) {
            Ok(c) => {
                let p = planner
                    .clone()
                    .with_correction(c)
                    .with_templates(TemplateLibrary::from_log(&prefix))?;
                evaluate(&p, n, Vec::new(), "network".into())?
            }
            // Too few throws for the network: the paper's planner has nothing to correct with.
            Err(throw_planner::DataError::NotEnoughData { .. }) => {
                evaluate(planner, n, Vec::new(), "none".into())?
            }
            Err(e) => return Err(e.into()),
        };
        paper.push(point);
    }

    // Ours: each throw planned with what the ones before it taught.
    let robust = planner.clone().with_robust(Some(config.robust.clone()))?;
    let mut learner = OnlineLearner::new(robust, config.online.clone())?;
    let mut train_rng = ChaCha8Rng::seed_from_u64(train_seed);
    let mut online = Vec::with_capacity(config.checkpoints.len());
    let mut thrown = 0;
    for &n in &config.checkpoints {
        run_online_campaign(
            &mut learner,
            robot,
            &training[thrown..n],
            &once,
            &mut ThrowLog::new(),
            &mut train_rng,
        )?;
        thrown = n;
        let effects = learner
            .effects()
            .iter()
            .map(|e| e.name().to_string())
            .collect();
        let correction = learner
            .planner()
            .residual()
            .map_or(ResidualForm::None, ResidualCorrection::form);
        online.push(evaluate(
            learner.planner(),
            n,
            effects,
            correction.name().to_string(),
        )?);
    }
    Ok(LearningCurve {
        preset: preset.to_string(),
        paper,
        online,
    })
}
