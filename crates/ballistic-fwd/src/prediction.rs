//! What a prediction reports: every stage's output.

use std::io::Write;

use serde::{Deserialize, Serialize};

/// The ball's state when it leaves the hand (§3), in the world frame (the paper's frame R:
/// origin on the ground below the robot, x forward, y left, z up).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct ReleaseState {
    /// When the ball leaves the hand, from the start of the throw \[s\]: the planned instant
    /// plus any modelled release delay (the `release_delay` effect). Not when to tell the hand
    /// to open: that is the plan's `open_command_time` (the planned instant minus the hand's
    /// opening delay). Read as `"time"` from files written before it was named.
    #[serde(alias = "time")]
    pub leave_time: f64,
    /// The planned release instant: the peak of the commanded speed along the aperture axis
    /// (§3) \[s\]. A hand that takes `opening_delay` to open is told to open that long before
    /// it (the plan's `open_command_time`).
    pub planned_time: f64,
    /// Ball centre `p₀ = (x₀, y₀, z₀)` \[m\] (Eq. 5).
    pub position: [f64; 3],
    /// Ball velocity `ṗ₀ = (ẋ₀, ẏ₀, ż₀)` \[m/s\] (Eq. 5), by the release rule.
    pub velocity: [f64; 3],
    /// The hand's full velocity at the ball's centre, `J(q) q'` \[m/s\].
    pub hand_velocity: [f64; 3],
    /// The unit aperture axis in the world frame.
    pub aperture_axis: [f64; 3],
    /// The hand's speed along the aperture axis, `hand_velocity · aperture_axis` \[m/s\].
    pub speed_along_axis: f64,
    /// The ball's angular velocity \[rad/s\]: the hand's, plus any finger-slip spin (it acts
    /// only through the Magnus force of the `drag` effect).
    pub spin: [f64; 3],
}

/// The ball's flight from release to the bin height (Eq. 5-7).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct FlightState {
    /// Time of flight `t_pred` from release to the descending crossing of `z = h` \[s\] (Eq. 6).
    pub time: f64,
    /// The highest point of the flight \[m\] (the release point if the ball starts downward).
    pub apex: [f64; 3],
    /// Where the ball crosses `z = h` going down \[m\] (Eq. 7, with `z = h`).
    pub impact: [f64; 3],
    /// Its velocity there \[m/s\].
    pub impact_velocity: [f64; 3],
}

/// The forward model's answer `g(c)` for one throw configuration, with every stage's output.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Prediction {
    /// Release (after the release stage's effects).
    pub release: ReleaseState,
    /// Flight to the bin height.
    pub flight: FlightState,
    /// The landing point `q_pred = (x, y)` as the measuring stage reports it \[m\] (Eq. 7).
    pub landing: [f64; 2],
}

/// The hand (ball centre) sampled along a throw, for plots.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct HandTrace {
    /// Sample times \[s\].
    pub time: Vec<f64>,
    /// Ball centre carried by the hand \[m\].
    pub position: Vec<[f64; 3]>,
    /// Its velocity `J(q) q'` \[m/s\].
    pub velocity: Vec<[f64; 3]>,
    /// The unit aperture axis.
    pub aperture_axis: Vec<[f64; 3]>,
    /// Speed along the aperture axis \[m/s\].
    pub speed_along_axis: Vec<f64>,
}

impl HandTrace {
    /// Number of samples.
    pub fn len(&self) -> usize {
        self.time.len()
    }

    /// True when there are no samples.
    pub fn is_empty(&self) -> bool {
        self.time.is_empty()
    }

    /// Writes CSV with the header `time,x,y,z,vx,vy,vz,ax,ay,az,speed_along_axis`.
    pub fn write_csv<W: Write>(&self, mut w: W) -> std::io::Result<()> {
        writeln!(w, "time,x,y,z,vx,vy,vz,ax,ay,az,speed_along_axis")?;
        for k in 0..self.len() {
            let (p, v, a) = (self.position[k], self.velocity[k], self.aperture_axis[k]);
            writeln!(
                w,
                "{},{},{},{},{},{},{},{},{},{},{}",
                self.time[k],
                p[0],
                p[1],
                p[2],
                v[0],
                v[1],
                v[2],
                a[0],
                a[1],
                a[2],
                self.speed_along_axis[k]
            )?;
        }
        w.flush()
    }
}
