//! The forward model `g(c)` (§3, Fig. 4): configuration → joint trajectory → tracking →
//! kinematics → release → flight → measuring.

use bezier_traj::JointMotion;
use kinematics::nalgebra::{Matrix3, Point3, Vector3};
use kinematics::{Model, forward, point_acceleration, point_velocity};
use serde::{Deserialize, Serialize};

use crate::config::{ReleaseRule, ReleaseVelocity, ThrowConfiguration, check_names};
use crate::effects::{Effect, Effects, Resolved};
use crate::encoding::Encoding;
use crate::error::{Error, check_finite};
use crate::flight::{drag_flight, vacuum_flight};
use crate::prediction::{HandTrace, Prediction, ReleaseState};
use crate::search::brent_root;
use crate::tracking::executed;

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
        let norm = Vector3::from(self.aperture_axis).norm();
        if norm < 1e-9 {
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

/// The forward model `g(c)`: predicts where a throw configuration lands (§3).
///
/// Built from the robot's chain with its tool frame at the ball's centre
/// ([`kinematics::Model::with_tool`]) and a [`ForwardModelConfig`]. Immutable and
/// `Send + Sync`; evaluate it with a [`ForwardData`] per thread ([`Self::make_data`]).
///
/// **Timing.** The release instant is planned on the *commanded* motion with the nominal hand
/// (the paper's rule: the peak of the speed along the aperture axis); that is when a robot's
/// controller makes the hand open. The ball then leaves when the hand really opens (the planned
/// instant plus any `release_delay`), from wherever the *executed* motion (tracking effects,
/// joint offsets) has carried the real ball centre (`ball_offset`). Without effects both are the
/// same and the prediction is the paper's.
#[derive(Clone, Debug)]
pub struct ForwardModel {
    model: Model,
    config: ForwardModelConfig,
    /// Unit aperture axis in the tool frame.
    axis: Vector3<f64>,
    effects: Effects,
}

/// Scratch space for one [`ForwardModel`]; one per thread.
#[derive(Clone, Debug)]
pub struct ForwardData {
    kin: kinematics::Data,
    motions: Vec<JointMotion>,
    phases: Vec<(f64, f64)>,
    q: Vec<f64>,
    qd: Vec<f64>,
    qdd: Vec<f64>,
    /// Refined search: `(t, s, s')` on the grid.
    grid: Vec<(f64, f64, f64)>,
    /// Refined search: the grid's times.
    grid_times: Vec<f64>,
    /// Differencing search: positions and axes at the samples.
    points: Vec<(Vector3<f64>, Vector3<f64>)>,
}

/// A throw's commanded motion and its planned release, computed once ([`ForwardModel::prepare`])
/// so that the same throw can be predicted under many effect parameters
/// ([`ForwardModel::predict_prepared`]) without searching for the release again: what a fitter
/// of effects does thousands of times.
#[derive(Clone, Debug)]
pub struct PreparedThrow {
    motions: Vec<JointMotion>,
    rule: ReleaseRule,
    planned: HandSample,
}

impl PreparedThrow {
    /// The planned release instant: the peak of the commanded speed along the aperture axis \[s\].
    pub fn planned_time(&self) -> f64 {
        self.planned.time
    }

    /// The joints' commanded motions, in chain order.
    pub fn motions(&self) -> &[JointMotion] {
        &self.motions
    }
}

/// The hand at one instant.
#[derive(Clone, Copy, Debug)]
struct HandSample {
    time: f64,
    position: Vector3<f64>,
    velocity: Vector3<f64>,
    /// The tool's angular velocity.
    angular: Vector3<f64>,
    /// The tool's orientation.
    rotation: Matrix3<f64>,
    axis: Vector3<f64>,
    /// Speed along the aperture axis.
    speed: f64,
    /// Its time derivative (NaN when not computed).
    slope: f64,
}

fn arr(v: &Vector3<f64>) -> [f64; 3] {
    [v.x, v.y, v.z]
}

impl ForwardModel {
    /// A forward model of `model` (tool frame at the ball's centre) with `config`.
    pub fn new(model: Model, config: ForwardModelConfig) -> Result<ForwardModel, Error> {
        config.validate()?;
        let axis = Vector3::from(config.aperture_axis).normalize();
        let effects = Effects::new(&model, config.effects.clone())?;
        Ok(ForwardModel {
            model,
            config,
            axis,
            effects,
        })
    }

    /// The same forward model with another set of effects (built for this chain, e.g. with
    /// fitted parameters); the configuration's `effects` follow.
    pub fn with_effects(mut self, effects: Effects) -> Result<ForwardModel, Error> {
        self.check_effects(&effects)?;
        self.config.effects = effects.effects().to_vec();
        self.effects = effects;
        Ok(self)
    }

    /// The effects added to the paper's model (empty: the paper's model).
    pub fn effects(&self) -> &Effects {
        &self.effects
    }

    /// The robot's chain.
    pub fn model(&self) -> &Model {
        &self.model
    }

    /// The settings.
    pub fn config(&self) -> &ForwardModelConfig {
        &self.config
    }

    /// Scratch space sized for this model (allocates; reuse it across predictions).
    pub fn make_data(&self) -> ForwardData {
        let n = self.model.dof();
        ForwardData {
            kin: self.model.make_data(),
            motions: vec![JointMotion::Constant(0.0); n],
            phases: vec![(0.0, f64::NAN); n],
            q: vec![0.0; n],
            qd: vec![0.0; n],
            qdd: vec![0.0; n],
            grid: Vec::new(),
            grid_times: Vec::new(),
            points: Vec::new(),
        }
    }

    /// One-shot prediction with its own scratch space (allocates; see [`Self::predict_with`]).
    pub fn predict(&self, config: &ThrowConfiguration) -> Result<Prediction, Error> {
        self.predict_with(&mut self.make_data(), config)
    }

    /// Predicts where `config` lands, `g(c)`, reusing `data`; no allocation after the first call
    /// with a given search setting.
    pub fn predict_with(
        &self,
        data: &mut ForwardData,
        config: &ThrowConfiguration,
    ) -> Result<Prediction, Error> {
        self.load(data, config)?;
        self.run(data, config.duration(), config.release())
    }

    /// Predicts where the flat parameter vector `x` of `encoding` lands, without building a
    /// [`ThrowConfiguration`]: the planner's hot path. No allocation after the first call.
    pub fn predict_encoded(
        &self,
        data: &mut ForwardData,
        encoding: &Encoding,
        x: &[f64],
    ) -> Result<Prediction, Error> {
        let duration = self.load_encoded(data, encoding, x)?;
        self.run(data, duration, encoding.release())
    }

    /// [`Self::predict`] plus the hand sampled at `rate_hz` over the throw, for plots. The trace
    /// is returned even when the ball does not land (`prediction` is then the error).
    pub fn predict_with_trace(
        &self,
        config: &ThrowConfiguration,
        rate_hz: f64,
    ) -> Result<(Result<Prediction, Error>, HandTrace), Error> {
        let mut data = self.make_data();
        let trace = self.hand_trace(&mut data, config, rate_hz)?;
        Ok((self.predict_with(&mut data, config), trace))
    }

    /// The hand (ball centre) sampled at `rate_hz` at `k / rate` for `k = 0 ..= ceil(T·rate)`.
    pub fn hand_trace(
        &self,
        data: &mut ForwardData,
        config: &ThrowConfiguration,
        rate_hz: f64,
    ) -> Result<HandTrace, Error> {
        check_finite("trace rate", rate_hz)?;
        if rate_hz <= 0.0 {
            return Err(Error::InvalidSetting {
                what: "trace rate",
                value: rate_hz,
                reason: "must be > 0 Hz",
            });
        }
        self.load(data, config)?;
        let n = tick_count(config.duration(), rate_hz)?;
        let mut trace = HandTrace::default();
        for k in 0..n {
            let h = self.hand_at(data, k as f64 / rate_hz, false)?;
            trace.time.push(h.time);
            trace.position.push(arr(&h.position));
            trace.velocity.push(arr(&h.velocity));
            trace.aperture_axis.push(arr(&h.axis));
            trace.speed_along_axis.push(h.speed);
        }
        Ok(trace)
    }

    fn check_data(&self, data: &ForwardData) -> Result<(), Error> {
        if data.q.len() != self.model.dof() {
            return Err(Error::DimensionMismatch {
                what: "forward data (made for another model)",
                expected: self.model.dof(),
                got: data.q.len(),
            });
        }
        Ok(())
    }

    /// Writes the joint motions of the flat vector `x` into `data`; returns the throw's duration.
    fn load_encoded(
        &self,
        data: &mut ForwardData,
        encoding: &Encoding,
        x: &[f64],
    ) -> Result<f64, Error> {
        self.check_data(data)?;
        check_names(
            &self.model,
            encoding.joint_names().iter().map(String::as_str),
        )?;
        let duration = encoding.motions_into(x, &mut data.motions)?;
        // Cold starts of the time inversion, as in `load`.
        data.phases.fill((0.0, f64::NAN));
        Ok(duration)
    }

    /// Writes the configuration's joint motions into `data`.
    fn load(&self, data: &mut ForwardData, config: &ThrowConfiguration) -> Result<(), Error> {
        self.check_data(data)?;
        config.check_chain(&self.model)?;
        // Cold starts of the time inversion: results never depend on earlier calls.
        data.phases.fill((0.0, f64::NAN));
        for (m, j) in data.motions.iter_mut().zip(config.joints()) {
            *m = j.role.motion().map_err(|source| Error::Curve {
                joint: j.name.clone(),
                source,
            })?;
        }
        Ok(())
    }

    /// The pipeline after the joint motions are loaded (and the phases reset).
    /// The throw `x` of `encoding` predicted as it is and with the hand opening `shift` seconds
    /// later and earlier: `(p, p(+shift), p(−shift))`.
    pub(crate) fn run_encoded_shifted(
        &self,
        data: &mut ForwardData,
        encoding: &Encoding,
        x: &[f64],
        shift: f64,
    ) -> Result<(Prediction, Prediction, Prediction), Error> {
        let duration = self.load_encoded(data, encoding, x)?;
        let peak = self.planned_release(data, duration)?;
        let rule = encoding.release();
        let mut at = |s: f64| self.finish_loaded(data, &peak, rule, s);
        Ok((at(0.0)?, at(shift)?, at(-shift)?))
    }

    fn run(
        &self,
        data: &mut ForwardData,
        duration: f64,
        rule: &ReleaseRule,
    ) -> Result<Prediction, Error> {
        let peak = self.planned_release(data, duration)?;
        self.finish_loaded(data, &peak, rule, 0.0)
    }

    /// [`Self::finish`] on the motions loaded into `data`, under this model's effects.
    fn finish_loaded(
        &self,
        data: &mut ForwardData,
        peak: &HandSample,
        rule: &ReleaseRule,
        shift: f64,
    ) -> Result<Prediction, Error> {
        let ForwardData {
            kin,
            motions,
            q,
            qd,
            ..
        } = data;
        self.finish(
            (kin, q, qd),
            motions,
            peak,
            rule,
            self.effects.resolved(),
            shift,
        )
    }

    /// The release stage's search on the commanded motion with the nominal hand: the planned
    /// release instant (§3).
    fn planned_release(&self, data: &mut ForwardData, duration: f64) -> Result<HandSample, Error> {
        let peak = match self.config.search {
            PeakSearch::Refined { grid_points } => {
                self.refined_peak(data, duration, grid_points)?
            }
            PeakSearch::Sampled {
                control_rate_hz,
                oversampling,
                velocity,
            } => {
                let rate = control_rate_hz * f64::from(oversampling);
                self.sampled_peak(data, duration, rate, velocity)?
            }
        };
        if peak.speed.is_nan() || peak.speed <= 0.0 {
            return Err(Error::NoRelease {
                peak_speed: peak.speed,
            });
        }
        Ok(peak)
    }

    /// Computes a throw's commanded motion and planned release once, for
    /// [`Self::predict_prepared`].
    pub fn prepare(
        &self,
        data: &mut ForwardData,
        config: &ThrowConfiguration,
    ) -> Result<PreparedThrow, Error> {
        self.load(data, config)?;
        self.prepared(data, config.duration(), config.release())
    }

    /// [`Self::prepare`] for the flat parameter vector `x` of `encoding`.
    pub fn prepare_encoded(
        &self,
        data: &mut ForwardData,
        encoding: &Encoding,
        x: &[f64],
    ) -> Result<PreparedThrow, Error> {
        let duration = self.load_encoded(data, encoding, x)?;
        self.prepared(data, duration, encoding.release())
    }

    /// The loaded throw's planned release, with a copy of its motions.
    fn prepared(
        &self,
        data: &mut ForwardData,
        duration: f64,
        rule: &ReleaseRule,
    ) -> Result<PreparedThrow, Error> {
        let planned = self.planned_release(data, duration)?;
        Ok(PreparedThrow {
            motions: data.motions.clone(),
            rule: *rule,
            planned,
        })
    }

    /// Predicts a prepared throw under `effects` (built for this chain; e.g. [`Self::effects`]
    /// with other parameter values): the release with the effects, the flight and the
    /// measurement. No allocation; equal to [`Self::predict`] of the same configuration when
    /// `effects` are this model's.
    pub fn predict_prepared(
        &self,
        data: &mut ForwardData,
        throw: &PreparedThrow,
        effects: &Effects,
    ) -> Result<Prediction, Error> {
        self.predict_prepared_shifted(data, throw, effects, 0.0)
    }

    /// [`Self::predict_prepared`] with the hand opening `shift` seconds later than the effects
    /// say: one throw's release-timing jitter, or the release-time sensitivity.
    pub fn predict_prepared_shifted(
        &self,
        data: &mut ForwardData,
        throw: &PreparedThrow,
        effects: &Effects,
        shift: f64,
    ) -> Result<Prediction, Error> {
        self.check_data(data)?;
        self.check_effects(effects)?;
        if throw.motions.len() != self.model.dof() {
            return Err(Error::DimensionMismatch {
                what: "prepared throw (made for another model)",
                expected: self.model.dof(),
                got: throw.motions.len(),
            });
        }
        let ForwardData { kin, q, qd, .. } = data;
        self.finish(
            (kin, q, qd),
            &throw.motions,
            &throw.planned,
            &throw.rule,
            effects.resolved(),
            shift,
        )
    }

    /// The joints of a prepared throw at `time` \[s\] as the tracking effects execute them and
    /// the encoders read them (joint offsets are the encoders' error, so they are not added):
    /// positions into `q`, velocities into `qd` (each of length `dof`). No allocation.
    pub fn executed_joints(
        &self,
        throw: &PreparedThrow,
        effects: &Effects,
        time: f64,
        q: &mut [f64],
        qd: &mut [f64],
    ) -> Result<(), Error> {
        self.check_effects(effects)?;
        check_finite("time", time)?;
        let n = self.model.dof();
        for (what, len) in [
            ("q", q.len()),
            ("qd", qd.len()),
            ("prepared throw", throw.motions.len()),
        ] {
            if len != n {
                return Err(Error::DimensionMismatch {
                    what,
                    expected: n,
                    got: len,
                });
            }
        }
        let fx = effects.resolved();
        for (i, m) in throw.motions.iter().enumerate() {
            (q[i], qd[i]) = executed(fx.response, fx.tau[i], m, time);
        }
        Ok(())
    }

    fn check_effects(&self, effects: &Effects) -> Result<(), Error> {
        if effects.dof() != self.model.dof() {
            return Err(Error::DimensionMismatch {
                what: "effects (built for another chain)",
                expected: self.model.dof(),
                got: effects.dof(),
            });
        }
        Ok(())
    }

    /// From the planned release `peak` on: the release with the effects (the hand opening
    /// `shift` seconds later still), the flight and the measurement.
    fn finish(
        &self,
        (kin, q, qd): (&mut kinematics::Data, &mut [f64], &mut [f64]),
        motions: &[JointMotion],
        peak: &HandSample,
        rule: &ReleaseRule,
        fx: &Resolved,
        shift: f64,
    ) -> Result<Prediction, Error> {
        let hand = if fx.moves_release() || shift != 0.0 {
            let time = peak.time + fx.release_delay + shift;
            for (i, m) in motions.iter().enumerate() {
                let (y, yd) = executed(fx.response, fx.tau[i], m, time);
                (q[i], qd[i]) = (y + fx.offsets[i], yd);
            }
            let pv = point_velocity(&self.model, kin, q, qd, &Point3::from(fx.ball_offset))?;
            let axis = pv.tool.rotation * self.axis;
            HandSample {
                time,
                position: pv.position.coords,
                velocity: pv.linear,
                angular: pv.angular,
                rotation: pv.tool.rotation,
                axis,
                speed: pv.linear.dot(&axis),
                slope: f64::NAN,
            }
        } else {
            *peak
        };
        let (v, a) = (hand.velocity, hand.axis);
        let mut velocity = match rule.velocity {
            ReleaseVelocity::AlongAperture => a * v.dot(&a),
            ReleaseVelocity::HandVelocity => v,
        };
        let mut spin = hand.angular;
        if let Some((scale, tilt, extra)) = &fx.slip {
            let r = &hand.rotation;
            velocity = r * (tilt * (r.transpose() * velocity)) * *scale;
            spin += r * extra;
        }
        let release = ReleaseState {
            time: hand.time,
            planned_time: peak.time,
            position: arr(&hand.position),
            velocity: arr(&velocity),
            hand_velocity: arr(&v),
            aperture_axis: arr(&a),
            speed_along_axis: hand.speed,
            spin: arr(&spin),
        };
        self.fly_resolved(fx, release)
    }

    /// The flight and measuring stages from a release state (e.g. one a motion-capture system
    /// observed), under `effects` (built for this chain): where that ball crosses the bin's
    /// height and where it is reported.
    pub fn fly(&self, effects: &Effects, release: &ReleaseState) -> Result<Prediction, Error> {
        self.check_effects(effects)?;
        self.fly_resolved(effects.resolved(), *release)
    }

    fn fly_resolved(&self, fx: &Resolved, release: ReleaseState) -> Result<Prediction, Error> {
        check_state("release state", &release)?;
        let (g, h) = (self.config.gravity, self.config.bin_height);
        let flight = match &fx.drag {
            None => vacuum_flight(release.position, release.velocity, g, h),
            Some(air) => drag_flight(release.position, release.velocity, release.spin, air, g, h),
        }
        .map_err(|apex_height| Error::NoLanding {
            release: Box::new(release),
            apex_height,
            bin_height: h,
        })?;
        for v in flight.impact.iter().chain(&[flight.time]) {
            check_finite("landing", *v)?;
        }
        let landing = fx.measure(flight.impact, h)?;
        Ok(Prediction {
            release,
            flight,
            landing,
        })
    }

    /// The commanded joint states at `time` into `data.q`, `qd`, `qdd` (the release is planned on
    /// the command).
    fn track(&self, data: &mut ForwardData, time: f64) {
        for (i, m) in data.motions.iter().enumerate() {
            let s = match m {
                JointMotion::Curve(c) => {
                    let (t_prev, u_prev) = data.phases[i];
                    let (s, u) = c.state_after(time, t_prev, u_prev);
                    data.phases[i] = (time, u);
                    s
                }
                other => other.state_at(time),
            };
            (data.q[i], data.qd[i], data.qdd[i]) = (s.q, s.qd, s.qdd);
        }
    }

    /// The commanded hand at `time`: joint states, then kinematics (with the acceleration when
    /// `slope`).
    fn hand_at(&self, data: &mut ForwardData, time: f64, slope: bool) -> Result<HandSample, Error> {
        self.track(data, time);
        let ForwardData {
            kin, q, qd, qdd, ..
        } = data;
        let origin = Point3::origin();
        let (pv, s_dot) = if slope {
            let pa = point_acceleration(&self.model, kin, q, qd, qdd, &origin)?;
            let axis = pa.velocity.tool.rotation * self.axis;
            // s' = d/dt (v·a) = a_p·a + v·(ω × a).
            let s_dot =
                pa.linear.dot(&axis) + pa.velocity.linear.dot(&pa.velocity.angular.cross(&axis));
            (pa.velocity, s_dot)
        } else {
            (point_velocity(&self.model, kin, q, qd, &origin)?, f64::NAN)
        };
        let axis = pv.tool.rotation * self.axis;
        Ok(HandSample {
            time,
            position: pv.position.coords,
            velocity: pv.linear,
            angular: pv.angular,
            rotation: pv.tool.rotation,
            axis,
            speed: pv.linear.dot(&axis),
            slope: s_dot,
        })
    }

    /// [`PeakSearch::Refined`].
    fn refined_peak(
        &self,
        data: &mut ForwardData,
        duration: f64,
        per_motion: usize,
    ) -> Result<HandSample, Error> {
        // `per_motion` intervals over the shortest active motion, the same spacing throughout.
        let shortest = data
            .motions
            .iter()
            .filter_map(|m| match m {
                JointMotion::Curve(c) => Some(c.end_time()),
                JointMotion::Constant(_) => None,
            })
            .fold(duration, f64::min);
        let n =
            ((per_motion as f64 * duration / shortest).ceil() as usize).clamp(per_motion, 100_000);
        // Grid times: the uniform grid, plus both sides of every active joint's end, where its
        // acceleration (and so s') jumps: a kink inside an interval could hide a maximum next to
        // a minimum from the sign test.
        let times = &mut data.grid_times;
        times.clear();
        times.extend((0..=n).map(|j| duration * j as f64 / n as f64));
        for m in &data.motions {
            if let JointMotion::Curve(c) = m {
                let e = c.end_time();
                if e > 0.0 && e < duration * (1.0 - 1e-12) {
                    times.extend([e, e + KINK_SIDE]);
                }
            }
        }
        times.sort_unstable_by(f64::total_cmp);
        data.grid.clear();
        let mut best: Option<HandSample> = None;
        for k in 0..data.grid_times.len() {
            let h = self.hand_at(data, data.grid_times[k], true)?;
            data.grid.push((h.time, h.speed, h.slope));
            if best.is_none_or(|b| h.speed > b.speed) {
                best = Some(h);
            }
        }
        let Some(mut best) = best else {
            return Err(Error::NoRelease { peak_speed: 0.0 });
        };
        for j in 0..data.grid.len() - 1 {
            let ((ta, sa, da), (tb, sb, db)) = (data.grid[j], data.grid[j + 1]);
            if !(da > 0.0 && db <= 0.0) {
                continue;
            }
            // First guess: the maximum of the cubic Hermite interpolant of s on the bracket.
            let tg = ta + (tb - ta) * hermite_peak(sa, sb, da * (tb - ta), db * (tb - ta));
            let g = self.hand_at(data, tg, true)?;
            let (lo, hi) = if g.slope > 0.0 {
                ((tg, g.slope), (tb, db))
            } else {
                ((ta, da), (tg, g.slope))
            };
            let mut last = g;
            let mut failure = None;
            let t = brent_root(
                |t| match self.hand_at(data, t, true) {
                    Ok(h) => {
                        last = h;
                        h.slope
                    }
                    Err(e) => {
                        failure.get_or_insert(e);
                        f64::NAN
                    }
                },
                lo,
                hi,
                1e-12,
            );
            if let Some(e) = failure {
                return Err(e);
            }
            let h = if last.time == t {
                last
            } else {
                self.hand_at(data, t, false)?
            };
            if h.speed > best.speed {
                best = h;
            }
        }
        Ok(best)
    }

    /// [`PeakSearch::Sampled`] at `rate` \[Hz\].
    fn sampled_peak(
        &self,
        data: &mut ForwardData,
        duration: f64,
        rate: f64,
        velocity: Differentiation,
    ) -> Result<HandSample, Error> {
        let n = tick_count(duration, rate)?;
        match velocity {
            Differentiation::Jacobian => {
                let mut best = self.hand_at(data, 0.0, false)?;
                for k in 1..n {
                    let h = self.hand_at(data, k as f64 / rate, false)?;
                    if h.speed > best.speed {
                        best = h;
                    }
                }
                Ok(best)
            }
            Differentiation::Differencing => {
                data.points.clear();
                for k in 0..n {
                    self.track(data, k as f64 / rate);
                    let pose = forward(&self.model, &mut data.kin, &data.q)?;
                    let sample = (pose.translation, pose.rotation * self.axis);
                    data.points.push(sample);
                }
                let mut best: Option<HandSample> = None;
                let p = &data.points;
                for k in 0..n {
                    let (lo, hi) = (k.saturating_sub(1), (k + 1).min(n - 1));
                    if lo == hi {
                        continue;
                    }
                    let v = (p[hi].0 - p[lo].0) * (rate / (hi - lo) as f64);
                    let speed = v.dot(&p[k].1);
                    if best.is_none_or(|b| speed > b.speed) {
                        best = Some(HandSample {
                            time: k as f64 / rate,
                            position: p[k].0,
                            velocity: v,
                            angular: Vector3::zeros(),
                            rotation: Matrix3::identity(),
                            axis: p[k].1,
                            speed,
                            slope: f64::NAN,
                        });
                    }
                }
                let mut best = best.ok_or(Error::NoRelease { peak_speed: 0.0 })?;
                // The paper differences positions only; the tool's orientation and angular
                // velocity (for finger slip and spin) come from the model at that instant.
                let exact = self.hand_at(data, best.time, false)?;
                (best.angular, best.rotation) = (exact.angular, exact.rotation);
                Ok(best)
            }
        }
    }
}

/// Where the cubic Hermite interpolant on `[0, 1]` with values `s0`, `s1` and slopes
/// `m0 > 0 ≥ m1` peaks: the root in `[0, 1]` of its derivative `Aτ² + Bτ + C`.
fn hermite_peak(s0: f64, s1: f64, m0: f64, m1: f64) -> f64 {
    let a = 6.0 * (s0 - s1) + 3.0 * (m0 + m1);
    let b = 6.0 * (s1 - s0) - 4.0 * m0 - 2.0 * m1;
    let c = m0;
    let disc = (b * b - 4.0 * a * c).max(0.0);
    // Stable roots q/a and c/q; p'(0) = m0 > 0 ≥ p'(1) = m1, so one lies in [0, 1].
    let q = -0.5 * (b + disc.sqrt().copysign(b));
    let tau = [q / a, c / q]
        .into_iter()
        .find(|r| (0.0..=1.0).contains(r))
        .unwrap_or(0.5);
    tau.clamp(1e-3, 1.0 - 1e-3)
}

/// Checks that every number of a release state is finite (an absurd configuration can carry the
/// hand to infinity).
fn check_state(what: &'static str, r: &ReleaseState) -> Result<(), Error> {
    for v in r
        .position
        .iter()
        .chain(&r.velocity)
        .chain(&r.spin)
        .chain(&[r.time, r.speed_along_axis])
    {
        check_finite(what, *v)?;
    }
    Ok(())
}

/// Offset of the grid node just after a joint's end time \[s\]: the right side of its kink.
const KINK_SIDE: f64 = 1e-9;

/// Samples `k / rate` for `k = 0 ..= ceil(T·rate)` (the last at or just past the end), at most
/// [`bezier_traj::MAX_SAMPLES`].
fn tick_count(duration: f64, rate: f64) -> Result<usize, Error> {
    let n = (duration * rate * (1.0 - 1e-12)).ceil() + 1.0;
    if n <= bezier_traj::MAX_SAMPLES as f64 {
        Ok(n as usize)
    } else {
        Err(Error::InvalidSetting {
            what: "samples (duration × rate)",
            value: n,
            reason: "at most bezier_traj::MAX_SAMPLES (10^8): lower the rate",
        })
    }
}
