//! Exact sign analysis of `Re[P(jω)/Q(jω)]` over all `ω ≥ 0`.
//!
//! `Re[P(jω)/Q(jω)] = Re[P(jω) Q(-jω)] / |Q(jω)|²`, and the numerator `E(ω) = Re[P(jω) Q(-jω)]`
//! is a real polynomial in `ω` with only even powers. Its sign is the sign of the real part
//! wherever `Q(jω) ≠ 0`, so a rational function is passive (positive real on the axis) exactly
//! when `E` has no band of negative values on `[0, ∞)`. Those bands are bounded by positive real
//! roots of odd multiplicity of `F(x) = E(√x)`, which this module finds from the companion matrix
//! and confirms by evaluating the sign between consecutive candidate roots.

use crate::{PolyError, Polynomial};

/// `E(ω) = Re[P(jω) Q(-jω)]` as a polynomial in `ω` (only even powers are nonzero).
pub fn real_part_numerator(p: &Polynomial, q: &Polynomial) -> Polynomial {
    // j^k (-j)^l = j^(k+3l); the real part is (-1)^((k+3l)/2) when k + l is even, else 0.
    let n = p.coeffs().len() + q.coeffs().len();
    let mut e = vec![0.0; n.saturating_sub(1).max(1)];
    for (k, &pk) in p.coeffs().iter().enumerate() {
        for (l, &ql) in q.coeffs().iter().enumerate() {
            if (k + l) % 2 == 0 {
                let sign = if ((k + 3 * l) / 2) % 2 == 0 { 1.0 } else { -1.0 };
                e[k + l] += sign * pk * ql;
            }
        }
    }
    Polynomial::new(e)
}

/// The even polynomial `E(ω)` rewritten in `x = ω²`: `F(x) = E(√x)`.
///
/// Odd coefficients of `E` are ignored (they are zero for the output of [`real_part_numerator`]).
pub fn even_in_squared(e: &Polynomial) -> Polynomial {
    Polynomial::new(e.coeffs().iter().step_by(2).copied().collect())
}

/// Frequency bands `[ω_lo, ω_hi]` (rad/s) on `ω ≥ 0` where `Re[P(jω)/Q(jω)] < 0`.
///
/// `ω_hi` is `f64::INFINITY` when the real part stays negative at high frequency. An empty result
/// means the function is passive on the whole axis (wherever it is finite). Touching zero
/// (roots of even multiplicity) is not a violation.
///
/// # Errors
///
/// As [`Polynomial::roots`] on the polynomial `F(x) = E(√x)`.
pub fn negative_bands(p: &Polynomial, q: &Polynomial) -> Result<Vec<(f64, f64)>, PolyError> {
    let f = even_in_squared(&real_part_numerator(p, q));
    negative_bands_in_squared(&f)
}

/// As [`negative_bands`], given `F(x) = E(√x)` directly.
///
/// # Errors
///
/// As [`Polynomial::roots`].
pub fn negative_bands_in_squared(f: &Polynomial) -> Result<Vec<(f64, f64)>, PolyError> {
    if f.is_zero() {
        return Ok(Vec::new());
    }
    // Candidate sign changes: positive roots of F that are real or nearly so (a double root
    // splits into a close complex pair under rounding; including it as a candidate is harmless,
    // because the sign test below decides).
    let mut xs: Vec<f64> = f
        .roots()?
        .into_iter()
        .filter(|r| r.re > 0.0 && r.im.abs() <= 1e-6 * r.norm())
        .map(|r| r.re)
        .collect();
    xs.sort_by(f64::total_cmp);
    xs.dedup();
    let mut edges = vec![0.0];
    edges.extend(xs);
    let mut bands: Vec<(f64, f64)> = Vec::new();
    let mut prev_negative = false;
    for idx in 0..edges.len() {
        let lo = edges[idx];
        let hi = edges.get(idx + 1).copied().unwrap_or(f64::INFINITY);
        let mid = if hi.is_finite() {
            0.5 * (lo + hi)
        } else if lo > 0.0 {
            2.0 * lo
        } else {
            1.0
        };
        let negative = is_negative(f, mid, hi.is_infinite());
        if negative {
            let (wlo, whi) = (lo.sqrt(), hi.sqrt());
            // A candidate root between two negative intervals is not a sign change: merge.
            match bands.last_mut() {
                Some(last) if prev_negative => last.1 = whi,
                _ => bands.push((wlo, whi)),
            }
        }
        prev_negative = negative;
    }
    Ok(bands)
}

/// Sign of `F(x)` beyond rounding noise; on the unbounded interval the leading coefficient decides.
fn is_negative(f: &Polynomial, x: f64, unbounded: bool) -> bool {
    if unbounded {
        return f.leading() < 0.0;
    }
    let v = f.eval(x);
    v < -64.0 * f64::EPSILON * f.eval_abs(x)
}
