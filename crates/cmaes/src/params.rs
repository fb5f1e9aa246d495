//! Strategy parameters: the defaults of \[Hansen2016\] Table 1 and eq. (48)-(58) (arXiv v2
//! numbering), with pycma 4.x's step-size control by default ([`Defaults`]).

use serde::{Deserialize, Serialize};

/// Whose formulas set the step-size control (c_σ, d_σ) and the rank-μ learning rate c_μ (and
/// with it the negative weights). Everything else is \[Hansen2016\]'s in both; the two agree
/// exactly in c_c, c₁ and the positive weights.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Defaults {
    /// pycma 4.x (`cma/sigma_adaptation.py`, `CMAAdaptSigmaCSA.compute_cs` / `compute_damps`):
    /// `c_σ = min(½, (μ_eff + 2)/(n + μ_eff + 3))` and
    /// `d_σ = 1 + c_σ + 2·max(0, d_in·√((μ_eff − 1)/(n + 1)) − 1)` with
    /// `d_in = max(1, 3·(1 − 2^(−n/9)))`. For large populations the cap on c_σ and the factor
    /// d_in shrink σ more slowly, which is what lets IPOP find Rastrigin's optimum at smaller λ.
    /// c_μ's numerator is `μ_eff − 1.75 + 1/μ_eff` (`options_parameters.py`, `rankmu_offset`).
    #[default]
    Pycma,
    /// \[Hansen2016\] eq. (55) and Table 1: `c_σ = (μ_eff + 2)/(n + μ_eff + 5)`,
    /// `d_σ = 1 + 2·max(0, √((μ_eff − 1)/(n + 1)) − 1) + c_σ`, and eq. (58) for c_μ.
    Tutorial,
}

/// Derived, fixed strategy parameters for a problem of dimension `n` and population `λ`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Params {
    /// Dimension of the search (free variables).
    pub n: usize,
    /// Population size λ.
    pub lambda: usize,
    /// Parent number μ = ⌊λ/2⌋.
    pub mu: usize,
    /// Recombination weights, length λ: μ positive ones summing to 1, then λ−μ negative ones
    /// (zero when active CMA is off).
    pub weights: Vec<f64>,
    /// Variance-effective selection mass of the positive weights, μ_eff.
    pub mu_eff: f64,
    /// Learning rate for the mean, c_m = 1.
    pub c_m: f64,
    /// Cumulation constant for the step-size path, c_σ.
    pub c_sigma: f64,
    /// Step-size damping d_σ.
    pub d_sigma: f64,
    /// Cumulation constant for the rank-one path, c_c.
    pub c_c: f64,
    /// Rank-one learning rate c₁.
    pub c_1: f64,
    /// Rank-μ learning rate c_μ.
    pub c_mu: f64,
    /// E‖N(0, I)‖ ≈ √n (1 − 1/(4n) + 1/(21n²)).
    pub chi_n: f64,
    /// Generations between eigendecompositions of C: by default
    /// `max(1, ⌊1/(n·(c₁ + c_μ))⌋)`, ten times \[Hansen2016\] App. B.2's interval (see
    /// [`crate::CmaesConfig::eigen_interval`]).
    pub eigen_gap: u64,
}

impl Params {
    /// The defaults for dimension `n`, population `lambda` (`None`: `4 + ⌊3 ln n⌋`), with or
    /// without active (negative) weights, with the step-size control of `defaults`.
    pub fn new(n: usize, lambda: Option<usize>, active: bool, defaults: Defaults) -> Params {
        let nf = n as f64;
        let lambda = lambda.unwrap_or(4 + (3.0 * nf.ln()).floor() as usize); // eq. (48)
        let mu = lambda / 2;
        // Preliminary weights w'_i = ln((λ+1)/2) − ln i, eq. (49).
        let raw: Vec<f64> = (1..=lambda)
            .map(|i| ((lambda as f64 + 1.0) / 2.0).ln() - (i as f64).ln())
            .collect();
        let pos_sum: f64 = raw[..mu].iter().sum();
        let pos_sq: f64 = raw[..mu].iter().map(|w| w * w).sum();
        let mu_eff = pos_sum * pos_sum / pos_sq; // eq. (8)
        let neg_sum: f64 = raw[mu..].iter().map(|w| w.abs()).sum();
        let neg_sq: f64 = raw[mu..].iter().map(|w| w * w).sum();
        let mu_eff_neg = if neg_sq > 0.0 {
            neg_sum * neg_sum / neg_sq
        } else {
            0.0
        };

        let alpha_cov = 2.0;
        let c_c = (4.0 + mu_eff / nf) / (nf + 4.0 + 2.0 * mu_eff / nf); // eq. (56)
        let (c_sigma, d_sigma) = match defaults {
            Defaults::Pycma => {
                let c_sigma = ((mu_eff + 2.0) / (nf + mu_eff + 3.0)).min(0.5);
                let d_in = (3.0 * (1.0 - 0.5f64.powf(nf / 9.0))).max(1.0);
                let inner = d_in * ((mu_eff - 1.0) / (nf + 1.0)).sqrt() - 1.0;
                (c_sigma, 1.0 + c_sigma + 2.0 * inner.max(0.0))
            }
            Defaults::Tutorial => {
                let c_sigma = (mu_eff + 2.0) / (nf + mu_eff + 5.0); // eq. (55)
                let inner = ((mu_eff - 1.0) / (nf + 1.0)).sqrt() - 1.0;
                (c_sigma, 1.0 + 2.0 * inner.max(0.0) + c_sigma)
            }
        };
        let c_1 = alpha_cov / ((nf + 1.3).powi(2) + mu_eff); // eq. (57)
        // eq. (58); pycma adds its `rankmu_offset` of ¼ to the numerator's μ_eff − 2.
        let rankmu_offset = match defaults {
            Defaults::Pycma => 0.25,
            Defaults::Tutorial => 0.0,
        };
        let c_mu = (1.0 - c_1).min(
            alpha_cov * (rankmu_offset + mu_eff - 2.0 + 1.0 / mu_eff)
                / ((nf + 2.0).powi(2) + alpha_cov * mu_eff / 2.0),
        );

        // Final weights, eq. (53): positive ones sum to 1, negative ones scaled by the smallest
        // of α_μ⁻ (50), α_μeff⁻ (51) and α_posdef⁻ (52).
        let alpha_mu_neg = 1.0 + c_1 / c_mu;
        let alpha_mueff_neg = 1.0 + 2.0 * mu_eff_neg / (mu_eff + 2.0);
        let alpha_posdef_neg = (1.0 - c_1 - c_mu) / (nf * c_mu);
        let neg_scale = alpha_mu_neg.min(alpha_mueff_neg).min(alpha_posdef_neg);
        let weights = raw
            .iter()
            .enumerate()
            .map(|(i, &w)| {
                if i < mu {
                    w / pos_sum
                } else if active && neg_sum > 0.0 {
                    neg_scale * w / neg_sum
                } else {
                    0.0
                }
            })
            .collect();
        let chi_n = nf.sqrt() * (1.0 - 1.0 / (4.0 * nf) + 1.0 / (21.0 * nf * nf));
        let eigen_gap = ((1.0 / (nf * (c_1 + c_mu))).floor() as u64).max(1);
        Params {
            n,
            lambda,
            mu,
            weights,
            mu_eff,
            c_m: 1.0,
            c_sigma,
            d_sigma,
            c_c,
            c_1,
            c_mu,
            chi_n,
            eigen_gap,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn defaults_for_n10_match_the_tutorial_formulas() {
        let p = Params::new(10, None, true, Defaults::Tutorial);
        assert_eq!(p.lambda, 10);
        assert_eq!(p.mu, 5);
        let pos: f64 = p.weights[..5].iter().sum();
        assert!((pos - 1.0).abs() < 1e-15);
        assert!(p.weights[..5].windows(2).all(|w| w[0] > w[1]));
        assert!(p.weights[5..].iter().all(|&w| w < 0.0));
        // μ_eff for λ = 10 is about 3.17.
        assert!((p.mu_eff - 3.1672).abs() < 1e-3, "{}", p.mu_eff);
        // The negative weights respect positive definiteness: c1 + cμ Σw⁻·n·... bound (52).
        let neg: f64 = p.weights[5..].iter().map(|w| w.abs()).sum();
        assert!(neg <= (1.0 - p.c_1 - p.c_mu) / (10.0 * p.c_mu) + 1e-12);
        let passive = Params::new(10, None, false, Defaults::Tutorial);
        assert!(passive.weights[5..].iter().all(|&w| w == 0.0));
    }

    /// c_σ, d_σ, c₁, c_μ and c_c against pycma 4.6.0's (printed by `CMAEvolutionStrategy`'s
    /// `adapt_sigma.cs`, `adapt_sigma.damps`, `sp.c1`, `sp.cmu`, `sp.cc` after one `ask`).
    #[test]
    fn pycma_defaults_match_pycma_4_6() {
        #[rustfmt::skip]
        let cases: [(usize, Option<usize>, [f64; 5]); 7] = [
            (10, None, [0.3196142529106334, 1.3196142529106334, 0.015283824524751714, 0.02355177665041747, 0.29499038303562225]),
            (10, Some(40), [0.5, 2.619595444634376, 0.014388542820040108, 0.12424101011712727, 0.3155196710809971]),
            (10, Some(160), [0.5, 5.750205205235628, 0.011759610851068563, 0.43627483407286, 0.3665286336647937]),
            (10, Some(320), [0.5, 8.30360159312711, 0.009487963844573058, 0.7165495763291716, 0.40202698548681226]),
            (40, None, [0.13758496613517535, 1.1375849661351753, 0.0011694327252618397, 0.003405219643706347, 0.09300921663424917]),
            (100, None, [0.06564698489582318, 1.0656469848958232, 0.000194802926953566, 0.0006806381419706107, 0.03891342005784185]),
            (2, None, [0.5, 1.5, 0.1548153998964136, 0.08559277942666424, 0.6245545390268264]),
        ];
        for (n, lambda, want) in cases {
            let p = Params::new(n, lambda, true, Defaults::Pycma);
            let got = [p.c_sigma, p.d_sigma, p.c_1, p.c_mu, p.c_c];
            for (name, (g, w)) in ["c_sigma", "d_sigma", "c_1", "c_mu", "c_c"]
                .iter()
                .zip(got.iter().zip(want))
            {
                assert!(
                    (g - w).abs() <= 1e-13 * w,
                    "n = {n}, λ = {lambda:?}: {name} {g} vs pycma {w}"
                );
            }
        }
    }

    /// The recombination weights (first, last, sum of the negative ones) against pycma 4.6.0's
    /// `sp.weights`: its negative weights follow from its c_μ.
    #[test]
    fn pycma_weights_match_pycma_4_6() {
        #[rustfmt::skip]
        let cases: [(usize, Option<usize>, [f64; 3]); 3] = [
            (10, None, [0.45627264690340597, -0.5497499176973853, -1.648945714440647]),
            (10, Some(160), [0.056705023332224894, -0.0028261445808613777, -0.12651785341895064]),
            (100, None, [0.3150958752676225, -0.26172644923877597, -1.2862063039687501]),
        ];
        for (n, lambda, want) in cases {
            let p = Params::new(n, lambda, true, Defaults::Pycma);
            let neg: f64 = p.weights.iter().filter(|&&w| w < 0.0).sum();
            let got = [p.weights[0], p.weights[p.lambda - 1], neg];
            for (g, w) in got.iter().zip(want) {
                assert!(
                    (g - w).abs() <= 1e-13 * w.abs(),
                    "n = {n}, λ = {lambda:?}: {got:?} vs pycma {want:?}"
                );
            }
        }
    }

    #[test]
    fn the_default_eigen_gap_is_ten_times_the_tutorial_interval() {
        for (n, want) in [(2, 2), (10, 2), (20, 3), (40, 5), (100, 11)] {
            let p = Params::new(n, None, true, Defaults::Pycma);
            let tutorial = 1.0 / (10.0 * n as f64 * (p.c_1 + p.c_mu));
            assert_eq!(
                p.eigen_gap, want,
                "n = {n} (tutorial interval {tutorial:.2})"
            );
            assert_eq!(p.eigen_gap, ((10.0 * tutorial).floor() as u64).max(1));
        }
        // Large populations learn fast: C is decomposed every generation.
        assert_eq!(
            Params::new(10, Some(160), true, Defaults::Pycma).eigen_gap,
            1
        );
    }
}
