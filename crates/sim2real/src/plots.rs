//! SVG plots (feature `plots`): a diagnosis's figures, the correction over the operating range
//! (the paper's Fig. 8), one throw's joint curves with their control polygons (Fig. 3) and the
//! reachable region `first_throw` found; and the floor chart they are drawn on, for plots of
//! your own ([`floor_ranges`], [`floor_chart`]).

use ballistic_fwd::{JointRole, ThrowConfiguration};
use plotters::prelude::*;
use throw_planner::{Correction, OperatingRange, ThrowLog};

use crate::diagnosis::Diagnosis;
use crate::error::Error;

fn plot_error(what: &'static str) -> impl Fn(String) -> Error {
    move |reason| Error::Plot { what, reason }
}

/// Size of every floor plot \[px\].
pub const SIZE: (u32, u32) = (760, 680);
/// The drawing area's size inside the margins, caption and label areas \[px\].
const AREA: (f64, f64) = (760.0 - 2.0 * 12.0 - 50.0, 680.0 - 2.0 * 12.0 - 40.0 - 30.0);

/// Floor ranges `(y from left to right, x from bottom to top)` around `lo..hi` (x, y) padded by
/// `pad`, widened so that a metre is as long across as up: circles stay round.
pub fn floor_ranges(
    lo: [f64; 2],
    hi: [f64; 2],
    pad: f64,
) -> (std::ops::Range<f64>, std::ops::Range<f64>) {
    let (mut x0, mut x1) = (lo[0] - pad, hi[0] + pad);
    let (mut y0, mut y1) = (lo[1] - pad, hi[1] + pad);
    let per_px = ((x1 - x0) / AREA.1).max((y1 - y0) / AREA.0);
    let (wx, wy) = (per_px * AREA.1, per_px * AREA.0);
    let (cx, cy) = (0.5 * (x0 + x1), 0.5 * (y0 + y1));
    (x0, x1) = (cx - wx / 2.0, cx + wx / 2.0);
    (y0, y1) = (cy - wy / 2.0, cy + wy / 2.0);
    // y grows to the left (the robot looks up the page).
    (y1..y0, x0..x1)
}

macro_rules! tryp {
    ($what:expr, $e:expr) => {
        $e.map_err(|e| plot_error($what)(e.to_string()))?
    };
}

/// The floor seen from above on `root` (filled white): y to the left, x up the page over
/// `ranges` (from [`floor_ranges`]), with `caption` and both axes drawn; `what` names the plot
/// in an error.
pub fn floor_chart<'a, 'b>(
    root: &'a DrawingArea<SVGBackend<'b>, plotters::coord::Shift>,
    what: &'static str,
    caption: String,
    (ys, xs): (std::ops::Range<f64>, std::ops::Range<f64>),
) -> Result<
    ChartContext<
        'a,
        SVGBackend<'b>,
        Cartesian2d<plotters::coord::types::RangedCoordf64, plotters::coord::types::RangedCoordf64>,
    >,
    Error,
> {
    tryp!(what, root.fill(&WHITE));
    let mut chart = tryp!(
        what,
        ChartBuilder::on(root)
            .caption(caption, ("sans-serif", 18))
            .margin(12)
            .x_label_area_size(40)
            .y_label_area_size(50)
            .build_cartesian_2d(ys, xs)
    );
    tryp!(
        what,
        chart
            .configure_mesh()
            .x_desc("y (left) [m]")
            .y_desc("x (ahead) [m]")
            .draw()
    );
    Ok(chart)
}

/// The correction over the operating range: arrows from predicted landings `g` on a grid to the
/// corrected `n(g)`, coloured by the correction's size, with the training throws' arrows
/// (predicted → measured) drawn thicker.
pub fn correction_svg(
    correction: &Correction,
    range: &OperatingRange,
    log: &ThrowLog,
) -> Result<String, Error> {
    const WHAT: &str = "correction";
    let mut arrows = Vec::new();
    for i in 0..=10 {
        for j in 0..=12 {
            let g = [
                range.x[0] + (range.x[1] - range.x[0]) * i as f64 / 10.0,
                range.y[0] + (range.y[1] - range.y[0]) * j as f64 / 12.0,
            ];
            let n = tryp!(WHAT, correction.apply(g));
            arrows.push((g, n));
        }
    }
    let biggest = arrows
        .iter()
        .map(|(g, n)| (n[0] - g[0]).hypot(n[1] - g[1]))
        .fold(1e-9, f64::max);
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, SIZE).into_drawing_area();
        tryp!(WHAT, root.fill(&WHITE));
        let (ys, xs) = floor_ranges([range.x[0], range.y[0]], [range.x[1], range.y[1]], 0.3);
        let mut chart = tryp!(
            WHAT,
            ChartBuilder::on(&root)
                .caption(
                    format!("the learned correction g → n(g) (largest {biggest:.3} m)"),
                    ("sans-serif", 18),
                )
                .margin(12)
                .x_label_area_size(40)
                .y_label_area_size(50)
                .build_cartesian_2d(ys, xs)
        );
        tryp!(
            WHAT,
            chart
                .configure_mesh()
                .x_desc("y (left) [m]")
                .y_desc("x (ahead) [m]")
                .draw()
        );
        for (g, n) in &arrows {
            let size = (n[0] - g[0]).hypot(n[1] - g[1]) / biggest;
            let colour = HSLColor(0.66 * (1.0 - size), 0.9, 0.45);
            tryp!(
                WHAT,
                chart.draw_series(LineSeries::new(
                    [(g[1], g[0]), (n[1], n[0])],
                    colour.stroke_width(1)
                ))
            );
            tryp!(
                WHAT,
                chart.draw_series([Circle::new((n[1], n[0]), 2, colour.filled())])
            );
        }
        for e in log.entries() {
            let (g, m) = (e.predicted_landing, e.measured_landing);
            tryp!(
                WHAT,
                chart.draw_series(LineSeries::new(
                    [(g[1], g[0]), (m[1], m[0])],
                    BLACK.stroke_width(3)
                ))
            );
            tryp!(
                WHAT,
                chart.draw_series([Circle::new((m[1], m[0]), 4, BLACK.filled())])
            );
        }
        tryp!(WHAT, root.present());
    }
    Ok(svg)
}

/// One throw's active joints: `q(t)` of each Bézier curve with its control polygon `(tᵢ, pᵢ)`,
/// and the planned release instant as a vertical line when given.
pub fn joint_curves_svg(
    config: &ThrowConfiguration,
    release_time: Option<f64>,
) -> Result<String, Error> {
    const WHAT: &str = "joint curves";
    let mut curves = Vec::new();
    for j in config.joints() {
        if let JointRole::Active(a) = &j.role {
            let c = tryp!(WHAT, a.curve());
            let samples: Vec<(f64, f64)> = (0..=200)
                .map(|k| {
                    let t = c.end_time() * k as f64 / 200.0;
                    (t, c.state_at(t).q)
                })
                .collect();
            let s = c.time_scale();
            let polygon: Vec<(f64, f64)> = c
                .control_times()
                .iter()
                .zip(c.control_positions())
                .map(|(t, p)| (t * s, p))
                .collect();
            curves.push((j.name.clone(), samples, polygon));
        }
    }
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for (_, s, p) in &curves {
        for &(_, q) in s.iter().chain(p) {
            lo = lo.min(q);
            hi = hi.max(q);
        }
    }
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (760, 480)).into_drawing_area();
        tryp!(WHAT, root.fill(&WHITE));
        let mut chart = tryp!(
            WHAT,
            ChartBuilder::on(&root)
                .caption(
                    "joint trajectories and their Bézier control polygons",
                    ("sans-serif", 18),
                )
                .margin(12)
                .x_label_area_size(40)
                .y_label_area_size(50)
                .build_cartesian_2d(0.0..config.duration() * 1.02, (lo - 0.1)..(hi + 0.1))
        );
        tryp!(
            WHAT,
            chart
                .configure_mesh()
                .x_desc("t [s]")
                .y_desc("q [rad]")
                .draw()
        );
        if let Some(t) = release_time {
            tryp!(
                WHAT,
                chart
                    .draw_series(LineSeries::new(
                        [(t, lo - 0.1), (t, hi + 0.1)],
                        BLACK.mix(0.6).stroke_width(1)
                    ))
                    .map(|s| s.label("planned release").legend(|(x, y)| {
                        PathElement::new([(x, y), (x + 16, y)], BLACK.mix(0.6))
                    }))
            );
        }
        for (k, (name, samples, polygon)) in curves.iter().enumerate() {
            let colour = Palette99::pick(k).to_rgba();
            tryp!(
                WHAT,
                chart
                    .draw_series(LineSeries::new(
                        samples.iter().copied(),
                        colour.stroke_width(2)
                    ))
                    .map(|s| s.label(name.clone()).legend(move |(x, y)| {
                        PathElement::new([(x, y), (x + 16, y)], colour.stroke_width(2))
                    }))
            );
            tryp!(
                WHAT,
                chart.draw_series(LineSeries::new(polygon.iter().copied(), colour.mix(0.5)))
            );
            tryp!(
                WHAT,
                chart.draw_series(polygon.iter().map(|&p| Circle::new(p, 3, colour.filled())))
            );
        }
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

/// A diagnosis's plots: `residual_map.svg` (arrows from each throw's predicted to its measured
/// landing), `candidates.svg` (every candidate's held-out RMS beside the paper's model and the
/// noise floor) and `landings.svg` (the measured landings against the predictions before and
/// after the diagnosed effect).
pub fn diagnosis_svgs(d: &Diagnosis) -> Result<Vec<(&'static str, String)>, Error> {
    Ok(vec![
        ("residual_map.svg", residual_map_svg(d)?),
        ("candidates.svg", candidates_svg(d)?),
        ("landings.svg", before_after_svg(d)?),
    ])
}

fn extent(points: impl Iterator<Item = [f64; 2]>) -> ([f64; 2], [f64; 2]) {
    let (mut lo, mut hi) = ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]);
    for p in points.filter(|p| p[0].is_finite() && p[1].is_finite()) {
        for k in 0..2 {
            lo[k] = lo[k].min(p[k]);
            hi[k] = hi[k].max(p[k]);
        }
    }
    (lo, hi)
}

fn residual_map_svg(d: &Diagnosis) -> Result<String, Error> {
    const WHAT: &str = "residual map";
    let map = &d.gap.map;
    let (lo, hi) = extent(map.iter().flat_map(|p| [p.predicted, p.measured]));
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, SIZE).into_drawing_area();
        tryp!(WHAT, root.fill(&WHITE));
        let (ys, xs) = floor_ranges(lo, hi, 0.15);
        let mut chart = tryp!(
            WHAT,
            ChartBuilder::on(&root)
                .caption(
                    format!(
                        "residuals: predicted → measured (RMS {:.3} m, noise floor {:.3} m)",
                        d.gap.rms, d.noise_floor
                    ),
                    ("sans-serif", 18),
                )
                .margin(12)
                .x_label_area_size(40)
                .y_label_area_size(50)
                .build_cartesian_2d(ys, xs)
        );
        tryp!(
            WHAT,
            chart
                .configure_mesh()
                .x_desc("y (left) [m]")
                .y_desc("x (ahead) [m]")
                .draw()
        );
        for p in map {
            tryp!(
                WHAT,
                chart.draw_series(LineSeries::new(
                    [
                        (p.predicted[1], p.predicted[0]),
                        (p.measured[1], p.measured[0])
                    ],
                    RED.stroke_width(2)
                ))
            );
            tryp!(
                WHAT,
                chart.draw_series([Circle::new((p.measured[1], p.measured[0]), 3, RED.filled())])
            );
        }
        tryp!(WHAT, root.present());
    }
    Ok(svg)
}

/// A candidate's bar label: its name, and for a form with fewer parameters than another of the
/// same name among `shown` which parameters it fits (`joint_offset (r_elbow)`, `drag (nothing
/// fitted)`), so that forms of one effect are told apart.
fn form_label(
    e: &crate::diagnosis::CandidateResult,
    shown: &[crate::diagnosis::CandidateResult],
) -> String {
    let fullest = shown
        .iter()
        .filter(|o| o.name == e.name)
        .map(|o| o.parameters.len())
        .max()
        .unwrap_or(0);
    if e.parameters.len() >= fullest {
        return e.name.clone();
    }
    if e.parameters.is_empty() {
        return format!("{} (nothing fitted)", e.name);
    }
    let short: Vec<&str> = e
        .parameters
        .keys()
        .map(|k| {
            let k = k.rsplit('.').next().unwrap_or(k);
            match (k.find('['), k.strip_suffix(']')) {
                (Some(i), Some(inner)) => &inner[i + 1..],
                _ => k,
            }
        })
        .collect();
    format!("{} ({})", e.name, short.join(", "))
}

fn candidates_svg(d: &Diagnosis) -> Result<String, Error> {
    const WHAT: &str = "candidates";
    let shown = &d.effects[..d.effects.len().min(14)];
    let rows: Vec<(String, f64)> =
        std::iter::once(("paper's model".to_string(), d.baseline_held_out_rms))
            .chain(shown.iter().map(|e| (form_label(e, shown), e.held_out_rms)))
            .collect();
    let top = rows
        .iter()
        .map(|r| r.1)
        .chain([d.noise_floor])
        .fold(0.0, f64::max)
        * 1.1;
    // The verdict and, unless it is `none`, the effect it names (the best candidate).
    let verdict = format!("{:?}", d.verdict).to_lowercase();
    let title = match (&d.verdict, d.effects.first()) {
        (crate::diagnosis::Verdict::None, _) | (_, None) => {
            format!("held-out RMS per candidate — verdict: {verdict}")
        }
        (_, Some(best)) => format!("held-out RMS per candidate — {verdict}: {}", best.name),
    };
    let mut svg = String::new();
    {
        let n = rows.len();
        let height = (120 + 30 * n as u32).max(320);
        let root = SVGBackend::with_string(&mut svg, (760, height)).into_drawing_area();
        tryp!(WHAT, root.fill(&WHITE));
        let mut chart = tryp!(
            WHAT,
            ChartBuilder::on(&root)
                .caption(title, ("sans-serif", 18))
                .margin(12)
                .x_label_area_size(40)
                .y_label_area_size(190)
                .build_cartesian_2d(0.0..top, 0.0..n as f64)
        );
        tryp!(
            WHAT,
            chart
                .configure_mesh()
                .disable_y_mesh()
                .y_labels(0)
                .x_desc("held-out RMS [m]  (black line: the noise floor)")
                .draw()
        );
        // Every bar labelled at its own height, in the label area left of the axis.
        let label_x = |px: i32| chart.backend_coord(&(0.0, 0.0)).0 - px;
        let x0 = label_x(8);
        for (k, (name, v)) in rows.iter().enumerate() {
            let y = (n - 1 - k) as f64;
            let (colour, weight) = match k {
                0 => (RGBColor(120, 120, 120), FontStyle::Normal),
                1 if d.verdict != crate::diagnosis::Verdict::None => {
                    (RGBColor(0, 140, 60), FontStyle::Bold)
                }
                _ => (BLUE, FontStyle::Normal),
            };
            tryp!(
                WHAT,
                chart.draw_series([Rectangle::new(
                    [(0.0, y + 0.15), (*v, y + 0.85)],
                    colour.filled()
                )])
            );
            let (_, py) = chart.backend_coord(&(0.0, y + 0.5));
            let font = ("sans-serif", 14)
                .into_font()
                .style(weight)
                .color(&BLACK)
                .pos(plotters::style::text_anchor::Pos::new(
                    plotters::style::text_anchor::HPos::Right,
                    plotters::style::text_anchor::VPos::Center,
                ));
            tryp!(WHAT, root.draw_text(name, &font, (x0, py)));
        }
        tryp!(
            WHAT,
            chart.draw_series(LineSeries::new(
                [(d.noise_floor, 0.0), (d.noise_floor, n as f64)],
                BLACK.stroke_width(2)
            ))
        );
        tryp!(WHAT, root.present());
    }
    Ok(svg)
}

fn before_after_svg(d: &Diagnosis) -> Result<String, Error> {
    const WHAT: &str = "before and after";
    let map = &d.gap.map;
    let (lo, hi) = extent(
        map.iter()
            .flat_map(|p| [p.predicted, p.measured, p.with_effect]),
    );
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, SIZE).into_drawing_area();
        tryp!(WHAT, root.fill(&WHITE));
        let (ys, xs) = floor_ranges(lo, hi, 0.15);
        let mut chart = tryp!(
            WHAT,
            ChartBuilder::on(&root)
                .caption(
                    format!(
                        "measured (black) vs the model (red) and with the effect (blue): held-out {:.3} → {:.3} m",
                        d.baseline_held_out_rms, d.with_effect_held_out_rms
                    ),
                    ("sans-serif", 16),
                )
                .margin(12)
                .x_label_area_size(40)
                .y_label_area_size(50)
                .build_cartesian_2d(ys, xs)
        );
        tryp!(
            WHAT,
            chart
                .configure_mesh()
                .x_desc("y (left) [m]")
                .y_desc("x (ahead) [m]")
                .draw()
        );
        for p in map {
            for (q, c) in [(p.predicted, RED), (p.with_effect, BLUE)] {
                tryp!(
                    WHAT,
                    chart.draw_series(LineSeries::new(
                        [(p.measured[1], p.measured[0]), (q[1], q[0])],
                        c.mix(0.6)
                    ))
                );
                tryp!(WHAT, chart.draw_series([Circle::new((q[1], q[0]), 3, c)]));
            }
            tryp!(
                WHAT,
                chart.draw_series([Circle::new(
                    (p.measured[1], p.measured[0]),
                    3,
                    BLACK.filled()
                )])
            );
        }
        tryp!(WHAT, root.present());
    }
    Ok(svg)
}

/// The reachable region `first_throw` found, seen from above: the region's polygon, each ray
/// from the origin with its nearest and farthest landing, the templates' landings and the
/// source's, and the robot's base (the origin of the rays).
pub fn region_svg(found: &throw_planner::FirstThrow) -> Result<String, Error> {
    const WHAT: &str = "region";
    let region = &found.region;
    let o = region.origin;
    let ends = |r: &throw_planner::Reach| {
        let (s, c) = r.azimuth.sin_cos();
        (
            [o[0] + r.nearest * c, o[1] + r.nearest * s],
            [o[0] + r.farthest * c, o[1] + r.farthest * s],
        )
    };
    let points = region
        .polygon
        .iter()
        .copied()
        .chain([o, found.landing])
        .chain(found.reach.iter().flat_map(|r| {
            let (a, b) = ends(r);
            [a, b]
        }))
        .chain(found.templates.templates().iter().map(|t| t.landing));
    let (lo, hi) = extent(points);
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, SIZE).into_drawing_area();
        let caption = format!(
            "reachable region: {:.2} m², farthest throw {:.2} m, bin at {:.2} m",
            region.area(),
            found.best_distance,
            region.bin_height
        );
        let mut chart = floor_chart(&root, WHAT, caption, floor_ranges(lo, hi, 0.2))?;
        tryp!(
            WHAT,
            chart.draw_series([Polygon::new(
                region
                    .polygon
                    .iter()
                    .map(|p| (p[1], p[0]))
                    .collect::<Vec<_>>(),
                RGBColor(200, 230, 200).filled()
            )])
        );
        let outline = region
            .polygon
            .iter()
            .chain(region.polygon.first())
            .map(|p| (p[1], p[0]));
        tryp!(
            WHAT,
            chart
                .draw_series(LineSeries::new(
                    outline,
                    RGBColor(0, 120, 40).stroke_width(2)
                ))
                .map(
                    |s| s.label("region (shrunk by the margin)").legend(|(x, y)| {
                        PathElement::new(vec![(x, y), (x + 16, y)], RGBColor(0, 120, 40))
                    })
                )
        );
        for r in &found.reach {
            let (a, b) = ends(r);
            tryp!(
                WHAT,
                chart.draw_series(LineSeries::new(
                    [(o[1], o[0]), (b[1], b[0])],
                    RGBColor(170, 170, 170).stroke_width(1)
                ))
            );
            tryp!(
                WHAT,
                chart.draw_series([a, b].map(|p| Cross::new((p[1], p[0]), 4, BLACK)))
            );
        }
        tryp!(
            WHAT,
            chart
                .draw_series(found.templates.templates().iter().map(|t| Circle::new(
                    (t.landing[1], t.landing[0]),
                    4,
                    BLUE.filled()
                )))
                .map(
                    |s| s.label("templates' landings").legend(|(x, y)| Circle::new(
                        (x, y),
                        4,
                        BLUE.filled()
                    ))
                )
        );
        tryp!(
            WHAT,
            chart
                .draw_series([Circle::new(
                    (found.landing[1], found.landing[0]),
                    7,
                    RED.stroke_width(2)
                )])
                .map(|s| s.label("source's landing").legend(|(x, y)| Circle::new(
                    (x, y),
                    6,
                    RED.stroke_width(2)
                )))
        );
        tryp!(
            WHAT,
            chart
                .draw_series([TriangleMarker::new((o[1], o[0]), 8, BLACK.filled())])
                .map(|s| s
                    .label("the robot (the rays' origin)")
                    .legend(|(x, y)| TriangleMarker::new((x, y), 6, BLACK.filled())))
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
