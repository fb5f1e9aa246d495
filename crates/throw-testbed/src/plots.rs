//! SVG plots of the testbed (feature `plots`): the landings around each bin (the paper's
//! Fig. 7b) and learning curves. A diagnosis's plots are `sim2real::plots`.

use plotters::prelude::*;
use sim2real::plots::{SIZE, floor_chart, floor_ranges};

use crate::curve::LearningCurve;
use crate::error::Error;
use crate::experiment::ExperimentReport;

fn plot_error(what: &'static str) -> impl Fn(String) -> Error {
    move |reason| Error::Plot { what, reason }
}

macro_rules! tryp {
    ($what:expr, $e:expr) => {
        $e.map_err(|e| plot_error($what)(e.to_string()))?
    };
}

/// The landings around each bin: the bin's rim (radius `bin_radius`), the true landings with the
/// corrected planner (filled) and the uncorrected one (open), each tied to its bin by a faint
/// line, the bin centre and where the vision system located it.
pub fn landings_svg(report: &ExperimentReport, bin_radius: f64) -> Result<String, Error> {
    const WHAT: &str = "landings";
    let mut svg = String::new();
    {
        let all = report
            .targets
            .iter()
            .chain(&report.targets_uncorrected)
            .flat_map(|t| t.landings.iter().copied().chain([t.target]));
        let (mut lo, mut hi) = ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]);
        for p in all {
            for k in 0..2 {
                lo[k] = lo[k].min(p[k]);
                hi[k] = hi[k].max(p[k]);
            }
        }
        let root = SVGBackend::with_string(&mut svg, SIZE).into_drawing_area();
        let caption = format!(
            "{}: landings around the bins (hits {:.0} % corrected, {:.0} % uncorrected)",
            report.preset,
            100.0 * report.success_rate,
            100.0 * report.success_rate_uncorrected
        );
        let mut chart = floor_chart(&root, WHAT, caption, floor_ranges(lo, hi, bin_radius + 0.1))?;
        // Each landing tied to its bin by a faint line: a throw far from every bin still shows
        // which bin it was aimed at.
        for (targets, colour) in [
            (&report.targets, RGBColor(150, 150, 255)),
            (&report.targets_uncorrected, RGBColor(255, 160, 160)),
        ] {
            for t in targets {
                for l in &t.landings {
                    tryp!(
                        WHAT,
                        chart.draw_series(LineSeries::new(
                            [(l[1], l[0]), (t.target[1], t.target[0])],
                            colour.stroke_width(1)
                        ))
                    );
                }
            }
        }
        for t in &report.targets {
            let rim = (0..=72).map(|k| {
                let a = std::f64::consts::TAU * k as f64 / 72.0;
                (
                    t.target[1] + bin_radius * a.sin(),
                    t.target[0] + bin_radius * a.cos(),
                )
            });
            tryp!(
                WHAT,
                chart.draw_series(LineSeries::new(rim, BLACK.stroke_width(2)))
            );
            tryp!(
                WHAT,
                chart.draw_series([Cross::new(
                    (t.measured_target[1], t.measured_target[0]),
                    5,
                    RGBColor(120, 120, 120)
                )])
            );
        }
        tryp!(
            WHAT,
            chart
                .draw_series(report.targets.iter().flat_map(|t| {
                    t.landings
                        .iter()
                        .map(|l| Circle::new((l[1], l[0]), 3, BLUE.filled()))
                }))
                .map(|s| s.label("corrected").legend(|(x, y)| Circle::new(
                    (x, y),
                    3,
                    BLUE.filled()
                )))
        );
        tryp!(
            WHAT,
            chart
                .draw_series(
                    report.targets_uncorrected.iter().flat_map(|t| {
                        t.landings.iter().map(|l| Circle::new((l[1], l[0]), 3, RED))
                    })
                )
                .map(|s| s
                    .label("uncorrected")
                    .legend(|(x, y)| Circle::new((x, y), 3, RED)))
        );
        tryp!(
            WHAT,
            chart
                .configure_series_labels()
                .position(SeriesLabelPosition::UpperLeft)
                .background_style(WHITE.mix(0.8))
                .border_style(BLACK)
                .draw()
        );
        tryp!(WHAT, root.present());
    }
    Ok(svg)
}

/// Mean of each checkpoint's value over the curves (`pick` chooses the method's points and the
/// value), with the checkpoints' throw counts.
fn mean_curve(
    curves: &[LearningCurve],
    pick: impl Fn(&LearningCurve) -> Vec<(usize, f64)>,
) -> Vec<(f64, f64)> {
    let all: Vec<Vec<(usize, f64)>> = curves.iter().map(&pick).collect();
    let Some(first) = all.first() else {
        return Vec::new();
    };
    first
        .iter()
        .enumerate()
        .map(|(k, &(n, _))| {
            let sum: f64 = all.iter().filter_map(|c| c.get(k)).map(|p| p.1).sum();
            (n as f64, sum / all.len() as f64)
        })
        .collect()
}

/// The learning curve (issue: learn from every throw): the success rate in the paper's bin
/// (top) and the held-out miss RMS (bottom) against the number of real throws, for the paper's
/// method and for learning from every throw, the mean over `curves` (one per seed; each seed's
/// own curve faint), with the paper's own result (0.46 after 17 throws) marked.
pub fn learning_curve_svg(curves: &[LearningCurve]) -> Result<String, Error> {
    const WHAT: &str = "learning curve";
    let preset = curves.first().map_or("", |c| c.preset.as_str());
    let most = curves
        .iter()
        .flat_map(|c| c.online.iter().chain(&c.paper))
        .map(|p| p.throws)
        .max()
        .unwrap_or(1)
        .max(1) as f64;
    let worst = curves
        .iter()
        .flat_map(|c| c.online.iter().chain(&c.paper))
        .map(|p| p.miss_rms)
        .fold(0.0, f64::max)
        .clamp(0.05, 1.0);
    type Pick = fn(&LearningCurve) -> Vec<(usize, f64)>;
    let methods: [(&str, RGBColor, Pick, Pick); 2] = [
        (
            "the paper's method",
            RGBColor(200, 60, 40),
            |c| c.paper.iter().map(|p| (p.throws, p.success_rate)).collect(),
            |c| c.paper.iter().map(|p| (p.throws, p.miss_rms)).collect(),
        ),
        (
            "ours: learning from every throw",
            RGBColor(30, 90, 200),
            |c| {
                c.online
                    .iter()
                    .map(|p| (p.throws, p.success_rate))
                    .collect()
            },
            |c| c.online.iter().map(|p| (p.throws, p.miss_rms)).collect(),
        ),
    ];
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (760, 760)).into_drawing_area();
        tryp!(WHAT, root.fill(&WHITE));
        let (top, bottom) = root.split_vertically(400);
        let mut chart = tryp!(
            WHAT,
            ChartBuilder::on(&top)
                .caption(
                    format!(
                        "{preset}: hits in the paper's bin against real throws ({} seed{})",
                        curves.len(),
                        if curves.len() == 1 { "" } else { "s" }
                    ),
                    ("sans-serif", 18),
                )
                .margin(12)
                .x_label_area_size(35)
                .y_label_area_size(50)
                .build_cartesian_2d(0.0..most, 0.0..1.0)
        );
        tryp!(
            WHAT,
            chart
                .configure_mesh()
                .x_desc("real throws learnt from")
                .x_label_formatter(&|v| format!("{v:.0}"))
                .y_desc("success rate")
                .draw()
        );
        for (name, colour, success, _) in &methods {
            for c in curves {
                let line = success(c).into_iter().map(|(n, v)| (n as f64, v));
                tryp!(
                    WHAT,
                    chart.draw_series(LineSeries::new(line, colour.mix(0.15)))
                );
            }
            let mean = mean_curve(curves, success);
            let colour = *colour;
            tryp!(
                WHAT,
                chart
                    .draw_series(LineSeries::new(mean.clone(), colour.stroke_width(3)))
                    .map(|s| s.label(*name).legend(move |(x, y)| {
                        PathElement::new([(x, y), (x + 16, y)], colour.stroke_width(3))
                    }))
            );
            tryp!(
                WHAT,
                chart.draw_series(mean.iter().map(|&p| Circle::new(p, 4, colour.filled())))
            );
        }
        tryp!(
            WHAT,
            chart
                .draw_series([Cross::new((17.0, 0.46), 8, BLACK.stroke_width(2))])
                .map(|s| s
                    .label("the paper's robot: 0.46 after 17 throws")
                    .legend(|(x, y)| Cross::new((x + 8, y), 5, BLACK.stroke_width(2))))
        );
        tryp!(
            WHAT,
            chart
                .configure_series_labels()
                .position(SeriesLabelPosition::LowerRight)
                .background_style(WHITE.mix(0.8))
                .border_style(BLACK)
                .draw()
        );
        let mut chart = tryp!(
            WHAT,
            ChartBuilder::on(&bottom)
                .caption("held-out miss RMS", ("sans-serif", 16))
                .margin(12)
                .x_label_area_size(35)
                .y_label_area_size(50)
                .build_cartesian_2d(0.0..most, 0.0..worst * 1.05)
        );
        tryp!(
            WHAT,
            chart
                .configure_mesh()
                .x_desc("real throws learnt from")
                .x_label_formatter(&|v| format!("{v:.0}"))
                .y_desc("miss RMS [m]")
                .draw()
        );
        for (_, colour, _, miss) in &methods {
            let mean = mean_curve(curves, miss);
            tryp!(
                WHAT,
                chart.draw_series(LineSeries::new(mean.clone(), colour.stroke_width(3)))
            );
            tryp!(
                WHAT,
                chart.draw_series(mean.iter().map(|&p| Circle::new(p, 4, colour.filled())))
            );
        }
        tryp!(WHAT, root.present());
    }
    Ok(svg)
}
