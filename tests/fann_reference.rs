//! rprop-mlp's FANN-compatible RPROP against real FANN 2.2, in double precision (libdoublefann)
//! and in single precision (libfann, `fann_type = float`, on `f32` networks): the fixtures written
//! by `tools/fann_reference.py`.

use rprop_mlp::{
    Dataset, FannErrorFunction, FannRprop, FannRpropConfig, Float, Mlp, OutputActivation,
};
use serde::Deserialize;

use crate::repo;

#[derive(Deserialize)]
struct Fixture {
    cases: Vec<Case>,
}

#[derive(Deserialize)]
struct Case {
    name: String,
    layers: Vec<usize>,
    steepness: f64,
    /// `"tanh"` or `"linear"`.
    output: String,
    error_function: FannErrorFunction,
    inputs: Vec<Vec<f64>>,
    targets: Vec<Vec<f64>>,
    initial_weights: Vec<f64>,
    epochs: usize,
    fann_mse: Vec<f64>,
    final_weights: Vec<f64>,
}

/// Trains a network of scalar `T` on the case's data and initial weights (rounded to `T` as
/// FANN's reader casts them) and returns the per-epoch FANN MSE and the final weights.
fn replay_in<T: Float>(case: &Case) -> (Vec<f32>, Vec<T>) {
    let (n_in, n_out) = (case.layers[0], case.layers[case.layers.len() - 1]);
    let cast = |v: &[f64]| v.iter().map(|&x| T::from_f64(x)).collect::<Vec<T>>();
    let data = Dataset::new(
        n_in,
        n_out,
        cast(&case.inputs.concat()),
        cast(&case.targets.concat()),
    )
    .unwrap();
    let output = match case.output.as_str() {
        "tanh" => OutputActivation::Tanh,
        "linear" => OutputActivation::Linear,
        other => panic!("{}: unknown output {other}", case.name),
    };
    let mut net = Mlp::<T>::with_scalar(&case.layers, output)
        .unwrap()
        .with_steepness(T::from_f64(case.steepness))
        .unwrap();
    net.set_weights(&cast(&case.initial_weights)).unwrap();
    let config = FannRpropConfig {
        error_function: case.error_function,
        ..FannRpropConfig::default()
    };
    let mut trainer = FannRprop::new(&config, &net).unwrap();
    let mut ws = net.make_data();
    let mse = (0..case.epochs)
        .map(|_| trainer.step(&mut net, &mut ws, &data).unwrap().fann_mse)
        .collect();
    (mse, net.weights().to_vec())
}

fn replay(case: &Case) -> (Vec<f32>, Vec<f64>) {
    replay_in::<f64>(case)
}

fn load(name: &str) -> Fixture {
    let text = std::fs::read_to_string(repo(name)).unwrap();
    serde_json::from_str(&text).unwrap()
}

const DOUBLE: &str = "tests/fixtures/fann_rprop.json";
const SINGLE: &str = "tests/fixtures/fann_rprop_f32.json";

/// Every case of `fixture` replayed in precision `T`: FANN's per-epoch MSE (accumulated in
/// single precision by FANN in both builds: compared as f32) and the final weights (printed
/// exactly by FANN, as `%.17g` of the widened value), bit for bit.
fn assert_matches_fann_epoch_for_epoch<T: Float>(fixture: &str) {
    let fixture = load(fixture);
    // 11 seeds of the paper's network, XOR twice, and linear outputs / the linear error function.
    assert_eq!(fixture.cases.len(), 16);
    let linear = fixture
        .cases
        .iter()
        .filter(|c| c.output == "linear")
        .count();
    let linear_error = fixture
        .cases
        .iter()
        .filter(|c| c.error_function == FannErrorFunction::Linear)
        .count();
    assert_eq!((linear, linear_error), (2, 2));
    for case in &fixture.cases {
        let (mse, weights) = replay_in::<T>(case);
        for (e, (ours, fann)) in mse.iter().zip(&case.fann_mse).enumerate() {
            assert_eq!(*ours, *fann as f32, "{}: epoch {}", case.name, e + 1);
        }
        for (i, (ours, fann)) in weights.iter().zip(&case.final_weights).enumerate() {
            assert_eq!(
                ours.to_f64().to_bits(),
                T::from_f64(*fann).to_f64().to_bits(),
                "{}: weight {i}: {ours:?} vs {fann}",
                case.name
            );
        }
    }
}

/// The epoch at which FANN's MSE first drops below 1e-4 matches for all 11 seeds of the paper's
/// network, replayed in precision `T`.
fn assert_epochs_to_target_match_fann<T: Float>(fixture: &str) {
    let fixture = load(fixture);
    let target = 1e-4;
    let mut seeds = 0;
    for case in fixture
        .cases
        .iter()
        .filter(|c| c.name.starts_with("paper_2_5_2_seed"))
    {
        let (mse, _) = replay_in::<T>(case);
        let ours = mse.iter().position(|&m| f64::from(m) < target);
        let fann = case.fann_mse.iter().position(|&m| m < target);
        assert!(fann.is_some(), "{} never reaches the target", case.name);
        assert_eq!(ours, fann, "{}", case.name);
        seeds += 1;
    }
    assert_eq!(seeds, 11);
}

#[test]
fn fann_mode_matches_fann_epoch_for_epoch() {
    assert_matches_fann_epoch_for_epoch::<f64>(DOUBLE);
}

#[test]
fn single_precision_fann_mode_matches_floatfann_epoch_for_epoch() {
    assert_matches_fann_epoch_for_epoch::<f32>(SINGLE);
    // Single and double precision really differ (the comparison is not vacuous).
    assert_ne!(
        load(SINGLE).cases[0].final_weights,
        load(DOUBLE).cases[0].final_weights
    );
}

#[test]
fn epochs_to_target_match_fann_for_11_seeds() {
    assert_epochs_to_target_match_fann::<f64>(DOUBLE);
}

#[test]
fn single_precision_epochs_to_target_match_floatfann_for_11_seeds() {
    assert_epochs_to_target_match_fann::<f32>(SINGLE);
}

#[test]
fn xor_converges_in_fann_mode_as_in_fann() {
    let fixture = load(DOUBLE);
    let case = fixture
        .cases
        .iter()
        .find(|c| c.name == "xor_2_3_1_steepness1")
        .unwrap();
    let (mse, _) = replay(case);
    let fann_epoch = case
        .fann_mse
        .iter()
        .position(|&m| m < 1e-6)
        .expect("FANN solves XOR");
    let our_epoch = mse
        .iter()
        .position(|&m| m < 1e-6)
        .expect("FANN mode solves XOR");
    assert_eq!(our_epoch, fann_epoch);
}
