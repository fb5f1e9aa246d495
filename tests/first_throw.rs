//! A first throw for robots the project did not hand-tune: the source throw and the reachable
//! region found from the URDF alone, then plans across that region with the planner's defaults.

use ballistic_fwd::ForwardModelConfig;
use kinematics::{Model, Pose, Urdf};
use throw_planner::{
    FirstThrow, FirstThrowConfig, PlanError, Planner, PlannerConfig, Region, RobotSetup, ThrowCell,
    first_throw,
};

use rand::SeedableRng;
use std::sync::OnceLock;

use crate::repo;

/// A grid over the region's bounding box, `spacing` apart, the points inside.
fn grid(region: &Region, spacing: f64) -> Vec<[f64; 2]> {
    let (mut lo, mut hi) = ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]);
    for p in &region.polygon {
        for k in 0..2 {
            lo[k] = lo[k].min(p[k]);
            hi[k] = hi[k].max(p[k]);
        }
    }
    let mut points = Vec::new();
    let mut x = lo[0] + spacing / 2.0;
    while x < hi[0] {
        let mut y = lo[1] + spacing / 2.0;
        while y < hi[1] {
            if region.contains([x, y]) {
                points.push([x, y]);
            }
            y += spacing;
        }
        x += spacing;
    }
    points
}

/// The robot of URDF text `urdf` mounted on a 0.8 m table, a gripper's ball 12 cm out along the
/// flange's z (the approach axis, which is also the way the hand opens), the bin on the floor.
pub(crate) fn mounted(urdf: &str, base: &str, tip: &str) -> (Model, ForwardModelConfig) {
    let model = Urdf::from_text(urdf)
        .unwrap()
        .chain(base, tip)
        .unwrap()
        .with_tool(Pose::from_xyz_rpy([0.0, 0.0, 0.12], [0.0; 3]))
        .unwrap()
        .with_base(Pose::from_xyz_rpy([0.0, 0.0, 0.8], [0.0; 3]))
        .unwrap();
    let forward = ForwardModelConfig {
        aperture_axis: [0.0, 0.0, 1.0],
        ..ForwardModelConfig::default()
    };
    (model, forward)
}

/// The shipped Panda mounted at `world_from_base`, the ball 12 cm out along its flange's z.
fn panda_on(world_from_base: Pose) -> Model {
    let text = std::fs::read_to_string(repo("robots/panda.urdf")).unwrap();
    Urdf::from_text(&text)
        .unwrap()
        .chain("panda_link0", "panda_link8")
        .unwrap()
        .with_tool(Pose::from_xyz_rpy([0.0, 0.0, 0.12], [0.0; 3]))
        .unwrap()
        .with_base(world_from_base)
        .unwrap()
}

pub(crate) type Found = (Model, ForwardModelConfig, FirstThrow);

/// A vendor's arm [`mounted`] on a table and what `first_throw` finds for it (seed 1), found
/// once per test binary: several tests start from the same arm, and each search takes seconds.
pub(crate) fn found(urdf: &str, base: &str, tip: &str) -> &'static Found {
    static UR5: OnceLock<Found> = OnceLock::new();
    static PANDA: OnceLock<Found> = OnceLock::new();
    let cell = match (urdf, base, tip) {
        ("robots/ur5.urdf", "base", "tool0") => &UR5,
        ("robots/panda.urdf", "panda_link0", "panda_link8") => &PANDA,
        _ => panic!("no cached first throw for {urdf} {base}..{tip}"),
    };
    cell.get_or_init(|| {
        let (model, forward) = mounted(&std::fs::read_to_string(repo(urdf)).unwrap(), base, tip);
        let config = FirstThrowConfig {
            seed: 1,
            ..FirstThrowConfig::default()
        };
        let found = first_throw(&model, &forward, &config).unwrap();
        (model, forward, found)
    })
}

/// The planner of a vendor's arm [`mounted`] on a table, from the source throw, region and
/// templates `first_throw` finds for it (seed 1).
pub(crate) fn vendor_planner(urdf: &str, base: &str, tip: &str) -> Planner {
    let (model, forward, found) = found(urdf, base, tip);
    let config = PlannerConfig {
        region: Some(found.region.clone()),
        ..PlannerConfig::default()
    };
    Planner::new(model.clone(), forward.clone(), found.source.clone(), config)
        .unwrap()
        .with_templates(found.templates.clone())
        .unwrap()
}

/// The UR5 of [`vendor_planner`] as `first_throw` found it (seed 1) before keep-out geometry,
/// kept as a cell file (`tests/fixtures/ur5_through_table_cell.json`, from 3f429fa): its throws
/// go through its table and all fly 0.41-0.52 s, landings alike enough that a crosswind looks
/// like a camera's offset and a slower release like drag — the scenarios of the diagnosis tests
/// that use it, which stay these throws whatever `first_throw` finds today.
pub(crate) fn ur5_through_its_table() -> Planner {
    ThrowCell::load(repo("tests/fixtures/ur5_through_table_cell.json"))
        .unwrap()
        .planner(PlannerConfig::default())
        .unwrap()
}

#[test]
fn exploration_throws_of_a_ur5_whose_source_sits_at_its_limits_land_in_its_region() {
    // The UR5's source throw has its elbow 1 % from its position limit and several joints'
    // inner control points close to their ends: a perturbation that moved only the ends turned
    // those joints back (and was refused) in every one of 4000 draws.
    let planner = vendor_planner("robots/ur5.urdf", "base", "tool0");
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(1);
    let throws = throw_testbed::explore(&planner, 40, &mut rng).unwrap();
    let region = planner.config().region.clone().unwrap();
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for c in &throws {
        assert_eq!(planner.feasibility(c).unwrap().penalty, 0.0);
        let (p, _) = planner.predict(c).unwrap();
        assert!(region.contains(p.landing), "{:?}", p.landing);
        lo = lo.min(p.landing[1]);
        hi = hi.max(p.landing[1]);
    }
    // Spread across the region, not 40 copies of the source.
    assert!(hi - lo > 0.5, "lateral spread {lo}..{hi}");
}

/// Plans a grid of targets across the region `first_throw` found, from the nearest of the
/// templates it found: at least 20 targets, 95 % of them planned within 1 mm and feasible with
/// the planner's defaults.
fn plans_across_the_region(urdf: &str, base: &str, tip: &str) {
    let (_, _, found) = found(urdf, base, tip);
    let region = found.region.clone();
    assert!(
        region.validate().is_ok() && region.area() > 0.5,
        "{region:?}"
    );
    assert!(region.contains(found.landing), "{:?}", found.landing);
    assert!(found.best_distance > 1.0, "{}", found.best_distance);
    // The region is saved and read back unchanged.
    let back = Region::from_json(&region.to_json().unwrap()).unwrap();
    assert_eq!(back, region);

    let planner = vendor_planner(urdf, base, tip);
    // The templates are the source and each ray's two throws, each landing where it says.
    assert_eq!(found.templates.len(), 1 + 2 * found.reach.len());
    assert_eq!(found.templates.templates()[0].configuration, found.source);
    for t in found.templates.templates() {
        let (p, _) = planner.predict(&t.configuration).unwrap();
        assert!((p.landing[0] - t.landing[0]).hypot(p.landing[1] - t.landing[1]) < 1e-9);
    }
    // The source itself is a feasible throw that lands where it says.
    let (p, _) = planner.predict(&found.source).unwrap();
    let v = p.release.velocity;
    let elevation = v[2].atan2(v[0].hypot(v[1]));
    assert!((0.0..=1.2 + 1e-6).contains(&elevation), "{elevation}");
    assert!((p.landing[0] - found.landing[0]).hypot(p.landing[1] - found.landing[1]) < 1e-9);
    assert_eq!(planner.feasibility(&found.source).unwrap().penalty, 0.0);

    let spacing = (region.area() / 30.0).sqrt();
    let targets = grid(&region, spacing);
    let planned = targets
        .iter()
        .filter(|&&t| {
            planner
                .plan(t)
                .is_ok_and(|plan| plan.landing_error() <= 1e-3 && plan.feasibility.penalty == 0.0)
        })
        .count();
    // A target outside fails at once, naming the nearest reachable point.
    let far = [
        region.origin[0] + 3.0 * found.best_distance,
        region.origin[1],
    ];
    match planner.plan(far) {
        Err(PlanError::OutsideRegion { nearest, .. }) => {
            assert!(region.contains(nearest), "{nearest:?}");
            assert!(nearest[0] > found.landing[0], "{nearest:?}");
        }
        other => panic!("{other:?}"),
    }
    eprintln!(
        "{urdf}: reach {:.3} m, region {:.2} m², {planned} of {} targets planned, {} evaluations",
        found.best_distance,
        region.area(),
        targets.len(),
        found.evaluations
    );
    let n = targets.len();
    assert!(n >= 20, "{n} targets");
    assert!(
        planned as f64 >= 0.95 * n as f64,
        "{planned} of {n} planned"
    );
}

#[test]
fn a_table_mounted_panda_throws_across_the_region_it_found() {
    plans_across_the_region("robots/panda.urdf", "panda_link0", "panda_link8");
}

#[test]
fn a_ur5_throws_across_the_region_it_found() {
    plans_across_the_region("robots/ur5.urdf", "base", "tool0");
}

#[test]
fn a_slow_arm_cannot_throw_and_says_how_far_it_gets() {
    // The Panda with every joint slowed to 0.3 rad/s: it can only drop the ball.
    let text = std::fs::read_to_string(repo("robots/panda.urdf")).unwrap();
    let slow = ["2.175", "2.61"].iter().fold(text, |t, v| {
        t.replace(&format!("velocity=\"{v}\""), "velocity=\"0.3\"")
    });
    assert!(!slow.contains("velocity=\"2."), "every limit replaced");
    let (model, forward) = mounted(&slow, "panda_link0", "panda_link8");
    let config = FirstThrowConfig {
        max_evaluations: 10_000,
        ..FirstThrowConfig::default()
    };
    match first_throw(&model, &forward, &config) {
        Err(
            e @ PlanError::CannotThrow {
                best_distance,
                carry,
                ..
            },
        ) => {
            assert!(carry < 0.3, "{carry}");
            assert!(
                best_distance.is_finite() && best_distance < 1.5,
                "{best_distance}"
            );
            assert!(e.to_string().contains("cannot throw"), "{e}");
        }
        other => panic!("{other:?}"),
    }
}

#[test]
fn an_arm_that_only_drops_the_ball_cannot_throw_and_is_told_so() {
    // The Panda at 30 % of its velocity limits on a 2 m post: its farthest "throw" lands about
    // a metre out, but only because the ball falls 2 m; the hand lets it go at under 0.5 m/s.
    let model = panda_on(Pose::from_xyz_rpy([0.0, 0.0, 2.0], [0.0; 3]));
    let forward = ForwardModelConfig {
        aperture_axis: [0.0, 0.0, 1.0],
        ..ForwardModelConfig::default()
    };
    let config = FirstThrowConfig {
        velocity_scale: 0.3,
        max_evaluations: 20_000,
        ..FirstThrowConfig::default()
    };
    match first_throw(&model, &forward, &config) {
        Err(e @ PlanError::CannotThrow { carry, .. }) => {
            // Its carry meets the minimum (within the search's slack), which alone would let it
            // pass as a 1 m throw: the speed is what is missing, and the message says so.
            assert!(carry >= 0.3 - 1e-3, "{carry}: {e}");
            let text = e.to_string();
            assert!(
                text.contains("drops the ball") && text.contains("1.5 m/s"),
                "{text}"
            );
        }
        other => panic!("{other:?}"),
    }
}

#[test]
fn first_throw_settings_are_checked() {
    let ur5 = std::fs::read_to_string(repo("robots/ur5.urdf")).unwrap();
    let (model, forward) = mounted(&ur5, "base", "tool0");
    for (what, config) in [
        (
            "velocity_scale",
            FirstThrowConfig {
                velocity_scale: 1.5,
                ..Default::default()
            },
        ),
        (
            "elevation",
            FirstThrowConfig {
                elevation: [1.0, 0.5],
                ..Default::default()
            },
        ),
        (
            "rays",
            FirstThrowConfig {
                rays: 1,
                ..Default::default()
            },
        ),
        (
            "margin",
            FirstThrowConfig {
                margin: 0.6,
                ..Default::default()
            },
        ),
        (
            "bin_height",
            FirstThrowConfig {
                bin_height: f64::NAN,
                ..Default::default()
            },
        ),
    ] {
        match first_throw(&model, &forward, &config) {
            Err(PlanError::InvalidConfig { what: w, .. }) => assert_eq!(w, what),
            other => panic!("{what}: {other:?}"),
        }
    }
}

/// Chains `first_throw` cannot work with say why: a swinging joint without a velocity limit
/// (the farthest throw would be unbounded), an arm that throws along one direction only (no
/// joint turns it about the vertical), a chain with no joint to swing.
#[test]
fn chains_without_what_a_first_throw_needs_are_refused_with_the_reason() {
    let corpus = |file: &str, base: &str, tip: &str| {
        let text = std::fs::read_to_string(repo(&format!("testdata/urdf/{file}"))).unwrap();
        let model = Urdf::from_text(&text).unwrap().chain(base, tip).unwrap();
        let config = FirstThrowConfig {
            max_evaluations: 4000,
            ..FirstThrowConfig::default()
        };
        first_throw(&model, &ForwardModelConfig::default(), &config)
    };
    // The turntable's base joint has no velocity limit but only aims; its wrist spins the
    // flange about the tool's own axis, which throws nothing.
    match corpus("continuous.urdf", "base_link", "flange") {
        Err(e @ PlanError::CannotThrow { .. }) => {
            assert!(e.to_string().contains("6.50 rad/s"), "{e}");
        }
        other => panic!("continuous.urdf: {other:?}"),
    }
    for (file, base, tip, what, says) in [
        ("urdf_1_2.urdf", "base", "tip", "chain", "no velocity limit"),
        (
            "bom_crlf.urdf",
            "base",
            "hand",
            "chain",
            "no joint that can swing",
        ),
    ] {
        match corpus(file, base, tip) {
            Err(PlanError::InvalidConfig { what: w, reason }) => {
                assert_eq!(w, what, "{file}: {reason}");
                assert!(reason.contains(says), "{file}: {reason}");
            }
            other => panic!("{file}: {other:?}"),
        }
    }
    // A robot that throws along +x only has no region: said so, not as a setting.
    match corpus("xacro_banner.urdf", "base_link", "tool0") {
        Err(e @ PlanError::NoRegion { .. }) => {
            let text = e.to_string();
            assert!(
                text.contains("no reachable region") && text.contains("operating range"),
                "{text}"
            );
        }
        other => panic!("xacro_banner.urdf: {other:?}"),
    }
}

#[test]
fn a_robot_standing_behind_the_world_origin_finds_its_region_around_itself() {
    // The Panda 2.5 m behind and 1 m left of the world's origin, turned 0.5 rad: its throws
    // land at negative x, where the planner's default box range would refuse every target.
    let model = panda_on(Pose::from_xyz_rpy([-2.5, 1.0, 0.8], [0.0, 0.0, 0.5]));
    let forward = ForwardModelConfig {
        aperture_axis: [0.0, 0.0, 1.0],
        ..ForwardModelConfig::default()
    };
    let config = FirstThrowConfig {
        rays: 5,
        max_evaluations: 20_000,
        seed: 2,
        ..FirstThrowConfig::default()
    };
    let found = first_throw(&model, &forward, &config).unwrap();
    let o = found.region.origin;
    assert!(
        (o[0] + 2.5).abs() < 1e-9 && (o[1] - 1.0).abs() < 1e-9,
        "{o:?}"
    );
    assert!(found.landing[0] < 0.0 && found.region.contains(found.landing));
    let planner = Planner::new(
        model,
        forward,
        found.source,
        PlannerConfig {
            region: Some(found.region.clone()),
            ..PlannerConfig::default()
        },
    )
    .unwrap();
    let ahead = found
        .reach
        .iter()
        .min_by(|a, b| a.azimuth.abs().total_cmp(&b.azimuth.abs()))
        .unwrap();
    assert_eq!(ahead.azimuth, 0.0);
    let d = 0.5 * (ahead.nearest + ahead.farthest);
    for dy in [-0.3, 0.0, 0.3] {
        let target = [o[0] + d, o[1] + dy];
        let plan = planner.plan(target).unwrap();
        assert!(plan.landing_error() <= 1e-3, "{target:?}");
    }
}

#[test]
fn a_cell_holds_the_robot_with_its_region_and_plans_from_any_folder() {
    let (_, _, found) = found("robots/ur5.urdf", "base", "tool0");
    let setup = RobotSetup {
        urdf: std::fs::canonicalize(repo("robots/ur5.urdf")).unwrap(),
        base: "base".into(),
        tip: "tool0".into(),
        mount: [0.0, 0.0, 0.8, 0.0, 0.0, 0.0],
        ball: [0.0, 0.0, 0.12],
        aperture: [0.0, 0.0, 1.0],
    };
    let config = FirstThrowConfig {
        seed: 1,
        ..FirstThrowConfig::default()
    };
    let cell = ThrowCell::new(setup.clone(), found, &config);
    // Saved with the URDF relative to the cell's folder, read back from another folder.
    let dir = std::env::temp_dir().join(format!("throwkit_cell_{}", std::process::id()));
    std::fs::create_dir_all(dir.join("robot")).unwrap();
    std::fs::copy(repo("robots/ur5.urdf"), dir.join("robot/ur5.urdf")).unwrap();
    let relative = ThrowCell {
        robot: RobotSetup {
            urdf: "robot/ur5.urdf".into(),
            ..setup.clone()
        },
        ..cell.clone()
    };
    relative.save(dir.join("cell.json")).unwrap();
    let back = ThrowCell::load(dir.join("cell.json")).unwrap();
    assert_eq!(back.robot.urdf, dir.join("robot/ur5.urdf"));
    assert_eq!(
        ThrowCell {
            robot: setup.clone(),
            ..back.clone()
        },
        cell,
        "everything but the resolved path round-trips"
    );
    // Its planner plans in the region, clear of the table, with the release bounds first_throw
    // kept to (no throw downwards).
    let planner = back.planner(PlannerConfig::default()).unwrap();
    let target = found.landing;
    let plan = planner.plan([target[0] + 0.2, target[1] + 0.1]).unwrap();
    let v = plan.prediction.release.velocity;
    assert!(v[2] >= -1e-9, "{v:?}");
    assert!(plan.feasibility.clearance.as_ref().unwrap().is_clear());
    assert_eq!(planner.config().release.elevation, Some(config.elevation));
    std::fs::remove_dir_all(&dir).ok();
    // The same robot elsewhere is another robot, and says where it differs.
    let on_the_floor = RobotSetup {
        mount: [0.0; 6],
        ..setup.clone()
    };
    let d = on_the_floor.differences(&setup);
    assert_eq!(d.len(), 1, "{d:?}");
    assert!(d[0].starts_with("mount"), "{d:?}");
    assert!(setup.differences(&setup).is_empty());
    // A broken cell file is a typed error.
    let json = cell.to_json().unwrap();
    let bad = json.replacen("\"version\": 1", "\"version\": 9", 1);
    assert!(matches!(
        ThrowCell::from_json(&bad),
        Err(throw_planner::DataError::UnsupportedFileVersion {
            what: "throw cell",
            ..
        })
    ));
}

#[test]
fn a_joint_that_cannot_move_is_named_not_a_search_setting() {
    // A shoulder and an elbow, the elbow's limits closed to one angle.
    let urdf = r#"<robot name="stuck"><link name="base"/><link name="upper"/><link name="fore"/>
      <joint name="shoulder" type="revolute"><parent link="base"/><child link="upper"/>
        <origin xyz="0 0 1"/><axis xyz="0 1 0"/>
        <limit lower="-2" upper="2" velocity="6" effort="10"/></joint>
      <joint name="elbow" type="revolute"><parent link="upper"/><child link="fore"/>
        <origin xyz="0 0 0.4"/><axis xyz="0 1 0"/>
        <limit lower="0.3" upper="0.3" velocity="6" effort="10"/></joint></robot>"#;
    let model = Model::from_urdf_str(urdf, "base", "fore")
        .unwrap()
        .with_tool(Pose::from_xyz_rpy([0.0, 0.0, 0.4], [0.0; 3]))
        .unwrap();
    let forward = ForwardModelConfig {
        aperture_axis: [1.0, 0.0, 0.0],
        ..ForwardModelConfig::default()
    };
    let e = first_throw(&model, &forward, &FirstThrowConfig::default()).unwrap_err();
    let text = e.to_string();
    assert!(
        text.contains("\"elbow\"") && text.contains("fixed joint") && !text.contains("sigma"),
        "{text}"
    );
}

/// A serial chain of `n` revolute joints 5 cm apart on a 0.3 m post (yaw, pitch, pitch, yaw, …),
/// every joint at 3 rad/s, the ball 5 cm past the last.
fn long_chain(n: usize) -> String {
    let mut links = String::from(r#"<link name="base_link"/><link name="ball"/>"#);
    let mut joints = String::new();
    let mut parent = "base_link".to_string();
    for i in 0..n {
        let axis = if i % 3 == 0 { "0 0 1" } else { "0 1 0" };
        let z = if i == 0 { 0.3 } else { 0.05 };
        links += &format!(r#"<link name="l{i}"/>"#);
        joints += &format!(
            r#"<joint name="j{i}" type="revolute"><parent link="{parent}"/><child link="l{i}"/>
               <origin xyz="0 0 {z}"/><axis xyz="{axis}"/>
               <limit lower="-2" upper="2" velocity="3" effort="10"/></joint>"#
        );
        parent = format!("l{i}");
    }
    joints += &format!(
        r#"<joint name="tool" type="fixed"><parent link="{parent}"/><child link="ball"/>
           <origin xyz="0 0 0.05"/></joint>"#
    );
    format!(r#"<robot name="chain{n}">{links}{joints}</robot>"#)
}

/// 40 s: CI runs it (`cargo test --test integration -- --ignored`).
#[test]
#[ignore]
fn a_chain_too_fast_for_the_planner_to_aim_is_told_to_lower_its_velocity_scale() {
    let model = Model::from_urdf_str(&long_chain(30), "base_link", "ball").unwrap();
    let forward = ForwardModelConfig {
        aperture_axis: [1.0, 0.0, 0.0],
        ..ForwardModelConfig::default()
    };
    let e = first_throw(&model, &forward, &FirstThrowConfig::default()).unwrap_err();
    let text = e.to_string();
    // Not "target … not reached within 12000 evaluations": the search's terms.
    assert!(matches!(e, PlanError::SourceNotPlanned { .. }), "{e:?}");
    assert!(
        text.contains("could not aim one at the source point")
            && text.contains("lower velocity scale (now 0.9")
            && !text.contains("evaluations"),
        "{text}"
    );
}
