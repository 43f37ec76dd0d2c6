//! Domain tests of fdi-radiation on synthetic kernels with known K(s).

// Options are adjusted field by field after `default()`, as callers do; and exact float
// equality is meant where a value must pass through unchanged (a given A∞, a kept denominator).
#![allow(clippy::field_reassign_with_default, clippy::float_cmp)]

mod columns;
mod errors;
mod matrix;
mod mimo;
mod na;
mod passivity;
mod reduce;
mod snapshots;
mod statespace;
mod time;
mod wa;

use fdi_testkit::{PoleSpec, Rng, kernel, log_grid};

use crate::{Polynomial, RadiationData, RationalFunction};

/// Samples `A(ω) = A∞ + Im K(jω)/ω` and `B(ω) = Re K(jω)` of a known kernel.
pub(super) fn synth(k: &RationalFunction, a_inf: f64, omega: &[f64]) -> RadiationData {
    let added_mass = omega.iter().map(|&w| a_inf + k.eval_jw(w).im / w).collect();
    let damping = omega.iter().map(|&w| k.eval_jw(w).re).collect();
    RadiationData::new(omega.to_vec(), added_mass, damping).unwrap()
}

/// As [`synth`], with independent Gaussian noise of RMS `level` times the RMS of the
/// variable part of each of A and B.
pub(super) fn synth_noisy(
    k: &RationalFunction,
    a_inf: f64,
    omega: &[f64],
    level: f64,
    seed: u64,
) -> RadiationData {
    let clean = synth(k, a_inf, omega);
    let rms = |x: &[f64]| {
        let m = x.iter().sum::<f64>() / x.len() as f64;
        (x.iter().map(|v| (v - m) * (v - m)).sum::<f64>() / x.len() as f64).sqrt()
    };
    let (sa, sb) = (rms(clean.added_mass()), rms(clean.damping()));
    let mut rng = Rng::new(seed);
    let a = clean.added_mass().iter().map(|v| v + level * sa * rng.normal()).collect();
    let b = clean.damping().iter().map(|v| v + level * sb * rng.normal()).collect();
    RadiationData::new(omega.to_vec(), a, b).unwrap()
}

/// Relative 2-norm difference of two coefficient vectors (shorter padded with zeros).
pub(super) fn rel_vec_error(a: &[f64], b: &[f64]) -> f64 {
    let n = a.len().max(b.len());
    let get = |v: &[f64], k: usize| v.get(k).copied().unwrap_or(0.0);
    let num: f64 = (0..n).map(|k| (get(a, k) - get(b, k)).powi(2)).sum::<f64>().sqrt();
    let den: f64 = b.iter().map(|x| x * x).sum::<f64>().sqrt();
    num / den
}

/// Relative coefficient error of `got` against `truth` in the variable `s/w0`, both divided by
/// `w0ⁿ` with `n = deg Q` of the truth, so that every coefficient counts.
pub(super) fn scaled_error(got: &Polynomial, truth: &Polynomial, w0: f64, n: usize) -> f64 {
    let g = got.scale_variable(w0).scale(w0.powi(-(n as i32)));
    let t = truth.scale_variable(w0).scale(w0.powi(-(n as i32)));
    rel_vec_error(g.coeffs(), t.coeffs())
}

/// Worst of the scaled numerator and denominator errors of a kernel.
pub(super) fn kernel_error(got: &RationalFunction, truth: &RationalFunction, w0: f64) -> f64 {
    let n = truth.den.degree().unwrap();
    scaled_error(&got.num, &truth.num, w0, n).max(scaled_error(&got.den, &truth.den, w0, n))
}

/// The test kernels of orders 2..=8: poles in 0.15..1.8 rad/s, gain `gain`, numerator zeros.
/// `diagonal` kernels have zeros in the left half-plane (minimum phase, positive gain);
/// off-diagonal ones have a right-half-plane zero and a negative gain, like heave–pitch.
pub(super) fn test_kernel(order: usize, diagonal: bool) -> RationalFunction {
    let all_specs = [
        PoleSpec { omega_n: 0.6, zeta: 0.35 },
        PoleSpec { omega_n: 1.8, zeta: 0.25 },
        PoleSpec { omega_n: 0.3, zeta: 1.0 },
        PoleSpec { omega_n: 1.1, zeta: 0.5 },
        PoleSpec { omega_n: 0.15, zeta: 1.0 },
    ];
    // Pick specs adding up to `order` poles.
    let mut specs = Vec::new();
    let mut count = 0;
    for s in all_specs.iter().cycle().take(20) {
        let add = if s.zeta >= 1.0 { 1 } else { 2 };
        if count + add <= order {
            let mut s = *s;
            // Repeated specs get shifted so poles stay distinct.
            let rep = specs
                .iter()
                .filter(|p: &&PoleSpec| (p.omega_n / s.omega_n - 1.0).abs() < 0.05)
                .count();
            s.omega_n *= 1.0 + 0.37 * rep as f64;
            specs.push(s);
            count += add;
        }
        if count == order {
            break;
        }
    }
    assert_eq!(count, order);
    let zeros: Vec<f64> = (0..order - 2)
        .map(|k| {
            let z = 0.4 + 0.55 * k as f64;
            if !diagonal && k == 0 { -z } else { z }
        })
        .collect();
    let gain = if diagonal { 3.0e6 } else { -8.0e5 };
    kernel(gain, &zeros, &specs)
}

/// The frequency grid of the synthetic data: 100 points, 0.03 to 20 rad/s.
pub(super) fn test_grid() -> Vec<f64> {
    log_grid(0.03, 20.0, 100)
}
