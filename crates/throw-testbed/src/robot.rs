//! The virtual robot: the forward model with a hidden truth (catalogue effects, effects outside
//! the catalogue, noise) that executes plans and reports what a lab would measure.

use ballistic_fwd::{
    Effect, ForwardData, ForwardModel, ForwardModelConfig, PreparedThrow, ReleaseState,
    ThrowConfiguration, drag_flight,
};
use kinematics::Model;
use rand::{Rng, RngCore, SeedableRng};
use rand_distr::StandardNormal;
use serde::{Deserialize, Serialize};
use throw_planner::{EncoderTrace, ReleaseObservation, ThrowPlan};

use crate::error::{Error, check_range};
use crate::hidden::HiddenEffect;
use crate::noise::NoiseModel;

/// What a virtual robot really is, hidden from whoever diagnoses it: catalogue effects (the
/// physics `ballistic_fwd` can model), effects outside the catalogue, and noise.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Truth {
    /// Catalogue effects (`ballistic_fwd::Effect`). Default: none.
    pub effects: Vec<Effect>,
    /// Effects outside the catalogue. Default: none.
    pub hidden: Vec<HiddenEffect>,
    /// Throw-to-throw noise. Default: the paper's ([`NoiseModel::paper`]).
    pub noise: NoiseModel,
}

impl Truth {
    /// Parses a truth from JSON (`{"effects": [...], "hidden": [...], "noise": {...}}`).
    pub fn from_json(text: &str) -> Result<Truth, Error> {
        Ok(serde_json::from_str(text)?)
    }
}

/// A robot the testbed throws with: the formula robot of this crate ([`VirtualRobot`]), or one
/// made of physics (the `throw-physics` crate). Campaigns, exploration, the paper's experiment
/// and the learning curve take any.
pub trait Robot: Send + Sync {
    /// Executes a throw configuration once, this throw's noise drawn from `rng`.
    fn execute(
        &self,
        configuration: &ThrowConfiguration,
        rng: &mut dyn RngCore,
    ) -> Result<VirtualThrow, Error>;

    /// Executes a throw configuration without noise: where a perfect plan would aim.
    fn execute_noise_free(&self, configuration: &ThrowConfiguration)
    -> Result<VirtualThrow, Error>;

    /// Where the robot's vision system reports a point of the bin's plane (a bin's centre),
    /// with this report's measurement noise drawn from `rng`.
    fn locate(&self, point: [f64; 2], rng: &mut dyn RngCore) -> Result<[f64; 2], Error>;
}

impl Robot for VirtualRobot {
    fn execute(
        &self,
        configuration: &ThrowConfiguration,
        rng: &mut dyn RngCore,
    ) -> Result<VirtualThrow, Error> {
        let mut data = self.make_data();
        self.throw(&mut data, configuration, rng)
    }

    fn execute_noise_free(
        &self,
        configuration: &ThrowConfiguration,
    ) -> Result<VirtualThrow, Error> {
        let mut data = self.make_data();
        self.noise_free_landing(&mut data, configuration)
    }

    /// The truth's measuring stage and its landing noise (two standard normal draws).
    fn locate(&self, point: [f64; 2], rng: &mut dyn RngCore) -> Result<[f64; 2], Error> {
        let h = self.model.config().bin_height;
        let seen = self.model.effects().measure([point[0], point[1], h], h)?;
        let sigma = self.truth.noise.landing_noise;
        Ok([seen[0] + gauss(rng, sigma), seen[1] + gauss(rng, sigma)])
    }
}

/// One throw of the virtual robot.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct VirtualThrow {
    /// Where the vision system reported the ball crossing the bin's plane \[m\]: the log's
    /// `measured_landing`.
    pub measured_landing: [f64; 2],
    /// Where it really crossed it \[m\] (before the measuring stage and its noise).
    pub true_landing: [f64; 2],
    /// The planned release instant (commanded peak) \[s\].
    pub planned_release_time: f64,
    /// This throw's draw of the hand's opening-time error \[s\].
    pub opening_error: f64,
    /// The release as really happened.
    pub true_release: ReleaseState,
    /// The release as an instrumented lab observes it (with the observation noise).
    pub release: ReleaseObservation,
    /// The encoders' record of the throw, if the robot records one
    /// ([`VirtualRobot::with_encoder_trace`]).
    pub encoder_trace: Option<EncoderTrace>,
}

/// A robot to throw with whose truth is known: the forward model with hidden effects and seeded
/// noise.
///
/// It executes a throw configuration (or a `ThrowPlan`) as a real robot would — the hand is told
/// to open at the planned release instant, opens with the truth's delay plus this throw's
/// jitter, the ball leaves from the executed motion, flies through the truth's air and is
/// measured by the truth's vision system — and returns the measured landing with what an
/// instrumented lab would also record. Every random draw comes from the caller's RNG: the same
/// seed gives the same throws.
#[derive(Clone, Debug)]
pub struct VirtualRobot {
    model: ForwardModel,
    truth: Truth,
    encoder_rate_hz: Option<f64>,
}

/// One standard normal draw scaled by `sigma` (drawn even when `sigma` is 0, so that every throw
/// consumes the same draws whatever the noise).
fn gauss<R: Rng + ?Sized>(rng: &mut R, sigma: f64) -> f64 {
    let z: f64 = rng.sample(StandardNormal);
    sigma * z
}

impl VirtualRobot {
    /// A virtual robot of `model` (tool frame at the ball) in the scene `scene` (gravity, bin
    /// height, aperture axis, release search; its `effects` must be empty: the truth's are
    /// given in `truth`).
    pub fn new(
        model: Model,
        scene: ForwardModelConfig,
        truth: Truth,
    ) -> Result<VirtualRobot, Error> {
        if !scene.effects.is_empty() {
            return Err(Error::InvalidSetting {
                what: "scene.effects",
                value: scene.effects.len() as f64,
                reason: "give the virtual robot's effects in its truth, not in the scene",
            });
        }
        truth.noise.validate()?;
        for h in &truth.hidden {
            h.validate()?;
        }
        let config = ForwardModelConfig {
            effects: truth.effects.clone(),
            ..scene
        };
        Ok(VirtualRobot {
            model: ForwardModel::new(model, config)?,
            truth,
            encoder_rate_hz: None,
        })
    }

    /// The same robot recording an encoder trace of every throw at `rate_hz` (≤ 10 kHz).
    pub fn with_encoder_trace(mut self, rate_hz: f64) -> Result<VirtualRobot, Error> {
        check_range(
            "encoder rate",
            rate_hz,
            (1.0, 10_000.0),
            "must be in [1, 10000] Hz",
        )?;
        self.encoder_rate_hz = Some(rate_hz);
        Ok(self)
    }

    /// The hidden truth.
    pub fn truth(&self) -> &Truth {
        &self.truth
    }

    /// The truth's forward model (catalogue effects only).
    pub fn forward_model(&self) -> &ForwardModel {
        &self.model
    }

    /// Scratch space for [`Self::throw`].
    pub fn make_data(&self) -> ForwardData {
        self.model.make_data()
    }

    /// Executes a plan's configuration.
    pub fn throw_plan<R: Rng + ?Sized>(
        &self,
        data: &mut ForwardData,
        plan: &ThrowPlan,
        rng: &mut R,
    ) -> Result<VirtualThrow, Error> {
        self.throw(data, &plan.configuration, rng)
    }

    /// Executes a throw configuration once, with this throw's noise drawn from `rng`.
    pub fn throw<R: Rng + ?Sized>(
        &self,
        data: &mut ForwardData,
        config: &ThrowConfiguration,
        rng: &mut R,
    ) -> Result<VirtualThrow, Error> {
        let throw = self.model.prepare(data, config)?;
        self.throw_prepared(data, &throw, &self.truth.noise, rng)
    }

    /// Where a configuration lands without any noise (the truth's effects, catalogue and
    /// hidden): what a perfect plan would aim at.
    pub fn noise_free_landing(
        &self,
        data: &mut ForwardData,
        config: &ThrowConfiguration,
    ) -> Result<VirtualThrow, Error> {
        let throw = self.model.prepare(data, config)?;
        // Every draw is multiplied by a zero standard deviation: any generator will do.
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(0);
        self.throw_prepared(data, &throw, &NoiseModel::none(), &mut rng)
    }

    /// One execution of a prepared throw under `noise`.
    pub(crate) fn throw_prepared<R: Rng + ?Sized>(
        &self,
        data: &mut ForwardData,
        throw: &PreparedThrow,
        noise: &NoiseModel,
        rng: &mut R,
    ) -> Result<VirtualThrow, Error> {
        let fx = self.model.effects();
        let opening_error = gauss(rng, noise.release_jitter);
        let nominal = self
            .model
            .predict_prepared_shifted(data, throw, fx, opening_error)?;
        let mut release = nominal.release;
        for h in &self.truth.hidden {
            if let HiddenEffect::BaseSway(b) = h {
                b.sway(throw, &mut release);
            }
        }
        // Throw-to-throw repeatability: the speed scaled, the direction turned about two axes
        // across it.
        let (ds, d1, d2) = (
            gauss(rng, noise.speed_noise),
            gauss(rng, noise.direction_noise),
            gauss(rng, noise.direction_noise),
        );
        release.velocity = perturb(release.velocity, ds, d1, d2);
        let h = self.model.config().bin_height;
        let wind = self.truth.hidden.iter().find_map(|h| match h {
            HiddenEffect::Wind(w) => Some(w),
            _ => None,
        });
        let (impact, landing) = match wind {
            Some(w) => {
                let air = w.air(fx.aerodynamics());
                let g = self.model.config().gravity;
                let r = &release;
                let f = drag_flight(r.position, r.velocity, r.spin, &air, g, h).map_err(
                    |apex_height| ballistic_fwd::Error::NoLanding {
                        release: Box::new(release),
                        apex_height,
                        bin_height: h,
                    },
                )?;
                (f.impact, fx.measure(f.impact, h)?)
            }
            None if release == nominal.release => (nominal.flight.impact, nominal.landing),
            None => {
                let p = self.model.fly(fx, &release)?;
                (p.flight.impact, p.landing)
            }
        };
        // The isotropic scatter moves the real crossing; the measurement sees it moved.
        let scatter = [
            gauss(rng, noise.landing_scatter),
            gauss(rng, noise.landing_scatter),
        ];
        let (impact, landing) = if scatter == [0.0; 2] {
            (impact, landing)
        } else {
            let moved = [impact[0] + scatter[0], impact[1] + scatter[1], impact[2]];
            (moved, fx.measure(moved, h)?)
        };
        let measured_landing = [
            landing[0] + gauss(rng, noise.landing_noise),
            landing[1] + gauss(rng, noise.landing_noise),
        ];
        let observed = |v: [f64; 3], sigma: f64, rng: &mut R| {
            let noise: [f64; 3] = std::array::from_fn(|_| gauss(rng, sigma));
            [v[0] + noise[0], v[1] + noise[1], v[2] + noise[2]]
        };
        let observation = ReleaseObservation {
            leave_time: release.leave_time,
            position: observed(release.position, noise.release_position_noise, rng),
            velocity: observed(release.velocity, noise.release_velocity_noise, rng),
        };
        let encoder_trace = match self.encoder_rate_hz {
            None => None,
            Some(rate) => Some(self.encoder_trace(throw, rate, noise.encoder_noise, rng)?),
        };
        Ok(VirtualThrow {
            measured_landing,
            true_landing: [impact[0], impact[1]],
            planned_release_time: throw.planned_time(),
            opening_error,
            true_release: release,
            release: observation,
            encoder_trace,
        })
    }

    /// The executed joints sampled at `rate` over the motion, with encoder noise.
    fn encoder_trace<R: Rng + ?Sized>(
        &self,
        throw: &PreparedThrow,
        rate: f64,
        sigma: f64,
        rng: &mut R,
    ) -> Result<EncoderTrace, Error> {
        let m = self.model.model();
        let n = m.dof();
        let duration = throw
            .motions()
            .iter()
            .filter_map(|mo| match mo {
                bezier_traj::JointMotion::Curve(c) => Some(c.end_time()),
                bezier_traj::JointMotion::Constant(_) => None,
            })
            .fold(0.0, f64::max);
        let ticks = (duration * rate).ceil() as usize + 1;
        let (mut q, mut qd) = (vec![0.0; n], vec![0.0; n]);
        let mut trace = EncoderTrace {
            rate_hz: rate,
            joint_names: m.joints().iter().map(|j| j.name().to_string()).collect(),
            time: Vec::with_capacity(ticks),
            positions: Vec::with_capacity(ticks * n),
        };
        for k in 0..ticks {
            let t = k as f64 / rate;
            self.model
                .executed_joints(throw, self.model.effects(), t, &mut q, &mut qd)?;
            trace.time.push(t);
            trace
                .positions
                .extend(q.iter().map(|&v| v + gauss(rng, sigma)));
        }
        Ok(trace)
    }
}

/// `v` with its speed scaled by `1 + ds` and its direction turned by `d1`, `d2` about two unit
/// axes across it (the horizontal one and the one across both).
fn perturb(v: [f64; 3], ds: f64, d1: f64, d2: f64) -> [f64; 3] {
    if ds == 0.0 && d1 == 0.0 && d2 == 0.0 {
        return v;
    }
    let speed = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
    if speed == 0.0 {
        return v;
    }
    let u = [v[0] / speed, v[1] / speed, v[2] / speed];
    // A horizontal axis across u (or x when u is vertical), and the third axis.
    let h = [-u[1], u[0], 0.0];
    let hn = (h[0] * h[0] + h[1] * h[1]).sqrt();
    let a = if hn > 1e-9 {
        [h[0] / hn, h[1] / hn, 0.0]
    } else {
        [1.0, 0.0, 0.0]
    };
    let b = [
        u[1] * a[2] - u[2] * a[1],
        u[2] * a[0] - u[0] * a[2],
        u[0] * a[1] - u[1] * a[0],
    ];
    // Small rotations: u' = u + d1 (a × u) + d2 (b × u), renormalised; a × u = −b, b × u = a.
    let turned = [
        u[0] - d1 * b[0] + d2 * a[0],
        u[1] - d1 * b[1] + d2 * a[1],
        u[2] - d1 * b[2] + d2 * a[2],
    ];
    let n = (turned[0] * turned[0] + turned[1] * turned[1] + turned[2] * turned[2]).sqrt();
    let s = speed * (1.0 + ds) / n;
    [turned[0] * s, turned[1] * s, turned[2] * s]
}
