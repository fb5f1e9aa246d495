//! The URDF corpus of real-world features (`testdata/urdf/README.md`): each file loads or fails
//! as documented there.

use kinematics::{Error, Model, Urdf};

use crate::repo;

fn load(file: &str) -> Result<Urdf, Error> {
    Urdf::from_file(repo(&format!("testdata/urdf/{file}")))
}

fn chain(file: &str, base: &str, tip: &str) -> Result<Model, Error> {
    load(file)?.chain(base, tip)
}

#[test]
fn xacro_output_with_its_banner_loads() {
    let m = chain("xacro_banner.urdf", "base_link", "tool0").unwrap();
    assert_eq!(m.dof(), 3);
    let p = m.forward_once(&[0.0; 3]).unwrap();
    assert!((p.translation.z - 0.98).abs() < 1e-12);
}

#[test]
fn ros_extras_are_ignored() {
    let m = chain("ros_extras.urdf", "world", "ee_link").unwrap();
    assert_eq!(m.dof(), 2);
    assert_eq!(m.joints()[0].limits().velocity, 2.175);
    // Base 0.8 m up and turned 90° about z, column 0.1 + 0.3 m, then 0.25 m along link2's x,
    // which the base's turn points along world y.
    let p = m.forward_once(&[0.0, 0.0]).unwrap();
    let expected = nalgebra::Vector3::new(0.0, 0.25, 1.2);
    assert!((p.translation - expected).norm() < 1e-12, "{p:?}");
}

#[test]
fn a_mimic_joint_off_the_chain_is_fine_and_on_it_is_refused() {
    assert_eq!(
        chain("gripper_mimic.urdf", "base_link", "hand")
            .unwrap()
            .dof(),
        1
    );
    let e = chain("gripper_mimic.urdf", "base_link", "right_finger").unwrap_err();
    assert!(
        matches!(&e, Error::MimicInChain { mimicked, mimicked_exists: true, .. } if mimicked == "left_finger_joint"),
        "{e}"
    );
}

#[test]
fn continuous_joints_with_and_without_limits() {
    let m = chain("continuous.urdf", "base_link", "flange").unwrap();
    let [base, wrist] = m.joints() else {
        panic!("two joints expected")
    };
    assert_eq!(base.limits().lower, f64::NEG_INFINITY);
    assert_eq!(base.limits().velocity, f64::INFINITY);
    assert_eq!(wrist.limits().velocity, 6.5);
    let e = chain("continuous.urdf", "base_link", "spinner").unwrap_err();
    assert!(
        matches!(&e, Error::InvalidRateLimit { joint, which: "velocity", .. } if joint == "spinner_turn"),
        "{e}"
    );
}

#[test]
fn byte_order_mark_and_crlf_load() {
    assert_eq!(chain("bom_crlf.urdf", "base", "hand").unwrap().dof(), 1);
}

#[test]
fn two_roots_are_named() {
    let e = load("two_roots.urdf").unwrap_err();
    assert!(
        matches!(&e, Error::MultipleRoots { roots } if roots == &["arm_base", "table"]),
        "{e}"
    );
}

#[test]
fn an_xacro_source_is_refused_with_its_line() {
    let e = load("unexpanded.urdf.xacro").unwrap_err();
    assert!(matches!(e, Error::UnexpandedXacro { line: 3, .. }), "{e}");
    assert!(e.to_string().contains("xacro:arg"), "{e}");
}

#[test]
fn urdf_1_2_defaults_and_quaternion_origins() {
    let m = chain("urdf_1_2.urdf", "base", "tip").unwrap();
    let [shoulder, elbow] = m.joints() else {
        panic!("two joints expected")
    };
    assert_eq!(shoulder.limits().velocity, f64::INFINITY);
    assert_eq!(shoulder.limits().effort, f64::INFINITY);
    assert_eq!(elbow.limits().velocity, 3.0);
    // The shoulder frame is turned 90° about z, so its y axis is the base's −x: bending it by
    // 90° swings the 0.3 m upper arm into the base's y-z plane (x stays 0), level with it.
    let p = m.forward_once(&[std::f64::consts::FRAC_PI_2, 0.0]).unwrap();
    assert!((p.translation.z - 0.4).abs() < 1e-12, "{p:?}");
    assert!((p.translation.y.abs() - 0.3).abs() < 1e-12, "{p:?}");
    assert!(p.translation.x.abs() < 1e-12, "{p:?}");
}
