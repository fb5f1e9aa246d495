//! The forward model's settings: the aperture axis, the bin's height, the release search.

use serde::{Deserialize, Serialize};

use crate::effects::Effect;
use crate::error::{Error, check_finite};

/// How the hand's velocity is obtained along the sampled trajectory.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Differentiation {
    /// `J(q) q'` with the analytic joint velocities of the Bézier curves. Default.
    #[default]
    Jacobian,
    /// The paper's: central differences of the sampled hand positions (one-sided at the ends).
    Differencing,
}

/// How the release instant (the peak of the speed along the aperture axis) is searched for.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case", deny_unknown_fields)]
pub enum PeakSearch {
    /// The default: the exact local maximum, so that `g` is smooth in `c`.
    ///
    /// The speed along the aperture axis `s(t) = v·a` and its analytic time derivative
    /// `s' = a_p·a + v·(ω × a)` (point acceleration `a_p`, angular velocity `ω`) are evaluated
    /// on an equally spaced grid over the throw, plus both sides of every active joint's end time
    /// (where its acceleration, and so `s'`, jumps). Every grid interval where `s'`
    /// changes sign from `+` to `−` brackets a local maximum; Brent's method finds the root of
    /// `s'` in it to 1e-12 s, and the highest of these maxima is the release. Because the
    /// brackets come from the sign of `s'` rather than from the best sample, a coarse grid finds
    /// every maximum wider than its spacing.
    Refined {
        /// Grid intervals per duration of the shortest active joint motion (the grid's spacing
        /// is that duration over `grid_points`). Default: 12.
        grid_points: usize,
    },
    /// The paper's (§2-3): sample at `oversampling × control_rate_hz` and take the best sample.
    Sampled {
        /// The robot's control rate \[Hz\]. Default: 100.
        control_rate_hz: f64,
        /// Samples per control tick. Default: 4 (the paper's).
        oversampling: u32,
        /// How the hand velocity at the samples is obtained. Default: `Jacobian`.
        velocity: Differentiation,
    },
}

impl Default for PeakSearch {
    fn default() -> Self {
        PeakSearch::Refined { grid_points: 12 }
    }
}

impl PeakSearch {
    /// The paper's search: 4 × 100 Hz, best sample, with the velocity from `velocity`.
    pub fn paper(velocity: Differentiation) -> PeakSearch {
        PeakSearch::Sampled {
            control_rate_hz: 100.0,
            oversampling: 4,
            velocity,
        }
    }
}

/// Settings of the forward model: the scene, the hand, the peak search and the effects added to
/// the paper's model.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ForwardModelConfig {
    /// Gravitational acceleration `g` \[m/s²\], > 0. Default: 9.81.
    pub gravity: f64,
    /// Height `h` of the bin's opening above the floor \[m\] (Eq. 6). Default: 0.34 (the paper's
    /// bin, §7.4).
    pub bin_height: f64,
    /// The hand's aperture axis in the tool frame (normalised when the model is built).
    /// Default: `[1, 0, 0]`, the tool frame's x axis.
    pub aperture_axis: [f64; 3],
    /// How the release instant is found. Default: [`PeakSearch::Refined`] with 12 intervals.
    pub search: PeakSearch,
    /// Effects of a real throw that the paper's model leaves out ([`Effect`]), any number, at
    /// most one of each. Default: none (the paper's model).
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub effects: Vec<Effect>,
}

impl Default for ForwardModelConfig {
    fn default() -> Self {
        ForwardModelConfig {
            gravity: 9.81,
            bin_height: 0.34,
            aperture_axis: [1.0, 0.0, 0.0],
            search: PeakSearch::default(),
            effects: Vec::new(),
        }
    }
}

impl ForwardModelConfig {
    /// Reads a forward model's settings from JSON (unknown fields are errors, missing ones take
    /// their defaults, e.g. `{"bin_height": 0.5, "effects": [{"release_delay": {"delay":
    /// 0.02}}]}`) and checks them: [`Error::ModelConfigJson`] for JSON that does not parse into
    /// the settings (with its line and column), the errors of [`Self::validate`] for a value out
    /// of range.
    pub fn from_json(text: &str) -> Result<ForwardModelConfig, Error> {
        let c: ForwardModelConfig = serde_json::from_str(text).map_err(Error::ModelConfigJson)?;
        c.validate()?;
        Ok(c)
    }

    /// Checks every setting.
    pub fn validate(&self) -> Result<(), Error> {
        check_finite("gravity", self.gravity)?;
        if self.gravity <= 0.0 {
            return Err(Error::InvalidSetting {
                what: "gravity",
                value: self.gravity,
                reason: "must be > 0 m/s²",
            });
        }
        check_finite("bin height", self.bin_height)?;
        for v in self.aperture_axis {
            check_finite("aperture axis", v)?;
        }
        let norm = kinematics::vector_length(self.aperture_axis);
        if norm < 1e-9 || kinematics::unit_vector(self.aperture_axis).is_none() {
            return Err(Error::InvalidSetting {
                what: "aperture axis length",
                value: norm,
                reason: "must be a nonzero vector",
            });
        }
        match self.search {
            PeakSearch::Refined { grid_points } => {
                if !(2..=100_000).contains(&grid_points) {
                    return Err(Error::InvalidSetting {
                        what: "grid points",
                        value: grid_points as f64,
                        reason: "must be in 2..=100000",
                    });
                }
            }
            PeakSearch::Sampled {
                control_rate_hz,
                oversampling,
                ..
            } => {
                check_finite("control rate", control_rate_hz)?;
                if control_rate_hz <= 0.0 || oversampling == 0 {
                    return Err(Error::InvalidSetting {
                        what: "control rate × oversampling",
                        value: control_rate_hz * f64::from(oversampling),
                        reason: "must be > 0 Hz",
                    });
                }
            }
        }
        Ok(())
    }
}
