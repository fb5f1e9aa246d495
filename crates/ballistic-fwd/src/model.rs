//! The forward model `g(c)` (§3, Fig. 4): configuration → joint trajectory → tracking →
//! kinematics → release → flight → measuring.

use bezier_traj::JointMotion;
use kinematics::nalgebra::{Point3, Vector3};
use kinematics::{Model, point_velocity};

use crate::effects::{Effects, Resolved};
use crate::encoding::Encoding;
use crate::error::{Error, check_finite};
use crate::flight::{drag_flight, vacuum_flight};
use crate::model_config::{ForwardModelConfig, PeakSearch};
use crate::peak::{HandSample, tick_count};
use crate::prediction::{HandTrace, Prediction, ReleaseState};
use crate::throw::{ReleaseRule, ReleaseVelocity, ThrowConfiguration, check_names};
use crate::tracking::executed;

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
    pub(crate) model: Model,
    pub(crate) config: ForwardModelConfig,
    /// Unit aperture axis in the tool frame.
    pub(crate) axis: Vector3<f64>,
    pub(crate) effects: Effects,
}

/// Scratch space for one [`ForwardModel`]; one per thread.
#[derive(Clone, Debug)]
pub struct ForwardData {
    pub(crate) kin: kinematics::Data,
    pub(crate) motions: Vec<JointMotion>,
    pub(crate) phases: Vec<(f64, f64)>,
    pub(crate) q: Vec<f64>,
    pub(crate) qd: Vec<f64>,
    pub(crate) qdd: Vec<f64>,
    /// Refined search: `(t, s, s')` on the grid.
    pub(crate) grid: Vec<(f64, f64, f64)>,
    /// Refined search: the grid's times.
    pub(crate) grid_times: Vec<f64>,
    /// Differencing search: positions and axes at the samples.
    pub(crate) points: Vec<(Vector3<f64>, Vector3<f64>)>,
}

impl ForwardData {
    /// The commanded joint motions of the throw last loaded by a prediction, in chain order
    /// (e.g. to check the arm's clearance along the same throw without decoding it again).
    pub fn motions(&self) -> &[JointMotion] {
        &self.motions
    }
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

fn arr(v: &Vector3<f64>) -> [f64; 3] {
    [v.x, v.y, v.z]
}

impl ForwardModel {
    /// A forward model of `model` (tool frame at the ball's centre) with `config`.
    pub fn new(model: Model, config: ForwardModelConfig) -> Result<ForwardModel, Error> {
        config.validate()?;
        let axis = kinematics::unit_vector(config.aperture_axis).ok_or(Error::InvalidSetting {
            what: "aperture axis",
            value: f64::NAN,
            reason: "must be a nonzero finite vector",
        })?;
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
            HandSample::new(time, &pv, &self.axis, f64::NAN)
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
            leave_time: hand.time,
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
}

/// Checks that every number of a release state is finite (an absurd configuration can carry the
/// hand to infinity).
fn check_state(what: &'static str, r: &ReleaseState) -> Result<(), Error> {
    for v in r
        .position
        .iter()
        .chain(&r.velocity)
        .chain(&r.spin)
        .chain(&[r.leave_time, r.speed_along_axis])
    {
        check_finite(what, *v)?;
    }
    Ok(())
}
