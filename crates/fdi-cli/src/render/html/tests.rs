//! Tests of the HTML report: structure, escaping, finiteness of every coordinate, axis labels
//! and robustness against degenerate data, on synthetic couplings built from known kernels.

mod checks;
mod fixtures;

use checks::{assert_finite_coordinates, check_well_formed, plots_titled, section};
use fixtures::{degenerate_report, synthetic_coupling, synthetic_report};

use super::cells::{fmt_r2, subscript};
use super::plots::{self, phase_near, phase_points};
use super::*;

#[test]
fn page_is_well_formed_and_self_contained() {
    let html = render_html(&synthetic_report());
    check_well_formed(&html).unwrap();
    assert!(html.starts_with("<!DOCTYPE html>"));
    // 4 panels + order scan + impulse response per coupling, plus the MIMO plot.
    assert_eq!(html.matches("<svg").count(), 3 * 6 + 1);
    assert_eq!(html.matches("</svg>").count(), 3 * 6 + 1);
    let without_xmlns = html.replace("xmlns=\"http://www.w3.org/2000/svg\"", "");
    assert!(!without_xmlns.contains("http://") && !without_xmlns.contains("https://"));
    for forbidden in ["<script", "<link", "<img", "@import", "url(http", "@font-face"] {
        assert!(!html.contains(forbidden), "page contains {forbidden}");
    }
    assert!(!html.contains("NaN"), "page contains NaN");
    assert_finite_coordinates(&html);
}

#[test]
fn well_formedness_check_catches_errors() {
    // The checker used above must be able to fail.
    assert!(check_well_formed("<div><p>a</div>").is_err());
    assert!(check_well_formed("<div>a").is_err());
    assert!(check_well_formed("<p>a < b</p>").is_err());
    assert!(check_well_formed("<div><meta charset=\"utf-8\"><svg><rect/></svg></div>").is_ok());
}

#[test]
fn one_section_and_summary_row_per_coupling() {
    let data = synthetic_report();
    let html = render_html(&data);
    assert_eq!(html.matches("<section class=\"coupling\"").count(), 3);
    let start = html.find("<table class=\"summary\">").expect("summary table");
    let table = &html[start..start + html[start..].find("</table>").unwrap()];
    assert_eq!(table.matches("<tr>").count(), 1 + 3, "header plus one row per coupling");
    for (c, id) in data.couplings.iter().zip(["coupling-3-3", "coupling-3-5", "coupling-5-5"]) {
        assert!(table.contains(&format!("<a href=\"#{id}\">{}-{}</a>", c.i, c.k)), "{id} link");
        let s = section(&html, id);
        assert!(s.contains(&format!("<h2>Coupling {}-{}</h2>", c.i, c.k)));
    }
    // Estimated and given A∞ are told apart, the drop count is "removed of total".
    assert!(table.contains("<td>2 of 60</td>") && table.contains("<td>0 of 60</td>"));
    assert!(table.contains("estimated") && table.contains("given"));
}

#[test]
fn duplicate_couplings_get_distinct_anchors() {
    let mut data = synthetic_report();
    data.couplings.push(synthetic_coupling(3, 3, 1.0, 0));
    let html = render_html(&data);
    assert!(html.contains("id=\"coupling-3-3\"") && html.contains("id=\"coupling-3-3-2\""));
    check_well_formed(&html).unwrap();
}

#[test]
fn text_is_escaped() {
    let mut data = synthetic_report();
    data.notes.push("<script>alert(1)</script>".to_owned());
    data.couplings[0].dropped[0].3 = "B < 0 & \"odd\"".to_owned();
    let html = render_html(&data);
    assert!(!html.contains("<script>"));
    assert!(html.contains("&lt;script&gt;alert(1)&lt;/script&gt;"));
    assert!(html.contains("B &lt; 0 &amp; &quot;odd&quot;"));
    assert!(html.contains("synthetic &lt;vessel&gt; &amp; co"));
    check_well_formed(&html).unwrap();
}

#[test]
fn log_axis_labels_are_the_decades_of_the_data() {
    // The model grid runs 0.02..30 rad/s, so the |K| panel is labelled 10⁻²..10².
    let html = render_html(&synthetic_report());
    let mag = plots_titled(section(&html, "coupling-3-3"), "|K");
    assert_eq!(mag.len(), 1);
    for e in ["\u{2212}2", "\u{2212}1", "0", "1", "2"] {
        assert!(
            mag[0].contains(&format!(">10<tspan dy=\"-5\" font-size=\"8.5\">{e}</tspan></text>")),
            "decade {e}"
        );
    }
    assert!(
        !mag[0].contains("font-size=\"8.5\">\u{2212}3<")
            && !mag[0].contains("font-size=\"8.5\">3<")
    );
}

#[test]
fn removed_points_are_drawn_and_listed() {
    let data = synthetic_report();
    let html = render_html(&data);
    let s = section(&html, "coupling-3-3");
    for title in ["added mass", "damping", "|K", "phase"] {
        let plots = plots_titled(s, title);
        assert_eq!(plots.len(), 1, "{title}");
        // A cross is one path with two strokes; one per removed point in the legend plus the data.
        let crosses = plots[0].matches("<path d=\"M").count();
        assert_eq!(crosses, 2 + 1, "{title}: crosses");
        assert!(plots[0].contains(">removed</text>"));
    }
    let table_start = s.find("<table class=\"dropped\">").expect("dropped table");
    let table = &s[table_start..];
    assert_eq!(table[..table.find("</table>").unwrap()].matches("isolated spike").count(), 2);
    // The coupling without removed points says so and has no crosses.
    let s = section(&html, "coupling-3-5");
    assert!(s.contains("no points removed"));
    assert!(!s.contains("<path d=\"M"));
}

#[test]
fn a_inf_line_is_labelled_given_or_estimated() {
    let html = render_html(&synthetic_report());
    let a33 = plots_titled(section(&html, "coupling-3-3"), "added mass")[0];
    assert!(a33.contains("A\u{221e} (given) = 3.500e7"), "{a33}");
    assert!(a33.contains("stroke-dasharray=\"6 4\""));
    let a35 = plots_titled(section(&html, "coupling-3-5"), "added mass")[0];
    assert!(a35.contains("A\u{221e} (estimated) = \u{2212}1.400e8"));
}

#[test]
fn passivity_verdicts() {
    let mut data = synthetic_report();
    data.couplings[2].passive = Some(false);
    data.couplings[2].negative_bands = vec![(0.5, 0.81)];
    let html = render_html(&data);
    assert!(section(&html, "coupling-3-3").contains("passive: Re K\u{302}(j\u{3c9}) \u{2265} 0"));
    assert!(
        section(&html, "coupling-3-5")
            .contains("passivity not checked; Re K\u{302}(j\u{3c9}) &lt; 0 on 1.20\u{2013}2.40 rad/s, 15.0\u{2013}\u{221e} rad/s")
    );
    assert!(
        section(&html, "coupling-5-5")
            .contains("not passive: Re K\u{302}(j\u{3c9}) &lt; 0 on 0.500\u{2013}0.810 rad/s")
    );
}

#[test]
fn order_scan_marks_the_selected_order() {
    let html = render_html(&synthetic_report());
    let s = section(&html, "coupling-3-3");
    assert_eq!(s.matches("<tr class=\"sel\"><td>4</td>").count(), 1);
    let scan = plots_titled(s, "R\u{b2} of the reconstruction")[0];
    assert!(scan.contains(">threshold 0.990</text>"));
    // Integer ticks only, 2..4.
    for n in ["2", "3", "4"] {
        assert!(scan.contains(&format!("text-anchor=\"middle\">{n}</text>")), "tick {n}");
    }
    assert!(!scan.contains("text-anchor=\"middle\">2.5</text>"));
}

#[test]
fn degenerate_data_does_not_break_the_page() {
    let data = degenerate_report();
    let html = render_html(&data);
    check_well_formed(&html).unwrap();
    assert!(!html.contains("NaN") && !html.contains("inf<") && !html.contains("\"inf"));
    assert_finite_coordinates(&html);
    // All-zero magnitudes cannot go on a log axis: the panel says so instead of plotting.
    let s = section(&html, "coupling-1-1");
    assert!(plots_titled(s, "|K")[0].contains("no data to plot"));
    // The NaN coupling counts what it could not show.
    let s = section(&html, "coupling-2-2");
    let p = plots_titled(s, "damping")[0];
    assert!(
        p.contains("1 point missing or not positive, not shown"),
        "damping panel: {}",
        &p[p.len().saturating_sub(400)..]
    );
    assert!(s.contains("<b class=\"poor\">n/a</b>"), "R²_A of NaN shows as n/a");
    // A single point still gets axes.
    let s = section(&html, "coupling-4-4");
    assert!(!plots_titled(s, "damping")[0].contains("no data to plot"));
    // An empty coupling gets an empty-but-valid section.
    assert_eq!(html.matches("<section class=\"coupling\"").count(), 5);
    // No couplings at all.
    let html = render_html(&ReportData::default());
    check_well_formed(&html).unwrap();
    assert!(html.contains("no couplings were identified"));
}

#[test]
fn the_phase_is_unwrapped() {
    // 170° then −170°: a continuation to 190°, not a 340° swing.
    let w = vec![1.0, 2.0, 3.0, 4.0];
    let k: Vec<(f64, f64)> = [170.0f64, 179.0, -170.0, -160.0]
        .iter()
        .map(|d| (d.to_radians().cos(), d.to_radians().sin()))
        .collect();
    let pts = phase_points(&w, &k);
    let deg: Vec<f64> = pts.iter().map(|p| p.1).collect();
    for (got, want) in deg.iter().zip([170.0, 179.0, 190.0, 200.0]) {
        assert!((got - want).abs() < 1e-9, "{deg:?}");
    }
    // A delay e^{−jωT} turns the phase through many turns: unwrapped, it is the straight line
    // −ωT (in degrees), with no neighbours more than 180° apart.
    let t = 2.0;
    let w: Vec<f64> = (0..400).map(|l| 0.05 + 0.05 * l as f64).collect();
    let k: Vec<(f64, f64)> = w.iter().map(|&w: &f64| ((w * t).cos(), -(w * t).sin())).collect();
    let pts = phase_points(&w, &k);
    for pair in pts.windows(2) {
        assert!((pair[1].1 - pair[0].1).abs() < 180.0, "{pair:?}");
    }
    for &(w, deg) in &pts {
        assert!((deg - (-w * t).to_degrees()).abs() < 1e-6, "{w}: {deg}");
    }
    // The data markers take the model's branch.
    let data = phase_near(&[10.0], &[k[199]], &pts);
    assert!((data[0].1 - pts[199].1).abs() < 1e-6, "{data:?} {:?}", pts[199]);
}

/// The `points` of every `<polyline>` of `svg` whose stroke is `color`, as (x, y) pixels.
fn polylines(svg: &str, color: &str) -> Vec<Vec<(f64, f64)>> {
    svg.split("<polyline points=\"")
        .skip(1)
        .filter(|p| p.contains(&format!("stroke=\"{color}\"")))
        .map(|p| {
            p[..p.find('"').unwrap()]
                .split_whitespace()
                .map(|xy| {
                    let (x, y) = xy.split_once(',').unwrap();
                    (x.parse().unwrap(), y.parse().unwrap())
                })
                .collect()
        })
        .collect()
}

#[test]
fn the_plotted_phase_has_no_jump_of_half_a_turn() {
    // A kernel with a delay, whose phase passes ±180° several times in the band plotted.
    let mut data = synthetic_report();
    let c = &mut data.couplings[0];
    c.k_hat =
        c.model_omega.iter().map(|&w| (10.0 * (w * 0.8).cos(), -10.0 * (w * 0.8).sin())).collect();
    let html = render_html(&data);
    let plot = plots_titled(section(&html, "coupling-3-3"), "phase")[0];
    // One solid model line (the fitted band) and the dashed extrapolated parts, in pixels; the
    // y axis spans the unwrapped range, so 180° is a fraction of the plot's height.
    let lines = polylines(plot, "#d1492e");
    assert!(!lines.is_empty());
    let ys: Vec<f64> = lines.iter().flatten().map(|p| p.1).collect();
    let span = ys.iter().fold(f64::NEG_INFINITY, |a, &b| a.max(b))
        - ys.iter().fold(f64::INFINITY, |a, &b| a.min(b));
    let w_max = 30.0f64;
    // The whole curve turns by ω_max·0.8 rad, in degrees; the pixels per degree follow.
    let turn = (w_max * 0.8).to_degrees() - (0.02f64 * 0.8).to_degrees();
    let px_per_deg = span / turn;
    for line in &lines {
        for pair in line.windows(2) {
            assert!((pair[1].1 - pair[0].1).abs() < 180.0 * px_per_deg, "{pair:?}");
        }
    }
}

#[test]
fn the_axes_and_a_inf_carry_the_units_of_the_coupling() {
    let html = render_html(&synthetic_report());
    // 3-5: heave against pitch, a translation and a rotation.
    let s = section(&html, "coupling-3-5");
    let label = |title: &str| plots_titled(s, title)[0];
    assert!(
        label("added mass").contains("A\u{2083}\u{2085} (kg\u{b7}m)"),
        "{}",
        label("added mass")
    );
    assert!(label("damping").contains("B\u{2083}\u{2085} (kg\u{b7}m/s)"));
    assert!(label("|K").contains("|K\u{2083}\u{2085}(j\u{3c9})| (kg\u{b7}m/s)"));
    assert!(label("impulse response").contains("K\u{2083}\u{2085}(t) (kg\u{b7}m/s\u{b2})"));
    assert!(s.contains("\u{2212}1.400e8\u{a0}kg\u{b7}m (estimated)"), "the A\u{221e} fact");
    // The summary's A∞ column, by coupling type.
    let summary = &html[html.find("<table class=\"summary\">").unwrap()..];
    let summary = &summary[..summary.find("</table>").unwrap()];
    for unit in
        ["3.500e7\u{a0}kg<", "\u{2212}1.400e8\u{a0}kg\u{b7}m<", "7.000e9\u{a0}kg\u{b7}m\u{b2}<"]
    {
        assert!(summary.contains(unit), "{unit} in {summary}");
    }
    // The removed points' table of 3-3 (two translations).
    let s = section(&html, "coupling-3-3");
    assert!(s.contains("<th>A (kg)</th><th>B (kg/s)</th>"));
}

#[test]
fn the_model_outside_the_fitted_band_is_dashed_and_in_the_legend() {
    let html = render_html(&synthetic_report());
    let s = section(&html, "coupling-3-5");
    for title in ["added mass", "damping", "|K", "phase"] {
        let plot = plots_titled(s, title)[0];
        assert!(plot.contains(&format!(">{}</text>", plots::EXTRAPOLATED)), "{title}: legend");
        let model: Vec<&str> = plot
            .split("<polyline points=\"")
            .skip(1)
            .filter(|p| p.contains("stroke=\"#d1492e\""))
            .collect();
        // The fitted band solid, the parts below and above it dashed.
        assert_eq!(model.len(), 3, "{title}");
        assert_eq!(
            model
                .iter()
                .filter(|p| p[..p.find("/>").unwrap()].contains("stroke-dasharray"))
                .count(),
            2,
            "{title}"
        );
    }
    // The split itself: the parts outside share the band's end points, with a break between.
    let model: Vec<(f64, f64)> = (1..=6).map(|x| (x as f64, 0.0)).collect();
    let (inside, outside) = plots::split_extrapolated(&model, 2.5, 4.0);
    assert_eq!(inside, [(3.0, 0.0), (4.0, 0.0)]);
    assert_eq!(outside.len(), 7);
    assert_eq!(&outside[..3], &[(1.0, 0.0), (2.0, 0.0), (3.0, 0.0)]);
    assert!(outside[3].0.is_nan());
    assert_eq!(&outside[4..], &[(4.0, 0.0), (5.0, 0.0), (6.0, 0.0)]);
    let (inside, outside) = plots::split_extrapolated(&model, 0.5, 9.0);
    assert_eq!((inside.len(), outside.len()), (6, 0));
}

#[test]
fn number_formatting() {
    assert_eq!(fmt_r2(0.99874), "0.9987");
    assert_eq!(fmt_r2(-1e30), "\u{2212}1.00e30");
    assert_eq!(fmt_r2(f64::NAN), "n/a");
    assert_eq!(subscript(3, 5), "\u{2083}\u{2085}");
    assert_eq!(subscript(12, 3), "\u{2081}\u{2082},\u{2083}");
}

/// Writes the synthetic report to `$FDI_WRITE_REPORT` (or /tmp/fdi-report-test.html when the
/// variable is set but not a path ending in .html), and the degenerate one next to it with a
/// `-degenerate` suffix, for looking at them in a browser; see scripts/check_report.sh.
#[test]
fn write_report_for_inspection() {
    let Ok(target) = std::env::var("FDI_WRITE_REPORT") else { return };
    let path =
        if target.ends_with(".html") { target } else { "/tmp/fdi-report-test.html".to_owned() };
    std::fs::write(&path, render_html(&synthetic_report()))
        .unwrap_or_else(|e| panic!("writing {path}: {e}"));
    let degenerate = path.replace(".html", "-degenerate.html");
    std::fs::write(&degenerate, render_html(&degenerate_report()))
        .unwrap_or_else(|e| panic!("writing {degenerate}: {e}"));
}

#[test]
fn the_time_step_section_lists_the_limits_rounded_down() {
    let html = render_html(&synthetic_report());
    let section = html.split("<section id=\"time-step\">").nth(1).expect("time-step section");
    let section = section.split("</section>").next().unwrap();
    assert!(section.contains("<td>0.123</td>"), "{section}");
    assert!(section.contains("<td>0.267</td>"));
    assert!(section.contains("<td>0.0451</td>"));
    assert!(section.contains("\u{2212}0.1000 \u{b1} 3.000j rad/s of coupling 3-3"), "{section}");
    let mut data = synthetic_report();
    data.step_limits.as_mut().unwrap().abm4 = 0.012_349_9;
    assert!(render_html(&data).contains("<td>0.0123</td>"));
    data.step_limits = None;
    assert!(!render_html(&data).contains("time-step"));
}
