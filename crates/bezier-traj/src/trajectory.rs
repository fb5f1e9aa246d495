//! A multi-joint trajectory over a common duration, sampling at a control rate, and export.

use std::io::Write;

use serde::{Deserialize, Serialize};

use crate::curve::{JointCurve, JointState};
use crate::error::{Error, check_finite};

/// How one joint moves during a trajectory.
// A curve carries its power-basis polynomials inline so that evaluation touches one cache line
// run; boxing it would add an indirection per joint and tick.
#[allow(clippy::large_enum_variant)]
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum JointMotion {
    /// An active joint following a Bézier curve (at rest before and after it).
    Curve(JointCurve),
    /// An inactive joint held at one position for the whole duration (§2) [rad or m].
    Constant(f64),
}

impl JointMotion {
    /// State at `time` \[s\].
    #[inline]
    pub fn state_at(&self, time: f64) -> JointState {
        match self {
            JointMotion::Curve(c) => c.state_at(time),
            JointMotion::Constant(q) => JointState {
                q: *q,
                qd: 0.0,
                qdd: 0.0,
            },
        }
    }
}

/// One curve or one constant per joint over a common duration `[0, T]`.
///
/// The joint order is the caller's (for a robot: its kinematic chain order). Every curve must lie
/// inside `[0, T]`; after its end a joint rests at its end position.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(try_from = "TrajectorySpec", into = "TrajectorySpec")]
pub struct Trajectory {
    duration: f64,
    joints: Vec<JointMotion>,
    names: Vec<String>,
}

#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct TrajectorySpec {
    duration: f64,
    #[serde(default)]
    joint_names: Vec<String>,
    joints: Vec<JointMotion>,
}

impl TryFrom<TrajectorySpec> for Trajectory {
    type Error = Error;
    fn try_from(s: TrajectorySpec) -> Result<Self, Error> {
        let t = Trajectory::new(s.duration, s.joints)?;
        if s.joint_names.is_empty() {
            Ok(t)
        } else {
            t.with_joint_names(s.joint_names)
        }
    }
}

impl From<Trajectory> for TrajectorySpec {
    fn from(t: Trajectory) -> Self {
        TrajectorySpec {
            duration: t.duration,
            joint_names: t.names,
            joints: t.joints,
        }
    }
}

impl Trajectory {
    /// A trajectory of `duration` \[s\] with one motion per joint; joints are named `joint_0`, ….
    pub fn new(duration: f64, joints: Vec<JointMotion>) -> Result<Self, Error> {
        check_finite("duration", duration)?;
        if duration <= 0.0 {
            return Err(Error::InvalidDuration(duration));
        }
        if joints.is_empty() {
            return Err(Error::NoJoints);
        }
        for (joint, m) in joints.iter().enumerate() {
            match m {
                JointMotion::Curve(c) => {
                    let (start, end) = (c.start_time(), c.end_time());
                    // Allow rounding of a curve that was scaled to end exactly at `duration`.
                    if start < 0.0 || end > duration * (1.0 + 1e-12) {
                        return Err(Error::CurveOutsideDuration {
                            joint,
                            start,
                            end,
                            duration,
                        });
                    }
                }
                JointMotion::Constant(q) => {
                    check_finite("constant joint position", *q)?;
                }
            }
        }
        let names = (0..joints.len()).map(|i| format!("joint_{i}")).collect();
        Ok(Trajectory {
            duration,
            joints,
            names,
        })
    }

    /// The same trajectory with the given joint names (one per joint, for export).
    pub fn with_joint_names(mut self, names: Vec<String>) -> Result<Self, Error> {
        if names.len() != self.joints.len() {
            return Err(Error::DimensionMismatch {
                what: "joint names",
                expected: self.joints.len(),
                got: names.len(),
            });
        }
        self.names = names;
        Ok(self)
    }

    /// Duration `T` \[s\].
    pub fn duration(&self) -> f64 {
        self.duration
    }

    /// Number of joints.
    pub fn dof(&self) -> usize {
        self.joints.len()
    }

    /// The joints' motions, in order.
    pub fn joints(&self) -> &[JointMotion] {
        &self.joints
    }

    /// The joints' names, in order.
    pub fn joint_names(&self) -> &[String] {
        &self.names
    }

    /// Positions, velocities and accelerations of every joint at `time` \[s\], written to
    /// `q`, `qd`, `qdd` (each of length [`Self::dof`]).
    pub fn state_into(
        &self,
        time: f64,
        q: &mut [f64],
        qd: &mut [f64],
        qdd: &mut [f64],
    ) -> Result<(), Error> {
        check_finite("time", time)?;
        for (what, len) in [("q", q.len()), ("qd", qd.len()), ("qdd", qdd.len())] {
            self.check_len(what, len, self.dof())?;
        }
        for (i, m) in self.joints.iter().enumerate() {
            let s = m.state_at(time);
            (q[i], qd[i], qdd[i]) = (s.q, s.qd, s.qdd);
        }
        Ok(())
    }

    fn check_len(&self, what: &'static str, got: usize, expected: usize) -> Result<(), Error> {
        if got == expected {
            Ok(())
        } else {
            Err(Error::DimensionMismatch {
                what,
                expected,
                got,
            })
        }
    }

    /// Number of control ticks at `rate_hz`: ticks `k / rate` for `k = 0 ..= ceil(T·rate)`, so the
    /// last tick is at or just past the end (where every joint is at rest).
    pub fn tick_count(&self, rate_hz: f64) -> Result<usize, Error> {
        check_finite("control rate", rate_hz)?;
        if rate_hz <= 0.0 {
            return Err(Error::InvalidRate(rate_hz));
        }
        // Tolerate rounding in T·rate so that 1.5 s at 100 Hz gives exactly 151 ticks.
        let n = (self.duration * rate_hz * (1.0 - 1e-12)).ceil();
        check_samples_count(n + 1.0)?;
        Ok(n as usize + 1)
    }

    /// Buffers sized for sampling at `rate_hz` (allocates once; reuse with
    /// [`Self::sample_into`]).
    pub fn make_samples(&self, rate_hz: f64) -> Result<Samples, Error> {
        let n = self.tick_count(rate_hz)?;
        let dof = self.dof();
        Ok(Samples {
            joint_names: self.names.clone(),
            rate_hz,
            time: vec![0.0; n],
            positions: vec![0.0; n * dof],
            velocities: vec![0.0; n * dof],
            accelerations: vec![0.0; n * dof],
            events: Vec::new(),
        })
    }

    /// Samples every joint at the control ticks of `rate_hz` by exact time inversion, into
    /// `out` (sized by [`Self::make_samples`] for the same rate). Allocates nothing.
    ///
    /// Each joint's inversion is warm-started at the previous tick's phase, so a tick costs one
    /// or two Newton steps.
    pub fn sample_into(&self, rate_hz: f64, out: &mut Samples) -> Result<(), Error> {
        let n = self.tick_count(rate_hz)?;
        self.check_samples(n, out)?;
        out.fill_ticks(rate_hz);
        let dof = self.dof();
        for (j, m) in self.joints.iter().enumerate() {
            // Warm start: predict this tick's phase from the last one, u + Δt / (dt/du).
            let (mut u_prev, mut t_prev) = (f64::NAN, 0.0);
            for k in 0..n {
                let s = match m {
                    JointMotion::Curve(c) => {
                        let t = out.time[k];
                        let (s, u) = c.state_after(t, t_prev, u_prev);
                        (u_prev, t_prev) = (u, t);
                        s
                    }
                    JointMotion::Constant(_) => m.state_at(0.0),
                };
                out.set(k, j, dof, s);
            }
        }
        Ok(())
    }

    /// Samples with the paper's scheme (§2): each curve is evaluated at `u` spaced uniformly with
    /// 4× as many samples as control ticks over its span (`oversampling = 4` reproduces the paper),
    /// and `q`, `q'`, `q''` are interpolated linearly in `t` onto the control ticks. Allocates
    /// nothing.
    ///
    /// This is an approximation of [`Self::sample_into`]: the position error of the linear
    /// interpolation is at most `max|d²q/dt²|·Δt²/8` for the widest spacing `Δt` of the `t(uₖ)`
    /// samples (tested), which for a throw sampled at 100 Hz is in the micro-radian range.
    pub fn sample_paper_into(
        &self,
        rate_hz: f64,
        oversampling: usize,
        out: &mut Samples,
    ) -> Result<(), Error> {
        let n = self.tick_count(rate_hz)?;
        self.check_samples(n, out)?;
        if oversampling == 0 {
            return Err(Error::InvalidRate(0.0));
        }
        check_samples_count(n as f64 * oversampling as f64)?;
        out.fill_ticks(rate_hz);
        let dof = self.dof();
        for (j, m) in self.joints.iter().enumerate() {
            let JointMotion::Curve(c) = m else {
                for k in 0..n {
                    let s = m.state_at(0.0);
                    out.set(k, j, dof, s);
                }
                continue;
            };
            let span = c.end_time() - c.start_time();
            let m_samples = ((span * rate_hz * oversampling as f64).ceil() as usize).max(1);
            let at = |i: usize| {
                let u = i as f64 / m_samples as f64;
                (c.point_at_phase(u).0, c.state_at_phase(u))
            };
            let mut i = 0;
            let (mut ta, mut sa) = at(0);
            let (mut tb, mut sb) = at(1);
            for k in 0..n {
                let t = out.time[k];
                let s = if t <= c.start_time() || t >= c.end_time() {
                    c.state_at(t)
                } else {
                    while tb < t && i + 1 < m_samples {
                        i += 1;
                        (ta, sa) = (tb, sb);
                        (tb, sb) = at(i + 1);
                    }
                    let w = ((t - ta) / (tb - ta)).clamp(0.0, 1.0);
                    JointState {
                        q: sa.q + w * (sb.q - sa.q),
                        qd: sa.qd + w * (sb.qd - sa.qd),
                        qdd: sa.qdd + w * (sb.qdd - sa.qdd),
                    }
                };
                out.set(k, j, dof, s);
            }
        }
        Ok(())
    }

    fn check_samples(&self, n: usize, out: &Samples) -> Result<(), Error> {
        let dof = self.dof();
        self.check_len("sample times", out.time.len(), n)?;
        self.check_len("sample positions", out.positions.len(), n * dof)?;
        self.check_len("sample velocities", out.velocities.len(), n * dof)?;
        self.check_len("sample accelerations", out.accelerations.len(), n * dof)
    }

    /// Samples at `rate_hz` into new buffers (convenience over [`Self::sample_into`]).
    pub fn sample(&self, rate_hz: f64) -> Result<Samples, Error> {
        let mut s = self.make_samples(rate_hz)?;
        self.sample_into(rate_hz, &mut s)?;
        Ok(s)
    }
}

/// A trajectory sampled at a control rate: per tick, time and every joint's `q`, `q'`, `q''`.
///
/// Joint-major within a tick: `positions[k * dof + j]` is joint `j` at tick `k`.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Samples {
    /// Joint names, one per joint.
    pub joint_names: Vec<String>,
    /// Control rate \[Hz\].
    pub rate_hz: f64,
    /// Tick times \[s\].
    pub time: Vec<f64>,
    /// Positions [rad or m], `ticks × dof`.
    pub positions: Vec<f64>,
    /// Velocities [rad/s or m/s], `ticks × dof`.
    pub velocities: Vec<f64>,
    /// Accelerations [rad/s² or m/s²], `ticks × dof`.
    pub accelerations: Vec<f64>,
    /// Named instants to act on during the motion (e.g. when to send a hand's open command),
    /// exported with the samples. Default: none.
    pub events: Vec<Event>,
}

/// A named instant on a trajectory, e.g. `"open_hand"` at 0.21 s: something the controller must
/// do at that time besides following the joints.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Event {
    /// What to do, a name without commas (it becomes a CSV column header).
    pub name: String,
    /// When, from the trajectory's start \[s\] (negative: before the motion starts).
    pub time: f64,
}

impl Event {
    /// The tick of `samples` at which to act: the first tick at or after the event (tick 0 for
    /// an event before the start, the last tick for one after the end).
    pub fn tick(&self, samples: &Samples) -> usize {
        let after = samples.time.iter().position(|&t| t >= self.time);
        after.unwrap_or(samples.len().saturating_sub(1))
    }
}

/// One tick of the JSON export (the shape of a ROS `trajectory_msgs/JointTrajectoryPoint`).
#[derive(Serialize)]
struct PointView<'a> {
    time_from_start: f64,
    positions: &'a [f64],
    velocities: &'a [f64],
    accelerations: &'a [f64],
}

#[derive(Serialize)]
struct ExportView<'a> {
    joint_names: &'a [String],
    rate_hz: f64,
    points: Vec<PointView<'a>>,
    events: &'a [Event],
}

/// `builtin_interfaces/Duration` (and `Time`): whole seconds and nanoseconds in `[0, 10⁹)`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
pub struct RosDuration {
    /// Whole seconds.
    pub sec: i32,
    /// Nanoseconds, `0 ..= 999_999_999`.
    pub nanosec: u32,
}

impl RosDuration {
    /// `t` seconds (≥ 0, below 2³¹ s), rounded to the nearest nanosecond.
    pub fn from_seconds(t: f64) -> RosDuration {
        let total = (t.max(0.0) * 1e9).round();
        let sec = (total / 1e9).floor();
        let nanosec = total - sec * 1e9;
        RosDuration {
            sec: sec.min(f64::from(i32::MAX)) as i32,
            nanosec: nanosec.clamp(0.0, 999_999_999.0) as u32,
        }
    }
}

#[derive(Serialize)]
struct RosPoint<'a> {
    positions: &'a [f64],
    velocities: &'a [f64],
    accelerations: &'a [f64],
    effort: [f64; 0],
    time_from_start: RosDuration,
}

#[derive(Serialize)]
struct RosHeader {
    stamp: RosDuration,
    frame_id: &'static str,
}

#[derive(Serialize)]
struct RosTrajectory<'a> {
    header: RosHeader,
    joint_names: &'a [String],
    points: Vec<RosPoint<'a>>,
}

#[derive(Serialize)]
struct RosGoal<'a> {
    trajectory: RosTrajectory<'a>,
}

impl Samples {
    /// Writes the samples as a ROS 2 `control_msgs/action/FollowJointTrajectory` goal in JSON
    /// (which is YAML, so `ros2 action send_goal … "$(cat goal.json)"` takes it):
    /// `{"trajectory": {"header": {"stamp": {"sec": 0, "nanosec": 0}, "frame_id": ""},
    /// "joint_names": [...], "points": [{"positions": [...], "velocities": [...],
    /// "accelerations": [...], "effort": [], "time_from_start": {"sec": s, "nanosec": ns}}]}}` —
    /// the `trajectory_msgs/msg/JointTrajectory` message field for field; the goal's other fields
    /// take their defaults. A zero stamp means "start on receipt". The first point is at
    /// `time_from_start` 0: move the robot there first (docs/trajectory-export.md). Events (the
    /// hand's open command) have no place in the message and are left out.
    pub fn write_ros2_goal_json<W: Write>(&self, w: W) -> Result<(), Error> {
        let points = (0..self.len())
            .map(|k| RosPoint {
                positions: self.positions_at(k),
                velocities: self.velocities_at(k),
                accelerations: self.accelerations_at(k),
                effort: [],
                time_from_start: RosDuration::from_seconds(self.time[k]),
            })
            .collect();
        let goal = RosGoal {
            trajectory: RosTrajectory {
                header: RosHeader {
                    stamp: RosDuration { sec: 0, nanosec: 0 },
                    frame_id: "",
                },
                joint_names: &self.joint_names,
                points,
            },
        };
        serde_json::to_writer(w, &goal)?;
        Ok(())
    }

    /// Sets the rate and the tick times `k / rate`.
    fn fill_ticks(&mut self, rate_hz: f64) {
        self.rate_hz = rate_hz;
        for (k, t) in self.time.iter_mut().enumerate() {
            *t = k as f64 / rate_hz;
        }
    }

    /// Stores joint `j`'s state at tick `k` (`dof` joints per tick).
    #[inline]
    fn set(&mut self, k: usize, j: usize, dof: usize, s: JointState) {
        let i = k * dof + j;
        (self.positions[i], self.velocities[i], self.accelerations[i]) = (s.q, s.qd, s.qdd);
    }

    /// Number of joints.
    pub fn dof(&self) -> usize {
        self.joint_names.len()
    }

    /// Number of ticks.
    pub fn len(&self) -> usize {
        self.time.len()
    }

    /// True when there are no ticks.
    pub fn is_empty(&self) -> bool {
        self.time.is_empty()
    }

    /// Positions of all joints at tick `k`.
    pub fn positions_at(&self, k: usize) -> &[f64] {
        &self.positions[k * self.dof()..(k + 1) * self.dof()]
    }

    /// Velocities of all joints at tick `k`.
    pub fn velocities_at(&self, k: usize) -> &[f64] {
        &self.velocities[k * self.dof()..(k + 1) * self.dof()]
    }

    /// Accelerations of all joints at tick `k`.
    pub fn accelerations_at(&self, k: usize) -> &[f64] {
        &self.accelerations[k * self.dof()..(k + 1) * self.dof()]
    }

    /// Writes CSV: a header `time,<joint>.q,<joint>.qd,<joint>.qdd,…` (three columns per joint in
    /// joint order), then one column per [`Event`] named after it, and one row per tick; SI
    /// units, full f64 precision. An event's column is `1` on the tick at which to act
    /// ([`Event::tick`]) and `0` elsewhere.
    pub fn write_csv<W: Write>(&self, mut w: W) -> Result<(), Error> {
        write!(w, "time")?;
        for n in &self.joint_names {
            write!(w, ",{n}.q,{n}.qd,{n}.qdd")?;
        }
        for e in &self.events {
            write!(w, ",{}", e.name)?;
        }
        writeln!(w)?;
        let ticks: Vec<usize> = self.events.iter().map(|e| e.tick(self)).collect();
        for k in 0..self.len() {
            write!(w, "{}", self.time[k])?;
            let (q, qd, qdd) = (
                self.positions_at(k),
                self.velocities_at(k),
                self.accelerations_at(k),
            );
            for j in 0..self.dof() {
                write!(w, ",{},{},{}", q[j], qd[j], qdd[j])?;
            }
            for &tick in &ticks {
                write!(w, ",{}", u8::from(tick == k))?;
            }
            writeln!(w)?;
        }
        Ok(())
    }

    /// Writes JSON in the shape a joint-trajectory controller consumes:
    /// `{"joint_names": [..], "rate_hz": r, "points": [{"time_from_start": t, "positions": [..],
    /// "velocities": [..], "accelerations": [..]}, ..], "events": [{"name": n, "time": t}, ..]}`
    /// (as ROS `trajectory_msgs/JointTrajectory`, with time in seconds, plus the events).
    pub fn write_json<W: Write>(&self, w: W) -> Result<(), Error> {
        let points = (0..self.len())
            .map(|k| PointView {
                time_from_start: self.time[k],
                positions: self.positions_at(k),
                velocities: self.velocities_at(k),
                accelerations: self.accelerations_at(k),
            })
            .collect();
        let view = ExportView {
            joint_names: &self.joint_names,
            rate_hz: self.rate_hz,
            points,
            events: &self.events,
        };
        serde_json::to_writer(w, &view)?;
        Ok(())
    }
}

/// The most samples one sampling may take: 10⁸ (e.g. 100 s at 1 MHz).
pub const MAX_SAMPLES: usize = 100_000_000;

/// Refuses a sampling of more than [`MAX_SAMPLES`] samples (or an uncountable one).
fn check_samples_count(samples: f64) -> Result<(), Error> {
    if samples <= MAX_SAMPLES as f64 {
        Ok(())
    } else {
        Err(Error::TooManySamples {
            samples,
            limit: MAX_SAMPLES,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    #[test]
    fn durations_split_into_seconds_and_nanoseconds() {
        let d = |t| {
            let r = RosDuration::from_seconds(t);
            (r.sec, r.nanosec)
        };
        assert_eq!(d(0.0), (0, 0));
        assert_eq!(d(0.002), (0, 2_000_000));
        assert_eq!(d(1.5), (1, 500_000_000));
        assert_eq!(d(2.9999999999), (3, 0));
        assert_eq!(d(0.1 + 0.2), (0, 300_000_000));
    }

    #[test]
    fn the_ros2_goal_has_the_message_s_fields_and_every_tick() {
        let s = traj().sample(100.0).unwrap();
        let mut out = Vec::new();
        s.write_ros2_goal_json(&mut out).unwrap();
        let v: serde_json::Value = serde_json::from_slice(&out).unwrap();
        // The fields, in sorted order (serde_json's map).
        let keys = |v: &serde_json::Value| -> Vec<String> {
            v.as_object().unwrap().keys().cloned().collect()
        };
        assert_eq!(keys(&v), ["trajectory"]);
        let t = &v["trajectory"];
        assert_eq!(keys(t), ["header", "joint_names", "points"]);
        assert_eq!(t["header"]["stamp"]["sec"], 0);
        assert_eq!(t["header"]["frame_id"], "");
        let points = t["points"].as_array().unwrap();
        assert_eq!(points.len(), s.len());
        for (k, p) in points.iter().enumerate() {
            assert_eq!(
                keys(p),
                [
                    "accelerations",
                    "effort",
                    "positions",
                    "time_from_start",
                    "velocities"
                ]
            );
            assert_eq!(
                p["positions"].as_array().unwrap().len(),
                s.joint_names.len()
            );
            let tfs = &p["time_from_start"];
            let (sec, ns) = (
                tfs["sec"].as_i64().unwrap(),
                tfs["nanosec"].as_u64().unwrap(),
            );
            assert!(ns < 1_000_000_000);
            let t = sec as f64 + ns as f64 * 1e-9;
            assert!((t - s.time[k]).abs() <= 0.5e-9, "{t} vs {}", s.time[k]);
            assert_eq!(p["positions"][0].as_f64().unwrap(), s.positions_at(k)[0]);
        }
    }

    fn traj() -> Trajectory {
        let a = JointCurve::zero_end_velocity([0.1, 0.3, 0.5, 0.7, 0.9, 1.2], 0.0, 1.0, 2.0, 1.5)
            .unwrap();
        let b =
            JointCurve::zero_end_velocity([0.0, 0.4, 0.5, 0.6, 0.7, 1.0], 1.0, -1.0, -2.0, -0.5)
                .unwrap()
                .with_time_scale(1.5)
                .unwrap();
        Trajectory::new(
            1.5,
            vec![
                JointMotion::Curve(a),
                JointMotion::Constant(0.25),
                JointMotion::Curve(b),
            ],
        )
        .unwrap()
    }

    #[test]
    fn tick_count_includes_both_ends() {
        let t = traj();
        assert_eq!(t.tick_count(100.0).unwrap(), 151);
        assert_eq!(t.tick_count(1.0).unwrap(), 3);
        for rate in [1e9, 1e300] {
            assert!(
                matches!(t.tick_count(rate), Err(Error::TooManySamples { .. })),
                "{rate}"
            );
        }
        let mut out = t.make_samples(100.0).unwrap();
        assert!(matches!(
            t.sample_paper_into(100.0, usize::MAX, &mut out),
            Err(Error::TooManySamples { .. })
        ));
        assert!(matches!(t.tick_count(0.0), Err(Error::InvalidRate(_))));
        assert!(matches!(
            t.tick_count(f64::NAN),
            Err(Error::NonFinite { .. })
        ));
    }

    #[test]
    fn sampling_matches_direct_evaluation() {
        let t = traj();
        let s = t.sample(100.0).unwrap();
        let (mut q, mut qd, mut qdd) = ([0.0; 3], [0.0; 3], [0.0; 3]);
        for k in 0..s.len() {
            t.state_into(s.time[k], &mut q, &mut qd, &mut qdd).unwrap();
            for j in 0..3 {
                assert_relative_eq!(s.positions_at(k)[j], q[j], epsilon = 1e-12);
                assert_relative_eq!(s.velocities_at(k)[j], qd[j], epsilon = 1e-9);
            }
        }
        assert_eq!(s.positions_at(s.len() - 1), &[1.5, 0.25, -0.5]);
        assert_eq!(s.velocities_at(0), &[0.0, 0.0, 0.0]);
    }

    #[test]
    fn rejects_bad_trajectories() {
        let c = JointCurve::zero_end_velocity([0.0, 0.4, 0.5, 0.6, 0.7, 2.0], 0.0, 1.0, 1.0, 1.0)
            .unwrap();
        assert!(matches!(
            Trajectory::new(1.0, vec![JointMotion::Curve(c)]),
            Err(Error::CurveOutsideDuration { joint: 0, .. })
        ));
        assert!(matches!(Trajectory::new(1.0, vec![]), Err(Error::NoJoints)));
        assert!(matches!(
            Trajectory::new(-1.0, vec![JointMotion::Constant(0.0)]),
            Err(Error::InvalidDuration(_))
        ));
        assert!(matches!(
            Trajectory::new(1.0, vec![JointMotion::Constant(f64::INFINITY)]),
            Err(Error::NonFinite { .. })
        ));
        let t = traj();
        assert!(matches!(
            t.clone().with_joint_names(vec!["a".into()]),
            Err(Error::DimensionMismatch { .. })
        ));
        let mut wrong = t.make_samples(50.0).unwrap();
        assert!(matches!(
            t.sample_into(100.0, &mut wrong),
            Err(Error::DimensionMismatch { .. })
        ));
        let mut q = [0.0; 2];
        assert!(matches!(
            t.state_into(0.1, &mut q, &mut [0.0; 3], &mut [0.0; 3]),
            Err(Error::DimensionMismatch { what: "q", .. })
        ));
    }

    #[test]
    fn exports_csv_and_json() {
        let t = traj()
            .with_joint_names(vec!["a".into(), "b".into(), "c".into()])
            .unwrap();
        let s = t.sample(10.0).unwrap();
        let mut csv = Vec::new();
        s.write_csv(&mut csv).unwrap();
        let csv = String::from_utf8(csv).unwrap();
        let mut lines = csv.lines();
        assert_eq!(
            lines.next().unwrap(),
            "time,a.q,a.qd,a.qdd,b.q,b.qd,b.qdd,c.q,c.qd,c.qdd"
        );
        let row: Vec<f64> = lines
            .nth(5)
            .unwrap()
            .split(',')
            .map(|v| v.parse().unwrap())
            .collect();
        assert_eq!(row[0], s.time[5]);
        assert_eq!(row[1], s.positions_at(5)[0]);
        assert_eq!(row[8], s.velocities_at(5)[2]);
        assert_eq!(csv.lines().count(), s.len() + 1);

        let mut json = Vec::new();
        s.write_json(&mut json).unwrap();
        let v: serde_json::Value = serde_json::from_slice(&json).unwrap();
        assert_eq!(v["joint_names"][2], "c");
        assert_eq!(v["points"].as_array().unwrap().len(), s.len());
        assert_eq!(
            v["points"][5]["accelerations"][0].as_f64().unwrap(),
            s.accelerations_at(5)[0]
        );
    }

    #[test]
    fn events_are_exported_at_their_tick() {
        let mut s = traj().sample(10.0).unwrap();
        s.events = vec![
            Event {
                name: "open_hand".into(),
                time: 0.25,
            },
            Event {
                name: "early".into(),
                time: -0.4,
            },
        ];
        assert_eq!(s.events[0].tick(&s), 3);
        assert_eq!(s.events[1].tick(&s), 0);
        let mut csv = Vec::new();
        s.write_csv(&mut csv).unwrap();
        let csv = String::from_utf8(csv).unwrap();
        let header = csv.lines().next().unwrap();
        assert!(header.ends_with(".qdd,open_hand,early"), "{header}");
        let flags: Vec<(u8, u8)> = csv
            .lines()
            .skip(1)
            .map(|l| {
                let v: Vec<&str> = l.split(',').collect();
                (
                    v[v.len() - 2].parse().unwrap(),
                    v[v.len() - 1].parse().unwrap(),
                )
            })
            .collect();
        assert_eq!(flags.iter().filter(|f| f.0 == 1).count(), 1);
        assert_eq!(flags[3], (1, 0));
        assert_eq!(flags[0], (0, 1));
        let mut json = Vec::new();
        s.write_json(&mut json).unwrap();
        let v: serde_json::Value = serde_json::from_slice(&json).unwrap();
        assert_eq!(v["events"][0]["name"], "open_hand");
        assert_eq!(v["events"][0]["time"], 0.25);
    }

    #[test]
    fn trajectory_serde_round_trip() {
        let t = traj();
        let s = serde_json::to_string(&t).unwrap();
        let back: Trajectory = serde_json::from_str(&s).unwrap();
        assert_eq!(back, t);
    }

    #[test]
    fn paper_scheme_error_is_within_interpolation_bound_and_shrinks() {
        let t = traj();
        let exact = t.sample(100.0).unwrap();
        let dof = t.dof();
        let mut errs = Vec::new();
        for over in [4usize, 8, 16] {
            let mut p = t.make_samples(100.0).unwrap();
            t.sample_paper_into(100.0, over, &mut p).unwrap();
            let mut worst = 0.0_f64;
            for (j, m) in t.joints().iter().enumerate() {
                let err = (0..exact.len())
                    .map(|k| (exact.positions[k * dof + j] - p.positions[k * dof + j]).abs())
                    .fold(0.0, f64::max);
                let JointMotion::Curve(c) = m else {
                    assert_eq!(err, 0.0);
                    continue;
                };
                // Linear interpolation error bound: max|q''|·Δt²/8, Δt the widest t-spacing of
                // the u-samples.
                let ms = ((c.end_time() - c.start_time()) * 100.0 * over as f64).ceil() as usize;
                let dt = (0..ms)
                    .map(|i| {
                        c.point_at_phase((i + 1) as f64 / ms as f64).0
                            - c.point_at_phase(i as f64 / ms as f64).0
                    })
                    .fold(0.0, f64::max);
                let bound = c.max_abs_acceleration().value * dt * dt / 8.0;
                assert!(
                    err <= bound * (1.0 + 1e-9) + 1e-15,
                    "joint {j}: {err} > {bound}"
                );
                worst = worst.max(err);
            }
            errs.push(worst);
        }
        assert!(errs[0] > 0.0);
        // Second order: doubling the oversampling cuts the error by about 4.
        assert!(
            errs[1] < errs[0] / 3.0 && errs[2] < errs[1] / 3.0,
            "{errs:?}"
        );
    }
}
