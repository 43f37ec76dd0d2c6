//! The plots of the report, as [`Plot`]s: the four frequency-domain panels of a coupling
//! (Perez & Fossen 2009, the report figures), its order scan and impulse response, and the
//! smallest eigenvalue of the whole matrix.

use super::cells::subscript;
use super::{CouplingReport, with_unit};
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

/// The phase of `k` in degrees, unwrapped: the first finite value in (−180, 180], each next
/// one the branch nearest its predecessor, so that no two neighbours differ by more than 180°
/// (the line never jumps by 360° where the phase passes ±180°).
pub(super) fn phase_points(omega: &[f64], k: &[(f64, f64)]) -> Vec<(f64, f64)> {
    let mut prev: Option<f64> = None;
    omega
        .iter()
        .zip(k)
        .map(|(&w, &(re, im))| {
            let mut deg = im.atan2(re).to_degrees();
            if let (Some(p), true) = (prev, deg.is_finite()) {
                deg += 360.0 * ((p - deg) / 360.0).round();
            }
            if deg.is_finite() {
                prev = Some(deg);
            }
            (w, deg)
        })
        .collect()
}

/// The phase of `k` in degrees on the branch nearest `reference` (an unwrapped curve, by
/// ascending ω) at the nearest of its frequencies, so that the data markers sit on the model's
/// branch; the unwrapped phase of `k` alone when `reference` is empty.
pub(super) fn phase_near(
    omega: &[f64],
    k: &[(f64, f64)],
    reference: &[(f64, f64)],
) -> Vec<(f64, f64)> {
    let finite: Vec<(f64, f64)> =
        reference.iter().copied().filter(|p| p.0.is_finite() && p.1.is_finite()).collect();
    if finite.is_empty() {
        return phase_points(omega, k);
    }
    omega
        .iter()
        .zip(k)
        .map(|(&w, &(re, im))| {
            let deg = im.atan2(re).to_degrees();
            let at = finite.partition_point(|p| p.0 < w);
            let near = [at.checked_sub(1), Some(at)]
                .into_iter()
                .flatten()
                .filter_map(|j| finite.get(j))
                .min_by(|a, b| (a.0 - w).abs().total_cmp(&(b.0 - w).abs()));
            match near {
                Some(r) if deg.is_finite() => (w, deg + 360.0 * ((r.1 - deg) / 360.0).round()),
                _ => (w, deg),
            }
        })
        .collect()
}

/// Points of a curve, (x, y).
type Points = Vec<(f64, f64)>;

/// `model` split at the fitted band `lo ..= hi` (by ascending x): the part inside, and the parts
/// below and above it joined to it at its first and last points, with a line break between
/// them (empty when the model lies inside the band).
pub(super) fn split_extrapolated(model: &[(f64, f64)], lo: f64, hi: f64) -> (Points, Points) {
    let first = model.iter().position(|p| p.0 >= lo);
    let last = model.iter().rposition(|p| p.0 <= hi);
    let (Some(a), Some(b)) = (first, last) else {
        // No model point inside the band: all of it is extrapolated.
        return (Vec::new(), model.to_vec());
    };
    if a > b {
        return (Vec::new(), model.to_vec());
    }
    let mut outside = Vec::new();
    if a > 0 {
        outside.extend_from_slice(&model[..=a]);
    }
    if b + 1 < model.len() {
        if !outside.is_empty() {
            outside.push(svg::BREAK);
        }
        outside.extend_from_slice(&model[b..]);
    }
    (model[a..=b].to_vec(), outside)
}

/// The legend entry of the dashed part of the model curves.
pub(super) const EXTRAPOLATED: &str = "model outside the fitted range (extrapolated)";

fn zip_xy(x: &[f64], y: &[f64]) -> Vec<(f64, f64)> {
    x.iter().copied().zip(y.iter().copied()).collect()
}

/// `plot` with the model as a line (dashed outside the fitted band `fitted`, when given), the
/// data as circles and, when there are any, the removed points as crosses, in that order (later
/// on top).
fn with_curves(
    mut plot: Plot,
    model_name: &str,
    model: Vec<(f64, f64)>,
    fitted: Option<(f64, f64)>,
    data: Vec<(f64, f64)>,
    removed: Option<Vec<(f64, f64)>>,
) -> Plot {
    let (inside, outside) = match fitted {
        Some((lo, hi)) => split_extrapolated(&model, lo, hi),
        None => (model, Vec::new()),
    };
    plot.series.push(Series::line(model_name, C_MODEL, inside));
    if !outside.is_empty() {
        plot.series.push(Series::dashed(EXTRAPOLATED, C_MODEL, outside));
    }
    plot.series.push(Series::markers("data", C_DATA, Marker::Circle, data));
    if let Some(points) = removed {
        plot.series.push(Series::markers("removed", C_DROPPED, Marker::Cross, points));
    }
    plot
}

/// The band of frequencies fitted: the lowest and highest kept sample, rad/s.
fn fitted_band(c: &CouplingReport) -> Option<(f64, f64)> {
    let finite = c.omega.iter().copied().filter(|w| w.is_finite());
    let (lo, hi) =
        finite.fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), w| (lo.min(w), hi.max(w)));
    (lo <= hi).then_some((lo, hi))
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

    let fitted = fitted_band(c);
    let units = &c.units;
    let mag = |k: &(f64, f64)| k.0.hypot(k.1);
    let p_mag = with_curves(
        Plot::new(
            &format!("{id}-mag"),
            &format!("|K{sub}(j\u{3c9})|"),
            w_axis(),
            Axis::log(&with_unit(&format!("|K{sub}(j\u{3c9})|"), units.kernel)),
        ),
        "model K\u{302}",
        c.model_omega.iter().zip(&c.k_hat).map(|(&w, k)| (w, mag(k))).collect(),
        fitted,
        c.omega.iter().zip(&c.k_data).map(|(&w, k)| (w, mag(k))).collect(),
        removed(&|d| (d.omega, mag(&d.k))),
    );

    // The model's phase unwrapped; the markers on its branch.
    let model_phase = phase_points(&c.model_omega, &c.k_hat);
    let p_phase = with_curves(
        Plot::new(
            &format!("{id}-phase"),
            &format!("phase of K{sub}(j\u{3c9})"),
            w_axis(),
            Axis::degrees("phase (deg)"),
        ),
        "model K\u{302}",
        model_phase.clone(),
        fitted,
        phase_near(&c.omega, &c.k_data, &model_phase),
        dropped.as_ref().map(|d| {
            let (w, k): (Vec<f64>, Vec<(f64, f64)>) = d.iter().map(|d| (d.omega, d.k)).unzip();
            phase_near(&w, &k, &model_phase)
        }),
    );

    let a_inf_name = format!(
        "A\u{221e} {} = {}",
        if c.a_inf_estimated { "(estimated)" } else { "(given)" },
        match units.added_mass {
            "" => sig(c.a_inf, 4, Html),
            unit => format!("{} {unit}", sig(c.a_inf, 4, Html)),
        }
    );
    // A(ω) and B(ω) on linear axes, each with a reference line.
    let linear_panel = |suffix: &str, what: &str, symbol: &str, unit: &str, line: RefLine| {
        let mut p = Plot::new(
            &format!("{id}-{suffix}"),
            &format!("{what} {symbol}{sub}(\u{3c9})"),
            w_axis(),
            Axis::linear(&with_unit(&format!("{symbol}{sub}"), unit)),
        );
        p.ref_lines.push(line);
        p
    };
    let p_a = with_curves(
        linear_panel(
            "a",
            "added mass",
            "A",
            units.added_mass,
            RefLine::horizontal(c.a_inf, &a_inf_name, C_REF),
        ),
        "model \u{c2}",
        zip_xy(&c.model_omega, &c.a_hat),
        fitted,
        zip_xy(&c.omega, &c.added_mass),
        removed(&|d| (d.omega, d.a)),
    );
    let p_b = with_curves(
        linear_panel("b", "damping", "B", units.damping, RefLine::horizontal(0.0, "", C_ZERO)),
        "model B\u{302}",
        zip_xy(&c.model_omega, &c.b_hat),
        fitted,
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
        Axis::linear(&with_unit(&format!("K{sub}(t)"), c.units.impulse)),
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
