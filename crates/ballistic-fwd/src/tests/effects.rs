//! The effect catalogue on the catapult, where each effect's release can be computed by hand.

use std::collections::BTreeMap;

use approx::assert_relative_eq;
use kinematics::nalgebra::{Rotation3, Vector3};
use proptest::prelude::*;

use super::{H, L, SWING, catapult, catapult_with, landing_by_hand, swing};
use crate::*;

fn with_effects(effects: Vec<Effect>) -> ForwardModel {
    catapult_with(
        0.0,
        ForwardModelConfig {
            effects,
            ..Default::default()
        },
    )
}

/// The catapult's ball and its velocity along the aperture axis at joint angle `theta` and rate
/// `w`, with the ball centre offset by `r` in the tool frame: `p = pivot + R(θ)(r − L ẑ)`,
/// `v = ω × (p − pivot)` with `ω = w ŷ`, released with `(v·a) a`, `a = R(θ) x̂`.
fn release_by_hand(theta: f64, w: f64, r: [f64; 3]) -> ([f64; 3], [f64; 3], Rotation3<f64>) {
    let rot = Rotation3::from_axis_angle(&Vector3::y_axis(), theta);
    let arm = rot * (Vector3::from(r) - Vector3::new(0.0, 0.0, L));
    let p = Vector3::new(0.0, 0.0, H) + arm;
    let v = Vector3::new(0.0, w, 0.0).cross(&arm);
    let a = rot * Vector3::x();
    (p.into(), (a * v.dot(&a)).into(), rot)
}

fn assert_close(a: [f64; 3], b: [f64; 3], eps: f64) {
    for k in 0..3 {
        assert_relative_eq!(a[k], b[k], epsilon = eps);
    }
}

/// The landing of the paper's flight from `(p, v)`, solved independently.
fn landing(p: [f64; 3], v: [f64; 3]) -> [f64; 2] {
    landing_by_hand(p, v, 9.81, 0.34).1
}

#[test]
fn a_late_or_early_opening_releases_from_that_instant_of_the_swing() {
    let paper = catapult().predict(&swing(SWING)).unwrap();
    let curve = SWING.curve().unwrap();
    for delay in [-0.03, 0.015] {
        let p = with_effects(vec![Effect::ReleaseDelay(ReleaseDelay { delay })])
            .predict(&swing(SWING))
            .unwrap();
        assert_eq!(p.release.planned_time, paper.release.leave_time);
        assert_relative_eq!(
            p.release.leave_time,
            paper.release.leave_time + delay,
            epsilon = 1e-15
        );
        let s = curve.state_at(p.release.leave_time);
        let (pos, vel, _) = release_by_hand(s.q, s.qd, [0.0; 3]);
        assert_close(p.release.position, pos, 1e-12);
        assert_close(p.release.velocity, vel, 1e-12);
        let by_hand = landing(pos, vel);
        assert_relative_eq!(p.landing[0], by_hand[0], epsilon = 1e-11);
        // Off the peak the ball leaves slower.
        assert!(p.release.speed_along_axis < paper.release.speed_along_axis);
    }
}

#[test]
fn a_joint_offset_turns_the_arm_but_not_the_planned_instant() {
    let paper = catapult().predict(&swing(SWING)).unwrap();
    let offsets = BTreeMap::from([("swing".to_string(), 0.04)]);
    let p = with_effects(vec![Effect::JointOffset(JointOffset { offsets })])
        .predict(&swing(SWING))
        .unwrap();
    assert_eq!(p.release.leave_time, paper.release.leave_time);
    let s = SWING.curve().unwrap().state_at(p.release.leave_time);
    let (pos, vel, _) = release_by_hand(s.q + 0.04, s.qd, [0.0; 3]);
    assert_close(p.release.position, pos, 1e-12);
    assert_close(p.release.velocity, vel, 1e-12);
    assert_relative_eq!(p.landing[0], landing(pos, vel)[0], epsilon = 1e-11);
}

#[test]
fn a_ball_off_its_assumed_centre_leaves_with_that_point_s_velocity() {
    let r = [0.02, 0.01, -0.05];
    let p = with_effects(vec![Effect::BallOffset(BallOffset { offset: r })])
        .predict(&swing(SWING))
        .unwrap();
    let s = SWING.curve().unwrap().state_at(p.release.leave_time);
    let (pos, vel, _) = release_by_hand(s.q, s.qd, r);
    assert_close(p.release.position, pos, 1e-12);
    assert_close(p.release.velocity, vel, 1e-12);
    let by_hand = landing(pos, vel);
    assert_relative_eq!(p.landing[0], by_hand[0], epsilon = 1e-11);
    assert_relative_eq!(p.landing[1], by_hand[1], epsilon = 1e-11);
}

#[test]
fn finger_slip_scales_tilts_and_spins_the_ball() {
    let slip = FingerSlip {
        speed_change: -0.1,
        tilt: [0.0, 0.07, 0.0],
        spin: [0.0, 0.0, 5.0],
    };
    let p = with_effects(vec![Effect::FingerSlip(slip)])
        .predict(&swing(SWING))
        .unwrap();
    let s = SWING.curve().unwrap().state_at(p.release.leave_time);
    let (pos, vel, rot) = release_by_hand(s.q, s.qd, [0.0; 3]);
    // The tool's y axis is the pivot's: the tilt about it turns the velocity in the swing plane.
    let tilted = Rotation3::from_axis_angle(&Vector3::y_axis(), 0.07) * Vector3::from(vel) * 0.9;
    assert_close(p.release.position, pos, 1e-12);
    assert_close(p.release.velocity, tilted.into(), 1e-12);
    // The ball spins with the hand, plus 5 rad/s about the tool's z.
    let spin = Vector3::new(0.0, s.qd, 0.0) + rot * Vector3::new(0.0, 0.0, 5.0);
    assert_close(p.release.spin, spin.into(), 1e-12);
    assert_relative_eq!(
        p.landing[0],
        landing(pos, tilted.into())[0],
        epsilon = 1e-11
    );
}

fn drag(magnus: f64) -> Effect {
    Effect::Drag(Drag {
        diameter: 0.067,
        mass: 0.057,
        drag_coefficient: 0.5,
        air_density: 1.2,
        magnus_coefficient: magnus,
    })
}

#[test]
fn drag_shortens_the_flight_and_backspin_lifts_it() {
    let paper = catapult().predict(&swing(SWING)).unwrap();
    let dragged = with_effects(vec![drag(0.0)])
        .predict(&swing(SWING))
        .unwrap();
    assert_eq!(dragged.release, paper.release);
    let r = &paper.release;
    let k_d = 0.5 * 1.2 * std::f64::consts::PI * 0.067 * 0.067 / 4.0 / 0.057 * 0.5;
    let air = Aerodynamics {
        drag: k_d,
        ..Default::default()
    };
    let f = drag_flight(r.position, r.velocity, r.spin, &air, 9.81, 0.34).unwrap();
    assert_relative_eq!(dragged.landing[0], f.impact[0], epsilon = 1e-15);
    // At 2.1 m/s the drag is 2 % of the weight: the 0.87 m throw falls about 4 mm short.
    assert!(dragged.landing[0] < paper.landing[0] - 0.003);
    assert!(dragged.flight.apex[2] < paper.flight.apex[2]);
    // The arm turns with ω_y < 0 while the ball flies forward and up: backspin, whose Magnus
    // force (ω × v)_z = −ω_y v_x > 0 lifts the ball.
    assert!(r.spin[1] < 0.0 && r.velocity[0] > 0.0);
    let lifted = with_effects(vec![drag(1.0)])
        .predict(&swing(SWING))
        .unwrap();
    assert!(lifted.landing[0] > dragged.landing[0]);
    assert!(lifted.flight.apex[2] > dragged.flight.apex[2]);
}

#[test]
fn a_biased_ground_plane_calibration_reports_a_similar_landing() {
    let paper = catapult().predict(&swing(SWING)).unwrap();
    let bias = VisionBias {
        offset: [0.03, -0.02],
        rotation: 0.05,
        scale_change: -0.04,
        camera: None,
    };
    let p = with_effects(vec![Effect::VisionBias(bias)])
        .predict(&swing(SWING))
        .unwrap();
    assert_eq!(p.flight, paper.flight);
    let [x, y] = paper.landing;
    let (s, c) = 0.05_f64.sin_cos();
    assert_relative_eq!(p.landing[0], 0.96 * (c * x - s * y) + 0.03, epsilon = 1e-15);
    assert_relative_eq!(p.landing[1], 0.96 * (s * x + c * y) - 0.02, epsilon = 1e-15);
}

#[test]
fn a_camera_lower_than_calibrated_reports_landings_farther_from_its_foot() {
    // Looking straight down from 3 m above (1, 0): its z axis is the world's −z.
    let calibrated = Camera {
        intrinsics: Intrinsics {
            fx: 800.0,
            fy: 800.0,
            cx: 640.0,
            cy: 360.0,
        },
        position: [1.0, 0.0, 3.0],
        rpy: [std::f64::consts::PI, 0.0, -std::f64::consts::FRAC_PI_2],
    };
    let e = 0.05;
    let bias = VisionBias {
        camera: Some(CameraBias {
            calibrated,
            pose_error: [0.0, 0.0, e, 0.0, 0.0, 0.0],
        }),
        ..Default::default()
    };
    let paper = catapult().predict(&swing(SWING)).unwrap();
    let p = with_effects(vec![Effect::VisionBias(bias)])
        .predict(&swing(SWING))
        .unwrap();
    // Seen from e lower and reprojected from the calibrated height: scaled about the foot by
    // (H − h)/(H − e − h).
    let scale = (3.0 - 0.34) / (3.0 - e - 0.34);
    assert_relative_eq!(
        p.landing[0],
        1.0 + (paper.landing[0] - 1.0) * scale,
        epsilon = 1e-12
    );
    assert_relative_eq!(p.landing[1], paper.landing[1] * scale, epsilon = 1e-12);
}

/// The lag's ODE `τẏ + y = q(t − d)` by classical Runge-Kutta at 50 kHz from rest: an
/// independent computation of the executed joint.
fn lag_by_rk4(tau: f64, delay: f64, t: f64) -> (f64, f64) {
    let curve = SWING.curve().unwrap();
    let f = |s: f64, y: f64| (curve.state_at(s - delay).q - y) / tau;
    let n = (t * 50_000.0).ceil() as usize;
    let h = t / n as f64;
    let mut y = SWING.start;
    for k in 0..n {
        let s = k as f64 * h;
        let k1 = f(s, y);
        let k2 = f(s + h / 2.0, y + h / 2.0 * k1);
        let k3 = f(s + h / 2.0, y + h / 2.0 * k2);
        let k4 = f(s + h, y + h * k3);
        y += h / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
    }
    (y, f(t, y))
}

#[test]
fn a_lagging_arm_releases_from_its_executed_state_at_the_planned_instant() {
    let paper = catapult().predict(&swing(SWING)).unwrap();
    let (tau, delay) = (0.03, 0.01);
    let lag = TrackingLag {
        tau,
        joints: BTreeMap::new(),
        delay,
    };
    let p = with_effects(vec![Effect::TrackingLag(lag)])
        .predict(&swing(SWING))
        .unwrap();
    // The open command goes out at the commanded peak, so the release instant is the paper's.
    assert_eq!(p.release.leave_time, paper.release.leave_time);
    let (y, yd) = lag_by_rk4(tau, delay, p.release.leave_time);
    let (pos, vel, _) = release_by_hand(y, yd, [0.0; 3]);
    assert_close(p.release.position, pos, 1e-9);
    assert_close(p.release.velocity, vel, 1e-8);
    // The executed arm is behind the command and slower at that instant: a shorter throw.
    assert!(p.release.speed_along_axis < paper.release.speed_along_axis);
    assert!(p.landing[0] < paper.landing[0]);
}

#[test]
fn a_stiff_servo_tracks_like_the_paper_s_exact_tracking() {
    let paper = catapult().predict(&swing(SWING)).unwrap();
    let mut last = f64::INFINITY;
    for omega_n in [50.0, 200.0, 1000.0] {
        let servo = Servo {
            omega_n,
            zeta: 1.0,
            feed_forward: 1.0,
        };
        let p = with_effects(vec![Effect::Servo(servo)])
            .predict(&swing(SWING))
            .unwrap();
        let miss = (p.landing[0] - paper.landing[0]).abs();
        // With velocity feed-forward the error falls as 1/ω_n² (the ramp error is cancelled).
        assert!(miss < last / 10.0, "ω_n {omega_n}: {miss} after {last}");
        last = miss;
    }
    assert!(last < 1e-3);
}

#[test]
fn effects_that_name_a_joint_the_chain_lacks_are_refused() {
    let offsets = BTreeMap::from([("elbow".to_string(), 0.01)]);
    let config = ForwardModelConfig {
        effects: vec![Effect::JointOffset(JointOffset { offsets })],
        ..Default::default()
    };
    let model = catapult().model().clone();
    assert!(matches!(
        ForwardModel::new(model, config),
        Err(Error::UnknownJoint { joint, .. }) if joint == "elbow"
    ));
    assert!(matches!(
        parse_effects(r#"[{"release_delay": {"delay": "late"}}]"#),
        Err(Error::EffectsJson(_))
    ));
    let list = parse_effects(r#"[{"release_delay": {"delay": 0.5}}]"#).unwrap();
    assert!(matches!(
        Effects::new(catapult().model(), list),
        Err(Error::EffectParameter { .. })
    ));
}

/// Every effect but `servo` (whose paper limit is ω_n → ∞) at its neutral size.
fn neutral_effects() -> Vec<Effect> {
    let model = catapult().model().clone();
    let mut list: Vec<Effect> = EFFECT_NAMES
        .iter()
        .filter(|n| **n != "servo")
        .map(|n| Effect::typical(n, &["swing"]).unwrap())
        .collect();
    if let Effect::VisionBias(v) = &mut list[6] {
        let calibrated = Camera::looking_at(
            Intrinsics {
                fx: 500.0,
                fy: 500.0,
                cx: 320.0,
                cy: 240.0,
            },
            [0.0, 0.0, 2.0],
            [1.0, 0.0, 0.0],
        )
        .unwrap();
        v.camera = Some(CameraBias {
            calibrated,
            pose_error: [0.01; 6],
        });
    }
    let mut fx = Effects::new(&model, list).unwrap();
    let neutral: Vec<f64> = fx
        .parameters()
        .iter()
        .map(|p| p.neutral.expect("all but servo have one"))
        .collect();
    fx.set_values(&neutral).unwrap();
    fx.effects().to_vec()
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    /// Every effect at zero size gives the paper's prediction bit for bit, alone and all at once.
    #[test]
    fn effects_at_zero_size_are_the_paper_s_model(
        p2 in 0.0..0.4_f64, p3 in -1.4..-0.9_f64, duration in 0.5..1.2_f64
    ) {
        let cfg = swing(ActiveCurve { p2, p3, duration, ..SWING });
        let paper = catapult().predict(&cfg).unwrap();
        let all = neutral_effects();
        for effect in &all {
            let p = with_effects(vec![effect.clone()]).predict(&cfg).unwrap();
            prop_assert_eq!(p, paper);
        }
        prop_assert_eq!(with_effects(all).predict(&cfg).unwrap(), paper);
    }
}

#[test]
fn the_release_time_sensitivity_matches_its_closed_form() {
    // x_L = p_x + v_x T(p_z, v_z): differentiate the release state along the swing by hand.
    let g = catapult();
    let mut data = g.make_data();
    let throw = g.prepare(&mut data, &swing(SWING)).unwrap();
    let d = g
        .release_time_sensitivity(&mut data, &throw, g.effects())
        .unwrap();
    let s = SWING.curve().unwrap().state_at(throw.planned_time());
    let (q, w, wd) = (s.q, s.qd, s.qdd);
    let (p, v, _) = release_by_hand(q, w, [0.0; 3]);
    let dp = v;
    let dv = [
        L * (-wd * q.cos() + w * w * q.sin()),
        0.0,
        L * (wd * q.sin() + w * w * q.cos()),
    ];
    let (gr, h) = (9.81, 0.34);
    let root = (v[2] * v[2] + 2.0 * gr * (p[2] - h)).sqrt();
    let t = (v[2] + root) / gr;
    let dt = (dv[2] + (v[2] * dv[2] + gr * dp[2]) / root) / gr;
    let dx = dp[0] + dv[0] * t + v[0] * dt;
    assert_relative_eq!(d[0], dx, max_relative = 1e-7);
    assert_eq!(d[1], 0.0);
}

#[test]
fn the_encoded_prediction_with_its_release_sensitivity_is_the_two_apart() {
    // With effects that move the release (a late hand, a lag), on an encoded throw.
    let g = with_effects(vec![
        Effect::typical("release_delay", &[]).unwrap(),
        Effect::typical("tracking_lag", &[]).unwrap(),
    ]);
    let cfg = swing(SWING);
    let enc = Encoding::new(g.model(), &cfg, &EncodingConfig::default()).unwrap();
    let x = enc.encode(&cfg).unwrap();
    let mut data = g.make_data();
    let (p, d, c) = g
        .predict_encoded_with_release_sensitivity(&mut data, &enc, &x)
        .unwrap();
    assert_eq!(p, g.predict_encoded(&mut data, &enc, &x).unwrap());
    let throw = g.prepare_encoded(&mut data, &enc, &x).unwrap();
    let want = g
        .release_time_sensitivity(&mut data, &throw, g.effects())
        .unwrap();
    // Over ±1 ms instead of ±10 µs: the central difference's h²·g‴/6 shows at 1e-5.
    assert_relative_eq!(d[0], want[0], max_relative = 1e-4);
    assert!(d[0].abs() > 0.1, "{d:?}");
    // The curvature against differences of the 10 µs derivative 2 ms apart.
    let at = |data: &mut ForwardData, shift: f64| {
        let h = 1e-5;
        let f = |data: &mut ForwardData, s: f64| {
            g.predict_prepared_shifted(data, &throw, g.effects(), s)
                .unwrap()
                .landing[0]
        };
        (f(data, shift + h) - f(data, shift - h)) / (2.0 * h)
    };
    let c_ref = (at(&mut data, 1e-3) - at(&mut data, -1e-3)) / 2e-3;
    assert_relative_eq!(c[0], c_ref, max_relative = 1e-3);
    assert!(c[0].abs() > 1.0, "{c:?}");
}

#[test]
fn effect_sensitivities_match_finer_differences_and_stay_inside_the_bounds() {
    let lag = TrackingLag {
        tau: 0.0,
        joints: BTreeMap::new(),
        delay: 0.0,
    };
    let g = with_effects(vec![
        Effect::TrackingLag(lag),
        Effect::typical("release_delay", &[]).unwrap(),
        Effect::typical("ball_offset", &[]).unwrap(),
        drag(0.3),
    ]);
    let mut data = g.make_data();
    let throw = g.prepare(&mut data, &swing(SWING)).unwrap();
    let mut fx = g.effects().clone();
    let mut d = vec![[0.0; 2]; fx.parameters().len()];
    let f0 = g
        .effect_sensitivities_into(&mut data, &throw, &mut fx, &mut d)
        .unwrap();
    assert_eq!(&fx, g.effects(), "the effects are restored");
    assert_eq!(f0, g.predict(&swing(SWING)).unwrap().landing);
    // Richardson-extrapolated central differences with steps 1e-3 and 5e-4 of the typical size
    // (one-sided forward at τ = 0, the lower bound).
    for (k, p) in fx.clone().parameters().iter().enumerate() {
        let v = fx.values()[k];
        let mut at = |x: f64| {
            fx.set_value(k, x).unwrap();
            let l = g.predict_prepared(&mut data, &throw, &fx).unwrap().landing[0];
            fx.set_value(k, v).unwrap();
            l
        };
        let diff = |h: f64, at: &mut dyn FnMut(f64) -> f64| {
            if v - h < p.lower {
                (-3.0 * at(v) + 4.0 * at(v + h) - at(v + 2.0 * h)) / (2.0 * h)
            } else {
                (at(v + h) - at(v - h)) / (2.0 * h)
            }
        };
        let h = 1e-3 * p.typical;
        let (d1, d2) = (diff(h, &mut at), diff(h / 2.0, &mut at));
        let reference = (4.0 * d2 - d1) / 3.0;
        assert_relative_eq!(d[k][0], reference, max_relative = 1e-5, epsilon = 1e-9);
    }
    // The opening time moves the landing by metres per second, the ball's offset down the arm
    // by metres per metre.
    assert!(d[2][0].abs() > 1.0 && d[5][0].abs() > 1.0, "{d:?}");
}

#[test]
fn prepared_throws_give_the_configuration_path_s_prediction() {
    let g = with_effects(vec![
        Effect::typical("tracking_lag", &[]).unwrap(),
        Effect::typical("finger_slip", &[]).unwrap(),
        drag(0.2),
    ]);
    let mut data = g.make_data();
    let throw = g.prepare(&mut data, &swing(SWING)).unwrap();
    let p = g.predict_prepared(&mut data, &throw, g.effects()).unwrap();
    assert_eq!(p, g.predict(&swing(SWING)).unwrap());
    // Another model's effects are refused.
    let other = kinematics::Model::from_urdf_str(
        r#"<robot name="r"><link name="a"/><link name="b"/><link name="c"/>
        <joint name="j1" type="revolute"><parent link="a"/><child link="b"/><axis xyz="0 0 1"/>
        <limit lower="-1" upper="1" velocity="1" effort="1"/></joint>
        <joint name="j2" type="revolute"><parent link="b"/><child link="c"/><axis xyz="0 0 1"/>
        <limit lower="-1" upper="1" velocity="1" effort="1"/></joint></robot>"#,
        "a",
        "c",
    )
    .unwrap();
    assert!(matches!(
        g.predict_prepared(&mut data, &throw, &Effects::none(&other)),
        Err(Error::DimensionMismatch { .. })
    ));
}
