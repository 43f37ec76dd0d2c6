//! The section of one coupling: its facts and verdicts, the four frequency-domain panels, the
//! order scan, the passivity verdict and the poles, the impulse response and the removed points.

use std::fmt::Write as _;

use super::cells::{Verdicts, a_inf_text, band, passive_class};
use super::{CouplingReport, plots, with_unit};
use crate::render::fmt::{Style::Html, sig};
use crate::render::{escape, svg};

/// Writes the section of coupling `c`, anchored at `id`; `plot_id` prefixes its plots' ids.
pub(super) fn coupling_section(
    out: &mut String,
    c: &CouplingReport,
    id: &str,
    plot_id: &str,
    threshold: f64,
) {
    let _ = writeln!(
        out,
        "<section class=\"coupling\" id=\"{}\"><h2>Coupling {}-{}</h2>",
        escape(id),
        c.i,
        c.k
    );
    facts(out, c, threshold);
    if !c.verdict.is_empty() {
        let _ = write!(
            out,
            "<p class=\"verdict {}\">verdict: <b>{}</b>",
            super::summary::verdict_class(&c.verdict),
            escape(&c.verdict)
        );
        for (severity, message) in &c.concerns {
            let _ = write!(out, "<br>{}: {}", escape(severity), escape(message));
        }
        out.push_str("</p>\n");
    }
    out.push_str("<div class=\"panels\">\n");
    for panel in plots::frequency_panels(c, plot_id) {
        out.push_str(&svg::render(&panel));
        out.push('\n');
    }
    out.push_str("</div>\n");

    out.push_str("<div class=\"row\">");
    order_scan(out, c, plot_id, threshold);
    out.push_str("<div><h3>Passivity</h3>\n");
    passivity_verdict(out, c);
    poles_table(out, c);
    out.push_str("</div></div>\n");

    out.push_str("<h3>Impulse response</h3>\n");
    out.push_str(&svg::render(&plots::impulse_plot(c, plot_id)));
    let _ = writeln!(
        out,
        "<p class=\"note\">normalised difference between the model's impulse response and K(t) from the damping: {}</p>",
        sig(c.k_t_rel_diff, 3, Html)
    );
    removed_points(out, c);
    out.push_str("</section>\n");
}

/// The list of facts under the heading: order, method, A∞, verdicts, points, data range.
fn facts(out: &mut String, c: &CouplingReport, threshold: f64) {
    let range =
        c.omega.iter().copied().filter(|w| w.is_finite()).fold(None, |r: Option<(f64, f64)>, w| {
            Some(r.map_or((w, w), |(a, b)| (a.min(w), b.max(w))))
        });
    let range_text = range.map_or_else(|| "none".to_owned(), |(a, b)| band(a, b));
    let [r2a, r2b, stable, passive] = Verdicts::of(c, threshold).cells("b");
    let (a_inf, a_src) = a_inf_text(c);
    let _ = writeln!(
        out,
        "<ul class=\"facts\"><li><span>order</span>{order}</li><li><span>method</span>{method}</li>\
         <li><span>A\u{221e}</span>{a_inf} ({a_src})</li>\
         <li><span>R\u{b2}_A</span>{r2a}</li><li><span>R\u{b2}_B</span>{r2b}</li>\
         <li><span>stable</span>{stable}</li><li><span>passive</span>{passive}</li>\
         <li><span>points</span>{n_kept} kept, {n_drop} removed</li><li><span>data range</span>{range_text}</li></ul>",
        order = c.order,
        method = escape(&c.method),
        n_kept = c.omega.len(),
        n_drop = c.dropped.len(),
    );
}

/// The order scan: its table and, when there is a scan, its plot.
fn order_scan(out: &mut String, c: &CouplingReport, plot_id: &str, threshold: f64) {
    out.push_str("<div><h3>Order scan</h3>\n");
    if c.order_scan.is_empty() {
        out.push_str("<p class=\"note\">no order scan (order given)</p>\n");
    } else {
        out.push_str(
            "<table><thead><tr><th>order</th><th>R\u{b2}_A</th><th>R\u{b2}_B</th><th>stable</th><th>passive</th></tr></thead><tbody>\n",
        );
        for &(n, a, b, stable, passive) in &c.order_scan {
            let sel = if n == c.order { " class=\"sel\"" } else { "" };
            let [r2a, r2b, stable, passive] =
                Verdicts::new(a, b, stable, passive, threshold).cells("td");
            let _ = writeln!(out, "<tr{sel}><td>{n}</td>{r2a}{r2b}{stable}{passive}</tr>");
        }
        out.push_str("</tbody></table>\n");
    }
    out.push_str("</div>\n");
    if !c.order_scan.is_empty() {
        out.push_str("<div>");
        let plot = plots::order_scan_plot(c, plot_id, threshold);
        out.push_str(&svg::render(&plot));
        let lo = plot.y.fixed.map_or(0.0, |(lo, _)| lo);
        if c.order_scan.iter().any(|s| s.1 < lo || s.2 < lo) {
            let lo = sig(lo, 2, Html);
            let _ = write!(out, "<p class=\"note\">R\u{b2} below {lo} is drawn at {lo}</p>");
        }
        out.push_str("</div>\n");
    }
}

/// The passivity verdict, with the bands where Re K̂(jω) < 0.
fn passivity_verdict(out: &mut String, c: &CouplingReport) {
    let bands: Vec<String> = c.negative_bands.iter().map(|&(a, b)| band(a, b)).collect();
    let text = match c.passive {
        Some(true) => "passive: Re K\u{302}(j\u{3c9}) \u{2265} 0 at all frequencies".to_owned(),
        Some(false) if bands.is_empty() => "not passive".to_owned(),
        Some(false) => format!("not passive: Re K\u{302}(j\u{3c9}) < 0 on {}", bands.join(", ")),
        None if bands.is_empty() => "passivity not checked".to_owned(),
        None => format!("passivity not checked; Re K\u{302}(j\u{3c9}) < 0 on {}", bands.join(", ")),
    };
    let _ =
        writeln!(out, "<p class=\"verdict {}\">{}</p>", passive_class(c.passive), escape(&text));
}

/// The poles with their moduli and damping ratios; a pole not in the open left half-plane is
/// marked.
fn poles_table(out: &mut String, c: &CouplingReport) {
    if c.poles.is_empty() {
        out.push_str("<p class=\"note\">no poles</p>\n");
        return;
    }
    out.push_str(
        "<table class=\"poles\"><thead><tr><th>pole (rad/s)</th><th>|\u{3bb}| (rad/s)</th><th>\u{3b6}</th></tr></thead><tbody>\n",
    );
    for &(re, im) in &c.poles {
        let modulus = re.hypot(im);
        let zeta = if modulus > 0.0 { -re / modulus } else { f64::NAN };
        let sign = if im < 0.0 { "\u{2212}" } else { "+" };
        let _ = writeln!(
            out,
            "<tr><td class=\"{}\">{} {sign} {}j</td><td>{}</td><td>{}</td></tr>",
            if re < 0.0 { "" } else { "poor" },
            sig(re, 4, Html),
            sig(im.abs(), 4, Html),
            sig(modulus, 4, Html),
            sig(zeta, 3, Html)
        );
    }
    out.push_str("</tbody></table>\n");
}

/// The table of the points removed before the fit, with the reasons.
fn removed_points(out: &mut String, c: &CouplingReport) {
    out.push_str("<h3>Removed points</h3>\n");
    if c.dropped.is_empty() {
        out.push_str("<p class=\"note\">no points removed</p>\n");
        return;
    }
    let _ = writeln!(
        out,
        "<table class=\"dropped\"><thead><tr><th>\u{3c9} (rad/s)</th><th>{}</th><th>{}</th><th class=\"l\">reason</th></tr></thead><tbody>",
        escape(&with_unit("A", c.units.added_mass)),
        escape(&with_unit("B", c.units.damping))
    );
    for (w, a, b, reason) in &c.dropped {
        let _ = writeln!(
            out,
            "<tr><td>{}</td><td>{}</td><td>{}</td><td class=\"l\">{}</td></tr>",
            sig(*w, 4, Html),
            sig(*a, 4, Html),
            sig(*b, 4, Html),
            escape(reason)
        );
    }
    out.push_str("</tbody></table>\n");
}
