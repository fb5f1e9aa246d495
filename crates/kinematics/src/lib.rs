//! Forward kinematics and geometric Jacobians of serial chains loaded from URDF.
//!
//! [`Urdf`] parses and checks a robot description; [`Urdf::chain`] builds a validated,
//! immutable [`Model`] of the serial chain from a named base link to a named tip link, and
//! [`Model::make_data`] gives the scratch [`Data`] that the kernels ([`forward`],
//! [`forward_with_jacobian`], [`jacobian_at_point`], [`point_velocity`],
//! [`point_acceleration`], [`link_poses`]) write
//! into without allocating. Poses are in the base link's frame even when the base is not the
//! URDF's root. A tool frame fixed to the tip ([`Model::with_tool`]) moves the evaluated point,
//! e.g. to the centre of a ball held in the hand. Each link carries [`Capsule`]s bounding its
//! URDF collision (or visual) primitives, for clearance checks such as a table below the arm.
//!
//! It does not do inverse kinematics, dynamics, collision checking or xacro expansion, and it
//! refuses what it would model wrongly (floating/planar/spherical or mimic joints in the chain,
//! zero axes, missing limits) with a typed [`Error`] instead of guessing.
//!
//! ```
//! use kinematics::{Model, forward_with_jacobian};
//! # fn main() -> Result<(), kinematics::Error> {
//! let urdf = r#"<robot name="arm">
//!   <link name="base"/><link name="upper"/><link name="hand"/>
//!   <joint name="shoulder" type="revolute">
//!     <parent link="base"/><child link="upper"/><axis xyz="0 0 1"/>
//!     <limit lower="-3" upper="3" velocity="2" effort="50"/>
//!   </joint>
//!   <joint name="wrist" type="fixed">
//!     <parent link="upper"/><child link="hand"/><origin xyz="0.5 0 0"/>
//!   </joint>
//! </robot>"#;
//! let model = Model::from_urdf_str(urdf, "base", "hand")?;
//! let mut data = model.make_data();
//! let (pose, jac) = forward_with_jacobian(&model, &mut data, &[std::f64::consts::FRAC_PI_2])?;
//! assert!((pose.translation.y - 0.5).abs() < 1e-12);
//! assert!((jac[(0, 0)] + 0.5).abs() < 1e-12); // v_x = -0.5 m/s per rad/s
//! # Ok(())
//! # }
//! ```
//!
//! # Features
//! - `proptest`: the `strategies` module with proptest strategies for joint vectors within a
//!   model's limits.
//!
//! # References
//! - `[URDF]` ROS URDF XML specification, `<joint>` and `<origin>` (rpy = fixed-axis X-Y-Z).
//! - `[Siciliano2009]` B. Siciliano et al., *Robotics: Modelling, Planning and Control*, §3.1
//!   (geometric Jacobian).
//! - `[Paper]` *Realizing Target-Directed Throwing With a Real Robot Using Machine Learning Techniques*
//!   (the paper this workspace implements; equation numbers are its), §3 (forward kinematics of
//!   the task-space trajectory).

mod error;
mod geometry;
mod kernel;
mod model;
mod pose;
mod scan;
mod sincos;
mod urdf;
mod vector;

#[cfg(feature = "proptest")]
pub mod strategies;

pub use error::Error;
pub use geometry::{Capsule, GeometrySource};
pub use model::{
    ChainJoint, ChainLink, Data, JointKind, JointLimits, MAX_REACH, Model, PointAcceleration,
    PointVelocity, forward, forward_with_jacobian, jacobian_at_point, link_poses,
    point_acceleration, point_velocity,
};
pub use pose::Pose;
pub use scan::{MAX_URDF_BYTES, MAX_URDF_DEPTH};
pub use sincos::sin_cos;
pub use urdf::Urdf;
/// The URDF parser whose `Robot` [`Urdf::robot`] exposes, re-exported so that users need no
/// matching version of it.
pub use urdf_rs;
pub use vector::{unit_vector, vector_length};

/// Re-exported so users need not depend on nalgebra to name poses and Jacobians.
pub use nalgebra;

#[cfg(test)]
mod tests;
