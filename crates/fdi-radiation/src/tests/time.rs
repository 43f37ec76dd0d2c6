//! `K(t)` from the damping by (9) against known impulse responses.

use fdi_testkit::log_grid;

use super::{synth, test_kernel};
use crate::time::{
    Tail, compare_impulse, default_time_grid, retardation_from_damping, sine_integral, time_grid,
};
use crate::{Complex64, RadiationError, RadiationOptions, identify};

#[test]
fn sine_integral_matches_reference_values() {
    // Abramowitz & Stegun, table 5.1, and the limit π/2.
    for (x, si) in [
        (0.5, 0.493_107_418_043_067),
        (1.0, 0.946_083_070_367_183),
        (4.0, 1.758_203_138_949_053),
        (5.0, 1.549_931_244_944_67),
        (10.0, 1.658_347_594_218_87),
        (20.0, 1.548_241_701_043_44),
    ] {
        assert!((sine_integral(x) - si).abs() < 1e-13, "Si({x}) = {} vs {si}", sine_integral(x));
        assert!((sine_integral(-x) + si).abs() < 1e-13);
    }
    assert!((sine_integral(1e6) - std::f64::consts::FRAC_PI_2).abs() < 1e-6);
    assert_eq!(sine_integral(0.0), 0.0);
}

#[test]
fn retardation_function_from_damping_matches_the_impulse_response() {
    let k = test_kernel(4, true);
    let omega = log_grid(0.01, 5.0, 400);
    let damping: Vec<f64> = omega.iter().map(|&w| k.eval_jw(w).re).collect();
    let t = time_grid(40.0, 400).unwrap();
    let poles = k.den.roots().unwrap();
    let dq = k.den.derivative();
    let exact: Vec<f64> = t
        .iter()
        .map(|&ti| {
            poles
                .iter()
                .map(|&p| k.num.eval_complex(p) / dq.eval_complex(p) * (p * ti).exp())
                .sum::<Complex64>()
                .re
        })
        .collect();
    let norm = exact.iter().map(|v| v * v).sum::<f64>().sqrt();
    let err = |tail| {
        let kt = retardation_from_damping(&omega, &damping, &t, tail).unwrap();
        kt.iter().zip(&exact).map(|(a, b)| (a - b) * (a - b)).sum::<f64>().sqrt() / norm
    };
    // The data stop at 5 rad/s, before B has reached its ω⁻² decay (B ω² still falls by 5x
    // between 5 and 8 rad/s): continuing with the (here exact) model removes the truncation error,
    // the crude ω⁻² continuation overshoots.
    let (model, truncated, inverse) =
        (err(Tail::Model(&k)), err(Tail::Truncate), err(Tail::InverseSquare));
    assert!(model < 1e-3, "model tail: {model:e}, truncated {truncated:e}");
    assert!(truncated > 3.0 * model, "model tail {model:e}, truncated {truncated:e}");
    assert!(inverse > truncated, "inverse square {inverse:e}, truncated {truncated:e}");
}

#[test]
fn inverse_square_tail_helps_once_the_asymptote_is_reached() {
    // K(s) = 2s/(s² + 0.5s + 1): B(ω) ω² → 1 quickly above the resonance.
    let k = crate::RationalFunction::new(
        crate::Polynomial::new(vec![0.0, 2.0]),
        crate::Polynomial::new(vec![1.0, 0.5, 1.0]),
    );
    let omega = log_grid(0.01, 8.0, 500);
    let damping: Vec<f64> = omega.iter().map(|&w| k.eval_jw(w).re).collect();
    let t = time_grid(30.0, 300).unwrap();
    let exact: Vec<f64> = t
        .iter()
        .map(|&ti| {
            // h(t) = e^{−t/4} (2 cos(ωd t) − (1/(2ωd)) sin(ωd t)) with ωd = √(1 − 1/16).
            let wd = (1.0f64 - 1.0 / 16.0).sqrt();
            (-0.25 * ti).exp() * (2.0 * (wd * ti).cos() - 0.5 / wd * (wd * ti).sin())
        })
        .collect();
    let norm = exact.iter().map(|v| v * v).sum::<f64>().sqrt();
    let err = |tail| {
        let kt = retardation_from_damping(&omega, &damping, &t, tail).unwrap();
        kt.iter().zip(&exact).map(|(a, b)| (a - b) * (a - b)).sum::<f64>().sqrt() / norm
    };
    let (inverse, truncated) = (err(Tail::InverseSquare), err(Tail::Truncate));
    assert!(
        inverse < 1e-3 && truncated > 5.0 * inverse,
        "inverse square {inverse:e}, truncated {truncated:e}"
    );
}

#[test]
fn identified_model_agrees_with_the_data_in_the_time_domain() {
    let k = test_kernel(3, true);
    let omega = log_grid(0.02, 12.0, 200);
    let data = synth(&k, 1.0e6, &omega);
    let mut o = RadiationOptions::default();
    o.fixed_order = Some(3);
    let m = identify(&data, 1.0e6, &o).unwrap();
    let t = default_time_grid(&m);
    assert_eq!(t.len(), 512);
    assert!(t[511] > 10.0);
    let c = compare_impulse(&data, &m, &t, Tail::Model(&m.kernel));
    assert!(c.normalized_difference < 5e-3, "{}", c.normalized_difference);
    // And a wrong model is visibly wrong.
    let mut bad = m.clone();
    bad.kernel.num = bad.kernel.num.scale(1.2);
    let c_bad = compare_impulse(&data, &bad, &t, Tail::Model(&bad.kernel));
    assert!(c_bad.normalized_difference > 0.15, "{}", c_bad.normalized_difference);
}

#[test]
fn time_grid_rejects_bad_input() {
    assert_eq!(
        time_grid(0.0, 10).unwrap_err().to_string(),
        "invalid time grid: t_max = 0, n = 10; need t_max > 0 and n >= 2"
    );
    assert_eq!(time_grid(1.0, 1).unwrap_err(), RadiationError::TimeGrid { t_max: 1.0, n: 1 });
    assert!(retardation_from_damping(&[1.0, 0.5], &[0.0, 0.0], &[0.0], Tail::Truncate).is_err());
}

#[test]
fn uniform_grids_advance_phases_by_rotation_without_losing_accuracy() {
    // On a uniform grid the node phases are rotated from step to step (recomputed every few
    // steps); time by time, each transform takes the direct sine and cosine. Long times and a
    // model tail to 100 ω_max make thousands of radians of phase per node.
    let k = test_kernel(4, true);
    let omega = log_grid(0.03, 6.0, 58);
    let damping: Vec<f64> = omega.iter().map(|&w| k.eval_jw(w).re).collect();
    let t = time_grid(300.0, 512).unwrap();
    for tail in [Tail::Model(&k), Tail::InverseSquare, Tail::Truncate] {
        let rotated = retardation_from_damping(&omega, &damping, &t, tail).unwrap();
        let scale = rotated.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        for (ti, r) in t.iter().zip(&rotated) {
            let direct = retardation_from_damping(&omega, &damping, &[*ti], tail).unwrap()[0];
            assert!((r - direct).abs() <= 1e-12 * scale, "t = {ti}: {r} vs {direct}");
        }
    }
}
