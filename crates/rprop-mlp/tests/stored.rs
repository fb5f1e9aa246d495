//! Stored networks and data sets are checked when read, as built ones are: every malformed file
//! is a typed error, never a panic later in `predict` or training.

#![allow(clippy::unwrap_used, clippy::expect_used)] // test code: a failed unwrap is a failed test

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rprop_mlp::{Dataset, Error, Mlp, OutputActivation};
use serde_json::{Value, json};

fn stored() -> Value {
    let mut net = Mlp::new(&[2, 5, 2], OutputActivation::Tanh).unwrap();
    net.init_uniform(0.1, &mut ChaCha8Rng::seed_from_u64(1))
        .unwrap();
    serde_json::to_value(&net).unwrap()
}

/// `stored()` with `field` replaced, read back.
fn read_with(field: &str, value: Value) -> Result<Mlp, serde_json::Error> {
    let mut v = stored();
    v[field] = value;
    serde_json::from_value(v)
}

#[test]
fn a_stored_network_reads_back_unchanged() {
    let v = stored();
    let net: Mlp = serde_json::from_value(v.clone()).unwrap();
    assert_eq!(serde_json::to_value(&net).unwrap(), v);
    let mut out = [0.0; 2];
    net.predict(&mut net.make_data(), &[0.3, -0.2], &mut out)
        .unwrap();
    assert!(out.iter().all(|x| x.is_finite()));
}

#[test]
fn malformed_layers_are_refused_when_read() {
    for layers in [json!([]), json!([2]), json!([2, 0, 2]), json!([0, 2])] {
        let e = read_with("layers", layers.clone()).unwrap_err().to_string();
        assert!(e.contains("invalid layer sizes"), "{layers}: {e}");
    }
    // So many weights that counting them overflows, or that they would not fit in memory.
    for layers in [json!([2, u64::MAX, 2]), json!([2, 100_000, 100_000, 2])] {
        let e = read_with("layers", layers.clone()).unwrap_err().to_string();
        assert!(e.contains("more weights than MAX_WEIGHTS"), "{layers}: {e}");
    }
}

#[test]
fn weights_of_the_wrong_number_are_refused_when_read() {
    let n = stored()["weights"].as_array().unwrap().len();
    for len in [0, n - 1, n + 1] {
        let e = read_with("weights", json!(vec![0.1; len]))
            .unwrap_err()
            .to_string();
        assert!(
            e.contains(&format!("weights: expected length {n}, got {len}")),
            "{e}"
        );
    }
}

#[test]
fn bad_steepness_and_normalisations_are_refused_when_read() {
    for s in [json!(0.0), json!(-0.5)] {
        let e = read_with("steepness", s).unwrap_err().to_string();
        assert!(e.contains("steepness"), "{e}");
    }
    let e = read_with("input_norm", json!({"offset": [], "scale": []}))
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("input normalisation: expected length 2, got 0"),
        "{e}"
    );
    let e = read_with(
        "output_norm",
        json!({"offset": [0.0, 0.0], "scale": [1.0, 0.0]}),
    )
    .unwrap_err()
    .to_string();
    assert!(e.contains("must not be zero"), "{e}");
    let e = read_with("weight_decay", json!(1.0))
        .unwrap_err()
        .to_string();
    assert!(e.contains("unknown field"), "{e}");
}

#[test]
fn a_stored_data_set_is_checked_as_a_built_one() {
    let ok = json!({"n_inputs": 2, "n_outputs": 1, "inputs": [1.0, 2.0], "targets": [3.0]});
    let d: Dataset = serde_json::from_value(ok).unwrap();
    assert_eq!(d.len(), 1);
    for bad in [
        json!({"n_inputs": 0, "n_outputs": 1, "inputs": [], "targets": []}),
        json!({"n_inputs": 2, "n_outputs": 1, "inputs": [1.0], "targets": [3.0]}),
        json!({"n_inputs": 1, "n_outputs": u64::MAX, "inputs": [1.0, 2.0], "targets": [3.0]}),
    ] {
        assert!(
            serde_json::from_value::<Dataset>(bad.clone()).is_err(),
            "{bad}"
        );
    }
}

#[test]
fn an_initial_range_that_is_not_a_range_is_an_error() {
    let mut net = Mlp::new(&[2, 3, 1], OutputActivation::Linear).unwrap();
    let mut rng = ChaCha8Rng::seed_from_u64(1);
    for a in [f64::NAN, -0.1, f64::INFINITY] {
        let e = net.init_uniform(a, &mut rng).unwrap_err();
        assert!(
            matches!(
                e,
                Error::InvalidConfig {
                    field: "init range",
                    ..
                }
            ),
            "{a}: {e}"
        );
    }
    net.init_uniform(0.0, &mut rng).unwrap();
    assert!(net.weights().iter().all(|&w| w == 0.0));
}

#[test]
fn a_scale_whose_reciprocal_overflows_is_refused_and_overflowing_outputs_are_errors() {
    // Found by the fuzzer: an output scale of 5e-324 read fine and de-normalised to infinity.
    let e = read_with(
        "output_norm",
        json!({"offset": [0.0, 0.0], "scale": [5e-324, 1.0]}),
    )
    .unwrap_err()
    .to_string();
    assert!(e.contains("reciprocal overflows"), "{e}");
    // Finite but huge weights overflow in the output layer: an error, not an infinite output.
    let mut v = stored();
    let n = v["weights"].as_array().unwrap().len();
    v["weights"] = json!(vec![1e308; n]);
    v["output"] = json!("linear");
    let net: Mlp = serde_json::from_value(v).unwrap();
    let mut out = [0.0; 2];
    let e = net
        .predict(&mut net.make_data(), &[0.3, -0.2], &mut out)
        .unwrap_err();
    assert!(matches!(e, Error::NonFinite { what: "output", .. }), "{e}");
}
