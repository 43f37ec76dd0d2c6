//! The small pieces of text the report's tables and headers share: R² values and their
//! classes, the verdicts of a model, A∞ and its source, and coupling subscripts.

use super::CouplingReport;
use crate::render::fmt::{Style::Html, sig, typographic_minus};

/// An R² value to 4 decimals (to 3 significant digits when it is hugely negative).
pub(super) fn fmt_r2(v: f64) -> String {
    if !v.is_finite() {
        "n/a".to_owned()
    } else if v.abs() >= 1e4 {
        sig(v, 3, Html)
    } else {
        typographic_minus(&format!("{v:.4}"))
    }
}

/// CSS class of an R² value: at least the threshold, at least 0.95, or worse.
fn r2_class(v: f64, threshold: f64) -> &'static str {
    if v >= threshold {
        "good"
    } else if v >= 0.95 {
        "fair"
    } else {
        "poor"
    }
}

/// CSS class of a passivity verdict; `None` when not checked.
pub(super) fn passive_class(p: Option<bool>) -> &'static str {
    match p {
        Some(true) => "good",
        Some(false) => "poor",
        None => "muted",
    }
}

/// The verdicts of one model, each as (CSS class, text): R² of the added mass and of the
/// damping, stability, passivity. Shared by the summary row, the coupling's header and the
/// rows of its order scan.
pub(super) struct Verdicts([(&'static str, String); 4]);

impl Verdicts {
    /// The verdicts of a model with these R², stability and passivity (`None`: not checked),
    /// the R² classes against `threshold`.
    pub(super) fn new(
        r2_a: f64,
        r2_b: f64,
        stable: bool,
        passive: Option<bool>,
        threshold: f64,
    ) -> Self {
        let passive_text = match passive {
            Some(true) => "yes",
            Some(false) => "no",
            None => "not checked",
        };
        Verdicts([
            (r2_class(r2_a, threshold), fmt_r2(r2_a)),
            (r2_class(r2_b, threshold), fmt_r2(r2_b)),
            (if stable { "good" } else { "poor" }, if stable { "yes" } else { "no" }.to_owned()),
            (passive_class(passive), passive_text.to_owned()),
        ])
    }

    /// The verdicts of the selected model of `c`.
    pub(super) fn of(c: &CouplingReport, threshold: f64) -> Self {
        Verdicts::new(c.r2_a, c.r2_b, c.stable, c.passive, threshold)
    }

    /// R²_A, R²_B, stable and passive, each as `<tag class="...">text</tag>`.
    pub(super) fn cells(&self, tag: &str) -> [String; 4] {
        self.0.clone().map(|(class, text)| format!("<{tag} class=\"{class}\">{text}</{tag}>"))
    }
}

/// A∞ of `c` to 4 significant digits with its unit, and where it came from (`given` or
/// `estimated`).
pub(super) fn a_inf_text(c: &CouplingReport) -> (String, &'static str) {
    let value = sig(c.a_inf, 4, Html);
    let value = match c.units.added_mass {
        "" => value,
        unit => format!("{value}\u{a0}{unit}"),
    };
    (value, if c.a_inf_estimated { "estimated" } else { "given" })
}

/// Subscript digits of a coupling, "₃₅" (or "₁₂,₃" when an index has two digits).
pub(super) fn subscript(i: usize, k: usize) -> String {
    let sub = |n: usize| -> String {
        n.to_string()
            .chars()
            .map(|c| char::from_u32(0x2080 + (c as u32 - '0' as u32)).unwrap_or(c))
            .collect()
    };
    if i < 10 && k < 10 {
        format!("{}{}", sub(i), sub(k))
    } else {
        format!("{},{}", sub(i), sub(k))
    }
}

/// A frequency band `a–b rad/s`, the ends to 3 significant digits.
pub(super) fn band(a: f64, b: f64) -> String {
    format!("{}\u{2013}{} rad/s", sig(a, 3, Html), sig(b, 3, Html))
}
