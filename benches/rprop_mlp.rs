//! RPROP time per epoch (forward, batch gradient, update), f64: (a) the paper's 2-5-2 on 17
//! samples, (b) 2-32-32-2 on 2000 samples; both the textbook iRprop- and the FANN-compatible mode.
//! The same data as `tools/fann_bench.c`, which times FANN.
//!
//! ```text
//! cargo bench --bench rprop_mlp
//! ```

#![allow(clippy::expect_used)] // bench setup: a failure should stop the bench

use criterion::{BatchSize, Criterion, criterion_group, criterion_main};
use rand::SeedableRng;
use rprop_mlp::{Dataset, FannRprop, FannRpropConfig, Mlp, OutputActivation, Rprop, RpropConfig};

fn data(k: usize) -> Dataset {
    let mut inputs = Vec::with_capacity(2 * k);
    let mut targets = Vec::with_capacity(2 * k);
    for i in 0..k {
        let (x, y) = ((0.37 * i as f64).sin(), (0.11 * i as f64).cos());
        inputs.extend_from_slice(&[x, y]);
        targets.extend_from_slice(&[0.5 * x * y, 0.3 * x - 0.2 * y]);
    }
    Dataset::new(2, 2, inputs, targets).expect("valid data")
}

fn bench(c: &mut Criterion) {
    let mut g = c.benchmark_group("rprop_epoch");
    for (label, layers, k) in [
        ("2-5-2_17", vec![2, 5, 2], 17),
        ("2-32-32-2_2000", vec![2, 32, 32, 2], 2000),
    ] {
        let d = data(k);
        let mut net = Mlp::new(&layers, OutputActivation::Tanh).expect("valid layers");
        net.init_uniform(0.1, &mut rand_chacha::ChaCha8Rng::seed_from_u64(1));
        let mut ws = net.make_workspace();
        let irprop = Rprop::new(&RpropConfig::default(), &net).expect("valid config");
        let a = net.clone();
        // Every iteration trains the same network from the same state (the epoch's cost depends
        // on the weights: saturated units take libm's slow paths).
        g.bench_function(format!("{label}/irprop_minus"), |b| {
            b.iter_batched(
                || (a.clone(), irprop.clone()),
                |(mut net, mut t)| t.step(&mut net, &mut ws, &d).expect("valid step"),
                BatchSize::SmallInput,
            )
        });
        let fann = FannRprop::new(&FannRpropConfig::default(), &net).expect("tanh outputs");
        let f = net.clone();
        g.bench_function(format!("{label}/fann_mode"), |b| {
            b.iter_batched(
                || (f.clone(), fann.clone()),
                |(mut net, mut t)| t.step(&mut net, &mut ws, &d).expect("valid step"),
                BatchSize::SmallInput,
            )
        });
    }
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
