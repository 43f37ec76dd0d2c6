//! Unit tests of the checks of `fdi inspect` on synthetic data.

use super::*;

/// `n` equally spaced frequencies from `w0` with step `dw`.
fn grid(w0: f64, dw: f64, n: usize) -> Vec<f64> {
    (0..n).map(|j| w0 + dw * j as f64).collect()
}

/// A smooth, added-mass-like curve.
fn smooth(omega: &[f64]) -> Vec<f64> {
    omega.iter().map(|w| 1000.0 + 500.0 / (1.0 + w * w) + 40.0 * (2.0 * w).sin()).collect()
}

fn range(v: &[f64]) -> f64 {
    let lo = v.iter().copied().fold(f64::INFINITY, f64::min);
    let hi = v.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    hi - lo
}

#[test]
fn a_smooth_curve_has_no_wild_points() {
    let omega = grid(0.1, 0.075, 40);
    assert_eq!(wild_points(&omega, &smooth(&omega)), []);
}

#[test]
fn an_injected_spike_is_found_alone_with_the_value_it_replaced() {
    let omega = grid(0.1, 0.075, 40);
    let clean = smooth(&omega);
    let mut values = clean.clone();
    let spike = 0.05 * range(&clean);
    values[17] += spike;
    let found = wild_points(&omega, &values);
    // Only the spike: its neighbours, whose stencils contain it, are not flagged with it.
    assert_eq!(found.len(), 1, "{found:?}");
    assert_eq!(found[0].index, 17);
    assert!((found[0].expected - clean[17]).abs() < 1e-3 * range(&clean), "{found:?}");
    assert!((found[0].deviation - spike).abs() < 1e-3 * range(&clean), "{found:?}");
}

#[test]
fn a_spike_below_two_percent_of_the_range_is_not_flagged() {
    let omega = grid(0.1, 0.075, 40);
    let mut values = smooth(&omega);
    values[20] -= 0.015 * range(&values);
    assert_eq!(wild_points(&omega, &values), []);
}

#[test]
fn two_separate_spikes_and_a_downward_one_are_all_found() {
    // Non-uniform grid (equal periods, as WAMIT files often have).
    let omega: Vec<f64> =
        (0..50).rev().map(|j| 2.0 * std::f64::consts::PI / (3.0 + 0.5 * j as f64)).collect();
    let clean = smooth(&omega);
    let mut values = clean.clone();
    let r = range(&clean);
    values[10] += 0.3 * r;
    values[30] -= 0.1 * r;
    values[31] += 0.1 * r;
    let idx: Vec<usize> = wild_points(&omega, &values).iter().map(|o| o.index).collect();
    assert_eq!(idx, [10, 30, 31]);
}

#[test]
fn a_resolved_resonance_peak_is_not_flagged() {
    // Damping of a second-order resonance, ζ = 0.1 at 1 rad/s: a peak 0.2 rad/s wide at half
    // height, sampled every 0.02 rad/s; the peak is 60 times the low-frequency values.
    let omega = grid(0.05, 0.02, 150);
    let zeta = 0.1;
    let b: Vec<f64> = omega
        .iter()
        .map(|w| 2.0 * zeta * w.powi(3) / ((1.0 - w * w).powi(2) + (2.0 * zeta * w).powi(2)))
        .collect();
    assert!(b.iter().copied().fold(0.0, f64::max) > 4.0);
    assert_eq!(wild_points(&omega, &b), []);
    // The same peak with one corrupted sample on its flank: found.
    let mut spiked = b.clone();
    spiked[40] += 0.2 * range(&b);
    let idx: Vec<usize> = wild_points(&omega, &spiked).iter().map(|o| o.index).collect();
    assert_eq!(idx, [40]);
}

#[test]
fn an_under_resolved_smooth_step_is_not_flagged() {
    // A step about one sample wide on a grid of equal period steps (12 s to 2 s), like the
    // fall of an added mass where the wavelength passes the hull length: the cubics through
    // the neighbours miss it by more than 2 % of the range, but no sample is isolated.
    let omega: Vec<f64> =
        (0..41).map(|j| 2.0 * std::f64::consts::PI / (12.0 - 0.25 * j as f64)).collect();
    let values: Vec<f64> = omega.iter().map(|w| 1.0 + 0.9 * ((w - 1.2) / 0.05).tanh()).collect();
    let stencil_misses = (2..39).any(|j| {
        let p = cubic_at(&omega, &values, [j - 2, j - 1, j + 1, j + 2], omega[j]);
        (values[j] - p).abs() > 0.02 * range(&values)
    });
    assert!(stencil_misses);
    assert_eq!(wild_points(&omega, &values), []);
}

#[test]
fn spikes_next_to_the_ends_are_found_without_their_neighbours() {
    let omega = grid(0.1, 0.1, 20);
    let clean = smooth(&omega);
    let r = range(&clean);
    for at in [1, 2, 17, 18] {
        let mut values = clean.clone();
        values[at] -= 0.2 * r;
        let idx: Vec<usize> = wild_points(&omega, &values).iter().map(|o| o.index).collect();
        assert_eq!(idx, [at]);
    }
    // The end samples themselves are not tested.
    for at in [0, 19] {
        let mut values = clean.clone();
        values[at] -= 0.2 * r;
        let idx: Vec<usize> = wild_points(&omega, &values).iter().map(|o| o.index).collect();
        assert!(idx.is_empty(), "spike at {at}: {idx:?}");
    }
}

#[test]
fn short_series_and_constants_have_no_wild_points() {
    let omega = grid(0.1, 0.1, 20);
    let mut values = smooth(&omega);
    values[2] += 1e4;
    assert_eq!(wild_points(&omega[..4], &values[..4]), []);
    assert_eq!(wild_points(&omega, &[7.0; 20]), []);
}

#[test]
fn the_cubic_reproduces_a_cubic() {
    let x = [0.0, 1.0, 3.0, 4.5];
    let y: Vec<f64> = x.iter().map(|t| 2.0 - t + 0.5 * t * t - 0.25 * t * t * t).collect();
    let t = 2.0;
    let want = 2.0 - t + 0.5 * t * t - 0.25 * t * t * t;
    assert!((cubic_at(&x, &y, [0, 1, 2, 3], t) - want).abs() < 1e-12);
}

/// A 2-DOF database with the given A at three frequencies, B = A / 10.
fn db2(a: [[[f64; 3]; 2]; 2], has_data: [bool; 4]) -> HydroDatabase {
    let omega = vec![0.5, 1.0, 1.5];
    let mut added_mass = Coefficients::zeros(2, 3);
    let mut damping = Coefficients::zeros(2, 3);
    for (i, row) in a.iter().enumerate() {
        for (k, samples) in row.iter().enumerate() {
            for (f, &v) in samples.iter().enumerate() {
                added_mass.set(i, k, f, v);
                damping.set(i, k, f, v / 10.0);
            }
        }
    }
    HydroDatabase {
        omega,
        added_mass,
        damping,
        a_inf: None,
        a_zero: None,
        rho: 1025.0,
        g: 9.81,
        depth: None,
        forward_speed: 0.0,
        bodies: vec!["Body 1".into()],
        dof_labels: vec!["Heave".into(), "Pitch".into()],
        has_data: has_data.to_vec(),
        source: fdi_io::Source { path: None, format: Format::Json, metadata: Vec::new() },
        warnings: Vec::new(),
    }
}

#[test]
fn asymmetry_is_relative_to_the_diagonal_scale_and_names_the_pair() {
    // max |A11| = 100, max |A22| = 50: the scale of pair 1-2 is sqrt(5000).
    let db = db2(
        [[[100.0, 90.0, 80.0], [10.0, 12.0, 14.0]], [[10.0, 12.0, 10.0], [50.0, 40.0, 30.0]]],
        [true; 4],
    );
    let has = |i: usize, k: usize| db.coupling_has_data(i, k);
    let a = &db.added_mass;
    let asym = asymmetry(2, &db.omega, 3, &|i, k, f| a.get(i, k, f), &has).unwrap();
    assert!((asym.relative - 4.0 / 5000f64.sqrt()).abs() < 1e-12, "{asym:?}");
    assert_eq!(asym.pair, "1-2");
    assert_eq!(asym.omega, Some(1.5));
    assert!((asym.pair_relative - 4.0 / 14.0).abs() < 1e-12);
    assert!(!asym.symmetric);
    // Scaling DOF 2 (a change of units, e.g. a length scale) changes nothing.
    let s = 1e3;
    let scaled = |i: usize, k: usize, f: usize| {
        a.get(i, k, f) * if i == 1 { s } else { 1.0 } * if k == 1 { s } else { 1.0 }
    };
    let asym2 = asymmetry(2, &db.omega, 3, &scaled, &has).unwrap();
    assert!((asym2.relative - asym.relative).abs() < 1e-12 * asym.relative);
    // A difference of 0.5 at one frequency, 7e-3 of the scale: symmetric.
    let nearly = |i: usize, k: usize, f: usize| match (i, k) {
        (1, 0) => a.get(0, 1, f) + if f == 1 { 0.5 } else { 0.0 },
        _ => a.get(i, k, f),
    };
    let near = asymmetry(2, &db.omega, 3, &nearly, &has).unwrap();
    assert!(near.symmetric, "{near:?}");
    assert!((near.relative - 0.5 / 5000f64.sqrt()).abs() < 1e-12, "{near:?}");
    assert_eq!(near.omega, Some(1.0));
    // A zero diagonal: the pair's own largest value is the scale.
    let zero_diag =
        |i: usize, k: usize, f: usize| if (i, k) == (1, 1) { 0.0 } else { a.get(i, k, f) };
    let z = asymmetry(2, &db.omega, 3, &zero_diag, &has).unwrap();
    assert!((z.relative - 4.0 / 14.0).abs() < 1e-12, "{z:?}");
    // Without data one way, there is nothing to compare.
    let one_way = db2(
        [[[100.0, 90.0, 80.0], [10.0, 12.0, 14.0]], [[0.0; 3], [50.0, 40.0, 30.0]]],
        [true, true, false, true],
    );
    let has = |i: usize, k: usize| one_way.coupling_has_data(i, k);
    let a = &one_way.added_mass;
    assert!(asymmetry(2, &one_way.omega, 3, &|i, k, f| a.get(i, k, f), &has).is_none());
}

#[test]
fn negative_damping_is_reported_per_dof_relative_to_its_peak() {
    let mut db = db2([[[100.0, 90.0, 80.0], [1.0; 3]], [[1.0; 3], [50.0, 40.0, 30.0]]], [true; 4]);
    db.damping.set(1, 1, 2, -0.8);
    let neg = negligible(&db.damping, &|i, k| db.coupling_has_data(i, k));
    let found = negative_damping(&db, &neg);
    assert_eq!(found.len(), 1);
    assert_eq!((found[0].dof, found[0].label.as_str()), (2, "Pitch"));
    assert_eq!(found[0].omega, [1.5]);
    assert!((found[0].min_relative - (-0.8 / 5.0)).abs() < 1e-12);
}

#[test]
fn round_off_couplings_are_negligible() {
    // 1-2 is 1e-9 of sqrt(A11 A22), mesh noise of a symmetric body; 2-2 is real.
    let db = db2([[[100.0, 90.0, 80.0], [1e-7; 3]], [[-1e-7; 3], [50.0, 40.0, 30.0]]], [true; 4]);
    let neg = negligible(&db.added_mass, &|i, k| db.coupling_has_data(i, k));
    assert_eq!(neg, [false, true, true, false]);
}

#[test]
fn significant_digits() {
    assert_eq!(fmt_sig(0.038_349, 3), "0.0383");
    assert_eq!(fmt_sig(5.983_2, 3), "5.98");
    assert_eq!(fmt_sig(1025.0, 3), "1025");
    assert_eq!(fmt_sig(163.9, 3), "164");
    assert_eq!(fmt_sig(1.2e8, 3), "1.2e8");
    assert_eq!(fmt_sig(-2.583e-5, 2), "-2.6e-5");
    assert_eq!(fmt_sig(0.0, 3), "0");
    assert_eq!(fmt_sig(2.0, 3), "2");
}
