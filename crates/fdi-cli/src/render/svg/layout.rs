//! Where the parts of a plot go: the title on the first row, the legend in rows below it
//! (wrapped to the width), the "×10^e" factor of the y labels, and the frame of the data, with
//! room on the left for the widest y label.

use std::fmt::Write as _;

use super::axis::{Label, Ticks};
use super::{LineStyle, Marker, Plot, draw};
use crate::render::escape;

/// Font stack of the plots; the same as the page's, so text in the plots matches the text around.
const FONT: &str =
    "system-ui, -apple-system, 'Segoe UI', Roboto, 'Helvetica Neue', Arial, sans-serif";
/// Approximate advance of one character of 11 px text, used to lay out labels and legends.
const CHAR_W: f64 = 6.3;

/// One legend entry: text, colour, and the line and marker of its sample.
type Entry<'a> = (&'a str, &'a str, Option<LineStyle>, Option<Marker>);

/// The layout of one plot, in CSS pixels.
pub(super) struct Layout<'a> {
    /// Width of the whole plot.
    pub(super) w: f64,
    /// Height of the whole plot.
    pub(super) h: f64,
    /// Left edge of the frame.
    pub(super) left: f64,
    /// Right edge of the frame.
    pub(super) right: f64,
    /// Top edge of the frame.
    pub(super) top: f64,
    /// Bottom edge of the frame.
    pub(super) bottom: f64,
    /// The legend entries: the named reference lines, then the named series.
    legend: Vec<Entry<'a>>,
    /// Rows of the legend: (x of the entry, index into `legend`).
    rows: Vec<Vec<(f64, usize)>>,
}

impl<'a> Layout<'a> {
    /// The layout of `plot`, whose y axis has `y_ticks` (`None`: nothing to plot).
    pub(super) fn new(plot: &'a Plot, y_ticks: Option<&Ticks>) -> Self {
        let (w, h) = (plot.width, plot.height);
        let legend: Vec<Entry<'a>> = plot
            .ref_lines
            .iter()
            .filter(|r| !r.name.is_empty())
            .map(|r| (r.name.as_str(), r.color, Some(LineStyle::Dashed), None))
            .chain(
                plot.series
                    .iter()
                    .filter(|s| !s.name.is_empty())
                    .map(|s| (s.name.as_str(), s.color, s.line, s.marker)),
            )
            .collect();
        let y_label_chars =
            y_ticks.map(|t| t.major.iter().map(|(_, l)| label_chars(l)).max().unwrap_or(1));
        let left = (30.0 + y_label_chars.unwrap_or(1) as f64 * CHAR_W).max(58.0);
        let right = w - 16.0;
        let mut rows: Vec<Vec<(f64, usize)>> = vec![Vec::new()];
        let mut cursor = left;
        for (idx, (name, ..)) in legend.iter().enumerate() {
            let item_w = 30.0 + text_width(name) + 14.0;
            if cursor + item_w > right && cursor > left {
                rows.push(Vec::new());
                cursor = left;
            }
            rows.last_mut().expect("at least one row").push((cursor, idx));
            cursor += item_w;
        }
        if legend.is_empty() {
            rows.clear();
        }
        // Room for the "×10^e" factor between the legend and the frame.
        let factor_room = if y_ticks.is_some_and(|t| t.factor_exp.is_some()) { 10.0 } else { 0.0 };
        let top = 30.0 + rows.len() as f64 * 17.0 + 10.0 + factor_room;
        Layout { w, h, left, right, top, bottom: h - 44.0, legend, rows }
    }

    /// Width of the frame.
    pub(super) fn pw(&self) -> f64 {
        self.right - self.left
    }

    /// Height of the frame.
    pub(super) fn ph(&self) -> f64 {
        self.bottom - self.top
    }

    /// Opens the `<svg>` element and writes what every plot has: the clip path of the frame,
    /// the background, the title and the legend.
    pub(super) fn header(&self, out: &mut String, plot: &Plot) {
        let (w, h, left, top, pw, ph) = (self.w, self.h, self.left, self.top, self.pw(), self.ph());
        let title = escape(&plot.title);
        let id = escape(&plot.id);
        let _ = write!(
            out,
            "<svg xmlns=\"http://www.w3.org/2000/svg\" class=\"plot\" viewBox=\"0 0 {w:.0} {h:.0}\" \
             width=\"{w:.0}\" height=\"{h:.0}\" font-family=\"{FONT}\" font-size=\"11\" role=\"img\" \
             aria-label=\"{title}\"><title>{title}</title>"
        );
        let _ = write!(
            out,
            "<defs><clipPath id=\"{id}-clip\"><rect x=\"{left:.1}\" y=\"{top:.1}\" width=\"{pw:.1}\" height=\"{ph:.1}\"/></clipPath></defs>"
        );
        let _ =
            write!(out, "<rect x=\"0\" y=\"0\" width=\"{w:.0}\" height=\"{h:.0}\" fill=\"#fff\"/>");
        let _ = write!(
            out,
            "<text x=\"{left:.1}\" y=\"20\" font-size=\"13\" font-weight=\"600\" fill=\"#1f2937\">{title}</text>"
        );
        for (row_idx, row) in self.rows.iter().enumerate() {
            let y = 30.0 + row_idx as f64 * 17.0 + 6.0;
            for &(x, idx) in row {
                let (name, color, line, marker) = self.legend[idx];
                legend_sample(out, x + 12.0, y, color, line, marker);
                let _ = write!(
                    out,
                    "<text x=\"{:.1}\" y=\"{:.1}\" fill=\"#374151\">{}</text>",
                    x + 29.0,
                    y + 4.0,
                    escape(name)
                );
            }
        }
    }

    /// An empty frame that says there is nothing to plot, and the end of the `<svg>` element.
    pub(super) fn no_data(&self, out: &mut String) {
        let (left, top, pw, ph) = (self.left, self.top, self.pw(), self.ph());
        let _ = write!(
            out,
            "<rect x=\"{left:.1}\" y=\"{top:.1}\" width=\"{pw:.1}\" height=\"{ph:.1}\" fill=\"#fafafa\" stroke=\"#9ca3af\"/>\
             <text x=\"{:.1}\" y=\"{:.1}\" text-anchor=\"middle\" fill=\"#6b7280\">no data to plot \
             (values missing, or not positive on a log axis)</text></svg>",
            left + pw / 2.0,
            top + ph / 2.0
        );
    }
}

/// Approximate width in pixels of `text` in 11 px type.
fn text_width(text: &str) -> f64 {
    text.chars().count() as f64 * CHAR_W
}

/// Characters of a tick label as drawn (`10` and the exponent for a power).
fn label_chars(label: &Label) -> usize {
    match label {
        Label::Plain(s) => s.chars().count(),
        Label::Power(e) => 2 + e.to_string().chars().count(),
    }
}

/// The markup of one legend sample (line and/or marker) centred at (x, y).
fn legend_sample(
    out: &mut String,
    x: f64,
    y: f64,
    color: &str,
    line: Option<LineStyle>,
    marker: Option<Marker>,
) {
    if let Some(style) = line {
        let dash = if style == LineStyle::Dashed { " stroke-dasharray=\"5 3\"" } else { "" };
        let _ = write!(
            out,
            "<line x1=\"{:.1}\" y1=\"{y:.1}\" x2=\"{:.1}\" y2=\"{y:.1}\" stroke=\"{color}\" stroke-width=\"1.8\"{dash}/>",
            x - 11.0,
            x + 11.0
        );
    }
    if let Some(m) = marker {
        draw::marker_markup(out, m, x, y, color);
    }
}
