//! The classic benchmark objectives the quality protocol and the tests use (as pycma's `cma.ff`):
//! every one has its minimum 0, at the origin (sphere, ellipsoid, Rastrigin) or at `1`
//! (Rosenbrock).

/// `Σ xᵢ²`.
pub fn sphere(x: &[f64]) -> f64 {
    x.iter().map(|v| v * v).sum()
}

/// `Σ 10^(6·i/(n−1)) xᵢ²`: condition number 1e6, axis-parallel (n ≥ 2).
pub fn ellipsoid(x: &[f64]) -> f64 {
    let n = x.len();
    x.iter()
        .enumerate()
        .map(|(i, v)| 1e6f64.powf(i as f64 / (n as f64 - 1.0)) * v * v)
        .sum()
}

/// `Σ 100 (xᵢ₊₁ − xᵢ²)² + (1 − xᵢ)²`.
pub fn rosenbrock(x: &[f64]) -> f64 {
    x.windows(2)
        .map(|w| 100.0 * (w[1] - w[0] * w[0]).powi(2) + (1.0 - w[0]).powi(2))
        .sum()
}

/// `10 n + Σ xᵢ² − 10 cos(2π xᵢ)`: highly multimodal.
pub fn rastrigin(x: &[f64]) -> f64 {
    10.0 * x.len() as f64
        + x.iter()
            .map(|v| v * v - 10.0 * (2.0 * std::f64::consts::PI * v).cos())
            .sum::<f64>()
}
