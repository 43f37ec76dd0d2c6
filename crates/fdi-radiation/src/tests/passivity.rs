//! The exact passivity test and its enforcement.

use faer::Mat;
use fdi_poly::passivity::{even_in_squared, real_part_numerator};
use fdi_testkit::{PoleSpec, rational};

use super::{synth, synth_noisy, test_grid, test_kernel};
use crate::passivity::check_passivity;
use crate::{
    OrderSelection, PassivityMode, Polynomial, RadiationOptions, RationalFunction, identify,
};

/// A 4th-order kernel `s P'(s)/Q(s)` whose real part is negative exactly on `(w1, w2)`:
/// `P'` is solved from `F(x) = c x (x − w1²)(x − w2²)`, which is linear in `P'`.
fn kernel_with_negative_band(w1: f64, w2: f64) -> RationalFunction {
    let q = rational(
        Polynomial::constant(1.0),
        &[PoleSpec { omega_n: 0.7, zeta: 0.4 }, PoleSpec { omega_n: 1.6, zeta: 0.3 }],
    )
    .den;
    let (x1, x2) = (w1 * w1, w2 * w2);
    let target = [x1 * x2, -(x1 + x2), 1.0]; // coefficients of x, x², x³ (c = 1)
    let cols: Vec<Polynomial> = (0..3)
        .map(|k| even_in_squared(&real_part_numerator(&Polynomial::monomial(k + 1, 1.0), &q)))
        .collect();
    let m = Mat::<f64>::from_fn(3, 3, |r, c| cols[c].coeff(r + 1));
    let rhs = Mat::<f64>::from_fn(3, 1, |r, _| target[r]);
    let x = faer::linalg::solvers::Solve::solve(&m.partial_piv_lu(), &rhs);
    let p = Polynomial::new(vec![0.0, x[(0, 0)], x[(1, 0)], x[(2, 0)]]).scale(1.0e6);
    RationalFunction::new(p, q)
}

#[test]
fn negative_band_of_a_known_kernel_is_found_exactly() {
    let k = kernel_with_negative_band(0.8, 1.1);
    let r = check_passivity(&k, &[]).unwrap();
    assert!(!r.passive);
    assert_eq!(r.negative_bands.len(), 1, "{:?}", r.negative_bands);
    let (lo, hi) = r.negative_bands[0];
    assert!((lo - 0.8).abs() < 1e-9 && (hi - 1.1).abs() < 1e-9, "{lo} {hi}");
    let min = r.min_re_k.unwrap();
    assert!(min.value < 0.0 && min.omega > 0.8 && min.omega < 1.1);
    // The minimum really is the minimum: no sample in the band is lower.
    let lowest = (0..=1000)
        .map(|i| k.eval_jw(0.8 + 0.3 * i as f64 / 1000.0).re)
        .fold(f64::INFINITY, f64::min);
    assert!(min.value <= lowest + 1e-12 * lowest.abs());
    assert!((k.eval_jw(0.79).re > 0.0) && (k.eval_jw(0.95).re < 0.0) && (k.eval_jw(1.11).re > 0.0));
}

#[test]
fn identified_non_passive_fit_is_detected_and_enforced() {
    let truth = kernel_with_negative_band(0.8, 1.1);
    let omega = test_grid();
    let data = synth(&truth, 3.0e6, &omega);
    let mut o = RadiationOptions::default();
    o.fixed_order = Some(4);
    let checked = identify(&data, 3.0e6, &o).unwrap();
    let report = checked.passivity.as_ref().unwrap();
    assert!(!report.passive);
    assert_eq!(report.negative_bands.len(), 1);
    let (lo, hi) = report.negative_bands[0];
    assert!((lo - 0.8).abs() < 1e-6 && (hi - 1.1).abs() < 1e-6, "band edges {lo} {hi}");
    assert!(checked.enforcement.is_none());

    o.passivity = PassivityMode::Enforce;
    let enforced = identify(&data, 3.0e6, &o).unwrap();
    let e = enforced.enforcement.as_ref().unwrap();
    assert!(e.success, "{e:?}");
    assert!(enforced.passivity.as_ref().unwrap().passive);
    assert!(check_passivity(&enforced.kernel, &[]).unwrap().passive);
    // The exact fit is not passive, so passivity costs accuracy, and that is what is reported.
    assert_eq!((e.r2_a_before, e.r2_b_before), (checked.r2_a, checked.r2_b));
    assert_eq!((e.r2_a_after, e.r2_b_after), (enforced.r2_a, enforced.r2_b));
    assert!(e.r2_a_after + e.r2_b_after < e.r2_a_before + e.r2_b_before);
    assert!(e.r2_b_after > 0.9, "{e:?}");
    assert_eq!(e.bands_before, report.negative_bands);
    // Structure and denominator are kept.
    assert_eq!(enforced.kernel.den, checked.kernel.den);
    assert_eq!(enforced.kernel.num.coeff(0), 0.0);
    assert_eq!(enforced.kernel.num.degree(), Some(3));
}

#[test]
fn enforcement_of_noisy_fits_always_passes_the_exact_test() {
    let omega = test_grid();
    let mut enforced_any = false;
    for (seed, order) in [(1u64, 3usize), (2, 4), (3, 5), (4, 6), (5, 4), (6, 5)] {
        let truth = test_kernel(order, true);
        let data = synth_noisy(&truth, 1.0e7, &omega, 0.08, seed);
        let mut o = RadiationOptions::default();
        o.passivity = PassivityMode::Enforce;
        o.fixed_order = Some(order + 2);
        let m = identify(&data, 1.0e7, &o).unwrap();
        if let Some(e) = &m.enforcement {
            enforced_any = true;
            assert!(e.success, "seed {seed}: {e:?}");
        }
        assert!(check_passivity(&m.kernel, &[]).unwrap().passive, "seed {seed}");
    }
    assert!(enforced_any, "no case needed enforcement: the test does not test it");
}

#[test]
fn select_mode_returns_the_lowest_passive_order_meeting_the_rule() {
    let omega = test_grid();
    let cases = [
        (kernel_with_negative_band(0.8, 1.1), 0.0),
        (test_kernel(5, true), 0.04),
        (test_kernel(4, true), 0.08),
    ];
    for (idx, (truth, noise)) in cases.iter().enumerate() {
        let data = synth_noisy(truth, 2.0e6, &omega, *noise, 40 + idx as u64);
        let mut o = RadiationOptions::default();
        o.passivity = PassivityMode::Select;
        o.max_order = 10;
        let m = identify(&data, 2.0e6, &o).unwrap();
        let ok = |e: &crate::OrderScanEntry| {
            o.order_rule.accepts(e.r2_a, e.r2_b, o.r2_threshold) && e.passive == Some(true)
        };
        match m.selection {
            OrderSelection::ThresholdPassive => {
                assert!(m.passivity.as_ref().unwrap().passive);
                let pos = m.order_scan.iter().position(|e| e.order == m.order).unwrap();
                assert!(ok(&m.order_scan[pos]));
                assert!(
                    !m.order_scan[..pos].iter().any(ok),
                    "case {idx}: an earlier order qualified"
                );
            }
            OrderSelection::Threshold => assert!(!m.order_scan.iter().any(ok), "case {idx}"),
            other => panic!("case {idx}: unexpected selection {other:?}"),
        }
    }
}
