//! Planner settings, all serde (JSON) with defaults from the paper's set-up (§7).

use ballistic_fwd::{EncodingConfig, PenaltyWeights};
use serde::{Deserialize, Serialize};

use crate::error::PlanError;
use crate::keep_out::KeepOutConfig;
use crate::region::Region;

/// The highest control rate a plan is sampled at \[Hz\]: 1 MHz, far above any robot's.
pub const MAX_CONTROL_RATE_HZ: f64 = 1e6;
/// The largest CMA-ES population a plan may ask for.
pub const MAX_POPULATION: usize = 100_000;
/// The largest evaluation budget a plan may ask for ([`SearchConfig::max_evaluations`]): ten
/// million forward-model calls, tens of seconds on one core (the default 12 000 takes ~20 ms).
pub const MAX_PLAN_EVALUATIONS: u64 = 10_000_000;
/// The most restarts a plan may ask for ([`SearchConfig::restarts`]; the budget bounds them
/// too).
pub const MAX_RESTARTS: u32 = 1000;

/// The region of the floor targets may lie in (world frame: x forward, y left) \[m\].
/// Default: the paper's 1-2.5 m ahead and ±1 m to the sides (§7.1).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct OperatingRange {
    /// `[min, max]` forward distance \[m\].
    pub x: [f64; 2],
    /// `[min, max]` lateral offset \[m\].
    pub y: [f64; 2],
}

impl Default for OperatingRange {
    fn default() -> Self {
        OperatingRange {
            x: [1.0, 2.5],
            y: [-1.0, 1.0],
        }
    }
}

impl OperatingRange {
    /// True when `(x, y)` lies inside (bounds included).
    pub fn contains(&self, x: f64, y: f64) -> bool {
        (self.x[0]..=self.x[1]).contains(&x) && (self.y[0]..=self.y[1]).contains(&y)
    }
}

/// How CMA-ES searches (§4).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct SearchConfig {
    /// Initial step size from the source configuration, as a fraction of each parameter's valid
    /// range (per-coordinate scaling). Default: 0.05.
    pub sigma: f64,
    /// Initial step size from a template (closer to the answer). Default: 0.01.
    pub template_sigma: f64,
    /// Population size λ (`None`: the tutorial's `4 + ⌊3 ln n⌋`).
    pub population_size: Option<usize>,
    /// Evaluation budget per plan, restarts included, 1 to [`MAX_PLAN_EVALUATIONS`]. Default:
    /// 12 000.
    pub max_evaluations: u64,
    /// Restarts (with fresh random draws from the same start) after a run stalls, at most
    /// [`MAX_RESTARTS`]. Default: 3.
    pub restarts: u32,
    /// Generations between eigendecompositions (`None`: the cmaes crate's default schedule,
    /// `cmaes::Params::eigen_gap`).
    pub eigen_interval: Option<u64>,
    /// The parameters CMA-ES varies, by name (`"<joint>.<field>"`, see
    /// `ballistic_fwd::Encoding::parameters`), or a pattern: `"*.duration"` (every name ending in
    /// `.duration`), `"torso_yaw.*"` (every name starting with `torso_yaw.`). The others keep the
    /// start configuration's values; `"*"` (or an empty list) frees every parameter, the paper's
    /// choice (§4). Default: the aiming angles, end positions and durations
    /// (`["*.angle", "*.end", "*.duration"]`), which reach every target of the default range in
    /// about a quarter of the evaluations (crate README).
    pub free: Vec<String>,
    /// The parameters varied when starting from a template (patterns as in [`Self::free`]): a
    /// template is already close, so fewer parameters converge faster. Default: the aiming
    /// angles and durations (`["*.angle", "*.duration"]`).
    pub template_free: Vec<String>,
    /// Restarts search every parameter (not only [`Self::free`]). Default: true.
    pub widen_on_restart: bool,
    /// Evaluate each generation's candidates in parallel (needs the `rayon` feature; plans are
    /// bit-identical to serial ones). Default: false.
    pub parallel: bool,
}

impl Default for SearchConfig {
    fn default() -> Self {
        SearchConfig {
            sigma: 0.05,
            template_sigma: 0.01,
            population_size: None,
            max_evaluations: 12_000,
            restarts: 3,
            eigen_interval: None,
            free: vec!["*.angle".into(), "*.end".into(), "*.duration".into()],
            template_free: vec!["*.angle".into(), "*.duration".into()],
            widen_on_restart: true,
            parallel: false,
        }
    }
}

/// True when parameter `name` matches `pattern` (see [`SearchConfig::free`]).
pub(crate) fn matches(pattern: &str, name: &str) -> bool {
    if let Some(suffix) = pattern.strip_prefix('*') {
        name.ends_with(suffix)
    } else if let Some(prefix) = pattern.strip_suffix('*') {
        name.starts_with(prefix)
    } else {
        pattern == name
    }
}

/// Jitter-robust planning (beyond the paper, §8; on by default): once the search has a feasible
/// throw within 10 cm of the target it pulls it onto the target (Gauss-Newton steps along the
/// landing's Jacobian) and searches on among throws that still hit for the one whose landing
/// moves least when the hand opens early or late — the expected miss under the opening-time
/// jitter, `σₜ·|∂landing/∂t|`, which varies about tenfold between throws that hit the same bin.
/// The search keeps to the throws that hit: its covariance starts along them and each candidate
/// is pulled back onto them before it is scored.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct RobustConfig {
    /// Standard deviation of the hand's opening time \[s\], in `[0, 0.2]`. Default: 0.014
    /// (AILA's hand, §7.1).
    pub release_jitter: f64,
    /// Evaluations spent searching on after the first hit, in `[1, 10⁶]`. Default: 1000.
    pub max_evaluations: u64,
    /// CMA-ES step size of that search, in the encoding's normalised coordinates, in
    /// `(0, 1]`. Default: 0.05.
    pub sigma: f64,
}

impl Default for RobustConfig {
    fn default() -> Self {
        RobustConfig {
            release_jitter: 0.014,
            max_evaluations: 1000,
            sigma: 0.05,
        }
    }
}

/// Bounds on the release a plan may have (beyond the paper): nobody throws downwards or from
/// above their head by accident. A candidate outside them is infeasible, like one over a joint
/// limit (its distance outside, in m/s, rad or m, is added to the Eq. 10 penalty). Default: no
/// bounds.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ReleaseBounds {
    /// `[min, max]` ball speed at release \[m/s\].
    pub speed: Option<[f64; 2]>,
    /// `[min, max]` elevation of the ball's release velocity above the horizontal \[rad\]
    /// (`[0.0, 1.2]`: rising, at most 69°).
    pub elevation: Option<[f64; 2]>,
    /// `[min, max]` height of the ball's centre at release, in the world frame \[m\].
    pub height: Option<[f64; 2]>,
}

impl ReleaseBounds {
    /// How far the release `(position, velocity)` lies outside the bounds (0 inside).
    pub fn violation(&self, position: [f64; 3], velocity: [f64; 3]) -> f64 {
        let outside = |bounds: Option<[f64; 2]>, v: f64| {
            bounds.map_or(0.0, |[lo, hi]| (lo - v).max(0.0) + (v - hi).max(0.0))
        };
        let [vx, vy, vz] = velocity;
        let horizontal = vx.hypot(vy);
        outside(self.speed, horizontal.hypot(vz))
            + outside(self.elevation, vz.atan2(horizontal))
            + outside(self.height, position[2])
    }

    fn validate(&self) -> Result<(), PlanError> {
        let half_pi = std::f64::consts::FRAC_PI_2;
        for (what, b, lo_min, hi_max) in [
            ("release.speed", self.speed, 0.0, f64::INFINITY),
            ("release.elevation", self.elevation, -half_pi, half_pi),
            (
                "release.height",
                self.height,
                f64::NEG_INFINITY,
                f64::INFINITY,
            ),
        ] {
            if let Some([lo, hi]) = b
                && !(lo.is_finite() && hi.is_finite() && lo <= hi && lo >= lo_min && hi <= hi_max)
            {
                return Err(invalid(
                    what,
                    format!(
                        "[{lo}, {hi}] must be finite with min ≤ max, within [{lo_min}, {hi_max}]"
                    ),
                ));
            }
        }
        Ok(())
    }
}

/// The planner's default share of each velocity limit: 95 %, a 5 % margin that a real
/// trajectory controller accepts (a plan right at a limit is refused by most drivers).
pub const DEFAULT_VELOCITY_SCALE: f64 = 0.95;

/// The planner's default position margin: 1 % of each joint's range kept clear at both ends, so
/// that no plan touches a position limit (a controller's soft limits sit inside the URDF's).
pub const DEFAULT_POSITION_MARGIN: f64 = 0.01;

/// Everything the planner needs besides the robot and the forward model.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct PlannerConfig {
    /// Height of the bin's rim in the world frame \[m\]: the forward model predicts where the ball
    /// comes down through it. Any finite height: below the robot's base too, when the robot is
    /// mounted on a table (`kinematics::Model::with_base`) and the bin stands on the floor.
    /// Overrides the forward model's own setting. Default: 0.34 (§7).
    pub bin_height: f64,
    /// Where targets may be, as a box; see [`Self::region`].
    pub range: OperatingRange,
    /// Where targets may be, as the robot's reachable region (`first_throw` computes it): when
    /// set it replaces [`Self::range`] and a target outside it fails at once with the nearest
    /// reachable point. Default: none.
    pub region: Option<Region>,
    /// Penalty weights `α` of Eq. 10.
    pub penalty: PenaltyWeights,
    /// Valid ranges of the throw parameters. Default: `EncodingConfig`'s, with
    /// `velocity_scale` [`DEFAULT_VELOCITY_SCALE`] (0.95): every plan keeps 5 % below each
    /// joint's velocity limit, and `position_margin` [`DEFAULT_POSITION_MARGIN`] (0.01): 1 % of
    /// each joint's range from its position limits; 1 and 0 let plans run up to the limits.
    pub encoding: EncodingConfig,
    /// Bounds on the release speed, elevation and height. Default: none.
    pub release: ReleaseBounds,
    /// CMA-ES settings.
    pub search: SearchConfig,
    /// A plan is done when its (corrected) landing is within this distance of the target \[m\]
    /// and it is feasible. Default: 0.001.
    pub tolerance: f64,
    /// Seed of the planner's random numbers: the same seed gives the same plan, bit for bit.
    pub seed: u64,
    /// Rate at which the plan's trajectory is sampled for the controller \[Hz\]. Default: 500.
    pub control_rate_hz: f64,
    /// Time the hand takes from its open command to letting the ball go \[s\], in `[0, 10]`: a
    /// plan's open command is sent this long before the planned release instant
    /// ([`ThrowPlan::open_command_time`](crate::ThrowPlan::open_command_time)). AILA's hand took
    /// 0.357 ± 0.014 s (§7.1). Default: 0 (a hand that opens at once).
    pub opening_delay: f64,
    /// Plan throws that forgive the hand's opening-time jitter ([`RobustConfig`]). Default: on,
    /// with [`RobustConfig::default`]; `None` (`"robust": null` in JSON) is the paper's planner:
    /// the first throw that hits.
    pub robust: Option<RobustConfig>,
    /// What the arm keeps clear of over the whole throw: by default the table a mounted arm
    /// stands on ([`KeepOutConfig`]).
    pub keep_out: KeepOutConfig,
}

impl Default for PlannerConfig {
    fn default() -> Self {
        PlannerConfig {
            bin_height: 0.34,
            range: OperatingRange::default(),
            region: None,
            penalty: PenaltyWeights::default(),
            encoding: EncodingConfig {
                velocity_scale: DEFAULT_VELOCITY_SCALE,
                position_margin: DEFAULT_POSITION_MARGIN,
                ..EncodingConfig::default()
            },
            release: ReleaseBounds::default(),
            search: SearchConfig::default(),
            tolerance: 1e-3,
            seed: 0,
            control_rate_hz: 500.0,
            opening_delay: 0.0,
            robust: Some(RobustConfig::default()),
            keep_out: KeepOutConfig::default(),
        }
    }
}

pub(crate) fn invalid(what: &'static str, reason: impl Into<String>) -> PlanError {
    PlanError::InvalidConfig {
        what,
        reason: reason.into(),
    }
}

fn positive(what: &'static str, v: f64) -> Result<(), PlanError> {
    if v.is_finite() && v > 0.0 {
        Ok(())
    } else {
        Err(invalid(what, format!("{v} must be finite and > 0")))
    }
}

impl PlannerConfig {
    /// Reads a configuration from JSON (unknown fields are errors; missing ones take defaults):
    /// [`PlanError::ConfigJson`] for JSON that does not parse into the settings (with its line
    /// and column), [`PlanError::InvalidConfig`] for a value out of range.
    pub fn from_json(text: &str) -> Result<PlannerConfig, PlanError> {
        let c: PlannerConfig = serde_json::from_str(text).map_err(PlanError::ConfigJson)?;
        c.validate()?;
        Ok(c)
    }

    /// Checks every setting and that they agree with one another.
    pub fn validate(&self) -> Result<(), PlanError> {
        if !self.bin_height.is_finite() {
            return Err(invalid(
                "bin_height",
                format!("{} must be finite", self.bin_height),
            ));
        }
        for (what, [lo, hi]) in [("range.x", self.range.x), ("range.y", self.range.y)] {
            if !(lo.is_finite() && hi.is_finite() && lo <= hi) {
                return Err(invalid(
                    what,
                    format!("[{lo}, {hi}] must be finite with min ≤ max"),
                ));
            }
        }
        if self.range.x[0] <= 0.0 {
            return Err(invalid(
                "range.x",
                format!(
                    "starts at {} m: targets must be in front of the robot (x > 0)",
                    self.range.x[0]
                ),
            ));
        }
        if let Some(r) = &self.region {
            r.validate().map_err(|reason| invalid("region", reason))?;
        }
        let w = &self.penalty;
        for (what, v) in [
            ("penalty.position", w.position),
            ("penalty.inner_time", w.inner_time),
            ("penalty.duration", w.duration),
            ("penalty.aim_angle", w.aim_angle),
            ("penalty.velocity", w.velocity),
            ("penalty.time_order", w.time_order),
            ("penalty.shape", w.shape),
        ] {
            positive(what, v)?;
        }
        self.encoding.validate()?;
        self.release.validate()?;
        let s = &self.search;
        positive("search.sigma", s.sigma)?;
        positive("search.template_sigma", s.template_sigma)?;
        if s.sigma > 1.0 || s.template_sigma > 1.0 {
            return Err(invalid(
                "search.sigma",
                "step sizes are fractions of the parameter ranges: at most 1",
            ));
        }
        if s.population_size.is_some_and(|l| l < 2) {
            return Err(invalid("search.population_size", "need at least 2"));
        }
        if s.population_size.is_some_and(|l| l > MAX_POPULATION) {
            return Err(invalid(
                "search.population_size",
                format!("at most {MAX_POPULATION} (a population is held in memory)"),
            ));
        }
        if !(1..=MAX_PLAN_EVALUATIONS).contains(&s.max_evaluations) {
            return Err(invalid(
                "search.max_evaluations",
                format!(
                    "{} must be in [1, {MAX_PLAN_EVALUATIONS}] (the default 12 000 takes ~20 ms)",
                    s.max_evaluations
                ),
            ));
        }
        if s.restarts > MAX_RESTARTS {
            return Err(invalid(
                "search.restarts",
                format!("{} must be at most {MAX_RESTARTS}", s.restarts),
            ));
        }
        if s.eigen_interval == Some(0) {
            return Err(invalid("search.eigen_interval", "must be ≥ 1"));
        }
        positive("tolerance", self.tolerance)?;
        positive("control_rate_hz", self.control_rate_hz)?;
        if self.control_rate_hz > MAX_CONTROL_RATE_HZ {
            return Err(invalid(
                "control_rate_hz",
                format!(
                    "{} Hz is above {MAX_CONTROL_RATE_HZ} Hz (a trajectory is sampled at it)",
                    self.control_rate_hz
                ),
            ));
        }
        if !(0.0..=10.0).contains(&self.opening_delay) {
            return Err(invalid(
                "opening_delay",
                format!("{} s must be in [0, 10]", self.opening_delay),
            ));
        }
        self.keep_out.validate()?;
        if let Some(r) = &self.robust {
            if !(0.0..=0.2).contains(&r.release_jitter) {
                return Err(invalid(
                    "robust.release_jitter",
                    format!("{} s must be in [0, 0.2]", r.release_jitter),
                ));
            }
            if !(1..=1_000_000).contains(&r.max_evaluations) {
                return Err(invalid(
                    "robust.max_evaluations",
                    format!("{} must be in [1, 10^6]", r.max_evaluations),
                ));
            }
            if !(r.sigma > 0.0 && r.sigma <= 1.0) {
                return Err(invalid(
                    "robust.sigma",
                    format!("{} must be in (0, 1]", r.sigma),
                ));
            }
        }
        Ok(())
    }
}
