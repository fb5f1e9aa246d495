//! The robot options every example that takes a robot shares (`first_throw`, `throw_at`,
//! `diagnose`, `predict`): which URDF chain throws, where it is mounted, where the ball sits in
//! the hand and which way the hand opens.

use std::path::{Path, PathBuf};

use anyhow::{Context, bail};
use ballistic_fwd::ForwardModelConfig;
use kinematics::Model;
use throw_planner::{RobotSetup, ThrowCell};

/// `--urdf FILE --base LINK --tip LINK [--mount X,Y,Z,ROLL,PITCH,YAW] [--ball X,Y,Z]
/// [--aperture X,Y,Z] [--bin-height H]`; without `--urdf`, the shipped robot. `--tool X,Y,Z` is
/// another name of `--ball` (the ball's centre is the chain's tool frame).
#[derive(Debug, Default)]
pub(crate) struct RobotArgs {
    pub(crate) urdf: Option<PathBuf>,
    pub(crate) base: Option<String>,
    pub(crate) tip: Option<String>,
    pub(crate) mount: Option<[f64; 6]>,
    pub(crate) ball: Option<[f64; 3]>,
    pub(crate) aperture: Option<[f64; 3]>,
    pub(crate) bin_height: Option<f64>,
}

/// The usage line of the robot options.
pub(crate) const USAGE: &str = "[--urdf FILE --base LINK --tip LINK] [--mount X,Y,Z,ROLL,PITCH,YAW] \
                         [--ball X,Y,Z] [--aperture X,Y,Z] [--bin-height H]";

fn numbers<const N: usize>(flag: &str, text: &str) -> anyhow::Result<[f64; N]> {
    let v: Vec<f64> = text
        .split(',')
        .map(|s| s.trim().parse::<f64>())
        .collect::<Result<_, _>>()
        .with_context(|| format!("{flag}: {text:?} is not a list of numbers"))?;
    let n = v.len();
    v.try_into()
        .map_err(|_| anyhow::anyhow!("{flag}: expected {N} comma-separated numbers, got {n}"))
}

impl RobotArgs {
    /// Takes `flag` (and its value from `value`) if it is a robot option; `Ok(false)` if not.
    pub(crate) fn take(
        &mut self,
        flag: &str,
        value: &mut dyn FnMut() -> anyhow::Result<String>,
    ) -> anyhow::Result<bool> {
        match flag {
            "--urdf" => self.urdf = Some(value()?.into()),
            "--base" => self.base = Some(value()?),
            "--tip" => self.tip = Some(value()?),
            "--mount" => self.mount = Some(numbers::<6>(flag, &value()?)?),
            "--ball" | "--tool" => self.ball = Some(numbers::<3>(flag, &value()?)?),
            "--tool-rpy" => bail!(
                "--tool-rpy is gone: the ball's frame is parallel to the tip link's; give the \
                 hand's opening direction in the tip link's frame with --aperture X,Y,Z"
            ),
            "--aperture" => self.aperture = Some(numbers::<3>(flag, &value()?)?),
            "--bin-height" => {
                let v = value()?;
                self.bin_height = Some(v.parse().with_context(|| format!("{flag}: {v:?}"))?);
            }
            _ => return Ok(false),
        }
        Ok(true)
    }

    /// The bin height \[m\] (default 0.34, the paper's bin).
    pub(crate) fn bin_height(&self) -> f64 {
        self.bin_height.unwrap_or(0.34)
    }

    /// The robot the options describe, as a [`RobotSetup`].
    ///
    /// The shipped robot: `robots/throwbot.urdf`, `base_link` → `ball` (the ball's link in the
    /// hand), aperture +x (the palm normal). Another URDF: `--base` and `--tip` are
    /// needed; the ball defaults to the tip link's origin and the aperture to +z (the ROS
    /// `tool0` convention: z is the approach axis, out of the gripper).
    pub(crate) fn setup(&self, root: &Path) -> anyhow::Result<RobotSetup> {
        let (urdf, base, tip, aperture) = match &self.urdf {
            None => {
                if self.base.is_some() || self.tip.is_some() {
                    bail!("--base and --tip need --urdf");
                }
                (
                    root.join("robots/throwbot.urdf"),
                    "base_link".to_string(),
                    "ball".to_string(),
                    [1.0, 0.0, 0.0],
                )
            }
            Some(path) => {
                let (Some(base), Some(tip)) = (&self.base, &self.tip) else {
                    bail!("--urdf needs --base LINK and --tip LINK (the throwing chain)");
                };
                (path.clone(), base.clone(), tip.clone(), [0.0, 0.0, 1.0])
            }
        };
        Ok(RobotSetup {
            urdf,
            base,
            tip,
            mount: self.mount.unwrap_or([0.0; 6]),
            ball: self.ball.unwrap_or([0.0; 3]),
            aperture: self.aperture.unwrap_or(aperture),
        })
    }

    /// The chain (ball as its tool frame, mounted) and the forward-model settings (aperture
    /// axis in the ball frame, which is parallel to the tip link's frame; bin height).
    pub(crate) fn build(&self, root: &Path) -> anyhow::Result<(Model, ForwardModelConfig)> {
        let setup = self.setup(root)?;
        setup
            .build(self.bin_height())
            .with_context(|| format!("building the robot from {}", setup.urdf.display()))
    }

    /// True when any robot option was given.
    #[allow(dead_code)] // not every example takes a cell
    pub(crate) fn any(&self) -> bool {
        self.urdf.is_some()
            || self.base.is_some()
            || self.tip.is_some()
            || self.mount.is_some()
            || self.ball.is_some()
            || self.aperture.is_some()
            || self.bin_height.is_some()
    }

    /// The throwing cell at `path`, checked against the robot options given with it: each one
    /// given must agree with the cell's (a region found for a robot on a table is no region
    /// for the same robot on the floor).
    #[allow(dead_code)] // not every example takes a cell
    pub(crate) fn cell(&self, path: &Path) -> anyhow::Result<ThrowCell> {
        let cell = ThrowCell::load(path)?;
        if !self.any() {
            return Ok(cell);
        }
        let given = RobotSetup {
            urdf: self.urdf.clone().unwrap_or_else(|| cell.robot.urdf.clone()),
            base: self.base.clone().unwrap_or_else(|| cell.robot.base.clone()),
            tip: self.tip.clone().unwrap_or_else(|| cell.robot.tip.clone()),
            mount: self.mount.unwrap_or(cell.robot.mount),
            ball: self.ball.unwrap_or(cell.robot.ball),
            aperture: self.aperture.unwrap_or(cell.robot.aperture),
        };
        let mut differences = given.differences(&cell.robot);
        if let Some(h) = self.bin_height
            && (h - cell.bin_height).abs() > 1e-9
        {
            differences.push(format!("bin height {h} here, {} there", cell.bin_height));
        }
        if !differences.is_empty() {
            bail!(
                "the robot options given differ from the cell {} was found for ({}, the cell's \
                 second): give --cell alone, or run first_throw again for this robot",
                path.display(),
                differences.join("; ")
            );
        }
        Ok(cell)
    }
}
