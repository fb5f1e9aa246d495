//! Gradient checks, RPROP invariants and variants, normalisation, persistence, errors.

#![allow(clippy::unwrap_used, clippy::expect_used)] // test code: a failed unwrap is a failed test

use proptest::prelude::*;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rprop_mlp::*;

fn data_2x2(k: usize, seed: u64) -> Dataset {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let inputs: Vec<f64> = (0..2 * k)
        .map(|_| rand::Rng::random_range(&mut rng, -1.0..1.0))
        .collect();
    // A smooth map, bounded inside (-1, 1).
    let targets = inputs
        .chunks(2)
        .flat_map(|x| [0.6 * (x[0] + 0.3 * x[1]).sin(), 0.5 * x[0] * x[1]])
        .collect();
    Dataset::new(2, 2, inputs, targets).unwrap()
}

fn fd_gradient(net: &Mlp, data: &Dataset) -> Vec<f64> {
    let mut ws = net.make_data();
    let mut scratch = vec![0.0; net.weights().len()];
    let h = 1e-6;
    (0..net.weights().len())
        .map(|i| {
            let mut a = net.clone();
            a.weights_mut()[i] += h;
            let mut b = net.clone();
            b.weights_mut()[i] -= h;
            let ea = a.mse_and_gradient(&mut ws, data, &mut scratch).unwrap();
            let eb = b.mse_and_gradient(&mut ws, data, &mut scratch).unwrap();
            (ea - eb) / (2.0 * h)
        })
        .collect()
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(48))]

    #[test]
    fn gradient_matches_central_differences(seed in 0u64..1000, linear in any::<bool>(), s in 0.3..1.5f64) {
        let out = if linear { OutputActivation::Linear } else { OutputActivation::Tanh };
        for layers in [&[2usize, 5, 2][..], &[2, 4, 3, 2][..]] {
            let mut net = Mlp::new(layers, out).unwrap().with_steepness(s).unwrap();
            net.init_uniform(0.8, &mut ChaCha8Rng::seed_from_u64(seed)).unwrap();
            let data = data_2x2(9, seed + 1);
            let mut ws = net.make_data();
            let mut g = vec![0.0; net.weights().len()];
            net.mse_and_gradient(&mut ws, &data, &mut g).unwrap();
            let fd = fd_gradient(&net, &data);
            for (a, b) in g.iter().zip(&fd) {
                prop_assert!((a - b).abs() < 1e-7 * (1.0 + b.abs()), "{} vs {}", a, b);
            }
        }
    }

    #[test]
    fn batched_gradient_matches_per_sample_sums_and_central_differences(
        seed in 0u64..1000,
        linear in any::<bool>(),
        s in 0.3..1.5f64,
    ) {
        // k ≥ BATCH_MIN takes the batched (matrix-product) path. The full MSE is the
        // size-weighted mean of the MSEs of chunks below BATCH_MIN (per-sample path), and so is
        // its gradient.
        let out = if linear { OutputActivation::Linear } else { OutputActivation::Tanh };
        let k = 3 * BATCH_MIN + 17;
        for layers in [&[2usize, 5, 2][..], &[2, 7, 4, 2][..]] {
            let mut net = Mlp::new(layers, out).unwrap().with_steepness(s).unwrap();
            net.init_uniform(0.8, &mut ChaCha8Rng::seed_from_u64(seed)).unwrap();
            let data = data_2x2(k, seed + 1);
            let mut ws = net.make_data();
            let mut g = vec![0.0; net.weights().len()];
            let e = net.mse_and_gradient(&mut ws, &data, &mut g).unwrap();
            let (mut e_sum, mut g_sum) = (0.0, vec![0.0; g.len()]);
            let mut gc = vec![0.0; g.len()];
            let size = BATCH_MIN - 1;
            for c in 0..k.div_ceil(size) {
                let chunk = data.filter(|i| i / size == c);
                let w = chunk.len() as f64 / k as f64;
                e_sum += w * net.mse_and_gradient(&mut ws, &chunk, &mut gc).unwrap();
                for (a, b) in g_sum.iter_mut().zip(&gc) {
                    *a += w * b;
                }
            }
            prop_assert!((e - e_sum).abs() < 1e-13 * e_sum, "{} vs {}", e, e_sum);
            for (a, b) in g.iter().zip(&g_sum) {
                prop_assert!((a - b).abs() < 1e-12 * (1e-3 + b.abs()), "{} vs {}", a, b);
            }
            let fd = fd_gradient(&net, &data);
            for (a, b) in g.iter().zip(&fd) {
                prop_assert!((a - b).abs() < 1e-7 * (1.0 + b.abs()), "{} vs {}", a, b);
            }
        }
    }

    #[test]
    fn steps_stay_within_bounds(seed in 0u64..1000, variant in 0usize..4) {
        let variant = [Variant::RpropPlus, Variant::RpropMinus, Variant::IRpropPlus, Variant::IRpropMinus][variant];
        let config = RpropConfig { variant, delta_max: 2.0, delta_min: 1e-4, ..Default::default() };
        let mut net = Mlp::new(&[2, 5, 2], OutputActivation::Tanh).unwrap();
        net.init_uniform(0.1, &mut ChaCha8Rng::seed_from_u64(seed)).unwrap();
        let data = data_2x2(17, seed);
        let mut t = Rprop::new(&config, &net).unwrap();
        let mut ws = net.make_data();
        for _ in 0..60 {
            t.step(&mut net, &mut ws, &data).unwrap();
            prop_assert!(t.steps().iter().all(|&d| (1e-4..=2.0).contains(&d)));
            prop_assert!(net.weights().iter().all(|w| w.is_finite()));
        }
    }
}

#[test]
fn every_variant_fits_a_smooth_map() {
    for variant in [
        Variant::RpropPlus,
        Variant::RpropMinus,
        Variant::IRpropPlus,
        Variant::IRpropMinus,
    ] {
        let data = data_2x2(17, 4);
        let mut net = Mlp::new(&[2, 5, 2], OutputActivation::Tanh).unwrap();
        net.init_uniform(0.1, &mut ChaCha8Rng::seed_from_u64(5))
            .unwrap();
        let mut t = Rprop::new(
            &RpropConfig {
                variant,
                ..Default::default()
            },
            &net,
        )
        .unwrap();
        let mut first = None;
        let last = train(&mut t, &mut net, &data, &TrainConfig::default(), |r| {
            first.get_or_insert(r.mse);
        })
        .unwrap();
        // 500 epochs reduce the MSE by more than two orders of magnitude.
        assert!(
            last.mse < first.unwrap() / 100.0,
            "{variant:?}: {} -> {}",
            first.unwrap(),
            last.mse
        );
    }
}

/// One weight, E(w) = (tanh(0.5 w) − t)²: the update sequence of each variant by hand.
#[test]
fn variants_follow_their_update_rules_on_one_weight() {
    let data = Dataset::new(1, 1, vec![0.0], vec![0.4]).unwrap();
    // Network 1-1 with weights [w_in, bias]; input 0 makes only the bias matter.
    let run = |variant: Variant, epochs: usize| {
        let mut net = Mlp::new(&[1, 1], OutputActivation::Tanh).unwrap();
        net.set_weights(&[0.0, 0.0]).unwrap();
        let cfg = RpropConfig {
            variant,
            delta0: 1.0,
            ..Default::default()
        };
        let mut t = Rprop::new(&cfg, &net).unwrap();
        let mut ws = net.make_data();
        let mut trace = Vec::new();
        for _ in 0..epochs {
            t.step(&mut net, &mut ws, &data).unwrap();
            trace.push(net.weights()[1]);
        }
        trace
    };
    // Target bias: tanh(0.5 b) = 0.4 -> b = 2 atanh(0.4) = 0.8473.
    // Epoch 1: slope < 0 -> b = +1.0 (step 1.0). Epoch 2: b = 1.0 overshoots, slope > 0: sign
    // change, step -> 0.5.
    let plus = run(Variant::RpropPlus, 3);
    assert_eq!(plus[0], 1.0);
    assert_eq!(plus[1], 0.0, "Rprop+ reverts the previous update");
    let minus = run(Variant::RpropMinus, 2);
    assert_eq!(minus, [1.0, 0.5], "Rprop- moves by the decreased step");
    let iminus = run(Variant::IRpropMinus, 3);
    assert_eq!(
        iminus[..2],
        [1.0, 1.0],
        "iRprop- does not move after a sign change"
    );
    assert_eq!(iminus[2], 0.5, "then moves by the decreased step");
    let iplus = run(Variant::IRpropPlus, 2);
    // The error at b = 1 is below the error at b = 0, so iRprop+ does not backtrack.
    assert_eq!(iplus, [1.0, 1.0]);
}

#[test]
fn normalisation_is_stored_and_predict_returns_raw_units() {
    // Raw data far from [-1, 1]: x in [100, 300], y = 2x - 100.
    let xs: Vec<f64> = (0..17).map(|i| 100.0 + 12.5 * i as f64).collect();
    let ys: Vec<f64> = xs.iter().map(|x| 2.0 * x - 100.0).collect();
    let raw = Dataset::new(1, 1, xs.clone(), ys.clone()).unwrap();
    let mut net = Mlp::new(&[1, 4, 1], OutputActivation::Linear).unwrap();
    net.init_widrow_nguyen(&mut ChaCha8Rng::seed_from_u64(1));
    let data = net.normalise(&raw).unwrap();
    assert!(data.inputs().all(|x| (-1.0..=1.0).contains(&x[0])));
    let mut t = Rprop::new(&RpropConfig::default(), &net).unwrap();
    train(
        &mut t,
        &mut net,
        &data,
        &TrainConfig {
            max_epochs: 2000,
            target_mse: Some(1e-8),
        },
        |_| {},
    )
    .unwrap();
    let mut ws = net.make_data();
    let mut y = [0.0];
    net.predict(&mut ws, &[210.0], &mut y).unwrap();
    assert!((y[0] - 320.0).abs() < 0.5, "{}", y[0]);
    // Save and load.
    let json = serde_json::to_string(&net).unwrap();
    let back: Mlp = serde_json::from_str(&json).unwrap();
    assert_eq!(back, net);
    // The stored normalisation maps other data without being refitted: the same samples give
    // what `normalise` gave, and points outside the fitted range land outside [-1, 1].
    assert_eq!(net.apply_normalisation(&raw).unwrap(), data);
    let wide = Dataset::new(1, 1, vec![0.0, 400.0], vec![-100.0, 700.0]).unwrap();
    let mapped = net.apply_normalisation(&wide).unwrap();
    let x: Vec<f64> = mapped.inputs().map(|v| v[0]).collect();
    assert!(
        (x[0] + 2.0).abs() < 1e-12 && (x[1] - 2.0).abs() < 1e-12,
        "{x:?}"
    );
    assert_eq!(net.normalisations().0, back.normalisations().0);
    let two = Dataset::new(2, 1, vec![1.0, 2.0], vec![0.0]).unwrap();
    assert!(net.apply_normalisation(&two).is_err());
}

#[test]
fn widrow_nguyen_scales_hidden_weight_vectors() {
    let mut net = Mlp::new(&[2, 5, 2], OutputActivation::Tanh).unwrap();
    net.init_widrow_nguyen(&mut ChaCha8Rng::seed_from_u64(3));
    let beta = 0.7 * 5f64.powf(0.5);
    for j in 0..5 {
        let w = &net.weights()[j * 3..j * 3 + 2];
        let norm = (w[0] * w[0] + w[1] * w[1]).sqrt();
        assert!((norm - beta).abs() < 1e-12);
        assert!(net.weights()[j * 3 + 2].abs() <= beta);
    }
}

#[test]
fn bad_inputs_are_typed_errors() {
    assert!(matches!(
        Mlp::new(&[2], OutputActivation::Tanh),
        Err(Error::InvalidLayers(_))
    ));
    assert!(matches!(
        Mlp::new(&[2, 0, 1], OutputActivation::Tanh),
        Err(Error::InvalidLayers(_))
    ));
    let net = Mlp::new(&[2, 3, 1], OutputActivation::Tanh).unwrap();
    assert!(matches!(
        net.clone().with_steepness(0.0),
        Err(Error::InvalidConfig { .. })
    ));
    assert!(matches!(
        Dataset::new(2, 1, vec![1.0; 3], vec![]),
        Err(Error::DimensionMismatch { .. })
    ));
    assert!(matches!(
        Dataset::new(1, 1, vec![f64::NAN], vec![0.0]),
        Err(Error::NonFinite { .. })
    ));
    let empty = Dataset::new(2, 1, vec![], vec![]).unwrap();
    let mut n = net.clone();
    let mut t = Rprop::new(&RpropConfig::default(), &n).unwrap();
    assert!(matches!(
        train(&mut t, &mut n, &empty, &TrainConfig::default(), |_| {}),
        Err(Error::EmptyData)
    ));
    let wrong = Dataset::new(3, 1, vec![0.0; 3], vec![0.0]).unwrap();
    let mut ws = n.make_data();
    assert!(matches!(
        t.step(&mut n, &mut ws, &wrong),
        Err(Error::DimensionMismatch { .. })
    ));
    let bad = RpropConfig {
        eta_minus: 1.5,
        ..Default::default()
    };
    assert!(matches!(
        Rprop::new(&bad, &n),
        Err(Error::InvalidConfig { .. })
    ));
    assert!(matches!(
        n.set_weights(&[0.0; 3]),
        Err(Error::DimensionMismatch { .. })
    ));
}

#[test]
fn leave_one_out_measures_generalisation_in_raw_units() {
    // 17 "throws": measured = affine map of predicted plus a smooth bend, in metres.
    let predicted: Vec<f64> = (0..17)
        .flat_map(|i| {
            let t = i as f64 / 16.0;
            [1.0 + 1.5 * t, -1.0 + 2.0 * ((i * 7) % 17) as f64 / 16.0]
        })
        .collect();
    let measured: Vec<f64> = predicted
        .chunks(2)
        .flat_map(|p| {
            [
                0.9 * p[0] - 0.1 + 0.05 * p[1] * p[1],
                1.05 * p[1] + 0.08 * p[0],
            ]
        })
        .collect();
    let raw = Dataset::new(2, 2, predicted.clone(), measured.clone()).unwrap();
    let template = Mlp::new(&[2, 5, 2], OutputActivation::Tanh).unwrap();
    let mut seed = 0;
    let report = cross_validate(
        &template,
        &raw,
        &RpropConfig::default(),
        &TrainConfig::default(),
        17,
        |n| {
            seed += 1;
            n.init_uniform(0.1, &mut ChaCha8Rng::seed_from_u64(seed))
        },
    )
    .unwrap();
    // Uncorrected RMS (predicted vs measured).
    let uncorrected = (predicted
        .chunks(2)
        .zip(measured.chunks(2))
        .map(|(p, m)| (p[0] - m[0]).powi(2) + (p[1] - m[1]).powi(2))
        .sum::<f64>()
        / 17.0)
        .sqrt();
    assert_eq!(report.folds, 17);
    assert!(report.train_rms < report.validation_rms, "{report:?}");
    // Measured: uncorrected 0.301 m, training 0.069 m, leave-one-out 0.113 m.
    assert!(
        report.validation_rms < uncorrected / 2.0,
        "{report:?} vs {uncorrected}"
    );
    assert!(matches!(
        cross_validate(
            &template,
            &raw,
            &RpropConfig::default(),
            &TrainConfig::default(),
            1,
            |_| Ok(())
        ),
        Err(Error::InvalidConfig { .. })
    ));
}

#[test]
fn weight_decay_shrinks_the_weights() {
    let data = data_2x2(17, 9);
    let fit = |decay: f64| {
        let mut net = Mlp::new(&[2, 5, 2], OutputActivation::Tanh).unwrap();
        net.init_uniform(0.1, &mut ChaCha8Rng::seed_from_u64(9))
            .unwrap();
        let cfg = RpropConfig {
            weight_decay: decay,
            ..Default::default()
        };
        let mut t = Rprop::new(&cfg, &net).unwrap();
        train(
            &mut t,
            &mut net,
            &data,
            &TrainConfig {
                max_epochs: 800,
                target_mse: None,
            },
            |_| {},
        )
        .unwrap();
        net.weights().iter().map(|w| w * w).sum::<f64>().sqrt()
    };
    let (free, decayed) = (fit(0.0), fit(1e-2));
    assert!(decayed < 0.8 * free, "{decayed} vs {free}");
    assert!(matches!(
        Rprop::new(
            &RpropConfig {
                weight_decay: -1.0,
                ..Default::default()
            },
            &Mlp::new(&[1, 1], OutputActivation::Tanh).unwrap()
        ),
        Err(Error::InvalidConfig { .. })
    ));
}

#[test]
fn early_stopping_keeps_the_best_validation_weights() {
    // Few noisy samples and a large network: validation error turns up while training error falls.
    let mut rng = ChaCha8Rng::seed_from_u64(3);
    let mut noisy = |k: usize| {
        let x: Vec<f64> = (0..k)
            .map(|_| rand::Rng::random_range(&mut rng, -1.0..1.0))
            .collect();
        let t: Vec<f64> = x
            .iter()
            .map(|v| 0.5 * v + 0.3 * rand::Rng::random_range(&mut rng, -1.0..1.0))
            .collect();
        Dataset::new(1, 1, x, t).unwrap()
    };
    let (train_set, validation) = (noisy(12), noisy(40));
    let mut net = Mlp::new(&[1, 12, 12, 1], OutputActivation::Tanh).unwrap();
    net.init_uniform(0.3, &mut ChaCha8Rng::seed_from_u64(4))
        .unwrap();
    let mut t = Rprop::new(&RpropConfig::default(), &net).unwrap();
    let mut trace = Vec::new();
    let report = train_early_stopping(
        &mut t,
        &mut net,
        &train_set,
        &validation,
        &TrainConfig {
            max_epochs: 3000,
            target_mse: None,
        },
        50,
        |_, v| trace.push(v),
    )
    .unwrap();
    assert!(
        report.epochs < 3000,
        "patience should stop the run: {report:?}"
    );
    assert_eq!(report.epochs - report.best_epoch, 50);
    let best = trace.iter().copied().fold(f64::INFINITY, f64::min);
    assert_eq!(report.best_validation_mse, best);
    let mut ws = net.make_data();
    assert_eq!(
        net.mse(&mut ws, &validation).unwrap(),
        best,
        "the best weights are restored"
    );
}

#[test]
fn ensemble_spread_grows_away_from_the_data() {
    let xs: Vec<f64> = (0..17).map(|i| -0.5 + i as f64 / 16.0).collect();
    let ys: Vec<f64> = xs.iter().map(|x| 0.4 * x).collect();
    let raw = Dataset::new(1, 1, xs, ys).unwrap();
    let members = (0..8)
        .map(|seed| {
            // A linear output extrapolates (a tanh output saturates, and saturated members agree).
            let mut net = Mlp::new(&[1, 6, 1], OutputActivation::Linear).unwrap();
            net.init_uniform(1.0, &mut ChaCha8Rng::seed_from_u64(seed))
                .unwrap();
            let data = net.normalise(&raw).unwrap();
            let mut t = Rprop::new(&RpropConfig::default(), &net).unwrap();
            train(&mut t, &mut net, &data, &TrainConfig::default(), |_| {}).unwrap();
            net
        })
        .collect();
    let e = Ensemble::new(members).unwrap();
    let (mut m, mut s_in, mut s_out) = ([0.0], [0.0], [0.0]);
    e.predict(&[0.1], &mut m, &mut s_in).unwrap();
    assert!((m[0] - 0.04).abs() < 0.02, "{}", m[0]);
    e.predict(&[1.5], &mut m, &mut s_out).unwrap();
    assert!(
        s_out[0] > 3.0 * s_in[0],
        "inside {} outside {}",
        s_in[0],
        s_out[0]
    );
    assert!(matches!(Ensemble::new(vec![]), Err(Error::EmptyData)));
}

#[test]
fn single_precision_networks_train_and_agree_with_double_precision() {
    // The same weights and data in f32 and f64: the f32 gradient agrees to single-precision
    // rounding, and iRprop− trains an f32 network as far as f32 allows.
    let data = data_2x2(40, 7);
    let cast = |v: &[f64]| v.iter().map(|&x| x as f32).collect::<Vec<f32>>();
    let inputs: Vec<f64> = data.inputs().flatten().copied().collect();
    let targets: Vec<f64> = data.targets().flatten().copied().collect();
    let data32 = Dataset::new(2, 2, cast(&inputs), cast(&targets)).unwrap();
    for (k, d64, d32) in [
        (40, data.clone(), data32.clone()),
        (5, data.filter(|i| i < 5), data32.filter(|i| i < 5)),
    ] {
        let mut net = Mlp::new(&[2, 6, 2], OutputActivation::Tanh).unwrap();
        net.init_uniform(0.7, &mut ChaCha8Rng::seed_from_u64(11))
            .unwrap();
        let mut net32 = Mlp::<f32>::with_scalar(&[2, 6, 2], OutputActivation::Tanh).unwrap();
        net32.set_weights(&cast(net.weights())).unwrap();
        // Round the f64 weights to what the f32 network holds, for a like-for-like gradient.
        let held: Vec<f64> = net32.weights().iter().map(|&w| f64::from(w)).collect();
        net.set_weights(&held).unwrap();
        let (mut g64, mut g32) = (vec![0.0; held.len()], vec![0.0f32; held.len()]);
        let e64 = net
            .mse_and_gradient(&mut net.make_data(), &d64, &mut g64)
            .unwrap();
        let e32 = net32
            .mse_and_gradient(&mut net32.make_data(), &d32, &mut g32)
            .unwrap();
        assert!(
            (f64::from(e32) - e64).abs() < 1e-6 * e64,
            "k {k}: {e32} vs {e64}"
        );
        let scale = g64.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        for (a, b) in g32.iter().zip(&g64) {
            assert!(
                (f64::from(*a) - b).abs() < 1e-5 * scale,
                "k {k}: {a} vs {b}"
            );
        }
    }
    let mut net32 = Mlp::<f32>::with_scalar(&[2, 8, 2], OutputActivation::Tanh).unwrap();
    net32
        .init_uniform(0.5, &mut ChaCha8Rng::seed_from_u64(3))
        .unwrap();
    let mut t = Rprop::new(&RpropConfig::default(), &net32).unwrap();
    let config = TrainConfig {
        max_epochs: 2000,
        target_mse: Some(1e-4),
    };
    let last = train(&mut t, &mut net32, &data32, &config, |_| {}).unwrap();
    assert!(last.mse <= 1e-4, "{last:?}");
    // serde round trip keeps an f32 network bit for bit.
    let text = serde_json::to_string(&net32).unwrap();
    assert_eq!(serde_json::from_str::<Mlp<f32>>(&text).unwrap(), net32);
}
