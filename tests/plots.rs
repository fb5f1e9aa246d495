//! The plots a person reads: every bar labelled, the verdict's effect in the title, the region
//! with what drew it (checked in the SVG text; the pictures were also looked at, PNG-converted).

use sim2real::plots::{diagnosis_svgs, region_svg};

/// The texts an SVG shows, trimmed.
fn texts(svg: &str) -> Vec<String> {
    svg.split("<text")
        .skip(1)
        .filter_map(|t| {
            let start = t.find('>')? + 1;
            let end = t.find("</text>")?;
            Some(t[start..end].trim().replace("&apos;", "'"))
        })
        .collect()
}

#[test]
fn every_candidate_bar_is_labelled_and_the_title_names_the_verdict_s_effect() {
    let (_, d) = crate::diagnosis::case("release_delay", 40, 0, 2);
    let svgs = diagnosis_svgs(&d).unwrap();
    let (_, candidates) = svgs.iter().find(|(n, _)| *n == "candidates.svg").unwrap();
    let shown = texts(candidates);
    let title = format!(
        "held-out RMS per candidate — {}: {}",
        format!("{:?}", d.verdict).to_lowercase(),
        d.effects[0].name
    );
    assert!(shown.contains(&title), "{title:?} not in {shown:?}");
    // Every bar has its name; forms of one effect are told apart by what they fit.
    let bars = &d.effects[..d.effects.len().min(14)];
    assert!(shown.iter().any(|t| t == "paper's model"), "{shown:?}");
    for e in bars {
        assert!(
            shown
                .iter()
                .any(|t| t == &e.name || t.starts_with(&format!("{} (", e.name))),
            "{} unlabelled in {shown:?}",
            e.name
        );
    }
    let offsets: Vec<&String> = shown
        .iter()
        .filter(|t| t.starts_with("joint_offset"))
        .collect();
    let distinct: std::collections::BTreeSet<&&String> = offsets.iter().collect();
    assert!(offsets.len() >= 2, "{shown:?}");
    assert_eq!(
        distinct.len(),
        offsets.len(),
        "two bars, one label: {shown:?}"
    );
}

#[test]
fn the_region_plot_shows_the_region_its_rays_and_templates() {
    let (_, _, found) =
        crate::first_throw::found("robots/panda.urdf", "panda_link0", "panda_link8");
    let svg = region_svg(found).unwrap();
    assert!(svg.starts_with("<svg"), "{}", &svg[..100]);
    assert!(
        svg.contains("reachable region") && svg.contains("templates"),
        "{svg}"
    );
    // One circle per template, and the source's on top.
    let circles = svg.matches("<circle").count();
    assert!(circles > found.templates.len(), "{circles} circles");
}
