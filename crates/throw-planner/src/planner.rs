//! The planner: target → throw configuration by CMA-ES over the flat encoding (§4, Eq. 8-10),
//! through the learned correction when there is one (Eq. 12), from the nearest template (§6).

use ballistic_fwd::{
    Effect, Encoding, EncodingConfig, ForwardData, ForwardModel, ForwardModelConfig, Prediction,
    ThrowConfiguration,
};
use bezier_traj::{JointMotion, Samples};
use cmaes::{BoundHandling, Bounds, Cmaes, CmaesConfig, StopConfig};
use kinematics::Model;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rprop_mlp::MlpData;

use crate::config::{PlannerConfig, RobustConfig, SearchConfig, matches};
use crate::correction::{Correction, distance2};
use crate::error::PlanError;
use crate::keep_out::{Clearance, KeepOut, KeepOutData};
use crate::plan::{Feasibility, JointMargins, Start, ThrowPlan, relative};
use crate::residual::ResidualCorrection;
use crate::templates::TemplateLibrary;

mod robust;

/// Objective value of a candidate whose throw cannot be predicted (the hand never moves forward,
/// the ball never comes down, a curve cannot be built): larger than any squared miss on a floor
/// \[m²\], plus the candidate's penalty so that CMA-ES is still led back to valid throws.
const FAILED_THROW: f64 = 1e4;

/// Weight of the squared distance from the target in the jitter-robust search: a 1 mm miss
/// costs as much as a jitter spread of 1 cm, so that candidates stay on the target.
const ON_TARGET_WEIGHT: f64 = 100.0;

/// Distance from the target \[m\] within which the nominal search hands a feasible candidate
/// to the jitter-robust search, which pulls it onto the target (`Planner::land`) instead of
/// waiting for the nominal search to come within the tolerance.
const HANDOVER: f64 = 0.1;

/// Step-size scale for a parameter whose valid range is unbounded (a continuous joint) \[rad\].
const UNBOUNDED_WIDTH: f64 = std::f64::consts::TAU;

/// Plans throws for one robot, one forward model and one family of throw configurations (that of
/// the source configuration: which joints are active, aiming or fixed).
///
/// Immutable once built: [`Self::plan`] takes `&self`, so one planner serves many targets (and
/// threads). A plan depends only on the target, the planner's settings (its seed included), the
/// correction and the template library, never on earlier plans.
#[derive(Clone, Debug)]
pub struct Planner {
    forward: ForwardModel,
    encoding: Encoding,
    source: ThrowConfiguration,
    source_x: Vec<f64>,
    config: PlannerConfig,
    correction: Option<Correction>,
    residual: Option<ResidualCorrection>,
    templates: TemplateLibrary,
    /// The encoding's box, and each coordinate's step-size scale.
    lower: Vec<f64>,
    upper: Vec<f64>,
    scale: Vec<f64>,
    /// Which coordinates CMA-ES varies from the source and from a template.
    free: Vec<bool>,
    template_free: Vec<bool>,
    /// What the arm keeps clear of (`None`: nothing).
    keep_out: Option<KeepOut>,
}

/// Old name of [`PlannerData`].
#[deprecated(
    since = "0.1.0",
    note = "renamed to `PlannerData` (one name for every Data)"
)]
pub type Scratch = PlannerData;

/// Scratch space for [`Planner::objective`]: one per thread ([`Planner::make_data`]).
#[derive(Clone, Debug)]
pub struct PlannerData {
    data: ForwardData,
    ws: Option<MlpData>,
    keep_out: Option<KeepOutData>,
}

/// What the Eq. 10 objective found for one parameter vector.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Score {
    /// The objective `|n(g(c)) − d|² + penalty(c)` \[m²\]; `10⁴ + penalty` for a throw the
    /// model cannot follow to the bin's plane.
    pub f: f64,
    /// Squared distance of the corrected landing to the target \[m²\] (∞ when not predicted).
    pub miss2: f64,
    /// The Eq. 10 penalty.
    pub penalty: f64,
    /// The corrected landing \[m\] (NaN when not predicted).
    pub landing: [f64; 2],
}

/// The coordinates matched by `patterns` (all when empty). Every pattern the caller chose must
/// match one; the default patterns (`defaults`) adapt to the family: one that matches nothing
/// (`"*.angle"` for a throw without an aiming joint) is left out.
fn free_mask(
    what: &'static str,
    patterns: &[String],
    defaults: &[String],
    names: &[&str],
) -> Result<Vec<bool>, PlanError> {
    if patterns.is_empty() {
        return Ok(vec![true; names.len()]);
    }
    let chosen = patterns != defaults;
    for pattern in patterns {
        if chosen && !names.iter().any(|n| matches(pattern, n)) {
            return Err(PlanError::InvalidConfig {
                what,
                reason: format!("{pattern:?} matches no parameter of the encoding"),
            });
        }
    }
    Ok(names
        .iter()
        .map(|n| patterns.iter().any(|p| matches(p, n)))
        .collect())
}

/// Clamps every entry of `x` into `[lower, upper]`.
fn clamp_into(x: &mut [f64], lower: &[f64], upper: &[f64]) {
    for ((v, &lo), &hi) in x.iter_mut().zip(lower).zip(upper) {
        *v = v.clamp(lo, hi);
    }
}

impl Planner {
    /// A planner for the chain `model` (tool frame at the ball's centre), with the forward model
    /// settings `forward` (its bin height is replaced by `config.bin_height`), the source
    /// configuration `source` (the start when no template is nearer) and `config`.
    pub fn new(
        model: Model,
        forward: ForwardModelConfig,
        source: ThrowConfiguration,
        config: PlannerConfig,
    ) -> Result<Planner, PlanError> {
        config.validate()?;
        let forward = ForwardModel::new(
            model,
            ForwardModelConfig {
                bin_height: config.bin_height,
                ..forward
            },
        )?;
        let encoding = Encoding::new(forward.model(), &source, &config.encoding)?;
        let mut source_x = encoding.encode(&source)?;
        let (lower, upper) = (encoding.lower_bounds(), encoding.upper_bounds());
        // The source must lie within the joint and timing limits; within the position margin of
        // a limit it is moved inside the margin (the margin is the planner's choice, not the
        // source's fault).
        let strict = Encoding::new(
            forward.model(),
            &source,
            &EncodingConfig {
                position_margin: 0.0,
                ..config.encoding.clone()
            },
        )?;
        let (strict_lower, strict_upper) = (strict.lower_bounds(), strict.upper_bounds());
        let scale = lower
            .iter()
            .zip(&upper)
            .map(|(&lo, &hi)| {
                let w = hi - lo;
                if w.is_finite() && w > 0.0 {
                    w
                } else {
                    UNBOUNDED_WIDTH
                }
            })
            .collect();
        let names: Vec<&str> = encoding
            .parameters()
            .iter()
            .map(|p| p.name.as_str())
            .collect();
        // The search starts at the source: it must lie in the box the search keeps to.
        for (((name, &v), &lo), &hi) in names
            .iter()
            .zip(&source_x)
            .zip(&strict_lower)
            .zip(&strict_upper)
        {
            if !(lo..=hi).contains(&v) {
                return Err(PlanError::InvalidConfig {
                    what: "source",
                    reason: format!(
                        "{name} = {v} is outside its search bounds [{lo}, {hi}] (joint or timing limits)"
                    ),
                });
            }
        }
        clamp_into(&mut source_x, &lower, &upper);
        let defaults = SearchConfig::default();
        let free = free_mask("search.free", &config.search.free, &defaults.free, &names)?;
        let template_free = free_mask(
            "search.template_free",
            &config.search.template_free,
            &defaults.template_free,
            &names,
        )?;
        let keep_out = KeepOut::new(forward.model(), &config.keep_out)?;
        // The arm stands at the source's start before it throws: that pose must keep clear.
        if let Some(k) = &keep_out {
            let trajectory = source.trajectory()?;
            let start = k.at_start(
                forward.model(),
                &mut k.make_data(forward.model()),
                trajectory.joints(),
            )?;
            if !start.is_clear() {
                return Err(PlanError::KeepOut {
                    what: "source configuration",
                    clearance: start,
                });
            }
        }
        Ok(Planner {
            forward,
            encoding,
            source,
            source_x,
            config,
            correction: None,
            residual: None,
            templates: TemplateLibrary::new(),
            lower,
            upper,
            scale,
            free,
            template_free,
            keep_out,
        })
    }

    /// Plans through a learned correction from now on: the planner solves `n(g(c)) = d`.
    /// Replaces a residual correction ([`Self::with_residual`]).
    pub fn with_correction(mut self, correction: Correction) -> Planner {
        self.set_correction(Some(correction));
        self
    }

    /// Replaces (or with `None` removes) the correction.
    pub fn set_correction(&mut self, correction: Option<Correction>) {
        if correction.is_some() {
            self.residual = None;
        }
        self.correction = correction;
    }

    /// Plans through a residual correction on the throw's features from now on (fitted with
    /// this planner's forward model): the planner solves `g(c) + r(c) = d`. Replaces a
    /// network correction ([`Self::with_correction`]).
    pub fn with_residual(mut self, residual: ResidualCorrection) -> Planner {
        self.set_residual(Some(residual));
        self
    }

    /// Replaces (or with `None` removes) the residual correction.
    pub fn set_residual(&mut self, residual: Option<ResidualCorrection>) {
        if residual.is_some() {
            self.correction = None;
        }
        self.residual = residual;
    }

    /// The residual correction in use, if any.
    pub fn residual(&self) -> Option<&ResidualCorrection> {
        self.residual.as_ref()
    }

    /// Starts plans from the nearest template of `templates` (checked: every template must be of
    /// the source configuration's family, so that it encodes).
    pub fn with_templates(mut self, templates: TemplateLibrary) -> Result<Planner, PlanError> {
        self.set_templates(templates)?;
        Ok(self)
    }

    /// Replaces the template library (checked as in [`Self::with_templates`]).
    pub fn set_templates(&mut self, templates: TemplateLibrary) -> Result<(), PlanError> {
        for t in templates.templates() {
            self.encoding.encode(&t.configuration)?;
        }
        self.templates = templates;
        Ok(())
    }

    /// The same robot and source planned with another forward model and other settings: a new
    /// planner with `forward` and `config`, this one's templates kept (its correction or
    /// residual is not: it was fitted to this planner's forward model).
    pub fn rebuilt(
        &self,
        forward: ForwardModelConfig,
        config: PlannerConfig,
    ) -> Result<Planner, PlanError> {
        let mut p = Planner::new(
            self.forward.model().clone(),
            forward,
            self.source.clone(),
            config,
        )?;
        p.set_templates(self.templates.clone())?;
        Ok(p)
    }

    /// This planner planning jitter-robustly with `robust`, or the paper's way with `None`
    /// ([`PlannerConfig::robust`]); everything else kept (correction, residual, templates).
    /// Checks the settings as [`Planner::new`] does.
    pub fn with_robust(mut self, robust: Option<RobustConfig>) -> Result<Planner, PlanError> {
        let config = PlannerConfig {
            robust,
            ..self.config.clone()
        };
        config.validate()?;
        self.config = config;
        Ok(self)
    }

    /// This planner with `added` effects after its forward model's own (for instance those a
    /// diagnosis recommends), its settings and templates kept ([`Self::rebuilt`]).
    pub fn with_added_effects(&self, added: &[Effect]) -> Result<Planner, PlanError> {
        let mut forward = self.forward.config().clone();
        forward.effects.extend(added.iter().cloned());
        self.rebuilt(forward, self.config.clone())
    }

    /// The forward model `g`.
    pub fn forward_model(&self) -> &ForwardModel {
        &self.forward
    }

    /// The flat encoding the search runs over.
    pub fn encoding(&self) -> &Encoding {
        &self.encoding
    }

    /// The source configuration.
    pub fn source(&self) -> &ThrowConfiguration {
        &self.source
    }

    /// The settings.
    pub fn config(&self) -> &PlannerConfig {
        &self.config
    }

    /// The correction in use, if any.
    pub fn correction(&self) -> Option<&Correction> {
        self.correction.as_ref()
    }

    /// The template library.
    pub fn templates(&self) -> &TemplateLibrary {
        &self.templates
    }

    /// Checks a target: finite, and inside the reachable region when one is set, else in front
    /// of the robot and inside the operating range.
    pub fn check_target(&self, target: [f64; 2]) -> Result<(), PlanError> {
        let [x, y] = target;
        if !(x.is_finite() && y.is_finite()) {
            return Err(PlanError::NonFiniteTarget { x, y });
        }
        if let Some(region) = &self.config.region {
            if region.contains(target) {
                return Ok(());
            }
            return Err(PlanError::OutsideRegion {
                x,
                y,
                nearest: region.nearest(target),
            });
        }
        if x <= 0.0 {
            return Err(PlanError::BehindRobot { x, y });
        }
        let r = &self.config.range;
        if !r.contains(x, y) {
            return Err(PlanError::OutOfRange {
                x,
                y,
                x_min: r.x[0],
                x_max: r.x[1],
                y_min: r.y[0],
                y_max: r.y[1],
            });
        }
        Ok(())
    }

    /// Plans a throw to `target = (x, y)` on the bin's plane, with random numbers seeded from
    /// [`PlannerConfig::seed`]: the same settings and target give the same plan, bit for bit.
    pub fn plan(&self, target: [f64; 2]) -> Result<ThrowPlan, PlanError> {
        self.plan_with_rng(target, &mut ChaCha8Rng::seed_from_u64(self.config.seed))
    }

    /// [`Self::plan`] with a near-miss policy: when the search cannot reach the target to
    /// [`PlannerConfig::tolerance`], its closest feasible plan is taken if it lands within
    /// `accept_within` \[m\] of the target (a centimetre is well inside a bin; the plan's
    /// [`ThrowPlan::landing_error`] says by how much it misses), else
    /// [`PlanError::Unreachable`] as from `plan`. `accept_within` in `[0, 1]` m.
    pub fn plan_within(
        &self,
        target: [f64; 2],
        accept_within: f64,
    ) -> Result<ThrowPlan, PlanError> {
        if !(0.0..=1.0).contains(&accept_within) {
            return Err(PlanError::InvalidConfig {
                what: "accept_within",
                reason: format!("{accept_within} m must be in [0, 1] m"),
            });
        }
        match self.plan(target) {
            Err(PlanError::Unreachable {
                distance,
                closest_plan: Some(plan),
                ..
            }) if distance <= accept_within => Ok(*plan),
            other => other,
        }
    }

    /// [`Self::plan`] with the caller's random numbers.
    ///
    /// Minimises Eq. 10, `|n(g(c)) − d|² + penalty(c)`, by CMA-ES over the encoding's box
    /// (bounds by transformation, so candidates always have valid ranges; the other constraints
    /// through the penalty), starting from the template nearest to the target or the source
    /// configuration. Stops at the first generation with a feasible candidate (zero penalty)
    /// whose corrected landing is within [`PlannerConfig::tolerance`] of the target; restarts
    /// from the same start when a run stalls; gives up with [`PlanError::Unreachable`] when the
    /// evaluation budget is spent.
    pub fn plan_with_rng<R: Rng + ?Sized>(
        &self,
        target: [f64; 2],
        rng: &mut R,
    ) -> Result<ThrowPlan, PlanError> {
        self.check_target(target)?;
        let s = &self.config.search;
        if s.parallel && !cfg!(feature = "rayon") {
            return Err(PlanError::InvalidConfig {
                what: "search.parallel",
                reason: "this build of throw-planner has no `rayon` feature".to_string(),
            });
        }
        let (start, x0, sigma) = match self.templates.nearest(target) {
            Some((index, t)) => (
                Start::Template {
                    index,
                    landing: t.landing,
                },
                // A template from other limits may lie outside this box: it is a hint, so it
                // starts from the nearest point inside.
                self.clamped(self.encoding.encode(&t.configuration)?),
                s.template_sigma,
            ),
            None => (Start::Source, self.source_x.clone(), s.sigma),
        };
        let tol2 = self.config.tolerance * self.config.tolerance;
        let mut handover2 = HANDOVER * HANDOVER;
        let mut evaluations = 0;
        let mut generations = 0;
        let mut closest: Option<([f64; 2], f64)> = None;
        let mut closest_x: Vec<f64> = Vec::new();
        let mut closest_restart = 0;
        let mut scratch = vec![self.make_data()];
        let mut scores = Vec::new();
        for restart in 0..=s.restarts {
            let budget = s.max_evaluations.saturating_sub(evaluations);
            if budget == 0 {
                break;
            }
            let widen = restart > 0 && s.widen_on_restart;
            let mask = match (widen, start) {
                (true, _) => None,
                (false, Start::Source) => Some(&self.free),
                (false, Start::Template { .. }) => Some(&self.template_free),
            };
            let mut es = Cmaes::new(&self.cmaes_config(budget, &x0, mask), &x0, sigma)?;
            let lambda = es.population_size();
            if s.parallel {
                scratch.resize_with(lambda, || self.make_data());
            }
            scores.resize(
                lambda,
                Score {
                    f: 0.0,
                    miss2: 0.0,
                    penalty: 0.0,
                    landing: [0.0; 2],
                },
            );
            let mut fitness = vec![0.0; lambda];
            loop {
                let token = es.ask(rng);
                self.score_generation(&es, target, &mut scratch, &mut scores)?;
                for (f, sc) in fitness.iter_mut().zip(&scores) {
                    *f = sc.f;
                }
                evaluations += lambda as u64;
                generations += 1;
                // The best feasible candidate within the tolerance ends the plan; with the
                // jitter-robust search, so does one close enough to be pulled onto the target.
                let mut hit: Option<usize> = None;
                let mut near: Option<usize> = None;
                for (k, sc) in scores.iter().enumerate() {
                    if sc.penalty == 0.0 && sc.miss2.is_finite() {
                        if closest.is_none_or(|(_, d)| sc.miss2 < d) {
                            closest = Some((sc.landing, sc.miss2));
                            closest_x.clear();
                            closest_x.extend_from_slice(es.candidate(k));
                            closest_restart = restart;
                        }
                        if sc.miss2 <= tol2
                            && hit.is_none_or(|h| sc.f < scores[h].f)
                            && self.clear_at_ticks(es.candidate(k))?
                        {
                            hit = Some(k);
                        }
                        if sc.miss2 < handover2 && near.is_none_or(|n| sc.miss2 < scores[n].miss2) {
                            near = Some(k);
                        }
                    }
                }
                let mut landed = None;
                if let (None, Some(k), Some(_)) = (hit, near, &self.config.robust) {
                    // Tried again only once the search has come twice as close.
                    handover2 = 0.25 * scores[k].miss2;
                    landed = self.land(target, es.candidate(k), mask, &mut evaluations)?;
                }
                let start_x = match (hit, landed) {
                    (Some(k), _) => Some((es.candidate(k).to_vec(), None)),
                    (None, Some((x, tangent))) => Some((x, Some(tangent))),
                    (None, None) => None,
                };
                if let Some((mut x, tangent)) = start_x {
                    if let Some(robust) = &self.config.robust {
                        x = self.forgive_jitter(
                            target,
                            (x, tangent),
                            mask,
                            robust,
                            rng,
                            (&mut evaluations, &mut generations),
                        )?;
                    }
                    return self.finish(target, &x, start, evaluations, generations, restart);
                }
                es.tell(token, &fitness)?;
                if es.should_stop().is_some() {
                    break;
                }
            }
        }
        let closest_plan = match closest {
            Some(_) => Some(Box::new(self.finish(
                target,
                &closest_x,
                start,
                evaluations,
                generations,
                closest_restart,
            )?)),
            None => None,
        };
        Err(PlanError::Unreachable {
            target,
            closest: closest.map(|(c, _)| c),
            distance: closest.map_or(f64::INFINITY, |(_, d)| d.sqrt()),
            evaluations,
            closest_plan,
        })
    }

    /// The forward model's and the corrected landing of a configuration: `(g(c), n(g(c)))`
    /// with the full prediction.
    pub fn predict(
        &self,
        configuration: &ThrowConfiguration,
    ) -> Result<(Prediction, [f64; 2]), PlanError> {
        let p = self.forward.predict(configuration)?;
        let corrected = self.correct(&mut None, &p)?;
        Ok((p, corrected))
    }

    /// Exact margins of `configuration` to every joint's position and velocity limit over the
    /// whole throw, and its Eq. 10 penalty in this planner's encoding.
    pub fn feasibility(
        &self,
        configuration: &ThrowConfiguration,
    ) -> Result<Feasibility, PlanError> {
        let x = self.encoding.encode(configuration)?;
        let penalty = self.encoding.penalty(&x, &self.config.penalty)?;
        let mut joints = Vec::with_capacity(configuration.joints().len());
        for (joint, c) in self
            .forward
            .model()
            .joints()
            .iter()
            .zip(configuration.joints())
        {
            let lim = joint.limits();
            let (range, peak) = match c.role.motion()? {
                JointMotion::Curve(curve) => {
                    let (lo, hi) = curve.position_range();
                    ([lo, hi], curve.max_abs_velocity().value)
                }
                JointMotion::Constant(q) => ([q, q], 0.0),
            };
            let position_margin = (range[0] - lim.lower).min(lim.upper - range[1]);
            let velocity_margin = lim.velocity - peak;
            let relative_margin = relative(position_margin, lim.upper - lim.lower)
                .min(relative(velocity_margin, lim.velocity));
            joints.push(JointMargins {
                name: c.name.clone(),
                position_range: range,
                position_limits: [lim.lower, lim.upper],
                position_margin,
                peak_velocity: peak,
                velocity_limit: lim.velocity,
                velocity_margin,
                relative_margin,
            });
        }
        let min_relative_margin = joints
            .iter()
            .map(|j| j.relative_margin)
            .fold(f64::INFINITY, f64::min);
        let clearance = self.clearance(configuration)?;
        Ok(Feasibility {
            joints,
            min_relative_margin,
            penalty,
            clearance,
        })
    }

    /// How close `configuration` comes to the keep-out planes ([`PlannerConfig::keep_out`]) at
    /// any tick of the control rate, from its start to its end; `None` when there is nothing
    /// to keep clear of. [`Clearance::is_clear`] says whether it keeps the margin.
    pub fn clearance(
        &self,
        configuration: &ThrowConfiguration,
    ) -> Result<Option<Clearance>, PlanError> {
        let Some(k) = &self.keep_out else {
            return Ok(None);
        };
        let model = self.forward.model();
        let trajectory = configuration.trajectory()?;
        let c = k.at_ticks(
            model,
            &mut k.make_data(model),
            trajectory.joints(),
            self.config.control_rate_hz,
        )?;
        Ok(Some(c))
    }

    /// [`Self::clearance`] of [`Self::check_clearance`]'s kind for a configuration given to the
    /// planner: [`PlanError::KeepOut`] when it comes nearer to a plane than the margin.
    pub fn check_clearance(&self, configuration: &ThrowConfiguration) -> Result<(), PlanError> {
        match self.clearance(configuration)? {
            Some(c) if !c.is_clear() => Err(PlanError::KeepOut {
                what: "throw configuration",
                clearance: c,
            }),
            _ => Ok(()),
        }
    }

    /// True when the throw `x` keeps clear of the keep-out at every control tick (always, with
    /// nothing to keep clear of). Allocates: called for hits only.
    fn clear_at_ticks(&self, x: &[f64]) -> Result<bool, PlanError> {
        if self.keep_out.is_none() {
            return Ok(true);
        }
        let configuration = self.encoding.decode(x)?;
        Ok(self.clearance(&configuration)?.is_none_or(|c| c.is_clear()))
    }

    /// Old name of [`Self::make_data`].
    #[deprecated(
        since = "0.1.0",
        note = "renamed to `make_data` (one name for every Data)"
    )]
    pub fn make_scratch(&self) -> PlannerData {
        self.make_data()
    }

    /// Scratch space for [`Self::objective`] (allocates; reuse it).
    pub fn make_data(&self) -> PlannerData {
        PlannerData {
            data: self.forward.make_data(),
            ws: self.correction.as_ref().map(Correction::make_data),
            keep_out: self
                .keep_out
                .as_ref()
                .map(|k| k.make_data(self.forward.model())),
        }
    }

    /// `x` with every parameter clamped into the search box.
    fn clamped(&self, mut x: Vec<f64>) -> Vec<f64> {
        clamp_into(&mut x, &self.lower, &self.upper);
        x
    }

    /// CMA-ES settings for a run with `budget` evaluations from `x0`, varying the coordinates of
    /// `free` (`None`: all).
    fn cmaes_config(&self, budget: u64, x0: &[f64], free: Option<&Vec<bool>>) -> CmaesConfig {
        let s = &self.config.search;
        let fixed = (0..x0.len())
            .filter(|&i| free.is_some_and(|f| !f[i]))
            .map(|i| (i, x0[i]))
            .collect();
        CmaesConfig {
            fixed,
            population_size: s.population_size,
            sigma_scaling: Some(self.scale.clone()),
            bounds: Some(Bounds {
                lower: self.lower.clone(),
                upper: self.upper.clone(),
            }),
            bound_handling: BoundHandling::Transform,
            eigen_interval: s.eigen_interval,
            stop: StopConfig {
                max_evaluations: Some(budget),
                ..StopConfig::default()
            },
            ..CmaesConfig::default()
        }
    }

    /// `n(g)`, `g + r(c)`, or `g` without a correction.
    fn correct(&self, ws: &mut Option<MlpData>, p: &Prediction) -> Result<[f64; 2], PlanError> {
        if let Some(r) = &self.residual {
            return Ok(r.apply(p));
        }
        let Some(c) = &self.correction else {
            return Ok(p.landing);
        };
        let ws = ws.get_or_insert_with(|| c.make_data());
        Ok(c.apply_with(ws, p.landing)?)
    }

    /// The objective the planner minimises (Eq. 10 with the correction, Eq. 12) at the flat
    /// parameter vector `x` of [`Self::encoding`], for `target`: for running another optimiser,
    /// or to inspect the landscape. No allocation (with `scratch` from this planner's
    /// [`Self::make_data`], after its first use).
    pub fn objective(
        &self,
        scratch: &mut PlannerData,
        target: [f64; 2],
        x: &[f64],
    ) -> Result<Score, PlanError> {
        self.score(scratch, target, x)
    }

    /// How far a predicted release lies outside [`PlannerConfig::release`], added to the
    /// penalty by every search (the nominal one and the jitter-robust one).
    fn release_violation(&self, p: &Prediction) -> f64 {
        self.config
            .release
            .violation(p.release.position, p.release.velocity)
    }

    /// How deep the throw last loaded into `scratch` goes into the keep-out's margin \[m\] (0
    /// without a keep-out).
    fn keep_out_violation(&self, scratch: &mut PlannerData) -> Result<f64, PlanError> {
        match (&self.keep_out, &mut scratch.keep_out) {
            (Some(k), Some(d)) => k.violation(self.forward.model(), d, scratch.data.motions()),
            _ => Ok(0.0),
        }
    }

    /// Scores candidate `x`: Eq. 10 with the corrected landing.
    fn score(
        &self,
        scratch: &mut PlannerData,
        target: [f64; 2],
        x: &[f64],
    ) -> Result<Score, PlanError> {
        let penalty = self.encoding.penalty(x, &self.config.penalty)?;
        match self
            .forward
            .predict_encoded(&mut scratch.data, &self.encoding, x)
        {
            Ok(p) => {
                let landing = self.correct(&mut scratch.ws, &p)?;
                let miss2 = distance2(landing, target);
                let penalty =
                    penalty + self.release_violation(&p) + self.keep_out_violation(scratch)?;
                Ok(Score {
                    f: miss2 + penalty,
                    miss2,
                    penalty,
                    landing,
                })
            }
            // A throw the model cannot follow to the floor (no forward hand motion, no descent,
            // an unbuildable curve) is a failed evaluation, not a failed plan.
            Err(e) if e.is_failed_throw() => Ok(Score {
                f: FAILED_THROW + penalty,
                miss2: f64::INFINITY,
                penalty,
                landing: [f64::NAN; 2],
            }),
            Err(e) => Err(e.into()),
        }
    }

    /// Scores every candidate of the pending generation into `scores` (in parallel over
    /// `scratch` when there is one scratch per candidate; identical results either way).
    fn score_generation(
        &self,
        es: &Cmaes,
        target: [f64; 2],
        scratch: &mut [PlannerData],
        scores: &mut [Score],
    ) -> Result<(), PlanError> {
        #[cfg(feature = "rayon")]
        if scratch.len() == scores.len() && scores.len() > 1 {
            use rayon::prelude::*;
            return scores
                .par_iter_mut()
                .zip(scratch.par_iter_mut())
                .enumerate()
                .try_for_each(|(k, (sc, scr))| {
                    *sc = self.score(scr, target, es.candidate(k))?;
                    Ok(())
                });
        }
        let scr = &mut scratch[0];
        for (k, sc) in scores.iter_mut().enumerate() {
            *sc = self.score(scr, target, es.candidate(k))?;
        }
        Ok(())
    }

    /// Builds the plan of the winning candidate `x`.
    fn finish(
        &self,
        target: [f64; 2],
        x: &[f64],
        start: Start,
        evaluations: u64,
        generations: u64,
        restarts: u32,
    ) -> Result<ThrowPlan, PlanError> {
        let configuration = self.encoding.decode(x)?;
        let (prediction, corrected_landing) = self.predict(&configuration)?;
        let feasibility = self.feasibility(&configuration)?;
        let (_, release_time_sensitivity, release_time_curvature) =
            self.forward.predict_encoded_with_release_sensitivity(
                &mut self.forward.make_data(),
                &self.encoding,
                x,
            )?;
        let opening_delay = self.config.opening_delay;
        let open_command_time = prediction.release.planned_time - opening_delay;
        let mut plan = ThrowPlan {
            target,
            opening_delay,
            open_command_time,
            predicted_landing: prediction.landing,
            corrected_landing,
            prediction,
            feasibility,
            start,
            evaluations,
            generations,
            restarts,
            trajectory: Samples::default(),
            configuration,
            release_time_sensitivity,
            release_time_curvature,
        };
        plan.resample(self.config.control_rate_hz)?;
        Ok(plan)
    }
}
