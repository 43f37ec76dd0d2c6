//! The NA driver (A∞ estimated): recovery, and the comparison with the toolbox's truncation.

use super::{kernel_error, synth, synth_noisy, test_grid, test_kernel};
use crate::{NaStructure, RadiationOptions, identify_estimating_a_inf};

#[test]
fn recovers_a_inf_and_kernel_of_known_models() {
    let omega = test_grid();
    let w0 = (omega[0] * omega[omega.len() - 1]).sqrt();
    for order in 2..=8 {
        for diagonal in [true, false] {
            let truth = test_kernel(order, diagonal);
            let a_inf = if diagonal { 2.0e7 } else { -3.0e6 };
            let data = synth(&truth, a_inf, &omega);
            let mut o = RadiationOptions::default();
            o.r2_threshold = 1.0 - 1e-10;
            let m = identify_estimating_a_inf(&data, &o).unwrap();
            assert!(m.a_inf_estimated);
            assert_eq!(
                m.order, order,
                "order {order} diagonal {diagonal}: scan {:?}",
                m.order_scan
            );
            let rel = (m.a_inf - a_inf).abs() / a_inf.abs();
            assert!(
                rel <= 1e-6,
                "order {order} diagonal {diagonal}: A_inf {} vs {a_inf} ({rel:e})",
                m.a_inf
            );
            let err = kernel_error(&m.kernel, &truth, w0);
            assert!(err <= 1e-6, "order {order} diagonal {diagonal}: kernel error {err:e}");
            // Relative degree 1 holds for the estimate itself.
            assert_eq!(m.kernel.num.degree(), Some(order - 1));
            assert_eq!(m.kernel.num.coeff(0), 0.0);
        }
    }
}

/// The toolbox's NA forms `s (R − Â∞ Q)` and drops its `sⁿ` coefficient after the fit. On noisy
/// data from a known model that truncation changes the kernel the fit found; building the
/// structure into the estimate gives smaller errors in both A∞ and K.
#[test]
fn constrained_estimate_beats_the_toolbox_truncation() {
    let omega = test_grid();
    let truth = test_kernel(4, true);
    let a_inf = 2.0e7;
    let kscale = omega.iter().map(|&w| truth.eval_jw(w).norm()).fold(0.0, f64::max);
    let mut sums = [[0.0f64; 2]; 2]; // [structure][a_inf error, kernel error]
    let n_seeds = 12;
    for seed in 0..n_seeds {
        let data = synth_noisy(&truth, a_inf, &omega, 0.02, 100 + seed);
        for (s, structure) in
            [NaStructure::Constrained, NaStructure::TruncatedOriginal].into_iter().enumerate()
        {
            let mut o = RadiationOptions::default();
            o.fixed_order = Some(4);
            o.na_structure = structure;
            let m = identify_estimating_a_inf(&data, &o).unwrap();
            let ea = (m.a_inf - a_inf).abs() / a_inf;
            let ek = omega
                .iter()
                .map(|&w| (m.kernel.eval_jw(w) - truth.eval_jw(w)).norm_sqr())
                .sum::<f64>()
                .sqrt()
                / (kscale * (omega.len() as f64).sqrt());
            sums[s][0] += ea / n_seeds as f64;
            sums[s][1] += ek / n_seeds as f64;
        }
    }
    let [constrained, truncated] = sums;
    assert!(
        constrained[0] < truncated[0] && constrained[1] < truncated[1],
        "mean errors (A_inf, K): constrained {constrained:?}, truncated {truncated:?}"
    );
    // Not by a hair: the truncation error is a multiple of the constrained one.
    assert!(
        truncated[1] > 1.5 * constrained[1],
        "constrained {constrained:?}, truncated {truncated:?}"
    );
}

#[test]
fn truncated_original_matches_on_exact_data() {
    // Without noise the unconstrained fit already has relative degree 1, so the truncation drops
    // a coefficient that is zero to rounding and both procedures agree with the truth.
    let omega = test_grid();
    let truth = test_kernel(3, true);
    let data = synth(&truth, 4.0e6, &omega);
    let mut o = RadiationOptions::default();
    o.fixed_order = Some(3);
    o.na_structure = NaStructure::TruncatedOriginal;
    let m = identify_estimating_a_inf(&data, &o).unwrap();
    assert!((m.a_inf - 4.0e6).abs() <= 1e-6 * 4.0e6, "{}", m.a_inf);
    assert!(m.refinement.is_none());
    assert!(m.r2_a > 1.0 - 1e-9 && m.r2_b > 1.0 - 1e-9);
}
