//! The effect catalogue on the shipped robot: each effect at a plausible size moves the source
//! throw's landing smoothly (central differences converge at second order in every effect
//! parameter), and the sensitivities agree with finer differences.

use ballistic_fwd::{
    EFFECT_NAMES, Effect, Encoding, EncodingConfig, ForwardModel, ForwardModelConfig,
};

use crate::ballistic::{source, throwbot};

/// The joints that per-joint effects of the tests apply to.
const JOINTS: [&str; 2] = ["r_elbow", "r_shoulder_pitch"];

fn with(effects: Vec<Effect>) -> ForwardModel {
    let config = ForwardModelConfig {
        effects,
        ..Default::default()
    };
    ForwardModel::new(throwbot(), config).unwrap()
}

#[test]
fn each_effect_at_a_plausible_size_moves_the_landing() {
    let paper = with(vec![]).predict(&source()).unwrap().landing;
    for name in EFFECT_NAMES {
        let e = Effect::typical(name, &JOINTS).unwrap();
        let p = with(vec![e]).predict(&source()).unwrap().landing;
        let moved = (p[0] - paper[0]).hypot(p[1] - paper[1]);
        println!("{name}: {moved:.4} m");
        // A few centimetres to a few decimetres: the size of the paper's 0.39 m gap.
        assert!(moved > 0.005 && moved < 0.6, "{name}: {moved} m");
    }
}

/// Central differences of the landing in parameter `k` at steps `h`, `h/2`, `h/4` (forward
/// differences at a lower bound): with a smooth landing their differences shrink fourfold.
fn converges(g: &ForwardModel, k: usize) -> Result<(), String> {
    let mut data = g.make_data();
    let throw = g.prepare(&mut data, &source()).unwrap();
    let mut fx = g.effects().clone();
    let p = fx.parameters()[k].clone();
    let v = fx.values()[k];
    let mut at = |x: f64| {
        fx.set_value(k, x).unwrap();
        let l = g.predict_prepared(&mut data, &throw, &fx).unwrap().landing;
        fx.set_value(k, v).unwrap();
        l
    };
    let f0 = at(v);
    let mut d = |h: f64| -> [f64; 2] {
        if v - h < p.lower {
            let (a, b) = (at(v + h), at(v + 2.0 * h));
            std::array::from_fn(|i| (-3.0 * f0[i] + 4.0 * a[i] - b[i]) / (2.0 * h))
        } else {
            let (a, b) = (at(v + h), at(v - h));
            std::array::from_fn(|i| (a[i] - b[i]) / (2.0 * h))
        }
    };
    let h = 0.2 * p.typical;
    let (d1, d2, d4) = (d(h), d(h / 2.0), d(h / 4.0));
    for i in 0..2 {
        let (e1, e2) = ((d1[i] - d2[i]).abs(), (d2[i] - d4[i]).abs());
        let scale = d4[i].abs().max(1e-3);
        // Either already converged to 1e-7, or the error falls by at least 3 per halving.
        if e2 > 1e-7 * scale && e2 > e1 / 3.0 {
            return Err(format!(
                "{}: {} errors {e1:e} → {e2:e} (derivative {})",
                p.name,
                ["x", "y"][i],
                d4[i]
            ));
        }
    }
    Ok(())
}

#[test]
fn the_landing_is_smooth_in_every_effect_parameter() {
    for name in EFFECT_NAMES {
        let mut e = Effect::typical(name, &JOINTS).unwrap();
        if let Effect::Drag(d) = &mut e {
            d.magnus_coefficient = 0.8;
        }
        let mut list = vec![e];
        if name == "drag" {
            // Spin for the Magnus force to act on.
            list.push(Effect::typical("finger_slip", &JOINTS).unwrap());
        }
        let g = with(list);
        for k in 0..g.effects().parameters().len() {
            converges(&g, k).unwrap();
        }
    }
    // At zero size too (one-sided at τ = 0 and the other lower bounds).
    let mut zero = with(vec![Effect::typical("tracking_lag", &JOINTS).unwrap()]);
    let mut fx = zero.effects().clone();
    fx.set_values(&[0.0, 0.0]).unwrap();
    zero = zero.with_effects(fx).unwrap();
    for k in 0..2 {
        converges(&zero, k).unwrap();
    }
}

#[test]
fn sensitivities_agree_with_finer_differences() {
    let list = ["tracking_lag", "release_delay", "ball_offset", "drag"]
        .iter()
        .map(|n| Effect::typical(n, &JOINTS).unwrap())
        .collect();
    let g = with(list);
    let cfg = source();
    let enc = Encoding::new(g.model(), &cfg, &EncodingConfig::default()).unwrap();
    let x = enc.encode(&cfg).unwrap();
    let mut data = g.make_data();
    let s = g.sensitivities(&mut data, &enc, &x).unwrap();
    assert_eq!(s.landing, g.predict(&cfg).unwrap().landing);
    assert_eq!(s.effects.len(), g.effects().parameters().len());
    assert_eq!(s.configuration.len(), enc.len());
    // Release time: Richardson extrapolation of central differences with the release delay as
    // the handle (∂landing/∂delay is ∂landing/∂t by definition).
    let k = g
        .effects()
        .parameters()
        .iter()
        .position(|p| p.name == "release_delay.delay")
        .unwrap();
    for i in 0..2 {
        approx::assert_relative_eq!(s.release_time[i], s.effects[k][i], max_relative = 1e-6);
    }
    // Configuration: central differences at 10× the step, extrapolated.
    let mut xs = x.clone();
    for (j, d) in s.configuration.iter().enumerate() {
        let h = 1e-5 * x[j].abs().max(1.0);
        let mut at = |dx: f64| {
            xs[j] = x[j] + dx;
            let l = g.predict_encoded(&mut data, &enc, &xs).unwrap().landing;
            xs[j] = x[j];
            l
        };
        let (a, b, c, e) = (at(h), at(-h), at(h / 2.0), at(-h / 2.0));
        for i in 0..2 {
            let d1 = (a[i] - b[i]) / (2.0 * h);
            let d2 = (c[i] - e[i]) / h;
            let reference = (4.0 * d2 - d1) / 3.0;
            approx::assert_relative_eq!(d[i], reference, max_relative = 1e-4, epsilon = 1e-6);
        }
    }
}

#[test]
fn every_example_effect_file_applies_to_the_shipped_robot() {
    let paper = with(vec![]).predict(&source()).unwrap().landing;
    let dir = crate::repo("robots/effects");
    let mut names = std::collections::BTreeSet::new();
    for entry in std::fs::read_dir(dir).unwrap() {
        let path = entry.unwrap().path();
        let list = ballistic_fwd::read_effects(&path).unwrap();
        names.extend(list.iter().map(|e| e.name()));
        let p = with(list).predict(&source()).unwrap().landing;
        let moved = (p[0] - paper[0]).hypot(p[1] - paper[1]);
        assert!(moved > 0.005, "{}: {moved} m", path.display());
    }
    // One file per catalogue effect at least.
    assert_eq!(
        names.into_iter().collect::<Vec<_>>().len(),
        EFFECT_NAMES.len()
    );
}
