//! The throw-to-throw randomness of a robot and of its measurements.

use serde::{Deserialize, Serialize};

use crate::error::{Error, check_range};

/// Standard deviations of everything that varies from one execution of the same plan to the
/// next: the hand's opening time (the paper's dominant source, §7.1), the release speed and
/// direction (the "unmodelled dynamics" of its 0.08 m repeatability), and the measurements.
/// Every draw is Gaussian with zero mean, from the caller's RNG.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct NoiseModel {
    /// The hand's opening time \[s\], in `[0, 0.2]`. Default: 0.014 (AILA's hand, §7.1).
    pub release_jitter: f64,
    /// The release speed, relative \[-\], in `[0, 0.2]`. Default: 0.
    pub speed_noise: f64,
    /// The release direction, about each of two axes across it \[rad\], in `[0, 0.2]`.
    /// Default: 0.
    pub direction_noise: f64,
    /// Each coordinate of the true landing, an isotropic scatter from causes not otherwise
    /// modelled (turbulence, a ball's seams) \[m\], in `[0, 0.5]`. Default: 0.
    pub landing_scatter: f64,
    /// Each coordinate of the measured landing \[m\], in `[0, 0.5]`. Default: 0.01 (a vision
    /// system over the floor, §7.2).
    pub landing_noise: f64,
    /// Each encoder reading \[rad or m\], in `[0, 0.1]`. Default: 1e-4.
    pub encoder_noise: f64,
    /// Each coordinate of an observed release position \[m\], in `[0, 0.1]`. Default: 0.002.
    pub release_position_noise: f64,
    /// Each coordinate of an observed release velocity \[m/s\], in `[0, 1]`. Default: 0.02.
    pub release_velocity_noise: f64,
}

impl Default for NoiseModel {
    fn default() -> Self {
        NoiseModel::paper()
    }
}

impl NoiseModel {
    /// No noise at all: every throw of a plan lands where the truth says.
    pub fn none() -> NoiseModel {
        NoiseModel {
            release_jitter: 0.0,
            speed_noise: 0.0,
            direction_noise: 0.0,
            landing_scatter: 0.0,
            landing_noise: 0.0,
            encoder_noise: 0.0,
            release_position_noise: 0.0,
            release_velocity_noise: 0.0,
        }
    }

    /// The paper's measured noise: 14 ms of opening-time jitter (§7.1) and 1 cm of landing
    /// measurement noise; release speed and direction exact.
    pub fn paper() -> NoiseModel {
        NoiseModel {
            release_jitter: 0.014,
            speed_noise: 0.0,
            direction_noise: 0.0,
            landing_scatter: 0.0,
            landing_noise: 0.01,
            encoder_noise: 1e-4,
            release_position_noise: 0.002,
            release_velocity_noise: 0.02,
        }
    }

    /// Checks every setting.
    pub fn validate(&self) -> Result<(), Error> {
        const WHY: &str = "must be a finite standard deviation in its documented range";
        check_range("release_jitter", self.release_jitter, (0.0, 0.2), WHY)?;
        check_range("speed_noise", self.speed_noise, (0.0, 0.2), WHY)?;
        check_range("direction_noise", self.direction_noise, (0.0, 0.2), WHY)?;
        check_range("landing_scatter", self.landing_scatter, (0.0, 0.5), WHY)?;
        check_range("landing_noise", self.landing_noise, (0.0, 0.5), WHY)?;
        check_range("encoder_noise", self.encoder_noise, (0.0, 0.1), WHY)?;
        check_range(
            "release_position_noise",
            self.release_position_noise,
            (0.0, 0.1),
            WHY,
        )?;
        check_range(
            "release_velocity_noise",
            self.release_velocity_noise,
            (0.0, 1.0),
            WHY,
        )
    }
}
