//! The main demo: load the shipped robot and its source throw configuration (robots/), predict
//! where the ball lands with the paper's forward model (§3) — exactly and with the paper's
//! sampled search — check the throw against the robot's limits (Eq. 10), and write the joint
//! trajectory sampled at the control rate to a CSV file.
//!
//! ```text
//! cargo run --release --example throw_demo [-- OUT.csv]
//! ```

#[path = "common/pipe.rs"]
mod pipe;

use ballistic_fwd::{
    Differentiation, Encoding, EncodingConfig, ForwardModel, ForwardModelConfig, JointRole,
    PeakSearch, PenaltyWeights, ThrowConfiguration,
};
use kinematics::Urdf;

/// Control rate of the exported trajectory \[Hz\].
const CONTROL_RATE: f64 = 100.0;

fn main() -> anyhow::Result<()> {
    pipe::exit_quietly_on_broken_pipe();
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
    let out = std::env::args()
        .nth(1)
        .map(std::path::PathBuf::from)
        .unwrap_or_else(|| root.join("target/throw_demo_trajectory.csv"));

    // Tool frame at the ball's centre; its x axis is the hand's aperture axis (palm normal).
    let model = Urdf::from_file(root.join("robots/throwbot.urdf"))?.chain("base_link", "ball")?;
    let cfg = ThrowConfiguration::from_file(root.join("robots/throwbot_source.json"))?;
    println!(
        "robot {:?}: chain {} -> {}, {} joints; source throw of {:.2} s",
        model.robot_name(),
        model.base(),
        model.tip(),
        model.dof(),
        cfg.duration()
    );
    for (j, c) in model.joints().iter().zip(cfg.joints()) {
        match c.role {
            JointRole::Active(a) => println!(
                "  {:<17} active  {:+.2} -> {:+.2} rad in {:.2} s, peak |q'| {:.2} of {:.2} rad/s",
                j.name(),
                a.start,
                a.end,
                a.duration,
                a.curve()?.max_abs_velocity().value,
                j.limits().velocity
            ),
            JointRole::Aiming(q) => println!("  {:<17} aiming  {q:+.4} rad", j.name()),
            JointRole::Fixed(_) => {}
        }
    }

    let enc = Encoding::new(&model, &cfg, &EncodingConfig::default())?;
    let x = enc.encode(&cfg)?;
    println!(
        "{} parameters, {} constraints; penalty (Eq. 10) {}",
        enc.len(),
        enc.constraints().len(),
        enc.penalty(&x, &PenaltyWeights::default())?
    );

    for (name, search) in [
        ("exact peak", PeakSearch::default()),
        (
            "paper, 4 x 100 Hz",
            PeakSearch::paper(Differentiation::Differencing),
        ),
    ] {
        let config = ForwardModelConfig {
            search,
            ..Default::default()
        };
        let g = ForwardModel::new(model.clone(), config)?;
        let p = g.predict(&cfg)?;
        let (r, v) = (&p.release, p.release.velocity);
        println!(
            "{name:>17}: release at t = {:.4} s, z = {:.3} m, {:.3} m/s along the aperture axis; \
             lands at ({:.3}, {:+.3}) m after {:.3} s",
            r.leave_time,
            r.position[2],
            (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt(),
            p.landing[0],
            p.landing[1],
            p.flight.time
        );
    }

    let control = cfg.trajectory()?.sample(CONTROL_RATE)?;
    if let Some(dir) = out.parent() {
        std::fs::create_dir_all(dir)?;
    }
    let file = std::io::BufWriter::new(std::fs::File::create(&out)?);
    control.write_csv(file)?;
    println!(
        "wrote {} ticks at {} Hz to {}",
        control.len(),
        CONTROL_RATE,
        out.display()
    );
    Ok(())
}
