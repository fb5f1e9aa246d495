//! `fit_correction`: trains the paper's 2-5-2 correction network (§5, §7.3) on a CSV of
//! `predicted_x,predicted_y,measured_x,measured_y` rows (metres; `#` lines are comments), with
//! leave-one-out validation, and prints the uncorrected, training and validation RMS in metres.
//!
//! ```text
//! cargo run --release --example fit_correction [-- FILE.csv]   # default: testdata/correction_17.csv
//! ```

#[path = "common/pipe.rs"]
mod pipe;

use anyhow::{Context, bail};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rprop_mlp::{Dataset, Mlp, OutputActivation, RpropConfig, TrainConfig, cross_validate};

fn read_csv(path: &std::path::Path) -> anyhow::Result<Dataset> {
    let text =
        std::fs::read_to_string(path).with_context(|| format!("reading {}", path.display()))?;
    let (mut inputs, mut targets) = (Vec::new(), Vec::new());
    let mut header_seen = false;
    for (i, line) in text.lines().enumerate() {
        let line = line.trim();
        if line.is_empty() || line.starts_with('#') {
            continue;
        }
        if !header_seen {
            header_seen = true;
            if line.starts_with("predicted_x") {
                continue;
            }
        }
        let v: Vec<f64> = line
            .split(',')
            .map(|s| s.trim().parse::<f64>())
            .collect::<Result<_, _>>()
            .with_context(|| format!("{}:{}: not a number in {line:?}", path.display(), i + 1))?;
        if v.len() != 4 {
            bail!(
                "{}:{}: expected 4 columns, got {}",
                path.display(),
                i + 1,
                v.len()
            );
        }
        inputs.extend_from_slice(&v[..2]);
        targets.extend_from_slice(&v[2..]);
    }
    if inputs.is_empty() {
        bail!("{}: no data rows", path.display());
    }
    Ok(Dataset::new(2, 2, inputs, targets)?)
}

fn main() -> anyhow::Result<()> {
    pipe::exit_quietly_on_broken_pipe();
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
    let path = std::env::args()
        .nth(1)
        .map(std::path::PathBuf::from)
        .unwrap_or_else(|| root.join("testdata/correction_17.csv"));
    let raw = read_csv(&path)?;
    let uncorrected = (raw
        .inputs()
        .zip(raw.targets())
        .map(|(p, m)| (p[0] - m[0]).powi(2) + (p[1] - m[1]).powi(2))
        .sum::<f64>()
        / raw.len() as f64)
        .sqrt();
    // The paper's network: 2-5-2, tanh everywhere, RPROP, about 500 epochs, small random init.
    let template = Mlp::new(&[2, 5, 2], OutputActivation::Tanh)?;
    let mut seed = 0;
    let report = cross_validate(
        &template,
        &raw,
        &RpropConfig::default(),
        &TrainConfig::default(),
        raw.len(),
        |net| {
            seed += 1;
            net.init_uniform(0.1, &mut ChaCha8Rng::seed_from_u64(seed))
        },
    )?;
    println!("{} throws from {}", raw.len(), path.display());
    println!("RMS error, uncorrected forward model: {uncorrected:.3} m");
    println!(
        "RMS error, corrected, training:       {:.3} m",
        report.train_rms
    );
    println!(
        "RMS error, corrected, leave-one-out:  {:.3} m",
        report.validation_rms
    );
    Ok(())
}
