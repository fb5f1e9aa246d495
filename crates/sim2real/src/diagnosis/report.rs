//! The diagnosis in words: advice, and the text report for people.

use super::{CandidateResult, Diagnosis, Figure, GapShare, JitterCheck, NoiseSource, Verdict};

/// What to do next.
pub(crate) fn advice(d: &Diagnosis, repeat_groups: usize) -> Vec<String> {
    let mut out = Vec::new();
    if !d.identical_records.is_empty() {
        let list: Vec<String> = d
            .identical_records
            .iter()
            .take(5)
            .map(|r| format!("{} entry {} = entry {}", r.log, r.entry, r.same_as))
            .collect();
        let more = d.identical_records.len().saturating_sub(5);
        out.push(format!(
            "{} records are identical to earlier ones of their log ({}{}): the same plan and the \
             same landing to the last bit, as a log appended twice leaves them. They were left \
             out — a real repeat lands elsewhere, if only by the camera's noise; check how the \
             log was written.",
            d.identical_records.len(),
            list.join(", "),
            if more > 0 {
                format!(" and {more} more")
            } else {
                String::new()
            }
        ));
    }
    for t in &d.thinned {
        out.push(format!(
            "The {} holds {} throws; the diagnosis fitted {} of them, taken evenly over it \
             (DiagnosisConfig::max_throws). A few hundred throws tell effects of a centimetre \
             apart; to fit more, raise max_throws (10-25 ms a throw).",
            t.log, t.of, t.used
        ));
    }
    if let Some(h) = &d.held_back {
        out.push(format!(
            "{} is named but not recommended: {}. Adding it would not improve the model's \
             predictions of these throws; log more throws, or the observation of its stage, \
             before adding it (`recommended_effects()` is empty).",
            h.name, h.reason
        ));
    }
    if let Some(a) = remainder_advice(d) {
        out.push(a);
    }
    match d.verdict {
        Verdict::Identified if d.held_back.is_some() => {}
        Verdict::Identified => {
            if let Some(e) = d.effects.first() {
                out.push(format!(
                    "Add the effect {} with the fitted parameters to the forward model (the \
                     diagnosis's `fitted` list is in the format of ForwardModelConfig::effects): \
                     held-out error {:.3} m instead of {:.3} m.",
                    e.name, e.held_out_rms, d.baseline_held_out_rms
                ));
                if let Some(a) = bound_advice(e) {
                    out.push(a);
                }
                // The size's precision: a landing log of this length cannot say more.
                if let Some([lo, hi]) = e.landing_shift_interval {
                    let half = 0.5 * (hi - lo) / e.landing_shift_rms.max(1e-12);
                    if half > 0.2 {
                        out.push(format!(
                            "Its size is known to ±{:.0} % (95 %): the landings' noise allows no \
                             better from {} throws. Four times as many throws halve that; \
                             observations of the stage it acts in (encoder traces for the \
                             tracking, release observations for the release and the flight) \
                             measure it directly.",
                            100.0 * half,
                            d.gap.throws
                        ));
                    }
                }
            }
        }
        Verdict::Confounded => {
            if let Some(a) = d.effects.first().and_then(bound_advice) {
                out.push(a);
            }
            let observed = d.chain.tracking.is_some() || d.chain.release.is_some();
            out.push(format!(
                "{} explain the log equally well. Either will predict throws like these; to know \
                 which is real, record: {}{}.",
                d.confounded_with.join(" and "),
                d.separating_observations.join("; "),
                if observed {
                    " (the observations in this log did not settle it: log more of them)"
                } else {
                    ""
                }
            ));
        }
        Verdict::None if d.verdict_rule == "noise_the_log_fits" => out.push(
            "The landings scatter more than the configured noise, and no effect improves the \
             model on held-out throws nor does the scatter depend on where the throw went: \
             the hand or the landing measurement is noisier than configured. Measure the noise \
             (repeat a few plans 3-5 times: the diagnosis then takes the floor from them) or \
             set `noise.measurement_noise` and `noise.release_jitter` to what you measured, \
             and diagnose again; an effect smaller than this scatter is not seen in this log."
                .to_string(),
        ),
        Verdict::None => out.push(
            "The paper's model is at the noise floor: no effect improves it on held-out throws. \
             A correction would only fit noise."
                .to_string(),
        ),
        Verdict::Unexplained => {
            out.push(
                "No catalogue effect brings the residual down to the noise floor. Look at the \
                 residual's dependence on the workspace (below) for a cause outside the model \
                 (wind, a compliant base, an unmodelled joint), and log encoder traces and \
                 release observations."
                    .to_string(),
            );
        }
    }
    if d.gap.noise_floor.source != NoiseSource::Repeats && repeat_groups == 0 {
        out.push(
            "Repeat a few plans 3-5 times each: the scatter of repeated throws measures the noise \
             floor directly instead of assuming it."
                .to_string(),
        );
    }
    if let Some(a) = correction_advice(d) {
        out.push(a);
    }
    if let Some(a) = jitter_advice(d) {
        out.push(a);
    }
    if let Some(c) = &d.jitter_overridden {
        out.push(format!(
            "The configured hand jitter ({:.1} ms) does not fit the log: what the model leaves \
             scatters as an opening jitter of {:.1}{} ms would (likelihood ratio {:.0}), and \
             everything above is reached under that jitter. Measure the hand's opening time \
             (the paper timed 50 openings) and set `noise.release_jitter` to it, or to null to \
             have it estimated; `noise.follow_the_log: false` keeps the configured jitter \
             whatever the log says.",
            1e3 * c.configured,
            1e3 * c.release_jitter,
            plus_minus(c.standard_error, 1e3, 1),
            c.likelihood_ratio
        ));
    }
    if let Some(a) = narrow_flights(d) {
        out.push(a);
    }
    if let Some(a) = implausible_drag(d) {
        out.push(a);
    }
    let named = matches!(d.verdict, Verdict::Identified | Verdict::Confounded);
    if named && !d.tested_on_separate_log {
        out.push(
            "Check it on a test log (`--test`): throws planned at targets elsewhere in the \
             workspace, not used for the fit. The verdict is then checked there too: an effect \
             that only fits where these throws lie (a crosswind on flights all alike looks like \
             a camera's offset) does not carry over, and the verdict says so."
                .to_string(),
        );
    }
    if d.gap.throws < 30 {
        out.push(format!(
            "{} throws is few: effects with similar signatures separate better with 40 or more, \
             spread over the operating range.",
            d.gap.throws
        ));
    }
    out
}

/// A named model leaving more than this many standard deviations above the noise is said, in
/// the advice, to leave a remainder.
const REMAINDER_SIGMAS: f64 = 3.0;

/// When the named effect explains the greater part of the gap and leaves a remainder: what it
/// leaves and what to do about it.
fn remainder_advice(d: &Diagnosis) -> Option<String> {
    let e = d.explained.as_ref()?;
    let named = matches!(d.verdict, Verdict::Identified | Verdict::Confounded);
    if !named || d.held_back.is_some() || e.remainder_sigmas <= REMAINDER_SIGMAS {
        return None;
    }
    let best = d.effects.first()?;
    // When the test log is where it leaves more: a fit that does not carry over.
    let carry = match d.structure.test_excess_sigmas {
        Some(t)
            if t > d.structure.excess_sigmas && d.structure.excess_sigmas < REMAINDER_SIGMAS =>
        {
            format!(
                " It leaves more on the test log, which it was not fitted to ({t:+.1} σ), than on \
                 the training log ({:+.1} σ): it fits where the training throws lie and does not \
                 carry over — an effect outside the catalogue that looks like this one there (a \
                 crosswind on flights all alike looks like a camera's offset).",
                d.structure.excess_sigmas
            )
        }
        _ => String::new(),
    };
    Some(format!(
        "{} explains {} of the gap and leaves {:.3} m RMS above the noise ({:+.1} σ under the \
         floor's noise): the real effect's form is close to the catalogue's, not exact; or \
         another effect, perhaps outside the catalogue, is there too; or the noise is larger \
         than the floor assumes.{carry} Add it (it predicts these throws better), let a residual \
         correction on top or the online learner take up what it leaves, and before taking the \
         name for the cause, check it with the observation of its stage.",
        best.name,
        e.share.map_or("the greater part".to_string(), |x| format!(
            "{:.0} %",
            100.0 * x
        )),
        e.remainder_rms,
        e.remainder_sigmas
    ))
}

/// A gap whose size lies within this many standard deviations of the noise's own scatter has an
/// uncertain share, and the report says so.
const UNCERTAIN_SIZE_SIGMAS: f64 = 2.0;

/// The verdict's share of the gap, for the report.
fn how_much(d: &Diagnosis, e: &GapShare) -> String {
    let on = if d.tested_on_separate_log {
        "on the test log"
    } else {
        "leave-one-out"
    };
    let gap = if e.gap_rms > 0.0 {
        format!(
            "the model's held-out gap above the noise is {:.3} m RMS ({:+.1} σ, {} throws, {on})",
            e.gap_rms, e.gap_sigmas, e.throws
        )
    } else {
        format!(
            "the model's held-out error is at or below the noise ({:+.1} σ, {} throws, {on})",
            e.gap_sigmas, e.throws
        )
    };
    let named = matches!(d.verdict, Verdict::Identified | Verdict::Confounded);
    let best = d.effects.first().map_or("?", |c| c.name.as_str());
    let part = match (named, e.share) {
        (true, Some(x)) => format!(
            "; {best} explains {:.0} % of it{}{} and leaves {:.3} m RMS above the noise ({:+.1} σ)",
            100.0 * x,
            e.excess_share.map_or(String::new(), |y| format!(
                " ({:.0} % of its χ² above the noise)",
                100.0 * y
            )),
            if e.gap_size_sigmas < UNCERTAIN_SIZE_SIGMAS {
                format!(
                    " — a share of a size within the noise's own scatter ({:+.1} σ), uncertain",
                    e.gap_size_sigmas
                )
            } else {
                String::new()
            },
            e.remainder_rms,
            e.remainder_sigmas
        ),
        (true, None) => format!(
            "; with {best} it stays there ({:+.1} σ)",
            e.remainder_sigmas
        ),
        (false, _) => match d.effects.first().and_then(|c| c.gap_share.map(|x| (c, x))) {
            Some((c, x)) if d.verdict == Verdict::Unexplained => format!(
                "; the best candidate, {}, explains only {:.0} % of it",
                c.name,
                100.0 * x
            ),
            _ => String::new(),
        },
    };
    format!("\nHOW MUCH: {gap}{part}.\n")
}

/// When the named effect's fit sits at an end of the range searched.
fn bound_advice(e: &CandidateResult) -> Option<String> {
    if e.at_bound.is_empty() {
        return None;
    }
    let servo_damped = e.at_bound.iter().any(|n| n == "servo.zeta")
        && e.parameters.get("servo.zeta").is_some_and(|&z| z > 1.0);
    Some(format!(
        "{} {} at the edge of the range searched: the log asks for more than {} allows. It may \
         be another effect of the same stage{}, or this one beyond the range (docs/effects.md); \
         observations of the stage (encoder traces, release observations) would tell.",
        e.at_bound.join(", "),
        if e.at_bound.len() == 1 { "sits" } else { "sit" },
        e.name,
        if servo_damped {
            " (a servo at its highest damping is nearly a first-order lag: joints that lag \
             by different time constants, for one)"
        } else {
            ""
        }
    ))
}

/// A ball's drag coefficient at throwing speeds (Reynolds numbers 10⁴-10⁵): about 0.47 for a
/// smooth sphere, 0.5-0.7 for a fuzzy one, less past the drag crisis. A fit whose 95 % interval
/// lies above this is no drag of the ball configured.
const BALL_DRAG_COEFFICIENT_MAX: f64 = 1.0;

/// When drag is named with a coefficient no ball as configured has: it stands for a lighter or
/// larger ball, or for something else that slows the throws down.
fn implausible_drag(d: &Diagnosis) -> Option<String> {
    let named: &[String] = match d.verdict {
        Verdict::Identified => std::slice::from_ref(&d.effects.first()?.name),
        Verdict::Confounded => &d.confounded_with,
        _ => return None,
    };
    // Its form with the coefficient fitted (the other has the ball's).
    let key = "drag.drag_coefficient";
    let drag = d
        .effects
        .iter()
        .find(|e| e.name == "drag" && named.contains(&e.name) && e.parameters.contains_key(key))?;
    let cd = drag.parameters[key];
    let [lo, _] = *drag.interval.get(key)?;
    let ball = drag.fitted.iter().find_map(|e| match e {
        ballistic_fwd::Effect::Drag(b) => Some(b),
        _ => None,
    })?;
    (lo > BALL_DRAG_COEFFICIENT_MAX).then(|| {
        format!(
            "Drag's fitted C_d of {cd:.1} (95 %: from {lo:.1}) is more than any ball has (about \
             0.5; at most {BALL_DRAG_COEFFICIENT_MAX}): for the ball configured ({:.0} g, \
             {:.1} cm) it is an effective coefficient. Either the ball is lighter or larger than \
             that (check `ball` in the configuration; the coefficient scales as the area over \
             the mass), or something else slows these throws alike, a slower release at the \
             fingers for one.",
            1e3 * ball.mass,
            1e2 * ball.diameter
        )
    })
}

/// The correction's form, for the report: ` (chosen by leave-one-out: offset)`, ` (the paper's
/// network)`.
fn correction_name(d: &Diagnosis) -> String {
    match d.correction_form.as_str() {
        "" => String::new(),
        "network" => " (the paper's network)".to_string(),
        form => format!(" (chosen by leave-one-out: {form})"),
    }
}

/// Whether the residual correction on top of the model helps on held-out throws, and so
/// whether to use one.
fn correction_advice(d: &Diagnosis) -> Option<String> {
    let (with, without) = (d.with_correction_held_out_rms, d.with_effect_held_out_rms);
    if !(with.is_finite() && without.is_finite()) || d.verdict == Verdict::None {
        return None;
    }
    let model = match d.verdict {
        Verdict::Unexplained => "the model",
        _ => "the effect",
    };
    let which = match d.correction_form.as_str() {
        "network" => "The paper's network",
        _ => "A residual correction (throw_planner::ResidualCorrection)",
    };
    if d.correction_form == "none" {
        return Some(format!(
            "A residual correction on top of {model} chooses none (by leave-one-out): what is \
             left has no pattern in the throws' features that {} throws show.",
            d.gap.throws
        ));
    }
    Some(if with >= without {
        format!(
            "{which} on top of {model} does worse on held-out throws ({with:.3} m against \
             {without:.3} m): what is left is not a pattern {} throws can teach it. Use {model} \
             without one.",
            d.gap.throws
        )
    } else {
        format!(
            "{which} on top of {model} brings the held-out error from {without:.3} m to \
             {with:.3} m{}.",
            if d.verdict == Verdict::Unexplained {
                ": it absorbs part of what the catalogue does not explain, without explaining it"
            } else {
                ""
            }
        )
    })
}

/// When what the judged model leaves does not fit the configured jitter: what it fits, and
/// what that means for the verdict.
fn jitter_advice(d: &Diagnosis) -> Option<String> {
    let nf = &d.gap.noise_floor;
    let c = nf.jitter_check.filter(JitterCheck::rejects_configured)?;
    let (found, configured) = (1e3 * c.release_jitter, 1e3 * c.configured);
    let consequence = if found > configured {
        match d.verdict {
            Verdict::Unexplained => {
                " If the hand's jitter is that large, what is left is its scatter, not an effect \
                 outside the catalogue"
            }
            _ => " If the hand's jitter is that large, the floor is higher than said above",
        }
    } else {
        " With a floor set that high, effects smaller than the noise it assumes are not seen"
    };
    Some(format!(
        "What the {} leaves scatters along each throw's own release-time direction as an \
         opening jitter of {found:.1}{} ms would, not the configured {configured:.1} ms \
         (likelihood ratio {:.0}).{consequence}: measure the hand's opening time (the paper \
         timed 50 openings) and set `noise.release_jitter` to it, or to null to have it \
         estimated from the log, and diagnose again.",
        match d.verdict {
            Verdict::None => "user's model",
            _ => "best model",
        },
        plus_minus(c.standard_error, 1e3, 1),
        c.likelihood_ratio,
    ))
}

/// Flight times spanning less than this share of their mean (max − min over mean) are too alike
/// to tell an effect that grows with flight time from a constant one.
pub(crate) const NARROW_FLIGHTS: f64 = 0.25;

/// When the log's flight times are all alike: an effect growing with the flight (air drag,
/// wind) then moves every landing alike, as a camera's offset or scale would, and no verdict
/// can tell them apart — say so, and what log would.
fn narrow_flights(d: &Diagnosis) -> Option<String> {
    let span = |name: &str| {
        d.gap
            .workspace
            .iter()
            .find(|f| f.feature == name)
            .map(|f| f.span)
    };
    let [t0, t1] = span("flight_time")?;
    let mean = 0.5 * (t0 + t1);
    if !(mean > 0.0 && (t1 - t0) < NARROW_FLIGHTS * mean) {
        return None;
    }
    let ranges = span("range").map_or(String::new(), |[r0, r1]| {
        format!(" and their ranges {r0:.2}-{r1:.2} m")
    });
    Some(format!(
        "These throws' flight times span only {t0:.2}-{t1:.2} s (±{:.0} %){ranges}: an effect \
         that grows with the flight (air drag, wind) moves every landing alike here, as a \
         camera's offset or scale would, so the log cannot tell them apart. Log throws across \
         the workspace — near and far, flat and lofted — to separate them.",
        50.0 * (t1 - t0) / mean
    ))
}

/// ` ± <figure × scale>` to `digits` decimals, nothing for a zero figure, and why for one not
/// determined.
fn plus_minus(f: Figure, scale: f64, digits: usize) -> String {
    match f {
        Figure::Value(v) if v > 0.0 => format!(" ± {:.*}", digits, scale * v),
        Figure::Value(_) => String::new(),
        Figure::NotDetermined { not_determined } => {
            format!(" (its standard error {})", not_determined.reason())
        }
    }
}

/// The report for a person who has never seen the code.
pub fn text(d: &Diagnosis) -> String {
    let mut s = String::new();
    let g = &d.gap;
    let nf = &g.noise_floor;
    let source = match nf.source {
        NoiseSource::Repeats => "measured from repeated throws",
        NoiseSource::Configured => "from the configured hand jitter and measurement noise",
        NoiseSource::BestModel => "estimated from what the best model leaves",
    };
    let throws = match d.thinned.iter().find(|t| t.log == "training log") {
        Some(t) => format!("{} of the log's {} throws", t.used, t.of),
        None => format!("{} throws", g.throws),
    };
    s += &format!(
        "THE GAP ({throws})\n  The model misses by {:.3} m RMS; on average the ball lands ({:+.3}, \
         {:+.3}) m from where it predicts,\n  scattered {:.3} m along {:.0}° and {:.3} m across.\n  \
         Noise alone would leave {:.3} m{} ({source}: {:.1} ms hand jitter, {:.1} cm isotropic).\n",
        g.rms,
        g.mean[0],
        g.mean[1],
        g.spread[0],
        g.spread_direction.to_degrees(),
        g.spread[1],
        nf.rms,
        plus_minus(nf.uncertainty, 1.0, 3),
        1e3 * nf.parameters.release_jitter,
        1e2 * nf.parameters.isotropic,
    );
    if let Some(c) = nf.jitter_check.filter(JitterCheck::rejects_configured) {
        s += &format!(
            "  What is left fits a hand jitter of {:.1}{} ms, not the configured {:.1} ms \
             (likelihood ratio {:.0}; see WHAT TO DO NEXT).\n",
            1e3 * c.release_jitter,
            plus_minus(c.standard_error, 1e3, 1),
            1e3 * c.configured,
            c.likelihood_ratio
        );
    }
    if let Some(c) = &d.jitter_overridden {
        s += &format!(
            "  The configured hand jitter ({:.1} ms) does not fit the log, which fits {:.1}{} ms \
             (likelihood ratio {:.0}):\n  the diagnosis is reached under the jitter the log fits.\n",
            1e3 * c.configured,
            1e3 * c.release_jitter,
            plus_minus(c.standard_error, 1e3, 1),
            c.likelihood_ratio
        );
    }
    s += "\nWHERE IN THE WORKSPACE (slope of the residual per unit of each feature, correlation)\n";
    for w in &g.workspace {
        s += &format!(
            "  {:<18} {:>7.3}..{:<7.3} {:<4} x: {:+.3} m/{} (r {:+.2})   y: {:+.3} m/{} (r {:+.2})\n",
            w.feature,
            w.span[0],
            w.span[1],
            w.unit,
            w.slope[0],
            w.unit,
            w.correlation[0],
            w.slope[1],
            w.unit,
            w.correlation[1]
        );
    }
    if d.chain.tracking.is_some() || d.chain.release.is_some() {
        s += "\nWHERE ALONG THE CHAIN (from what the log observed)\n";
        if let Some(t) = &d.chain.tracking {
            let worst = t
                .rms
                .iter()
                .max_by(|a, b| a.1.total_cmp(b.1))
                .map_or(String::new(), |(j, v)| format!("{j} {:.4} rad", v));
            s += &format!(
                "  tracking ({} encoder traces): the joints miss their command by up to {worst} \
                 RMS; a first-order lag of {:.1} ms [{:.1}, {:.1}] explains the traces down to {:.4} rad\n",
                t.throws,
                1e3 * t.lag,
                1e3 * t.lag_interval[0],
                1e3 * t.lag_interval[1],
                t.rms_with_lag
            );
        }
        if let Some(r) = &d.chain.release {
            s += &format!(
                "  release ({} observed): the ball leaves {:+.1} ± {:.1} ms after the planned \
                 instant (scatter {:.1} ms), {:.3} m and {:.3} m/s from the model's release state\n  \
                 after the release: the landing flown from the observed release misses the \
                 measured one by {:.3} m RMS (observation and measurement noise alone: {:.3} m)\n",
                r.throws,
                1e3 * r.time_offset[0],
                1e3 * r.time_offset[1],
                1e3 * r.time_spread,
                r.state_rms[0],
                r.state_rms[1],
                r.after_release_rms,
                r.after_release_floor
            );
        }
    }
    s += "\nWHICH EFFECT (each added to the model and fitted; held-out error, best first)\n";
    for (k, e) in d.effects.iter().take(8).enumerate() {
        let params: Vec<String> = e
            .parameters
            .iter()
            .map(|(name, v)| {
                let i = e.interval.get(name).copied().unwrap_or([f64::NAN; 2]);
                let unit = e.units.get(name).map_or("", String::as_str);
                if e.undetermined.contains(name) {
                    format!("{name} = {v:.4} {unit} (not determined by this log)")
                } else if e.at_bound.contains(name) {
                    format!("{name} = {v:.4} {unit} (at the edge of the range searched)")
                } else {
                    format!("{name} = {v:.4} {unit} [{:.4}, {:.4}]", i[0], i[1])
                }
            })
            .collect();
        let params = if params.is_empty() {
            "nothing fitted: the effect as configured (`fitted`)".to_string()
        } else {
            params.join(", ")
        };
        let size = match e.landing_shift_interval {
            Some([lo, hi]) => format!("{:.3} m [{lo:.3}, {hi:.3}]", e.landing_shift_rms),
            None => format!("{:.3} m", e.landing_shift_rms),
        };
        let share = e.gap_share.map_or(String::new(), |x| {
            format!(", explains {:.0} % of the gap", 100.0 * x)
        });
        s += &format!(
            "  {}. {:<26} {}: held-out {:.3} m (score {:.1}){share}, moves landings {size}\n     {}\n",
            k + 1,
            e.name,
            e.stage,
            e.held_out_rms,
            e.score,
            params
        );
    }
    s += &format!(
        "\nVERDICT: {}\n",
        match d.verdict {
            Verdict::Identified => format!(
                "identified — {}",
                d.effects.first().map_or("?", |e| e.name.as_str())
            ),
            Verdict::Confounded => format!(
                "confounded — {} explain the log equally well",
                d.confounded_with.join(", ")
            ),
            Verdict::None if d.verdict_rule == "noise_the_log_fits" => format!(
                "none — nothing in the catalogue improves on the model and what it leaves has \
                 no structure in the workspace, but it scatters more than the configured noise{}: \
                 under the noise the log fits, the model stands",
                d.explained.as_ref().filter(|e| e.gap_rms > 0.0).map_or(
                    String::new(),
                    |e| format!(" ({:.3} m RMS above it, {:+.1} σ)", e.gap_rms, e.gap_sigmas)
                )
            ),
            Verdict::None => "none — the model is already at the noise floor".to_string(),
            Verdict::Unexplained => {
                let [with, without] =
                    [d.structure.black_box_chi2[1], d.structure.black_box_chi2[0]];
                let structure = if with < without {
                    format!(
                        "a linear model of the throws' features lowers its held-out χ² from \
                         {without:.0} to {with:.0}: the residual keeps a structure in the workspace"
                    )
                } else {
                    "a linear model of the throws' features finds no further structure".to_string()
                };
                let test = d.structure.test_excess_sigmas.map_or(String::new(), |e| {
                    // Why, only when the test log is what is worse.
                    let why = if e > d.structure.excess_sigmas {
                        " (an effect that only fits where the training throws lie does not \
                         carry over)"
                    } else {
                        ""
                    };
                    format!(", and on the test log, which it was not fitted to, {e:+.1} σ{why}")
                });
                format!(
                    "unexplained — the best ({}) leaves χ² {:.0} where noise would leave {:.0} \
                     ({:+.1} σ){test}; {structure}",
                    d.effects.first().map_or("?", |e| e.name.as_str()),
                    d.structure.chi2_vs_floor[0],
                    d.structure.chi2_vs_floor[1],
                    d.structure.excess_sigmas,
                )
            }
        }
    );
    if let Some(e) = &d.explained {
        s += &how_much(d, e);
    }
    s += &format!(
        "\nHOW FAR IT SHRINKS ({}): the model {:.3} m → with the effect {:.3} m → plus a residual \
         correction{} {:.3} m (noise floor {:.3} m)\n",
        if d.tested_on_separate_log {
            "on the test log"
        } else {
            "leave-one-out"
        },
        d.baseline_held_out_rms,
        d.with_effect_held_out_rms,
        correction_name(d),
        d.with_correction_held_out_rms,
        d.noise_floor
    );
    s += "\nWHAT TO DO NEXT\n";
    for a in &d.advice {
        s += &format!("  - {a}\n");
    }
    s
}
