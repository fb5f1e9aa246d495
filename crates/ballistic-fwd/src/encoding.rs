//! The flat parameter vector `c` for the optimiser (§4), its valid ranges, the constraint set `k`
//! and the penalty of Eq. 10.

use bezier_traj::JointMotion;
use serde::{Deserialize, Serialize};

use crate::error::{Error, check_finite};
use crate::throw::{ActiveCurve, JointConfig, JointRole, ReleaseRule, ThrowConfiguration};

/// What a parameter of the flat vector is (selects its penalty weight).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ParameterKind {
    /// A control point position `p₀`, `p₂`, `p₃` or `p₅` [rad or m].
    Position,
    /// A normalised inner control time `t₁ … t₄`.
    InnerTime,
    /// An active joint's duration (time-scaling factor) \[s\].
    Duration,
    /// An aiming joint's angle [rad or m].
    AimAngle,
}

/// What a constraint of the set `k` (§4) is (selects its penalty weight).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ConstraintKind {
    /// The exact peak `|q'|` of an active joint within its velocity limit [rad/s or m/s].
    Velocity,
    /// A gap between consecutive normalised control times, at least the minimum gap.
    TimeOrder,
    /// The shape of the inner control polygon: the joint moves towards its end position from
    /// `p₂` to `p₃` (acceleration) and from `p₃` to `p₅` (deceleration) [rad or m].
    Shape,
}

/// One entry of the flat parameter vector with its valid range (Eq. 10).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Parameter {
    /// `"<joint>.<field>"`, e.g. `"r_elbow.p2"`, `"torso_yaw.angle"`.
    pub name: String,
    /// What it is.
    pub kind: ParameterKind,
    /// Lower end of the valid range.
    pub lower: f64,
    /// Upper end of the valid range.
    pub upper: f64,
}

/// One constraint of the set `k` (§4): a function of the parameters with a valid range.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Constraint {
    /// `"<joint>.<what>"`, e.g. `"r_elbow.velocity"`, `"r_elbow.gap_t2_t3"`.
    pub name: String,
    /// What it is.
    pub kind: ConstraintKind,
    /// Lower end of the valid range.
    pub lower: f64,
    /// Upper end of the valid range.
    pub upper: f64,
}

/// A parameter or constraint value outside its valid range.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Violation {
    /// The parameter's or constraint's name.
    pub name: String,
    /// Its value.
    pub value: f64,
    /// Lower end of the valid range.
    pub lower: f64,
    /// Upper end of the valid range.
    pub upper: f64,
    /// Absolute distance to the range (the unweighted term of Eq. 10).
    pub distance: f64,
}

/// How the valid ranges and constraints are set up.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct EncodingConfig {
    /// Valid range of an active joint's duration \[s\]. Default: `[0.3, 2.5]`.
    pub duration: [f64; 2],
    /// Smallest gap between consecutive normalised control times (`t₀ = 0`, …, `t₅ = 1`).
    /// Default: 0.02.
    pub min_time_gap: f64,
    /// Fraction of each joint's URDF velocity limit that a throw may use. Default: 1.
    pub velocity_scale: f64,
    /// Fraction of each bounded joint's position range kept clear at both ends, in `[0, 0.25]`:
    /// the valid range of its positions (and of an aiming angle) is
    /// `[lower + m·(upper − lower), upper − m·(upper − lower)]`. Default: 0 (the URDF limits).
    pub position_margin: f64,
    /// Add the shape constraints ([`ConstraintKind::Shape`]) for every active joint whose start
    /// and end differ in the template. Default: true.
    pub shape: bool,
}

impl Default for EncodingConfig {
    fn default() -> Self {
        EncodingConfig {
            duration: [0.3, 2.5],
            min_time_gap: 0.02,
            velocity_scale: 1.0,
            position_margin: 0.0,
            shape: true,
        }
    }
}

impl EncodingConfig {
    /// Checks every setting.
    pub fn validate(&self) -> Result<(), Error> {
        let [lo, hi] = self.duration;
        check_finite("shortest duration", lo)?;
        check_finite("longest duration", hi)?;
        if !(lo > 0.0 && lo <= hi) {
            return Err(Error::InvalidSetting {
                what: "shortest duration",
                value: lo,
                reason: "must be > 0 s and at most the longest duration",
            });
        }
        check_finite("minimum time gap", self.min_time_gap)?;
        if !(self.min_time_gap > 0.0 && self.min_time_gap < 0.2) {
            return Err(Error::InvalidSetting {
                what: "minimum time gap",
                value: self.min_time_gap,
                reason: "must be in (0, 0.2): five gaps share the unit interval",
            });
        }
        check_finite("velocity scale", self.velocity_scale)?;
        if self.velocity_scale <= 0.0 {
            return Err(Error::InvalidSetting {
                what: "velocity scale",
                value: self.velocity_scale,
                reason: "must be > 0",
            });
        }
        check_finite("position margin", self.position_margin)?;
        if !(0.0..=0.25).contains(&self.position_margin) {
            return Err(Error::InvalidSetting {
                what: "position margin",
                value: self.position_margin,
                reason: "must be in [0, 0.25] (a fraction of each joint's range)",
            });
        }
        Ok(())
    }

    /// The valid positions of a joint with limits `[lower, upper]`: its range less the position
    /// margin at both ends (an unbounded range as it is).
    pub fn position_range(&self, lower: f64, upper: f64) -> (f64, f64) {
        let inset = self.position_margin * (upper - lower);
        if inset.is_finite() && inset > 0.0 {
            (lower + inset, upper - inset)
        } else {
            (lower, upper)
        }
    }
}

/// Penalty weights `α` of Eq. 10, one per kind of parameter or constraint (per unit of the
/// range's quantity). Default: 1 each.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct PenaltyWeights {
    /// Per rad (or m) outside a position range.
    pub position: f64,
    /// Per unit of normalised time outside `[gap, 1 − gap]`.
    pub inner_time: f64,
    /// Per second outside the duration range.
    pub duration: f64,
    /// Per rad (or m) outside an aiming joint's limits.
    pub aim_angle: f64,
    /// Per rad/s above a velocity limit.
    pub velocity: f64,
    /// Per unit of normalised time below the minimum gap.
    pub time_order: f64,
    /// Per rad (or m) of shape violation.
    pub shape: f64,
}

impl Default for PenaltyWeights {
    fn default() -> Self {
        PenaltyWeights {
            position: 1.0,
            inner_time: 1.0,
            duration: 1.0,
            aim_angle: 1.0,
            velocity: 1.0,
            time_order: 1.0,
            shape: 1.0,
        }
    }
}

impl PenaltyWeights {
    fn parameter(&self, k: ParameterKind) -> f64 {
        match k {
            ParameterKind::Position => self.position,
            ParameterKind::InnerTime => self.inner_time,
            ParameterKind::Duration => self.duration,
            ParameterKind::AimAngle => self.aim_angle,
        }
    }

    fn constraint(&self, k: ConstraintKind) -> f64 {
        match k {
            ConstraintKind::Velocity => self.velocity,
            ConstraintKind::TimeOrder => self.time_order,
            ConstraintKind::Shape => self.shape,
        }
    }
}

/// Where a chain joint's values come from.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Slot {
    /// Nine parameters from `offset`; `sweep` = sign(end − start) of the template (0: none).
    Active { offset: usize, sweep: f64 },
    /// One parameter at `offset`.
    Aiming { offset: usize },
    /// Not in the vector.
    Fixed { angle: f64 },
}

/// Distance of `v` outside `[lo, hi]` (0 inside).
fn outside(v: f64, lo: f64, hi: f64) -> f64 {
    (lo - v).max(0.0) + (v - hi).max(0.0)
}

/// The flat encoding of a family of throw configurations for the optimiser (§4): which joints
/// are active, aiming or fixed comes from a template configuration; the vector holds, per active
/// joint, `start, end, t1, t2, p2, t3, p3, t4, duration`, and per aiming joint its angle, in
/// chain order. Fixed joints keep the template's angle.
///
/// Valid ranges (the box for the optimiser): positions within the joint's position limits (by the
/// convex hull of the control points, the whole curve then stays inside, §2), inner times in
/// `[gap, 1 − gap]`, durations in [`EncodingConfig::duration`], aiming angles within the
/// limits. Constraints: each active joint's exact peak `|q'|` within its velocity limit, its
/// control times ordered with at least the minimum gap (so `t(u)` is invertible), and the shape
/// constraints. [`Self::penalty`] is Eq. 10's `f_penalty`.
#[derive(Clone, Debug, PartialEq)]
pub struct Encoding {
    parameters: Vec<Parameter>,
    constraints: Vec<Constraint>,
    slots: Vec<Slot>,
    joint_names: Vec<String>,
    release: ReleaseRule,
    min_gap: f64,
}

const ACTIVE_FIELDS: [(&str, ParameterKind); 9] = [
    ("start", ParameterKind::Position),
    ("end", ParameterKind::Position),
    ("t1", ParameterKind::InnerTime),
    ("t2", ParameterKind::InnerTime),
    ("p2", ParameterKind::Position),
    ("t3", ParameterKind::InnerTime),
    ("p3", ParameterKind::Position),
    ("t4", ParameterKind::InnerTime),
    ("duration", ParameterKind::Duration),
];

const GAPS: [&str; 5] = [
    "gap_t0_t1",
    "gap_t1_t2",
    "gap_t2_t3",
    "gap_t3_t4",
    "gap_t4_t5",
];

impl Encoding {
    /// The encoding of configurations shaped like `template` for the robot `model`.
    pub fn new(
        model: &kinematics::Model,
        template: &ThrowConfiguration,
        config: &EncodingConfig,
    ) -> Result<Encoding, Error> {
        config.validate()?;
        template.check_chain(model)?;
        let gap = config.min_time_gap;
        let mut e = Encoding {
            parameters: Vec::new(),
            constraints: Vec::new(),
            slots: Vec::new(),
            joint_names: Vec::new(),
            release: *template.release(),
            min_gap: gap,
        };
        for (joint, cfg) in model.joints().iter().zip(template.joints()) {
            let lim = joint.limits();
            let name = &cfg.name;
            let param = |field: &str, kind, lower, upper| Parameter {
                name: format!("{name}.{field}"),
                kind,
                lower,
                upper,
            };
            let slot = match cfg.role {
                JointRole::Active(c) => {
                    let offset = e.parameters.len();
                    for (field, kind) in ACTIVE_FIELDS {
                        let (lo, hi) = match kind {
                            ParameterKind::Position => config.position_range(lim.lower, lim.upper),
                            ParameterKind::InnerTime => (gap, 1.0 - gap),
                            _ => (config.duration[0], config.duration[1]),
                        };
                        e.parameters.push(param(field, kind, lo, hi));
                    }
                    let constraint = |what: &str, kind, lower, upper| Constraint {
                        name: format!("{name}.{what}"),
                        kind,
                        lower,
                        upper,
                    };
                    let vmax = config.velocity_scale * lim.velocity;
                    e.constraints
                        .push(constraint("velocity", ConstraintKind::Velocity, 0.0, vmax));
                    for g in GAPS {
                        e.constraints.push(constraint(
                            g,
                            ConstraintKind::TimeOrder,
                            gap,
                            f64::INFINITY,
                        ));
                    }
                    let sweep = if config.shape {
                        (c.end - c.start).signum() * f64::from(u8::from(c.end != c.start))
                    } else {
                        0.0
                    };
                    if sweep != 0.0 {
                        for what in ["shape_p2_p3", "shape_p3_p5"] {
                            e.constraints.push(constraint(
                                what,
                                ConstraintKind::Shape,
                                0.0,
                                f64::INFINITY,
                            ));
                        }
                    }
                    Slot::Active { offset, sweep }
                }
                JointRole::Aiming(_) => {
                    let offset = e.parameters.len();
                    let (lo, hi) = config.position_range(lim.lower, lim.upper);
                    e.parameters
                        .push(param("angle", ParameterKind::AimAngle, lo, hi));
                    Slot::Aiming { offset }
                }
                JointRole::Fixed(angle) => Slot::Fixed { angle },
            };
            e.slots.push(slot);
            e.joint_names.push(name.clone());
        }
        Ok(e)
    }

    /// Length of the flat vector.
    pub fn len(&self) -> usize {
        self.parameters.len()
    }

    /// True when the vector is empty (never, for a valid template: it has an active joint).
    pub fn is_empty(&self) -> bool {
        self.parameters.is_empty()
    }

    /// The parameters, in vector order.
    pub fn parameters(&self) -> &[Parameter] {
        &self.parameters
    }

    /// The constraints, in the order of [`Self::constraint_values_into`].
    pub fn constraints(&self) -> &[Constraint] {
        &self.constraints
    }

    /// The lower ends of the parameters' ranges (the optimiser's box).
    pub fn lower_bounds(&self) -> Vec<f64> {
        self.parameters.iter().map(|p| p.lower).collect()
    }

    /// The upper ends of the parameters' ranges (the optimiser's box).
    pub fn upper_bounds(&self) -> Vec<f64> {
        self.parameters.iter().map(|p| p.upper).collect()
    }

    /// The chain's joint names, in order.
    pub fn joint_names(&self) -> &[String] {
        &self.joint_names
    }

    /// The release rule of the template.
    pub fn release(&self) -> &ReleaseRule {
        &self.release
    }

    fn check_len(&self, x: &[f64]) -> Result<(), Error> {
        if x.len() != self.len() {
            return Err(Error::DimensionMismatch {
                what: "parameter vector",
                expected: self.len(),
                got: x.len(),
            });
        }
        for &v in x {
            check_finite("parameter", v)?;
        }
        Ok(())
    }

    /// The flat vector of `config`, whose joints must have the template's roles.
    pub fn encode(&self, config: &ThrowConfiguration) -> Result<Vec<f64>, Error> {
        let mut x = vec![0.0; self.len()];
        self.encode_into(config, &mut x)?;
        Ok(x)
    }

    /// [`Self::encode`] into a caller buffer of length [`Self::len`].
    pub fn encode_into(&self, config: &ThrowConfiguration, x: &mut [f64]) -> Result<(), Error> {
        if x.len() != self.len() {
            return Err(Error::DimensionMismatch {
                what: "parameter vector",
                expected: self.len(),
                got: x.len(),
            });
        }
        crate::throw::check_order(
            self.joint_names.iter().map(String::as_str),
            config.joints().iter().map(|j| j.name.as_str()),
        )?;
        for (slot, j) in self.slots.iter().zip(config.joints()) {
            match (slot, &j.role) {
                (Slot::Active { offset, .. }, JointRole::Active(c)) => {
                    x[*offset..offset + 9].copy_from_slice(&c.to_array());
                }
                (Slot::Aiming { offset }, JointRole::Aiming(q)) => x[*offset] = *q,
                (Slot::Fixed { .. }, JointRole::Fixed(_)) => {}
                (slot, role) => {
                    return Err(Error::RoleMismatch {
                        joint: j.name.clone(),
                        expected: slot_label(slot),
                        got: role.label(),
                    });
                }
            }
        }
        Ok(())
    }

    /// The configuration of the flat vector `x`: checks the length, that every entry is finite
    /// and that every curve can be built; values outside their ranges are allowed (they are
    /// penalised, not refused; see [`Self::violations`]).
    pub fn decode(&self, x: &[f64]) -> Result<ThrowConfiguration, Error> {
        self.check_len(x)?;
        let joints = self
            .slots
            .iter()
            .zip(&self.joint_names)
            .map(|(slot, name)| JointConfig {
                name: name.clone(),
                role: match *slot {
                    Slot::Active { offset, .. } => {
                        JointRole::Active(ActiveCurve::from_slice(&x[offset..offset + 9]))
                    }
                    Slot::Aiming { offset } => JointRole::Aiming(x[offset]),
                    Slot::Fixed { angle } => JointRole::Fixed(angle),
                },
            })
            .collect();
        Ok(ThrowConfiguration::new(joints)?.with_release(self.release))
    }

    /// Writes the joint motions of `x` (chain order) and returns the throw's duration \[s\].
    pub(crate) fn motions_into(&self, x: &[f64], out: &mut [JointMotion]) -> Result<f64, Error> {
        self.check_len(x)?;
        let mut duration = 0.0_f64;
        for ((slot, m), name) in self.slots.iter().zip(out.iter_mut()).zip(&self.joint_names) {
            *m = match *slot {
                Slot::Active { offset, .. } => {
                    let c = ActiveCurve::from_slice(&x[offset..offset + 9])
                        .curve()
                        .map_err(|source| Error::Curve {
                            joint: name.clone(),
                            source,
                        })?;
                    duration = duration.max(c.end_time());
                    JointMotion::Curve(c)
                }
                Slot::Aiming { offset } => JointMotion::Constant(x[offset]),
                Slot::Fixed { angle } => JointMotion::Constant(angle),
            };
        }
        Ok(duration)
    }

    /// The constraint values of `x` in the order of [`Self::constraints`], into `out`. An active
    /// joint whose time coordinate `t(u)` is not strictly increasing has no velocity: its value
    /// is `+∞`. That happens only when a time gap is not positive, which its time-order
    /// constraint reports. No allocation.
    pub fn constraint_values_into(&self, x: &[f64], out: &mut [f64]) -> Result<(), Error> {
        self.check_len(x)?;
        if out.len() != self.constraints.len() {
            return Err(Error::DimensionMismatch {
                what: "constraint values",
                expected: self.constraints.len(),
                got: out.len(),
            });
        }
        let mut k = 0;
        self.for_each_constraint(x, |_, v| {
            out[k] = v;
            k += 1;
        });
        Ok(())
    }

    /// Eq. 10's `f_penalty(c, k, α)`: the weighted absolute distance of every parameter and
    /// every constraint value outside its valid range (0 for a feasible `x`). Finite for every
    /// finite `x`: a velocity that cannot be computed (see [`Self::constraint_values_into`]) is
    /// left out, the violated time order that causes it is not. No allocation.
    pub fn penalty(&self, x: &[f64], weights: &PenaltyWeights) -> Result<f64, Error> {
        self.check_len(x)?;
        let mut sum = 0.0;
        for (p, &v) in self.parameters.iter().zip(x) {
            sum += weights.parameter(p.kind) * outside(v, p.lower, p.upper);
        }
        self.for_each_constraint(x, |c, v| {
            if v.is_finite() {
                sum += weights.constraint(c.kind) * outside(v, c.lower, c.upper);
            }
        });
        Ok(sum)
    }

    /// Every parameter and constraint outside its valid range, with the distance (an
    /// uncomputable velocity is left out, as in [`Self::penalty`]).
    pub fn violations(&self, x: &[f64]) -> Result<Vec<Violation>, Error> {
        self.check_len(x)?;
        let mut out = Vec::new();
        let mut add = |name: &str, value: f64, lower: f64, upper: f64| {
            let distance = outside(value, lower, upper);
            if distance > 0.0 {
                out.push(Violation {
                    name: name.to_string(),
                    value,
                    lower,
                    upper,
                    distance,
                });
            }
        };
        for (p, &v) in self.parameters.iter().zip(x) {
            add(&p.name, v, p.lower, p.upper);
        }
        self.for_each_constraint(x, |c, v| {
            if v.is_finite() {
                add(&c.name, v, c.lower, c.upper);
            }
        });
        Ok(out)
    }

    /// Calls `f` with every constraint and its value, in order (x already checked).
    fn for_each_constraint(&self, x: &[f64], mut f: impl FnMut(&Constraint, f64)) {
        let mut constraints = self.constraints.iter();
        let mut emit = |v: f64| {
            if let Some(c) = constraints.next() {
                f(c, v);
            }
        };
        for slot in &self.slots {
            let Slot::Active { offset, sweep } = *slot else {
                continue;
            };
            let c = ActiveCurve::from_slice(&x[offset..offset + 9]);
            emit(
                c.curve()
                    .map_or(f64::INFINITY, |curve| curve.max_abs_velocity().value),
            );
            let t = [0.0, c.t1, c.t2, c.t3, c.t4, 1.0];
            for i in 0..5 {
                emit(t[i + 1] - t[i]);
            }
            if sweep != 0.0 {
                emit(sweep * (c.p3 - c.p2));
                emit(sweep * (c.end - c.p3));
            }
        }
    }
}

fn slot_label(s: &Slot) -> &'static str {
    match s {
        Slot::Active { .. } => "active",
        Slot::Aiming { .. } => "aiming",
        Slot::Fixed { .. } => "fixed",
    }
}
