//! The shipped robot as a virtual robot with a preset's hidden truth, and the planner that knows
//! only the paper's model of it (shared by the examples that run experiments on it).

use std::path::Path;

use ballistic_fwd::{ForwardModelConfig, ThrowConfiguration};
use kinematics::Urdf;
use throw_planner::{Planner, PlannerConfig};
use throw_testbed::{Preset, VirtualRobot};

/// The shipped robot under `preset`'s truth.
pub(crate) struct Shipped {
    pub(crate) preset: Preset,
    pub(crate) robot: VirtualRobot,
    pub(crate) planner: Planner,
}

/// `robots/throwbot.urdf` (base to ball) with its source throw, as the virtual robot of `preset`
/// and as a planner with the paper's model and the default settings.
pub(crate) fn shipped(root: &Path, preset: &str) -> anyhow::Result<Shipped> {
    let model = Urdf::from_file(root.join("robots/throwbot.urdf"))?.chain("base_link", "ball")?;
    let source = ThrowConfiguration::from_file(root.join("robots/throwbot_source.json"))?;
    let preset = Preset::named(preset, &source)?;
    let robot = VirtualRobot::new(
        model.clone(),
        ForwardModelConfig::default(),
        preset.truth.clone(),
    )?;
    let planner = Planner::new(
        model,
        ForwardModelConfig::default(),
        source,
        PlannerConfig::default(),
    )?;
    Ok(Shipped {
        preset,
        robot,
        planner,
    })
}
