//! The learning curve (`throw_testbed::learning_curve`: the paper's method against the online
//! learner with robust plans) on the physics robot of a study case, over seeds; prints each
//! checkpoint's success rate averaged over the seeds.
//!
//! ```text
//! cargo run --release -p throw-physics --example physics_curve -- [--case NAME] [--seeds A-B]
//! ```
//!
//! The planner is told the ball keeps the hand's whole velocity (`hand_velocity`), as for the
//! physics robot's diagnosis tables. Case seed `s`, the curve's seed `s + 200000`.

use ballistic_fwd::ReleaseVelocity;
use rand::SeedableRng;
use throw_physics::{PhysicsRobot, physics_case};
use throw_testbed::{CurveConfig, learning_curve};

mod common;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mut args = std::env::args().skip(1);
    let (mut case, mut seeds) = ("noise".to_string(), (4001u64, 4005u64));
    while let Some(a) = args.next() {
        let v = args.next().ok_or(format!("{a} needs a value"))?;
        match a.as_str() {
            "--case" => case = v,
            "--seeds" => {
                let (lo, hi) = v.split_once('-').ok_or("--seeds A-B")?;
                seeds = (lo.parse()?, hi.parse()?);
            }
            _ => return Err(format!("unknown argument {a:?}").into()),
        }
    }
    let common::Throwbot {
        urdf,
        model,
        planner,
    } = common::throwbot(ReleaseVelocity::HandVelocity)?;
    let scene = planner.forward_model().config().clone();
    let config = CurveConfig::default();
    let (mut paper, mut online) = (
        vec![0.0; config.checkpoints.len()],
        vec![0.0; config.checkpoints.len()],
    );
    let n = (seeds.1 - seeds.0 + 1) as f64;
    for s in seeds.0..=seeds.1 {
        let c = physics_case(&case, s)?;
        let robot = PhysicsRobot::new(&urdf, model.clone(), scene.clone(), c.truth)?;
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(s + 200_000);
        let curve = learning_curve(&case, &planner, &robot, &config, &mut rng)?;
        for (i, (p, o)) in curve.paper.iter().zip(&curve.online).enumerate() {
            paper[i] += p.success_rate / n;
            online[i] += o.success_rate / n;
        }
        eprintln!(
            "seed {s}: paper {:?}",
            curve
                .paper
                .iter()
                .map(|p| p.success_rate)
                .collect::<Vec<_>>()
        );
        eprintln!(
            "seed {s}: online {:?}",
            curve
                .online
                .iter()
                .map(|p| p.success_rate)
                .collect::<Vec<_>>()
        );
    }
    println!(
        "case {case}, seeds {}-{}: success rate after each checkpoint's throws",
        seeds.0, seeds.1
    );
    println!(
        "| throws | {} |",
        config
            .checkpoints
            .iter()
            .map(|c| c.to_string())
            .collect::<Vec<_>>()
            .join(" | ")
    );
    println!("|---|{}", "---|".repeat(config.checkpoints.len()));
    let row = |v: &[f64]| {
        v.iter()
            .map(|x| format!("{x:.2}"))
            .collect::<Vec<_>>()
            .join(" | ")
    };
    println!("| paper's method | {} |", row(&paper));
    println!("| online, robust | {} |", row(&online));
    Ok(())
}
