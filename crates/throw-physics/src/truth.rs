//! What the physics robot really is: its servos, its hand, its mount, the air, the camera and
//! its noise — settings of physical parts, none of them a catalogue formula.

use serde::{Deserialize, Serialize};

use crate::air::Air;
use crate::camera::LabCamera;
use crate::error::{Error, check_range};

/// The joints' position servos: a PD law on each joint, `τ = M̂ (ω² (q_cmd − q) + 2ζω (k_ff
/// q̇_cmd − q̇))` with `M̂` the joint's effective inertia as the engine sees it, solved implicitly
/// with the rest of the arm's dynamics and capped at the URDF's effort limit times
/// `effort_scale`.
///
/// How it differs from the catalogue's `servo` (`ballistic_fwd::Servo`): there every joint is an
/// independent linear second-order system; here the joints push against the arm's real
/// dynamics — inertia that changes with the pose, the coupling torques of the other joints,
/// gravity — and saturate at their torque limits.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ServoSettings {
    /// Bandwidth `ω` \[rad/s\], in `[5, 2000]`. Default: 400 (a stiff industrial servo).
    pub omega: f64,
    /// Damping ratio `ζ`, in `[0.1, 5]`. Default: 1.
    pub zeta: f64,
    /// Velocity feed-forward `k_ff`, in `[0, 1.5]`. Default: 1.
    pub feed_forward: f64,
    /// Scale of every joint's URDF effort limit, in `[0.01, 100]`. Default: 1.
    pub effort_scale: f64,
    /// The controller's rate \[Hz\]: the targets are updated at it and held between its ticks,
    /// in `[50, 10000]`. Default: 1000.
    pub rate_hz: f64,
}

impl Default for ServoSettings {
    fn default() -> Self {
        ServoSettings {
            omega: 400.0,
            zeta: 1.0,
            feed_forward: 1.0,
            effort_scale: 1.0,
            rate_hz: 1000.0,
        }
    }
}

/// The hand and the ball: the ball sits against a palm plate, held by the fingers (a stiff
/// six-axis spring to its seat); told to open, the fingers let go over `opening_time` after
/// `latency`, and the ball leaves by contact — pushed by the palm, sliding or rolling on it with
/// friction — so that a late, slow or slipping release, and the spin the ball takes, come out of
/// the contact, not from a formula.
///
/// How it differs from the catalogue's release effects (`release_delay`, `ball_offset`,
/// `finger_slip`): those shift the release instant, the ball's centre or turn its velocity by
/// fixed amounts; here the ball leaves when and how the contact lets it, which depends on the
/// hand's acceleration and rotation at that moment.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct HandSettings {
    /// Time from the open command to the fingers starting to open \[s\], in `[0, 0.2]`.
    /// Default: 0.
    pub latency: f64,
    /// Time the fingers take to let go completely \[s\], in `[0.0005, 0.2]`. Default: 0.001.
    pub opening_time: f64,
    /// Coulomb friction between the ball and the palm, in `[0, 2]`. Default: 0.6.
    pub friction: f64,
    /// Ball radius \[m\], in `[0.005, 0.2]`. Default: 0.035 (throwbot's 7 cm ball).
    pub ball_radius: f64,
    /// Ball mass \[kg\], in `[0.001, 5]`. Default: 0.057.
    pub ball_mass: f64,
    /// Where the ball really sits, relative to the tool frame's origin, in the tool frame \[m\],
    /// each in `[−0.05, 0.05]`. Default: at the tool frame's origin.
    pub seat_offset: [f64; 3],
    /// A palm plate behind the ball (on the side opposite the aperture axis): the ball leaves
    /// only when the hand brakes harder than gravity pulls the ball back along the axis, and
    /// rolls on the palm with `friction` while it is pushed. Default: false (the fingers alone
    /// hold the ball, as a gripper whose jaws close around it; it leaves when they let go).
    pub palm: bool,
    /// The palm's half-width \[m\], in `[0.005, 0.2]`. Default: 0.04.
    pub palm_half_width: f64,
}

impl Default for HandSettings {
    fn default() -> Self {
        HandSettings {
            latency: 0.0,
            opening_time: 0.001,
            friction: 0.6,
            ball_radius: 0.035,
            ball_mass: 0.057,
            seat_offset: [0.0; 3],
            palm: false,
            palm_half_width: 0.04,
        }
    }
}

/// The robot's base on a compliant mount: the whole robot pivots about the floor point below
/// its base frame, each of the three rotations a spring and a damper, driven by the reaction of
/// the arm's motion (the engine's multibody dynamics, not a formula).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MountSettings {
    /// Natural frequency of the mount's springs, as the engine's joint motors set it \[Hz\],
    /// in `[0.5, 50]`.
    pub frequency_hz: f64,
    /// Damping ratio, in `[0.01, 2]`.
    pub damping: f64,
}

/// Throw-to-throw noise, physical: the fingers' timing, where the ball sits in the hand, the
/// pixel read by the camera.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct PhysicsNoise {
    /// Standard deviation of the fingers' opening instant \[s\], in `[0, 0.1]`. Default: 0.
    pub opening_jitter: f64,
    /// Standard deviation of the ball's seat in the hand, each axis \[m\], in `[0, 0.01]`.
    /// Default: 0.
    pub seat_jitter: f64,
    /// Standard deviation of the camera's pixel read, each axis \[px\], in `[0, 20]`.
    /// Default: 0.
    pub pixel_noise: f64,
}

impl PhysicsNoise {
    /// No noise.
    pub fn none() -> PhysicsNoise {
        PhysicsNoise::default()
    }

    /// Noise of the paper's size (§7): the hand's 14 ms opening jitter, 2 mm of seat
    /// variation, and a pixel noise of 1.5 px (about 5 mm on the bin's plane from the default
    /// camera).
    pub fn paper() -> PhysicsNoise {
        PhysicsNoise {
            opening_jitter: 0.014,
            seat_jitter: 0.002,
            pixel_noise: 1.5,
        }
    }
}

/// Everything the physics robot really is. The default is a well-built robot in a vacuum with
/// an ideal camera and no noise: the forward model's assumptions, as far as physics allows.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct PhysicsTruth {
    /// The joints' servos.
    pub servo: ServoSettings,
    /// The hand and the ball.
    pub hand: HandSettings,
    /// A compliant mount under the base. Default: none (the base is rigid).
    pub mount: Option<MountSettings>,
    /// The air. Default: vacuum.
    pub air: Air,
    /// The camera that reports landings. Default: ideal.
    pub camera: LabCamera,
    /// The noise. Default: none.
    pub noise: PhysicsNoise,
    /// The engine's time step \[s\], in `[1e-5, 0.002]`, at most the controller's period.
    /// Default: 0.001.
    pub timestep: f64,
    /// The engine's constraint-solver iterations a step, in `[1, 50]`. Default: 2 (the
    /// shipped robot's landings move by < 1 mm from 2 to 8).
    pub solver_iterations: usize,
}

impl Default for PhysicsTruth {
    fn default() -> Self {
        PhysicsTruth {
            servo: ServoSettings::default(),
            hand: HandSettings::default(),
            mount: None,
            air: Air::default(),
            camera: LabCamera::default(),
            noise: PhysicsNoise::default(),
            timestep: 0.001,
            solver_iterations: 2,
        }
    }
}

impl PhysicsTruth {
    /// Parses a truth from JSON (every field optional).
    pub fn from_json(text: &str) -> Result<PhysicsTruth, serde_json::Error> {
        serde_json::from_str(text)
    }

    /// Checks every setting's range (the camera against the bin's plane at `bin_height`).
    pub fn validate(&self, bin_height: f64) -> Result<(), Error> {
        let s = &self.servo;
        check_range("servo.omega", s.omega, (5.0, 2000.0))?;
        check_range("servo.zeta", s.zeta, (0.1, 5.0))?;
        check_range("servo.feed_forward", s.feed_forward, (0.0, 1.5))?;
        check_range("servo.effort_scale", s.effort_scale, (0.01, 100.0))?;
        check_range("servo.rate_hz", s.rate_hz, (50.0, 10_000.0))?;
        let h = &self.hand;
        check_range("hand.latency", h.latency, (0.0, 0.2))?;
        check_range("hand.opening_time", h.opening_time, (0.0005, 0.2))?;
        check_range("hand.friction", h.friction, (0.0, 2.0))?;
        check_range("hand.ball_radius", h.ball_radius, (0.005, 0.2))?;
        check_range("hand.ball_mass", h.ball_mass, (0.001, 5.0))?;
        for v in h.seat_offset {
            check_range("hand.seat_offset", v, (-0.05, 0.05))?;
        }
        check_range("hand.palm_half_width", h.palm_half_width, (0.005, 0.2))?;
        if let Some(m) = &self.mount {
            check_range("mount.frequency_hz", m.frequency_hz, (0.5, 50.0))?;
            check_range("mount.damping", m.damping, (0.01, 2.0))?;
        }
        self.air.validate()?;
        self.camera.validate(bin_height)?;
        let n = &self.noise;
        check_range("noise.opening_jitter", n.opening_jitter, (0.0, 0.1))?;
        check_range("noise.seat_jitter", n.seat_jitter, (0.0, 0.01))?;
        check_range("noise.pixel_noise", n.pixel_noise, (0.0, 20.0))?;
        check_range("timestep", self.timestep, (1e-5, 0.002))?;
        check_range("timestep", self.timestep, (1e-5, 1.0 / s.rate_hz))?;
        check_range(
            "solver_iterations",
            self.solver_iterations as f64,
            (1.0, 50.0),
        )
    }
}
