//! Property tests of the Bézier curve invariants (Eq. 1-4).

#![allow(clippy::unwrap_used, clippy::expect_used)] // test code: a failed unwrap is a failed test

use bezier_traj::{JointCurve, PHASE_TOLERANCE};
use proptest::prelude::*;

/// Random valid curves: increasing control times (which make `t(u)` monotone), positions in
/// [-3, 3], time scale in [0.3, 3].
fn curve() -> impl Strategy<Value = JointCurve> {
    (
        0.0..1.0f64,
        prop::array::uniform5(0.02..1.0f64),
        -3.0..3.0f64,
        -3.0..3.0f64,
        -3.0..3.0f64,
        -3.0..3.0f64,
        0.3..3.0f64,
    )
        .prop_map(|(t0, gaps, a, b, c, d, s)| {
            let mut t = [t0; 6];
            for i in 0..5 {
                t[i + 1] = t[i] + gaps[i];
            }
            JointCurve::zero_end_velocity(t, a, b, c, d)
                .unwrap()
                .with_time_scale(s)
                .unwrap()
        })
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(256))]

    #[test]
    fn end_points_hit_and_end_velocity_zero(c in curve()) {
        let p = c.control_positions();
        let a = c.state_at(c.start_time());
        let b = c.state_at(c.end_time());
        prop_assert!((a.q - p[0]).abs() < 1e-12);
        prop_assert!((b.q - p[5]).abs() < 1e-12);
        prop_assert!(a.qd.abs() < 1e-12 && b.qd.abs() < 1e-12);
        prop_assert_eq!(c.point_at_phase(0.0).0, c.start_time());
    }

    #[test]
    fn convex_hull_bounds_the_curve(c in curve(), u in 0.0..=1.0f64) {
        let (lo, hi) = c.hull_bounds();
        let (rlo, rhi) = c.position_range();
        let q = c.point_at_phase(u).1;
        prop_assert!(q >= lo - 1e-12 && q <= hi + 1e-12);
        prop_assert!(q >= rlo - 1e-9 && q <= rhi + 1e-9);
        prop_assert!(rlo >= lo - 1e-12 && rhi <= hi + 1e-12);
    }

    #[test]
    fn time_is_monotone_in_phase(c in curve(), u in 0.0..0.999f64) {
        let (ta, _) = c.point_at_phase(u);
        let (tb, _) = c.point_at_phase(u + 1e-3);
        prop_assert!(tb > ta);
    }

    #[test]
    fn time_inversion_round_trips(c in curve(), u in 0.0..=1.0f64) {
        let (t, _) = c.point_at_phase(u);
        let back = c.phase_at(t);
        // The inversion is exact to the tolerance in u (rounding of t(u) itself adds ~1e-16/t').
        prop_assert!((back - u).abs() <= PHASE_TOLERANCE, "u {} -> t {} -> u {}", u, t, back);
        // In time, the error is at most the tolerance in u times dt/du ≤ 5·(t₅ − t₀)
        // (a bound of 1e-12 s alone failed for dt/du ≈ 12 s; the regression file keeps the case).
        let slope_bound = 5.0 * (c.end_time() - c.start_time());
        prop_assert!((c.point_at_phase(back).0 - t).abs() < PHASE_TOLERANCE * slope_bound + 1e-14);
    }

    #[test]
    fn derivatives_match_central_differences(c in curve(), w in 0.05..0.95f64) {
        let t = c.start_time() + w * (c.end_time() - c.start_time());
        let h = 1e-5 * (c.end_time() - c.start_time());
        let (a, m, b) = (c.state_at(t - h), c.state_at(t), c.state_at(t + h));
        let fd_v = (b.q - a.q) / (2.0 * h);
        let fd_a = (b.qd - a.qd) / (2.0 * h);
        let scale_v = 1.0 + c.max_abs_velocity().value;
        let scale_a = 1.0 + c.max_abs_acceleration().value;
        prop_assert!((fd_v - m.qd).abs() < 1e-6 * scale_v, "v {} vs {}", m.qd, fd_v);
        prop_assert!((fd_a - m.qdd).abs() < 1e-4 * scale_a, "a {} vs {}", m.qdd, fd_a);
    }

    #[test]
    fn exact_maxima_bound_every_sample(c in curve(), u in 0.0..=1.0f64) {
        let s = c.state_at_phase(u);
        prop_assert!(s.qd.abs() <= c.max_abs_velocity().value * (1.0 + 1e-9) + 1e-12);
        prop_assert!(s.qdd.abs() <= c.max_abs_acceleration().value * (1.0 + 1e-9) + 1e-12);
    }
}

/// Control values beyond a million (s, rad or m) are refused with their name and value: no robot
/// moves that far or that long, and the curve's polynomials would overflow (a start of -1e308
/// once sampled to non-finite positions). Scaling time past it is refused too.
#[test]
fn absurd_control_values_are_refused() {
    use bezier_traj::{Error, JointCurve, MAX_CONTROL_VALUE};
    let t = [0.0, 0.2, 0.4, 0.6, 0.8, 1.0];
    for (p2, start) in [(1e307, 0.5), (0.7, -1e308), (MAX_CONTROL_VALUE * 1.01, 0.0)] {
        let e = JointCurve::new(t, [start, start, p2, 0.2, -1.0, -1.0]).unwrap_err();
        assert!(matches!(e, Error::TooLarge { .. }), "{e}");
    }
    let mut far = t;
    far[5] = 2e6;
    assert!(matches!(
        JointCurve::new(far, [0.0; 6]),
        Err(Error::TooLarge { .. })
    ));
    let c = JointCurve::new(t, [0.0, 0.0, 0.3, 0.2, 0.1, 0.1]).unwrap();
    assert!(matches!(
        c.clone().with_time_scale(1e7),
        Err(Error::TooLarge { .. })
    ));
    assert!(c.with_time_scale(1e5).is_ok());
}
