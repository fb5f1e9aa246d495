//! rprop-mlp's textbook iRprop− against PyTorch's `torch.optim.Rprop` (float64): the fixture
//! written by `tools/rprop_torch.py`, an independent implementation of the same algorithm and of
//! the network's gradient (autograd).

use rprop_mlp::{Dataset, Mlp, OutputActivation, Rprop, RpropConfig, Variant};
use serde::Deserialize;

use crate::repo;

#[derive(Deserialize)]
struct Fixture {
    source: String,
    cases: Vec<Case>,
}

#[derive(Deserialize)]
struct Case {
    name: String,
    layers: Vec<usize>,
    steepness: f64,
    linear_output: bool,
    inputs: Vec<Vec<f64>>,
    targets: Vec<Vec<f64>>,
    initial_weights: Vec<f64>,
    epochs: usize,
    lr: f64,
    etas: [f64; 2],
    step_sizes: [f64; 2],
    mse: Vec<f64>,
    final_weights: Vec<f64>,
}

#[test]
fn irprop_minus_matches_pytorch_epoch_for_epoch() {
    let text = std::fs::read_to_string(repo("tests/fixtures/rprop_torch.json")).unwrap();
    let fixture: Fixture = serde_json::from_str(&text).unwrap();
    assert!(fixture.source.starts_with("torch"), "{}", fixture.source);
    assert_eq!(fixture.cases.len(), 2);
    for case in &fixture.cases {
        let (n_in, n_out) = (case.layers[0], case.layers[case.layers.len() - 1]);
        let data = Dataset::new(n_in, n_out, case.inputs.concat(), case.targets.concat()).unwrap();
        let output = if case.linear_output {
            OutputActivation::Linear
        } else {
            OutputActivation::Tanh
        };
        let mut net = Mlp::new(&case.layers, output)
            .unwrap()
            .with_steepness(case.steepness)
            .unwrap();
        net.set_weights(&case.initial_weights).unwrap();
        // torch.optim.Rprop(lr, etas = (η−, η+), step_sizes = (Δmin, Δmax)) with Δ₀ = lr.
        let config = RpropConfig {
            variant: Variant::IRpropMinus,
            eta_minus: case.etas[0],
            eta_plus: case.etas[1],
            delta0: case.lr,
            delta_min: case.step_sizes[0],
            delta_max: case.step_sizes[1],
            weight_decay: 0.0,
        };
        let mut trainer = Rprop::new(&config, &net).unwrap();
        let mut ws = net.make_data();
        for (e, torch_mse) in case.mse.iter().enumerate().take(case.epochs) {
            let ours = trainer.step(&mut net, &mut ws, &data).unwrap().mse;
            // The gradients agree to rounding (another summation order); RPROP moves each
            // weight by ±Δ, so while every slope sign agrees the weights are identical and the
            // MSE differs by rounding only.
            let rel = (ours - torch_mse).abs() / torch_mse;
            assert!(
                rel < 1e-12,
                "{}: epoch {}: {ours} vs {torch_mse}",
                case.name,
                e + 1
            );
        }
        // Every slope sign agreed over the whole run: the final weights are bit-identical.
        for (i, (ours, torch)) in net.weights().iter().zip(&case.final_weights).enumerate() {
            assert!(
                ours.to_bits() == torch.to_bits(),
                "{}: weight {i}: {ours} vs {torch}",
                case.name
            );
        }
        // Training did something: the error fell by orders of magnitude.
        assert!(
            case.mse[case.epochs - 1] < 1e-2 * case.mse[0],
            "{}",
            case.name
        );
    }
}
