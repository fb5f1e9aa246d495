//! RPROP time per epoch (forward, batch gradient, update), f64 and f32: (a) the paper's 2-5-2 on
//! 17 samples, (b) 2-32-32-2 on 2000 samples; both the textbook iRprop- and the FANN-compatible
//! mode.
//! The same data as `tools/fann_bench.c`, which times FANN.
//!
//! ```text
//! cargo bench --bench rprop_mlp
//! ```

#![allow(clippy::expect_used)] // bench setup: a failure should stop the bench

use criterion::measurement::WallTime;
use criterion::{BatchSize, BenchmarkGroup, Criterion, criterion_group, criterion_main};
use rand::SeedableRng;
use rprop_mlp::{
    Dataset, FannRprop, FannRpropConfig, Float, Mlp, OutputActivation, Rprop, RpropConfig,
};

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

/// Both trainers on one network and data set of scalar `T`.
fn bench_case<T: Float>(
    g: &mut BenchmarkGroup<'_, WallTime>,
    label: &str,
    layers: &[usize],
    d: &Dataset,
) {
    let cast = |rows: std::slice::ChunksExact<'_, f64>| {
        rows.flatten().map(|&v| T::from_f64(v)).collect::<Vec<T>>()
    };
    let d = Dataset::new(
        d.n_inputs(),
        d.n_outputs(),
        cast(d.inputs()),
        cast(d.targets()),
    )
    .expect("valid data");
    let mut net = Mlp::<T>::with_scalar(layers, OutputActivation::Tanh).expect("valid layers");
    net.init_uniform(0.1, &mut rand_chacha::ChaCha8Rng::seed_from_u64(1))
        .expect("a valid range");
    let mut ws = net.make_data();
    let irprop = Rprop::new(&RpropConfig::default(), &net).expect("valid config");
    // Every iteration trains the same network from the same state (the epoch's cost depends on
    // the weights: saturated units take libm's slow paths).
    g.bench_function(format!("{label}/irprop_minus"), |b| {
        b.iter_batched(
            || (net.clone(), irprop.clone()),
            |(mut n, mut t)| t.step(&mut n, &mut ws, &d).expect("valid step"),
            BatchSize::SmallInput,
        )
    });
    let fann = FannRprop::new(&FannRpropConfig::default(), &net).expect("tanh outputs");
    g.bench_function(format!("{label}/fann_mode"), |b| {
        b.iter_batched(
            || (net.clone(), fann.clone()),
            |(mut n, mut t)| t.step(&mut n, &mut ws, &d).expect("valid step"),
            BatchSize::SmallInput,
        )
    });
}

fn bench(c: &mut Criterion) {
    let mut g = c.benchmark_group("rprop_epoch");
    for (label, layers, k) in [
        ("2-5-2_17", vec![2, 5, 2], 17),
        ("2-32-32-2_2000", vec![2, 32, 32, 2], 2000),
    ] {
        let d = data(k);
        bench_case::<f64>(&mut g, &format!("{label}/f64"), &layers, &d);
        bench_case::<f32>(&mut g, &format!("{label}/f32"), &layers, &d);
    }
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
