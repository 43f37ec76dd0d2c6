//! The axes of a plot: linear and logarithmic scales, fixed or fitted limits, readable ticks
//! (decades on a log axis; 1, 2 or 5 times a power of ten, whole numbers or angle steps on a
//! linear one, with a common factor 10^e taken out of large or small labels), and the map from
//! data units to pixels.

use crate::render::fmt::typographic_minus;

/// Values beyond this magnitude are treated as missing: they cannot be placed on an axis sensibly.
const HUGE: f64 = 1e300;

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
    pub(super) fn accepts(&self, v: f64) -> bool {
        v.is_finite() && v.abs() < HUGE && (self.scale == Scale::Linear || v > 0.0)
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
            (v, Label::Plain(typographic_minus(&text)))
        })
        .collect();
    Ticks { lo, hi, major, minor: Vec::new(), factor_exp }
}

/// Limits and ticks of `axis` for the given values (already filtered by [`Axis::accepts`]).
pub(super) fn axis_ticks(axis: &Axis, values: &[f64], pad: bool) -> Option<Ticks> {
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
pub(super) struct Map {
    log: bool,
    lo: f64,
    hi: f64,
    p0: f64,
    p1: f64,
}

impl Map {
    /// The map of `ticks`' limits onto the pixels `p0` .. `p1` (either way round).
    pub(super) fn new(scale: Scale, ticks: &Ticks, p0: f64, p1: f64) -> Self {
        let log = scale == Scale::Log;
        let (lo, hi) =
            if log { (ticks.lo.log10(), ticks.hi.log10()) } else { (ticks.lo, ticks.hi) };
        Map { log, lo, hi, p0, p1 }
    }

    /// The pixel of value `v`, bounded.
    pub(super) fn px(&self, v: f64) -> f64 {
        let t = if self.log { v.log10() } else { v };
        let p = self.p0 + (t - self.lo) / (self.hi - self.lo) * (self.p1 - self.p0);
        // Keep far-away points finite and bounded; the clip path hides them.
        if p.is_finite() { p.clamp(-1e5, 1e5) } else { self.p0 }
    }

    /// Whether `v` lies within the limits (to rounding).
    pub(super) fn inside(&self, v: f64) -> bool {
        let t = if self.log { v.log10() } else { v };
        let tol = 1e-9 * (self.hi - self.lo).abs();
        t >= self.lo - tol && t <= self.hi + tol
    }
}
