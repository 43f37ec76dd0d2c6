//! Unit tests of the data checks on synthetic matrices.

use super::*;

/// Coupling values of a 2-DOF data set at three frequencies, `[i][k][f]`.
type Values = [[[f64; 3]; 2]; 2];

const OMEGA: [f64; 3] = [0.5, 1.0, 1.5];

/// A 2-DOF data set with added mass `a` and damping `a / 10`.
fn data2(a: Values) -> MatrixData {
    let flat: Vec<f64> = a.iter().flatten().flatten().copied().collect();
    let b = flat.iter().map(|v| v / 10.0).collect();
    MatrixData::new(2, OMEGA.to_vec(), flat, b, None).unwrap()
}

/// `a` with `f(i, k, frequency index, value)` applied to every value.
fn map(a: Values, f: impl Fn(usize, usize, usize, f64) -> f64) -> Values {
    let mut out = a;
    for (i, row) in out.iter_mut().enumerate() {
        for (k, samples) in row.iter_mut().enumerate() {
            for (l, v) in samples.iter_mut().enumerate() {
                *v = f(i, k, l, *v);
            }
        }
    }
    out
}

/// max |A11| = 100, max |A22| = 50: the scale of pair 1-2 is sqrt(5000).
const A: Values =
    [[[100.0, 90.0, 80.0], [10.0, 12.0, 14.0]], [[10.0, 12.0, 10.0], [50.0, 40.0, 30.0]]];

fn added_mass_asymmetry(a: Values, checked: &[bool]) -> Option<Asymmetry> {
    asymmetry(&data2(a), Quantity::AddedMass, checked)
}

#[test]
fn asymmetry_is_relative_to_the_diagonal_scale_and_names_the_pair() {
    let all = [true; 4];
    let asym = added_mass_asymmetry(A, &all).unwrap();
    assert!((asym.relative - 4.0 / 5000f64.sqrt()).abs() < 1e-12, "{asym:?}");
    assert_eq!((asym.i, asym.k), (0, 1));
    assert_eq!(asym.omega, Some(1.5));
    assert!((asym.pair_relative - 4.0 / 14.0).abs() < 1e-12);
    assert!(!asym.symmetric);
    // Scaling DOF 2 (a change of units, e.g. a length scale) changes nothing.
    let s = 1e3;
    let scaled =
        map(A, |i, k, _, v| v * if i == 1 { s } else { 1.0 } * if k == 1 { s } else { 1.0 });
    let asym2 = added_mass_asymmetry(scaled, &all).unwrap();
    assert!((asym2.relative - asym.relative).abs() < 1e-12 * asym.relative);
    // A difference of 0.5 at one frequency, 7e-3 of the scale: symmetric.
    let nearly = map(A, |i, k, f, v| match (i, k) {
        (1, 0) => A[0][1][f] + if f == 1 { 0.5 } else { 0.0 },
        _ => v,
    });
    let near = added_mass_asymmetry(nearly, &all).unwrap();
    assert!(near.symmetric, "{near:?}");
    assert!((near.relative - 0.5 / 5000f64.sqrt()).abs() < 1e-12, "{near:?}");
    assert_eq!(near.omega, Some(1.0));
    // A zero diagonal: the pair's own largest value is the scale.
    let zero_diag = map(A, |i, k, _, v| if (i, k) == (1, 1) { 0.0 } else { v });
    let z = added_mass_asymmetry(zero_diag, &all).unwrap();
    assert!((z.relative - 4.0 / 14.0).abs() < 1e-12, "{z:?}");
    // Without data one way, there is nothing to compare.
    let one_way = map(A, |i, k, _, v| if (i, k) == (1, 0) { 0.0 } else { v });
    assert!(added_mass_asymmetry(one_way, &[true, true, false, true]).is_none());
}

#[test]
fn a_single_matrix_has_no_frequency() {
    // A∞ row-major: 1-2 and 2-1 differ by 2 against a scale of sqrt(100 · 25) = 50.
    let a_inf = [100.0, 10.0, 12.0, 25.0];
    let asym = matrix_asymmetry(2, &a_inf, &[true; 4]).unwrap();
    assert!((asym.relative - 2.0 / 50.0).abs() < 1e-15, "{asym:?}");
    assert_eq!((asym.i, asym.k, asym.omega), (0, 1, None));
    assert!((asym.pair_relative - 2.0 / 12.0).abs() < 1e-15);
    assert!(!asym.symmetric);
    assert!(matrix_asymmetry(2, &a_inf, &[true, false, true, true]).is_none());
    // The survey checks the data's A∞ on the pairs whose A(ω) is checked.
    let flat: Vec<f64> = A.iter().flatten().flatten().copied().collect();
    let data =
        MatrixData::new(2, OMEGA.to_vec(), flat.clone(), flat, Some(a_inf.to_vec())).unwrap();
    assert_eq!(survey(&data, &[true; 4]).a_inf, Some(asym));
    assert_eq!(survey(&data2(A), &[true; 4]).a_inf, None);
}

#[test]
fn negative_damping_is_reported_per_dof_relative_to_its_peak() {
    let a = map(A, |i, k, _, v| if i == k { v } else { 1.0 });
    let flat: Vec<f64> = a.iter().flatten().flatten().copied().collect();
    let mut b: Vec<f64> = flat.iter().map(|v| v / 10.0).collect();
    b[3 * 3 + 2] = -0.8; // B_22 at 1.5 rad/s
    let data = MatrixData::new(2, OMEGA.to_vec(), flat, b, None).unwrap();
    let negligible_b = negligible(&data, Quantity::Damping, &[true; 4]);
    let checked: Vec<bool> = negligible_b.iter().map(|x| !x).collect();
    let found = negative_damping(&data, &checked);
    assert_eq!(found.len(), 1);
    assert_eq!(found[0].dof, 1);
    assert_eq!(found[0].omega, [1.5]);
    assert!((found[0].min - -0.8).abs() < 1e-15);
    assert!((found[0].min_relative - (-0.8 / 5.0)).abs() < 1e-12);
    // A DOF left unchecked is not reported.
    assert!(negative_damping(&data, &[true, true, true, false]).is_empty());
    assert_eq!(survey(&data, &[true; 4]).negative_damping, found);
}

#[test]
fn round_off_couplings_are_negligible() {
    // 1-2 is 1e-9 of sqrt(A11 A22), mesh noise of a symmetric body; 2-2 is real.
    let a = map(A, |i, k, _, v| match (i, k) {
        (0, 1) => 1e-7,
        (1, 0) => -1e-7,
        _ => v,
    });
    let data = data2(a);
    assert_eq!(negligible(&data, Quantity::AddedMass, &[true; 4]), [false, true, true, false]);
    assert_eq!(solver_noise(&data, &[true; 4]), [false, true, true, false]);
    // Undeclared couplings are never flagged; without its diagonals a pair is judged globally.
    assert_eq!(negligible(&data, Quantity::AddedMass, &[true, true, false, false]), [false; 4]);
    // A diagonal 1e-12 of the largest value is noise too (the yaw of a sphere).
    let tiny = data2(map(A, |i, k, _, v| if (i, k) == (1, 1) { v * 1e-12 } else { v }));
    assert_eq!(solver_noise(&tiny, &[true; 4]), [false, false, false, true]);
}

#[test]
fn the_survey_skips_noise_and_groups_wild_points_by_coupling() {
    // 3 DOFs at 30 frequencies: smooth diagonals, 1-2 noise, 3-3 with a spike in A and B,
    // 1-3 declared one way only.
    let n = 3;
    let omega: Vec<f64> = (1..=30).map(|l| 0.1 * f64::from(l)).collect();
    let smooth = |w: f64, c: f64| c * (1.0 + 0.3 * w - 0.02 * w * w);
    let mut a = vec![0.0; n * n * omega.len()];
    for (l, &w) in omega.iter().enumerate() {
        let mut set = |i: usize, k: usize, v: f64| a[(i * n + k) * omega.len() + l] = v;
        set(0, 0, smooth(w, 100.0));
        set(1, 1, smooth(w, 80.0));
        set(2, 2, smooth(w, 60.0) + if l == 12 { 20.0 } else { 0.0 });
        set(0, 1, 1e-9);
        set(1, 0, 1e-9);
        set(0, 2, smooth(w, 5.0));
    }
    let b: Vec<f64> = a.iter().map(|v| v / 10.0).collect();
    let data = MatrixData::new(n, omega.clone(), a, b, None).unwrap();
    let present = [true, true, true, true, true, false, false, false, true];
    let s = survey(&data, &present);
    assert_eq!(s.noise, [false, true, false, true, false, false, false, false, false]);
    assert_eq!(s.one_sided, [(0, 2)]);
    assert!(s.negative_damping.is_empty());
    let groups: Vec<(usize, usize, Quantity)> =
        s.wild_points.iter().map(|g| (g.i, g.k, g.quantity)).collect();
    assert_eq!(groups, [(2, 2, Quantity::AddedMass), (2, 2, Quantity::Damping)]);
    let p = &s.wild_points[0].points;
    assert_eq!(p.len(), 1, "{p:?}");
    assert_eq!((p[0].index, p[0].omega), (12, omega[12]));
    assert!((p[0].value - (smooth(omega[12], 60.0) + 20.0)).abs() < 1e-12);
    assert!((p[0].expected - smooth(omega[12], 60.0)).abs() < 1.0, "{p:?}");
    // The deviation is relative to the coupling's range, the spike included.
    let a33 = data.added_mass(2, 2);
    let range = a33.iter().copied().fold(f64::NEG_INFINITY, f64::max)
        - a33.iter().copied().fold(f64::INFINITY, f64::min);
    let deviation = (p[0].value - p[0].expected).abs();
    assert!((p[0].deviation_relative - deviation / range).abs() < 1e-12, "{p:?}");
    assert_eq!(wild_points(&data, Quantity::AddedMass, 2, 2), *p);
    // Only noise is declared both ways off the diagonal: nothing to compare.
    assert_eq!((s.a, s.b), (None, None));
}

#[test]
fn without_frequencies_every_declared_coupling_is_noise() {
    let s = Survey::without_frequencies(2, &[true, false, true, true]);
    assert_eq!(s.noise, [true, false, true, true]);
    assert_eq!(s.one_sided, [(0, 1)]);
    assert_eq!((s.a, s.b, s.a_inf), (None, None, None));
    assert!(s.negative_damping.is_empty() && s.wild_points.is_empty());
}

#[test]
fn no_memory_is_damping_negligible_against_omega_times_added_mass() {
    let omega = [0.5, 1.0, 1.5, 2.0];
    // The roll of a sphere: a constant added mass, damping at solver noise.
    let a = [1.7, 1.7, 1.7, 1.7];
    assert!(no_memory(&omega, &a, &[1e-9, -2e-9, 3e-9, 1e-9]));
    // A real kernel: |B| comparable with ω|A − A∞|.
    assert!(!no_memory(&omega, &a, &[0.1, 0.3, 0.2, 0.1]));
    // At the threshold: 1e-3 of max ω|A| = 3.4e-3.
    assert!(no_memory(&omega, &a, &[3.3e-3, 0.0, 0.0, 0.0]));
    assert!(!no_memory(&omega, &a, &[3.5e-3, 0.0, 0.0, 0.0]));
    // All zero is not "no memory" (it is a zero coupling).
    assert!(!no_memory(&omega, &[0.0; 4], &[0.0; 4]));
}

#[test]
fn a_non_physical_band_is_three_consecutive_negative_samples_beyond_one_percent() {
    let omega: Vec<f64> = (1..=10).map(|l| 0.2 * l as f64).collect();
    let mut b = vec![100.0; 10];
    // An isolated wild point, however deep, is not a band.
    b[2] = -50.0;
    assert_eq!(non_physical_band(&omega, &b), None);
    // Three consecutive samples at -0.5 % are solver noise.
    b[2] = 100.0;
    b[5..8].copy_from_slice(&[-0.3, -0.5, -0.2]);
    assert_eq!(non_physical_band(&omega, &b), None);
    // One of them at -2 %: a band, named.
    b[6] = -2.0;
    let band = non_physical_band(&omega, &b).expect("a band");
    assert_eq!((band.samples, band.worst, band.max), (3, -2.0, 100.0));
    assert!((band.lo - 1.2).abs() < 1e-12 && (band.hi - 1.6).abs() < 1e-12);
    assert_eq!(
        band.to_string(),
        "damping negative at 1.2000-1.6000 rad/s (3 samples), down to -2.0000e0 = -2.0 % of the largest"
    );
}
