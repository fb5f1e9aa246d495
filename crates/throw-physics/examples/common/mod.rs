//! The shipped robot as the physics examples use it.

use ballistic_fwd::{ForwardModelConfig, ReleaseRule, ReleaseVelocity, ThrowConfiguration};
use kinematics::{Model, Urdf};
use throw_planner::{Planner, PlannerConfig};

/// The shipped throwbot: its URDF, its throwing chain and the default planner from its source
/// throw with the release rule `velocity`.
pub(crate) struct Throwbot {
    pub(crate) urdf: Urdf,
    pub(crate) model: Model,
    pub(crate) planner: Planner,
}

pub(crate) fn throwbot(velocity: ReleaseVelocity) -> Result<Throwbot, Box<dyn std::error::Error>> {
    let root = concat!(env!("CARGO_MANIFEST_DIR"), "/../../robots/");
    let urdf = Urdf::from_file(format!("{root}throwbot.urdf"))?;
    let model = urdf.chain("base_link", "ball")?;
    let source = ThrowConfiguration::from_file(format!("{root}throwbot_source.json"))?
        .with_release(ReleaseRule { velocity });
    let planner = Planner::new(
        model.clone(),
        ForwardModelConfig::default(),
        source,
        PlannerConfig::default(),
    )?;
    Ok(Throwbot {
        urdf,
        model,
        planner,
    })
}
