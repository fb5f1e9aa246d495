//! The shipped robots load, have the documented structure and published numbers.

use approx::assert_relative_eq;
use kinematics::{Model, Urdf};

use crate::repo;

#[test]
fn throwbot_has_a_four_joint_torso_and_seven_joint_arm_with_full_dynamics_data() {
    let urdf = Urdf::from_file(repo("robots/throwbot.urdf")).unwrap();
    let model = urdf.chain("base_link", "r_hand").unwrap();
    assert_eq!(model.dof(), 11);
    let names: Vec<_> = model.joints().iter().map(|j| j.name()).collect();
    assert_eq!(
        &names[..4],
        ["torso_yaw", "torso_pitch", "torso_pitch2", "torso_roll"]
    );
    assert_eq!(urdf.chain("chest", "r_hand").unwrap().dof(), 7);
    for j in model.joints() {
        let l = j.limits();
        assert!(
            l.lower < l.upper && l.velocity.is_finite() && l.effort.is_finite() && l.effort > 0.0
        );
    }
    for link in &urdf.robot().links {
        let i = &link.inertial;
        assert!(i.mass.value > 0.0, "{} has no mass", link.name);
        let (a, b, c) = (i.inertia.ixx, i.inertia.iyy, i.inertia.izz);
        // Principal moments must be positive and satisfy the triangle inequality.
        assert!(a > 0.0 && b > 0.0 && c > 0.0, "{}", link.name);
        assert!(a + b >= c && b + c >= a && a + c >= b, "{}", link.name);
    }
    // At q = 0 the arm hangs straight down: hand at shoulder height minus arm length.
    let pose = model.forward_once(&[0.0; 11]).unwrap();
    assert_relative_eq!(pose.translation.x, 0.0, epsilon = 1e-12);
    assert_relative_eq!(pose.translation.y, -0.21, epsilon = 1e-12);
    assert_relative_eq!(
        pose.translation.z,
        1.49 - 0.30 - 0.28 - 0.04,
        epsilon = 1e-12
    );
}

#[test]
fn panda_matches_its_published_dh_parameters() {
    let model =
        Model::from_urdf_file(repo("robots/panda.urdf"), "panda_link0", "panda_link8").unwrap();
    assert_eq!(model.dof(), 7);
    // q = 0: flange at x = a4 + a7... = 0.088, z = d1 + d3 + d5 - d_flange.
    let p = model.forward_once(&[0.0; 7]).unwrap();
    assert_relative_eq!(p.translation.x, 0.088, epsilon = 1e-12);
    assert_relative_eq!(p.translation.y, 0.0, epsilon = 1e-12);
    assert_relative_eq!(
        p.translation.z,
        0.333 + 0.316 + 0.384 - 0.107,
        epsilon = 1e-12
    );
    // Published limits (Franka FCI "Robot and interface specifications").
    let j4 = model.joints()[3].limits();
    assert_eq!(
        (j4.lower, j4.upper, j4.velocity, j4.effort),
        (-3.0718, -0.0698, 2.175, 87.0)
    );
    let j6 = model.joints()[5].limits();
    assert_eq!(
        (j6.lower, j6.upper, j6.velocity, j6.effort),
        (-0.0175, 3.7525, 2.61, 12.0)
    );
}

/// Standard DH: `Rz(θ) Tz(d) Tx(a) Rx(α)` per row, the product from the base.
fn standard_dh(rows: &[[f64; 3]], q: &[f64]) -> nalgebra::Isometry3<f64> {
    use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector3};
    rows.iter()
        .zip(q)
        .fold(Isometry3::identity(), |t, (&[d, a, alpha], &theta)| {
            t * Isometry3::from_parts(
                Translation3::identity(),
                UnitQuaternion::from_axis_angle(&Vector3::z_axis(), theta),
            ) * Isometry3::translation(a, 0.0, d)
                * Isometry3::from_parts(
                    Translation3::identity(),
                    UnitQuaternion::from_axis_angle(&Vector3::x_axis(), alpha),
                )
        })
}

#[test]
fn ur5_matches_its_published_dh_parameters() {
    use std::f64::consts::FRAC_PI_2;
    let model = Model::from_urdf_file(repo("robots/ur5.urdf"), "base", "tool0").unwrap();
    assert_eq!(model.dof(), 6);
    // Universal Robots' published standard DH table (d, a, α) of the UR5.
    let rows = [
        [0.089159, 0.0, FRAC_PI_2],
        [0.0, -0.425, 0.0],
        [0.0, -0.39225, 0.0],
        [0.10915, 0.0, FRAC_PI_2],
        [0.09465, 0.0, -FRAC_PI_2],
        [0.0823, 0.0, 0.0],
    ];
    for q in [
        [0.0; 6],
        [0.3, -1.2, 1.4, -0.5, 1.1, 2.0],
        [-2.5, 0.7, -2.2, 3.0, -1.6, -4.0],
    ] {
        let p = model.forward_once(&q).unwrap();
        let dh = standard_dh(&rows, &q);
        assert_relative_eq!(p.translation, dh.translation.vector, epsilon = 1e-12);
        assert_relative_eq!(
            p.rotation,
            dh.rotation.to_rotation_matrix().into_inner(),
            epsilon = 1e-12
        );
    }
    for j in model.joints() {
        let l = j.limits();
        assert_eq!(
            (l.lower, l.upper),
            (-std::f64::consts::TAU, std::f64::consts::TAU)
        );
        assert_eq!(l.velocity, std::f64::consts::PI);
    }
}

#[test]
fn throwbot_s_ball_link_is_the_ball_tool_frame() {
    use kinematics::Pose;
    let urdf = Urdf::from_file(repo("robots/throwbot.urdf")).unwrap();
    let ball = urdf.chain("base_link", "ball").unwrap();
    let tool = urdf
        .chain("base_link", "r_hand")
        .unwrap()
        .with_tool(Pose::from_xyz_rpy([0.045, 0.0, -0.07], [0.0; 3]))
        .unwrap();
    assert_eq!(ball.dof(), 11);
    for q in [
        [0.0; 11],
        [0.3, 0.2, -0.1, 0.1, -1.2, -0.2, 0.4, -0.9, 0.5, -0.6, 0.3],
    ] {
        let (a, b) = (
            ball.forward_once(&q).unwrap(),
            tool.forward_once(&q).unwrap(),
        );
        assert_relative_eq!(a.translation, b.translation, epsilon = 1e-15);
        assert_relative_eq!(a.rotation, b.rotation, epsilon = 1e-15);
    }
}
