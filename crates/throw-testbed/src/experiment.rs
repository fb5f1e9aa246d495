//! The paper's experiment (§7.3-7.4, Table 1) on a virtual robot: 17 training throws over the
//! operating range, the correction trained on them, then 5 bins × 10 throws with the corrected
//! and with the uncorrected planner, scored in the paper's bin, beside the noise ceiling.

use rand::Rng;
use serde::{Deserialize, Serialize};
use throw_planner::{
    Correction, CorrectionConfig, Planner, ResidualConfig, ResidualCorrection, RobustConfig,
    TemplateLibrary, ThrowLog, ThrowPlan,
};

use sim2real::{DiagnosisConfig, diagnose};

use crate::campaign::{
    CampaignConfig, CampaignTarget, run_campaign, run_online_campaign, run_scored_campaign,
};
use crate::error::{Error, check_count, check_range};
use crate::robot::Robot;
use sim2real::{OnlineConfig, OnlineLearner};

/// How the experiment corrects the forward model after the training throws.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum CorrectionMethod {
    /// The paper's: the network `n(g)` trained as [`ExperimentConfig::correction`] says.
    #[default]
    Paper,
    /// A residual on features of the throw, chosen by leave-one-out error among no correction,
    /// an offset and ridge fits ([`ResidualCorrection`]).
    Residual,
    /// The diagnosis's effect (when it identifies one, or names a confounded set: the best of
    /// it) added to the forward model, then the residual on top of that.
    Effects,
    /// [`Self::Effects`], planning throws that forgive the hand's opening-time jitter
    /// ([`throw_planner::RobustConfig`] with the paper's 14 ms).
    Robust,
    /// [`Self::Robust`], learning from every training throw as it is thrown
    /// ([`OnlineLearner`]): each is planned with what the throws before it taught (the effects
    /// diagnosed and refitted, the residual, the templates), so the training throws land nearer
    /// their targets and teach the correction where it is used. The evaluation throws are
    /// planned with what the training throws taught and do not teach it (the other methods'
    /// protocol; [`crate::learning_curve`] follows it throw by throw).
    Online,
}

impl CorrectionMethod {
    /// The method's name, as the example's `--method` takes it.
    pub fn name(self) -> &'static str {
        match self {
            CorrectionMethod::Paper => "paper",
            CorrectionMethod::Residual => "residual",
            CorrectionMethod::Effects => "effects",
            CorrectionMethod::Robust => "robust",
            CorrectionMethod::Online => "online",
        }
    }
}

/// The experiment's settings; the defaults are the paper's.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ExperimentConfig {
    /// Training throws, each at its own random target over the operating range, 2 to
    /// [`MAX_COUNT`](crate::MAX_COUNT). Default: 17 (§7.3).
    pub training_throws: usize,
    /// Evaluation bins, at random positions over the operating range, 1 to
    /// [`MAX_COUNT`](crate::MAX_COUNT). Default: 5 (§7.4).
    pub targets: usize,
    /// Throws of each evaluation plan, 1 to [`MAX_COUNT`](crate::MAX_COUNT). Default: 10
    /// (§7.4).
    pub throws_per_target: usize,
    /// The bin's inner radius \[m\]. Default: 0.14 (Ø 28 cm, §7.4).
    pub bin_radius: f64,
    /// The ball's radius \[m\]: a hit is the ball's centre within `bin_radius − ball_radius` of
    /// the bin's centre where it crosses the rim's plane. Default: 0.0335 (a tennis ball).
    pub ball_radius: f64,
    /// Monte-Carlo throws per evaluation plan for the noise ceiling, 1 to
    /// [`MAX_COUNT`](crate::MAX_COUNT). Default: 1000.
    pub ceiling_samples: usize,
    /// How the correction is trained. Default: the paper's form ([`CorrectionConfig::paper`]).
    pub correction: CorrectionConfig,
    /// Which correction: the paper's network, the residual, or the identified effect plus the
    /// residual. Default: the paper's.
    pub method: CorrectionMethod,
    /// Grow a template library from the training log and start plans from it (§6).
    /// Default: true.
    pub templates: bool,
    /// How far from its target a plan may land when the planner cannot reach it within its
    /// tolerance \[m\] ([`CampaignConfig::accept_within`]). Default: 1 — the closest plan is
    /// thrown whatever it aims at, as the paper's experiment would have to: its correction's tanh
    /// outputs cannot reach beyond the training throws' landings, so bins past them are out of
    /// the corrected planner's reach (`TargetResult::plan_miss` shows by how much).
    pub accept_within: f64,
}

impl Default for ExperimentConfig {
    fn default() -> Self {
        ExperimentConfig {
            training_throws: 17,
            targets: 5,
            throws_per_target: 10,
            bin_radius: 0.14,
            ball_radius: 0.0335,
            ceiling_samples: 1000,
            correction: CorrectionConfig::paper(),
            method: CorrectionMethod::Paper,
            templates: true,
            accept_within: 1.0,
        }
    }
}

impl ExperimentConfig {
    /// Checks every setting.
    pub fn validate(&self) -> Result<(), Error> {
        if self.training_throws < 2 {
            return Err(Error::InvalidSetting {
                what: "training_throws",
                value: self.training_throws as f64,
                reason: "a correction needs at least 2 throws",
            });
        }
        if self.targets == 0 || self.throws_per_target == 0 {
            return Err(Error::NoTargets {
                what: "experiment evaluation",
            });
        }
        check_count("training_throws", self.training_throws)?;
        check_count("targets", self.targets)?;
        check_count("throws_per_target", self.throws_per_target)?;
        check_count("ceiling_samples", self.ceiling_samples)?;
        check_bin(self.bin_radius, self.ball_radius)?;
        if self.ceiling_samples == 0 {
            return Err(Error::InvalidSetting {
                what: "ceiling_samples",
                value: 0.0,
                reason: "must be > 0",
            });
        }
        Ok(())
    }

    /// The largest distance of the ball's centre from the bin's centre that is a hit \[m\].
    pub fn hit_radius(&self) -> f64 {
        self.bin_radius - self.ball_radius
    }
}

/// Checks a bin's and a ball's radius \[m\].
pub(crate) fn check_bin(bin_radius: f64, ball_radius: f64) -> Result<(), Error> {
    check_range(
        "bin_radius",
        bin_radius,
        (1e-3, 10.0),
        "must be in [0.001, 10] m",
    )?;
    check_range(
        "ball_radius",
        ball_radius,
        (0.0, bin_radius * (1.0 - 1e-9)),
        "must be ≥ 0 and smaller than the bin's radius",
    )
}

/// One evaluation bin: Table 1's columns.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct TargetResult {
    /// The bin's true centre \[m\].
    pub target: [f64; 2],
    /// Where the vision system located it: the planner's target \[m\].
    pub measured_target: [f64; 2],
    /// How far the plan's own (corrected) landing was from that target \[m\]: within the
    /// planner's tolerance, unless it could not reach it.
    pub plan_miss: f64,
    /// The mean of the throws' true landings \[m\].
    pub mean_landing: [f64; 2],
    /// Their scatter: the RMS distance from their mean \[m\].
    pub spread: f64,
    /// Throws whose ball went into the bin.
    pub hits: usize,
    /// Throws.
    pub throws: usize,
    /// Every throw's true landing \[m\].
    pub landings: Vec<[f64; 2]>,
}

/// What the experiment measured.
#[derive(Clone, Debug, Serialize)]
pub struct ExperimentReport {
    /// The virtual robot's preset (or a name for its truth).
    pub preset: String,
    /// RMS of `|measured − predicted|` over the training throws \[m\] (the paper: 0.388).
    pub training_rms_before: f64,
    /// The correction's training RMS \[m\] (the paper: 0.088).
    pub training_rms_after: f64,
    /// The correction's leave-one-out RMS \[m\] (`None` when the correction's settings skip it).
    pub loo_rms: Option<f64>,
    /// Hits over throws with the corrected planner (the paper: 0.46).
    pub success_rate: f64,
    /// Hits over throws with the uncorrected planner.
    pub success_rate_uncorrected: f64,
    /// The probability of a hit of a perfect plan, with only the throw-to-throw noise left
    /// (Monte-Carlo, averaged over the evaluation plans).
    pub noise_ceiling: f64,
    /// Per bin, with the corrected planner.
    pub targets: Vec<TargetResult>,
    /// Per bin, with the uncorrected planner.
    pub targets_uncorrected: Vec<TargetResult>,
    /// The mean spread of the repeated throws of one plan \[m\] (the paper: 0.08).
    pub repeat_spread: f64,
    /// The training log.
    #[serde(skip)]
    pub training_log: ThrowLog,
    /// The trained correction.
    #[serde(skip)]
    pub correction: Correction,
    /// The corrected planner's plans, one per bin.
    #[serde(skip)]
    pub plans: Vec<ThrowPlan>,
    /// The correction method ([`CorrectionMethod::name`]).
    pub method: String,
    /// What the method chose: the effects added to the forward model (empty for none) …
    pub effects_added: Vec<String>,
    /// … and the correction's form (`network`, `none`, `offset` or `linear`).
    pub correction_form: String,
    /// The held-out error: RMS distance of the evaluation throws' true landings from their
    /// bins' centres, with the corrected planner \[m\].
    pub miss_rms: f64,
    /// The same with the uncorrected planner \[m\].
    pub miss_rms_uncorrected: f64,
}

/// A point uniformly inside where the planner takes targets: its reachable region when one is
/// set (drawn in the region's bounding box until one falls inside), else its operating range.
pub(crate) fn random_target<R: Rng + ?Sized>(planner: &Planner, rng: &mut R) -> [f64; 2] {
    let (lo, hi) = match &planner.config().region {
        Some(region) => region.bounds(),
        None => {
            let r = planner.config().range;
            ([r.x[0], r.y[0]], [r.x[1], r.y[1]])
        }
    };
    let mut draw = || {
        [
            lo[0] + (hi[0] - lo[0]) * rng.random::<f64>(),
            lo[1] + (hi[1] - lo[1]) * rng.random::<f64>(),
        ]
    };
    let Some(region) = &planner.config().region else {
        return draw();
    };
    // A valid region covers a positive share of its box: rejection ends; the cap only guards
    // against a sliver of a region (its last draw is then its nearest point).
    let mut p = draw();
    for _ in 0..10_000 {
        if region.contains(p) {
            return p;
        }
        p = draw();
    }
    region.nearest(p)
}

/// True when the planner takes `p` as a target (inside its region, or its operating range).
pub(crate) fn in_operating_area(planner: &Planner, p: [f64; 2]) -> bool {
    match &planner.config().region {
        Some(region) => region.contains(p),
        None => planner.config().range.contains(p[0], p[1]),
    }
}

/// The share of `deviations` within `radius` of zero.
pub fn hit_fraction(deviations: &[[f64; 2]], radius: f64) -> f64 {
    if deviations.is_empty() {
        return 0.0;
    }
    let hits = deviations
        .iter()
        .filter(|d| d[0].hypot(d[1]) <= radius)
        .count();
    hits as f64 / deviations.len() as f64
}

/// The noise ceiling of a plan: the Monte-Carlo probability that a throw of `plan` lands within
/// `radius` of where it lands without noise (a perfect plan's hit probability), over `samples`
/// throws.
pub fn noise_ceiling<B: Robot + ?Sized, R: Rng + ?Sized>(
    robot: &B,
    plan: &ThrowPlan,
    radius: f64,
    samples: usize,
    rng: &mut R,
) -> Result<f64, Error> {
    let aim = robot.execute_noise_free(&plan.configuration)?.true_landing;
    let mut deviations = Vec::with_capacity(samples);
    for _ in 0..samples {
        let t = robot.execute(&plan.configuration, &mut &mut *rng)?;
        deviations.push([t.true_landing[0] - aim[0], t.true_landing[1] - aim[1]]);
    }
    Ok(hit_fraction(&deviations, radius))
}

pub(crate) fn score(
    campaign: &[CampaignTarget],
    bins: &[[f64; 2]],
    measured: &[[f64; 2]],
    radius: f64,
) -> Vec<TargetResult> {
    campaign
        .iter()
        .zip(bins.iter().zip(measured))
        .map(|(c, (&bin, &seen))| {
            let landings: Vec<[f64; 2]> = c.throws.iter().map(|t| t.true_landing).collect();
            let n = landings.len() as f64;
            let mean = [
                landings.iter().map(|l| l[0]).sum::<f64>() / n,
                landings.iter().map(|l| l[1]).sum::<f64>() / n,
            ];
            let spread = (landings
                .iter()
                .map(|l| (l[0] - mean[0]).powi(2) + (l[1] - mean[1]).powi(2))
                .sum::<f64>()
                / n)
                .sqrt();
            let hits = landings
                .iter()
                .filter(|l| (l[0] - bin[0]).hypot(l[1] - bin[1]) <= radius)
                .count();
            TargetResult {
                target: bin,
                measured_target: seen,
                plan_miss: c.plan_miss,
                mean_landing: mean,
                spread,
                hits,
                throws: landings.len(),
                landings,
            }
        })
        .collect()
}

/// RMS distance of every throw's true landing from its bin's centre.
pub(crate) fn miss_rms(results: &[TargetResult]) -> f64 {
    let (mut sum, mut n) = (0.0, 0usize);
    for r in results {
        for l in &r.landings {
            sum += (l[0] - r.target[0]).powi(2) + (l[1] - r.target[1]).powi(2);
            n += 1;
        }
    }
    (sum / n.max(1) as f64).sqrt()
}

pub(crate) fn rate(results: &[TargetResult]) -> f64 {
    let hits: usize = results.iter().map(|r| r.hits).sum();
    let throws: usize = results.iter().map(|r| r.throws).sum();
    hits as f64 / throws as f64
}

/// Evaluation bins: their true centres and where the vision system located them.
pub(crate) struct Bins {
    pub(crate) centres: Vec<[f64; 2]>,
    pub(crate) located: Vec<[f64; 2]>,
}

/// `count` bins at random places over the operating range and where the robot's vision system
/// locates each (its bias and its landing noise); a bin located outside the range is drawn
/// again, as an experimenter would move a bin the planner refuses.
pub(crate) fn draw_bins<B: Robot + ?Sized, R: Rng + ?Sized>(
    planner: &Planner,
    robot: &B,
    count: usize,
    rng: &mut R,
) -> Result<Bins, Error> {
    let (mut bins, mut measured) = (Vec::new(), Vec::new());
    for _ in 0..1000 * count {
        if bins.len() == count {
            break;
        }
        let b = random_target(planner, rng);
        let m = robot.locate(b, &mut &mut *rng)?;
        if in_operating_area(planner, m) {
            bins.push(b);
            measured.push(m);
        }
    }
    if bins.len() < count {
        return Err(Error::InvalidSetting {
            what: "operating range",
            value: bins.len() as f64,
            reason: "the vision system locates almost no bin of the range inside it",
        });
    }
    Ok(Bins {
        centres: bins,
        located: measured,
    })
}

/// Runs the paper's experiment with `planner` (the user's forward model, uncorrected, no
/// templates) on `robot`, all randomness from `rng`.
///
/// 1. Training: `training_throws` random targets over the operating range, each planned and
///    thrown once, logged.
/// 2. The correction is trained on the log (`config.correction`, the paper's form by default),
///    and, with `config.templates`, a template library grown from it (§6).
/// 3. Evaluation: `targets` random bins; the vision system locates each (the truth's measuring
///    stage plus its landing noise) and the planner aims at that; every plan is thrown
///    `throws_per_target` times, with the corrected and with the uncorrected planner. A hit is a
///    true landing within [`ExperimentConfig::hit_radius`] of the bin's true centre.
/// 4. The noise ceiling of each corrected plan ([`noise_ceiling`]), averaged.
pub fn run_paper_experiment<B: Robot + ?Sized, R: Rng + ?Sized>(
    preset: &str,
    planner: &Planner,
    robot: &B,
    config: &ExperimentConfig,
    rng: &mut R,
) -> Result<ExperimentReport, Error> {
    config.validate()?;
    let training: Vec<[f64; 2]> = (0..config.training_throws)
        .map(|_| random_target(planner, rng))
        .collect();
    let once = CampaignConfig {
        repeats: 1,
        accept_within: config.accept_within,
        ..CampaignConfig::default()
    };
    let repeated = CampaignConfig {
        repeats: config.throws_per_target,
        ..once
    };
    let mut log = ThrowLog::new();
    // The robust methods throw their training throws as they will throw the bins, so that the
    // residual is learnt where it is used (robust throws release differently).
    let robust = matches!(
        config.method,
        CorrectionMethod::Robust | CorrectionMethod::Online
    )
    .then(RobustConfig::default);
    // Every method plans as it is named, whatever the planner given does by default: the
    // others with the paper's planner (the first throw that hits).
    let trainer = planner.clone().with_robust(robust.clone())?;
    let mut learner = None;
    if config.method == CorrectionMethod::Online {
        let online = OnlineConfig {
            templates: config.templates,
            ..OnlineConfig::default()
        };
        let mut l = OnlineLearner::new(trainer.clone(), online)?;
        run_online_campaign(&mut l, robot, &training, &once, &mut log, rng)?;
        learner = Some(l);
    } else {
        run_campaign(&trainer, robot, &training, &once, &mut log, rng)?;
    }
    // The paper's network is trained for every method (the report's training figures); the
    // other methods plan through their own correction.
    let correction = Correction::train(log.entries(), &config.correction, rng)?;
    let report = correction.report().cloned().ok_or(Error::InvalidSetting {
        what: "correction report",
        value: f64::NAN,
        reason: "a freshly trained correction has one",
    })?;
    let (mut corrected, effects_added, form, train_rms, loo_rms) = match (config.method, learner) {
        (_, Some(l)) => {
            let (form, train_rms, loo) = match l.planner().residual() {
                Some(r) => residual_summary(r)?,
                None => ("none".to_string(), report.uncorrected_rms, None),
            };
            let added = l.effects().iter().map(|e| e.name().to_string()).collect();
            (l.planner().clone(), added, form, train_rms, loo)
        }
        (CorrectionMethod::Paper, None) => (
            trainer.clone().with_correction(correction.clone()),
            Vec::new(),
            "network".to_string(),
            report.train_rms,
            report.leave_one_out_rms,
        ),
        (_, None) => {
            let (base, added) = if config.method == CorrectionMethod::Residual {
                (trainer.clone(), Vec::new())
            } else {
                with_diagnosed_effects(planner, &log, robust.clone())?
            };
            let r = ResidualCorrection::fit(
                log.entries(),
                base.forward_model(),
                &ResidualConfig::default(),
            )?;
            let (form, train_rms, loo) = residual_summary(&r)?;
            (base.with_residual(r), added, form, train_rms, loo)
        }
    };
    if config.templates && config.method != CorrectionMethod::Online {
        corrected = corrected.with_templates(TemplateLibrary::from_log(&log))?;
    }
    let Bins {
        centres: bins,
        located: measured,
    } = draw_bins(planner, robot, config.targets, rng)?;
    let radius = config.hit_radius();
    let mut scratch = ThrowLog::new();
    // A bin a method's planner cannot reach is thrown at with its closest plan: it misses.
    let with = run_scored_campaign(&corrected, robot, &measured, &repeated, &mut scratch, rng)?;
    // The baseline is the paper's planner without a correction, for every method.
    let nominal = planner.clone().with_robust(None)?;
    let without = run_scored_campaign(&nominal, robot, &measured, &repeated, &mut scratch, rng)?;
    let mut ceiling = 0.0;
    for c in &with {
        ceiling += noise_ceiling(robot, &c.plan, radius, config.ceiling_samples, rng)?;
    }
    let targets = score(&with, &bins, &measured, radius);
    let targets_uncorrected = score(&without, &bins, &measured, radius);
    let repeat_spread = targets
        .iter()
        .chain(&targets_uncorrected)
        .map(|t| t.spread)
        .sum::<f64>()
        / (2 * targets.len()) as f64;
    Ok(ExperimentReport {
        preset: preset.to_string(),
        training_rms_before: report.uncorrected_rms,
        training_rms_after: train_rms,
        loo_rms,
        success_rate: rate(&targets),
        success_rate_uncorrected: rate(&targets_uncorrected),
        miss_rms: miss_rms(&targets),
        miss_rms_uncorrected: miss_rms(&targets_uncorrected),
        noise_ceiling: ceiling / with.len() as f64,
        targets,
        targets_uncorrected,
        repeat_spread,
        training_log: log,
        correction,
        plans: with.into_iter().map(|c| c.plan).collect(),
        method: config.method.name().to_string(),
        effects_added,
        correction_form: form,
    })
}

/// A fitted residual's form (`none`, `offset`, `linear`), training and leave-one-out RMS.
fn residual_summary(residual: &ResidualCorrection) -> Result<(String, f64, Option<f64>), Error> {
    let chosen = *residual
        .report()
        .ok_or(Error::InvalidSetting {
            what: "residual report",
            value: f64::NAN,
            reason: "a fitted residual has one",
        })?
        .chosen();
    Ok((
        chosen.form.name().to_string(),
        chosen.train_rms,
        Some(chosen.leave_one_out_rms),
    ))
}

/// `planner` with the effects the diagnosis of `log` finds added to its forward model (none when
/// its verdict is `none` or `unexplained`), and their names; planning robustly with `robust`.
fn with_diagnosed_effects(
    planner: &Planner,
    log: &ThrowLog,
    robust: Option<RobustConfig>,
) -> Result<(Planner, Vec<String>), Error> {
    let fm = planner.forward_model();
    let d = diagnose(log, None, fm, &DiagnosisConfig::default())?;
    let fitted = d.recommended_effects();
    let p = planner.with_added_effects(fitted)?.with_robust(robust)?;
    Ok((p, fitted.iter().map(|e| e.name().to_string()).collect()))
}
