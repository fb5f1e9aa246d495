//! Unit tests: closed forms, Jacobian checks, and every error case.

use approx::assert_relative_eq;
use nalgebra::{Point3, Vector3};
use proptest::prelude::*;

use crate::*;

const LIMIT: &str = r#"<limit lower="-3.1" upper="3.1" velocity="2" effort="10"/>"#;

/// A planar arm in the x-y plane: revolute joints about z with links of the given lengths,
/// a fixed joint to the tip.
fn planar(lengths: &[f64]) -> String {
    let mut s = String::from(r#"<robot name="planar"><link name="l0"/>"#);
    for (i, len) in lengths.iter().enumerate() {
        let prev_len = if i == 0 { 0.0 } else { lengths[i - 1] };
        s += &format!(
            r#"<link name="l{n}"/><joint name="j{i}" type="revolute"><parent link="l{i}"/><child link="l{n}"/>
            <origin xyz="{prev_len} 0 0"/><axis xyz="0 0 1"/>{LIMIT}</joint>"#,
            n = i + 1
        );
        let _ = len;
    }
    let last = lengths.len();
    s += &format!(
        r#"<link name="tip"/><joint name="to_tip" type="fixed"><parent link="l{last}"/><child link="tip"/>
        <origin xyz="{} 0 0"/></joint></robot>"#,
        lengths[last - 1]
    );
    s
}

#[test]
fn planar_2r_closed_form() {
    let (l1, l2) = (0.7, 0.4);
    let m = Model::from_urdf_str(&planar(&[l1, l2]), "l0", "tip").unwrap();
    assert_eq!(m.dof(), 2);
    let mut d = m.make_data();
    for &(a, b) in &[(0.3, -1.2), (2.0, 0.5), (-1.0, 3.0)] {
        let (pose, jac) = forward_with_jacobian(&m, &mut d, &[a, b]).unwrap();
        let x = l1 * f64::cos(a) + l2 * f64::cos(a + b);
        let y = l1 * f64::sin(a) + l2 * f64::sin(a + b);
        assert_relative_eq!(pose.translation, Vector3::new(x, y, 0.0), epsilon = 1e-14);
        // Textbook 2R Jacobian.
        assert_relative_eq!(jac[(0, 0)], -y, epsilon = 1e-14);
        assert_relative_eq!(jac[(1, 0)], x, epsilon = 1e-14);
        assert_relative_eq!(jac[(0, 1)], -l2 * f64::sin(a + b), epsilon = 1e-14);
        assert_relative_eq!(jac[(1, 1)], l2 * f64::cos(a + b), epsilon = 1e-14);
        assert_relative_eq!(jac[(5, 0)], 1.0);
        assert_relative_eq!(jac[(5, 1)], 1.0);
        // Orientation: rotation by a + b about z.
        assert_relative_eq!(pose.rotation[(0, 0)], f64::cos(a + b), epsilon = 1e-14);
        assert_relative_eq!(pose.rotation[(1, 0)], f64::sin(a + b), epsilon = 1e-14);
    }
}

#[test]
fn planar_3r_closed_form() {
    let ls = [0.5, 0.3, 0.2];
    let m = Model::from_urdf_str(&planar(&ls), "l0", "tip").unwrap();
    let q = [0.4, -0.9, 1.3];
    let p = m.forward_once(&q).unwrap().translation;
    let (mut x, mut y, mut phi) = (0.0, 0.0, 0.0);
    for (l, qi) in ls.iter().zip(q) {
        phi += qi;
        x += l * f64::cos(phi);
        y += l * f64::sin(phi);
    }
    assert_relative_eq!(p, Vector3::new(x, y, 0.0), epsilon = 1e-14);
}

/// A 3-D chain with a fixed joint in the middle, a general axis, a prismatic and a continuous
/// joint, and rotated origins.
const MIXED: &str = r#"<robot name="mixed">
  <link name="world"/><link name="base"/><link name="a"/><link name="b"/><link name="c"/>
  <link name="d"/><link name="e"/><link name="hand"/><link name="off_chain"/>
  <joint name="mount" type="fixed"><parent link="world"/><child link="base"/>
    <origin xyz="0.3 -0.2 0.8" rpy="0.1 0.2 0.3"/></joint>
  <joint name="j1" type="revolute"><parent link="base"/><child link="a"/>
    <origin xyz="0 0 0.1" rpy="0 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-2" upper="2" velocity="2" effort="50"/></joint>
  <joint name="j2" type="revolute"><parent link="a"/><child link="b"/>
    <origin xyz="0.05 0 0.2" rpy="1.5707963267948966 0 0"/><axis xyz="0 -1 0"/>
    <limit lower="-2" upper="2" velocity="2" effort="50"/></joint>
  <joint name="middle" type="fixed"><parent link="b"/><child link="c"/>
    <origin xyz="0.3 0.01 -0.02" rpy="0.2 -0.1 0.4"/></joint>
  <joint name="j3" type="prismatic"><parent link="c"/><child link="d"/>
    <origin xyz="0.1 0 0"/><axis xyz="1 0 0"/>
    <limit lower="0" upper="0.3" velocity="0.5" effort="100"/></joint>
  <joint name="j4" type="continuous"><parent link="d"/><child link="e"/>
    <origin xyz="0 0.1 0" rpy="0 0.5 0"/><axis xyz="0.3 0.5 0.8"/></joint>
  <joint name="j5" type="revolute"><parent link="e"/><child link="hand"/>
    <origin xyz="0.05 0.02 0.12" rpy="-0.3 0.2 0.1"/><axis xyz="-1 0 0"/>
    <limit lower="-1" upper="1" velocity="3" effort="5"/></joint>
  <joint name="side" type="fixed"><parent link="a"/><child link="off_chain"/></joint>
  <transmission name="t1"><type>transmission_interface/SimpleTransmission</type></transmission>
  <gazebo reference="a"><material>Gazebo/Grey</material></gazebo>
</robot>"#;

fn mixed() -> Model {
    Model::from_urdf_str(MIXED, "world", "hand").unwrap()
}

/// Reference FK by composing URDF transforms directly, joint by joint (no folding, no
/// specialisation): an independent computation of the same pose. `order`: the chain's joints.
fn reference_fk_of(text: &str, order: &[&str], q: &[f64]) -> Pose {
    let urdf = Urdf::from_text(text).unwrap();
    let robot = urdf.robot();
    let mut qi = q.iter();
    let mut cur = Pose::IDENTITY;
    for name in order {
        let j = robot.joints.iter().find(|j| j.name == *name).unwrap();
        cur = cur * Pose::from_xyz_rpy(*j.origin.xyz, *j.origin.rpy);
        let axis = nalgebra::Unit::new_normalize(Vector3::from(*j.axis.xyz));
        let motion = match j.joint_type {
            urdf_rs::JointType::Fixed => Pose::IDENTITY,
            urdf_rs::JointType::Prismatic => Pose {
                rotation: nalgebra::Matrix3::identity(),
                translation: axis.into_inner() * *qi.next().unwrap(),
            },
            _ => Pose {
                rotation: *nalgebra::Rotation3::from_axis_angle(&axis, *qi.next().unwrap())
                    .matrix(),
                translation: Vector3::zeros(),
            },
        };
        cur = cur * motion;
    }
    cur
}

fn reference_fk(q: &[f64]) -> Pose {
    let order = ["mount", "j1", "j2", "middle", "j3", "j4", "j5"];
    reference_fk_of(MIXED, &order, q)
}

/// Every kernel path: aligned revolute joints about ±x, ±y, ±z; revolute and prismatic joints
/// behind signed-permutation origins (rpy multiples of π/2); prismatic joints behind an identity
/// origin; and general ones.
#[test]
fn every_kernel_path_matches_direct_composition() {
    let joints = [
        ("revolute", "0 0 0.1", "0 0 0", "1 0 0"),
        ("revolute", "0.1 0 0", "0 0 0", "0 -1 0"),
        ("revolute", "0 0.2 0", "0 0 0", "0 0 -1"),
        ("revolute", "0.1 0 0.3", "1.5707963267948966 0 0", "0 0 1"),
        ("revolute", "0 0.1 0", "0 -1.5707963267948966 0", "1 0 0"),
        ("revolute", "0.05 0 0", "0 0 3.141592653589793", "0 -1 0"),
        ("prismatic", "0 0 0.1", "0 0 0", "0 0 1"),
        ("prismatic", "0 0.1 0", "0 1.5707963267948966 0", "0 -1 0"),
        ("prismatic", "0.1 0.1 0", "0 0 0", "0.6 0.8 0"),
        ("revolute", "0.1 0.1 0", "0.3 0.2 0.1", "1 0 0"),
    ];
    let mut text = String::from(r#"<robot name="paths"><link name="l0"/>"#);
    let mut names = Vec::new();
    for (i, (kind, xyz, rpy, axis)) in joints.iter().enumerate() {
        text += &format!(
            r#"<link name="l{n}"/><joint name="j{i}" type="{kind}"><parent link="l{i}"/><child link="l{n}"/>
            <origin xyz="{xyz}" rpy="{rpy}"/><axis xyz="{axis}"/>{LIMIT}</joint>"#,
            n = i + 1
        );
        names.push(format!("j{i}"));
    }
    text += "</robot>";
    let order: Vec<&str> = names.iter().map(|s| s.as_str()).collect();
    let m = Model::from_urdf_str(&text, "l0", &format!("l{}", joints.len())).unwrap();
    use crate::kernel::Step;
    let kinds: Vec<&str> = m
        .steps
        .iter()
        .map(|s| match s {
            Step::Aligned { .. } => "aligned",
            Step::Sparse { .. } => "sparse",
            Step::General { .. } => "general",
        })
        .collect();
    assert_eq!(
        kinds,
        [
            "aligned", "aligned", "aligned", "sparse", "sparse", "sparse", "sparse", "sparse",
            "general", "general"
        ]
    );
    let mut d = m.make_data();
    for k in 0..20 {
        let q: Vec<f64> = (0..joints.len())
            .map(|j| ((k * 13 + j * 7) as f64).sin() * 2.5)
            .collect();
        let a = m.forward_once(&q).unwrap();
        let b = reference_fk_of(&text, &order, &q);
        assert_relative_eq!(a.translation, b.translation, epsilon = 1e-13);
        assert_relative_eq!(a.rotation, b.rotation, epsilon = 1e-13);
        let (_, jac) = forward_with_jacobian(&m, &mut d, &q).unwrap();
        let fd = fd_jacobian(&m, &q, &Point3::origin());
        assert!((jac - &fd).abs().max() < 1e-8);
    }
}

#[test]
fn mixed_chain_matches_direct_composition() {
    let m = mixed();
    assert_eq!(m.dof(), 5);
    let names: Vec<_> = m.joints().iter().map(|j| j.name()).collect();
    assert_eq!(names, ["j1", "j2", "j3", "j4", "j5"]);
    assert_eq!(m.joints()[3].kind(), JointKind::Continuous);
    assert_eq!(m.joints()[3].limits().lower, f64::NEG_INFINITY);
    assert_relative_eq!(m.joints()[3].axis().norm(), 1.0, epsilon = 1e-15);
    for q in [
        [0.0; 5],
        [0.3, -0.5, 0.2, 2.5, -0.7],
        [-1.9, 1.9, 0.05, -4.0, 0.9],
    ] {
        let a = m.forward_once(&q).unwrap();
        let b = reference_fk(&q);
        assert_relative_eq!(a.translation, b.translation, epsilon = 1e-14);
        assert_relative_eq!(a.rotation, b.rotation, epsilon = 1e-14);
    }
}

#[test]
fn base_that_is_not_the_root_gives_poses_in_its_own_frame() {
    let urdf = Urdf::from_text(MIXED).unwrap();
    assert_eq!(urdf.root_link(), "world");
    let from_world = urdf.chain("world", "hand").unwrap();
    let from_base = urdf.chain("base", "hand").unwrap();
    let q = [0.3, -0.5, 0.2, 2.5, -0.7];
    let world_hand = from_world.forward_once(&q).unwrap();
    let base_hand = from_base.forward_once(&q).unwrap();
    let world_base = Pose::from_xyz_rpy([0.3, -0.2, 0.8], [0.1, 0.2, 0.3]);
    let expected = world_base.inverse() * world_hand;
    assert_relative_eq!(base_hand.translation, expected.translation, epsilon = 1e-14);
    assert_relative_eq!(base_hand.rotation, expected.rotation, epsilon = 1e-14);
    // A sub-chain in the middle works too.
    let mid = urdf.chain("b", "e").unwrap();
    assert_eq!(mid.dof(), 2);
}

#[test]
fn link_poses_cover_the_chain_including_fixed_links() {
    let m = mixed();
    let q = [0.3, -0.5, 0.2, 2.5, -0.7];
    let mut d = m.make_data();
    let names: Vec<_> = m.links().iter().map(|l| l.name().to_owned()).collect();
    assert_eq!(names, ["world", "base", "a", "b", "c", "d", "e", "hand"]);
    let poses = link_poses(&m, &mut d, &q).unwrap().to_vec();
    let tip = m.forward_once(&q).unwrap();
    assert_relative_eq!(poses[7].translation, tip.translation, epsilon = 1e-15);
    assert_relative_eq!(
        poses[1].translation,
        Vector3::new(0.3, -0.2, 0.8),
        epsilon = 1e-15
    );
    // Link c hangs off b by the fixed joint "middle".
    let c = poses[3] * Pose::from_xyz_rpy([0.3, 0.01, -0.02], [0.2, -0.1, 0.4]);
    assert_relative_eq!(poses[4].rotation, c.rotation, epsilon = 1e-15);
    // Sub-chains agree with link poses.
    let to_c = Urdf::from_text(MIXED).unwrap().chain("world", "c").unwrap();
    let pc = to_c.forward_once(&q[..2]).unwrap();
    assert_relative_eq!(pc.translation, poses[4].translation, epsilon = 1e-14);
}

fn fd_jacobian(m: &Model, q: &[f64], point: &Point3<f64>) -> nalgebra::Matrix6xX<f64> {
    let h = 1e-6;
    let mut j = nalgebra::Matrix6xX::zeros(m.dof());
    for i in 0..m.dof() {
        let (mut qp, mut qm) = (q.to_vec(), q.to_vec());
        qp[i] += h;
        qm[i] -= h;
        let (a, b) = (m.forward_once(&qp).unwrap(), m.forward_once(&qm).unwrap());
        let v = (a.transform_point(point) - b.transform_point(point)) / (2.0 * h);
        // ω from the rotation derivative: skew(ω) = Ṙ Rᵀ.
        let r = m.forward_once(q).unwrap().rotation;
        let w = (a.rotation - b.rotation) / (2.0 * h) * r.transpose();
        let omega = Vector3::new(
            w[(2, 1)] - w[(1, 2)],
            w[(0, 2)] - w[(2, 0)],
            w[(1, 0)] - w[(0, 1)],
        ) / 2.0;
        j.fixed_view_mut::<3, 1>(0, i).copy_from(&v);
        j.fixed_view_mut::<3, 1>(3, i).copy_from(&omega);
    }
    j
}

fn mixed_q() -> impl Strategy<Value = Vec<f64>> {
    (
        -2.0..2.0f64,
        -2.0..2.0f64,
        0.0..0.3f64,
        -6.0..6.0f64,
        -1.0..1.0f64,
    )
        .prop_map(|(a, b, c, d, e)| vec![a, b, c, d, e])
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(128))]

    #[test]
    fn jacobian_matches_central_differences(q in mixed_q(), px in -0.2..0.2f64, py in -0.2..0.2f64) {
        let m = mixed();
        let mut d = m.make_data();
        let point = Point3::new(px, py, 0.1);
        let (_, jac) = jacobian_at_point(&m, &mut d, &q, &point).unwrap();
        let fd = fd_jacobian(&m, &q, &point);
        prop_assert!((jac - &fd).abs().max() < 1e-8, "{} vs {}", jac, fd);
        let (_, jtip) = forward_with_jacobian(&m, &mut d, &q).unwrap();
        let fd_tip = fd_jacobian(&m, &q, &Point3::origin());
        prop_assert!((jtip - &fd_tip).abs().max() < 1e-8);
    }

    #[test]
    fn point_velocity_is_jacobian_times_rate(q in mixed_q(), qd in prop::collection::vec(-2.0..2.0f64, 5)) {
        let m = mixed();
        let mut d = m.make_data();
        let point = Point3::new(0.02, -0.03, 0.05);
        let pv = point_velocity(&m, &mut d, &q, &qd, &point).unwrap();
        let (_, jac) = jacobian_at_point(&m, &mut d, &q, &point).unwrap();
        let tw = jac * nalgebra::DVector::from_column_slice(&qd);
        prop_assert!((pv.linear - tw.fixed_rows::<3>(0)).norm() < 1e-12);
        prop_assert!((pv.angular - tw.fixed_rows::<3>(3)).norm() < 1e-12);
    }
}

/// Velocity of `point` along `q(τ) = q + qd·τ + qdd·τ²/2` at `τ`.
fn velocity_along(
    m: &Model,
    (q, qd, qdd): (&[f64], &[f64], &[f64]),
    tau: f64,
    point: &Point3<f64>,
) -> Vector3<f64> {
    let mut d = m.make_data();
    let qt: Vec<f64> = (0..q.len())
        .map(|i| q[i] + qd[i] * tau + 0.5 * qdd[i] * tau * tau)
        .collect();
    let qdt: Vec<f64> = (0..q.len()).map(|i| qd[i] + qdd[i] * tau).collect();
    point_velocity(m, &mut d, &qt, &qdt, point).unwrap().linear
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(128))]

    #[test]
    fn point_acceleration_is_the_time_derivative_of_point_velocity(
        q in mixed_q(),
        qd in prop::collection::vec(-2.0..2.0f64, 5),
        qdd in prop::collection::vec(-5.0..5.0f64, 5),
    ) {
        let m = mixed();
        let mut d = m.make_data();
        let point = Point3::new(0.02, -0.03, 0.05);
        let acc = point_acceleration(&m, &mut d, &q, &qd, &qdd, &point).unwrap();
        let pv = point_velocity(&m, &mut d, &q, &qd, &point).unwrap();
        // The same sums in another order: equal to rounding.
        prop_assert!((acc.velocity.linear - pv.linear).norm() < 1e-14);
        prop_assert_eq!(acc.velocity.angular, pv.angular);
        prop_assert_eq!(acc.velocity.position, pv.position);
        // Central difference in time: truncation O(h² |v'''|) ~ 1e-9, rounding ~ 1e-16/h.
        let h = 1e-5;
        let path = (&q[..], &qd[..], &qdd[..]);
        let fd = (velocity_along(&m, path, h, &point) - velocity_along(&m, path, -h, &point))
            / (2.0 * h);
        prop_assert!((acc.linear - fd).norm() < 1e-7 * (1.0 + fd.norm()), "{} vs {}", acc.linear, fd);
    }
}

#[test]
fn point_acceleration_of_a_spinning_arm_is_centripetal_plus_tangential() {
    // One joint about z at the origin, tip 0.5 m along x: at q = 0 the tip is at (0.5, 0, 0).
    let m = Model::from_urdf_str(&planar(&[0.5]), "l0", "tip").unwrap();
    let mut d = m.make_data();
    let (w, alpha) = (3.0, -2.0);
    let acc = point_acceleration(&m, &mut d, &[0.0], &[w], &[alpha], &Point3::origin()).unwrap();
    // a = α × r + ω × (ω × r) = (−ω² r, α r, 0).
    let expected = Vector3::new(-w * w * 0.5, alpha * 0.5, 0.0);
    assert_relative_eq!(acc.linear, expected, epsilon = 1e-14);
    assert_relative_eq!(acc.angular, Vector3::new(0.0, 0.0, alpha), epsilon = 1e-15);
    assert_relative_eq!(
        acc.velocity.linear,
        Vector3::new(0.0, w * 0.5, 0.0),
        epsilon = 1e-15
    );
    let bad = point_acceleration(&m, &mut d, &[0.0], &[w], &[f64::NAN], &Point3::origin());
    assert!(matches!(
        bad,
        Err(Error::NonFiniteInput {
            what: "qdd",
            index: 0
        })
    ));
}

proptest! {
    /// A mounted chain is the plain chain seen from the world: every pose is `world_from_base`
    /// times the plain one, every velocity and acceleration the plain one rotated.
    #[test]
    fn a_mounted_chain_is_the_plain_chain_moved_rigidly(
        q in mixed_q(),
        qd in prop::collection::vec(-3.0..3.0f64, 5),
        qdd in prop::collection::vec(-10.0..10.0f64, 5),
        xyz in prop::array::uniform3(-2.0..2.0f64),
        rpy in prop::array::uniform3(-3.0..3.0f64),
    ) {
        let mount = Pose::from_xyz_rpy(xyz, rpy);
        let plain = mixed();
        let mounted = mixed().with_base(mount).unwrap();
        prop_assert_eq!(mounted.base_placement(), &mount);
        let point = Point3::new(0.02, -0.01, 0.05);
        let (mut d1, mut d2) = (plain.make_data(), mounted.make_data());
        let (p1, j1) = forward_with_jacobian(&plain, &mut d1, &q).unwrap();
        let (p1, j1) = (*p1, j1.clone());
        let (p2, j2) = forward_with_jacobian(&mounted, &mut d2, &q).unwrap();
        let expected = mount * p1;
        prop_assert!((p2.translation - expected.translation).norm() < 1e-12);
        prop_assert!((p2.rotation - expected.rotation).abs().max() < 1e-12);
        for c in 0..5 {
            let (lin, ang) = (j1.fixed_view::<3, 1>(0, c), j1.fixed_view::<3, 1>(3, c));
            prop_assert!((j2.fixed_view::<3, 1>(0, c) - mount.rotation * lin).norm() < 1e-12);
            prop_assert!((j2.fixed_view::<3, 1>(3, c) - mount.rotation * ang).norm() < 1e-12);
        }
        let a1 = point_acceleration(&plain, &mut d1, &q, &qd, &qdd, &point).unwrap();
        let a2 = point_acceleration(&mounted, &mut d2, &q, &qd, &qdd, &point).unwrap();
        let r = mount.rotation;
        prop_assert!((a2.velocity.position - mount.transform_point(&a1.velocity.position)).norm() < 1e-12);
        prop_assert!((a2.velocity.linear - r * a1.velocity.linear).norm() < 1e-11);
        prop_assert!((a2.velocity.angular - r * a1.velocity.angular).norm() < 1e-11);
        prop_assert!((a2.linear - r * a1.linear).norm() < 1e-10);
        prop_assert!((a2.angular - r * a1.angular).norm() < 1e-10);
        let v2 = point_velocity(&mounted, &mut d2, &q, &qd, &point).unwrap();
        prop_assert!((v2.linear - r * a1.velocity.linear).norm() < 1e-11);
        let l1 = link_poses(&plain, &mut d1, &q).unwrap().to_vec();
        let l2 = link_poses(&mounted, &mut d2, &q).unwrap();
        for (a, b) in l1.iter().zip(l2) {
            let e = mount * *a;
            prop_assert!((b.translation - e.translation).norm() < 1e-12);
            prop_assert!((b.rotation - e.rotation).abs().max() < 1e-12);
        }
    }
}

#[test]
fn a_base_placement_must_be_a_finite_rigid_motion() {
    let mut bad = Pose::IDENTITY;
    bad.translation.z = f64::INFINITY;
    assert!(matches!(
        mixed().with_base(bad),
        Err(Error::NonFinite { .. })
    ));
    let mut skew = Pose::IDENTITY;
    skew.rotation[(1, 1)] = 0.5;
    assert!(matches!(
        mixed().with_base(skew),
        Err(Error::NotARotation {
            what: "base placement",
            ..
        })
    ));
    let far = Pose::from_xyz_rpy([2e6, 0.0, 0.0], [0.0; 3]);
    assert!(matches!(
        mixed().with_base(far),
        Err(Error::ChainTooLong { .. })
    ));
    // A tool and a base compose: the order of the two calls does not matter.
    let (tool, mount) = (
        Pose::from_xyz_rpy([0.0, 0.05, 0.1], [0.0, 1.0, 0.0]),
        Pose::from_xyz_rpy([0.3, 0.0, 0.8], [0.0, 0.0, 1.2]),
    );
    let q = [0.3, -0.5, 0.2, 2.5, -0.7];
    let a = mixed().with_tool(tool).unwrap().with_base(mount).unwrap();
    let b = mixed().with_base(mount).unwrap().with_tool(tool).unwrap();
    let expected = mount * mixed().forward_once(&q).unwrap() * tool;
    for m in [a, b] {
        let p = m.forward_once(&q).unwrap();
        assert_relative_eq!(p.translation, expected.translation, epsilon = 1e-13);
    }
}

#[test]
fn tool_frame_moves_the_evaluated_point() {
    let tool = Pose::from_xyz_rpy([0.0, 0.05, 0.1], [0.0, 1.0, 0.0]);
    let plain = mixed();
    let with_tool = mixed().with_tool(tool).unwrap();
    let q = [0.3, -0.5, 0.2, 2.5, -0.7];
    let a = plain.forward_once(&q).unwrap() * tool;
    let b = with_tool.forward_once(&q).unwrap();
    assert_relative_eq!(a.translation, b.translation, epsilon = 1e-14);
    assert_relative_eq!(a.rotation, b.rotation, epsilon = 1e-14);
    // The tool Jacobian equals the plain Jacobian at the tool point.
    let mut d1 = plain.make_data();
    let mut d2 = with_tool.make_data();
    let (_, j1) = jacobian_at_point(&plain, &mut d1, &q, &Point3::new(0.0, 0.05, 0.1)).unwrap();
    let (_, j2) = forward_with_jacobian(&with_tool, &mut d2, &q).unwrap();
    assert_relative_eq!(j1, j2, epsilon = 1e-14);
    let mut bad = tool;
    bad.translation.x = f64::NAN;
    assert!(matches!(
        mixed().with_tool(bad),
        Err(Error::NonFinite { .. })
    ));
    let mut skew = tool;
    skew.rotation[(0, 0)] = 2.0;
    assert!(matches!(
        mixed().with_tool(skew),
        Err(Error::NotARotation { .. })
    ));
    let mut mirror = Pose::IDENTITY;
    mirror.rotation[(2, 2)] = -1.0;
    assert!(matches!(
        mixed().with_tool(mirror),
        Err(Error::NotARotation { .. })
    ));
}

#[test]
fn inputs_are_checked() {
    let m = mixed();
    let mut d = m.make_data();
    assert!(matches!(
        forward(&m, &mut d, &[0.0; 4]),
        Err(Error::DimensionMismatch {
            expected: 5,
            got: 4,
            ..
        })
    ));
    assert!(matches!(
        forward(&m, &mut d, &[0.0, f64::NAN, 0.0, 0.0, 0.0]),
        Err(Error::NonFiniteInput {
            what: "q",
            index: 1
        })
    ));
    assert!(matches!(
        point_velocity(&m, &mut d, &[0.0; 5], &[0.0; 3], &Point3::origin()),
        Err(Error::DimensionMismatch { what: "qd", .. })
    ));
    let other = Model::from_urdf_str(&planar(&[1.0]), "l0", "tip").unwrap();
    let mut wrong = other.make_data();
    assert!(matches!(
        forward(&m, &mut wrong, &[0.0; 5]),
        Err(Error::DimensionMismatch { .. })
    ));
}

#[test]
fn model_and_data_cross_threads() {
    fn assert_send_sync<T: Send + Sync>() {}
    assert_send_sync::<Model>();
    assert_send_sync::<Data>();
    assert_send_sync::<Urdf>();
    assert_send_sync::<Error>();
}

// ---- every error case ----

fn chain_err(urdf: &str, base: &str, tip: &str) -> Error {
    match Urdf::from_text(urdf).and_then(|u| u.chain(base, tip)) {
        Ok(_) => panic!("expected an error"),
        Err(e) => e,
    }
}

fn two_link(joint: &str) -> String {
    format!(r#"<robot name="r"><link name="a"/><link name="b"/>{joint}</robot>"#)
}

#[test]
fn error_unparseable_xml() {
    let e = chain_err("<robot name='r'><link name='a'>", "a", "a");
    assert!(matches!(e, Error::Parse { .. }), "{e:?}");
    let e = chain_err("not xml at all", "a", "a");
    assert!(matches!(e, Error::Parse { .. }), "{e:?}");
}

#[test]
fn error_unexpanded_xacro() {
    let x = r#"<robot name="r" xmlns:xacro="http://www.ros.org/wiki/xacro">
      <xacro:property name="l" value="1"/><link name="a"/></robot>"#;
    assert!(matches!(
        chain_err(x, "a", "a"),
        Error::UnexpandedXacro { .. }
    ));
}

#[test]
fn expanded_xacro_output_with_namespace_loads() {
    // xacro keeps the namespace declaration on <robot> in its output: that is not unexpanded.
    let x =
        r#"<robot name="r" xmlns:xacro="http://www.ros.org/wiki/xacro"><link name="a"/></robot>"#;
    assert_eq!(Model::from_urdf_str(x, "a", "a").unwrap().dof(), 0);
    let y = r#"<robot name="r"><link name="${prefix}a"/></robot>"#;
    assert!(matches!(
        chain_err(y, "a", "a"),
        Error::UnexpandedXacro { .. }
    ));
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(300))]

    /// Never a panic on malformed text: truncations and byte flips of a valid URDF, and noise.
    #[test]
    fn malformed_text_gives_an_error_not_a_panic(cut in 0..MIXED.len(), flip in 0..MIXED.len(), byte in 32u8..127, noise in ".{0,200}") {
        let mut bytes = MIXED.as_bytes()[..cut].to_vec();
        if flip < bytes.len() {
            bytes[flip] = byte;
        }
        let text = String::from_utf8_lossy(&bytes);
        let _ = Urdf::from_text(&text).and_then(|u| u.chain("world", "hand"));
        let _ = Urdf::from_text(&noise);
    }
}

#[test]
fn error_io() {
    let e = Urdf::from_file("/nonexistent/robot.urdf").unwrap_err();
    assert!(matches!(e, Error::Io { .. }));
}

#[test]
fn error_unknown_base_or_tip() {
    let u = planar(&[1.0]);
    assert!(matches!(
        chain_err(&u, "nope", "tip"),
        Error::UnknownLink { role: "base", .. }
    ));
    assert!(matches!(
        chain_err(&u, "l0", "nope"),
        Error::UnknownLink { role: "tip", .. }
    ));
}

#[test]
fn error_no_path() {
    // Reversed chain, and two siblings.
    let u = planar(&[1.0, 1.0]);
    assert!(matches!(chain_err(&u, "tip", "l0"), Error::NoPath { .. }));
    assert!(matches!(
        chain_err(MIXED, "off_chain", "hand"),
        Error::NoPath { .. }
    ));
}

#[test]
fn error_two_parent_joints() {
    let u = r#"<robot name="r"><link name="a"/><link name="b"/><link name="c"/>
      <joint name="x" type="fixed"><parent link="a"/><child link="c"/></joint>
      <joint name="y" type="fixed"><parent link="b"/><child link="c"/></joint></robot>"#;
    let e = chain_err(u, "a", "c");
    assert!(
        matches!(e, Error::MultipleParents { ref link, .. } if link == "c"),
        "{e:?}"
    );
}

#[test]
fn error_several_roots() {
    let u = r#"<robot name="r"><link name="a"/><link name="b"/><link name="lonely"/>
      <joint name="x" type="fixed"><parent link="a"/><child link="b"/></joint></robot>"#;
    let e = chain_err(u, "a", "b");
    assert!(
        matches!(e, Error::MultipleRoots { ref roots } if roots.len() == 2),
        "{e:?}"
    );
}

#[test]
fn error_cycle() {
    let u = r#"<robot name="r"><link name="root"/><link name="a"/><link name="b"/>
      <joint name="x" type="fixed"><parent link="a"/><child link="b"/></joint>
      <joint name="y" type="fixed"><parent link="b"/><child link="a"/></joint></robot>"#;
    assert!(matches!(chain_err(u, "a", "b"), Error::Cycle { .. }));
}

#[test]
fn error_undeclared_link() {
    let u =
        two_link(r#"<joint name="x" type="fixed"><parent link="a"/><child link="ghost"/></joint>"#);
    let e = chain_err(&u, "a", "b");
    assert!(matches!(e, Error::UndeclaredLink { role: "child", ref link, .. } if link == "ghost"));
    let u =
        two_link(r#"<joint name="x" type="fixed"><parent link="ghost"/><child link="b"/></joint>"#);
    assert!(matches!(
        chain_err(&u, "a", "b"),
        Error::UndeclaredLink { role: "parent", .. }
    ));
}

#[test]
fn error_duplicates() {
    let u = r#"<robot name="r"><link name="a"/><link name="a"/></robot>"#;
    assert!(matches!(
        chain_err(u, "a", "a"),
        Error::DuplicateLink { .. }
    ));
    let u = r#"<robot name="r"><link name="a"/><link name="b"/><link name="c"/>
      <joint name="x" type="fixed"><parent link="a"/><child link="b"/></joint>
      <joint name="x" type="fixed"><parent link="b"/><child link="c"/></joint></robot>"#;
    assert!(matches!(
        chain_err(u, "a", "c"),
        Error::DuplicateJoint { .. }
    ));
}

#[test]
fn error_unsupported_joint_types_in_chain() {
    for kind in ["floating", "planar", "spherical"] {
        let u = two_link(&format!(
            r#"<joint name="x" type="{kind}"><parent link="a"/><child link="b"/></joint>"#
        ));
        match Urdf::from_text(&u) {
            // urdf-rs may not know "spherical"; then it is a parse error, still typed.
            Err(Error::Parse { .. }) if kind == "spherical" => {}
            Err(e) => panic!("{kind}: {e:?}"),
            Ok(urdf) => {
                let e = urdf.chain("a", "b").unwrap_err();
                assert!(
                    matches!(e, Error::UnsupportedJoint { kind: k, .. } if k == kind),
                    "{e:?}"
                );
                // Outside the chain it is harmless: the chain a->a has no joints.
                assert_eq!(urdf.chain("a", "a").unwrap().dof(), 0);
            }
        }
    }
}

#[test]
fn error_mimic_in_chain() {
    let mimic = |target: &str| {
        format!(
            r#"<robot name="r"><link name="a"/><link name="b"/><link name="c"/>
          <joint name="j1" type="revolute"><parent link="a"/><child link="b"/>{LIMIT}</joint>
          <joint name="j2" type="revolute"><parent link="b"/><child link="c"/>{LIMIT}
            <mimic joint="{target}" multiplier="2"/></joint></robot>"#
        )
    };
    let e = chain_err(&mimic("j1"), "a", "c");
    assert!(
        matches!(
            e,
            Error::MimicInChain {
                mimicked_exists: true,
                ..
            }
        ),
        "{e:?}"
    );
    let e = chain_err(&mimic("missing"), "a", "c");
    assert!(
        matches!(
            e,
            Error::MimicInChain {
                mimicked_exists: false,
                ..
            }
        ),
        "{e:?}"
    );
    assert!(e.to_string().contains("does not exist"));
    // A mimic joint off the chain (here: after the tip) is ignored.
    let ok = Urdf::from_text(&mimic("missing"))
        .unwrap()
        .chain("a", "b")
        .unwrap();
    assert_eq!(ok.dof(), 1);
}

#[test]
fn error_zero_axis() {
    let u = two_link(&format!(
        r#"<joint name="x" type="revolute"><parent link="a"/><child link="b"/><axis xyz="0 0 0"/>{LIMIT}</joint>"#
    ));
    assert!(matches!(chain_err(&u, "a", "b"), Error::ZeroAxis { .. }));
}

#[test]
fn error_missing_or_contradictory_limits() {
    for kind in ["revolute", "prismatic"] {
        let u = two_link(&format!(
            r#"<joint name="x" type="{kind}"><parent link="a"/><child link="b"/></joint>"#
        ));
        assert!(
            matches!(chain_err(&u, "a", "b"), Error::MissingLimits { .. }),
            "{kind}"
        );
    }
    let u = two_link(
        r#"<joint name="x" type="revolute"><parent link="a"/><child link="b"/>
        <limit lower="1" upper="-1" velocity="1" effort="1"/></joint>"#,
    );
    assert!(matches!(
        chain_err(&u, "a", "b"),
        Error::InvalidPositionLimits { .. }
    ));
    let u = two_link(
        r#"<joint name="x" type="revolute"><parent link="a"/><child link="b"/>
        <limit lower="-1" upper="1" velocity="0" effort="1"/></joint>"#,
    );
    assert!(matches!(
        chain_err(&u, "a", "b"),
        Error::InvalidRateLimit {
            which: "velocity",
            ..
        }
    ));
    let u = two_link(
        r#"<joint name="x" type="revolute"><parent link="a"/><child link="b"/>
        <limit lower="-1" upper="1" velocity="1" effort="-2"/></joint>"#,
    );
    assert!(matches!(
        chain_err(&u, "a", "b"),
        Error::InvalidRateLimit {
            which: "effort",
            ..
        }
    ));
    // URDF 1.2: omitted position limits mean "none", which a revolute joint cannot have.
    let u = r#"<robot name="r" version="1.2"><link name="a"/><link name="b"/>
      <joint name="x" type="revolute"><parent link="a"/><child link="b"/><limit velocity="1"/></joint></robot>"#;
    assert!(matches!(
        chain_err(u, "a", "b"),
        Error::MissingLimits { .. }
    ));
    // A continuous joint needs no limits.
    let u = two_link(
        r#"<joint name="x" type="continuous"><parent link="a"/><child link="b"/></joint>"#,
    );
    let m = Urdf::from_text(&u).unwrap().chain("a", "b").unwrap();
    assert_eq!(m.joints()[0].limits().velocity, f64::INFINITY);
}

#[test]
fn error_non_finite_numbers() {
    let cases = [
        (r#"<origin xyz="nan 0 0"/>"#, "origin xyz"),
        (r#"<origin xyz="inf 0 0"/>"#, "origin xyz"),
        (r#"<origin rpy="0 NaN 0"/>"#, "origin rpy"),
        (r#"<axis xyz="0 0 nan"/>"#, "axis"),
    ];
    for (elem, field) in cases {
        let u = two_link(&format!(
            r#"<joint name="x" type="revolute"><parent link="a"/><child link="b"/>{elem}{LIMIT}</joint>"#
        ));
        let e = chain_err(&u, "a", "b");
        assert!(
            matches!(e, Error::NonFinite { field: f, .. } if f == field),
            "{elem}: {e:?}"
        );
    }
    let u = two_link(
        r#"<joint name="x" type="revolute"><parent link="a"/><child link="b"/>
        <limit lower="nan" upper="1" velocity="1" effort="1"/></joint>"#,
    );
    assert!(matches!(
        chain_err(&u, "a", "b"),
        Error::NonFinite {
            field: "limit lower",
            ..
        }
    ));
}

#[test]
fn real_world_extras_are_ignored() {
    let u = r#"<?xml version="1.0"?>
    <robot name="r" xmlns:gazebo="x">
      <material name="grey"><color rgba="0.5 0.5 0.5 1"/></material>
      <link name="a">
        <inertial><mass value="1"/><inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial>
        <visual><geometry><mesh filename="package://my_robot/meshes/a.dae" scale="1 1 1"/></geometry>
          <material name="grey"/></visual>
        <collision><geometry><mesh filename="package://my_robot/meshes/a.stl"/></geometry></collision>
      </link>
      <link name="b"/>
      <joint name="x" type="revolute"><parent link="a"/><child link="b"/><axis xyz="0 1 0"/>
        <limit lower="-1" upper="1" velocity="1" effort="1"/>
        <dynamics damping="0.1" friction="0.2"/>
        <safety_controller k_velocity="10" k_position="15" soft_lower_limit="-0.9" soft_upper_limit="0.9"/>
      </joint>
      <transmission name="tr"><type>transmission_interface/SimpleTransmission</type>
        <joint name="x"><hardwareInterface>EffortJointInterface</hardwareInterface></joint>
        <actuator name="m"><mechanicalReduction>1</mechanicalReduction></actuator></transmission>
      <gazebo reference="a"><material>Gazebo/Grey</material></gazebo>
      <gazebo><plugin name="ros_control" filename="libgazebo_ros_control.so"/></gazebo>
    </robot>"#;
    let m = Model::from_urdf_str(u, "a", "b").unwrap();
    assert_eq!(m.dof(), 1);
    assert_eq!(m.joints()[0].limits().upper, 1.0);
}

/// A revolute joint from `a` to `b` with the given extra elements.
fn revolute(extra: &str) -> String {
    two_link(&format!(
        r#"<joint name="x" type="revolute"><parent link="a"/><child link="b"/>{extra}{LIMIT}</joint>"#
    ))
}

#[test]
fn xacro_is_detected_from_the_document_not_from_comments() {
    // xacro's output keeps the source's comments, `${...}` and `<xacro:` included.
    let banner = r#"<?xml version="1.0"?>
<!-- | This document was autogenerated by xacro from arm.urdf.xacro | -->
<!-- <xacro:property name="reach" value="${0.3 * 2}"/> -->
<robot name="r" xmlns:xacro="http://www.ros.org/wiki/xacro">
  <!-- limit lower="${-pi}" upper="$(arg upper)" -->
  <link name="a"/><link name="b"/>
  <joint name="x" type="revolute"><parent link="a"/><child link="b"/>
    <limit lower="-1" upper="1" velocity="1" effort="1"/></joint>
</robot>"#;
    assert_eq!(Model::from_urdf_str(banner, "a", "b").unwrap().dof(), 1);
    // Elements in the xacro namespace, whatever their prefix, and substitutions in attributes.
    let renamed = r#"<robot name="r" xmlns:x="http://www.ros.org/wiki/xacro">
      <link name="a"/>
      <x:macro name="m"/></robot>"#;
    let e = chain_err(renamed, "a", "a");
    assert!(
        matches!(&e, Error::UnexpandedXacro { line: 3, found } if found.contains("x:macro")),
        "{e}"
    );
    let subst = "<robot name=\"r\">\n<link name=\"a\"/>\n<link name=\"$(arg prefix)b\"/></robot>";
    let e = chain_err(subst, "a", "a");
    assert!(matches!(&e, Error::UnexpandedXacro { line: 3, .. }), "{e}");
    // An unbound `xacro:` prefix is xacro too.
    let unbound = r#"<robot name="r"><link name="a"/><xacro:include filename="b.xacro"/></robot>"#;
    assert!(matches!(
        chain_err(unbound, "a", "a"),
        Error::UnexpandedXacro { .. }
    ));
}

#[test]
fn huge_axis_normalises_and_huge_origins_are_refused() {
    // |axis|² overflows; the direction does not.
    let u = revolute(r#"<axis xyz="1e200 1e200 0"/>"#);
    let m = Model::from_urdf_str(&u, "a", "b").unwrap();
    let axis = m.joints()[0].axis();
    assert!((axis - Vector3::new(1.0, 1.0, 0.0).normalize()).norm() < 1e-15);
    let u = revolute(r#"<axis xyz="1e-300 0 0"/>"#);
    assert!(matches!(chain_err(&u, "a", "b"), Error::ZeroAxis { .. }));
    // Two finite origins whose composition is infinite.
    let u = r#"<robot name="r"><link name="a"/><link name="b"/><link name="c"/>
      <joint name="f" type="fixed"><parent link="a"/><child link="b"/><origin xyz="0 0 1e308"/></joint>
      <joint name="g" type="fixed"><parent link="b"/><child link="c"/><origin xyz="0 0 1e308"/></joint>
      </robot>"#;
    let e = chain_err(u, "a", "c");
    assert!(matches!(e, Error::NonFinite { .. }), "{e}");
    // Finite but absurd: no robot is a light-second long.
    let u = revolute(r#"<origin xyz="0 0 3e8"/>"#);
    let e = chain_err(&u, "a", "b");
    assert!(matches!(e, Error::ChainTooLong { .. }), "{e}");
    let u = two_link(
        r#"<joint name="x" type="prismatic"><parent link="a"/><child link="b"/>
        <limit lower="-1e300" upper="1" velocity="1" effort="1"/></joint>"#,
    );
    assert!(matches!(
        chain_err(&u, "a", "b"),
        Error::ChainTooLong { .. }
    ));
    // The tool offset counts too.
    let m = Model::from_urdf_str(&revolute(""), "a", "b").unwrap();
    let tool = Pose {
        rotation: nalgebra::Matrix3::identity(),
        translation: Vector3::new(0.0, 0.0, 1e300),
    };
    assert!(matches!(m.with_tool(tool), Err(Error::ChainTooLong { .. })));
}

#[test]
fn number_lists_must_hold_exactly_their_count() {
    for (elem, attr) in [
        (r#"<origin xyz="0.1 m 0.2 0.3"/>"#, "xyz"),
        (r#"<origin rpy="0 0"/>"#, "rpy"),
        (r#"<origin xyz=""/>"#, "xyz"),
        (r#"<axis xyz="0 zz 0 1"/>"#, "xyz"),
        (r#"<axis xyz="0 0 1 0"/>"#, "xyz"),
    ] {
        let e = chain_err(&revolute(elem), "a", "b");
        assert!(
            matches!(&e, Error::MalformedNumbers { attribute, expected: 3, .. } if attribute == attr),
            "{elem}: {e}"
        );
    }
    // Off the chain too: a visual's box and a material's colour.
    let u = r#"<robot name="r"><link name="a"><visual><geometry><box size="1 1"/></geometry>
      </visual></link></robot>"#;
    assert!(matches!(
        chain_err(u, "a", "a"),
        Error::MalformedNumbers { expected: 3, .. }
    ));
    let u = r#"<robot name="r"><material name="m"><color rgba="1 0 0"/></material><link name="a"/></robot>"#;
    assert!(matches!(
        chain_err(u, "a", "a"),
        Error::MalformedNumbers { expected: 4, .. }
    ));
    // Extra whitespace, signs and exponents are numbers.
    let u = revolute(
        r#"<origin xyz="  +1e-1	-0.2
        3. " rpy="0 0 0"/>"#,
    );
    let m = Model::from_urdf_str(&u, "a", "b").unwrap();
    assert_eq!(
        m.joints()[0].parent_from_joint.translation,
        Vector3::new(0.1, -0.2, 3.0)
    );
}

/// `depth` nested `<a>` elements inside one link.
fn nested(depth: usize) -> String {
    format!(
        r#"<robot name="r"><link name="l">{}{}</link></robot>"#,
        "<a>".repeat(depth),
        "</a>".repeat(depth)
    )
}

#[test]
fn absurd_depth_and_size_are_refused_before_parsing() {
    // 20,000 levels overflowed the stack inside urdf-rs; 100,000 ran for more than 20 s.
    for depth in [20_000, 100_000] {
        let e = chain_err(&nested(depth), "l", "l");
        assert!(
            matches!(
                e,
                Error::TooDeep {
                    limit: MAX_URDF_DEPTH,
                    ..
                }
            ),
            "{e}"
        );
    }
    // The deepest accepted nesting still loads.
    let ok = nested(MAX_URDF_DEPTH - 2);
    assert!(Urdf::from_text(&ok).is_ok());
    let big = format!(
        "<robot name=\"r\"><link name=\"l\"/><!--{}--></robot>",
        " ".repeat(MAX_URDF_BYTES)
    );
    assert!(matches!(Urdf::from_text(&big), Err(Error::TooLarge { .. })));
}

#[test]
fn a_long_chain_validates_in_linear_time() {
    // 8,000 links took 3.6 s when every link walked to the root; 30,000 would take a minute.
    let n = 30_000;
    let mut u = String::from(r#"<robot name="r"><link name="l0"/>"#);
    for i in 1..n {
        u.push_str(&format!(
            r#"<link name="l{i}"/><joint name="j{i}" type="fixed"><parent link="l{}"/><child link="l{i}"/><origin xyz="0 0 0.001"/></joint>"#,
            i - 1
        ));
    }
    u.push_str("</robot>");
    let urdf = Urdf::from_text(&u).unwrap();
    let m = urdf.chain("l0", &format!("l{}", n - 1)).unwrap();
    let p = m.forward_once(&[]).unwrap();
    assert!((p.translation.z - 0.001 * (n - 1) as f64).abs() < 1e-9);
    // A cycle hanging off a valid tree is still found.
    let c = r#"<robot name="r"><link name="r"/><link name="a"/><link name="b"/>
      <joint name="ab" type="fixed"><parent link="a"/><child link="b"/></joint>
      <joint name="ba" type="fixed"><parent link="b"/><child link="a"/></joint></robot>"#;
    assert!(matches!(chain_err(c, "r", "r"), Error::Cycle { .. }));
}

#[test]
fn explicit_zero_velocity_is_an_error_and_an_empty_robot_says_so() {
    let u = two_link(
        r#"<joint name="x" type="continuous"><parent link="a"/><child link="b"/>
        <limit effort="0" velocity="0"/></joint>"#,
    );
    let e = chain_err(&u, "a", "b");
    assert!(
        matches!(
            e,
            Error::InvalidRateLimit {
                which: "velocity",
                value: 0.0,
                ..
            }
        ),
        "{e}"
    );
    // Without <limit> it has none.
    let u = two_link(
        r#"<joint name="x" type="continuous"><parent link="a"/><child link="b"/></joint>"#,
    );
    let m = Model::from_urdf_str(&u, "a", "b").unwrap();
    assert_eq!(m.joints()[0].limits().velocity, f64::INFINITY);
    // A <limit> inside a <transmission>'s <joint> is not the joint's.
    let u = format!(
        "{}<transmission name=\"t\"><joint name=\"x\"><limit/></joint></transmission></robot>",
        two_link(
            r#"<joint name="x" type="continuous"><parent link="a"/><child link="b"/></joint>"#
        )
        .trim_end_matches("</robot>")
    );
    assert!(Model::from_urdf_str(&u, "a", "b").is_ok());
    for empty in [r#"<robot name="r"/>"#, r#"<robot name="r"></robot>"#] {
        let e = chain_err(empty, "a", "a");
        assert!(matches!(e, Error::EmptyRobot), "{e}");
    }
}

#[test]
fn byte_order_mark_and_crlf_load() {
    let u = format!(
        "\u{feff}<?xml version=\"1.0\"?>\r\n{}\r\n",
        revolute("").replace('>', ">\r\n")
    );
    assert_eq!(Model::from_urdf_str(&u, "a", "b").unwrap().dof(), 1);
}

#[test]
fn unknown_links_suggest_the_closest_names() {
    let u = r#"<robot name="ur"><link name="base_link"/><link name="base"/><link name="shoulder_link"/>
      <link name="tool0"/>
      <joint name="a" type="fixed"><parent link="base_link"/><child link="base"/></joint>
      <joint name="b" type="revolute"><parent link="base_link"/><child link="shoulder_link"/>
        <axis xyz="0 0 1"/><limit lower="-1" upper="1" velocity="1" effort="1"/></joint>
      <joint name="c" type="fixed"><parent link="shoulder_link"/><child link="tool0"/></joint>
    </robot>"#;
    match chain_err(u, "base_lnk", "tool0") {
        Error::UnknownLink {
            role: "base",
            suggestions,
            ..
        } => assert_eq!(suggestions, ["base_link", "base"]),
        other => panic!("{other:?}"),
    }
    let e = chain_err(u, "base", "Tool0x");
    assert!(e.to_string().contains(r#"did you mean "tool0"?"#), "{e}");
    // Nothing alike: no suggestion, and the message says only what is unknown.
    let e = chain_err(u, "base", "zzzzzzzz");
    assert_eq!(e.to_string(), r#"unknown tip link "zzzzzzzz""#);
}

/// A link with a box, a cylinder, a sphere and a capsule, and one with a mesh and a visual
/// sphere: collision primitives are preferred, visuals are the fallback, meshes are skipped.
const SHAPES: &str = r#"<robot name="shapes">
  <link name="base"/>
  <link name="body">
    <collision><origin xyz="0 0 0.5"/><geometry><box size="0.2 0.4 1.0"/></geometry></collision>
    <collision><origin xyz="1 0 0" rpy="0 1.5707963267948966 0"/><geometry><cylinder radius="0.1" length="0.6"/></geometry></collision>
    <collision><origin xyz="0 2 0"/><geometry><sphere radius="0.3"/></geometry></collision>
    <collision><geometry><capsule radius="0.05" length="0.2"/></geometry></collision>
    <visual><geometry><sphere radius="9"/></geometry></visual>
  </link>
  <link name="hand">
    <collision><geometry><mesh filename="package://x/hand.stl"/></geometry></collision>
    <visual><origin xyz="0 0 0.1"/><geometry><sphere radius="0.04"/></geometry></visual>
  </link>
  <link name="tip"/>
  <joint name="j1" type="revolute"><parent link="base"/><child link="body"/>
    <axis xyz="0 1 0"/><limit lower="-1" upper="1" velocity="1" effort="1"/></joint>
  <joint name="j2" type="revolute"><parent link="body"/><child link="hand"/>
    <origin xyz="0 0 1"/><axis xyz="0 1 0"/><limit lower="-1" upper="1" velocity="1" effort="1"/></joint>
  <joint name="j3" type="fixed"><parent link="hand"/><child link="tip"/></joint>
</robot>"#;

#[test]
fn link_capsules_bound_the_urdf_primitives() {
    let m = Model::from_urdf_str(SHAPES, "base", "tip").unwrap();
    let links = m.links();
    assert_eq!(links.len(), 4);
    assert_eq!(links[0].geometry(), GeometrySource::FrameOnly);
    assert!(links[0].is_fixed_to_base());
    let body = &links[1];
    assert_eq!(body.geometry(), GeometrySource::Collision);
    assert_eq!(body.carrying_joint(), Some(0));
    let c = body.capsules();
    assert_eq!(c.len(), 4);
    let close = |p: Point3<f64>, q: [f64; 3]| (p - Point3::from(q)).norm() < 1e-12;
    // The box: along its longest side (z, 1 m), radius to its corners.
    assert!(
        close(c[0].a, [0.0, 0.0, 0.0]) && close(c[0].b, [0.0, 0.0, 1.0]),
        "{:?}",
        c[0]
    );
    assert_relative_eq!(c[0].radius, 0.1f64.hypot(0.2), epsilon = 1e-15);
    // The cylinder turned onto x: from x = 0.7 to 1.3.
    assert!(
        close(c[1].a, [0.7, 0.0, 0.0]) && close(c[1].b, [1.3, 0.0, 0.0]),
        "{:?}",
        c[1]
    );
    assert_eq!(c[1].radius, 0.1);
    // The sphere: a capsule of no length.
    assert!(close(c[2].a, [0.0, 2.0, 0.0]) && c[2].a == c[2].b && c[2].radius == 0.3);
    // The capsule's cylindrical part, along z.
    assert!(close(c[3].a, [0.0, 0.0, -0.1]) && close(c[3].b, [0.0, 0.0, 0.1]));
    // Mesh only in collision: the visual sphere instead.
    let hand = &links[2];
    assert_eq!(hand.geometry(), GeometrySource::Visual);
    assert_eq!(hand.capsules().len(), 1);
    assert!(close(hand.capsules()[0].a, [0.0, 0.0, 0.1]));
    assert_eq!(links[3].geometry(), GeometrySource::FrameOnly);

    // Every point of the box is inside its capsule; placed by the link's pose, its lowest point
    // along a normal is the lowest corner's (the capsule's bound is conservative, not below it).
    let box_capsule = c[0];
    let mut data = m.make_data();
    let poses = link_poses(&m, &mut data, &[0.4, -0.3]).unwrap();
    let n = Vector3::new(0.3, -0.2, 0.9).normalize();
    let lowest = box_capsule.lowest_along(&poses[1], &n);
    let mut corner_min = f64::INFINITY;
    for sx in [-0.1, 0.1] {
        for sy in [-0.2, 0.2] {
            for sz in [0.0, 1.0] {
                let p = poses[1].transform_point(&Point3::new(sx, sy, sz));
                corner_min = corner_min.min(n.dot(&p.coords));
            }
        }
    }
    assert!(lowest <= corner_min + 1e-12, "{lowest} > {corner_min}");
    assert!(
        corner_min - lowest < 0.25,
        "{lowest} far below {corner_min}"
    );
}

#[test]
fn bad_geometry_is_refused_with_the_link() {
    let bad = SHAPES.replace(r#"radius="0.3""#, r#"radius="-0.3""#);
    match chain_err(&bad, "base", "tip") {
        Error::InvalidGeometry { element, field, .. } => {
            assert_eq!(element, r#"link "body" collision"#);
            assert_eq!(field, "radius");
        }
        other => panic!("{other:?}"),
    }
}
