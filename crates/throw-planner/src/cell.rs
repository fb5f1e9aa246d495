//! A throwing cell in one file: the robot (its URDF chain, where it is mounted, where the ball
//! sits, which way the hand opens), the bin's height, the source throw, the reachable region,
//! the templates, the release bounds and the keep-out — everything `first_throw` finds and a
//! planner needs, so that no plan is made for a robot standing elsewhere than the one the
//! region was found for.

use std::path::{Path, PathBuf};

use ballistic_fwd::{ForwardModelConfig, ThrowConfiguration};
use kinematics::{Model, Pose, Urdf};
use serde::{Deserialize, Serialize};

use crate::config::{PlannerConfig, ReleaseBounds};
use crate::error::{DataError, PlanError};
use crate::files;
use crate::first_throw::{FirstThrow, FirstThrowConfig};
use crate::keep_out::KeepOutConfig;
use crate::planner::Planner;
use crate::region::Region;
use crate::templates::TemplateLibrary;

/// Version of the cell file format ([`ThrowCell::save`]).
pub const CELL_VERSION: u32 = 1;

/// How a robot stands and holds the ball: what the URDF does not say.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RobotSetup {
    /// The URDF file. In a cell file: absolute, or relative to the file's folder
    /// ([`ThrowCell::load`] resolves it).
    pub urdf: PathBuf,
    /// The link fixed to the world, where the chain starts.
    pub base: String,
    /// The link that holds the ball.
    pub tip: String,
    /// The base link's pose in the world: `[x, y, z]` \[m\] and URDF roll, pitch, yaw \[rad\]
    /// (all zero: the base at the world's origin).
    pub mount: [f64; 6],
    /// The ball's centre in the tip link's frame \[m\] (the chain's tool frame).
    pub ball: [f64; 3],
    /// The direction the opening hand lets the ball go, in the tip link's frame.
    pub aperture: [f64; 3],
}

impl RobotSetup {
    /// The chain (the ball as its tool frame, mounted) and the forward-model settings (aperture
    /// axis, `bin_height`).
    pub fn build(&self, bin_height: f64) -> Result<(Model, ForwardModelConfig), PlanError> {
        let [x, y, z, roll, pitch, yaw] = self.mount;
        let model = Urdf::from_file(&self.urdf)?
            .chain(&self.base, &self.tip)?
            .with_tool(Pose::from_xyz_rpy(self.ball, [0.0; 3]))?;
        let mount = Pose::from_xyz_rpy([x, y, z], [roll, pitch, yaw]);
        let model = if mount == Pose::IDENTITY {
            model
        } else {
            model.with_base(mount)?
        };
        let forward = ForwardModelConfig {
            aperture_axis: self.aperture,
            bin_height,
            ..ForwardModelConfig::default()
        };
        forward.validate()?;
        Ok((model, forward))
    }

    /// What differs between this set-up and `other`, a phrase each (`mount [0, 0, 0.8, 0, 0, 0]
    /// here, [0, 0, 0, 0, 0, 0] there`); numbers equal within 10⁻⁹ count as equal, and URDF
    /// paths by their file names.
    pub fn differences(&self, other: &RobotSetup) -> Vec<String> {
        let mut out = Vec::new();
        let name = |p: &Path| p.file_name().map(|n| n.to_os_string());
        if name(&self.urdf) != name(&other.urdf) {
            out.push(format!(
                "urdf {} here, {} there",
                self.urdf.display(),
                other.urdf.display()
            ));
        }
        for (what, a, b) in [
            ("base", &self.base, &other.base),
            ("tip", &self.tip, &other.tip),
        ] {
            if a != b {
                out.push(format!("{what} {a:?} here, {b:?} there"));
            }
        }
        let close = |a: &[f64], b: &[f64]| a.iter().zip(b).all(|(x, y)| (x - y).abs() <= 1e-9);
        for (what, a, b) in [
            ("mount", &self.mount[..], &other.mount[..]),
            ("ball", &self.ball[..], &other.ball[..]),
            ("aperture", &self.aperture[..], &other.aperture[..]),
        ] {
            if !close(a, b) {
                out.push(format!("{what} {a:?} here, {b:?} there"));
            }
        }
        out
    }
}

/// A robot's throwing cell: the robot, the bin's height and what [`crate::first_throw`] found
/// for it, in one file (`first_throw --out DIR` writes `DIR/cell.json`).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ThrowCell {
    /// The robot.
    pub robot: RobotSetup,
    /// The height of the bin's rim in the world frame \[m\].
    pub bin_height: f64,
    /// The release bounds every throw of the cell kept to (`first_throw`'s elevation bounds: no
    /// throw downwards).
    pub release: ReleaseBounds,
    /// What the arm keeps clear of (the table it stands on).
    pub keep_out: KeepOutConfig,
    /// The source throw configuration.
    pub source: ThrowConfiguration,
    /// The reachable region.
    pub region: Region,
    /// The source and every ray's nearest and farthest throw.
    pub templates: TemplateLibrary,
}

#[derive(Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct CellFile {
    version: u32,
    #[serde(flatten)]
    cell: ThrowCell,
}

impl ThrowCell {
    /// The cell of `robot` from what [`crate::first_throw`] found for it with `config`.
    pub fn new(robot: RobotSetup, found: &FirstThrow, config: &FirstThrowConfig) -> ThrowCell {
        ThrowCell {
            robot,
            bin_height: config.bin_height,
            release: ReleaseBounds {
                elevation: Some(config.elevation),
                ..ReleaseBounds::default()
            },
            keep_out: config.keep_out.clone(),
            source: found.source.clone(),
            region: found.region.clone(),
            templates: found.templates.clone(),
        }
    }

    /// The planner settings of the cell: `base` (e.g. [`PlannerConfig::default`] or a user's
    /// file) with the cell's bin height, region, release bounds and keep-out in place of its own
    /// (the region was found under them).
    pub fn planner_config(&self, base: PlannerConfig) -> PlannerConfig {
        PlannerConfig {
            bin_height: self.bin_height,
            region: Some(self.region.clone()),
            release: self.release,
            keep_out: self.keep_out.clone(),
            ..base
        }
    }

    /// The cell's planner: its robot, its source, [`Self::planner_config`] of `base`, and its
    /// templates.
    pub fn planner(&self, base: PlannerConfig) -> Result<Planner, PlanError> {
        let (model, forward) = self.robot.build(self.bin_height)?;
        Planner::new(
            model,
            forward,
            self.source.clone(),
            self.planner_config(base),
        )?
        .with_templates(self.templates.clone())
    }

    /// The cell as JSON (`{"version": 1, "robot": {...}, "bin_height": h, "release": {...},
    /// "keep_out": {...}, "source": {...}, "region": {...}, "templates": {...}}`).
    pub fn to_json(&self) -> Result<String, DataError> {
        Ok(serde_json::to_string_pretty(&CellFile {
            version: CELL_VERSION,
            cell: self.clone(),
        })?)
    }

    /// Reads a cell from JSON: its version, region and templates checked.
    pub fn from_json(text: &str) -> Result<ThrowCell, DataError> {
        let f: CellFile = serde_json::from_str(text)?;
        if f.version != CELL_VERSION {
            return Err(DataError::UnsupportedFileVersion {
                what: "throw cell",
                version: f.version,
                supported: CELL_VERSION,
            });
        }
        let cell = f.cell;
        cell.region
            .validate()
            .map_err(|reason| DataError::InvalidRegion { reason })?;
        cell.templates.validate()?;
        let mut numbers = cell
            .robot
            .mount
            .iter()
            .chain(&cell.robot.ball)
            .chain(&cell.robot.aperture)
            .chain(std::iter::once(&cell.bin_height));
        if !numbers.all(|v| v.is_finite()) {
            return Err(DataError::NonFinite {
                what: "throw cell's robot set-up or bin height".to_string(),
            });
        }
        Ok(cell)
    }

    /// Writes the cell to `path` (atomically).
    pub fn save(&self, path: impl AsRef<Path>) -> Result<(), DataError> {
        files::write_atomically(path.as_ref(), self.to_json()?.as_bytes())
    }

    /// Reads a cell written by [`Self::save`]; a relative URDF path in it is taken from the
    /// file's folder (so the cell works from any working directory).
    pub fn load(path: impl AsRef<Path>) -> Result<ThrowCell, DataError> {
        let path = path.as_ref();
        let mut cell = ThrowCell::from_json(&files::read_to_string(path)?)?;
        if cell.robot.urdf.is_relative()
            && let Some(dir) = path.parent()
        {
            cell.robot.urdf = dir.join(&cell.robot.urdf);
        }
        Ok(cell)
    }
}
