//! Properties of the shipped chains over their whole joint ranges (strategies from
//! `kinematics::strategies`).

use kinematics::nalgebra::{Point3, Vector3};
use kinematics::strategies::{joint_positions, joint_velocities};
use kinematics::{Model, forward_with_jacobian, point_velocity};
use proptest::prelude::*;

use crate::repo;

fn throwbot() -> Model {
    Model::from_urdf_file(repo("robots/throwbot.urdf"), "base_link", "ball").unwrap()
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    /// The ball's velocity J(q)q' equals the time derivative of its position along q + t q'.
    #[test]
    fn ball_velocity_is_the_derivative_of_its_position(
        (q, qd) in joint_positions(&throwbot()).prop_flat_map(|q| (Just(q), joint_velocities(&throwbot())))
    ) {
        let m = throwbot();
        let mut d = m.make_data();
        let v = point_velocity(&m, &mut d, &q, &qd, &Point3::origin()).unwrap();
        let h = 1e-6;
        let at = |s: f64| {
            let qs: Vec<f64> = q.iter().zip(&qd).map(|(a, b)| a + s * b).collect();
            m.forward_once(&qs).unwrap().translation
        };
        let fd: Vector3<f64> = (at(h) - at(-h)) / (2.0 * h);
        prop_assert!((v.linear - fd).norm() < 1e-7 * (1.0 + fd.norm()), "{} vs {}", v.linear, fd);
    }

    /// Rotation stays orthonormal over the whole range, and the angular Jacobian rows are unit
    /// joint axes for revolute joints.
    #[test]
    fn rotations_are_orthonormal_and_axes_unit(q in joint_positions(&throwbot())) {
        let m = throwbot();
        let mut d = m.make_data();
        let (pose, jac) = forward_with_jacobian(&m, &mut d, &q).unwrap();
        let r = pose.rotation;
        prop_assert!((r.transpose() * r - kinematics::nalgebra::Matrix3::identity()).abs().max() < 1e-12);
        prop_assert!((r.determinant() - 1.0).abs() < 1e-12);
        for c in 0..m.dof() {
            let w = Vector3::new(jac[(3, c)], jac[(4, c)], jac[(5, c)]);
            prop_assert!((w.norm() - 1.0).abs() < 1e-12);
        }
    }
}
