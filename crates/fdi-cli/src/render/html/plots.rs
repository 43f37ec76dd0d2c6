//! The plots of the report, as [`Plot`]s: the four frequency-domain panels of a coupling
//! (Perez & Fossen 2009, the report figures), its order scan and impulse response, and the
//! smallest eigenvalue of the whole matrix.

use super::CouplingReport;
use super::cells::subscript;
use crate::render::fmt::{Style::Html, sig};
use crate::render::svg::{self, Axis, Marker, Plot, RefLine, Series};

// Colours of the plots (colour-blind-safe pairs: blue data, vermilion model).
const C_DATA: &str = "#1f5fbf";
const C_MODEL: &str = "#d1492e";
const C_DROPPED: &str = "#8e44ad";
const C_REF: &str = "#6b7280";
const C_R2B: &str = "#0f8a5f";
/// Colour of the zero line of the damping and impulse-response panels.
const C_ZERO: &str = "#c7cbd1";

/// Phase in degrees in (−180, 180], with line breaks where consecutive values wrap.
pub(super) fn phase_points(omega: &[f64], k: &[(f64, f64)]) -> Vec<(f64, f64)> {
    let mut out = Vec::with_capacity(omega.len());
    let mut prev: Option<f64> = None;
    for (&w, &(re, im)) in omega.iter().zip(k) {
        let deg = im.atan2(re).to_degrees();
        if let (Some(p), true) = (prev, deg.is_finite())
            && (deg - p).abs() > 180.0
        {
            out.push(svg::BREAK);
        }
        if deg.is_finite() {
            prev = Some(deg);
        }
        out.push((w, deg));
    }
    out
}

fn zip_xy(x: &[f64], y: &[f64]) -> Vec<(f64, f64)> {
    x.iter().copied().zip(y.iter().copied()).collect()
}

/// `plot` with the model as a line, the data as circles and, when there are any, the removed
/// points as crosses, in that order (later on top).
fn with_curves(
    mut plot: Plot,
    model_name: &str,
    model: Vec<(f64, f64)>,
    data: Vec<(f64, f64)>,
    removed: Option<Vec<(f64, f64)>>,
) -> Plot {
    plot.series.push(Series::line(model_name, C_MODEL, model));
    plot.series.push(Series::markers("data", C_DATA, Marker::Circle, data));
    if let Some(points) = removed {
        plot.series.push(Series::markers("removed", C_DROPPED, Marker::Cross, points));
    }
    plot
}

/// One entry of [`CouplingReport::order_scan`]: (order, R²_A, R²_B, stable, passive).
type ScanRow = (usize, f64, f64, bool, Option<bool>);

/// A point removed before the fit.
struct Removed {
    /// Frequency, rad/s.
    omega: f64,
    /// Added mass.
    a: f64,
    /// Damping.
    b: f64,
    /// K(jω) = B + jω(A − A∞) (10), (re, im).
    k: (f64, f64),
}

/// The four frequency-domain panels of one coupling: |K(jω)|, its phase, A(ω) with the A∞
/// line and B(ω).
pub(super) fn frequency_panels(c: &CouplingReport, id: &str) -> [Plot; 4] {
    let sub = subscript(c.i, c.k);
    let w_axis = || Axis::log("\u{3c9} (rad/s)");
    let dropped: Option<Vec<Removed>> = (!c.dropped.is_empty()).then(|| {
        c.dropped
            .iter()
            .map(|&(omega, a, b, _)| Removed { omega, a, b, k: (b, omega * (a - c.a_inf)) })
            .collect()
    });
    let removed = |point: &dyn Fn(&Removed) -> (f64, f64)| {
        dropped.as_ref().map(|d| d.iter().map(point).collect::<Vec<_>>())
    };

    let mag = |k: &(f64, f64)| k.0.hypot(k.1);
    let p_mag = with_curves(
        Plot::new(
            &format!("{id}-mag"),
            &format!("|K{sub}(j\u{3c9})|"),
            w_axis(),
            Axis::log(&format!("|K{sub}(j\u{3c9})|")),
        ),
        "model K\u{302}",
        c.model_omega.iter().zip(&c.k_hat).map(|(&w, k)| (w, mag(k))).collect(),
        c.omega.iter().zip(&c.k_data).map(|(&w, k)| (w, mag(k))).collect(),
        removed(&|d| (d.omega, mag(&d.k))),
    );

    // Markers need no line breaks: the wrap points are left out.
    let phase_markers = |omega: &[f64], k: &[(f64, f64)]| -> Vec<(f64, f64)> {
        phase_points(omega, k).into_iter().filter(|p| !p.0.is_nan()).collect()
    };
    let p_phase = with_curves(
        Plot::new(
            &format!("{id}-phase"),
            &format!("phase of K{sub}(j\u{3c9})"),
            w_axis(),
            Axis::degrees("phase (deg)"),
        ),
        "model K\u{302}",
        phase_points(&c.model_omega, &c.k_hat),
        phase_markers(&c.omega, &c.k_data),
        dropped.as_ref().map(|d| {
            let (w, k): (Vec<f64>, Vec<(f64, f64)>) = d.iter().map(|d| (d.omega, d.k)).unzip();
            phase_markers(&w, &k)
        }),
    );

    let a_inf_name = format!(
        "A\u{221e} {} = {}",
        if c.a_inf_estimated { "(estimated)" } else { "(given)" },
        sig(c.a_inf, 4, Html)
    );
    // A(ω) and B(ω) on linear axes, each with a reference line.
    let linear_panel = |suffix: &str, what: &str, symbol: &str, line: RefLine| {
        let mut p = Plot::new(
            &format!("{id}-{suffix}"),
            &format!("{what} {symbol}{sub}(\u{3c9})"),
            w_axis(),
            Axis::linear(&format!("{symbol}{sub}")),
        );
        p.ref_lines.push(line);
        p
    };
    let p_a = with_curves(
        linear_panel("a", "added mass", "A", RefLine::horizontal(c.a_inf, &a_inf_name, C_REF)),
        "model \u{c2}",
        zip_xy(&c.model_omega, &c.a_hat),
        zip_xy(&c.omega, &c.added_mass),
        removed(&|d| (d.omega, d.a)),
    );
    let p_b = with_curves(
        linear_panel("b", "damping", "B", RefLine::horizontal(0.0, "", C_ZERO)),
        "model B\u{302}",
        zip_xy(&c.model_omega, &c.b_hat),
        zip_xy(&c.omega, &c.damping),
        removed(&|d| (d.omega, d.b)),
    );
    [p_mag, p_phase, p_a, p_b]
}

/// R²_A and R²_B against the order, with the threshold and the selected order.
pub(super) fn order_scan_plot(c: &CouplingReport, id: &str, threshold: f64) -> Plot {
    let finite_min = c
        .order_scan
        .iter()
        .flat_map(|&(_, a, b, ..)| [a, b])
        .filter(|v| v.is_finite())
        .fold(f64::INFINITY, f64::min);
    // Bad fits can have R² far below zero; show [max(min R², 0), 1] and pin lower values at the
    // bottom edge (the table next to the plot has the exact numbers).
    let low = finite_min.min(threshold - 0.01);
    let lo = if low.is_finite() { (low - 0.05 * (1.0 - low)).clamp(0.0, 0.98) } else { 0.0 };
    let hi = 1.0 + 0.04 * (1.0 - lo);
    let pin = |v: f64| if v.is_finite() { v.clamp(lo, 1.0) } else { v };
    let orders: Vec<f64> = c.order_scan.iter().map(|s| s.0 as f64).collect();
    let (o_lo, o_hi) =
        orders.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &o| (a.min(o), b.max(o)));
    let mut x = Axis::linear("order n").with_integer_ticks();
    if o_lo.is_finite() {
        x = x.with_range(o_lo - 0.5, o_hi.max(o_lo + 1.0) + 0.5);
    }
    let mut p = Plot::new(
        &format!("{id}-scan"),
        "R\u{b2} of the reconstruction against the order",
        x,
        Axis::linear("R\u{b2}").with_range(lo, hi),
    );
    p.width = 440.0;
    p.height = 300.0;
    p.ref_lines.push(RefLine::horizontal(
        threshold,
        &format!("threshold {}", sig(threshold, 3, Html)),
        C_REF,
    ));
    p.ref_lines.push(RefLine::vertical(c.order as f64, "selected order", "#c58b00"));
    let r2_a: fn(&ScanRow) -> f64 = |s| s.1;
    let r2_b: fn(&ScanRow) -> f64 = |s| s.2;
    for (name, color, r2, marker) in
        [("R\u{b2}_A", C_DATA, r2_a, Marker::Dot), ("R\u{b2}_B", C_R2B, r2_b, Marker::Circle)]
    {
        let points = c.order_scan.iter().map(|s| (s.0 as f64, pin(r2(s)))).collect();
        p.series.push(Series::line(name, color, points).with_marker(marker));
    }
    p
}

/// The model's impulse response against K(t) from the damping by (9).
pub(super) fn impulse_plot(c: &CouplingReport, id: &str) -> Plot {
    let sub = subscript(c.i, c.k);
    let mut p = Plot::new(
        &format!("{id}-kt"),
        &format!("impulse response K{sub}(t)"),
        Axis::linear("t (s)"),
        Axis::linear(&format!("K{sub}(t)")),
    );
    p.width = 700.0;
    p.ref_lines.push(RefLine::horizontal(0.0, "", C_ZERO));
    p.series.push(Series::line(
        "K(t) from B(\u{3c9}), eq. (9)",
        C_DATA,
        zip_xy(&c.time, &c.k_t_data),
    ));
    p.series.push(Series::dashed("model impulse response", C_MODEL, zip_xy(&c.time, &c.k_t_model)));
    p
}

/// The smallest eigenvalue of the Hermitian part of the model's K(jω) matrix against ω.
pub(super) fn mimo_plot(values: &[(f64, f64)]) -> Plot {
    let mut p = Plot::new(
        "mimo",
        "smallest eigenvalue of the Hermitian part of K\u{302}(j\u{3c9})",
        Axis::log("\u{3c9} (rad/s)"),
        Axis::linear("\u{3bb}_min"),
    );
    p.width = 700.0;
    p.ref_lines.push(RefLine::horizontal(0.0, "zero", C_REF));
    p.series.push(Series::line(
        "\u{3bb}_min(\u{bd}(K\u{302} + K\u{302}\u{1d34}))",
        C_MODEL,
        values.to_vec(),
    ));
    p
}
