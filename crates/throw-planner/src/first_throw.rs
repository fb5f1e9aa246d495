//! A robot's first throw (beyond the paper, which starts from a hand-made source configuration,
//! §7.3): a source throw found from the chain's limits alone, and the region of the floor the
//! robot can reach from it.
//!
//! 1. **Roles.** At the rest posture (every joint in the middle of its limits) the first revolute
//!    joint whose axis is within 25° of vertical aims (it turns the whole throw about the
//!    vertical); every other joint may move.
//! 2. **Farthest throw.** CMA-ES (IPOP restarts) searches a reduced family of throws — each
//!    moving joint follows an S-shaped degree-5 curve from a start to an end position in its own
//!    duration (`t₁…t₄ = 0.2…0.8`, `p₂ = start`, `p₃ = end`) — for the landing farthest along
//!    +x of the world, within the velocity limits scaled by [`FirstThrowConfig::velocity_scale`],
//!    with the release elevation within [`FirstThrowConfig::elevation`]. A run that gains less
//!    than a millimetre over its history window restarts with a larger population rather than
//!    creep along the penalty's edge. If the ball cannot be carried
//!    [`FirstThrowConfig::min_carry`] beyond its release point, the robot cannot throw
//!    ([`PlanError::CannotThrow`], with the best distance).
//! 3. **Nearest throw** along the same ray, then the **source**: a throw of the family searched
//!    to land at the point [`FirstThrowConfig::nominal`] of the way from the nearest to the
//!    farthest landing, then planned there exactly by the [`Planner`]. Joints that barely move
//!    are fixed.
//! 4. **Region.** The same two searches along [`FirstThrowConfig::rays`] directions within
//!    ±[`FirstThrowConfig::max_azimuth`] of +x give each ray's nearest and farthest landing; each
//!    ray starts from its neighbour's throws turned towards it and keeps them when it finds
//!    nothing better (outwards from +x; the two sides in parallel with the `rayon` feature). The
//!    region is the polygon through them, shrunk by [`FirstThrowConfig::margin`] of each ray's
//!    span at both ends, so that plans inside it do not sit at a limit.
//! 5. **Templates.** The source and every ray's two throws, in the source's joint roles, form a
//!    [`TemplateLibrary`]: a planner given it ([`Planner::with_templates`]) starts each target
//!    from the throw that lands nearest to it, which plans the region's far corners that a
//!    single source cannot reach within the planner's budget.

use ballistic_fwd::{
    ActiveCurve, Encoding, EncodingConfig, ForwardData, ForwardModel, ForwardModelConfig,
    JointConfig, JointRole, PenaltyWeights, ThrowConfiguration,
};
use cmaes::{BoundHandling, Bounds, CmaesConfig, Restarts, StopConfig};
use kinematics::nalgebra::{Matrix6xX, Vector3};
use kinematics::{JointKind, Model, Pose};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

use crate::config::{DEFAULT_POSITION_MARGIN, PlannerConfig, ReleaseBounds, invalid};
use crate::error::PlanError;
use crate::keep_out::{KeepOut, KeepOutConfig, KeepOutData};
use crate::planner::Planner;
use crate::region::Region;
use crate::templates::TemplateLibrary;

/// A candidate whose throw cannot be followed to the bin's plane costs this much (plus its
/// penalty, which leads back to valid throws).
const FAILED: f64 = 1e3;
/// Weight of the sideways miss from a ray in the reach objective (per metre).
const WEIGHT: f64 = 10.0;
/// Weight of the Eq. 10 penalty and of a release outside its bounds in the reach objective:
/// above what a metre of reach gains from exceeding a bound by a unit, so that the best throw
/// keeps to the bounds.
const BOUND_WEIGHT: f64 = 100.0;
/// How far a reach search's best throw may stray over a bound (units of the penalty: 10⁻³
/// rad/s is far inside the velocity margin; the source is re-planned exactly).
const SLACK: f64 = 1e-3;
/// A joint whose start and end differ by less than this is fixed in the source \[rad or m\].
const STILL: f64 = 0.02;
/// The half-width searched for a joint without position limits \[rad or m\].
const UNBOUNDED_HALF_RANGE: f64 = std::f64::consts::PI;
/// A reach search that gains less than this over its history window restarts \[m\].
const STALL: f64 = 1e-3;
/// Clearance the reach searches keep beyond the keep-out margin \[m\].
const SEARCH_CLEARANCE: f64 = 0.002;
/// The reduced curves' inner control times.
const INNER_TIMES: [f64; 4] = [0.2, 0.4, 0.6, 0.8];

/// Settings of [`first_throw`]; all serde with defaults.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct FirstThrowConfig {
    /// Height of the bin's rim in the world frame \[m\]. Default: 0.34 (the paper's bin, §7).
    pub bin_height: f64,
    /// Fraction of each joint's velocity limit the searched throws may use, in `(0, 1]`: the
    /// margin a real controller needs. Default: 0.9.
    pub velocity_scale: f64,
    /// Fraction of each bounded joint's range the searched throws keep clear of its position
    /// limits, in `[0, 0.25]`. Default: [`DEFAULT_POSITION_MARGIN`] (the planner's).
    pub position_margin: f64,
    /// Bounds on the release velocity's elevation above the horizontal \[rad\]. Default:
    /// `[0, 1.2]` (0° to 69°: no throw downwards).
    pub elevation: [f64; 2],
    /// The shortest horizontal flight from release to landing, along the throw's direction,
    /// that counts as a throw \[m\]: a robot whose farthest throw carries the ball less than
    /// this cannot throw, and the region's nearest landings are this far ahead of the release.
    /// Default: 0.3.
    pub min_carry: f64,
    /// The slowest release that counts as a throw \[m/s\]: an arm whose farthest throw lets the
    /// ball go slower only drops it. Default: 1.5.
    pub min_release_speed: f64,
    /// Half-width of the region's fan of directions about +x \[rad\], in `(0, π/2]`. Default:
    /// 1.2 (±69°).
    pub max_azimuth: f64,
    /// Directions of the region's fan (odd numbers include +x itself), in `[2, 64]`. Default: 9.
    pub rays: usize,
    /// Where the source lands between the nearest (0) and the farthest (1) landing along +x.
    /// Default: 0.5.
    pub nominal: f64,
    /// Fraction of each ray's span the region keeps clear at both ends, in `[0, 0.4]`.
    /// Default: 0.1.
    pub margin: f64,
    /// Evaluation budget of the search for the farthest throw, in `[1000, 10⁸]`. Default:
    /// 120 000 (with 40 000 the farthest throw found depended on the seed: the UR5's 2.0-2.8 m
    /// over seeds 0-4, 2.85-2.86 m with 120 000).
    pub max_evaluations: u64,
    /// Evaluation budget of each search of a ray (its farthest throw, its nearest), in
    /// `[100, 10⁷]`; the nearest throw along +x and the source get five times as much.
    /// Default: 2000.
    pub ray_evaluations: u64,
    /// Seed of every random choice.
    pub seed: u64,
    /// What the arm keeps clear of in every throw searched, the source and the region's
    /// templates: by default the table a mounted arm stands on (as the planner's
    /// [`PlannerConfig::keep_out`]).
    pub keep_out: KeepOutConfig,
}

impl Default for FirstThrowConfig {
    fn default() -> Self {
        FirstThrowConfig {
            bin_height: 0.34,
            velocity_scale: 0.9,
            position_margin: DEFAULT_POSITION_MARGIN,
            elevation: [0.0, 1.2],
            min_carry: 0.3,
            min_release_speed: 1.5,
            max_azimuth: 1.2,
            rays: 9,
            nominal: 0.5,
            margin: 0.1,
            max_evaluations: 120_000,
            ray_evaluations: 2000,
            seed: 0,
            keep_out: KeepOutConfig::default(),
        }
    }
}

impl FirstThrowConfig {
    /// Reads settings from JSON (unknown fields are errors, missing ones take their defaults)
    /// and checks them: [`PlanError::ConfigJson`] for JSON that does not parse into the
    /// settings (with its line and column), [`PlanError::InvalidConfig`] for a value out of range.
    pub fn from_json(text: &str) -> Result<FirstThrowConfig, PlanError> {
        let c: FirstThrowConfig = serde_json::from_str(text).map_err(PlanError::ConfigJson)?;
        c.validate()?;
        Ok(c)
    }

    /// Checks every setting.
    pub fn validate(&self) -> Result<(), PlanError> {
        if !self.bin_height.is_finite() {
            return Err(invalid(
                "bin_height",
                format!("{} must be finite", self.bin_height),
            ));
        }
        if !(self.velocity_scale > 0.0 && self.velocity_scale <= 1.0) {
            return Err(invalid(
                "velocity_scale",
                format!("{} must be in (0, 1]", self.velocity_scale),
            ));
        }
        if !(0.0..=0.25).contains(&self.position_margin) {
            return Err(invalid(
                "position_margin",
                format!("{} must be in [0, 0.25]", self.position_margin),
            ));
        }
        let [lo, hi] = self.elevation;
        let half_pi = std::f64::consts::FRAC_PI_2;
        if !(lo.is_finite() && hi.is_finite() && -half_pi <= lo && lo < hi && hi <= half_pi) {
            return Err(invalid(
                "elevation",
                format!("[{lo}, {hi}] must satisfy −π/2 ≤ min < max ≤ π/2"),
            ));
        }
        if !(self.min_carry.is_finite() && self.min_carry >= 0.0) {
            return Err(invalid(
                "min_carry",
                format!("{} must be ≥ 0", self.min_carry),
            ));
        }
        if !(self.min_release_speed.is_finite() && self.min_release_speed >= 0.0) {
            return Err(invalid(
                "min_release_speed",
                format!("{} m/s must be ≥ 0", self.min_release_speed),
            ));
        }
        if !(self.max_azimuth > 0.0 && self.max_azimuth <= half_pi) {
            return Err(invalid(
                "max_azimuth",
                format!("{} must be in (0, π/2]", self.max_azimuth),
            ));
        }
        if !(2..=64).contains(&self.rays) {
            return Err(invalid("rays", format!("{} must be in [2, 64]", self.rays)));
        }
        if !(0.0..=1.0).contains(&self.nominal) {
            return Err(invalid(
                "nominal",
                format!("{} must be in [0, 1]", self.nominal),
            ));
        }
        if !(0.0..=0.4).contains(&self.margin) {
            return Err(invalid(
                "margin",
                format!("{} must be in [0, 0.4]", self.margin),
            ));
        }
        self.keep_out.validate()?;
        if !(100..=10_000_000).contains(&self.ray_evaluations) {
            return Err(invalid(
                "ray_evaluations",
                format!("{} must be in [100, 10^7]", self.ray_evaluations),
            ));
        }
        if !(1000..=100_000_000).contains(&self.max_evaluations) {
            return Err(invalid(
                "max_evaluations",
                format!("{} must be in [1000, 10^8]", self.max_evaluations),
            ));
        }
        Ok(())
    }
}

/// One ray's reach.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Reach {
    /// Direction from the region's origin, about +x, counter-clockwise \[rad\].
    pub azimuth: f64,
    /// Distance of the nearest landing along it \[m\].
    pub nearest: f64,
    /// Distance of the farthest landing along it \[m\].
    pub farthest: f64,
}

/// What [`first_throw`] found.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct FirstThrow {
    /// The source throw configuration: a throw that lands `landing`, within the velocity margin.
    pub source: ThrowConfiguration,
    /// Where the source lands \[m\].
    pub landing: [f64; 2],
    /// The farthest landing from the region's origin found along +x \[m\].
    pub best_distance: f64,
    /// The reachable region (shrunk by the margin).
    pub region: Region,
    /// Each ray's reach, from −`max_azimuth` to +`max_azimuth` (rays that found no throw are
    /// left out).
    pub reach: Vec<Reach>,
    /// The source and every ray's nearest and farthest throw (in the source's joint roles, with
    /// their predicted landings): give them to the planner ([`Planner::with_templates`]) so that
    /// a plan starts from the one that lands nearest its target.
    pub templates: TemplateLibrary,
    /// The aiming joint, if the chain has one.
    pub aiming_joint: Option<String>,
    /// Forward-model evaluations spent.
    pub evaluations: u64,
}

/// Where each entry of the encoding's vector comes from in the reduced search vector.
#[derive(Clone, Copy, Debug)]
enum Source {
    Reduced(usize),
    Constant(f64),
}

/// The reduced family of throws: per moving joint a start, an end and a duration, plus the aim.
struct Family {
    forward: ForwardModel,
    encoding: Encoding,
    weights: PenaltyWeights,
    /// Encoding index ← reduced index or constant.
    map: Vec<Source>,
    /// The reduced indices holding each revolute joint's positions whose range spans more than
    /// a full turn (the aim, or a swing's start and end): such a joint can be turned by 2π.
    turns: Vec<Vec<usize>>,
    lower: Vec<f64>,
    upper: Vec<f64>,
    /// Reduced index of the aim angle, and the sign of the aiming axis along +z.
    aim: Option<(usize, f64)>,
    /// The aiming joint's index in the chain.
    aim_joint: Option<usize>,
    origin: [f64; 2],
    /// The release elevation bounds (the only bound set).
    release: ReleaseBounds,
    min_carry: f64,
    /// The rest posture, the tool pose there and its Jacobian.
    rest: Vec<f64>,
    rest_tip: Pose,
    rest_jacobian: Matrix6xX<f64>,
    /// What the arm keeps clear of (`None`: nothing).
    keep_out: Option<KeepOut>,
}

/// How hard one reach search tries: its step size (a fraction of each range), evaluation
/// budget, IPOP restarts and seed.
#[derive(Clone, Copy, Debug)]
struct Effort {
    sigma: f64,
    budget: u64,
    restarts: u32,
    seed: u64,
}

/// What one reach search minimises.
#[derive(Clone, Copy, Debug)]
enum Goal {
    Farthest,
    Nearest,
    /// Land this far along the ray \[m\].
    At(f64),
}

impl Family {
    /// `z` with every joint that can turn by a full turn moved by whole turns towards the middle
    /// of its range (the same poses, so the same throw): a throw found near a ±2π limit would
    /// otherwise have no room to aim or swing on that side.
    fn centred(&self, mut z: Vec<f64>) -> Vec<f64> {
        use std::f64::consts::TAU;
        for slots in &self.turns {
            let centre = slots.iter().map(|&k| z[k]).sum::<f64>() / slots.len() as f64;
            let (lo, hi) = (self.lower[slots[0]], self.upper[slots[0]]);
            let shift = TAU * ((0.5 * (lo + hi) - centre) / TAU).round();
            if shift != 0.0 && slots.iter().all(|&k| (lo..=hi).contains(&(z[k] + shift))) {
                for &k in slots {
                    z[k] += shift;
                }
            }
        }
        z
    }

    fn expand(&self, z: &[f64], x: &mut [f64]) {
        for (xi, s) in x.iter_mut().zip(&self.map) {
            *xi = match *s {
                Source::Reduced(k) => z[k],
                Source::Constant(v) => v,
            };
        }
    }

    /// The reach objective of `z` along the unit direction `u`, and the landing.
    fn score(
        &self,
        (data, kd): (&mut ForwardData, &mut Option<KeepOutData>),
        x: &mut [f64],
        z: &[f64],
        u: [f64; 2],
        goal: Goal,
    ) -> (f64, Option<Landing>) {
        self.expand(z, x);
        let penalty = self.encoding.penalty(x, &self.weights).unwrap_or(FAILED);
        let Ok(p) = self.forward.predict_encoded(data, &self.encoding, x) else {
            return (FAILED + penalty, None);
        };
        let r = &p.release;
        let off_elevation = self.release.violation(r.position, r.velocity);
        let into_table = match (&self.keep_out, kd.as_mut()) {
            (Some(k), Some(kd)) => k
                .violation(self.forward.model(), kd, data.motions())
                .unwrap_or(FAILED),
            _ => 0.0,
        };
        // The flight's horizontal progress along the ray.
        let carry = (p.landing[0] - r.position[0]) * u[0] + (p.landing[1] - r.position[1]) * u[1];
        let rel = [p.landing[0] - self.origin[0], p.landing[1] - self.origin[1]];
        let along = rel[0] * u[0] + rel[1] * u[1];
        let sideways = (-rel[0] * u[1] + rel[1] * u[0]).abs();
        // Every throw carries the ball forward; the nearest also lands that far ahead.
        let short = match goal {
            Goal::Farthest | Goal::At(_) => (self.min_carry - carry).max(0.0),
            Goal::Nearest => (self.min_carry - carry)
                .max(self.min_carry - along)
                .max(0.0),
        };
        let miss = match goal {
            Goal::Farthest => -along,
            Goal::Nearest => along,
            Goal::At(d) => (along - d).abs(),
        };
        // The arm into its table counts like a release outside its bounds.
        let bounds = penalty + off_elevation + into_table + short;
        let f = miss + WEIGHT * sideways + BOUND_WEIGHT * bounds;
        // An optimum of an exact penalty sits on the boundary, within rounding of it.
        let clean = bounds <= SLACK;
        let [vx, vy, vz] = r.velocity;
        let landing = Landing {
            along,
            sideways,
            carry,
            clean,
            speed: vx.hypot(vy).hypot(vz),
            limits: penalty,
            elevation: off_elevation,
            into_table,
        };
        (f, Some(landing))
    }

    /// The best `goal` throw along `u` from `z0`.
    fn search(
        &self,
        z0: &[f64],
        (u, goal): ([f64; 2], Goal),
        effort: Effort,
    ) -> Result<(Vec<f64>, Option<Landing>, u64), PlanError> {
        let Effort {
            sigma,
            budget,
            restarts,
            seed,
        } = effort;
        let scale: Vec<f64> = self
            .lower
            .iter()
            .zip(&self.upper)
            .map(|(lo, hi)| hi - lo)
            .collect();
        let config = CmaesConfig {
            sigma_scaling: Some(scale),
            bounds: Some(Bounds {
                lower: self.lower.clone(),
                upper: self.upper.clone(),
            }),
            bound_handling: BoundHandling::Transform,
            stop: StopConfig {
                max_evaluations: Some(budget),
                // No metre-scale progress in the history window: restart (IPOP) rather than
                // creep along the penalty's edge until the budget is spent.
                tol_hist_fun: Some(STALL),
                ..StopConfig::default()
            },
            ..CmaesConfig::default()
        };
        let mut data = self.forward.make_data();
        let mut kd = self
            .keep_out
            .as_ref()
            .map(|k| k.make_data(self.forward.model()));
        let mut x = vec![0.0; self.encoding.len()];
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let report = cmaes::minimize_with_restarts(
            &config,
            z0,
            sigma,
            Restarts::Ipop {
                max_restarts: restarts,
                factor: 2.0,
            },
            &mut rng,
            |z| self.score((&mut data, &mut kd), &mut x, z, u, goal).0,
        )?;
        // CMA-ES returns the best point it sampled, which can be worse than where it started (a
        // reach optimum sits on the penalty's edge, and a ray starts from its neighbour's): keep
        // the start then, so that a ray never reaches less than its neighbour turned towards it.
        let start = self.score((&mut data, &mut kd), &mut x, z0, u, goal);
        let best = self.score((&mut data, &mut kd), &mut x, &report.best_x, u, goal);
        let evaluations = report.evaluations + 1;
        if start.0 < best.0 {
            return Ok((z0.to_vec(), start.1, evaluations));
        }
        Ok((report.best_x, best.1, evaluations))
    }

    /// The family's throw `z` as the encoding decodes it (every moving joint active).
    fn decoded(&self, z: &[f64]) -> Result<ThrowConfiguration, PlanError> {
        let mut x = vec![0.0; self.encoding.len()];
        self.expand(z, &mut x);
        Ok(self.encoding.decode(&x)?)
    }

    /// The throw configuration of `z` with the joint roles of `like` (a joint fixed there is
    /// fixed here too, where `like` holds it).
    fn configuration_like(
        &self,
        z: &[f64],
        like: &ThrowConfiguration,
    ) -> Result<ThrowConfiguration, PlanError> {
        let c = self.decoded(z)?;
        let joints = c
            .joints()
            .iter()
            .zip(like.joints())
            .map(|(j, l)| match l.role {
                JointRole::Fixed(_) => l.clone(),
                _ => j.clone(),
            })
            .collect();
        Ok(ThrowConfiguration::new(joints)?.with_release(*c.release()))
    }

    /// The throw configuration of `z`; joints that move less than [`STILL`] are fixed.
    fn configuration(&self, z: &[f64]) -> Result<ThrowConfiguration, PlanError> {
        let c = self.decoded(z)?;
        let joints = c
            .joints()
            .iter()
            .map(|j| match j.role {
                JointRole::Active(a) if (a.end - a.start).abs() < STILL => JointConfig {
                    name: j.name.clone(),
                    role: JointRole::Fixed(0.5 * (a.start + a.end)),
                },
                _ => j.clone(),
            })
            .collect();
        Ok(ThrowConfiguration::new(joints)?.with_release(*c.release()))
    }
}

/// The throws a ray's searches start from: the farthest and the nearest of the ray at `azimuth`.
#[derive(Clone, Debug)]
struct Start {
    azimuth: f64,
    far: Vec<f64>,
    near: Vec<f64>,
}

/// Runs `a` and `b`, in parallel with the `rayon` feature.
fn both<A: Send, B: Send>(a: impl FnOnce() -> A + Send, b: impl FnOnce() -> B + Send) -> (A, B) {
    #[cfg(feature = "rayon")]
    return rayon::join(a, b);
    #[cfg(not(feature = "rayon"))]
    return (a(), b());
}

/// A throw's landing as the reach search sees it.
#[derive(Clone, Copy, Debug)]
struct Landing {
    along: f64,
    sideways: f64,
    carry: f64,
    /// Within the velocity margin, the elevation bounds, the keep-out and the shortest carry.
    clean: bool,
    /// The release speed \[m/s\].
    speed: f64,
    /// The Eq. 10 penalty (joint limits, timing).
    limits: f64,
    /// How far the release lies outside the elevation bounds \[rad\].
    elevation: f64,
    /// How deep the arm goes into the keep-out's margin \[m\].
    into_table: f64,
}

/// Finds a source throw for `model` (tool frame at the ball's centre; mounted with
/// `Model::with_base` if its base is not on the floor) and the forward-model settings
/// `forward` (its aperture axis and release rule; its bin height is replaced by
/// `config.bin_height`), and the region of the floor it can reach (module docs).
///
/// Errors: [`PlanError::CannotThrow`] when the farthest throw found carries the ball less than
/// [`FirstThrowConfig::min_carry`] (a slow arm can only drop it), with the best distance;
/// [`PlanError::SourceNotPlanned`] when the planner cannot aim a throw at the source point
/// (throws too hard for its room below the velocity limits), [`PlanError::NoRegion`] when too
/// few directions have throws; a setting out of range; a chain with no joint that can move.
pub fn first_throw(
    model: &Model,
    forward: &ForwardModelConfig,
    config: &FirstThrowConfig,
) -> Result<FirstThrow, PlanError> {
    config.validate()?;
    let forward_config = ForwardModelConfig {
        bin_height: config.bin_height,
        ..forward.clone()
    };
    let family = family(model, &forward_config, config)?;
    let z0 = initial_throw(model, &family);
    let ahead = [1.0, 0.0];
    let budget = config.max_evaluations;
    let (far_z, far, mut evaluations) = family.search(
        &z0,
        (ahead, Goal::Farthest),
        Effort {
            sigma: 0.2,
            budget,
            restarts: 4,
            seed: config.seed,
        },
    )?;
    // Away from ±2π limits: the same throw, with room to aim to both sides.
    let far_z = family.centred(far_z);
    let best_distance = far.map_or(0.0, |l| l.along);
    match far {
        Some(l) if l.clean && l.sideways < 0.01 && l.speed >= config.min_release_speed => {}
        _ => {
            return Err(PlanError::CannotThrow {
                best_distance,
                carry: far.map_or(0.0, |l| l.carry),
                min_carry: config.min_carry,
                origin: family.origin,
                reason: cannot_throw_reason(far, family.origin, config),
                hint: cannot_throw_hint(model, family.aim_joint, config),
            });
        }
    }
    // The other searches along +x start from the farthest throw, with five rays' budgets.
    let from_far = |goal, sigma, seed| {
        let budget = 5 * config.ray_evaluations;
        let effort = Effort {
            sigma,
            budget,
            restarts: 2,
            seed,
        };
        family.search(&far_z, (ahead, goal), effort)
    };
    let (near_z, near, e) = from_far(Goal::Nearest, 0.1, config.seed + 1)?;
    evaluations += e;
    let nearest = near.filter(|l| l.clean).map_or(best_distance, |l| l.along);

    // The source: a throw of the family that lands at the nominal point, then planned there
    // exactly with the planner's own search.
    let d = nearest + config.nominal * (best_distance - nearest);
    let (at_z, _, e) = from_far(Goal::At(d), 0.05, config.seed + 2)?;
    evaluations += e;
    let rough = family.configuration(&at_z)?;
    let target = [family.origin[0] + d, family.origin[1]];
    // Around the target, wherever the robot stands in the world (behind the origin too).
    let [tx, ty] = target;
    let around = Region {
        polygon: vec![
            [tx - 1.0, ty - 1.0],
            [tx + 1.0, ty - 1.0],
            [tx + 1.0, ty + 1.0],
            [tx - 1.0, ty + 1.0],
        ],
        bin_height: config.bin_height,
        origin: family.origin,
    };
    let planner_config = PlannerConfig {
        bin_height: config.bin_height,
        region: Some(around),
        encoding: EncodingConfig {
            velocity_scale: config.velocity_scale,
            position_margin: config.position_margin,
            ..EncodingConfig::default()
        },
        // The source rises as the searched throws do.
        release: family.release,
        seed: config.seed,
        keep_out: config.keep_out.clone(),
        // The source is where plans start, not a throw to make: the first that lands there.
        robust: None,
        ..PlannerConfig::default()
    };
    let planner = Planner::new(model.clone(), forward_config, rough, planner_config)?;
    // The source need not land exactly there: a feasible throw within SOURCE_NEAR_MISS of it
    // is as good a source (a long chain's farthest throws are hard to aim to the millimetre).
    let plan = match planner.plan_within(target, SOURCE_NEAR_MISS) {
        Ok(plan) => plan,
        // The farthest throw was found, but the planner cannot aim one there: in the user's
        // terms, not the search's (a 30-joint chain at 90 % of its velocity limits).
        Err(PlanError::Unreachable { distance, .. }) => {
            let missed = if distance.is_finite() {
                format!("its closest throw lands {distance:.2} m from it")
            } else {
                "none of the throws it tried keeps within the joints' limits".to_string()
            };
            return Err(PlanError::SourceNotPlanned {
                best_distance,
                source_distance: d,
                missed,
                hint: format!(
                    "throws this hard leave the planner no room within the velocity limits: give \
                     a lower velocity scale (now {}; e.g. 0.5)",
                    config.velocity_scale
                ),
            });
        }
        Err(e) => return Err(e),
    };
    evaluations += plan.evaluations;

    // The region: each ray's nearest and farthest throw, from those along +x turned towards it.
    let turned = |z: &[f64], azimuth: f64| {
        let mut z = z.to_vec();
        if let Some((i, sign)) = family.aim {
            z[i] = (z[i] + sign * azimuth).clamp(family.lower[i], family.upper[i]);
        }
        z
    };
    // Outwards from the ray nearest +x, each ray starting from its neighbour's throws (the
    // reach changes smoothly with the direction); the two sides in parallel with `rayon`.
    let azimuths: Vec<f64> = (0..config.rays)
        .map(|k| {
            -config.max_azimuth + 2.0 * config.max_azimuth * k as f64 / (config.rays - 1) as f64
        })
        .collect();
    let centre = (0..config.rays)
        .min_by(|&a, &b| azimuths[a].abs().total_cmp(&azimuths[b].abs()))
        .unwrap_or(0);
    let ray_budget = config.ray_evaluations;
    // A ray's reach and the throws that reach it, if its searches found both ends on it.
    let ray = |k: usize, start: &Start| -> Result<(Option<(Reach, Start)>, u64), PlanError> {
        let azimuth = azimuths[k];
        let u = [azimuth.cos(), azimuth.sin()];
        let seed = config.seed + 10 + 2 * k as u64;
        let effort = |seed| Effort {
            sigma: 0.05,
            budget: ray_budget,
            restarts: 1,
            seed,
        };
        let turn = azimuth - start.azimuth;
        let (z_far, z_near) = (turned(&start.far, turn), turned(&start.near, turn));
        let (far, near) = both(
            || family.search(&z_far, (u, Goal::Farthest), effort(seed)),
            || family.search(&z_near, (u, Goal::Nearest), effort(seed + 1)),
        );
        let ((best_far, far, e1), (best_near, near, e2)) = (far?, near?);
        let on_ray = |l: Option<Landing>| l.filter(|l| l.clean && l.sideways < 0.01);
        let found = match (on_ray(far), on_ray(near)) {
            (Some(f), Some(n)) if f.along > n.along => Some((
                Reach {
                    azimuth,
                    nearest: n.along,
                    farthest: f.along,
                },
                Start {
                    azimuth,
                    far: best_far,
                    near: best_near,
                },
            )),
            _ => None,
        };
        Ok((found, e1 + e2))
    };
    // One side of the fan, in order, each ray from the last one that found its reach.
    type Side = (Vec<Option<(Reach, Start)>>, u64);
    let side = |rays: Vec<usize>, mut start: Start| -> Result<Side, PlanError> {
        let mut found = Vec::with_capacity(rays.len());
        let mut evaluations = 0;
        for k in rays {
            let (reached, e) = ray(k, &start)?;
            evaluations += e;
            if let Some((_, next)) = &reached {
                start = next.clone();
            }
            found.push(reached);
        }
        Ok((found, evaluations))
    };
    let along_x = Start {
        azimuth: 0.0,
        far: far_z.clone(),
        near: near_z,
    };
    let (mid, e) = ray(centre, &along_x)?;
    evaluations += e;
    let start = mid.as_ref().map_or(along_x, |(_, s)| s.clone());
    let (right, left) = both(
        || side((centre + 1..config.rays).collect(), start.clone()),
        || side((0..centre).rev().collect(), start.clone()),
    );
    let ((right, e_right), (left, e_left)) = (right?, left?);
    evaluations += e_right + e_left;
    // From −max_azimuth to +max_azimuth.
    let (reach, throws): (Vec<Reach>, Vec<Start>) = left
        .into_iter()
        .rev()
        .chain([mid])
        .chain(right)
        .flatten()
        .unzip();
    if reach.len() < 2 {
        return Err(PlanError::NoRegion {
            reason: format!(
                "it throws along +x, but only {} of the {} directions within ±{:.0}° have a \
                 throw that lands on them ({}): plan along +x with an operating range instead",
                reach.len(),
                config.rays,
                config.max_azimuth.to_degrees(),
                match &family.aim_joint {
                    Some(i) => format!("aiming joint {}", model.joints()[*i].name()),
                    None => "no joint turns the throw about the vertical".to_string(),
                }
            ),
        });
    }
    let region = region_of(&reach, family.origin, config)?;
    // Every ray's nearest and farthest throw, in the source's family, as templates: a plan
    // starts from the throw that lands nearest its target, not from the source across the region.
    let mut templates = TemplateLibrary::new();
    let mut add = |configuration, landing| {
        // A predicted landing is finite, which is all `add` checks.
        templates
            .add(configuration, landing)
            .map_err(|e| invalid("templates", e.to_string()))
    };
    add(plan.configuration.clone(), plan.predicted_landing)?;
    for z in throws.iter().flat_map(|t| [&t.far, &t.near]) {
        let configuration = family.configuration_like(z, &plan.configuration)?;
        if let Ok((p, _)) = planner.predict(&configuration) {
            add(configuration, p.landing)?;
        }
    }
    Ok(FirstThrow {
        source: plan.configuration,
        landing: plan.predicted_landing,
        best_distance,
        region,
        reach,
        templates,
        aiming_joint: family
            .aim_joint
            .map(|i| model.joints()[i].name().to_string()),
        evaluations,
    })
}

/// The polygon through the rays' shrunk nearest and farthest landings, counter-clockwise.
fn region_of(
    reach: &[Reach],
    origin: [f64; 2],
    config: &FirstThrowConfig,
) -> Result<Region, PlanError> {
    let point = |r: &Reach, d: f64| {
        [
            origin[0] + d * r.azimuth.cos(),
            origin[1] + d * r.azimuth.sin(),
        ]
    };
    let shrink = |r: &Reach| config.margin * (r.farthest - r.nearest);
    // Outer arc with the azimuth rising (counter-clockwise about the origin), inner arc back.
    let mut polygon: Vec<[f64; 2]> = reach
        .iter()
        .map(|r| point(r, r.farthest - shrink(r)))
        .collect();
    polygon.extend(reach.iter().rev().map(|r| point(r, r.nearest + shrink(r))));
    let region = Region {
        polygon,
        bin_height: config.bin_height,
        origin,
    };
    region.validate().map_err(|reason| PlanError::NoRegion {
        reason: format!("the reachable directions do not enclose a region ({reason})"),
    })?;
    Ok(region)
}

/// The first revolute joint whose axis is within 25° of vertical, from the Jacobian `jac` at the
/// rest posture.
fn aiming_joint(model: &Model, jac: &Matrix6xX<f64>) -> Option<usize> {
    model.joints().iter().enumerate().position(|(i, j)| {
        j.kind() != JointKind::Prismatic
            && jac[(5, i)].abs() >= 25f64.to_radians().cos()
            && j.limits().upper - j.limits().lower >= 0.5
    })
}

/// Every joint in the middle of its limits (0 without limits).
pub(crate) fn rest_posture(model: &Model) -> Vec<f64> {
    model
        .joints()
        .iter()
        .map(|j| {
            let l = j.limits();
            if l.lower.is_finite() && l.upper.is_finite() {
                0.5 * (l.lower + l.upper)
            } else {
                0.0
            }
        })
        .collect()
}

/// The joint's search range: its limits less the encoding's position margin, or ±π about the
/// rest posture without them.
fn joint_range(encoding: &EncodingConfig, lower: f64, upper: f64, rest: f64) -> [f64; 2] {
    if lower.is_finite() && upper.is_finite() {
        let (lo, hi) = encoding.position_range(lower, upper);
        [lo, hi]
    } else {
        [rest - UNBOUNDED_HALF_RANGE, rest + UNBOUNDED_HALF_RANGE]
    }
}

fn family(
    model: &Model,
    forward: &ForwardModelConfig,
    config: &FirstThrowConfig,
) -> Result<Family, PlanError> {
    let q = rest_posture(model);
    let mut data = model.make_data();
    let (tip, jac) = kinematics::forward_with_jacobian(model, &mut data, &q)?;
    let (tip, jac) = (*tip, jac.clone());
    let aim = aiming_joint(model, &jac);
    if model.dof() == 0 || (model.dof() == 1 && aim.is_some()) {
        return Err(invalid(
            "chain",
            format!(
                "{} → {} has no joint that can swing the ball",
                model.base(),
                model.tip()
            ),
        ));
    }
    // The velocity limits bound how hard the family throws: a swinging joint without one would
    // make the farthest throw unbounded (the aiming joint holds still).
    if let Some((_, j)) = model.joints().iter().enumerate().find(|&(i, j)| {
        let v = j.limits().velocity;
        Some(i) != aim && !(v.is_finite() && v > 0.0)
    }) {
        return Err(invalid(
            "chain",
            format!(
                "joint {:?} has no velocity limit: the farthest throw is bounded by the joints' \
                 velocity limits; give it one in the URDF (<limit velocity=\"...\"/>)",
                j.name()
            ),
        ));
    }
    let encoding_config = EncodingConfig {
        velocity_scale: config.velocity_scale,
        position_margin: config.position_margin,
        shape: false,
        ..EncodingConfig::default()
    };
    let [dmin, dmax] = encoding_config.duration;
    let template_joints = model
        .joints()
        .iter()
        .enumerate()
        .map(|(i, j)| JointConfig {
            name: j.name().to_string(),
            role: if Some(i) == aim {
                JointRole::Aiming(q[i])
            } else {
                JointRole::Active(s_curve(q[i], q[i], 1.0))
            },
        })
        .collect();
    let template = ThrowConfiguration::new(template_joints)?;
    let forward_model = ForwardModel::new(model.clone(), forward.clone())?;
    let encoding = Encoding::new(model, &template, &encoding_config)?;
    let (mut map, mut lower, mut upper) = (Vec::new(), Vec::new(), Vec::new());
    let mut turns = Vec::new();
    let full_turn = |j: &kinematics::ChainJoint| {
        let l = j.limits();
        j.kind() == JointKind::Revolute && l.upper - l.lower > std::f64::consts::TAU
    };
    let mut aim_slot = None;
    let mut push = |lo: f64, hi: f64| {
        lower.push(lo);
        upper.push(hi);
        lower.len() - 1
    };
    for (i, j) in model.joints().iter().enumerate() {
        let l = j.limits();
        let [lo, hi] = joint_range(&encoding_config, l.lower, l.upper, q[i]);
        if hi.partial_cmp(&lo) != Some(std::cmp::Ordering::Greater) {
            return Err(invalid(
                "chain",
                format!(
                    "joint {:?} cannot move: its limits [{}, {}] leave no range to throw with \
                     (after the {} % position margin); make it a fixed joint in the URDF, or \
                     give it a range",
                    j.name(),
                    l.lower,
                    l.upper,
                    100.0 * config.position_margin
                ),
            ));
        }
        if Some(i) == aim {
            let k = push(lo, hi);
            map.push(Source::Reduced(k));
            aim_slot = Some(k);
            if full_turn(j) {
                turns.push(vec![k]);
            }
            continue;
        }
        let (s, e, d) = (push(lo, hi), push(lo, hi), push(dmin, dmax));
        if full_turn(j) {
            turns.push(vec![s, e]);
        }
        // start, end, t1, t2, p2, t3, p3, t4, duration (the encoding's order).
        map.extend([
            Source::Reduced(s),
            Source::Reduced(e),
            Source::Constant(INNER_TIMES[0]),
            Source::Constant(INNER_TIMES[1]),
            Source::Reduced(s),
            Source::Constant(INNER_TIMES[2]),
            Source::Reduced(e),
            Source::Constant(INNER_TIMES[3]),
            Source::Reduced(d),
        ]);
    }
    debug_assert_eq!(map.len(), encoding.len());
    // The aiming axis: its sign along +z and where it meets the floor.
    let (aim_slot, origin) = match (aim, aim_slot) {
        (Some(i), Some(k)) => (Some((k, jac[(5, i)].signum())), axis_point(&tip, &jac, i)),
        _ => {
            let b = model.base_placement().translation;
            (None, [b.x, b.y])
        }
    };
    Ok(Family {
        forward: forward_model,
        encoding,
        weights: PenaltyWeights::default(),
        map,
        turns,
        lower,
        upper,
        aim: aim_slot,
        aim_joint: aim,
        origin,
        release: ReleaseBounds {
            elevation: Some(config.elevation),
            ..ReleaseBounds::default()
        },
        min_carry: config.min_carry,
        rest: q,
        rest_tip: tip,
        rest_jacobian: jac,
        // The reach searches' best throws sit on their penalty's edge: 2 mm more clearance
        // there keeps the margin in the throws the planner then starts from.
        keep_out: KeepOut::new(
            model,
            &KeepOutConfig {
                margin: config.keep_out.margin + SEARCH_CLEARANCE,
                ..config.keep_out.clone()
            },
        )?,
    })
}

/// The world `[x, y]` of joint `i`'s axis, from the tool pose `tip` and its Jacobian `jac`.
fn axis_point(tip: &Pose, jac: &Matrix6xX<f64>, i: usize) -> [f64; 2] {
    // The origin of joint i is where the tip Jacobian's columns pivot: recover it from the
    // linear column `z × (p − o)` and the tip `p`.
    let z = Vector3::new(jac[(3, i)], jac[(4, i)], jac[(5, i)]);
    let v = Vector3::new(jac[(0, i)], jac[(1, i)], jac[(2, i)]);
    // With r = p − o and a unit z: z × v = z × (z × r) = z (z·r) − r, so p + z × v is a point
    // of the axis.
    let r_perp = -z.cross(&v);
    let o = tip.translation - r_perp;
    [o.x, o.y]
}

/// `start → end` in `duration` by the reduced family's S-curve.
fn s_curve(start: f64, end: f64, duration: f64) -> ActiveCurve {
    ActiveCurve {
        start,
        end,
        t1: INNER_TIMES[0],
        t2: INNER_TIMES[1],
        p2: start,
        t3: INNER_TIMES[2],
        p3: end,
        t4: INNER_TIMES[3],
        duration,
    }
}

/// A first guess that moves the ball along the aperture axis: each joint swings through a
/// third of its range (at most 1 rad) in the direction that speeds the ball along the axis, at
/// about half its velocity limit.
fn initial_throw(model: &Model, family: &Family) -> Vec<f64> {
    let (q, jac) = (&family.rest, &family.rest_jacobian);
    // The forward model checked the axis; scaled first, so that a huge one does not overflow.
    let axis =
        kinematics::unit_vector(family.forward.config().aperture_axis).unwrap_or_else(Vector3::z);
    let a = family.rest_tip.rotation * axis;
    let a = [a.x, a.y, a.z];
    let mut z = vec![0.0; family.lower.len()];
    let mut k = 0;
    for (i, j) in model.joints().iter().enumerate() {
        if family.aim.is_some_and(|(slot, _)| slot == k) {
            z[k] = q[i];
            k += 1;
            continue;
        }
        let (lo, hi) = (family.lower[k], family.upper[k]);
        let along = jac[(0, i)] * a[0] + jac[(1, i)] * a[1] + jac[(2, i)] * a[2];
        let half = ((hi - lo) / 6.0).min(0.5);
        let s = if along >= 0.0 { 1.0 } else { -1.0 };
        let (start, end) = (
            (q[i] - s * half).clamp(lo, hi),
            (q[i] + s * half).clamp(lo, hi),
        );
        // The S-curve's peak speed is about 2·|end − start| / duration.
        let v = 0.5 * j.limits().velocity.min(1e3);
        let [dmin, dmax] = [family.lower[k + 2], family.upper[k + 2]];
        let duration = (2.0 * (end - start).abs() / v).clamp(dmin, dmax);
        z[k..k + 3].copy_from_slice(&[start, end, duration]);
        k += 3;
    }
    z
}

/// How far from its nominal point the source throw may land \[m\]: the closest feasible throw
/// within it is taken (inside any bin) when the planner cannot reach the point to its tolerance.
const SOURCE_NEAR_MISS: f64 = 0.02;

/// Why the farthest throw found is no throw, in the user's terms.
fn cannot_throw_reason(
    far: Option<Landing>,
    origin: [f64; 2],
    config: &FirstThrowConfig,
) -> String {
    let Some(l) = far else {
        return "no throw searched brings the ball down through the bin's height".to_string();
    };
    let lands = format!(
        "its farthest throw lands {:.3} m from ({:.3}, {:.3})",
        l.along, origin[0], origin[1]
    );
    if l.speed < config.min_release_speed {
        return format!(
            "{lands} but lets the ball go at only {:.2} m/s: it drops the ball rather than \
             throws it (a throw needs at least {} m/s)",
            l.speed, config.min_release_speed
        );
    }
    if l.carry < config.min_carry {
        return format!(
            "{lands}, carrying the ball {:.3} m beyond its release point (at least {} m needed)",
            l.carry, config.min_carry
        );
    }
    if l.limits > SLACK {
        return format!(
            "{lands} only by breaking a joint's position or velocity limit (penalty {:.3}): \
             no throw within the limits was found",
            l.limits
        );
    }
    if l.into_table > SLACK {
        return format!(
            "{lands} only by swinging {:.3} m into the table's keep-out margin: no throw above \
             the table was found",
            l.into_table
        );
    }
    if l.elevation > SLACK {
        return format!(
            "{lands} only by releasing {:.1}° outside the elevation bounds [{:.1}°, {:.1}°]",
            l.elevation.to_degrees(),
            config.elevation[0].to_degrees(),
            config.elevation[1].to_degrees()
        );
    }
    format!(
        "{lands} but {:.3} m off to the side of straight ahead: the arm cannot aim its throw along +x",
        l.sideways
    )
}

/// What limits a robot that cannot throw, in a sentence.
fn cannot_throw_hint(model: &Model, aim: Option<usize>, config: &FirstThrowConfig) -> String {
    let fastest = model
        .joints()
        .iter()
        .enumerate()
        .filter(|&(i, _)| Some(i) != aim)
        .map(|(_, j)| j.limits().velocity)
        .fold(0.0, f64::max);
    format!(
        " — its fastest swinging joint moves at {fastest:.2} rad/s (velocity scale {}); a throw \
         needs a hand speed of a few m/s",
        config.velocity_scale
    )
}

#[cfg(test)]
mod tests {
    use kinematics::Urdf;

    use super::*;

    /// A yaw joint and two pitch joints on a 0.8 m post, 0.4 m links, the ball at the tip.
    const ARM: &str = r#"<robot name="arm">
      <link name="base"/><link name="l1"/><link name="l2"/><link name="l3"/>
      <joint name="yaw" type="revolute"><parent link="base"/><child link="l1"/>
        <origin xyz="0 0 0.8"/><axis xyz="0 0 1"/>
        <limit lower="-2.5" upper="2.5" velocity="3" effort="1"/></joint>
      <joint name="shoulder" type="revolute"><parent link="l1"/><child link="l2"/>
        <axis xyz="0 1 0"/><limit lower="-2" upper="2" velocity="4" effort="1"/></joint>
      <joint name="elbow" type="revolute"><parent link="l2"/><child link="l3"/>
        <origin xyz="0 0 0.4"/><axis xyz="0 1 0"/>
        <limit lower="-2" upper="2" velocity="5" effort="1"/></joint>
    </robot>"#;

    fn arm_family() -> Family {
        family_of(ARM)
    }

    /// The family of the arm in URDF text `urdf` (chain `base` → `l3`, the ball 0.4 m out).
    fn family_of(urdf: &str) -> Family {
        let model = Urdf::from_text(urdf)
            .unwrap()
            .chain("base", "l3")
            .unwrap()
            .with_tool(Pose::from_xyz_rpy([0.0, 0.0, 0.4], [0.0; 3]))
            .unwrap();
        let forward = ForwardModelConfig {
            aperture_axis: [1.0, 0.0, 0.0],
            ..ForwardModelConfig::default()
        };
        family(&model, &forward, &FirstThrowConfig::default()).unwrap()
    }

    /// A joint that can turn more than a full turn is moved by whole turns towards the middle
    /// of its range (the same poses, so the same landing); one that cannot is left alone.
    #[test]
    fn a_throw_near_a_full_turn_limit_is_turned_back_by_whole_turns() {
        let tau = std::f64::consts::TAU;
        let text = ARM
            .replacen(
                r#"lower="-2.5" upper="2.5""#,
                r#"lower="-6.3" upper="6.3""#,
                1,
            )
            .replacen(
                r#"lower="-2" upper="2" velocity="5""#,
                r#"lower="-6.3" upper="6.3" velocity="5""#,
                1,
            );
        let family = family_of(&text);
        // Reduced order: yaw (aim), shoulder (start, end, duration), elbow (start, end, duration).
        assert_eq!(family.turns, vec![vec![0], vec![4, 5]]);
        let z = vec![5.9, -0.5, 0.4, 0.6, 5.8, 5.2, 0.5];
        let centred = family.centred(z.clone());
        let expected = [5.9 - tau, -0.5, 0.4, 0.6, 5.8 - tau, 5.2 - tau, 0.5];
        for (c, e) in centred.iter().zip(expected) {
            assert!((c - e).abs() < 1e-12, "{centred:?}");
        }
        let mut data = family.forward.make_data();
        let mut x = vec![0.0; family.encoding.len()];
        let land = |z: &[f64], data: &mut ForwardData, x: &mut [f64]| {
            family.expand(z, x);
            family
                .forward
                .predict_encoded(data, &family.encoding, x)
                .unwrap()
                .landing
        };
        let (a, b) = (
            land(&z, &mut data, &mut x),
            land(&centred, &mut data, &mut x),
        );
        assert!((a[0] - b[0]).hypot(a[1] - b[1]) < 1e-9, "{a:?} vs {b:?}");
        // Already in the middle: unchanged.
        assert_eq!(family.centred(centred.clone()), centred);
    }

    /// A search never returns a throw worse than the one it started from, however small its
    /// budget: CMA-ES reports the best point it sampled, which near a reach optimum (on the
    /// penalty's edge) is usually worse than the start.
    #[test]
    fn a_reach_search_keeps_its_start_when_it_finds_nothing_better() {
        let family = arm_family();
        assert_eq!(family.aim_joint, Some(0));
        let effort = |budget, seed| Effort {
            sigma: 0.2,
            budget,
            restarts: 2,
            seed,
        };
        let ahead = ([1.0, 0.0], Goal::Farthest);
        let z0 = vec![0.0, -1.0, 1.0, 0.5, -1.0, 1.0, 0.5];
        let (far_z, far, _) = family.search(&z0, ahead, effort(4000, 1)).unwrap();
        let far = far.unwrap();
        assert!(far.clean && far.along > 1.0, "{far:?}");
        for seed in 0..5 {
            let (_, again, _) = family.search(&far_z, ahead, effort(60, seed)).unwrap();
            let again = again.unwrap();
            assert!(again.along >= far.along - 1e-12, "{again:?} < {far:?}");
        }
        // Aiming along another direction from the turned throw reaches as far (the aiming axis
        // is vertical through the origin).
        let (i, sign) = family.aim.unwrap();
        let mut turned = far_z.clone();
        turned[i] += sign * 0.4;
        let u = [0.4f64.cos(), 0.4f64.sin()];
        let (_, side, _) = family
            .search(&turned, (u, Goal::Farthest), effort(60, 7))
            .unwrap();
        let side = side.unwrap();
        assert!(side.along >= far.along - 1e-9, "{side:?} < {far:?}");
    }

    /// The search for a landing distance lands there.
    #[test]
    fn a_search_for_a_distance_lands_at_it() {
        let family = arm_family();
        let z0 = vec![0.0, -1.0, 1.0, 0.5, -1.0, 1.0, 0.5];
        let effort = Effort {
            sigma: 0.1,
            budget: 4000,
            restarts: 2,
            seed: 3,
        };
        let (_, l, _) = family
            .search(&z0, ([1.0, 0.0], Goal::At(1.2)), effort)
            .unwrap();
        let l = l.unwrap();
        assert!(
            l.clean && (l.along - 1.2).abs() < 1e-3 && l.sideways < 1e-3,
            "{l:?}"
        );
    }
}
