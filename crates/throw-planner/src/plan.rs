//! What a plan is: the configuration, its predicted and corrected landing, the release, a
//! feasibility report and the trajectory at the control rate.

use std::io::Write;
use std::path::Path;

use ballistic_fwd::{Prediction, ThrowConfiguration};
use bezier_traj::{Event, Samples};
use serde::{Deserialize, Serialize};

use crate::error::{DataError, PlanError};

/// The name of the trajectory event at which to send the hand's open command.
pub const OPEN_HAND: &str = "open_hand";

/// Where the search started.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Start {
    /// The planner's source configuration.
    Source,
    /// A template of the library.
    Template {
        /// Its index in the library.
        index: usize,
        /// Its landing \[m\].
        landing: [f64; 2],
    },
}

/// One joint's extremes over the whole throw against its URDF limits, computed exactly (roots
/// of the curve's derivative polynomials, not samples).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct JointMargins {
    /// The joint.
    pub name: String,
    /// Smallest and largest position reached [rad or m].
    pub position_range: [f64; 2],
    /// The joint's position limits [rad or m].
    pub position_limits: [f64; 2],
    /// Distance to the nearer position limit (negative: violated) [rad or m].
    pub position_margin: f64,
    /// Largest `|q'|` reached [rad/s or m/s].
    pub peak_velocity: f64,
    /// The joint's velocity limit [rad/s or m/s].
    pub velocity_limit: f64,
    /// `velocity_limit − peak_velocity` (negative: violated) [rad/s or m/s].
    pub velocity_margin: f64,
    /// The smaller of the two margins as a fraction of the limit (position margin over the
    /// joint's range, velocity margin over the velocity limit).
    pub relative_margin: f64,
}

/// Margins of a throw to every position and velocity limit.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Feasibility {
    /// Per joint, in chain order.
    pub joints: Vec<JointMargins>,
    /// The smallest [`JointMargins::relative_margin`] (negative: a limit is violated).
    pub min_relative_margin: f64,
    /// The Eq. 10 penalty of the throw in the planner's encoding (0: every parameter in range and
    /// every constraint met).
    pub penalty: f64,
    /// How close the arm comes to the keep-out planes at any control tick (`None`: nothing to
    /// keep clear of, [`crate::KeepOutConfig`]).
    #[serde(default)]
    pub clearance: Option<crate::keep_out::Clearance>,
}

/// Which limit of a joint binds.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum LimitKind {
    /// The position limit (margin relative to the joint's range).
    Position,
    /// The velocity limit (margin relative to the limit).
    Velocity,
}

/// A margin as a fraction of its limit's size: ∞ for an unbounded limit that holds, −1 for one
/// that is broken.
pub(crate) fn relative(margin: f64, size: f64) -> f64 {
    if size.is_finite() && size > 0.0 {
        margin / size
    } else if margin < 0.0 {
        -1.0
    } else {
        f64::INFINITY
    }
}

impl JointMargins {
    /// Which of the joint's limits is nearer, relative to its size.
    pub fn binding_limit(&self) -> LimitKind {
        let range = self.position_limits[1] - self.position_limits[0];
        if relative(self.velocity_margin, self.velocity_limit)
            <= relative(self.position_margin, range)
        {
            LimitKind::Velocity
        } else {
            LimitKind::Position
        }
    }
}

impl Feasibility {
    /// The joint nearest to one of its limits (relative to the limit's size) and which limit
    /// that is; `None` for a chain without joints.
    pub fn tightest(&self) -> Option<(&JointMargins, LimitKind)> {
        self.joints
            .iter()
            .min_by(|a, b| a.relative_margin.total_cmp(&b.relative_margin))
            .map(|j| (j, j.binding_limit()))
    }

    /// True when every limit holds and the penalty is zero.
    pub fn is_feasible(&self) -> bool {
        self.min_relative_margin >= 0.0 && self.penalty == 0.0
    }
}

/// A planned throw. Serialises (JSON, [`Self::save`] / [`Self::load`]) without the sampled
/// trajectory, which has its own exports and is rebuilt from the configuration by
/// [`Self::resample`].
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ThrowPlan {
    /// The target \[m\].
    pub target: [f64; 2],
    /// The configuration to throw.
    pub configuration: ThrowConfiguration,
    /// The forward model's landing `g(c)` \[m\].
    pub predicted_landing: [f64; 2],
    /// The corrected landing `n(g(c))` (equal to the prediction without a correction) \[m\].
    pub corrected_landing: [f64; 2],
    /// Everything the forward model predicted (release state, flight).
    pub prediction: Prediction,
    /// The hand's opening delay this plan was timed for ([`PlannerConfig::opening_delay`])
    /// \[s\].
    ///
    /// [`PlannerConfig::opening_delay`]: crate::PlannerConfig::opening_delay
    pub opening_delay: f64,
    /// When to send the hand's open command, from the trajectory's start \[s\]: the planned
    /// release instant (`prediction.release.planned_time`) minus the opening delay. Negative:
    /// that long before the motion starts. It is also the `open_hand` event of the trajectory
    /// exports.
    pub open_command_time: f64,
    /// Margins to the limits.
    pub feasibility: Feasibility,
    /// Where the search started.
    pub start: Start,
    /// Forward-model evaluations spent.
    pub evaluations: u64,
    /// CMA-ES generations spent.
    pub generations: u64,
    /// Restarts needed.
    pub restarts: u32,
    /// The joint trajectory at the planner's control rate (`t, q, q', q''` per joint), with the
    /// `open_hand` event. Not stored: empty in a plan read back until [`Self::resample`].
    #[serde(skip)]
    pub trajectory: Samples,
    /// `∂g/∂t`: how far the forward model's landing moves per second that the hand opens later
    /// \[m/s\] (the release-timing jitter's lever; see [`Self::hit_probability`]).
    #[serde(default)]
    pub release_time_sensitivity: [f64; 2],
    /// `∂²g/∂t²` \[m/s²\]: the second order of the same (the landing-vs-release-time curve
    /// bends within the jitter's ±30 ms).
    #[serde(default)]
    pub release_time_curvature: [f64; 2],
}

impl ThrowPlan {
    /// Samples the configuration's joint trajectory at `rate_hz` into [`Self::trajectory`], with
    /// the `open_hand` event at [`Self::open_command_time`]: what the planner did, for a plan
    /// read back from a file.
    pub fn resample(&mut self, rate_hz: f64) -> Result<(), PlanError> {
        let mut trajectory = self.configuration.trajectory()?.sample(rate_hz)?;
        trajectory.events.push(Event {
            name: OPEN_HAND.into(),
            time: self.open_command_time,
        });
        self.trajectory = trajectory;
        Ok(())
    }

    /// The plan as JSON (everything but the sampled trajectory).
    pub fn to_json(&self) -> Result<String, DataError> {
        Ok(serde_json::to_string_pretty(self)?)
    }

    /// Reads a plan written by [`Self::to_json`]: unknown fields, non-finite landings and a
    /// configuration that does not make a trajectory are errors. The trajectory is empty until
    /// [`Self::resample`].
    pub fn from_json(text: &str) -> Result<ThrowPlan, DataError> {
        let plan: ThrowPlan = serde_json::from_str(text)?;
        let numbers = [
            plan.target,
            plan.predicted_landing,
            plan.corrected_landing,
            plan.release_time_sensitivity,
            plan.release_time_curvature,
        ];
        if !(numbers.iter().flatten().all(|v| v.is_finite())
            && plan.opening_delay.is_finite()
            && plan.open_command_time.is_finite())
        {
            return Err(DataError::NonFinite {
                what: "plan".to_string(),
            });
        }
        plan.configuration.trajectory()?;
        Ok(plan)
    }

    /// Writes the plan to a JSON file (atomically: the old file or the new one, never half).
    pub fn save(&self, path: impl AsRef<Path>) -> Result<(), DataError> {
        crate::files::write_atomically(path.as_ref(), self.to_json()?.as_bytes())
    }

    /// Reads a plan from a JSON file written by [`Self::save`].
    pub fn load(path: impl AsRef<Path>) -> Result<ThrowPlan, DataError> {
        ThrowPlan::from_json(&crate::files::read_to_string(path.as_ref())?)
    }

    /// The RMS shift of the landing under a release-timing jitter of standard deviation
    /// `release_jitter` \[s\], to second order: `√(σₜ²|g′|² + ¾σₜ⁴|g″|²)` \[m\] with `g′`, `g″` the
    /// landing's first and second derivative in the release time.
    pub fn jitter_spread(&self, release_jitter: f64) -> f64 {
        let (s, c) = (self.release_time_sensitivity, self.release_time_curvature);
        let var = release_jitter * release_jitter;
        (var * (s[0] * s[0] + s[1] * s[1]) + 0.75 * var * var * (c[0] * c[0] + c[1] * c[1])).sqrt()
    }

    /// The probability that the throw lands within `radius` of the target under a
    /// release-timing jitter of standard deviation `release_jitter` \[s\] and no other noise:
    /// the landing `o + g′·δ + ½g″·δ²` (`o` the corrected landing's offset from the target,
    /// `δ ~ N(0, σₜ²)`), integrated over `δ` within ±8σₜ (4001 points; within 1e-3 of the
    /// exact integral). 1 or 0 without jitter.
    pub fn hit_probability(&self, radius: f64, release_jitter: f64) -> f64 {
        let o = [
            self.corrected_landing[0] - self.target[0],
            self.corrected_landing[1] - self.target[1],
        ];
        let (s, c) = (self.release_time_sensitivity, self.release_time_curvature);
        let inside = |d: f64| {
            let x = o[0] + s[0] * d + 0.5 * c[0] * d * d;
            let y = o[1] + s[1] * d + 0.5 * c[1] * d * d;
            x * x + y * y <= radius * radius
        };
        if !(release_jitter > 0.0 && release_jitter.is_finite()) {
            return if inside(0.0) { 1.0 } else { 0.0 };
        }
        // Midpoint rule over the standard normal, normalised by its own sum.
        const N: usize = 4001;
        let (lo, hi) = (-8.0, 8.0);
        let step = (hi - lo) / N as f64;
        let (mut hit, mut all) = (0.0, 0.0);
        for k in 0..N {
            let z = lo + (k as f64 + 0.5) * step;
            let w = (-0.5 * z * z).exp();
            all += w;
            if inside(z * release_jitter) {
                hit += w;
            }
        }
        hit / all
    }

    /// Distance from the corrected landing to the target \[m\].
    pub fn landing_error(&self) -> f64 {
        let [x, y] = self.corrected_landing;
        (x - self.target[0]).hypot(y - self.target[1])
    }

    /// Release speed \[m/s\].
    pub fn release_speed(&self) -> f64 {
        let v = self.prediction.release.velocity;
        (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt()
    }

    /// Release elevation angle above the horizontal \[rad\].
    pub fn release_elevation(&self) -> f64 {
        let v = self.prediction.release.velocity;
        v[2].atan2(v[0].hypot(v[1]))
    }

    /// Writes the trajectory as CSV (`time,<joint>.q,<joint>.qd,<joint>.qdd,…,open_hand`; the
    /// last column is 1 on the tick at which to send the open command).
    pub fn write_trajectory_csv<W: Write>(&self, w: W) -> Result<(), PlanError> {
        Ok(self.trajectory.write_csv(w)?)
    }

    /// Writes the trajectory as JSON in the shape of a ROS `JointTrajectory`, with the
    /// `open_hand` event (`"events": [{"name": "open_hand", "time": t}]`).
    pub fn write_trajectory_json<W: Write>(&self, w: W) -> Result<(), PlanError> {
        Ok(self.trajectory.write_json(w)?)
    }

    /// Writes the trajectory as a ROS 2 `control_msgs/action/FollowJointTrajectory` goal
    /// (`bezier_traj::Samples::write_ros2_goal_json`). The hand's open command is not part of
    /// it: send it [`Self::open_command_time`] after the motion starts.
    pub fn write_ros2_goal_json<W: Write>(&self, w: W) -> Result<(), PlanError> {
        Ok(self.trajectory.write_ros2_goal_json(w)?)
    }
}
