//! The drawing of a laid-out plot: grid lines, tick and axis labels, reference lines, data
//! lines (broken at the points that cannot be shown) and markers, clipped to the frame, then
//! the frame and the count of points not shown.

use std::fmt::Write as _;

use super::axis::{Label, Map, Scale, Ticks};
use super::layout::Layout;
use super::{LineStyle, Marker, Plot};
use crate::render::escape;
use crate::render::fmt::typographic_minus;

/// The ticks of one axis and its map to pixels.
pub(super) type AxisMap<'a> = (&'a Ticks, &'a Map);

impl Layout<'_> {
    /// The ends (x1, y1, x2, y2) of a line across the frame at pixel `p`: vertical (at an x) or
    /// horizontal.
    fn across(&self, p: f64, vertical: bool) -> (f64, f64, f64, f64) {
        if vertical { (p, self.top, p, self.bottom) } else { (self.left, p, self.right, p) }
    }
}

/// The grid: minor lines, then major ones, at the ticks within the limits.
pub(super) fn grid(out: &mut String, layout: &Layout<'_>, x: AxisMap<'_>, y: AxisMap<'_>) {
    let majors = |t: &Ticks| -> Vec<f64> { t.major.iter().map(|(v, _)| *v).collect() };
    let _ = write!(out, "<g stroke-width=\"1\" fill=\"none\">");
    for (values, map, vertical, stroke) in [
        (x.0.minor.clone(), x.1, true, "#f1f2f4"),
        (y.0.minor.clone(), y.1, false, "#f1f2f4"),
        (majors(x.0), x.1, true, "#e3e5e8"),
        (majors(y.0), y.1, false, "#e3e5e8"),
    ] {
        for v in values.into_iter().filter(|&v| map.inside(v)) {
            let (x1, y1, x2, y2) = layout.across(map.px(v), vertical);
            let _ = write!(
                out,
                "<line x1=\"{x1:.1}\" y1=\"{y1:.1}\" x2=\"{x2:.1}\" y2=\"{y2:.1}\" stroke=\"{stroke}\"/>"
            );
        }
    }
    let _ = write!(out, "</g>");
}

/// The tick labels, the common factors taken out of them, and the axis labels.
pub(super) fn labels(
    out: &mut String,
    plot: &Plot,
    layout: &Layout<'_>,
    (xt, mx): AxisMap<'_>,
    (yt, my): AxisMap<'_>,
) {
    let (left, right, top, bottom) = (layout.left, layout.right, layout.top, layout.bottom);
    let _ = write!(out, "<g fill=\"#374151\">");
    for (v, label) in xt.major.iter().filter(|(v, _)| mx.inside(*v)) {
        let _ = write!(
            out,
            "<text x=\"{:.1}\" y=\"{:.1}\" text-anchor=\"middle\">{}</text>",
            mx.px(*v),
            bottom + 16.0,
            label_markup(label)
        );
    }
    for (v, label) in yt.major.iter().filter(|(v, _)| my.inside(*v)) {
        let _ = write!(
            out,
            "<text x=\"{:.1}\" y=\"{:.1}\" text-anchor=\"end\">{}</text>",
            left - 6.0,
            my.px(*v) + 4.0,
            label_markup(label)
        );
    }
    if let Some(e) = xt.factor_exp {
        let _ = write!(
            out,
            "<text x=\"{right:.1}\" y=\"{:.1}\" text-anchor=\"end\">\u{d7}{}</text>",
            bottom + 30.0,
            label_markup(&Label::Power(e))
        );
    }
    if let Some(e) = yt.factor_exp {
        let _ = write!(
            out,
            "<text x=\"{:.1}\" y=\"{:.1}\">\u{d7}{}</text>",
            left,
            top - 4.0,
            label_markup(&Label::Power(e))
        );
    }
    let _ = write!(
        out,
        "<text x=\"{:.1}\" y=\"{:.1}\" text-anchor=\"middle\" font-size=\"12\" fill=\"#111827\">{}</text>",
        left + layout.pw() / 2.0,
        layout.h - 8.0,
        escape(&plot.x.label)
    );
    let (lx, ly) = (14.0, top + layout.ph() / 2.0);
    let _ = write!(
        out,
        "<text x=\"{lx:.1}\" y=\"{ly:.1}\" text-anchor=\"middle\" font-size=\"12\" fill=\"#111827\" \
         transform=\"rotate(-90 {lx:.1} {ly:.1})\">{}</text>",
        escape(&plot.y.label)
    );
    let _ = write!(out, "</g>");
}

/// The reference lines and the data lines, clipped to the frame, then the markers.
pub(super) fn data(out: &mut String, plot: &Plot, layout: &Layout<'_>, mx: &Map, my: &Map) {
    let _ = write!(out, "<g clip-path=\"url(#{}-clip)\" fill=\"none\">", escape(&plot.id));
    for r in &plot.ref_lines {
        let (axis, map) = if r.vertical { (&plot.x, mx) } else { (&plot.y, my) };
        if !axis.accepts(r.value) || !map.inside(r.value) {
            continue;
        }
        let (x1, y1, x2, y2) = layout.across(map.px(r.value), r.vertical);
        let _ = write!(
            out,
            "<line x1=\"{x1:.1}\" y1=\"{y1:.1}\" x2=\"{x2:.1}\" y2=\"{y2:.1}\" stroke=\"{}\" \
             stroke-width=\"1.4\" stroke-dasharray=\"6 4\"/>",
            r.color
        );
    }
    for s in &plot.series {
        let Some(style) = s.line else { continue };
        let dash = if style == LineStyle::Dashed { " stroke-dasharray=\"7 4\"" } else { "" };
        // A point that cannot be shown ends a segment.
        let mut segments: Vec<Vec<(f64, f64)>> = vec![Vec::new()];
        for p in &s.points {
            let last = segments.last_mut().expect("at least one segment");
            if plot.shows(p) {
                last.push((mx.px(p.0), my.px(p.1)));
            } else if !last.is_empty() {
                segments.push(Vec::new());
            }
        }
        for seg in segments.iter().filter(|seg| seg.len() >= 2) {
            let _ = write!(out, "<polyline points=\"");
            for (k, (x, y)) in seg.iter().enumerate() {
                let sep = if k == 0 { "" } else { " " };
                let _ = write!(out, "{sep}{x:.1},{y:.1}");
            }
            let _ = write!(
                out,
                "\" stroke=\"{}\" stroke-width=\"1.8\" stroke-linejoin=\"round\"{dash}/>",
                s.color
            );
        }
    }
    let _ = write!(out, "</g>");
    for s in &plot.series {
        if let Some(m) = s.marker {
            let _ = write!(out, "<g>");
            for p in s.points.iter().filter(|p| plot.shows(p) && mx.inside(p.0) && my.inside(p.1)) {
                marker_markup(out, m, mx.px(p.0), my.px(p.1), s.color);
            }
            let _ = write!(out, "</g>");
        }
    }
}

/// The frame, the count of the points that could not be shown, and the end of the `<svg>`.
pub(super) fn border(out: &mut String, plot: &Plot, layout: &Layout<'_>, n_skipped: usize) {
    let _ = write!(
        out,
        "<rect x=\"{:.1}\" y=\"{:.1}\" width=\"{:.1}\" height=\"{:.1}\" fill=\"none\" stroke=\"#9ca3af\"/>",
        layout.left,
        layout.top,
        layout.pw(),
        layout.ph()
    );
    if n_skipped > 0 {
        let what = if plot.x.scale == Scale::Log || plot.y.scale == Scale::Log {
            "missing or not positive"
        } else {
            "missing"
        };
        let _ = write!(
            out,
            "<text x=\"{:.1}\" y=\"{:.1}\" text-anchor=\"end\" font-size=\"10\" fill=\"#b45309\">\
             {n_skipped} point{} {what}, not shown</text>",
            layout.right - 4.0,
            layout.bottom - 5.0,
            if n_skipped == 1 { "" } else { "s" }
        );
    }
    out.push_str("</svg>");
}

/// The markup of a tick label: the text, or 10 with a superscript exponent.
fn label_markup(label: &Label) -> String {
    match label {
        Label::Plain(s) => escape(s),
        Label::Power(e) => {
            let exp = typographic_minus(&e.to_string());
            format!("10<tspan dy=\"-5\" font-size=\"8.5\">{exp}</tspan>")
        }
    }
}

/// The markup of one marker centred at (x, y).
pub(super) fn marker_markup(out: &mut String, marker: Marker, x: f64, y: f64, color: &str) {
    match marker {
        Marker::Circle => {
            let _ = write!(
                out,
                "<circle cx=\"{x:.1}\" cy=\"{y:.1}\" r=\"3\" fill=\"#fff\" stroke=\"{color}\" stroke-width=\"1.3\"/>"
            );
        }
        Marker::Dot => {
            let _ = write!(out, "<circle cx=\"{x:.1}\" cy=\"{y:.1}\" r=\"3\" fill=\"{color}\"/>");
        }
        Marker::Cross => {
            let _ = write!(
                out,
                "<path d=\"M{:.1} {:.1}L{:.1} {:.1}M{:.1} {:.1}L{:.1} {:.1}\" stroke=\"{color}\" stroke-width=\"1.8\"/>",
                x - 4.0,
                y - 4.0,
                x + 4.0,
                y + 4.0,
                x - 4.0,
                y + 4.0,
                x + 4.0,
                y - 4.0
            );
        }
    }
}
