//! The arm: the URDF's chain as rigid bodies with the URDF's masses and inertias, joined by
//! multibody joints, each driven by a PD position servo capped at the URDF's effort limit.

use std::collections::HashMap;

use kinematics::nalgebra::{Matrix3, UnitQuaternion, Vector3};
use kinematics::{JointKind, Model, Pose, Urdf, urdf_rs};
use rapier3d_f64::prelude::{
    GenericJoint, GenericJointBuilder, JointAxesMask, JointAxis, MassProperties, MotorModel,
};

use crate::error::Error;

/// Conversions between the kinematics crate's poses and the engine's.
pub(crate) mod convert {
    use super::*;
    use rapier3d_f64::math::{Matrix, Pose as RPose, Rotation, Vector};

    /// A point or vector of the engine.
    pub(crate) fn vector(v: &Vector3<f64>) -> Vector {
        Vector::new(v.x, v.y, v.z)
    }

    /// An array of the engine's vector.
    pub(crate) fn array(v: Vector) -> [f64; 3] {
        [v.x, v.y, v.z]
    }

    /// A rotation matrix as the engine's quaternion.
    pub(crate) fn rotation(m: &Matrix3<f64>) -> Rotation {
        let q = UnitQuaternion::from_matrix(m);
        Rotation::from_xyzw(q.i, q.j, q.k, q.w).normalize()
    }

    /// A pose of the kinematics crate as the engine's.
    pub(crate) fn pose(p: &Pose) -> RPose {
        RPose::from_parts(vector(&p.translation), rotation(&p.rotation))
    }

    /// A symmetric 3×3 matrix (an inertia tensor) as the engine's.
    pub(crate) fn matrix(m: &Matrix3<f64>) -> Matrix {
        Matrix::from_cols(
            Vector::new(m[(0, 0)], m[(1, 0)], m[(2, 0)]),
            Vector::new(m[(0, 1)], m[(1, 1)], m[(2, 1)]),
            Vector::new(m[(0, 2)], m[(1, 2)], m[(2, 2)]),
        )
    }
}

/// What a link without an `<inertial>` (or with zero mass) weighs: the engine cannot move a
/// massless body, and many kinematic URDFs (the shipped UR5 and Panda among them) give none.
/// Such a link is a solid sphere of this mass and radius at its frame's origin.
pub const DEFAULT_LINK_MASS: f64 = 1.0;
/// The radius of [`DEFAULT_LINK_MASS`]'s sphere \[m\].
pub const DEFAULT_LINK_RADIUS: f64 = 0.05;

/// One moving joint of the simulated arm.
#[derive(Clone, Debug)]
pub(crate) struct ArmJoint {
    pub(crate) name: String,
    pub(crate) kind: JointKind,
    /// From the parent body's frame to the joint's frame (fixed joints before it folded in).
    pub(crate) parent_from_joint: Pose,
    /// Unit axis in the joint's frame.
    pub(crate) axis: Vector3<f64>,
    /// The URDF's effort limit \[N·m or N\] (the servo's torque cap).
    pub(crate) effort: f64,
    /// The body moved by the joint: its mass properties in the joint's (child link's) frame.
    pub(crate) mass: MassProperties,
}

/// The arm as the engine simulates it.
#[derive(Clone, Debug)]
pub(crate) struct Arm {
    pub(crate) joints: Vec<ArmJoint>,
    /// The base body's mass properties in the base frame (the base link, the links fixed to it
    /// and everything hanging off them).
    pub(crate) base_mass: MassProperties,
    /// From the last moving joint's frame to the tool frame (the ball's centre).
    pub(crate) last_from_tool: Pose,
    /// Links that fell back to [`DEFAULT_LINK_MASS`].
    pub(crate) defaulted: Vec<String>,
}

/// The motion of joint `j` at coordinate `q`: from its frame to its child's.
fn joint_motion(j: &ArmJoint, q: f64) -> Pose {
    match j.kind {
        JointKind::Prismatic => Pose {
            rotation: Matrix3::identity(),
            translation: j.axis * q,
        },
        _ => Pose {
            rotation: *kinematics::nalgebra::Rotation3::from_axis_angle(
                &kinematics::nalgebra::Unit::new_normalize(j.axis),
                q,
            )
            .matrix(),
            translation: Vector3::zeros(),
        },
    }
}

/// A link's mass properties in its own frame, or `None` for no mass.
fn link_mass(link: &urdf_rs::Link) -> Result<Option<MassProperties>, Error> {
    let i = &link.inertial;
    let m = i.mass.value;
    if !m.is_finite() || m < 0.0 {
        return Err(Error::InvalidInertia {
            link: link.name.clone(),
            reason: format!("mass {m} is not a finite non-negative number"),
        });
    }
    if m == 0.0 {
        return Ok(None);
    }
    let t = &i.inertia;
    let tensor = Matrix3::new(
        t.ixx, t.ixy, t.ixz, //
        t.ixy, t.iyy, t.iyz, //
        t.ixz, t.iyz, t.izz,
    );
    if !tensor.iter().all(|v| v.is_finite()) {
        return Err(Error::InvalidInertia {
            link: link.name.clone(),
            reason: "the inertia tensor is not finite".into(),
        });
    }
    let origin = Pose::from_xyz_rpy(*i.origin.xyz, *i.origin.rpy);
    // The tensor about the centre of mass, in the link's axes.
    let tensor = origin.rotation * tensor * origin.rotation.transpose();
    let eig = tensor.symmetric_eigenvalues();
    let trace = tensor.trace();
    if eig.iter().any(|&e| e < -1e-9 * trace.abs().max(1e-12)) {
        return Err(Error::InvalidInertia {
            link: link.name.clone(),
            reason: "the inertia tensor is not positive semi-definite".into(),
        });
    }
    Ok(Some(MassProperties::with_inertia_matrix(
        convert::vector(&origin.translation),
        m,
        convert::matrix(&tensor),
    )))
}

/// The default mass of a massless link (see [`DEFAULT_LINK_MASS`]).
fn default_mass() -> MassProperties {
    let i = 0.4 * DEFAULT_LINK_MASS * DEFAULT_LINK_RADIUS * DEFAULT_LINK_RADIUS;
    MassProperties::new(
        rapier3d_f64::math::Vector::ZERO,
        DEFAULT_LINK_MASS,
        rapier3d_f64::math::Vector::splat(i),
    )
}

/// A URDF tree: the joints by child link, and each link's child joints.
struct Tree<'a> {
    robot: &'a urdf_rs::Robot,
    parent_joint: HashMap<&'a str, usize>,
    children: HashMap<&'a str, Vec<usize>>,
    links: HashMap<&'a str, usize>,
}

impl<'a> Tree<'a> {
    fn new(robot: &'a urdf_rs::Robot) -> Tree<'a> {
        let mut parent_joint = HashMap::new();
        let mut children: HashMap<&str, Vec<usize>> = HashMap::new();
        for (i, j) in robot.joints.iter().enumerate() {
            parent_joint.insert(j.child.link.as_str(), i);
            children.entry(j.parent.link.as_str()).or_default().push(i);
        }
        let links = robot
            .links
            .iter()
            .enumerate()
            .map(|(i, l)| (l.name.as_str(), i))
            .collect();
        Tree {
            robot,
            parent_joint,
            children,
            links,
        }
    }

    fn link(&self, name: &str) -> Option<&'a urdf_rs::Link> {
        self.links.get(name).map(|&i| &self.robot.links[i])
    }

    /// The joints from `base` down to `tip`.
    fn path(&self, base: &str, tip: &str) -> Option<Vec<usize>> {
        let mut path = Vec::new();
        let mut cur = tip;
        while cur != base {
            let &j = self.parent_joint.get(cur)?;
            path.push(j);
            cur = self.robot.joints[j].parent.link.as_str();
        }
        path.reverse();
        Some(path)
    }

    /// The mass of `link` and of every link below it not on `on_path`, with their joints at
    /// zero, in `link`'s frame; the names of massless links that fell back to the default are
    /// pushed to `defaulted` (a massless link *off* the chain is simply massless).
    fn subtree_mass(
        &self,
        link: &str,
        on_path: &[usize],
        on_chain: bool,
        defaulted: &mut Vec<String>,
    ) -> Result<Option<MassProperties>, Error> {
        let mut total = match self.link(link) {
            Some(l) => link_mass(l)?,
            None => None,
        };
        if total.is_none() && on_chain {
            defaulted.push(link.to_owned());
            total = Some(default_mass());
        }
        for &j in self.children.get(link).map(Vec::as_slice).unwrap_or(&[]) {
            if on_path.contains(&j) {
                continue;
            }
            let joint = &self.robot.joints[j];
            let child = joint.child.link.as_str();
            if let Some(m) = self.subtree_mass(child, on_path, false, defaulted)? {
                let origin = Pose::from_xyz_rpy(*joint.origin.xyz, *joint.origin.rpy);
                let moved = m.transform_by(&convert::pose(&origin));
                total = Some(match total {
                    Some(t) => t + moved,
                    None => moved,
                });
            }
        }
        Ok(total)
    }
}

impl Arm {
    /// The chain of `model` (its base to its tip) with the masses of `urdf`.
    pub(crate) fn new(urdf: &Urdf, model: &Model) -> Result<Arm, Error> {
        let robot = urdf.robot();
        let tree = Tree::new(robot);
        let path = tree
            .path(model.base(), model.tip())
            .ok_or_else(|| Error::ChainNotInUrdf {
                base: model.base().to_owned(),
                tip: model.tip().to_owned(),
            })?;
        let mut defaulted = Vec::new();
        // Mass of the current body and the pose from its frame to the link being added.
        let mut body_mass = tree
            .subtree_mass(model.base(), &path, false, &mut defaulted)?
            .unwrap_or_else(default_mass);
        let mut pending = Pose::IDENTITY;
        let mut base_mass = None;
        let mut joints: Vec<ArmJoint> = Vec::new();
        for &ji in &path {
            let j = &robot.joints[ji];
            let origin = Pose::from_xyz_rpy(*j.origin.xyz, *j.origin.rpy);
            let child = j.child.link.as_str();
            match j.joint_type {
                urdf_rs::JointType::Fixed => {
                    pending = pending.compose(&origin);
                    if let Some(m) = tree.subtree_mass(child, &path, false, &mut defaulted)? {
                        body_mass += m.transform_by(&convert::pose(&pending));
                    }
                }
                _ => {
                    let i = joints.len();
                    let Some(mj) = model.joints().get(i) else {
                        return Err(Error::ChainNotInUrdf {
                            base: model.base().to_owned(),
                            tip: model.tip().to_owned(),
                        });
                    };
                    if mj.name() != j.name {
                        return Err(Error::ChainNotInUrdf {
                            base: model.base().to_owned(),
                            tip: model.tip().to_owned(),
                        });
                    }
                    // Close the body before this joint.
                    match joints.last_mut() {
                        Some(prev) => prev.mass = body_mass,
                        None => base_mass = Some(body_mass),
                    }
                    // No (or a zero) effort limit: the servo is not capped.
                    let effort = match mj.limits().effort {
                        e if e.is_finite() && e > 0.0 => e,
                        _ => f64::INFINITY,
                    };
                    joints.push(ArmJoint {
                        name: j.name.clone(),
                        kind: mj.kind(),
                        parent_from_joint: pending.compose(&origin),
                        axis: mj.axis(),
                        effort,
                        mass: default_mass(),
                    });
                    pending = Pose::IDENTITY;
                    body_mass = tree
                        .subtree_mass(child, &path, true, &mut defaulted)?
                        .unwrap_or_else(default_mass);
                }
            }
        }
        let Some(last) = joints.last_mut() else {
            return Err(Error::NoMovingJoint {
                base: model.base().to_owned(),
                tip: model.tip().to_owned(),
            });
        };
        last.mass = body_mass;
        Ok(Arm {
            joints,
            base_mass: base_mass.unwrap_or_else(default_mass),
            last_from_tool: pending.compose(model.tool()),
            defaulted,
        })
    }

    /// The arm with the joints that `moving` leaves out held rigidly at `q` (a held servo's
    /// deflection is not simulated): the moving joints with the bodies between them merged.
    pub(crate) fn merged(&self, moving: &[bool], q: &[f64]) -> Arm {
        let mut out = Arm {
            joints: Vec::new(),
            base_mass: self.base_mass,
            last_from_tool: self.last_from_tool,
            defaulted: self.defaulted.clone(),
        };
        // From the current body's frame to the frame of joint i's child (held so far).
        let mut pending = Pose::IDENTITY;
        for (i, j) in self.joints.iter().enumerate() {
            if moving[i] {
                out.joints.push(ArmJoint {
                    parent_from_joint: pending.compose(&j.parent_from_joint),
                    ..j.clone()
                });
                pending = Pose::IDENTITY;
                continue;
            }
            pending = pending
                .compose(&j.parent_from_joint)
                .compose(&joint_motion(j, q[i]));
            let m = j.mass.transform_by(&convert::pose(&pending));
            match out.joints.last_mut() {
                Some(last) => last.mass += m,
                None => out.base_mass += m,
            }
        }
        out.last_from_tool = pending.compose(&self.last_from_tool);
        out
    }

    /// The engine's joint for moving joint `i` (its motor's targets, gains and force cap not yet
    /// set).
    pub(crate) fn engine_joint(&self, i: usize) -> GenericJoint {
        let j = &self.joints[i];
        let axis = convert::vector(&j.axis);
        // The engine's free axis is its joint frame's x: turn x onto the URDF axis.
        let align = GenericJoint::complete_ang_frame(axis);
        let frame1 =
            convert::pose(&j.parent_from_joint) * rapier3d_f64::math::Pose::from_rotation(align);
        let frame2 = rapier3d_f64::math::Pose::from_rotation(align);
        let locked = match j.kind {
            JointKind::Prismatic => JointAxesMask::LOCKED_PRISMATIC_AXES,
            _ => JointAxesMask::LOCKED_REVOLUTE_AXES,
        };
        GenericJointBuilder::new(locked)
            .local_frame1(frame1)
            .local_frame2(frame2)
            .motor_model(self.free_axis(i), MotorModel::AccelerationBased)
            .contacts_enabled(false)
            .build()
    }

    /// The motor axis of joint `i`.
    pub(crate) fn free_axis(&self, i: usize) -> JointAxis {
        match self.joints[i].kind {
            JointKind::Prismatic => JointAxis::LinX,
            _ => JointAxis::AngX,
        }
    }
}
