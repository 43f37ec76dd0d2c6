//! Small SVG plots for the HTML report: linear and logarithmic axes with readable ticks, line and
//! marker series, dashed reference lines and a legend, written as plain markup.
//!
//! Written here instead of using a plotting crate because the report needs little (a few line and
//! scatter plots), must stay self-contained (no fonts, no scripts) and must survive bad data: a
//! point that is not finite, or not positive on a log axis, is skipped and counted, it never
//! reaches the markup as `NaN`, and a plot with nothing to show says so.
//!
//! [`render`] lays the plot out ([`layout`]: title, legend rows, frame), fits the axes
//! ([`axis`]) and draws grid, labels, data and frame ([`draw`]).

mod axis;
mod draw;
mod layout;
#[cfg(test)]
mod tests;

pub(crate) use axis::Axis;
use axis::{Map, axis_ticks};
use layout::Layout;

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
    /// Whether point `p` can be placed on both axes.
    fn shows(&self, &(x, y): &(f64, f64)) -> bool {
        self.x.accepts(x) && self.y.accepts(y)
    }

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

/// A point with both coordinates NaN: a deliberate break in a line (for example where a phase
/// wraps from +180° to −180°), not a missing value.
pub(crate) const BREAK: (f64, f64) = (f64::NAN, f64::NAN);

fn is_break(p: &(f64, f64)) -> bool {
    p.0.is_nan() && p.1.is_nan()
}

/// The values the axes must cover (the points that can be shown, and the reference lines when
/// there are such points), and the number of points that cannot be shown (breaks excepted).
fn extent(plot: &Plot) -> (Vec<f64>, Vec<f64>, usize) {
    let mut xs = Vec::new();
    let mut ys = Vec::new();
    let mut n_skipped = 0usize;
    for s in &plot.series {
        for p in &s.points {
            if plot.shows(p) {
                xs.push(p.0);
                ys.push(p.1);
            } else if !is_break(p) {
                n_skipped += 1;
            }
        }
    }
    let has_data = !xs.is_empty();
    for r in &plot.ref_lines {
        let (axis, values) = if r.vertical { (&plot.x, &mut xs) } else { (&plot.y, &mut ys) };
        if has_data && axis.accepts(r.value) {
            values.push(r.value);
        }
    }
    (xs, ys, n_skipped)
}

/// Renders `plot` as an `<svg>` element.
pub(crate) fn render(plot: &Plot) -> String {
    let (xs, ys, n_skipped) = extent(plot);
    // Markers need room inside the frame; log axes already end at the decades around the data.
    let x_ticks = if xs.is_empty() { None } else { axis_ticks(&plot.x, &xs, true) };
    let y_ticks = if ys.is_empty() { None } else { axis_ticks(&plot.y, &ys, true) };
    let layout = Layout::new(plot, y_ticks.as_ref());
    let mut out = String::with_capacity(16 * 1024);
    layout.header(&mut out, plot);
    let (Some(xt), Some(yt)) = (x_ticks, y_ticks) else {
        layout.no_data(&mut out);
        return out;
    };
    let mx = Map::new(plot.x.scale, &xt, layout.left, layout.right);
    let my = Map::new(plot.y.scale, &yt, layout.bottom, layout.top);
    draw::grid(&mut out, &layout, (&xt, &mx), (&yt, &my));
    draw::labels(&mut out, plot, &layout, (&xt, &mx), (&yt, &my));
    draw::data(&mut out, plot, &layout, &mx, &my);
    draw::border(&mut out, plot, &layout, n_skipped);
    out
}
