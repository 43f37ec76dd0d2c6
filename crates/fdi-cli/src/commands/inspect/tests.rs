//! Unit tests of the checks of `fdi inspect` on synthetic data.

use super::*;
use fdi_io::Coefficients;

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
        source: fdi_io::Source {
            path: None,
            format: Format::Json,
            rho_source: None,
            metadata: Vec::new(),
        },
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
