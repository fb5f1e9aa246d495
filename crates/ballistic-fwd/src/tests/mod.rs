//! Unit tests on a one-joint "catapult" whose release is computable by hand, the encoding, and
//! every error case.

use approx::assert_relative_eq;
use bezier_traj::JointCurve;
use kinematics::{Model, Pose};

use crate::*;

mod effects;

/// An arm of length `L` swinging about y, pivot at height `H`; the ball at the arm's end with the
/// tool x axis (the aperture axis) along the swing (rotated by `tilt` about the tool's y).
const H: f64 = 1.0;
const L: f64 = 0.5;

fn catapult_urdf() -> String {
    format!(
        r#"<robot name="catapult"><link name="base"/><link name="arm"/>
        <joint name="swing" type="revolute"><parent link="base"/><child link="arm"/>
          <origin xyz="0 0 {H}"/><axis xyz="0 1 0"/>
          <limit lower="-3" upper="3" velocity="10" effort="10"/></joint></robot>"#
    )
}

fn catapult_with(tilt: f64, config: ForwardModelConfig) -> ForwardModel {
    let model = Model::from_urdf_str(&catapult_urdf(), "base", "arm")
        .unwrap()
        .with_tool(Pose::from_xyz_rpy([0.0, 0.0, -L], [0.0, tilt, 0.0]))
        .unwrap();
    ForwardModel::new(model, config).unwrap()
}

fn catapult() -> ForwardModel {
    catapult_with(0.0, ForwardModelConfig::default())
}

/// A monotone swing from 0.5 to −1.5 rad (q' ≤ 0 throughout, so −L q' is the aperture speed).
const SWING: ActiveCurve = ActiveCurve {
    start: 0.5,
    end: -1.5,
    t1: 0.2,
    t2: 0.4,
    p2: 0.2,
    t3: 0.6,
    p3: -1.2,
    t4: 0.8,
    duration: 0.8,
};

fn swing(curve: ActiveCurve) -> ThrowConfiguration {
    ThrowConfiguration::new(vec![JointConfig {
        name: "swing".into(),
        role: JointRole::Active(curve),
    }])
    .unwrap()
}

/// The descending crossing of `z = h`, solved independently as a quadratic `a t² + b t + c = 0`.
fn landing_by_hand(p: [f64; 3], v: [f64; 3], g: f64, h: f64) -> (f64, [f64; 2]) {
    let (a, b, c) = (-0.5 * g, v[2], p[2] - h);
    let r = (b * b - 4.0 * a * c).sqrt();
    let t = ((-b - r) / (2.0 * a)).max((-b + r) / (2.0 * a));
    (t, [p[0] + v[0] * t, p[1] + v[1] * t])
}

#[test]
fn catapult_release_and_landing_match_the_hand_computation() {
    let g = catapult();
    let cfg = swing(SWING);
    let p = g.predict(&cfg).unwrap();
    // Ball at (−L sin q, 0, H − L cos q), velocity L q' (−cos q, 0, sin q); the aperture axis is
    // (cos q, 0, −sin q), so the speed along it is −L q', largest where |q'| is: the exact
    // maximum of |q'| from the roots of the curve's velocity numerator (bezier-traj), an
    // independent computation.
    let curve = SWING.curve().unwrap();
    let peak = curve.max_abs_velocity();
    assert_relative_eq!(p.release.leave_time, peak.time, epsilon = 1e-9);
    let s = curve.state_at(peak.time);
    assert!(s.qd < 0.0);
    let q = s.q;
    let pos = [-L * q.sin(), 0.0, H - L * q.cos()];
    let speed = -L * s.qd;
    let vel = [speed * q.cos(), 0.0, -speed * q.sin()];
    assert_relative_eq!(p.release.speed_along_axis, speed, epsilon = 1e-9);
    for k in 0..3 {
        assert_relative_eq!(p.release.position[k], pos[k], epsilon = 1e-9);
        assert_relative_eq!(p.release.velocity[k], vel[k], epsilon = 1e-9);
        assert_relative_eq!(p.release.hand_velocity[k], vel[k], epsilon = 1e-9);
    }
    let (t, landing) = landing_by_hand(pos, vel, 9.81, 0.34);
    assert_relative_eq!(p.flight.time, t, epsilon = 1e-9);
    assert_relative_eq!(p.landing[0], landing[0], epsilon = 1e-9);
    assert_eq!(p.landing[1], 0.0);
    assert_eq!(p.flight.impact[2], 0.34);
    // Released upward, so the apex is above the release point.
    assert!(vel[2] > 0.0 && p.flight.apex[2] > pos[2]);
}

#[test]
fn the_two_readings_of_the_release_velocity() {
    // With the aperture axis tilted by β from the swing direction, the speed along it is
    // |v| cos β; the paper's reading keeps that component, the other keeps all of v.
    let beta: f64 = 0.3;
    let g = catapult_with(beta, ForwardModelConfig::default());
    let along = g.predict(&swing(SWING)).unwrap();
    let full = g
        .predict(&swing(SWING).with_release(ReleaseRule {
            velocity: ReleaseVelocity::HandVelocity,
        }))
        .unwrap();
    assert_eq!(along.release.leave_time, full.release.leave_time);
    assert_eq!(full.release.velocity, full.release.hand_velocity);
    let v = full.release.hand_velocity;
    let norm = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
    assert_relative_eq!(
        along.release.speed_along_axis,
        norm * beta.cos(),
        epsilon = 1e-12
    );
    let va = along.release.velocity;
    let norm_a = (va[0] * va[0] + va[1] * va[1] + va[2] * va[2]).sqrt();
    assert_relative_eq!(norm_a, norm * beta.cos(), epsilon = 1e-12);
    // The component is along the aperture axis.
    let a = along.release.aperture_axis;
    for k in 0..3 {
        assert_relative_eq!(va[k], norm_a * a[k], epsilon = 1e-12);
    }
    assert!(full.landing[0] != along.landing[0]);
}

#[test]
fn released_below_the_bin_height_the_ball_lands_on_the_way_down() {
    // The release is at z ≈ 0.56 m and the apex at ≈ 0.61 m; a bin opening at 0.58 m is
    // crossed twice, and the model takes the descending crossing.
    let cfg = ForwardModelConfig {
        bin_height: 0.58,
        ..Default::default()
    };
    let p = catapult_with(0.0, cfg).predict(&swing(SWING)).unwrap();
    assert!(p.release.position[2] < 0.58 && p.flight.apex[2] > 0.58);
    let (t, landing) = landing_by_hand(p.release.position, p.release.velocity, 9.81, 0.58);
    assert_relative_eq!(p.flight.time, t, epsilon = 1e-12);
    assert_relative_eq!(p.landing[0], landing[0], epsilon = 1e-12);
    assert!(p.flight.impact_velocity[2] < 0.0);
}

#[test]
fn a_ball_that_never_reaches_the_bin_height_is_a_typed_error() {
    let cfg = ForwardModelConfig {
        bin_height: 5.0,
        ..Default::default()
    };
    let e = catapult_with(0.0, cfg).predict(&swing(SWING)).unwrap_err();
    assert!(
        e.is_failed_throw(),
        "a ball that never comes down is the throw's failure"
    );
    match e {
        Error::NoLanding {
            release,
            apex_height,
            bin_height,
        } => {
            assert_eq!(bin_height, 5.0);
            assert!(apex_height < 5.0 && apex_height > release.position[2]);
        }
        other => panic!("{other:?}"),
    }
}

#[test]
fn a_hand_that_only_moves_backwards_gives_no_release() {
    // Swinging the other way, the hand moves against its aperture axis throughout.
    let back = ActiveCurve {
        start: -1.5,
        end: 0.5,
        p2: -1.2,
        p3: 0.2,
        ..SWING
    };
    for search in [
        PeakSearch::default(),
        PeakSearch::paper(Differentiation::Jacobian),
        PeakSearch::paper(Differentiation::Differencing),
    ] {
        let g = catapult_with(
            0.0,
            ForwardModelConfig {
                search,
                ..Default::default()
            },
        );
        match g.predict(&swing(back)) {
            Err(e @ Error::NoRelease { peak_speed }) => {
                assert!(peak_speed <= 0.0);
                assert!(e.is_failed_throw());
            }
            other => panic!("{search:?}: {other:?}"),
        }
    }
}

fn sampled(rate: f64, velocity: Differentiation) -> ForwardModel {
    catapult_with(
        0.0,
        ForwardModelConfig {
            search: PeakSearch::Sampled {
                control_rate_hz: rate,
                oversampling: 4,
                velocity,
            },
            ..Default::default()
        },
    )
}

#[test]
fn a_sampling_of_absurd_size_is_an_error_not_a_hang() {
    let cfg = swing(SWING);
    for rate in [1e12, 1e300] {
        let e = sampled(rate, Differentiation::Jacobian)
            .predict(&cfg)
            .unwrap_err();
        assert!(e.to_string().contains("MAX_SAMPLES"), "{rate}: {e}");
        let e = catapult().predict_with_trace(&cfg, rate).unwrap_err();
        assert!(e.to_string().contains("MAX_SAMPLES"), "{rate}: {e}");
    }
}

#[test]
fn the_papers_sampled_search_converges_to_the_refined_one() {
    let cfg = swing(SWING);
    let exact = catapult().predict(&cfg).unwrap();
    let mut last = f64::INFINITY;
    for rate in [25.0, 50.0, 100.0, 200.0, 400.0, 800.0] {
        let p = sampled(rate, Differentiation::Jacobian)
            .predict(&cfg)
            .unwrap();
        // The best sample is within half a sample spacing of the true peak …
        let dt = 1.0 / (4.0 * rate);
        assert!((p.release.leave_time - exact.release.leave_time).abs() <= 0.5 * dt + 1e-12);
        // … and never beats it.
        assert!(p.release.speed_along_axis <= exact.release.speed_along_axis + 1e-12);
        let err = (p.landing[0] - exact.landing[0]).abs();
        assert!(err <= last + 1e-12, "rate {rate}: {err} after {last}");
        last = err;
    }
    assert!(last < 1e-4, "{last}");
}

#[test]
fn differenced_velocities_agree_with_the_jacobian_as_sampling_gets_finer() {
    // Central differences of positions have an O(Δt²) error: halving Δt quarters the gap to
    // the analytic J(q) q' at the same samples.
    let cfg = swing(SWING);
    let mut gaps = Vec::new();
    for rate in [50.0, 100.0, 200.0, 400.0] {
        let jac = sampled(rate, Differentiation::Jacobian)
            .predict(&cfg)
            .unwrap();
        let dif = sampled(rate, Differentiation::Differencing)
            .predict(&cfg)
            .unwrap();
        assert_eq!(jac.release.leave_time, dif.release.leave_time);
        let (a, b) = (jac.release.hand_velocity, dif.release.hand_velocity);
        gaps.push(((a[0] - b[0]).powi(2) + (a[2] - b[2]).powi(2)).sqrt());
    }
    for w in gaps.windows(2) {
        let ratio = w[1] / w[0];
        assert!((0.2..0.3).contains(&ratio), "{gaps:?}");
    }
}

#[test]
fn hand_trace_samples_the_throw_and_peaks_at_the_release() {
    let g = catapult();
    let cfg = swing(SWING);
    let (p, trace) = g.predict_with_trace(&cfg, 1000.0).unwrap();
    let p = p.unwrap();
    assert_eq!(trace.len(), 801);
    assert_eq!(trace.time[800], 0.8);
    let best = trace
        .speed_along_axis
        .iter()
        .copied()
        .fold(f64::MIN, f64::max);
    assert!(best <= p.release.speed_along_axis + 1e-12);
    assert!(best > p.release.speed_along_axis - 1e-3);
    let mut csv = Vec::new();
    trace.write_csv(&mut csv).unwrap();
    let text = String::from_utf8(csv).unwrap();
    assert_eq!(text.lines().count(), 802);
    assert!(text.starts_with("time,x,y,z,vx,vy,vz,ax,ay,az,speed_along_axis\n"));
}

#[test]
fn predictions_and_configurations_round_trip_through_json() {
    let cfg = swing(SWING).with_release(ReleaseRule {
        velocity: ReleaseVelocity::HandVelocity,
    });
    let back = ThrowConfiguration::from_json(&cfg.to_json().unwrap()).unwrap();
    assert_eq!(back, cfg);
    let p = catapult().predict(&cfg).unwrap();
    let text = serde_json::to_string(&p).unwrap();
    assert_eq!(serde_json::from_str::<Prediction>(&text).unwrap(), p);
    let fm = ForwardModelConfig {
        search: PeakSearch::paper(Differentiation::Differencing),
        bin_height: 0.5,
        ..Default::default()
    };
    let text = serde_json::to_string(&fm).unwrap();
    assert_eq!(
        serde_json::from_str::<ForwardModelConfig>(&text).unwrap(),
        fm
    );
    // Defaults fill in omitted fields.
    let partial: ForwardModelConfig = serde_json::from_str(r#"{"bin_height": 0.2}"#).unwrap();
    assert_eq!(partial.gravity, 9.81);
    assert_eq!(partial.search, PeakSearch::Refined { grid_points: 12 });
}

#[test]
fn configuration_files_report_what_is_wrong() {
    let bad_role = r#"{"joints": [{"name": "swing", "aiming": 0.1, "fixed": 0.2}]}"#;
    let err = ThrowConfiguration::from_json(bad_role).unwrap_err();
    assert!(err.to_string().contains("exactly one of"), "{err}");
    let no_role = r#"{"joints": [{"name": "swing"}]}"#;
    assert!(ThrowConfiguration::from_json(no_role).is_err());
    let unknown = r#"{"joints": [{"name": "swing", "fixed": 0.0}], "speed": 3}"#;
    assert!(matches!(
        ThrowConfiguration::from_json(unknown),
        Err(Error::Json(_))
    ));
    let typo = r#"{"joints": [{"name": "swing", "active": {"start": 0, "end": 1, "t1": 0.2,
        "t2": 0.4, "p2": 0.2, "t3": 0.6, "p3": 0.8, "t4": 0.8, "durration": 1}}]}"#;
    assert!(ThrowConfiguration::from_json(typo).is_err());
    let missing = ThrowConfiguration::from_file("/nonexistent/throw.json").unwrap_err();
    assert!(matches!(missing, Error::Io { .. }));
}

#[test]
fn invalid_configurations_are_refused() {
    let only_held = vec![JointConfig {
        name: "swing".into(),
        role: JointRole::Fixed(0.3),
    }];
    assert!(matches!(
        ThrowConfiguration::new(only_held),
        Err(Error::NoActiveJoint)
    ));
    let backwards_time = ActiveCurve {
        t1: 0.9,
        t2: 0.1,
        t3: 0.05,
        t4: 0.02,
        ..SWING
    };
    let err = ThrowConfiguration::new(vec![JointConfig {
        name: "swing".into(),
        role: JointRole::Active(backwards_time),
    }])
    .unwrap_err();
    assert!(
        matches!(err, Error::Curve { ref joint, .. } if joint == "swing"),
        "{err}"
    );
    let nan = ActiveCurve {
        p2: f64::NAN,
        ..SWING
    };
    assert!(matches!(
        ThrowConfiguration::new(vec![JointConfig {
            name: "swing".into(),
            role: JointRole::Active(nan),
        }]),
        Err(Error::NonFinite { .. })
    ));
    let zero_duration = ActiveCurve {
        duration: 0.0,
        ..SWING
    };
    assert!(
        ThrowConfiguration::new(vec![JointConfig {
            name: "swing".into(),
            role: JointRole::Active(zero_duration),
        }])
        .is_err()
    );
}

#[test]
fn configurations_must_match_the_chain() {
    let g = catapult();
    let wrong_name = ThrowConfiguration::new(vec![JointConfig {
        name: "elbow".into(),
        role: JointRole::Active(SWING),
    }])
    .unwrap();
    assert!(matches!(
        g.predict(&wrong_name),
        Err(Error::JointMismatch { index: 0, .. })
    ));
    let too_many = ThrowConfiguration::new(vec![
        JointConfig {
            name: "swing".into(),
            role: JointRole::Active(SWING),
        },
        JointConfig {
            name: "extra".into(),
            role: JointRole::Fixed(0.0),
        },
    ])
    .unwrap();
    let e = g.predict(&too_many).unwrap_err();
    assert!(
        matches!(
            e,
            Error::JointCount {
                expected: 1,
                got: 2
            }
        ),
        "{e}"
    );
    assert!(
        !e.is_failed_throw(),
        "a wrong input is the caller's, not the throw's"
    );
}

#[test]
fn invalid_model_settings_are_refused() {
    let model = || {
        Model::from_urdf_str(&catapult_urdf(), "base", "arm")
            .unwrap()
            .with_tool(Pose::from_xyz_rpy([0.0, 0.0, -L], [0.0; 3]))
            .unwrap()
    };
    let cases = [
        ForwardModelConfig {
            gravity: 0.0,
            ..Default::default()
        },
        ForwardModelConfig {
            gravity: f64::NAN,
            ..Default::default()
        },
        ForwardModelConfig {
            bin_height: f64::INFINITY,
            ..Default::default()
        },
        ForwardModelConfig {
            aperture_axis: [0.0; 3],
            ..Default::default()
        },
        ForwardModelConfig {
            search: PeakSearch::Refined { grid_points: 1 },
            ..Default::default()
        },
        ForwardModelConfig {
            search: PeakSearch::Sampled {
                control_rate_hz: -100.0,
                oversampling: 4,
                velocity: Differentiation::Jacobian,
            },
            ..Default::default()
        },
        ForwardModelConfig {
            search: PeakSearch::Sampled {
                control_rate_hz: 100.0,
                oversampling: 0,
                velocity: Differentiation::Jacobian,
            },
            ..Default::default()
        },
    ];
    for c in cases {
        let err = ForwardModel::new(model(), c.clone()).unwrap_err();
        assert!(
            matches!(err, Error::InvalidSetting { .. } | Error::NonFinite { .. }),
            "{c:?}: {err}"
        );
    }
    let g = ForwardModel::new(model(), ForwardModelConfig::default()).unwrap();
    let cfg = swing(SWING);
    let mut d = g.make_data();
    assert!(matches!(
        g.hand_trace(&mut d, &cfg, 0.0),
        Err(Error::InvalidSetting { .. })
    ));
}

/// A two-joint arm: an aiming yaw, then the swing.
fn yaw_catapult() -> ForwardModel {
    let urdf = format!(
        r#"<robot name="yaw_catapult"><link name="base"/><link name="turret"/><link name="arm"/>
        <joint name="yaw" type="revolute"><parent link="base"/><child link="turret"/>
          <axis xyz="0 0 1"/><limit lower="-1" upper="1" velocity="1" effort="10"/></joint>
        <joint name="swing" type="revolute"><parent link="turret"/><child link="arm"/>
          <origin xyz="0 0 {H}"/><axis xyz="0 1 0"/>
          <limit lower="-2" upper="2" velocity="8" effort="10"/></joint></robot>"#
    );
    let model = Model::from_urdf_str(&urdf, "base", "arm")
        .unwrap()
        .with_tool(Pose::from_xyz_rpy([0.0, 0.0, -L], [0.0; 3]))
        .unwrap();
    ForwardModel::new(model, ForwardModelConfig::default()).unwrap()
}

fn yaw_config(yaw: f64, curve: ActiveCurve) -> ThrowConfiguration {
    ThrowConfiguration::new(vec![
        JointConfig {
            name: "yaw".into(),
            role: JointRole::Aiming(yaw),
        },
        JointConfig {
            name: "swing".into(),
            role: JointRole::Active(curve),
        },
    ])
    .unwrap()
}

#[test]
fn encoding_names_ranges_and_round_trip() {
    let g = yaw_catapult();
    let cfg = yaw_config(0.2, SWING);
    let enc = Encoding::new(g.model(), &cfg, &EncodingConfig::default()).unwrap();
    let names: Vec<&str> = enc.parameters().iter().map(|p| p.name.as_str()).collect();
    assert_eq!(
        names,
        [
            "yaw.angle",
            "swing.start",
            "swing.end",
            "swing.t1",
            "swing.t2",
            "swing.p2",
            "swing.t3",
            "swing.p3",
            "swing.t4",
            "swing.duration"
        ]
    );
    assert_eq!(enc.lower_bounds()[0], -1.0);
    assert_eq!(enc.upper_bounds()[1], 2.0);
    assert_eq!((enc.lower_bounds()[3], enc.upper_bounds()[3]), (0.02, 0.98));
    assert_eq!((enc.lower_bounds()[9], enc.upper_bounds()[9]), (0.3, 2.5));
    let x = enc.encode(&cfg).unwrap();
    assert_eq!(x, [0.2, 0.5, -1.5, 0.2, 0.4, 0.2, 0.6, -1.2, 0.8, 0.8]);
    assert_eq!(enc.decode(&x).unwrap(), cfg);
    // The constraint set: velocity, five time gaps, two shape constraints.
    let cnames: Vec<&str> = enc.constraints().iter().map(|c| c.name.as_str()).collect();
    assert_eq!(
        cnames,
        [
            "swing.velocity",
            "swing.gap_t0_t1",
            "swing.gap_t1_t2",
            "swing.gap_t2_t3",
            "swing.gap_t3_t4",
            "swing.gap_t4_t5",
            "swing.shape_p2_p3",
            "swing.shape_p3_p5"
        ]
    );
    let mut v = vec![0.0; cnames.len()];
    enc.constraint_values_into(&x, &mut v).unwrap();
    let vmax = SWING.curve().unwrap().max_abs_velocity().value;
    assert_eq!(v[0], vmax);
    for (a, b) in v[1..6].iter().zip([0.2, 0.2, 0.2, 0.2, 0.2]) {
        assert_relative_eq!(*a, b, epsilon = 1e-15);
    }
    // Sweep is negative (0.5 → −1.5): −(p3 − p2) = 1.4, −(end − p3) = 0.3.
    assert_relative_eq!(v[6], 1.4, epsilon = 1e-15);
    assert_relative_eq!(v[7], 0.3, epsilon = 1e-15);
    assert_eq!(enc.penalty(&x, &PenaltyWeights::default()).unwrap(), 0.0);
    assert!(enc.violations(&x).unwrap().is_empty());
    // The flat path and the configuration path give the same prediction, bit for bit.
    let mut d = g.make_data();
    let a = g.predict_encoded(&mut d, &enc, &x).unwrap();
    assert_eq!(a, g.predict(&cfg).unwrap());
}

#[test]
fn penalty_is_the_weighted_distance_outside_each_range() {
    // Eq. 10: p2 0.1 rad above the joint's upper limit (2.0), the duration 0.05 s below its
    // lower end (0.3), and t2/t3 out of order by 0.05.
    let g = yaw_catapult();
    let cfg = yaw_config(0.2, SWING);
    let enc = Encoding::new(g.model(), &cfg, &EncodingConfig::default()).unwrap();
    let mut x = enc.encode(&cfg).unwrap();
    x[5] = 2.1; // swing.p2: sweep is negative, so p3 − p2 stays "forward"
    x[9] = 0.25; // swing.duration
    let w = PenaltyWeights {
        position: 2.0,
        duration: 3.0,
        velocity: 0.5,
        time_order: 7.0,
        ..Default::default()
    };
    // The velocity limit (8 rad/s) is exceeded at this duration; compute its excess
    // independently from the curve.
    let curve = JointCurve::new(
        [0.0, 0.2, 0.4, 0.6, 0.8, 1.0],
        [0.5, 0.5, 2.1, -1.2, -1.5, -1.5],
    )
    .unwrap()
    .with_time_scale(0.25)
    .unwrap();
    let excess = curve.max_abs_velocity().value - 8.0;
    assert!(excess > 0.0);
    let expected = 2.0 * 0.1 + 3.0 * 0.05 + 0.5 * excess;
    assert_relative_eq!(enc.penalty(&x, &w).unwrap(), expected, epsilon = 1e-12);
    let names: Vec<String> = enc
        .violations(&x)
        .unwrap()
        .into_iter()
        .map(|v| v.name)
        .collect();
    assert_eq!(names, ["swing.p2", "swing.duration", "swing.velocity"]);
    // Out-of-order times: t3 = 0.35 < t2 = 0.4 (gap −0.05, 0.07 below the minimum).
    let mut y = enc.encode(&cfg).unwrap();
    y[6] = 0.35;
    let p = enc.penalty(&y, &w).unwrap();
    assert_relative_eq!(p, 7.0 * (0.02 + 0.05), epsilon = 1e-12);
    // Times so far out of order that t(u) is not invertible: no velocity (+∞ as a constraint
    // value), a finite penalty from the gaps, and decode refuses the curve.
    let mut z = enc.encode(&cfg).unwrap();
    (z[3], z[4], z[6], z[8]) = (0.9, 0.1, 0.05, 0.02); // t1, t2, t3, t4
    let mut values = vec![0.0; enc.constraints().len()];
    enc.constraint_values_into(&z, &mut values).unwrap();
    assert_eq!(values[0], f64::INFINITY);
    // Gaps −0.8, −0.05, −0.03 are 0.82, 0.07 and 0.05 below the minimum of 0.02.
    assert_relative_eq!(enc.penalty(&z, &w).unwrap(), 7.0 * 0.94, epsilon = 1e-12);
    assert!(matches!(enc.decode(&z), Err(Error::Curve { .. })));
    let mut d = g.make_data();
    assert!(matches!(
        g.predict_encoded(&mut d, &enc, &z),
        Err(Error::Curve { .. })
    ));
}

#[test]
fn encoding_errors() {
    let g = yaw_catapult();
    let cfg = yaw_config(0.2, SWING);
    let enc = Encoding::new(g.model(), &cfg, &EncodingConfig::default()).unwrap();
    assert!(matches!(
        enc.decode(&[0.0; 3]),
        Err(Error::DimensionMismatch {
            expected: 10,
            got: 3,
            ..
        })
    ));
    let mut x = enc.encode(&cfg).unwrap();
    x[2] = f64::NAN;
    assert!(matches!(enc.decode(&x), Err(Error::NonFinite { .. })));
    assert!(enc.penalty(&x, &PenaltyWeights::default()).is_err());
    // Roles must match the template's.
    let fixed_yaw = ThrowConfiguration::new(vec![
        JointConfig {
            name: "yaw".into(),
            role: JointRole::Fixed(0.2),
        },
        JointConfig {
            name: "swing".into(),
            role: JointRole::Active(SWING),
        },
    ])
    .unwrap();
    assert!(matches!(
        enc.encode(&fixed_yaw),
        Err(Error::RoleMismatch {
            expected: "aiming",
            got: "fixed",
            ..
        })
    ));
    // A template for another robot.
    assert!(matches!(
        Encoding::new(catapult().model(), &cfg, &EncodingConfig::default()),
        Err(Error::JointCount { .. })
    ));
    let bad = EncodingConfig {
        duration: [1.0, 0.5],
        ..Default::default()
    };
    assert!(matches!(
        Encoding::new(g.model(), &cfg, &bad),
        Err(Error::InvalidSetting { .. })
    ));
    // Forward data made for another model.
    let x = enc.encode(&cfg).unwrap();
    let mut other = catapult().make_data();
    assert!(matches!(
        g.predict_encoded(&mut other, &enc, &x),
        Err(Error::DimensionMismatch { .. })
    ));
}

#[test]
fn turning_the_base_yaw_turns_the_landing_point() {
    let g = yaw_catapult();
    let p0 = g.predict(&yaw_config(0.0, SWING)).unwrap().landing;
    for theta in [-0.9, -0.3, 0.1, 0.7] {
        let p = g.predict(&yaw_config(theta, SWING)).unwrap().landing;
        let (s, c) = f64::sin_cos(theta);
        assert_relative_eq!(p[0], c * p0[0] - s * p0[1], epsilon = 1e-12);
        assert_relative_eq!(p[1], s * p0[0] + c * p0[1], epsilon = 1e-12);
    }
}

#[test]
fn public_types_cross_threads() {
    fn assert_send_sync<T: Send + Sync>() {}
    assert_send_sync::<ForwardModel>();
    assert_send_sync::<ForwardData>();
    assert_send_sync::<ThrowConfiguration>();
    assert_send_sync::<Encoding>();
    assert_send_sync::<Prediction>();
    assert_send_sync::<Error>();
}

#[test]
fn an_aperture_axis_of_huge_or_tiny_numbers_is_its_direction() {
    let default = ForwardModelConfig::default().aperture_axis;
    let predict = |axis: [f64; 3]| {
        let fm = catapult_with(
            0.0,
            ForwardModelConfig {
                aperture_axis: axis,
                ..Default::default()
            },
        );
        fm.predict(&swing(SWING)).unwrap()
    };
    let plain = predict(default);
    // (An axis shorter than 1e-9 is refused as no axis: `invalid_model_settings_are_refused`.)
    for scale in [1e200, 1e300, 1e-6] {
        let scaled = default.map(|v| v * scale);
        let p = predict(scaled);
        assert_eq!(p.landing, plain.landing, "axis scaled by {scale}");
        assert_eq!(p.release.aperture_axis, plain.release.aperture_axis);
    }
}
