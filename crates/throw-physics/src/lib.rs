//! A robot made of physics, to check throwkit against physics it did not write.
//!
//! The crate's [`PhysicsRobot`] executes throw configurations in the rapier3d rigid-body engine:
//! the URDF's arm with its masses and inertias, each joint on a PD position servo capped at its
//! effort limit tracking the commanded Bézier trajectory at the controller's rate; a ball held
//! against a palm by fingers that let go over a finite time, so that it leaves by contact, with
//! friction; its flight through air with a Reynolds-dependent drag, lift from its own spin and
//! wind; the landing reported by a camera with lens distortion that is not where its calibration
//! says. Optionally the robot stands on a compliant mount. Every effect is a physical setting of
//! [`PhysicsTruth`]; none is implemented with the catalogue's (`ballistic_fwd::Effect`) formula,
//! and each setting's docs say how it differs from the catalogue's model.
//!
//! The default truth is a well-built robot in a vacuum with an ideal camera: the forward
//! model's assumptions as far as physics allows. What is left between the two even then (the
//! servos' finite stiffness, the ball leaving with the hand's whole velocity, not its component
//! along the aperture axis) is real, and measured by the tests.

mod air;
mod arm;
mod camera;
mod cases;
mod error;
mod robot;
mod study;
mod truth;

pub use air::{Air, lift_coefficient, sphere_drag_coefficient};
pub use arm::{DEFAULT_LINK_MASS, DEFAULT_LINK_RADIUS};
pub use camera::LabCamera;
pub use cases::{CASE_NAMES, Expected, PhysicsCase, Score, physics_case, score};
pub use error::Error;
pub use robot::PhysicsRobot;
pub use study::{PhysicsStudyCase, study_physics};
pub use truth::{HandSettings, MountSettings, PhysicsNoise, PhysicsTruth, ServoSettings};
