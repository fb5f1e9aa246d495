//! The robot options every example that takes a robot shares (`first_throw`, `throw_at`,
//! `diagnose`, `predict`): which URDF chain throws, where it is mounted, where the ball sits in
//! the hand and which way the hand opens.

use std::path::{Path, PathBuf};

use anyhow::{Context, bail};
use ballistic_fwd::ForwardModelConfig;
use kinematics::{Model, Pose, Urdf};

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

    /// The chain (ball as its tool frame, mounted) and the forward-model settings (aperture
    /// axis in the ball frame, which is parallel to the tip link's frame; bin height).
    ///
    /// The shipped robot: `robots/throwbot.urdf`, `base_link` → `ball` (the ball's link in the
    /// hand), aperture +x (the palm normal). Another URDF: `--base` and `--tip` are
    /// needed; the ball defaults to the tip link's origin and the aperture to +z (the ROS
    /// `tool0` convention: z is the approach axis, out of the gripper).
    pub(crate) fn build(&self, root: &Path) -> anyhow::Result<(Model, ForwardModelConfig)> {
        let (urdf, base, tip, ball, aperture) = match &self.urdf {
            None => {
                if self.base.is_some() || self.tip.is_some() {
                    bail!("--base and --tip need --urdf");
                }
                (
                    root.join("robots/throwbot.urdf"),
                    "base_link".to_string(),
                    "ball".to_string(),
                    self.ball.unwrap_or([0.0; 3]),
                    self.aperture.unwrap_or([1.0, 0.0, 0.0]),
                )
            }
            Some(path) => {
                let (Some(base), Some(tip)) = (&self.base, &self.tip) else {
                    bail!("--urdf needs --base LINK and --tip LINK (the throwing chain)");
                };
                (
                    path.clone(),
                    base.clone(),
                    tip.clone(),
                    self.ball.unwrap_or([0.0; 3]),
                    self.aperture.unwrap_or([0.0, 0.0, 1.0]),
                )
            }
        };
        let mut model = Urdf::from_file(&urdf)
            .with_context(|| format!("reading {}", urdf.display()))?
            .chain(&base, &tip)?
            .with_tool(Pose::from_xyz_rpy(ball, [0.0; 3]))?;
        if let Some([x, y, z, roll, pitch, yaw]) = self.mount {
            model = model.with_base(Pose::from_xyz_rpy([x, y, z], [roll, pitch, yaw]))?;
        }
        let forward = ForwardModelConfig {
            aperture_axis: aperture,
            bin_height: self.bin_height(),
            ..ForwardModelConfig::default()
        };
        forward.validate()?;
        Ok((model, forward))
    }
}
