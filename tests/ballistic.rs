//! The forward model on the shipped robot: the source configuration, symmetry, smoothness of
//! `g(c)` in every parameter, and finiteness over the whole parameter box.

use ballistic_fwd::{
    ConstraintKind, Differentiation, Encoding, EncodingConfig, Error, ForwardModel,
    ForwardModelConfig, JointRole, PeakSearch, PenaltyWeights, ThrowConfiguration,
};
use kinematics::Urdf;
use proptest::prelude::*;

use crate::repo;

/// The shipped robot's throwing chain with the tool frame at the ball's centre
/// (robots/README.md).
pub(crate) fn throwbot() -> kinematics::Model {
    Urdf::from_file(repo("robots/throwbot.urdf"))
        .unwrap()
        .chain("base_link", "ball")
        .unwrap()
}

pub(crate) fn source() -> ThrowConfiguration {
    ThrowConfiguration::from_file(repo("robots/throwbot_source.json")).unwrap()
}

fn model(search: PeakSearch) -> ForwardModel {
    let config = ForwardModelConfig {
        search,
        ..Default::default()
    };
    ForwardModel::new(throwbot(), config).unwrap()
}

#[test]
fn source_configuration_throws_about_two_metres_straight_ahead() {
    let cfg = source();
    let g = model(PeakSearch::default());
    let p = g.predict(&cfg).unwrap();
    // §7.3: "approximately 2 m straight to the front".
    assert!((p.landing[0] - 2.0).abs() < 0.01, "{:?}", p.landing);
    assert!(p.landing[1].abs() < 0.01, "{:?}", p.landing);
    // At least three active joints; aiming by held joints including the torso's rotation.
    let active = cfg
        .joints()
        .iter()
        .filter(|j| matches!(j.role, JointRole::Active(_)))
        .count();
    assert!(active >= 3);
    let aiming: Vec<&str> = cfg
        .joints()
        .iter()
        .filter(|j| matches!(j.role, JointRole::Aiming(_)))
        .map(|j| j.name.as_str())
        .collect();
    assert!(aiming.contains(&"torso_yaw"), "{aiming:?}");
    // Feasible: every parameter and constraint (limits, velocity limits, shape) in range.
    let enc = Encoding::new(g.model(), &cfg, &EncodingConfig::default()).unwrap();
    let x = enc.encode(&cfg).unwrap();
    assert_eq!(enc.violations(&x).unwrap(), []);
    assert_eq!(enc.penalty(&x, &PenaltyWeights::default()).unwrap(), 0.0);
    // A throw, not a drop: released forward and upward, above the bin.
    assert!(p.release.velocity[0] > 0.0 && p.release.velocity[2] > 0.0);
    assert!(p.release.position[2] > 0.34 && p.flight.apex[2] > p.release.position[2]);
}

#[test]
fn the_papers_search_agrees_with_the_refined_one_on_the_source_throw() {
    let cfg = source();
    let exact = model(PeakSearch::default()).predict(&cfg).unwrap();
    for velocity in [Differentiation::Jacobian, Differentiation::Differencing] {
        let p = model(PeakSearch::paper(velocity)).predict(&cfg).unwrap();
        // Within half a sample (1/800 s) of the peak, the landing moves by millimetres.
        assert!((p.release.leave_time - exact.release.leave_time).abs() <= 1.0 / 800.0 + 1e-12);
        let d = (p.landing[0] - exact.landing[0]).hypot(p.landing[1] - exact.landing[1]);
        assert!(d < 5e-3, "{velocity:?}: {d} m");
    }
}

#[test]
fn turning_the_torso_yaw_turns_the_landing_point_about_z() {
    // torso_yaw turns about the world z axis through the origin (robots/README.md): the whole
    // throw, and so its landing point, turns with it.
    let g = model(PeakSearch::default());
    let cfg = source();
    let enc = Encoding::new(g.model(), &cfg, &EncodingConfig::default()).unwrap();
    let x0 = enc.encode(&cfg).unwrap();
    let k = enc
        .parameters()
        .iter()
        .position(|p| p.name == "torso_yaw.angle")
        .unwrap();
    let mut d = g.make_data();
    let p0 = g.predict_encoded(&mut d, &enc, &x0).unwrap().landing;
    for theta in [-1.2, -0.4, 0.05, 0.3, 1.0] {
        let mut x = x0.clone();
        x[k] += theta;
        let p = g.predict_encoded(&mut d, &enc, &x).unwrap().landing;
        let (s, c) = f64::sin_cos(theta);
        let (ex, ey) = (c * p0[0] - s * p0[1], s * p0[0] + c * p0[1]);
        assert!(
            (p[0] - ex).abs() < 1e-9 && (p[1] - ey).abs() < 1e-9,
            "θ = {theta}: {p:?} vs ({ex}, {ey})"
        );
    }
}

#[test]
fn landing_is_smooth_in_every_parameter() {
    // With the refined search, g(c) is differentiable: central differences D(h) of the landing
    // converge as h halves (their error is O(h²), so successive differences shrink ~4x), and the
    // landing moves continuously (|g(x + h) − g(x)| → 0).
    let g = model(PeakSearch::default());
    let cfg = source();
    let enc = Encoding::new(g.model(), &cfg, &EncodingConfig::default()).unwrap();
    let x0 = enc.encode(&cfg).unwrap();
    let mut d = g.make_data();
    let mut land = |x: &[f64]| g.predict_encoded(&mut d, &enc, x).unwrap().landing;
    let base = land(&x0);
    for (i, p) in enc.parameters().iter().enumerate() {
        let mut diffs = Vec::new();
        for h in [4e-3, 2e-3, 1e-3, 5e-4] {
            let (mut a, mut b) = (x0.clone(), x0.clone());
            a[i] += h;
            b[i] -= h;
            let (ga, gb) = (land(&a), land(&b));
            let step = (ga[0] - base[0]).hypot(ga[1] - base[1]);
            assert!(
                step < 50.0 * h,
                "{}: jump of {step} m for a step of {h}",
                p.name
            );
            diffs.push([(ga[0] - gb[0]) / (2.0 * h), (ga[1] - gb[1]) / (2.0 * h)]);
        }
        let change =
            |k: usize| (diffs[k + 1][0] - diffs[k][0]).hypot(diffs[k + 1][1] - diffs[k][1]);
        let scale = 1.0 + diffs[3][0].hypot(diffs[3][1]);
        for k in 0..2 {
            // Ratio ≈ 1/4 when converging at second order; allow rounding noise (≈1e-12 m
            // over h ≥ 5e-4) as an absolute floor.
            assert!(
                change(k + 1) <= 0.35 * change(k) + 1e-7 * scale,
                "{}: differences {diffs:?}",
                p.name
            );
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    /// Anywhere in the parameter box, the forward model gives a finite prediction or a typed
    /// error, never a NaN or a panic.
    #[test]
    fn every_configuration_in_the_box_gives_a_finite_prediction_or_a_typed_error(
        w in prop::collection::vec(0.0..=1.0f64, 38),
    ) {
        let g = model(PeakSearch::default());
        let cfg = source();
        let enc = Encoding::new(g.model(), &cfg, &EncodingConfig::default()).unwrap();
        prop_assert_eq!(enc.len(), 38);
        let x: Vec<f64> = enc
            .parameters()
            .iter()
            .zip(&w)
            .map(|(p, w)| p.lower + w * (p.upper - p.lower))
            .collect();
        prop_assert!(enc.penalty(&x, &PenaltyWeights::default()).unwrap().is_finite());
        let mut d = g.make_data();
        match g.predict_encoded(&mut d, &enc, &x) {
            Ok(p) => {
                let r = p.release;
                let all = r.position.iter().chain(&r.velocity).chain(&p.flight.apex)
                    .chain(&p.flight.impact).chain(&p.landing).chain([&r.leave_time, &p.flight.time]);
                for v in all {
                    prop_assert!(v.is_finite(), "{:?}", p);
                }
                prop_assert!(r.speed_along_axis > 0.0 && p.flight.time >= 0.0);
                // The same x through decode and predict gives the same answer.
                let c = enc.decode(&x).unwrap();
                prop_assert_eq!(g.predict(&c).unwrap(), p);
            }
            Err(Error::Curve { .. } | Error::NoRelease { .. } | Error::NoLanding { .. }) => {}
            Err(e) => prop_assert!(false, "unexpected error {e}"),
        }
    }

    /// The refined search never misses a higher peak than dense sampling finds (4 kHz, the
    /// best sample) on plausible throws (control times ordered, joint speeds at most 1.5× their
    /// limits): its grid brackets every local maximum of the aperture speed, including one next
    /// to a joint's end, where s' jumps. (Far beyond the limits, a spike of the speed narrower
    /// than the grid can be missed; such configurations are heavily penalised anyway.)
    #[test]
    fn refined_release_is_at_least_the_densely_sampled_peak(
        w in prop::collection::vec(0.0..=1.0f64, 38),
    ) {
        let refined = model(PeakSearch::default());
        let dense = model(PeakSearch::Sampled {
            control_rate_hz: 1000.0,
            oversampling: 4,
            velocity: Differentiation::Jacobian,
        });
        let cfg = source();
        let enc = Encoding::new(refined.model(), &cfg, &EncodingConfig::default()).unwrap();
        let x0 = enc.encode(&cfg).unwrap();
        let x: Vec<f64> = enc
            .parameters()
            .iter()
            .zip(&w)
            .zip(&x0)
            .map(|((p, w), x)| (x + 0.2 * (w - 0.5) * (p.upper - p.lower)).clamp(p.lower, p.upper))
            .collect();
        let mut values = vec![0.0; enc.constraints().len()];
        enc.constraint_values_into(&x, &mut values).unwrap();
        let plausible = enc.constraints().iter().zip(&values).all(|(c, &v)| match c.kind {
            ConstraintKind::Velocity => v <= 1.5 * c.upper,
            ConstraintKind::TimeOrder => v >= c.lower,
            _ => true,
        });
        prop_assume!(plausible);
        let (mut a, mut b) = (refined.make_data(), dense.make_data());
        if let (Ok(r), Ok(d)) = (refined.predict_encoded(&mut a, &enc, &x), dense.predict_encoded(&mut b, &enc, &x)) {
            prop_assert!(
                r.release.speed_along_axis >= d.release.speed_along_axis - 1e-9,
                "refined {} at {} s < sampled {} at {} s",
                r.release.speed_along_axis, r.release.leave_time, d.release.speed_along_axis, d.release.leave_time
            );
        }
    }
}
