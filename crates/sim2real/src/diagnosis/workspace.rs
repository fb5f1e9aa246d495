//! Where in the workspace the gap lies: per-throw features (range, azimuth, release speed and
//! elevation, flight time), how the residual depends on each, the residual map, and a linear
//! "black box" on the features whose held-out error tells whether a model's residual keeps a
//! structure.

use ballistic_fwd::Prediction;
use kinematics::nalgebra::{DMatrix, DVector, Matrix2, Vector2};
use serde::{Deserialize, Serialize};

use super::noise::Mat2;

/// The features of one throw, from its prediction.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Features {
    pub(crate) landing: [f64; 2],
    pub(crate) range: f64,
    pub(crate) azimuth: f64,
    pub(crate) speed: f64,
    pub(crate) elevation: f64,
    pub(crate) flight_time: f64,
}

impl Features {
    pub(crate) fn of(p: &Prediction) -> Features {
        let v = p.release.velocity;
        let horizontal = v[0].hypot(v[1]);
        Features {
            landing: p.landing,
            range: p.landing[0].hypot(p.landing[1]),
            azimuth: p.landing[1].atan2(p.landing[0]),
            speed: (horizontal * horizontal + v[2] * v[2]).sqrt(),
            elevation: v[2].atan2(horizontal),
            flight_time: p.flight.time,
        }
    }

    fn named(&self) -> [(&'static str, &'static str, f64); 5] {
        [
            ("range", "m", self.range),
            ("azimuth", "rad", self.azimuth),
            ("release_speed", "m/s", self.speed),
            ("release_elevation", "rad", self.elevation),
            ("flight_time", "s", self.flight_time),
        ]
    }
}

/// How the residual (measured − predicted) depends on one feature: least-squares slopes and
/// correlations of its two components.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct FeatureDependence {
    /// `range`, `azimuth`, `release_speed`, `release_elevation` or `flight_time`.
    pub feature: String,
    /// The feature's unit.
    pub unit: String,
    /// The feature's range over the log `[min, max]`.
    pub span: [f64; 2],
    /// `d residual / d feature` for x and y \[m per unit\].
    pub slope: [f64; 2],
    /// Correlation of the feature with the residual's x and y.
    pub correlation: [f64; 2],
}

/// One throw of the residual map.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct ResidualPoint {
    /// The logged target \[m\].
    pub target: [f64; 2],
    /// Where the model predicted the landing \[m\].
    pub predicted: [f64; 2],
    /// Where it was measured \[m\].
    pub measured: [f64; 2],
    /// Where the model with the diagnosed effect predicts it \[m\] (the model's prediction when
    /// the verdict is `none`).
    pub with_effect: [f64; 2],
}

/// Least-squares slope and correlation of `y` on `x`.
fn regress(x: &[f64], y: &[f64]) -> (f64, f64) {
    let n = x.len() as f64;
    let (mx, my) = (x.iter().sum::<f64>() / n, y.iter().sum::<f64>() / n);
    let (mut sxx, mut syy, mut sxy) = (0.0, 0.0, 0.0);
    for (a, b) in x.iter().zip(y) {
        sxx += (a - mx) * (a - mx);
        syy += (b - my) * (b - my);
        sxy += (a - mx) * (b - my);
    }
    if sxx <= 0.0 {
        return (0.0, 0.0);
    }
    let corr = if syy > 0.0 {
        sxy / (sxx * syy).sqrt()
    } else {
        0.0
    };
    (sxy / sxx, corr)
}

/// The residual's dependence on each feature.
pub(crate) fn dependences(features: &[Features], residuals: &[[f64; 2]]) -> Vec<FeatureDependence> {
    let rx: Vec<f64> = residuals.iter().map(|r| r[0]).collect();
    let ry: Vec<f64> = residuals.iter().map(|r| r[1]).collect();
    (0..5)
        .map(|k| {
            let (name, unit, _) = features[0].named()[k];
            let x: Vec<f64> = features.iter().map(|f| f.named()[k].2).collect();
            let (sx, cx) = regress(&x, &rx);
            let (sy, cy) = regress(&x, &ry);
            let lo = x.iter().copied().fold(f64::INFINITY, f64::min);
            let hi = x.iter().copied().fold(f64::NEG_INFINITY, f64::max);
            FeatureDependence {
                feature: name.to_string(),
                unit: unit.to_string(),
                span: [lo, hi],
                slope: [sx, sy],
                correlation: [cx, cy],
            }
        })
        .collect()
}

/// Held-out (leave-one-out) χ² of a linear model of the residuals `e` on the features, in the
/// whitened space: each component gets an intercept and slopes on the landing's x and y, and with
/// 25 throws or more also on the flight time and release speed. Returns the χ² and the number of
/// coefficients.
pub(crate) fn black_box_loo(
    features: &[Features],
    residuals: &[[f64; 2]],
    whiten: &[Mat2],
) -> (f64, usize) {
    let n = features.len();
    // The columns: intercept, landing x, y (and with 25 throws or more flight time and speed).
    let m = if n >= 25 { 5 } else { 3 };
    let row = |f: &Features| [1.0, f.landing[0], f.landing[1], f.flight_time, f.speed];
    // Centre and scale the features for conditioning.
    let raw: Vec<Vec<f64>> = features.iter().map(|f| row(f)[..m].to_vec()).collect();
    let mut scale = vec![(0.0, 1.0); m];
    for (j, s) in scale.iter_mut().enumerate().skip(1) {
        let mean = raw.iter().map(|r| r[j]).sum::<f64>() / n as f64;
        let sd = (raw.iter().map(|r| (r[j] - mean).powi(2)).sum::<f64>() / n as f64).sqrt();
        *s = (mean, if sd > 0.0 { sd } else { 1.0 });
    }
    let q = 2 * m;
    let mut x = DMatrix::zeros(2 * n, q);
    let mut y = DVector::zeros(2 * n);
    for i in 0..n {
        let w = whiten[i];
        let phi: Vec<f64> = (0..m)
            .map(|j| (raw[i][j] - scale[j].0) / scale[j].1)
            .collect();
        for (j, p) in phi.iter().enumerate() {
            // Component a of the residual uses coefficients j (x) and m + j (y).
            for a in 0..2 {
                x[(2 * i + a, j)] = w[a][0] * p;
                x[(2 * i + a, m + j)] = w[a][1] * p;
            }
        }
        let e = residuals[i];
        y[2 * i] = w[0][0] * e[0] + w[0][1] * e[1];
        y[2 * i + 1] = w[1][0] * e[0] + w[1][1] * e[1];
    }
    let mut xtx = x.transpose() * &x;
    let ridge = 1e-9 * (0..q).map(|k| xtx[(k, k)]).sum::<f64>() / q as f64;
    for k in 0..q {
        xtx[(k, k)] += ridge;
    }
    let Some(inv) = xtx.try_inverse() else {
        return (f64::INFINITY, q);
    };
    let beta = &inv * x.transpose() * &y;
    let fitted = &x * beta;
    let mut chi2 = 0.0;
    for i in 0..n {
        let xi = x.rows(2 * i, 2);
        let h = xi * &inv * xi.transpose();
        let ih = Matrix2::identity() - Matrix2::new(h[(0, 0)], h[(0, 1)], h[(1, 0)], h[(1, 1)]);
        let r = Vector2::new(y[2 * i] - fitted[2 * i], y[2 * i + 1] - fitted[2 * i + 1]);
        let loo = ih.try_inverse().map_or(r * 1e3, |inv| inv * r);
        chi2 += loo.norm_squared();
    }
    (chi2, q)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn features(k: usize) -> Features {
        let x = 1.0 + 0.05 * k as f64;
        let y = -0.8 + 0.04 * ((7 * k) % 40) as f64;
        Features {
            landing: [x, y],
            range: x.hypot(y),
            azimuth: y.atan2(x),
            speed: 3.0 + 0.02 * k as f64,
            elevation: 0.6,
            flight_time: 0.4 + 0.01 * ((3 * k) % 20) as f64,
        }
    }

    #[test]
    fn a_residual_linear_in_the_features_is_found_and_noise_is_not() {
        let n = 30;
        let f: Vec<Features> = (0..n).map(features).collect();
        let w = vec![[[1.0 / 0.01, 0.0], [0.0, 1.0 / 0.01]]; n];
        // A residual proportional to the flight time: the black box explains it.
        let e: Vec<[f64; 2]> = f.iter().map(|f| [0.0, 0.3 * f.flight_time]).collect();
        let raw: f64 = e.iter().map(|r| (r[1] / 0.01).powi(2)).sum();
        let (chi2, q) = black_box_loo(&f, &e, &w);
        assert_eq!(q, 10);
        assert!(chi2 < 1e-6 * raw, "{chi2} of {raw}");
        // Pseudo-random residuals of the noise's size: it cannot do better than leaving them.
        let noise: Vec<[f64; 2]> = (0..n)
            .map(|k| {
                let a = ((k * 7919) % 101) as f64 / 101.0 - 0.5;
                let b = ((k * 104_729) % 97) as f64 / 97.0 - 0.5;
                [0.02 * a, 0.02 * b]
            })
            .collect();
        let left: f64 = noise
            .iter()
            .map(|r| (r[0] / 0.01).powi(2) + (r[1] / 0.01).powi(2))
            .sum();
        let (chi2, _) = black_box_loo(&f, &noise, &w);
        assert!(chi2 > 0.8 * left, "{chi2} vs {left}");
        // The dependence on the flight time is reported with correlation 1.
        let d = dependences(&f, &e);
        let t = d.iter().find(|d| d.feature == "flight_time").unwrap();
        assert!((t.slope[1] - 0.3).abs() < 1e-12 && (t.correlation[1] - 1.0).abs() < 1e-12);
    }
}
