//! Small SVG plots for the HTML report: linear and logarithmic axes with readable ticks, line and
//! marker series, dashed reference lines and a legend, written as plain markup.
//!
//! Written here instead of using a plotting crate because the report needs little (a few line and
//! scatter plots), must stay self-contained (no fonts, no scripts) and must survive bad data: a
//! point that is not finite, or not positive on a log axis, is skipped and counted, it never
//! reaches the markup as `NaN`, and a plot with nothing to show says so.

use std::fmt::Write as _;

use super::escape;

/// Font stack of the plots; the same as the page's, so text in the plots matches the text around.
const FONT: &str =
    "system-ui, -apple-system, 'Segoe UI', Roboto, 'Helvetica Neue', Arial, sans-serif";
/// Values beyond this magnitude are treated as missing: they cannot be placed on an axis sensibly.
const HUGE: f64 = 1e300;
/// Approximate advance of one character of 11 px text, used to lay out labels and legends.
const CHAR_W: f64 = 6.3;

/// How an axis maps values to positions.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Scale {
    /// Evenly spaced values.
    Linear,
    /// Evenly spaced decades; values that are not positive cannot be shown.
    Log,
}

/// One axis of a plot.
#[derive(Clone, Debug)]
pub(crate) struct Axis {
    /// Label with units, e.g. "ω (rad/s)".
    pub(crate) label: String,
    /// Linear or logarithmic.
    pub(crate) scale: Scale,
    /// Fixed limits instead of limits fitted to the data.
    pub(crate) fixed: Option<(f64, f64)>,
    /// Which tick steps are allowed.
    pub(crate) steps: Steps,
}

/// The tick steps a linear axis may use.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Steps {
    /// 1, 2 or 5 times a power of ten.
    Decimal,
    /// Whole numbers only (orders).
    Integer,
    /// Angles in degrees: multiples of 15, 30, 45, 90 or 180 when the range is wide.
    Degrees,
}

impl Axis {
    /// A linear axis with limits fitted to the data.
    pub(crate) fn linear(label: &str) -> Self {
        Axis { label: label.to_owned(), scale: Scale::Linear, fixed: None, steps: Steps::Decimal }
    }

    /// A linear axis of angles in degrees.
    pub(crate) fn degrees(label: &str) -> Self {
        Axis { steps: Steps::Degrees, ..Axis::linear(label) }
    }

    /// A logarithmic axis with limits at the decades around the data.
    pub(crate) fn log(label: &str) -> Self {
        Axis { label: label.to_owned(), scale: Scale::Log, fixed: None, steps: Steps::Decimal }
    }

    /// The same axis with fixed limits.
    pub(crate) fn with_range(mut self, lo: f64, hi: f64) -> Self {
        self.fixed = Some((lo, hi));
        self
    }

    /// The same axis with integer ticks only.
    pub(crate) fn with_integer_ticks(mut self) -> Self {
        self.steps = Steps::Integer;
        self
    }

    /// Whether `v` can be placed on this axis.
    fn accepts(&self, v: f64) -> bool {
        v.is_finite() && v.abs() < HUGE && (self.scale == Scale::Linear || v > 0.0)
    }
}

/// How a series joins its points.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum LineStyle {
    /// A solid line.
    Solid,
    /// A dashed line.
    Dashed,
}

/// How a series marks its points.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Marker {
    /// An open circle (data points).
    Circle,
    /// A filled dot.
    Dot,
    /// A diagonal cross (removed points).
    Cross,
}

/// A named set of points drawn as a line, markers or both.
#[derive(Clone, Debug)]
pub(crate) struct Series {
    /// Legend text; empty for no legend entry.
    pub(crate) name: String,
    /// CSS colour.
    pub(crate) color: &'static str,
    /// Line joining consecutive valid points; a point that cannot be shown breaks the line.
    pub(crate) line: Option<LineStyle>,
    /// Marker at each valid point.
    pub(crate) marker: Option<Marker>,
    /// (x, y) in data units; [`BREAK`] breaks the line without counting as a missing point.
    pub(crate) points: Vec<(f64, f64)>,
}

impl Series {
    /// A solid line.
    pub(crate) fn line(name: &str, color: &'static str, points: Vec<(f64, f64)>) -> Self {
        Series { name: name.to_owned(), color, line: Some(LineStyle::Solid), marker: None, points }
    }

    /// A dashed line.
    pub(crate) fn dashed(name: &str, color: &'static str, points: Vec<(f64, f64)>) -> Self {
        Series { name: name.to_owned(), color, line: Some(LineStyle::Dashed), marker: None, points }
    }

    /// Markers only.
    pub(crate) fn markers(
        name: &str,
        color: &'static str,
        marker: Marker,
        points: Vec<(f64, f64)>,
    ) -> Self {
        Series { name: name.to_owned(), color, line: None, marker: Some(marker), points }
    }

    /// The same series with markers added.
    pub(crate) fn with_marker(mut self, marker: Marker) -> Self {
        self.marker = Some(marker);
        self
    }
}

/// A dashed line across the whole plot at a fixed value.
#[derive(Clone, Debug)]
pub(crate) struct RefLine {
    /// The value: y for a horizontal line, x for a vertical one.
    pub(crate) value: f64,
    /// Legend text; empty for no legend entry.
    pub(crate) name: String,
    /// CSS colour.
    pub(crate) color: &'static str,
    /// Vertical (at an x value) instead of horizontal.
    pub(crate) vertical: bool,
}

impl RefLine {
    /// A horizontal line at `y`.
    pub(crate) fn horizontal(y: f64, name: &str, color: &'static str) -> Self {
        RefLine { value: y, name: name.to_owned(), color, vertical: false }
    }

    /// A vertical line at `x`.
    pub(crate) fn vertical(x: f64, name: &str, color: &'static str) -> Self {
        RefLine { value: x, name: name.to_owned(), color, vertical: true }
    }
}

/// A complete plot.
#[derive(Clone, Debug)]
pub(crate) struct Plot {
    /// Identifier unique in the page (used for the clip path).
    pub(crate) id: String,
    /// Title drawn above the plot.
    pub(crate) title: String,
    /// Horizontal axis.
    pub(crate) x: Axis,
    /// Vertical axis.
    pub(crate) y: Axis,
    /// Data, drawn in order (later on top).
    pub(crate) series: Vec<Series>,
    /// Reference lines, drawn below the data.
    pub(crate) ref_lines: Vec<RefLine>,
    /// Size in CSS pixels.
    pub(crate) width: f64,
    /// Size in CSS pixels.
    pub(crate) height: f64,
}

impl Plot {
    /// An empty plot of the report's standard panel size.
    pub(crate) fn new(id: &str, title: &str, x: Axis, y: Axis) -> Self {
        Plot {
            id: id.to_owned(),
            title: title.to_owned(),
            x,
            y,
            series: Vec::new(),
            ref_lines: Vec::new(),
            width: 600.0,
            height: 380.0,
        }
    }
}

/// A tick label: a plain number or a power of ten.
#[derive(Clone, Debug, PartialEq, Eq)]
pub(crate) enum Label {
    /// Text as written.
    Plain(String),
    /// 10 to this power, written with a superscript.
    Power(i32),
}

/// The limits and ticks of one axis.
#[derive(Clone, Debug)]
pub(crate) struct Ticks {
    /// Lower limit in data units.
    pub(crate) lo: f64,
    /// Upper limit in data units.
    pub(crate) hi: f64,
    /// Labelled ticks, in data units.
    pub(crate) major: Vec<(f64, Label)>,
    /// Unlabelled ticks (grid only), in data units.
    pub(crate) minor: Vec<f64>,
    /// Common factor 10^e taken out of linear labels, shown once next to the axis.
    pub(crate) factor_exp: Option<i32>,
}

/// Ticks of a log axis covering `[lo, hi]` (both positive): limits at the decades around the
/// data, a label at each decade (every second, fifth, ... decade when there are many) and grid
/// lines at 2..9 times each decade when there are few.
pub(crate) fn log_ticks(lo: f64, hi: f64) -> Ticks {
    let mut e_lo = lo.log10().floor() as i32;
    let mut e_hi = hi.log10().ceil() as i32;
    if e_hi <= e_lo {
        e_lo -= 1;
        e_hi += 1;
    }
    let n_decades = e_hi - e_lo;
    let step = (n_decades + 7) / 8;
    let mut major = Vec::new();
    let mut e = e_lo;
    while e <= e_hi {
        major.push((10f64.powi(e), Label::Power(e)));
        e += step;
    }
    let mut minor = Vec::new();
    if n_decades <= 6 {
        for e in e_lo..e_hi {
            for m in 2..10 {
                minor.push(f64::from(m) * 10f64.powi(e));
            }
        }
    }
    Ticks { lo: 10f64.powi(e_lo), hi: 10f64.powi(e_hi), major, minor, factor_exp: None }
}

/// A "nice" step (1, 2 or 5 times a power of ten) close to `raw`.
fn nice_step(raw: f64) -> f64 {
    let mag = 10f64.powf(raw.log10().floor());
    let f = raw / mag;
    let nice = if f < 1.5 {
        1.0
    } else if f < 3.0 {
        2.0
    } else if f < 7.0 {
        5.0
    } else {
        10.0
    };
    nice * mag
}

/// Ticks of a linear axis covering `[lo, hi]`; `pad` widens the limits by a few percent so
/// that markers at the extremes are not cut by the frame.
pub(crate) fn linear_ticks(lo: f64, hi: f64, pad: bool, steps: Steps) -> Ticks {
    let (mut lo, mut hi) = (lo, hi);
    let scale = lo.abs().max(hi.abs());
    if hi - lo <= 1e-12 * scale || hi - lo <= f64::MIN_POSITIVE {
        // A single value (or all equal): centre it in a range of sensible size.
        let half = if scale > 0.0 { 0.1 * scale } else { 1.0 };
        lo -= half;
        hi += half;
    } else if pad {
        let p = 0.04 * (hi - lo);
        lo -= p;
        hi += p;
    }
    let raw = (hi - lo) / 5.0;
    let mut step = nice_step(raw);
    match steps {
        Steps::Decimal => {}
        Steps::Integer => step = step.max(1.0).round(),
        Steps::Degrees if raw > 10.0 => {
            step = [15.0, 30.0, 45.0, 90.0, 180.0]
                .into_iter()
                .find(|&s| s >= 0.9 * raw)
                .unwrap_or_else(|| 180.0 * (raw / 180.0).ceil());
        }
        Steps::Degrees => {}
    }
    let first = (lo / step).ceil() as i64;
    let last = (hi / step).floor() as i64;
    let values: Vec<f64> = (first..=last)
        .map(|k| k as f64 * step)
        .map(|v| if v.abs() < 1e-9 * step { 0.0 } else { v })
        .collect();
    let max_abs = values.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    let e = if max_abs > 0.0 { max_abs.log10().floor() as i32 } else { 0 };
    let (factor_exp, div) =
        if !(-3..5).contains(&e) { (Some(e), 10f64.powi(e)) } else { (None, 1.0) };
    let decimals = (-((step / div).log10() + 1e-9).floor()).clamp(0.0, 12.0) as usize;
    let major = values
        .iter()
        .map(|&v| {
            let text = format!("{:.*}", decimals, v / div);
            let text = if text.trim_start_matches(['-', '0', '.']).is_empty() {
                // "-0.00" and friends: a tick at zero.
                format!("{:.*}", decimals, 0.0)
            } else {
                text
            };
            (v, Label::Plain(text.replace('-', "\u{2212}")))
        })
        .collect();
    Ticks { lo, hi, major, minor: Vec::new(), factor_exp }
}

/// Limits and ticks of `axis` for the given values (already filtered by [`Axis::accepts`]).
fn axis_ticks(axis: &Axis, values: &[f64], pad: bool) -> Option<Ticks> {
    let (lo, hi) = match axis.fixed {
        Some((lo, hi)) if axis.accepts(lo) && axis.accepts(hi) && lo < hi => (lo, hi),
        _ => {
            if values.is_empty() {
                return None;
            }
            values
                .iter()
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &v| (a.min(v), b.max(v)))
        }
    };
    Some(match axis.scale {
        Scale::Log => log_ticks(lo, hi),
        Scale::Linear => {
            let mut t = linear_ticks(lo, hi, pad && axis.fixed.is_none(), axis.steps);
            if axis.fixed.is_some() {
                (t.lo, t.hi) = (lo, hi);
            }
            t
        }
    })
}

/// Maps data values of one axis to pixels.
struct Map {
    log: bool,
    lo: f64,
    hi: f64,
    p0: f64,
    p1: f64,
}

impl Map {
    fn new(scale: Scale, ticks: &Ticks, p0: f64, p1: f64) -> Self {
        let log = scale == Scale::Log;
        let (lo, hi) =
            if log { (ticks.lo.log10(), ticks.hi.log10()) } else { (ticks.lo, ticks.hi) };
        Map { log, lo, hi, p0, p1 }
    }

    fn px(&self, v: f64) -> f64 {
        let t = if self.log { v.log10() } else { v };
        let p = self.p0 + (t - self.lo) / (self.hi - self.lo) * (self.p1 - self.p0);
        // Keep far-away points finite and bounded; the clip path hides them.
        if p.is_finite() { p.clamp(-1e5, 1e5) } else { self.p0 }
    }

    fn inside(&self, v: f64) -> bool {
        let t = if self.log { v.log10() } else { v };
        let tol = 1e-9 * (self.hi - self.lo).abs();
        t >= self.lo - tol && t <= self.hi + tol
    }
}

/// Approximate width in pixels of `text` in 11 px type.
fn text_width(text: &str) -> f64 {
    text.chars().count() as f64 * CHAR_W
}

fn label_chars(label: &Label) -> usize {
    match label {
        Label::Plain(s) => s.chars().count(),
        Label::Power(e) => 2 + e.to_string().chars().count(),
    }
}

fn label_markup(label: &Label) -> String {
    match label {
        Label::Plain(s) => escape(s),
        Label::Power(e) => {
            let exp = e.to_string().replace('-', "\u{2212}");
            format!("10<tspan dy=\"-5\" font-size=\"8.5\">{exp}</tspan>")
        }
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
        marker_markup(out, m, x, y, color);
    }
}

fn marker_markup(out: &mut String, marker: Marker, x: f64, y: f64, color: &str) {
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

/// A point with both coordinates NaN: a deliberate break in a line (for example where a phase
/// wraps from +180° to −180°), not a missing value.
pub(crate) const BREAK: (f64, f64) = (f64::NAN, f64::NAN);

fn is_break(p: &(f64, f64)) -> bool {
    p.0.is_nan() && p.1.is_nan()
}

/// Renders `plot` as an `<svg>` element.
pub(crate) fn render(plot: &Plot) -> String {
    let (x_axis, y_axis) = (&plot.x, &plot.y);
    let valid = |&(x, y): &(f64, f64)| x_axis.accepts(x) && y_axis.accepts(y);
    let mut xs = Vec::new();
    let mut ys = Vec::new();
    let mut n_skipped = 0usize;
    for s in &plot.series {
        for p in &s.points {
            if valid(p) {
                xs.push(p.0);
                ys.push(p.1);
            } else if !is_break(p) {
                n_skipped += 1;
            }
        }
    }
    let has_data = !xs.is_empty();
    for r in &plot.ref_lines {
        let (axis, values) = if r.vertical { (x_axis, &mut xs) } else { (y_axis, &mut ys) };
        if has_data && axis.accepts(r.value) {
            values.push(r.value);
        }
    }
    // Markers need room inside the frame; log axes already end at the decades around the data.
    let x_ticks = if has_data { axis_ticks(x_axis, &xs, true) } else { None };
    let y_ticks = if has_data { axis_ticks(y_axis, &ys, true) } else { None };

    // Header: title on the first row, legend rows below.
    let (w, h) = (plot.width, plot.height);
    let legend: Vec<(&str, &str, Option<LineStyle>, Option<Marker>)> = plot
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
    let y_label_chars = y_ticks
        .as_ref()
        .map(|t| t.major.iter().map(|(_, l)| label_chars(l)).max().unwrap_or(1))
        .unwrap_or(1);
    let left = (30.0 + y_label_chars as f64 * CHAR_W).max(58.0);
    let right = w - 16.0;
    let mut legend_rows: Vec<Vec<(f64, usize)>> = vec![Vec::new()];
    let mut cursor = left;
    for (idx, (name, ..)) in legend.iter().enumerate() {
        let item_w = 30.0 + text_width(name) + 14.0;
        if cursor + item_w > right && cursor > left {
            legend_rows.push(Vec::new());
            cursor = left;
        }
        legend_rows.last_mut().expect("at least one row").push((cursor, idx));
        cursor += item_w;
    }
    let n_rows = if legend.is_empty() { 0 } else { legend_rows.len() };
    // Room for the "×10^e" factor between the legend and the frame.
    let factor_room =
        if y_ticks.as_ref().is_some_and(|t| t.factor_exp.is_some()) { 10.0 } else { 0.0 };
    let top = 30.0 + n_rows as f64 * 17.0 + 10.0 + factor_room;
    let bottom = h - 44.0;
    let (pw, ph) = (right - left, bottom - top);

    let mut out = String::with_capacity(16 * 1024);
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
    let _ = write!(out, "<rect x=\"0\" y=\"0\" width=\"{w:.0}\" height=\"{h:.0}\" fill=\"#fff\"/>");
    let _ = write!(
        out,
        "<text x=\"{left:.1}\" y=\"20\" font-size=\"13\" font-weight=\"600\" fill=\"#1f2937\">{title}</text>"
    );
    for (row_idx, row) in legend_rows.iter().enumerate().take(n_rows) {
        let y = 30.0 + row_idx as f64 * 17.0 + 6.0;
        for &(x, idx) in row {
            let (name, color, line, marker) = legend[idx];
            legend_sample(&mut out, x + 12.0, y, color, line, marker);
            let _ = write!(
                out,
                "<text x=\"{:.1}\" y=\"{:.1}\" fill=\"#374151\">{}</text>",
                x + 29.0,
                y + 4.0,
                escape(name)
            );
        }
    }

    let (Some(xt), Some(yt)) = (x_ticks, y_ticks) else {
        let _ = write!(
            out,
            "<rect x=\"{left:.1}\" y=\"{top:.1}\" width=\"{pw:.1}\" height=\"{ph:.1}\" fill=\"#fafafa\" stroke=\"#9ca3af\"/>\
             <text x=\"{:.1}\" y=\"{:.1}\" text-anchor=\"middle\" fill=\"#6b7280\">no data to plot \
             (values missing, or not positive on a log axis)</text></svg>",
            left + pw / 2.0,
            top + ph / 2.0
        );
        return out;
    };
    let mx = Map::new(x_axis.scale, &xt, left, right);
    let my = Map::new(y_axis.scale, &yt, bottom, top);

    // Grid.
    let _ = write!(out, "<g stroke-width=\"1\" fill=\"none\">");
    for &v in &xt.minor {
        if mx.inside(v) {
            let x = mx.px(v);
            let _ = write!(
                out,
                "<line x1=\"{x:.1}\" y1=\"{top:.1}\" x2=\"{x:.1}\" y2=\"{bottom:.1}\" stroke=\"#f1f2f4\"/>"
            );
        }
    }
    for &v in &yt.minor {
        if my.inside(v) {
            let y = my.px(v);
            let _ = write!(
                out,
                "<line x1=\"{left:.1}\" y1=\"{y:.1}\" x2=\"{right:.1}\" y2=\"{y:.1}\" stroke=\"#f1f2f4\"/>"
            );
        }
    }
    for (v, _) in &xt.major {
        if mx.inside(*v) {
            let x = mx.px(*v);
            let _ = write!(
                out,
                "<line x1=\"{x:.1}\" y1=\"{top:.1}\" x2=\"{x:.1}\" y2=\"{bottom:.1}\" stroke=\"#e3e5e8\"/>"
            );
        }
    }
    for (v, _) in &yt.major {
        if my.inside(*v) {
            let y = my.px(*v);
            let _ = write!(
                out,
                "<line x1=\"{left:.1}\" y1=\"{y:.1}\" x2=\"{right:.1}\" y2=\"{y:.1}\" stroke=\"#e3e5e8\"/>"
            );
        }
    }
    let _ = write!(out, "</g>");

    // Tick labels and axis labels.
    let _ = write!(out, "<g fill=\"#374151\">");
    for (v, label) in &xt.major {
        if mx.inside(*v) {
            let _ = write!(
                out,
                "<text x=\"{:.1}\" y=\"{:.1}\" text-anchor=\"middle\">{}</text>",
                mx.px(*v),
                bottom + 16.0,
                label_markup(label)
            );
        }
    }
    for (v, label) in &yt.major {
        if my.inside(*v) {
            let _ = write!(
                out,
                "<text x=\"{:.1}\" y=\"{:.1}\" text-anchor=\"end\">{}</text>",
                left - 6.0,
                my.px(*v) + 4.0,
                label_markup(label)
            );
        }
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
        left + pw / 2.0,
        h - 8.0,
        escape(&x_axis.label)
    );
    let (lx, ly) = (14.0, top + ph / 2.0);
    let _ = write!(
        out,
        "<text x=\"{lx:.1}\" y=\"{ly:.1}\" text-anchor=\"middle\" font-size=\"12\" fill=\"#111827\" \
         transform=\"rotate(-90 {lx:.1} {ly:.1})\">{}</text>",
        escape(&y_axis.label)
    );
    let _ = write!(out, "</g>");

    // Reference lines, then data, clipped to the frame.
    let _ = write!(out, "<g clip-path=\"url(#{id}-clip)\" fill=\"none\">");
    for r in &plot.ref_lines {
        let (axis, map) = if r.vertical { (x_axis, &mx) } else { (y_axis, &my) };
        if !axis.accepts(r.value) || !map.inside(r.value) {
            continue;
        }
        let p = map.px(r.value);
        let (x1, y1, x2, y2) = if r.vertical { (p, top, p, bottom) } else { (left, p, right, p) };
        let _ = write!(
            out,
            "<line x1=\"{x1:.1}\" y1=\"{y1:.1}\" x2=\"{x2:.1}\" y2=\"{y2:.1}\" stroke=\"{}\" \
             stroke-width=\"1.4\" stroke-dasharray=\"6 4\"/>",
            r.color
        );
    }
    for s in &plot.series {
        if let Some(style) = s.line {
            let dash = if style == LineStyle::Dashed { " stroke-dasharray=\"7 4\"" } else { "" };
            let mut segments: Vec<Vec<(f64, f64)>> = vec![Vec::new()];
            for p in &s.points {
                if valid(p) {
                    segments
                        .last_mut()
                        .expect("at least one segment")
                        .push((mx.px(p.0), my.px(p.1)));
                } else if !segments.last().expect("at least one segment").is_empty() {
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
    }
    let _ = write!(out, "</g>");
    for s in &plot.series {
        if let Some(m) = s.marker {
            let _ = write!(out, "<g>");
            for p in s.points.iter().filter(|p| valid(p) && mx.inside(p.0) && my.inside(p.1)) {
                marker_markup(&mut out, m, mx.px(p.0), my.px(p.1), s.color);
            }
            let _ = write!(out, "</g>");
        }
    }

    let _ = write!(
        out,
        "<rect x=\"{left:.1}\" y=\"{top:.1}\" width=\"{pw:.1}\" height=\"{ph:.1}\" fill=\"none\" stroke=\"#9ca3af\"/>"
    );
    if n_skipped > 0 {
        let what = if x_axis.scale == Scale::Log || y_axis.scale == Scale::Log {
            "missing or not positive"
        } else {
            "missing"
        };
        let _ = write!(
            out,
            "<text x=\"{:.1}\" y=\"{:.1}\" text-anchor=\"end\" font-size=\"10\" fill=\"#b45309\">\
             {n_skipped} point{} {what}, not shown</text>",
            right - 4.0,
            bottom - 5.0,
            if n_skipped == 1 { "" } else { "s" }
        );
    }
    out.push_str("</svg>");
    out
}
