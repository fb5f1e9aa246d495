//! The physics robot: plans executed by the rigid-body engine.

use ballistic_fwd::{
    ForwardData, ForwardModel, ForwardModelConfig, PreparedThrow, ReleaseState, ThrowConfiguration,
};
use bezier_traj::JointMotion;
use kinematics::{Model, Urdf};
use rand::Rng;
use rand_distr::StandardNormal;
use rapier3d_f64::math::{Pose as RPose, Vector};
use rapier3d_f64::prelude::{
    CCDSolver, ColliderBuilder, ColliderSet, DefaultBroadPhase, GenericJoint, GenericJointBuilder,
    ImpulseJointSet, IntegrationParameters, IslandManager, JointAxesMask, JointAxis, MotorModel,
    MultibodyJointSet, NarrowPhase, PhysicsPipeline, RigidBodyBuilder, RigidBodySet,
};
use throw_planner::{EncoderTrace, ReleaseObservation, ThrowPlan};
use throw_testbed::VirtualThrow;

use crate::air::{Ball, State};
use crate::arm::{Arm, convert};
use crate::error::Error;
use crate::truth::PhysicsTruth;

/// The fingers' stiffness while they hold the ball: a six-axis spring of this natural frequency
/// \[rad/s\] (about 150 Hz: the ball lags its seat by ~0.1 mm under 100 m/s²).
const GRIP_OMEGA: f64 = 950.0;
/// The gap between the ball held in its seat and the palm \[m\].
const PALM_GAP: f64 = 0.0005;
/// The palm plate's half-thickness \[m\].
const PALM_HALF_THICKNESS: f64 = 0.005;
/// How far from the palm the ball must be, after the fingers have let go, to count as gone \[m\].
const GONE: f64 = 0.002;
/// How long after the motion's end the ball may stay in the hand before the throw fails \[s\].
const HOLD_LIMIT: f64 = 0.5;

/// A robot made of physics: the URDF's arm under PD servos in the rapier3d engine, a hand whose
/// fingers let the ball go by contact, the ball's flight through real air, a camera that is not
/// where its calibration says. It executes throw configurations as a real robot would and
/// reports what a lab would measure, as a [`VirtualThrow`] (so that campaigns, exploration and
/// the diagnosis take it as they take the formula robot's).
///
/// Nothing in it is the forward model's formula: the joints' motion comes out of the arm's
/// dynamics, the release out of the contact between the ball and the palm, the flight out of
/// an aerodynamics of its own ([`Air`](crate::Air)) and the report out of a camera model of its own
/// ([`LabCamera`](crate::LabCamera)). Only the commanded trajectory (the Bézier curves of the configuration,
/// Eq. 1-4) and the commanded release instant (their peak speed along the aperture axis) come
/// from `ballistic_fwd`, as a real controller would take them from the planner.
#[derive(Clone, Debug)]
pub struct PhysicsRobot {
    /// The commanded motion's decoder and the scene (no effects).
    model: ForwardModel,
    arm: Arm,
    truth: PhysicsTruth,
    /// The aperture axis in the tool frame (unit).
    aperture: [f64; 3],
    encoder_rate_hz: Option<f64>,
}

/// The noise of one throw, drawn before it.
#[derive(Clone, Copy, Debug)]
struct Draws {
    opening: f64,
    seat: [f64; 3],
    pixel: [f64; 2],
}

/// What the engine produced for one throw.
#[derive(Clone, Debug)]
struct Outcome {
    release: ReleaseState,
    impact: [f64; 3],
    trace: Option<EncoderTrace>,
}

impl PhysicsRobot {
    /// The physics robot of `model`'s chain (tool frame at the ball's centre) with the masses,
    /// inertias and effort limits of `urdf` (the file `model` was built from), in the scene
    /// `scene` (gravity, bin height, aperture axis, release search; its `effects` must be
    /// empty: the physics is the truth).
    pub fn new(
        urdf: &Urdf,
        model: Model,
        scene: ForwardModelConfig,
        truth: PhysicsTruth,
    ) -> Result<PhysicsRobot, Error> {
        if !scene.effects.is_empty() {
            return Err(Error::InvalidSetting {
                what: "scene.effects (the physics robot has no catalogue effects)",
                value: scene.effects.len() as f64,
                low: 0.0,
                high: 0.0,
            });
        }
        truth.validate(scene.bin_height)?;
        let arm = Arm::new(urdf, &model)?;
        let model = ForwardModel::new(model, scene)?;
        let a = model.config().aperture_axis;
        let n = (a[0] * a[0] + a[1] * a[1] + a[2] * a[2]).sqrt();
        Ok(PhysicsRobot {
            aperture: [a[0] / n, a[1] / n, a[2] / n],
            model,
            arm,
            truth,
            encoder_rate_hz: None,
        })
    }

    /// The same robot recording the joints at `rate_hz` (≤ 10 kHz) during every throw, as its
    /// encoders read them.
    pub fn with_encoder_trace(mut self, rate_hz: f64) -> Result<PhysicsRobot, Error> {
        crate::error::check_range("encoder rate", rate_hz, (1.0, 10_000.0))?;
        self.encoder_rate_hz = Some(rate_hz);
        Ok(self)
    }

    /// The truth.
    pub fn truth(&self) -> &PhysicsTruth {
        &self.truth
    }

    /// The nominal forward model (no effects) that decodes configurations.
    pub fn forward_model(&self) -> &ForwardModel {
        &self.model
    }

    /// Links of the chain whose URDF gives no mass, simulated with the default
    /// ([`crate::DEFAULT_LINK_MASS`]).
    pub fn massless_links(&self) -> &[String] {
        &self.arm.defaulted
    }

    /// Executes a plan's configuration.
    pub fn throw_plan<R: Rng + ?Sized>(
        &self,
        plan: &ThrowPlan,
        rng: &mut R,
    ) -> Result<VirtualThrow, Error> {
        self.throw(&plan.configuration, rng)
    }

    /// Executes a throw configuration once, with this throw's noise drawn from `rng` (six
    /// standard normal draws a throw, whatever the noise).
    pub fn throw<R: Rng + ?Sized>(
        &self,
        config: &ThrowConfiguration,
        rng: &mut R,
    ) -> Result<VirtualThrow, Error> {
        let mut g = || -> f64 { rng.sample(StandardNormal) };
        let n = &self.truth.noise;
        let draws = Draws {
            opening: n.opening_jitter * g(),
            seat: [
                n.seat_jitter * g(),
                n.seat_jitter * g(),
                n.seat_jitter * g(),
            ],
            pixel: [n.pixel_noise * g(), n.pixel_noise * g()],
        };
        self.throw_with(config, draws)
    }

    /// Executes a configuration without noise.
    pub fn noise_free_throw(&self, config: &ThrowConfiguration) -> Result<VirtualThrow, Error> {
        self.throw_with(
            config,
            Draws {
                opening: 0.0,
                seat: [0.0; 3],
                pixel: [0.0; 2],
            },
        )
    }

    fn throw_with(&self, config: &ThrowConfiguration, draws: Draws) -> Result<VirtualThrow, Error> {
        let mut data: ForwardData = self.model.make_data();
        let prepared = self.model.prepare(&mut data, config)?;
        let out = self.simulate(&prepared, &draws)?;
        let h = self.model.config().bin_height;
        let measured = self.truth.camera.report(out.impact, h, draws.pixel);
        let r = &out.release;
        Ok(VirtualThrow {
            measured_landing: measured,
            true_landing: [out.impact[0], out.impact[1]],
            planned_release_time: prepared.planned_time(),
            opening_error: draws.opening,
            true_release: out.release,
            release: ReleaseObservation {
                leave_time: r.leave_time,
                position: r.position,
                velocity: r.velocity,
            },
            encoder_trace: out.trace,
        })
    }

    /// The servo's PD gains for the engine's acceleration-based motors.
    fn gains(&self) -> (f64, f64) {
        let s = &self.truth.servo;
        (s.omega * s.omega, 2.0 * s.zeta * s.omega)
    }

    /// Runs the engine from the motion's start until the ball has left the hand, then flies it.
    fn simulate(&self, throw: &PreparedThrow, draws: &Draws) -> Result<Outcome, Error> {
        let truth = &self.truth;
        let all = throw.motions();
        // Joints held still by the configuration are held rigidly (see `Arm::merged`).
        let moving: Vec<bool> = all
            .iter()
            .map(|m| matches!(m, JointMotion::Curve(_)))
            .collect();
        let held: Vec<f64> = all.iter().map(|m| sample(m, 0.0).0).collect();
        let arm = self.arm.merged(&moving, &held);
        let motions: Vec<&JointMotion> = all
            .iter()
            .zip(&moving)
            .filter(|(_, m)| **m)
            .map(|(j, _)| j)
            .collect();
        let n = motions.len();
        let g = self.model.config().gravity;
        let dt = truth.timestep;
        let control_period = 1.0 / truth.servo.rate_hz;
        let (k, c) = self.gains();
        let ff = truth.servo.feed_forward;

        let mut bodies = RigidBodySet::new();
        let mut colliders = ColliderSet::new();
        let mut impulse_joints = ImpulseJointSet::new();
        let mut multibody_joints = MultibodyJointSet::new();
        let world_from_base = convert::pose(self.model.model().base_placement());

        // The base: fixed, or on its compliant mount (a spherical joint at the base frame's
        // origin whose three rotations are springs).
        let base = match &truth.mount {
            None => bodies.insert(RigidBodyBuilder::fixed().pose(world_from_base)),
            Some(m) => {
                let floor = bodies.insert(RigidBodyBuilder::fixed().pose(world_from_base));
                let base = bodies.insert(
                    RigidBodyBuilder::dynamic()
                        .pose(world_from_base)
                        .additional_mass_properties(arm.base_mass),
                );
                let w = 2.0 * std::f64::consts::PI * m.frequency_hz;
                let mut b = GenericJointBuilder::new(JointAxesMask::LOCKED_SPHERICAL_AXES)
                    .contacts_enabled(false);
                for axis in [JointAxis::AngX, JointAxis::AngY, JointAxis::AngZ] {
                    b = b
                        .motor_model(axis, MotorModel::AccelerationBased)
                        .motor_position(axis, 0.0, w * w, 2.0 * m.damping * w);
                }
                multibody_joints
                    .insert(floor, base, b.build(), true)
                    .ok_or_else(|| failed("the mount could not be built"))?;
                base
            }
        };
        let mut parent = base;
        let mut arm_handles = Vec::with_capacity(n);
        let mut last = base;
        for (i, motion) in motions.iter().enumerate() {
            let body = bodies.insert(
                RigidBodyBuilder::dynamic()
                    .pose(world_from_base)
                    .additional_mass_properties(arm.joints[i].mass),
            );
            let mut joint = arm.engine_joint(i);
            let effort = arm.joints[i].effort * truth.servo.effort_scale;
            let axis = arm.free_axis(i);
            joint.set_motor_max_force(axis, effort);
            let (q0, qd0) = sample(motion, 0.0);
            joint.set_motor(axis, q0, ff * qd0, k, c);
            let h = multibody_joints
                .insert(parent, body, joint, true)
                .ok_or_else(|| failed("an arm joint could not be built"))?;
            arm_handles.push(h);
            parent = body;
            last = body;
        }

        // The start configuration.
        for (i, h) in arm_handles.iter().enumerate() {
            let (mb, id) = multibody_joints
                .get_mut(*h)
                .ok_or_else(|| failed("no multibody"))?;
            let link = mb.link_mut(id).ok_or_else(|| failed("no link"))?;
            link.joint.apply_displacement(&[sample(motions[i], 0.0).0]);
        }
        {
            let (mb, _) = multibody_joints
                .get_mut(arm_handles[0])
                .ok_or_else(|| failed("no multibody"))?;
            mb.forward_kinematics(&bodies, true);
            mb.update_rigid_bodies(&mut bodies, true);
        }

        // The ball in its seat, the palm behind it, the fingers holding it.
        let hand = &truth.hand;
        let r = hand.ball_radius;
        let a = Vector::new(self.aperture[0], self.aperture[1], self.aperture[2]);
        let align = GenericJoint::complete_ang_frame(a);
        let last_from_tool = convert::pose(&arm.last_from_tool);
        let seat = Vector::new(
            hand.seat_offset[0] + draws.seat[0],
            hand.seat_offset[1] + draws.seat[1],
            hand.seat_offset[2] + draws.seat[2],
        );
        let last_from_seat = last_from_tool * RPose::from_translation(seat);
        let palm_centre = -a * (r + PALM_GAP + PALM_HALF_THICKNESS);
        let last_from_palm = last_from_tool * RPose::from_parts(palm_centre, align);
        let hand_pose = *bodies
            .get(last)
            .ok_or_else(|| failed("no hand body"))?
            .position();
        let ball = bodies.insert(
            RigidBodyBuilder::dynamic()
                .pose(hand_pose * last_from_seat)
                .ccd_enabled(false),
        );
        colliders.insert_with_parent(
            ColliderBuilder::ball(r)
                .mass(hand.ball_mass)
                .friction(hand.friction)
                .restitution(0.0),
            ball,
            &mut bodies,
        );
        if hand.palm {
            colliders.insert_with_parent(
                ColliderBuilder::cuboid(
                    PALM_HALF_THICKNESS,
                    hand.palm_half_width,
                    hand.palm_half_width,
                )
                .position(last_from_palm)
                .density(0.0)
                .friction(hand.friction)
                .restitution(0.0),
                last,
                &mut bodies,
            );
        }
        let grip = impulse_joints.insert(last, ball, self.grip_joint(last_from_seat, 1.0), true);

        let mut params = IntegrationParameters {
            dt,
            ..IntegrationParameters::default()
        };
        params.num_solver_iterations = truth.solver_iterations;
        let mut pipeline = PhysicsPipeline::new();
        let mut islands = IslandManager::new();
        let mut broad_phase = DefaultBroadPhase::default();
        let mut narrow_phase = NarrowPhase::new();
        let mut ccd = CCDSolver::new();
        let gravity = Vector::new(0.0, 0.0, -g);

        let duration = motions
            .iter()
            .map(|m| match m {
                JointMotion::Curve(c) => c.end_time(),
                JointMotion::Constant(_) => 0.0,
            })
            .fold(0.0, f64::max);
        let open_at = throw.planned_time() + hand.latency + draws.opening;
        let open_end = open_at + hand.opening_time;
        let mut trace = self.encoder_rate_hz.map(|rate| EncoderTrace {
            rate_hz: rate,
            joint_names: self.arm.joints.iter().map(|j| j.name.clone()).collect(),
            time: Vec::new(),
            positions: Vec::new(),
        });
        let mut next_sample = 0.0;
        let mut next_tick = 0.0;
        let mut t = 0.0;
        let mut grip_on = true;
        let mut leave: Option<ReleaseState> = None;
        let ball_inertia = 0.4 * hand.ball_mass * r * r;
        let ball_spec = Ball {
            radius: r,
            mass: hand.ball_mass,
            inertia: ball_inertia,
        };
        // Until the ball has left, and with encoders until the motion's end (they record it
        // whole, as the formula robot's do).
        while leave.is_none() || (trace.is_some() && t <= duration) {
            if leave.is_none() && t > duration.max(open_end) + HOLD_LIMIT {
                return Err(failed("the ball never left the hand"));
            }
            // The controller's tick: new targets, held until the next.
            if t >= next_tick - 1e-12 {
                for (i, h) in arm_handles.iter().enumerate() {
                    let (q, qd) = sample(motions[i], next_tick);
                    let (mb, id) = multibody_joints
                        .get_mut(*h)
                        .ok_or_else(|| failed("no multibody"))?;
                    let link = mb.link_mut(id).ok_or_else(|| failed("no link"))?;
                    link.joint
                        .data
                        .set_motor(arm.free_axis(i), q, ff * qd, k, c);
                }
                next_tick += control_period;
            }
            // The encoders: the moving joints as the engine has them, the held ones held.
            if let Some(tr) = trace.as_mut()
                && t >= next_sample - 1e-12
                && t <= duration + 1e-9
            {
                tr.time.push(next_sample);
                let mut k = 0;
                for (i, &m) in moving.iter().enumerate() {
                    if !m {
                        tr.positions.push(held[i]);
                        continue;
                    }
                    let (mb, id) = multibody_joints
                        .get(arm_handles[k])
                        .ok_or_else(|| failed("no link"))?;
                    let link = mb.link(id).ok_or_else(|| failed("no link"))?;
                    tr.positions.push(coordinate(&link.joint, arm.free_axis(k)));
                    k += 1;
                }
                next_sample += 1.0 / tr.rate_hz;
            }
            // The fingers.
            if grip_on && t + dt > open_at {
                let s = ((open_end - (t + dt)) / hand.opening_time).clamp(0.0, 1.0);
                let j = impulse_joints
                    .get_mut(grip, true)
                    .ok_or_else(|| failed("no grip"))?;
                if s <= 0.0 {
                    j.data.set_enabled(false);
                    grip_on = false;
                } else {
                    j.data = self.grip_joint(last_from_seat, s * s);
                }
            }
            // The air on the ball.
            {
                let b = bodies.get_mut(ball).ok_or_else(|| failed("no ball"))?;
                b.reset_forces(false);
                b.reset_torques(false);
                let (f, tq) = truth.air.load(
                    &ball_spec,
                    convert::array(b.linvel()),
                    convert::array(b.angvel()),
                );
                b.add_force(Vector::new(f[0], f[1], f[2]), true);
                b.add_torque(Vector::new(tq[0], tq[1], tq[2]), true);
            }
            pipeline.step(
                gravity,
                &params,
                &mut islands,
                &mut broad_phase,
                &mut narrow_phase,
                &mut bodies,
                &mut colliders,
                &mut impulse_joints,
                &mut multibody_joints,
                &mut rapier3d_f64::prelude::SoftBodySet::new(),
                &mut ccd,
                &(),
                &(),
            );
            t += dt;
            if !grip_on && leave.is_none() {
                let hand_now = *bodies
                    .get(last)
                    .ok_or_else(|| failed("no hand"))?
                    .position();
                let palm = hand_now * last_from_palm;
                let b = bodies.get(ball).ok_or_else(|| failed("no ball"))?;
                let p = b.translation();
                // The distance from the ball's surface to the palm plate.
                let local = palm.inverse_transform_point(p);
                let half = Vector::new(
                    PALM_HALF_THICKNESS,
                    hand.palm_half_width,
                    hand.palm_half_width,
                );
                let nearest = local.clamp(-half, half);
                let gap = if hand.palm {
                    (local - nearest).length() - r
                } else {
                    f64::INFINITY
                };
                if gap > GONE {
                    let hv = bodies.get(last).ok_or_else(|| failed("no hand"))?;
                    let tool = hand_now * last_from_tool;
                    let axis = tool.rotation * a;
                    let hand_vel = hv.velocity_at_point(tool.translation);
                    leave = Some(ReleaseState {
                        leave_time: t,
                        planned_time: throw.planned_time(),
                        position: convert::array(p),
                        velocity: convert::array(b.linvel()),
                        hand_velocity: convert::array(hand_vel),
                        aperture_axis: convert::array(axis),
                        speed_along_axis: hand_vel.dot(axis),
                        spin: convert::array(b.angvel()),
                    });
                }
            }
            if !t.is_finite() {
                return Err(failed("the simulation diverged"));
            }
        }
        let release = leave.ok_or_else(|| failed("no release"))?;
        let start = State {
            position: release.position,
            velocity: release.velocity,
            spin: release.spin,
        };
        if !release
            .velocity
            .iter()
            .chain(&release.position)
            .all(|v| v.is_finite())
        {
            return Err(failed("the simulation diverged"));
        }
        let h = self.model.config().bin_height;
        let (end, _) = truth
            .air
            .fly_to(&ball_spec, g, start, h)
            .ok_or_else(|| failed("the ball never came down through the bin's plane"))?;
        Ok(Outcome {
            release,
            impact: end.position,
            trace,
        })
    }

    /// The fingers' six-axis spring to the seat, at `scale` of its full stiffness.
    fn grip_joint(&self, last_from_seat: RPose, scale: f64) -> GenericJoint {
        let (k, c) = (
            GRIP_OMEGA * GRIP_OMEGA * scale,
            2.0 * GRIP_OMEGA * scale.sqrt(),
        );
        let mut b = GenericJointBuilder::new(JointAxesMask::empty())
            .local_frame1(last_from_seat)
            .local_frame2(RPose::IDENTITY)
            // The ball touches the palm while the fingers hold it, and after.
            .contacts_enabled(true);
        for axis in [
            JointAxis::LinX,
            JointAxis::LinY,
            JointAxis::LinZ,
            JointAxis::AngX,
            JointAxis::AngY,
            JointAxis::AngZ,
        ] {
            b = b
                .motor_model(axis, MotorModel::AccelerationBased)
                .motor_position(axis, 0.0, k, c);
        }
        b.build()
    }
}

/// The commanded position and velocity of a joint at `t`.
fn sample(m: &JointMotion, t: f64) -> (f64, f64) {
    let s = m.state_at(t);
    (s.q, s.qd)
}

/// A joint's coordinate (angle or displacement) as its encoder reads it.
fn coordinate(joint: &rapier3d_f64::prelude::MultibodyJoint, axis: JointAxis) -> f64 {
    let c = joint.coords();
    match axis {
        JointAxis::LinX => c[0],
        _ => c[3],
    }
}

fn failed(reason: &str) -> Error {
    Error::ThrowFailed {
        reason: reason.to_owned(),
    }
}

impl throw_testbed::Robot for PhysicsRobot {
    fn execute(
        &self,
        configuration: &ThrowConfiguration,
        rng: &mut dyn rand::RngCore,
    ) -> Result<VirtualThrow, throw_testbed::Error> {
        self.throw(configuration, rng).map_err(into_testbed)
    }

    fn execute_noise_free(
        &self,
        configuration: &ThrowConfiguration,
    ) -> Result<VirtualThrow, throw_testbed::Error> {
        self.noise_free_throw(configuration).map_err(into_testbed)
    }

    /// The camera's report of the point, with the pixel noise (two standard normal draws).
    fn locate(
        &self,
        point: [f64; 2],
        rng: &mut dyn rand::RngCore,
    ) -> Result<[f64; 2], throw_testbed::Error> {
        let h = self.model.config().bin_height;
        let sigma = self.truth.noise.pixel_noise;
        let z: [f64; 2] = [rng.sample(StandardNormal), rng.sample(StandardNormal)];
        Ok(self
            .truth
            .camera
            .report([point[0], point[1], h], h, [sigma * z[0], sigma * z[1]]))
    }
}

/// A physics error as the testbed's.
fn into_testbed(e: Error) -> throw_testbed::Error {
    match e {
        Error::Model(m) => throw_testbed::Error::Model(m),
        other => throw_testbed::Error::Robot(Box::new(other)),
    }
}
