//! The validated serial-chain `Model`, its scratch `Data`, and the FK/Jacobian kernels.

use nalgebra::{Matrix3, Matrix6xX, Point3, Vector3};

use crate::error::Error;
use crate::geometry::{Capsule, GeometrySource};
use crate::kernel::{Frame, Step};
use crate::pose::Pose;

/// The kind of a moving joint.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum JointKind {
    /// Rotation about the axis, within position limits \[rad\].
    Revolute,
    /// Rotation about the axis without position limits \[rad\]; one angle, no wrap-around.
    Continuous,
    /// Translation along the axis, within position limits \[m\].
    Prismatic,
}

/// Longest chain accepted \[m\]: a bound on the tool's distance from the base (the sum of the
/// offsets, the prismatic travel and the tool offset). No robot comes near it; a file that does is
/// in the wrong unit or broken, and squaring such distances (speeds, flight) would overflow.
pub const MAX_REACH: f64 = 1e6;

/// Position, velocity and effort limits of one joint, as in the URDF `<limit>`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct JointLimits {
    /// Lower position limit [rad or m]; −∞ for a continuous joint.
    pub lower: f64,
    /// Upper position limit [rad or m]; +∞ for a continuous joint.
    pub upper: f64,
    /// Velocity limit [rad/s or m/s] (> 0; +∞ when the URDF gives none).
    pub velocity: f64,
    /// Effort limit [N·m or N] (≥ 0; +∞ when the URDF gives none).
    pub effort: f64,
}

impl JointLimits {
    /// True when `q` lies within the position limits.
    pub fn contains(&self, q: f64) -> bool {
        q >= self.lower && q <= self.upper
    }
}

/// How the kernel applies a joint's motion: axis-aligned axes get a specialised rotation.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) enum AxisKind {
    /// ±x, ±y, ±z of the joint frame; the sign is folded into the angle.
    X(f64),
    Y(f64),
    Z(f64),
    General,
}

impl AxisKind {
    pub(crate) fn classify(axis: &Vector3<f64>) -> AxisKind {
        let [x, y, z] = [axis.x, axis.y, axis.z];
        if y == 0.0 && z == 0.0 {
            AxisKind::X(x.signum())
        } else if x == 0.0 && z == 0.0 {
            AxisKind::Y(y.signum())
        } else if x == 0.0 && y == 0.0 {
            AxisKind::Z(z.signum())
        } else {
            AxisKind::General
        }
    }
}

/// How the kernel applies a joint origin's rotation: identity and signed permutations (rotations
/// by multiples of π/2 about coordinate axes, as in DH-derived URDFs) cost no multiplications.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) enum OriginRotation {
    Identity,
    /// Column `j` of `R·P` is `sign[j] · R.column(perm[j])`.
    SignedPermutation {
        perm: [usize; 3],
        sign: [f64; 3],
    },
    General,
}

impl OriginRotation {
    pub(crate) fn classify(r: &Matrix3<f64>) -> OriginRotation {
        if *r == Matrix3::identity() {
            return OriginRotation::Identity;
        }
        // Entries within rounding of 0 or ±1 (rpy angles of ±π/2 are not exact in f64).
        let (mut perm, mut sign) = ([0usize; 3], [0.0; 3]);
        for j in 0..3 {
            let mut found = 0;
            for i in 0..3 {
                let v = r[(i, j)];
                if (v.abs() - 1.0).abs() < 1e-15 {
                    perm[j] = i;
                    sign[j] = v.signum();
                    found += 1;
                } else if v.abs() > 1e-15 {
                    return OriginRotation::General;
                }
            }
            if found != 1 {
                return OriginRotation::General;
            }
        }
        OriginRotation::SignedPermutation { perm, sign }
    }
}

/// One moving joint of the chain.
#[derive(Clone, Debug)]
pub struct ChainJoint {
    pub(crate) name: String,
    pub(crate) kind: JointKind,
    /// From the previous moving joint's body frame (or the base) to this joint's frame, with the
    /// fixed joints in between folded in.
    pub(crate) parent_from_joint: Pose,
    /// Unit axis in the joint frame.
    pub(crate) axis: Vector3<f64>,
    pub(crate) limits: JointLimits,
}

impl ChainJoint {
    /// The URDF joint name.
    pub fn name(&self) -> &str {
        &self.name
    }
    /// Revolute, continuous or prismatic.
    pub fn kind(&self) -> JointKind {
        self.kind
    }
    /// Unit joint axis in the joint's own frame.
    pub fn axis(&self) -> Vector3<f64> {
        self.axis
    }
    /// Position, velocity and effort limits.
    pub fn limits(&self) -> &JointLimits {
        &self.limits
    }
}

/// A link on the chain (including links attached by fixed joints).
#[derive(Clone, Debug)]
pub struct ChainLink {
    pub(crate) name: String,
    /// Index of the moving joint whose body frame carries the link; `None` for the base frame.
    pub(crate) body: Option<usize>,
    pub(crate) body_from_link: Pose,
    pub(crate) capsules: Vec<Capsule>,
    pub(crate) geometry: GeometrySource,
}

impl ChainLink {
    /// The URDF link name.
    pub fn name(&self) -> &str {
        &self.name
    }

    /// Capsules bounding the link's primitive geometry, in the link's frame (empty when the URDF
    /// gives it none, or meshes only); place them with the link's pose from [`link_poses`].
    pub fn capsules(&self) -> &[Capsule] {
        &self.capsules
    }

    /// Which of the URDF's elements [`Self::capsules`] bound.
    pub fn geometry(&self) -> GeometrySource {
        self.geometry
    }

    /// True when the link is fixed to the base (no moving joint before it).
    pub fn is_fixed_to_base(&self) -> bool {
        self.body.is_none()
    }

    /// Index of the moving joint whose motion carries the link (`None`: fixed to the base).
    pub fn carrying_joint(&self) -> Option<usize> {
        self.body
    }
}

/// A validated serial chain from a base link to a tip link: immutable, `Send + Sync`, shared by
/// every worker. Evaluate it with a [`Data`] from [`Model::make_data`].
///
/// Fixed joints are folded into the following moving joint's origin (or into the tip offset), so
/// the kernel does one rigid-transform product and one rotation per moving joint. Poses are in the
/// world frame: the base link's frame unless the robot is mounted elsewhere ([`Model::with_base`]).
#[derive(Clone, Debug)]
pub struct Model {
    robot: String,
    base: String,
    tip: String,
    joints: Vec<ChainJoint>,
    links: Vec<ChainLink>,
    /// From the last moving joint's body frame (or the base) to the tip link.
    last_from_tip: Pose,
    /// From the tip link to the tool frame.
    tip_from_tool: Pose,
    /// `last_from_tip * tip_from_tool`.
    last_from_tool: Pose,
    /// From the base link to the world frame (identity unless set by [`Model::with_base`]).
    world_from_base: Pose,
    /// `world_from_base` as the kernel's starting frame.
    start: Frame,
    /// One kernel step per moving joint.
    pub(crate) steps: Vec<Step>,
}

impl Model {
    pub(crate) fn new(
        robot: String,
        base: String,
        tip: String,
        joints: Vec<ChainJoint>,
        links: Vec<ChainLink>,
        last_from_tip: Pose,
    ) -> Result<Model, Error> {
        let steps = joints.iter().map(Step::new).collect();
        let model = Model {
            steps,
            robot,
            base,
            tip,
            joints,
            links,
            last_from_tip,
            tip_from_tool: Pose::IDENTITY,
            last_from_tool: last_from_tip,
            world_from_base: Pose::IDENTITY,
            start: Frame::IDENTITY,
        };
        model.check_reach()?;
        Ok(model)
    }

    /// Refuses a chain longer than [`MAX_REACH`].
    fn check_reach(&self) -> Result<(), Error> {
        let travel = |j: &ChainJoint| match j.kind {
            JointKind::Prismatic => j.limits.lower.abs().max(j.limits.upper.abs()),
            _ => 0.0,
        };
        let reach = self
            .joints
            .iter()
            .map(|j| j.parent_from_joint.translation.norm() + travel(j))
            .sum::<f64>()
            + self.last_from_tip.translation.norm()
            + self.tip_from_tool.translation.norm();
        if reach.is_finite() && reach <= MAX_REACH {
            return Ok(());
        }
        Err(Error::ChainTooLong {
            base: self.base.clone(),
            tip: self.tip.clone(),
            reach,
            limit: MAX_REACH,
        })
    }

    /// Loads a URDF file and builds the chain from `base` to `tip` (see [`crate::Urdf::chain`]).
    pub fn from_urdf_file(
        path: impl AsRef<std::path::Path>,
        base: &str,
        tip: &str,
    ) -> Result<Model, Error> {
        crate::Urdf::from_file(path)?.chain(base, tip)
    }

    /// Parses URDF text and builds the chain from `base` to `tip`.
    pub fn from_urdf_str(text: &str, base: &str, tip: &str) -> Result<Model, Error> {
        crate::Urdf::from_text(text)?.chain(base, tip)
    }

    /// The same chain with a tool frame fixed to the tip link: `tip_from_tool` maps tool
    /// coordinates to tip-link coordinates (e.g. the ball's centre and the hand's aperture axis).
    /// Every evaluation then reports the tool frame as the "tip". Replaces any earlier tool.
    pub fn with_tool(mut self, tip_from_tool: Pose) -> Result<Model, Error> {
        check_rigid(&tip_from_tool, "tool frame")?;
        self.tip_from_tool = tip_from_tool;
        self.last_from_tool = self.last_from_tip.compose(&tip_from_tool);
        self.check_reach()?;
        Ok(self)
    }

    /// The same chain mounted at `world_from_base`: the base link's pose in the world frame (e.g.
    /// an arm on a table, `Pose::from_xyz_rpy([0.0, 0.0, 0.8], [0.0; 3])`). Every evaluation then
    /// reports poses, axes, Jacobians and velocities in the world frame, in which the ballistic
    /// model's gravity points along −z. Replaces any earlier base placement.
    pub fn with_base(mut self, world_from_base: Pose) -> Result<Model, Error> {
        check_rigid(&world_from_base, "base placement")?;
        if world_from_base.translation.norm() > MAX_REACH {
            return Err(Error::ChainTooLong {
                base: self.base.clone(),
                tip: self.tip.clone(),
                reach: world_from_base.translation.norm(),
                limit: MAX_REACH,
            });
        }
        self.world_from_base = world_from_base;
        self.start = Frame::IDENTITY.compose(&world_from_base);
        Ok(self)
    }

    /// The base link's pose in the world frame (identity unless set by [`Self::with_base`]).
    pub fn base_placement(&self) -> &Pose {
        &self.world_from_base
    }

    /// The tool frame in the tip link's frame (identity unless set by [`Self::with_tool`]).
    pub fn tool(&self) -> &Pose {
        &self.tip_from_tool
    }

    /// Degrees of freedom: the number of moving joints.
    pub fn dof(&self) -> usize {
        self.joints.len()
    }

    /// The URDF robot name.
    pub fn robot_name(&self) -> &str {
        &self.robot
    }

    /// Base link name.
    pub fn base(&self) -> &str {
        &self.base
    }

    /// Tip link name.
    pub fn tip(&self) -> &str {
        &self.tip
    }

    /// The moving joints in chain order (the order of `q`).
    pub fn joints(&self) -> &[ChainJoint] {
        &self.joints
    }

    /// Index of a moving joint by URDF name.
    pub fn joint_index(&self, name: &str) -> Option<usize> {
        self.joints.iter().position(|j| j.name == name)
    }

    /// Every link on the chain from base to tip, including fixed-attached ones; the order of
    /// [`link_poses`].
    pub fn links(&self) -> &[ChainLink] {
        &self.links
    }

    /// A workspace sized for this model.
    pub fn make_data(&self) -> Data {
        let n = self.dof();
        Data {
            bodies: vec![Pose::IDENTITY; n],
            axes: vec![Vector3::zeros(); n],
            origins: vec![Vector3::zeros(); n],
            tip: Pose::IDENTITY,
            jacobian: Matrix6xX::zeros(n),
            link_poses: vec![Pose::IDENTITY; self.links.len()],
            sin_cos: vec![(0.0, 1.0); n],
        }
    }

    /// One-shot tip pose with its own workspace (allocates; not for hot loops).
    pub fn forward_once(&self, q: &[f64]) -> Result<Pose, Error> {
        let mut d = self.make_data();
        forward(self, &mut d, q).copied()
    }

    fn check(&self, what: &'static str, v: &[f64]) -> Result<(), Error> {
        if v.len() != self.dof() {
            return Err(Error::DimensionMismatch {
                what,
                expected: self.dof(),
                got: v.len(),
            });
        }
        if let Some(index) = v.iter().position(|x| !x.is_finite()) {
            return Err(Error::NonFiniteInput { what, index });
        }
        Ok(())
    }

    /// The FK kernel: the tool pose, plus (when `JAC`) every joint's axis and origin and (when
    /// `BODIES`) every body frame.
    #[inline]
    fn run<const JAC: bool, const BODIES: bool>(&self, data: &mut Data, q: &[f64]) {
        debug_assert_eq!(q.len(), self.dof());
        // All sines and cosines first: independent of each other, they overlap in the pipeline
        // instead of sitting on the chain's dependency path.
        for ((sc, step), &qi) in data.sin_cos.iter_mut().zip(&self.steps).zip(q) {
            if let Step::Sparse { angle_sign, .. } | Step::Aligned { angle_sign, .. } = step {
                *sc = crate::sincos::sin_cos(angle_sign * qi);
            }
        }
        let mut cur = self.start;
        for (i, step) in self.steps.iter().enumerate() {
            let (origin, axis) = cur.step(step, q[i], data.sin_cos[i]);
            if JAC {
                data.origins[i] = Vector3::from(origin);
                data.axes[i] = Vector3::from(axis);
            }
            if BODIES {
                data.bodies[i] = cur.to_pose();
            }
        }
        data.tip = cur.compose(&self.last_from_tool).to_pose();
    }

    /// Fills the Jacobian of the point `p` (base frame) from the axes and origins of `run`.
    #[inline]
    fn fill_jacobian(&self, data: &mut Data, p: &Vector3<f64>) {
        let jac = data.jacobian.as_mut_slice();
        for (i, j) in self.joints.iter().enumerate() {
            let z = data.axes[i];
            let col = &mut jac[6 * i..6 * i + 6];
            match j.kind {
                JointKind::Prismatic => {
                    col.copy_from_slice(&[z.x, z.y, z.z, 0.0, 0.0, 0.0]);
                }
                _ => {
                    let v = z.cross(&(p - data.origins[i]));
                    col.copy_from_slice(&[v.x, v.y, v.z, z.x, z.y, z.z]);
                }
            }
        }
    }
}

/// Refuses a pose that is not finite or whose rotation is not a rotation.
fn check_rigid(pose: &Pose, what: &'static str) -> Result<(), Error> {
    if !pose.is_finite() {
        return Err(Error::NonFinite {
            element: what.into(),
            field: "pose",
        });
    }
    let r = pose.rotation;
    let deviation = ((r.transpose() * r) - Matrix3::identity())
        .abs()
        .max()
        .max((r.determinant() - 1.0).abs());
    if deviation > 1e-9 {
        return Err(Error::NotARotation { what, deviation });
    }
    Ok(())
}

/// Scratch space for evaluating one [`Model`]; create with [`Model::make_data`], one per thread.
#[derive(Clone, Debug)]
pub struct Data {
    bodies: Vec<Pose>,
    axes: Vec<Vector3<f64>>,
    origins: Vec<Vector3<f64>>,
    tip: Pose,
    jacobian: Matrix6xX<f64>,
    link_poses: Vec<Pose>,
    sin_cos: Vec<(f64, f64)>,
}

impl Data {
    fn check_model(&self, model: &Model) -> Result<(), Error> {
        if self.bodies.len() != model.dof() || self.link_poses.len() != model.links.len() {
            return Err(Error::DimensionMismatch {
                what: "data (made for another model)",
                expected: model.dof(),
                got: self.bodies.len(),
            });
        }
        Ok(())
    }
}

/// Linear and angular velocity of a point fixed in the tool (tip) frame, in the base frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PointVelocity {
    /// The point's position \[m\].
    pub position: Point3<f64>,
    /// Its linear velocity `J_v(q) q'` [m/s].
    pub linear: Vector3<f64>,
    /// The tool's angular velocity `J_ω(q) q'` [rad/s].
    pub angular: Vector3<f64>,
    /// The tool (tip) pose.
    pub tool: Pose,
}

/// Tip (tool) pose in the base frame.
///
/// `q`: joint positions [rad or m], length `model.dof()`, chain order.
pub fn forward<'d>(model: &Model, data: &'d mut Data, q: &[f64]) -> Result<&'d Pose, Error> {
    model.check("q", q)?;
    data.check_model(model)?;
    model.run::<false, false>(data, q);
    Ok(&data.tip)
}

/// Tip (tool) pose and the geometric Jacobian of the tip origin, in one pass.
///
/// The Jacobian is 6×dof, world-aligned (base-frame axes), linear rows first: column `i` is
/// `[zᵢ × (p − oᵢ); zᵢ]` for a revolute joint and `[zᵢ; 0]` for a prismatic one, with `zᵢ` the
/// joint axis and `oᵢ` its origin in the base frame and `p` the tip origin.
pub fn forward_with_jacobian<'d>(
    model: &Model,
    data: &'d mut Data,
    q: &[f64],
) -> Result<(&'d Pose, &'d Matrix6xX<f64>), Error> {
    model.check("q", q)?;
    data.check_model(model)?;
    model.run::<true, false>(data, q);
    let p = data.tip.translation;
    model.fill_jacobian(data, &p);
    Ok((&data.tip, &data.jacobian))
}

/// Tip pose and the geometric Jacobian of a point fixed in the tip (tool) frame.
///
/// `point`: the point in tip-frame coordinates \[m\].
pub fn jacobian_at_point<'d>(
    model: &Model,
    data: &'d mut Data,
    q: &[f64],
    point: &Point3<f64>,
) -> Result<(&'d Pose, &'d Matrix6xX<f64>), Error> {
    model.check("q", q)?;
    data.check_model(model)?;
    model.run::<true, false>(data, q);
    let p = data.tip.transform_point(point).coords;
    model.fill_jacobian(data, &p);
    Ok((&data.tip, &data.jacobian))
}

/// Velocity `J(q) q'` of a point fixed in the tip (tool) frame, without forming `J`.
///
/// `q`, `qd`: joint positions and velocities, length `model.dof()`; `point`: tip-frame
/// coordinates \[m\].
pub fn point_velocity(
    model: &Model,
    data: &mut Data,
    q: &[f64],
    qd: &[f64],
    point: &Point3<f64>,
) -> Result<PointVelocity, Error> {
    model.check("q", q)?;
    model.check("qd", qd)?;
    data.check_model(model)?;
    model.run::<true, false>(data, q);
    let p = data.tip.transform_point(point);
    let (mut v, mut w) = (Vector3::zeros(), Vector3::zeros());
    for (i, j) in model.joints.iter().enumerate() {
        let z = data.axes[i];
        match j.kind {
            JointKind::Prismatic => v += z * qd[i],
            _ => {
                v += z.cross(&(p.coords - data.origins[i])) * qd[i];
                w += z * qd[i];
            }
        }
    }
    Ok(PointVelocity {
        position: p,
        linear: v,
        angular: w,
        tool: data.tip,
    })
}

/// Velocity and acceleration of a point fixed in the tool (tip) frame, in the base frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PointAcceleration {
    /// Position, velocity and tool pose, as [`point_velocity`] gives them.
    pub velocity: PointVelocity,
    /// The point's linear acceleration `J(q) q'' + J'(q, q') q'` \[m/s²\].
    pub linear: Vector3<f64>,
    /// The tool's angular acceleration \[rad/s²\].
    pub angular: Vector3<f64>,
}

/// Velocity and acceleration of a point fixed in the tool (tip) frame, without forming `J` or
/// its time derivative: one outward pass over the chain.
///
/// Body `i` (after joint `i`) has angular velocity `ωᵢ = ωᵢ₋₁ + zᵢ q'ᵢ` and angular
/// acceleration `αᵢ = αᵢ₋₁ + zᵢ q''ᵢ + ωᵢ₋₁ × zᵢ q'ᵢ` for a revolute joint (`zᵢ` is fixed in
/// body `i−1`); the acceleration of a point moves from body origin to body origin by the rigid
/// transfer `a + α × r + ω × (ω × r)`, and a prismatic joint adds `2 ωᵢ₋₁ × zᵢ q'ᵢ + zᵢ q''ᵢ`
/// \[Siciliano2009\] §7.5. The result is the time derivative of [`point_velocity`] along any
/// trajectory with these `q`, `q'`, `q''`.
///
/// `q`, `qd`, `qdd`: joint positions, velocities and accelerations, length `model.dof()`;
/// `point`: tip-frame coordinates \[m\].
pub fn point_acceleration(
    model: &Model,
    data: &mut Data,
    q: &[f64],
    qd: &[f64],
    qdd: &[f64],
    point: &Point3<f64>,
) -> Result<PointAcceleration, Error> {
    model.check("q", q)?;
    model.check("qd", qd)?;
    model.check("qdd", qdd)?;
    data.check_model(model)?;
    model.run::<true, false>(data, q);
    let p = data.tip.transform_point(point);
    // State of the current body's reference point `b` (the base origin first).
    let (mut b, mut v, mut a) = (Vector3::zeros(), Vector3::zeros(), Vector3::zeros());
    let (mut w, mut alpha) = (Vector3::zeros(), Vector3::zeros());
    for (i, j) in model.joints.iter().enumerate() {
        let (z, o) = (data.axes[i], data.origins[i]);
        // The joint origin is fixed in the previous body: rigid transfer from `b` to `o`.
        let r = o - b;
        let wr = w.cross(&r);
        v += wr;
        a += alpha.cross(&r) + w.cross(&wr);
        b = o;
        match j.kind {
            JointKind::Prismatic => {
                let d = z * q[i];
                let wd = w.cross(&d);
                let wz = w.cross(&z);
                v += wd + z * qd[i];
                a += alpha.cross(&d) + w.cross(&wd) + wz * (2.0 * qd[i]) + z * qdd[i];
                b += d;
            }
            _ => {
                alpha += z * qdd[i] + w.cross(&z) * qd[i];
                w += z * qd[i];
            }
        }
    }
    let r = p.coords - b;
    let wr = w.cross(&r);
    v += wr;
    a += alpha.cross(&r) + w.cross(&wr);
    Ok(PointAcceleration {
        velocity: PointVelocity {
            position: p,
            linear: v,
            angular: w,
            tool: data.tip,
        },
        linear: a,
        angular: alpha,
    })
}

/// Poses of every chain link (see [`Model::links`]) in the base frame.
pub fn link_poses<'d>(model: &Model, data: &'d mut Data, q: &[f64]) -> Result<&'d [Pose], Error> {
    model.check("q", q)?;
    data.check_model(model)?;
    model.run::<false, true>(data, q);
    for (k, l) in model.links.iter().enumerate() {
        data.link_poses[k] = match l.body {
            None => model.world_from_base.compose(&l.body_from_link),
            Some(b) => data.bodies[b].compose(&l.body_from_link),
        };
    }
    Ok(&data.link_poses)
}
