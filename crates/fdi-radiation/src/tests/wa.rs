//! The WA driver (A∞ given): recovery of known kernels and the order search.

use super::{kernel_error, synth, synth_noisy, test_grid, test_kernel};
use crate::{OrderRule, OrderSelection, PassivityMode, RadiationOptions, identify};

#[test]
fn recovers_order_and_coefficients_of_known_kernels() {
    let omega = test_grid();
    let w0 = (omega[0] * omega[omega.len() - 1]).sqrt();
    for order in 2..=8 {
        for diagonal in [true, false] {
            let truth = test_kernel(order, diagonal);
            let a_inf = if diagonal { 2.0e7 } else { -3.0e6 };
            let data = synth(&truth, a_inf, &omega);
            let mut o = RadiationOptions::default();
            // An exact model has R² = 1 to rounding; every lower order must fall short of this.
            o.r2_threshold = 1.0 - 1e-10;
            let m = identify(&data, a_inf, &o).unwrap();
            assert_eq!(
                m.order, order,
                "order {order} diagonal {diagonal}: scan {:?}",
                m.order_scan
            );
            assert_eq!(m.selection, OrderSelection::Threshold);
            let err = kernel_error(&m.kernel, &truth, w0);
            assert!(err <= 1e-6, "order {order} diagonal {diagonal}: coefficient error {err:e}");
            assert!(m.stable && !m.a_inf_estimated);
            assert_eq!(m.a_inf, a_inf);
            // Structure: zero at s = 0 and relative degree 1, exactly.
            assert_eq!(m.kernel.num.coeff(0), 0.0);
            assert_eq!(m.kernel.num.degree(), Some(order - 1));
            assert_eq!(m.kernel.den.degree(), Some(order));
            assert_eq!(m.kernel.den.leading(), 1.0);
            assert_eq!(m.order_scan.len(), order - 1);
            assert!(
                m.order_scan.iter().take(order - 2).all(|e| e.r2_a.min(e.r2_b) < o.r2_threshold)
            );
        }
    }
}

#[test]
fn every_method_and_weighting_recovers_an_exact_kernel() {
    let omega = test_grid();
    let w0 = (omega[0] * omega[omega.len() - 1]).sqrt();
    let truth = test_kernel(4, true);
    let data = synth(&truth, 1.0e7, &omega);
    for method in
        [crate::Method::Levy, crate::Method::SanathananKoerner, crate::Method::GaussNewton]
    {
        for weighting in
            [crate::Weighting::Balanced, crate::Weighting::Kernel, crate::Weighting::AddedMass]
        {
            for refine in [true, false] {
                let mut o = RadiationOptions::default();
                o.method = method;
                o.weighting = weighting;
                o.refine = refine;
                o.fixed_order = Some(4);
                let m = identify(&data, 1.0e7, &o).unwrap();
                let err = kernel_error(&m.kernel, &truth, w0);
                assert!(err <= 1e-6, "{method:?} {weighting:?} refine {refine}: {err:e}");
                assert_eq!(m.selection, OrderSelection::Fixed);
                assert_eq!(m.refinement.is_some(), refine);
            }
        }
    }
}

#[test]
fn reconstruction_extends_beyond_the_data_and_tends_to_a_inf() {
    let omega = test_grid();
    let truth = test_kernel(3, true);
    let data = synth(&truth, 5.0e6, &omega);
    let mut o = RadiationOptions::default();
    o.fixed_order = Some(3);
    let m = identify(&data, 5.0e6, &o).unwrap();
    let grid = [0.0, 1e-3, 0.5, 50.0, 1e4];
    let rec = m.reconstruct(&grid);
    for (l, &w) in grid.iter().enumerate() {
        let k = truth.eval_jw(w);
        assert!((rec.kernel[l] - k).norm() <= 1e-6 * 3.0e6, "K at {w}");
        assert!((rec.damping[l] - k.re).abs() <= 1e-6 * 3.0e6, "B at {w}");
        if w > 0.0 {
            let a = 5.0e6 + k.im / w;
            assert!(
                (rec.added_mass[l] - a).abs() <= 1e-6 * a.abs(),
                "A at {w}: {} vs {a}",
                rec.added_mass[l]
            );
        }
    }
    // Â(0) is the finite limit A∞ + P'(0)/Q(0), not a division by zero.
    let limit = 5.0e6 + truth.num.coeff(1) / truth.den.coeff(0);
    assert!((rec.added_mass[0] - limit).abs() <= 1e-6 * limit.abs());
    assert!((rec.added_mass[4] - 5.0e6).abs() <= 1e-3 * 5.0e6);
    assert_eq!(rec.damping[0], 0.0);
}

/// The search stops at the first order the rule accepts, and `Either` never stops later than `Both`.
#[test]
fn order_rules_stop_at_the_first_accepted_order() {
    let omega = test_grid();
    for (seed, order) in [(1u64, 4usize), (2, 6), (3, 5)] {
        let truth = test_kernel(order, seed % 2 == 1);
        let data = synth_noisy(&truth, 1.0e6, &omega, 0.03, seed);
        let mut picked = Vec::new();
        for rule in [OrderRule::Both, OrderRule::Either] {
            let mut o = RadiationOptions::default();
            o.order_rule = rule;
            o.r2_threshold = 0.995;
            let m = identify(&data, 1.0e6, &o).unwrap();
            let last = m.order_scan.last().unwrap();
            assert_eq!(last.order, m.order);
            if m.selection == OrderSelection::Threshold {
                assert!(rule.accepts(m.r2_a, m.r2_b, 0.995));
            }
            for e in &m.order_scan[..m.order_scan.len() - 1] {
                assert!(
                    !rule.accepts(e.r2_a, e.r2_b, 0.995),
                    "{rule:?}: order {} accepted earlier",
                    e.order
                );
            }
            picked.push(m.order);
        }
        assert!(picked[1] <= picked[0], "Either stopped after Both: {picked:?}");
    }
}

#[test]
fn scan_to_max_reports_every_order_and_keeps_the_selection() {
    let omega = test_grid();
    let truth = test_kernel(3, true);
    let data = synth_noisy(&truth, 1.0e6, &omega, 0.01, 7);
    let mut o = RadiationOptions::default();
    o.max_order = 8;
    let short = identify(&data, 1.0e6, &o).unwrap();
    o.scan_to_max = true;
    let full = identify(&data, 1.0e6, &o).unwrap();
    assert_eq!(full.order_scan.len(), 7);
    assert_eq!(full.order, short.order);
    assert_eq!(full.kernel, short.kernel);
    assert_eq!(&full.order_scan[..short.order_scan.len()], &short.order_scan[..]);
    assert!(full.order_scan.iter().all(|e| e.stable && e.passive.is_some()));
}

#[test]
fn unreachable_threshold_returns_the_best_order() {
    let omega = test_grid();
    let truth = test_kernel(6, true);
    let data = synth_noisy(&truth, 1.0e6, &omega, 0.05, 11);
    let mut o = RadiationOptions::default();
    o.max_order = 4;
    o.r2_threshold = 1.0;
    o.passivity = PassivityMode::Ignore;
    let m = identify(&data, 1.0e6, &o).unwrap();
    assert_eq!(m.selection, OrderSelection::BestAvailable);
    let best = m.order_scan.iter().map(|e| e.r2_a.min(e.r2_b)).fold(f64::NEG_INFINITY, f64::max);
    assert_eq!(m.r2_a.min(m.r2_b), best);
    assert!(m.passivity.is_none());
}
