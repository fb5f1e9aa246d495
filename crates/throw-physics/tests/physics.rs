//! The physics robot against the forward model, closed-form cases, effect sizes, determinism and
//! bad input.

#![allow(clippy::expect_used)] // test helpers on shipped files: a failure should stop the test

use ballistic_fwd::{
    ForwardModel, ForwardModelConfig, JointRole, ReleaseRule, ReleaseVelocity, ThrowConfiguration,
};
use kinematics::{Pose, Urdf};
use rand::SeedableRng;
use throw_physics::{Error, PhysicsNoise, PhysicsRobot, PhysicsTruth};

const ROBOTS: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../../robots/");

fn throwbot() -> Urdf {
    Urdf::from_file(format!("{ROBOTS}throwbot.urdf")).expect("shipped URDF")
}

/// The shipped source configuration, with the release rule `rule` (`hand_velocity` or
/// `along_aperture`) and joint `joint`'s end moved by `shift` rad.
fn source(rule: &str, joint: usize, shift: f64) -> ThrowConfiguration {
    let c = ThrowConfiguration::from_file(format!("{ROBOTS}throwbot_source.json")).expect("source");
    let velocity = match rule {
        "hand_velocity" => ReleaseVelocity::HandVelocity,
        _ => ReleaseVelocity::AlongAperture,
    };
    let mut joints = c.joints().to_vec();
    if let JointRole::Active(curve) = &mut joints[joint].role {
        curve.end += shift;
    }
    ThrowConfiguration::new(joints)
        .expect("configuration")
        .with_release(ReleaseRule { velocity })
}

fn robot(truth: PhysicsTruth) -> PhysicsRobot {
    let urdf = throwbot();
    let model = urdf.chain("base_link", "ball").expect("chain");
    PhysicsRobot::new(&urdf, model, ForwardModelConfig::default(), truth).expect("robot")
}

fn model() -> ForwardModel {
    let model = throwbot().chain("base_link", "ball").expect("chain");
    ForwardModel::new(model, ForwardModelConfig::default()).expect("model")
}

fn distance(a: [f64; 2], b: [f64; 2]) -> f64 {
    ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2)).sqrt()
}

#[test]
fn the_default_robot_lands_where_the_model_says_when_the_ball_keeps_the_hand_s_velocity() {
    let (r, m) = (robot(PhysicsTruth::default()), model());
    // Three throws: the source, and two with the shoulder or the elbow ending elsewhere.
    for (joint, shift) in [(0, 0.0), (4, 0.1), (7, -0.1)] {
        let c = source("hand_velocity", joint, shift);
        let predicted = m.predict(&c).expect("prediction").landing;
        let thrown = r.noise_free_throw(&c).expect("throw");
        let gap = distance(thrown.measured_landing, predicted);
        // What is left: the servos' finite stiffness against the arm's dynamics, the fingers'
        // 1 ms, the engine's 1 ms step.
        assert!(gap < 0.005, "joint {joint} shift {shift}: {gap} m");
        assert_eq!(
            thrown.measured_landing, thrown.true_landing,
            "an ideal camera"
        );
    }
}

#[test]
fn the_paper_s_along_the_axis_rule_is_off_on_a_robot_of_physics() {
    // The paper's model keeps only the hand's velocity along the aperture axis; the fingers of
    // a real hand cannot take the rest away. On the shipped source throw that is ~10 cm.
    let (r, m) = (robot(PhysicsTruth::default()), model());
    let c = source("along_aperture", 0, 0.0);
    let predicted = m.predict(&c).expect("prediction").landing;
    let thrown = r.noise_free_throw(&c).expect("throw");
    let gap = distance(thrown.measured_landing, predicted);
    assert!((0.05..0.15).contains(&gap), "{gap} m");
}

#[test]
fn a_one_joint_catapult_releases_at_its_tip_speed() {
    // A massless-link pendulum (the default mass) of 0.5 m swinging about y: at release the ball
    // moves at ω × r, which the model computes in closed form; the physics must agree.
    let urdf_text = r#"<robot name="catapult"><link name="base"/><link name="arm"/>
      <joint name="swing" type="revolute"><parent link="base"/><child link="arm"/>
        <origin xyz="0 0 1"/><axis xyz="0 1 0"/>
        <limit lower="-3" upper="3" velocity="10" effort="200"/></joint></robot>"#;
    let urdf = Urdf::from_text(urdf_text).expect("urdf");
    let model = urdf
        .chain("base", "arm")
        .expect("chain")
        .with_tool(Pose::from_xyz_rpy([0.0, 0.0, -0.5], [0.0; 3]))
        .expect("tool");
    let throw = ThrowConfiguration::from_json(
        r#"{"release": {"velocity": "hand_velocity"}, "joints": [{"name": "swing", "active":
        {"start": 0.5, "end": -1.5, "t1": 0.2, "t2": 0.4, "p2": 0.2, "t3": 0.6, "p3": -1.2,
         "t4": 0.8, "duration": 0.8}}]}"#,
    )
    .expect("configuration");
    let m = ForwardModel::new(model.clone(), ForwardModelConfig::default()).expect("model");
    let r = PhysicsRobot::new(
        &urdf,
        model,
        ForwardModelConfig::default(),
        PhysicsTruth::default(),
    )
    .expect("robot");
    assert_eq!(r.massless_links(), ["arm"]);
    let p = m.predict(&throw).expect("prediction");
    let t = r.noise_free_throw(&throw).expect("throw");
    let speed = |v: [f64; 3]| (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
    let (model_speed, physics_speed) = (speed(p.release.velocity), speed(t.true_release.velocity));
    assert!(
        (physics_speed / model_speed - 1.0).abs() < 0.01,
        "{physics_speed} vs {model_speed}"
    );
    assert!(distance(t.measured_landing, p.landing) < 0.01);
    // The ball leaves within a step or two of the fingers' 1 ms after the commanded peak.
    let late = t.true_release.leave_time - p.release.leave_time;
    assert!((0.0..0.004).contains(&late), "{late} s");
}

#[test]
fn the_encoders_read_the_commanded_start_and_a_stiff_servo_tracks() {
    let urdf = throwbot();
    let chain = urdf.chain("base_link", "ball").expect("chain");
    let r = PhysicsRobot::new(
        &urdf,
        chain,
        ForwardModelConfig::default(),
        PhysicsTruth::default(),
    )
    .expect("robot")
    .with_encoder_trace(100.0)
    .expect("rate");
    let m = model();
    let c = source("hand_velocity", 0, 0.0);
    let t = r.noise_free_throw(&c).expect("throw");
    let trace = t.encoder_trace.expect("trace");
    let mut data = m.make_data();
    let prepared = m.prepare(&mut data, &c).expect("prepared");
    let n = m.model().dof();
    let (mut q, mut qd) = (vec![0.0; n], vec![0.0; n]);
    let mut worst: f64 = 0.0;
    for (k, &time) in trace.time.iter().enumerate() {
        m.executed_joints(&prepared, m.effects(), time, &mut q, &mut qd)
            .expect("commanded");
        for (got, want) in trace.positions_at(k).iter().zip(&q) {
            if k == 0 {
                assert!((got - want).abs() < 1e-12, "start {got} vs {want}");
            }
            worst = worst.max((got - want).abs());
        }
    }
    assert!(worst < 0.005, "worst tracking error {worst} rad");
    // The whole motion is recorded, not only until the ball left.
    let end = trace.time.last().copied().unwrap_or(0.0);
    assert!(end > 1.0, "the trace ends at {end} s");
    // A soft servo without feed-forward lags by much more.
    let soft = robot(
        PhysicsTruth::from_json(r#"{"servo": {"omega": 30, "zeta": 0.7, "feed_forward": 0}}"#)
            .expect("truth"),
    );
    let a = soft.noise_free_throw(&c).expect("throw");
    let b = robot(PhysicsTruth::default())
        .noise_free_throw(&c)
        .expect("throw");
    assert!(distance(a.measured_landing, b.measured_landing) > 0.2);
}

#[test]
fn every_effect_alone_moves_the_shipped_robot_s_landing_by_one_to_fifteen_centimetres() {
    let c = source("hand_velocity", 0, 0.0);
    let base = robot(PhysicsTruth::default())
        .noise_free_throw(&c)
        .expect("throw")
        .measured_landing;
    for effect in [
        r#"{"servo": {"omega": 60}}"#,
        r#"{"hand": {"latency": 0.02}}"#,
        r#"{"hand": {"opening_time": 0.03}}"#,
        r#"{"hand": {"seat_offset": [0.01, 0.0, 0.01]}}"#,
        r#"{"air": {"density": 1.225}}"#,
        r#"{"air": {"density": 1.225, "wind": [0.0, 3.0, 0.0]}}"#,
        r#"{"camera": {"position_error": [0.02, 0.0, 0.0], "rotation_error": [0.005, 0.0, 0.0], "distortion": [0.05, 0.0]}}"#,
        r#"{"mount": {"frequency_hz": 4.0, "damping": 0.1}}"#,
    ] {
        let truth = PhysicsTruth::from_json(effect).expect("truth");
        let moved = robot(truth)
            .noise_free_throw(&c)
            .expect("throw")
            .measured_landing;
        let d = distance(moved, base);
        assert!((0.01..0.15).contains(&d), "{effect}: {d} m");
    }
}

#[test]
fn the_same_seed_throws_the_same_and_noise_scatters() {
    let truth = PhysicsTruth {
        noise: PhysicsNoise::paper(),
        ..PhysicsTruth::default()
    };
    let r = robot(truth);
    let c = source("hand_velocity", 0, 0.0);
    let throws = |seed| {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
        (0..3)
            .map(|_| r.throw(&c, &mut rng).expect("throw").measured_landing)
            .collect::<Vec<_>>()
    };
    let (a, b, other) = (throws(5), throws(5), throws(6));
    assert_eq!(a, b);
    assert_ne!(a, other);
    assert_ne!(a[0], a[1]);
    // The paper's noise scatters by centimetres, not metres.
    for p in a.iter().chain(&other) {
        assert!(distance(*p, a[0]) < 0.5, "{p:?}");
    }
}

#[test]
fn bad_input_is_refused_with_a_named_error() {
    let urdf = throwbot();
    let chain = urdf.chain("base_link", "ball").expect("chain");
    // Catalogue effects belong to the model, not to the physics robot.
    let scene = ForwardModelConfig {
        effects: vec![ballistic_fwd::Effect::typical("drag", &[]).expect("typical")],
        ..ForwardModelConfig::default()
    };
    assert!(matches!(
        PhysicsRobot::new(&urdf, chain.clone(), scene, PhysicsTruth::default()),
        Err(Error::InvalidSetting { .. })
    ));
    for (truth, what) in [
        (r#"{"servo": {"omega": 0}}"#, "servo.omega"),
        (r#"{"hand": {"latency": -0.01}}"#, "hand.latency"),
        (r#"{"air": {"density": 5}}"#, "air.density"),
        (r#"{"timestep": 0.01}"#, "timestep"),
        (r#"{"noise": {"pixel_noise": 100}}"#, "noise.pixel_noise"),
    ] {
        let t = PhysicsTruth::from_json(truth).expect("parses");
        match PhysicsRobot::new(&urdf, chain.clone(), ForwardModelConfig::default(), t) {
            Err(Error::InvalidSetting { what: w, .. }) => assert_eq!(w, what),
            other => panic!("{truth}: {other:?}"),
        }
    }
    let low = PhysicsTruth::from_json(r#"{"camera": {"position": [2, 0, 0.5]}}"#).expect("parses");
    assert!(matches!(
        PhysicsRobot::new(&urdf, chain.clone(), ForwardModelConfig::default(), low),
        Err(Error::CameraBelowPlane { .. })
    ));
    assert!(PhysicsTruth::from_json(r#"{"servo": {"stiff": 1}}"#).is_err());
    // A model of another robot's chain.
    let other = Urdf::from_file(format!("{ROBOTS}ur5.urdf")).expect("ur5");
    assert!(matches!(
        PhysicsRobot::new(
            &other,
            chain,
            ForwardModelConfig::default(),
            PhysicsTruth::default()
        ),
        Err(Error::ChainNotInUrdf { .. })
    ));
    // A chain without a moving joint.
    let fixed = r#"<robot name="r"><link name="base"/><link name="hand"/>
      <joint name="weld" type="fixed"><parent link="base"/><child link="hand"/></joint></robot>"#;
    let u = Urdf::from_text(fixed).expect("urdf");
    let m = u.chain("base", "hand").expect("a chain of no moving joint");
    assert!(matches!(
        PhysicsRobot::new(
            &u,
            m,
            ForwardModelConfig::default(),
            PhysicsTruth::default()
        ),
        Err(Error::NoMovingJoint { .. })
    ));
    // A negative mass.
    let bad = r#"<robot name="r"><link name="base"/><link name="arm"><inertial><mass value="-1"/>
      <inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial></link>
      <joint name="j" type="revolute"><parent link="base"/><child link="arm"/>
        <axis xyz="0 1 0"/><limit lower="-3" upper="3" velocity="10" effort="10"/></joint></robot>"#;
    let u = Urdf::from_text(bad).expect("kinematics reads a negative mass (it uses no mass)");
    let m = u.chain("base", "arm").expect("chain");
    assert!(matches!(
        PhysicsRobot::new(
            &u,
            m,
            ForwardModelConfig::default(),
            PhysicsTruth::default()
        ),
        Err(Error::InvalidInertia { .. })
    ));
}

#[test]
fn a_campaign_plans_and_throws_with_the_physics_robot_into_a_log_the_diagnosis_reads() {
    let urdf = throwbot();
    let chain = urdf.chain("base_link", "ball").expect("chain");
    let planner = throw_planner::Planner::new(
        chain.clone(),
        ForwardModelConfig::default(),
        source("hand_velocity", 0, 0.0),
        throw_planner::PlannerConfig {
            robust: None,
            ..throw_planner::PlannerConfig::default()
        },
    )
    .expect("planner");
    let robot = PhysicsRobot::new(
        &urdf,
        chain,
        ForwardModelConfig::default(),
        PhysicsTruth::default(),
    )
    .expect("robot");
    let targets = [[1.6, 0.2], [2.0, -0.3], [2.3, 0.1]];
    let mut log = throw_planner::ThrowLog::new();
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(3);
    let thrown = throw_testbed::run_campaign(
        &planner,
        &robot,
        &targets,
        &throw_testbed::CampaignConfig {
            log_release: true,
            ..throw_testbed::CampaignConfig::default()
        },
        &mut log,
        &mut rng,
    )
    .expect("campaign");
    assert_eq!(log.len(), 3);
    // A noise-free physics robot and a model that knows how its hand lets go: every throw lands
    // within a centimetre of its target.
    for (t, e) in thrown.iter().zip(log.entries()) {
        let miss = distance(t.throws[0].measured_landing, t.target);
        assert!(miss < 0.01, "{:?}: {miss} m", t.target);
        assert_eq!(e.measured_landing, t.throws[0].measured_landing);
        assert!(e.release.is_some());
    }
}

#[test]
fn a_late_hand_of_physics_is_named_for_the_greater_part_of_the_gap_it_explains() {
    // Tuning seed 4002 (never a blind one): fingers that open late, the paper's noise, diagnosed
    // with the noise a user measured (the hand's 14 ms, 5 mm of landing noise). The catalogue's
    // release delay is not the physics' form (the fingers let go over a finite opening, the
    // ball's seat scatters it across the jitter's direction), so it leaves more than that noise
    // by the χ²; it was `unexplained`. It explains the greater part of the gap's size, and is
    // named, with the share and what it leaves.
    let urdf = throwbot();
    let chain = urdf.chain("base_link", "ball").expect("chain");
    let planner = throw_planner::Planner::new(
        chain,
        ForwardModelConfig::default(),
        source("hand_velocity", 0, 0.0),
        throw_planner::PlannerConfig::default(),
    )
    .expect("planner");
    let case = throw_physics::physics_case("hand_latency", 4002).expect("case");
    let mut config = sim2real::DiagnosisConfig::default();
    config.noise.release_jitter = Some(0.014);
    config.noise.measurement_noise = 0.005;
    let setup = throw_testbed::StudySetup {
        throws: 17,
        test_throws: 50,
        seed: 104_002,
        observe: false,
    };
    let (c, d) =
        throw_physics::study_physics(&planner, &urdf, &case, &setup, &config).expect("study");
    let text = sim2real::report_text(&d);
    assert_eq!(c.score, throw_physics::Score::Right, "{text}");
    assert!(c.named.iter().any(|n| n == "release_delay"), "{text}");
    let e = d.explained.as_ref().expect("the share is measured");
    assert!(e.share.expect("a gap") > 0.8, "{e:?}");
    assert!(e.remainder_rms < 0.5 * e.gap_rms, "{e:?}");
    assert!(
        d.structure.excess_sigmas > 4.0 || d.structure.test_excess_sigmas.is_some_and(|t| t > 4.0),
        "more than the configured noise by the χ²: {:?}",
        d.structure
    );
    assert!(
        text.contains("HOW MUCH:") && text.contains("explains"),
        "{text}"
    );
    assert!(
        d.recommended_effects()
            .iter()
            .any(|x| matches!(x, ballistic_fwd::Effect::ReleaseDelay(_))),
        "{:?}",
        d.recommended_effects()
    );
}
