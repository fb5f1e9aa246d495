//! A mounted arm's plans keep clear of its table: checked on the trajectory the controller is
//! sent (every tick at the control rate), link by link, independently of the planner's own check.

use ballistic_fwd::{ActiveCurve, ForwardModelConfig, JointConfig, JointRole, ThrowConfiguration};
use kinematics::{Model, Pose, Urdf, link_poses};
use rand::{Rng, SeedableRng};
use throw_planner::{KeepOutConfig, KeepOutPlane, PlanError, Planner, PlannerConfig, Region};

use crate::first_throw::vendor_planner;

/// The table top under the arms of [`crate::first_throw::mounted`] \[m\].
const TABLE: f64 = 0.8;

/// The lowest point of any link carried by a joint after the first (the first turns about the
/// vertical, which keeps the shoulder's height), and of the ball, over every tick of the plan's
/// trajectory: each frame less the default frame radius \[m\].
fn lowest_point(model: &Model, positions: &[f64]) -> (f64, String) {
    let radius = KeepOutConfig::default().frame_radius;
    let mut data = model.make_data();
    let mut lowest = (f64::INFINITY, String::new());
    for q in positions.chunks(model.dof()) {
        let poses = link_poses(model, &mut data, q).unwrap();
        let ball = poses[poses.len() - 1].compose(model.tool()).translation.z;
        let links = model.links().iter().zip(poses);
        for (link, pose) in links.filter(|(l, _)| l.carrying_joint().is_some_and(|j| j >= 1)) {
            if pose.translation.z - radius < lowest.0 {
                lowest = (pose.translation.z - radius, link.name().to_owned());
            }
        }
        if ball - radius < lowest.0 {
            lowest = (ball - radius, "ball".into());
        }
    }
    lowest
}

/// A random point of the region (rejection sampling in its bounding box).
fn random_target(region: &Region, rng: &mut impl Rng) -> [f64; 2] {
    let (mut lo, mut hi) = ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]);
    for p in &region.polygon {
        for k in 0..2 {
            lo[k] = lo[k].min(p[k]);
            hi[k] = hi[k].max(p[k]);
        }
    }
    loop {
        let t = [
            rng.random_range(lo[0]..hi[0]),
            rng.random_range(lo[1]..hi[1]),
        ];
        if region.contains(t) {
            return t;
        }
    }
}

/// Plans `n` random targets of the arm's region and checks every tick of every plan.
fn keeps_clear_of_the_table(urdf: &str, base: &str, tip: &str, n: usize) {
    let planner = vendor_planner(urdf, base, tip);
    let model = planner.forward_model().model();
    let region = planner.config().region.clone().unwrap();
    let margin = planner.config().keep_out.margin;
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(7);
    let (mut planned, mut lowest) = (0, f64::INFINITY);
    for _ in 0..n {
        let target = random_target(&region, &mut rng);
        let Ok(plan) = planner.plan(target) else {
            continue;
        };
        planned += 1;
        let (z, link) = lowest_point(model, &plan.trajectory.positions);
        assert!(
            z >= TABLE + margin - 1e-9,
            "{urdf}: target {target:?}: {link} at {z:.4} m, below the table's {TABLE} m + {margin} m"
        );
        // The planner's own report agrees with the independent check.
        let c = plan.feasibility.clearance.clone().unwrap();
        assert!(c.is_clear() && c.plane == "table", "{c:?}");
        assert!(c.distance <= z - TABLE + 1e-9, "{c:?} vs {z}");
        lowest = lowest.min(z);
    }
    eprintln!(
        "{urdf}: {planned} of {n} random targets planned; lowest point {:.3} m above the table",
        lowest - TABLE
    );
    assert!(planned as f64 >= 0.95 * n as f64, "{planned} of {n}");
}

/// Random targets per arm in the everyday suite; the slow tests below plan the 100 of issue #30
/// (the same seed: these are their first 25).
const EVERYDAY_TARGETS: usize = 25;

#[test]
fn a_table_mounted_ur5_keeps_clear_of_its_table_on_random_targets() {
    keeps_clear_of_the_table("robots/ur5.urdf", "base", "tool0", EVERYDAY_TARGETS);
}

#[test]
fn a_table_mounted_panda_keeps_clear_of_its_table_on_random_targets() {
    keeps_clear_of_the_table(
        "robots/panda.urdf",
        "panda_link0",
        "panda_link8",
        EVERYDAY_TARGETS,
    );
}

#[test]
#[ignore = "slow (about 1 min): CI runs it, `cargo test --test integration -- --ignored`"]
fn a_table_mounted_ur5_keeps_clear_of_its_table_on_100_random_targets() {
    keeps_clear_of_the_table("robots/ur5.urdf", "base", "tool0", 100);
}

#[test]
#[ignore = "slow (about 2 min): CI runs it, `cargo test --test integration -- --ignored`"]
fn a_table_mounted_panda_keeps_clear_of_its_table_on_100_random_targets() {
    keeps_clear_of_the_table("robots/panda.urdf", "panda_link0", "panda_link8", 100);
}

/// A two-link arm on a table: a pitch joint at the table top swinging a 0.5 m link with a
/// 0.1 m-radius cylinder on it, the ball at its end.
const PENDULUM: &str = r#"<robot name="pendulum">
  <link name="base"/>
  <link name="turret"/>
  <link name="arm">
    <collision><origin xyz="0 0 0.25"/><geometry><cylinder radius="0.1" length="0.5"/></geometry></collision>
  </link>
  <joint name="yaw" type="revolute"><parent link="base"/><child link="turret"/>
    <axis xyz="0 0 1"/><limit lower="-1" upper="1" velocity="3" effort="1"/></joint>
  <joint name="pitch" type="revolute"><parent link="turret"/><child link="arm"/>
    <origin xyz="0 0 0.3"/><axis xyz="0 1 0"/>
    <limit lower="-2.5" upper="2.5" velocity="6" effort="1"/></joint>
</robot>"#;

fn pendulum() -> Model {
    Urdf::from_text(PENDULUM)
        .unwrap()
        .chain("base", "arm")
        .unwrap()
        .with_tool(Pose::from_xyz_rpy([0.0, 0.0, 0.5], [0.0; 3]))
        .unwrap()
        .with_base(Pose::from_xyz_rpy([0.0, 0.0, 1.0], [0.0; 3]))
        .unwrap()
}

/// The pendulum starting at `pitch` and swinging back by 1 rad in 0.5 s.
fn held(pitch: f64) -> ThrowConfiguration {
    ThrowConfiguration::new(vec![
        JointConfig {
            name: "yaw".into(),
            role: JointRole::Aiming(0.0),
        },
        JointConfig {
            name: "pitch".into(),
            role: JointRole::Active(ActiveCurve {
                start: pitch,
                end: pitch - 1.0,
                t1: 0.2,
                t2: 0.4,
                p2: pitch,
                t3: 0.6,
                p3: pitch - 1.0,
                t4: 0.8,
                duration: 0.5,
            }),
        },
    ])
    .unwrap()
}

#[test]
fn a_source_that_starts_in_the_table_is_refused_with_the_link_and_the_distance() {
    // Pitch 2.0 rad tips the arm 0.5·cos(2.0) = −0.21 m below its pivot (0.3 m above the table):
    // the cylinder's end and its 0.1 m radius reach 0.3 − 0.21 − 0.1 = −0.01 m, into the table.
    let planner_for = |pitch: f64| {
        Planner::new(
            pendulum(),
            ForwardModelConfig::default(),
            held(pitch),
            PlannerConfig::default(),
        )
    };
    match planner_for(2.0) {
        Err(PlanError::KeepOut { clearance, .. }) => {
            assert_eq!(clearance.link, "arm");
            assert_eq!(clearance.plane, "table");
            // The cylinder's far end, 0.3 + 0.5 cos(2) m above the table, less its radius.
            let expected = 0.3 + 0.5 * 2.0f64.cos() - 0.1;
            assert!(
                (clearance.distance - expected).abs() < 1e-12,
                "{clearance:?}"
            );
        }
        other => panic!("{other:?}"),
    }
    // Upright, the arm is clear: the planner reports where it comes nearest.
    let planner = planner_for(0.0).unwrap();
    let c = planner.clearance(&held(0.0)).unwrap().unwrap();
    assert!(c.is_clear(), "{c:?}");
    // The turret (carried by the yaw, which keeps its height) is not checked; the arm's
    // cylinder ends at its pivot, 0.3 m up, and is 0.1 m thick, whichever way the arm swings.
    assert_eq!(c.link, "arm");
    assert!((c.distance - 0.2).abs() < 1e-12, "{c:?}");
    // Off by request: the same start is accepted.
    let off = PlannerConfig {
        keep_out: KeepOutConfig {
            table: false,
            ..KeepOutConfig::default()
        },
        ..PlannerConfig::default()
    };
    let planner = Planner::new(pendulum(), ForwardModelConfig::default(), held(2.0), off).unwrap();
    assert!(planner.clearance(&held(2.0)).unwrap().is_none());
    assert!(planner.check_clearance(&held(2.0)).is_ok());
}

#[test]
fn a_wall_is_a_plane_like_the_table() {
    // A wall 0.3 m in front of the pivot: the upright arm (ball 0.5 m above the pivot) is clear,
    // tipped forward by 1 rad its ball is 0.42 m ahead, through the wall.
    let wall = PlannerConfig {
        keep_out: KeepOutConfig {
            table: false,
            planes: vec![KeepOutPlane {
                normal: [-2.0, 0.0, 0.0],
                offset: -0.3,
                name: Some("wall".into()),
            }],
            ..KeepOutConfig::default()
        },
        ..PlannerConfig::default()
    };
    let planner = Planner::new(pendulum(), ForwardModelConfig::default(), held(0.0), wall).unwrap();
    match planner.check_clearance(&held(1.0)) {
        Err(PlanError::KeepOut { clearance, .. }) => {
            assert_eq!(clearance.plane, "wall");
            assert!(!clearance.is_clear());
        }
        other => panic!("{other:?}"),
    }
}

#[test]
fn keep_out_settings_are_checked() {
    for (keep_out, what) in [
        (
            KeepOutConfig {
                margin: -0.1,
                ..KeepOutConfig::default()
            },
            "keep_out.margin",
        ),
        (
            KeepOutConfig {
                table: false,
                table_height: Some(0.7),
                ..KeepOutConfig::default()
            },
            "keep_out.table_height",
        ),
        (
            KeepOutConfig {
                planes: vec![KeepOutPlane {
                    normal: [0.0; 3],
                    offset: 0.0,
                    name: None,
                }],
                ..KeepOutConfig::default()
            },
            "keep_out.planes",
        ),
        (
            KeepOutConfig {
                search_samples: 2,
                ..KeepOutConfig::default()
            },
            "keep_out.search_samples",
        ),
    ] {
        let config = PlannerConfig {
            keep_out,
            ..PlannerConfig::default()
        };
        match config.validate() {
            Err(PlanError::InvalidConfig { what: w, .. }) => assert_eq!(w, what),
            other => panic!("{what}: {other:?}"),
        }
    }
    // A huge normal is made unit length without overflowing.
    let config = PlannerConfig {
        keep_out: KeepOutConfig {
            planes: vec![KeepOutPlane {
                normal: [0.0, 0.0, 1e300],
                offset: 0.5,
                name: None,
            }],
            ..KeepOutConfig::default()
        },
        ..PlannerConfig::default()
    };
    let planner =
        Planner::new(pendulum(), ForwardModelConfig::default(), held(0.0), config).unwrap();
    let c = planner.clearance(&held(0.0)).unwrap().unwrap();
    assert!(c.distance.is_finite(), "{c:?}");
}
