//! The whole-matrix driver, the assembled MIMO system and its passivity.

use fdi_testkit::log_grid;

use super::{test_grid, test_kernel};
use crate::{
    CouplingOverride, MatrixData, MatrixModel, MatrixOptions, RadiationError, RationalFunction,
    identify_matrix, identify_matrix_with_progress,
};

/// A 6-DOF vessel: all diagonal couplings plus the symmetric pairs 1-5/5-1, 2-4/4-2, 3-5/5-3
/// (zero-based (0,4), (1,3), (2,4)), from known kernels; the other 24 couplings are zero.
/// `((i, k), K_ik, A∞_ik)` of a generated coupling.
type Truth = ((usize, usize), RationalFunction, f64);

fn vessel(with_a_inf: bool) -> (MatrixData, Vec<Truth>) {
    let omega = test_grid();
    let n = 6;
    let nf = omega.len();
    let mut truths = Vec::new();
    for i in 0..n {
        let k = test_kernel(2 + i % 4, true).num.scale(1.0 + i as f64);
        let den = test_kernel(2 + i % 4, true).den;
        truths.push(((i, i), RationalFunction::new(k, den), 1.0e7 * (1.0 + i as f64)));
    }
    for (i, k, order) in [(0usize, 4usize, 3usize), (1, 3, 4), (2, 4, 5)] {
        let kern = test_kernel(order, false);
        truths.push(((i, k), kern.clone(), -2.0e6));
        truths.push(((k, i), kern, -2.0e6));
    }
    let mut a = vec![0.0; n * n * nf];
    let mut b = vec![0.0; n * n * nf];
    let mut a_inf = vec![0.0; n * n];
    for ((i, k), kern, ainf) in &truths {
        a_inf[i * n + k] = *ainf;
        for (l, &w) in omega.iter().enumerate() {
            let v = kern.eval_jw(w);
            a[(i * n + k) * nf + l] = ainf + v.im / w;
            b[(i * n + k) * nf + l] = v.re;
        }
    }
    let data = MatrixData::new(n, omega, a, b, with_a_inf.then_some(a_inf)).unwrap();
    (data, truths)
}

fn strict() -> MatrixOptions {
    let mut o = MatrixOptions::default();
    o.diagonal.r2_threshold = 1.0 - 1e-10;
    o.off_diagonal.r2_threshold = 1.0 - 1e-10;
    o
}

#[test]
fn identifies_every_coupling_with_data_and_reports_the_zero_ones() {
    let (data, truths) = vessel(true);
    let m = identify_matrix(&data, &strict()).unwrap();
    assert_eq!(m.couplings.len(), truths.len());
    assert_eq!(m.zero_couplings.len(), 36 - truths.len());
    assert!(m.failures.is_empty() && m.skipped.is_empty());
    let keys: Vec<(usize, usize)> = m.couplings.iter().map(|c| (c.i, c.k)).collect();
    let mut sorted = keys.clone();
    sorted.sort();
    assert_eq!(keys, sorted);
    for ((i, k), kern, ainf) in &truths {
        let c = m.model(*i, *k).unwrap();
        assert_eq!(c.order, kern.den.degree().unwrap(), "coupling ({i}, {k})");
        assert_eq!(c.a_inf, *ainf);
        // Passivity is checked on the diagonal only, by default.
        assert_eq!(c.passivity.is_some(), i == k);
    }
}

#[test]
fn parallel_and_sequential_runs_are_identical() {
    let (data, _) = vessel(true);
    let mut o = MatrixOptions::default();
    let par = identify_matrix(&data, &o).unwrap();
    o.parallel = false;
    let seq = identify_matrix(&data, &o).unwrap();
    assert_eq!(par, seq);
}

#[test]
fn progress_is_reported_once_per_coupling() {
    let (data, _) = vessel(true);
    let o = MatrixOptions::default();
    let seen = std::sync::Mutex::new(Vec::new());
    let m = identify_matrix_with_progress(&data, &o, &|done, total| {
        seen.lock().unwrap().push((done, total));
    })
    .unwrap();
    let mut seen = seen.into_inner().unwrap();
    seen.sort_unstable();
    let n = m.couplings.len();
    assert_eq!(seen, (1..=n).map(|d| (d, n)).collect::<Vec<_>>());
    assert_eq!(m, identify_matrix(&data, &o).unwrap());
}

#[test]
fn without_a_inf_the_matrix_driver_estimates_it() {
    let (data, truths) = vessel(false);
    let m = identify_matrix(&data, &strict()).unwrap();
    for ((i, k), _, ainf) in &truths {
        let c = m.model(*i, *k).unwrap();
        assert!(c.a_inf_estimated);
        assert!((c.a_inf - ainf).abs() <= 1e-6 * ainf.abs(), "({i}, {k}): {} vs {ainf}", c.a_inf);
    }
}

#[test]
fn overrides_fix_orders_drop_points_restrict_ranges_and_skip() {
    let (data, _) = vessel(true);
    let mut o = MatrixOptions::default();
    let mut fixed = CouplingOverride::new(2, 2);
    fixed.fixed_order = Some(6);
    let mut dropped = CouplingOverride::new(0, 0);
    dropped.drop_indices = vec![0, 1, 2, 99];
    let mut ranged = CouplingOverride::new(1, 1);
    ranged.omega_range = Some((0.1, 5.0));
    let mut skip = CouplingOverride::new(4, 2);
    skip.skip = true;
    let mut starved = CouplingOverride::new(5, 5);
    starved.omega_range = Some((1.0, 1.05));
    o.overrides = vec![fixed, dropped, ranged, skip, starved];
    let m = identify_matrix(&data, &o).unwrap();
    assert_eq!(m.model(2, 2).unwrap().order, 6);
    assert_eq!(m.model(2, 2).unwrap().selection, crate::OrderSelection::Fixed);
    assert_eq!(m.model(0, 0).unwrap().n_freqs, data.omega().len() - 4);
    let r = m.model(1, 1).unwrap().omega_range;
    assert!(r.0 >= 0.1 && r.1 <= 5.0);
    assert_eq!(m.skipped, vec![(4, 2)]);
    assert!(m.model(4, 2).is_none());
    // Two frequencies cannot carry an order-2 model: that coupling fails, the others do not.
    assert_eq!(m.failures.len(), 1);
    assert_eq!((m.failures[0].i, m.failures[0].k), (5, 5));
    assert!(
        matches!(m.failures[0].error, RadiationError::TooFewFrequencies { order: 2, .. }),
        "{:?}",
        m.failures[0]
    );

    let mut bad = MatrixOptions::default();
    bad.overrides = vec![CouplingOverride::new(6, 0)];
    assert_eq!(
        identify_matrix(&data, &bad).unwrap_err().to_string(),
        "matrix data: override for coupling (6, 0) with 6 DOFs"
    );
    assert_eq!(
        identify_matrix(&data, &bad).unwrap_err(),
        RadiationError::OverrideOutOfRange { i: 6, k: 0, n_dofs: 6 }
    );
}

fn assembled_check(m: &MatrixModel) {
    let mimo = m.to_state_space();
    let sys = &mimo.system;
    let n = m.n_dofs;
    assert_eq!(sys.n_states, m.couplings.iter().map(|c| c.model.order).sum::<usize>());
    assert_eq!(mimo.states_per_dof.iter().sum::<usize>(), sys.n_states);
    // States grouped by motion DOF k, contiguous, in state order.
    let mut off = 0;
    let mut last_k = 0;
    for b in &mimo.blocks {
        assert_eq!(b.offset, off);
        assert!(b.k >= last_k);
        last_k = b.k;
        off += b.n_states;
    }
    for k in 0..n {
        let s: usize = mimo.blocks.iter().filter(|b| b.k == k).map(|b| b.n_states).sum();
        assert_eq!(mimo.states_per_dof[k], s);
    }
    assert!(sys.is_stable());
    for &w in &log_grid(1e-2, 1e2, 40) {
        let h = sys.eval_jw(w);
        for i in 0..n {
            for k in 0..n {
                let expected = m.model(i, k).map(|c| c.kernel.eval_jw(w)).unwrap_or_default();
                let scale =
                    m.model(i, k).map(|c| c.kernel.eval_jw(w).norm()).unwrap_or(1.0).max(1e-300);
                let d = (h[i * n + k] - expected).norm() / scale;
                assert!(d < 1e-8, "K_{i}{k}({w}): {} vs {expected} ({d:e})", h[i * n + k]);
            }
        }
    }
}

#[test]
fn assembled_state_space_reproduces_every_coupling() {
    let (data, _) = vessel(true);
    let m = identify_matrix(&data, &MatrixOptions::default()).unwrap();
    assembled_check(&m);
}

#[test]
fn mimo_passivity_is_the_minimum_eigenvalue_of_the_hermitian_part() {
    // Keep the diagonal and one symmetric pair (0,4)/(4,0): the Hermitian part of K(jω) is then
    // Re K (K symmetric) with one 2×2 block {0, 4} and singletons, whose eigenvalues are explicit.
    let (data, _) = vessel(true);
    let mut o = MatrixOptions::default();
    for (i, k) in [(1, 3), (3, 1), (2, 4), (4, 2)] {
        let mut s = CouplingOverride::new(i, k);
        s.skip = true;
        o.overrides.push(s);
    }
    let m = identify_matrix(&data, &o).unwrap();
    let grid = log_grid(1e-2, 1e2, 60);
    let p = m.mimo_passivity(&grid).unwrap();
    for (l, &w) in grid.iter().enumerate() {
        let re = |i: usize, k: usize| m.model(i, k).unwrap().kernel.eval_jw(w).re;
        let (a, b, d) = (re(0, 0), re(0, 4), re(4, 4));
        let block = 0.5 * (a + d) - (0.25 * (a - d) * (a - d) + b * b).sqrt();
        let singles = [1, 2, 3, 5].iter().map(|&i| re(i, i)).fold(f64::INFINITY, f64::min);
        let expected = block.min(singles);
        let scale = (a.abs() + d.abs() + b.abs()).max(singles.abs());
        assert!(
            (p.min_eigenvalue[l] - expected).abs() < 1e-9 * scale,
            "{w}: {} vs {expected}",
            p.min_eigenvalue[l]
        );
    }
    assert_eq!(p.min, p.min_eigenvalue.iter().copied().fold(f64::INFINITY, f64::min));
    assert_eq!(p.passive_on_grid, p.min >= 0.0);
    assert_eq!(m.mimo_passivity(&[]).unwrap_err(), RadiationError::EmptyGrid);
}

#[test]
fn matrix_data_validation_names_the_problem() {
    let omega = vec![0.5, 1.0];
    let e = MatrixData::new(2, omega.clone(), vec![0.0; 7], vec![0.0; 8], None).unwrap_err();
    assert_eq!(e.to_string(), "matrix data: added_mass has 7 values, expected 2*2*2 = 8");
    let e = MatrixData::new(2, omega.clone(), vec![0.0; 8], vec![0.0; 8], Some(vec![0.0; 3]))
        .unwrap_err();
    assert_eq!(e.to_string(), "matrix data: a_inf has 3 values, expected 4");
    let e = MatrixData::new(2, vec![1.0, 0.5], vec![0.0; 8], vec![0.0; 8], None).unwrap_err();
    assert_eq!(
        e.to_string(),
        "frequencies must be strictly increasing: index 1 has 0.5 rad/s after 1 rad/s"
    );
    let mut b = vec![0.0; 8];
    b[5] = f64::NAN;
    let e = MatrixData::new(2, omega.clone(), vec![0.0; 8], b, None).unwrap_err();
    assert_eq!(e.to_string(), "non-finite damping at index 5: NaN");
    // The variants carry the values.
    let e = MatrixData::new(0, omega.clone(), vec![], vec![], None).unwrap_err();
    assert_eq!(e, RadiationError::NoDofs);
    let e = MatrixData::new(2, omega.clone(), vec![0.0; 8], vec![0.0; 9], None).unwrap_err();
    assert_eq!(e, RadiationError::MatrixLength { what: "damping", got: 9, n_dofs: 2, n_freqs: 2 });
    let a_inf = Some(vec![1.0, f64::INFINITY, 0.0, 1.0]);
    let e = MatrixData::new(2, omega, vec![0.0; 8], vec![0.0; 8], a_inf).unwrap_err();
    assert_eq!(e, RadiationError::NonFiniteAInfEntry { index: 1, value: f64::INFINITY });
    assert_eq!(e.to_string(), "matrix data: a_inf[1] is inf");
}

/// A 2-DOF system whose couplings repeat each other: `K₂₂ = K₁₁` and `K₂₁ = −K₁₂` (as sway and
/// surge of a symmetric body), the repeats perturbed by `eps` relative.
fn repeating(eps: f64) -> MatrixData {
    let omega = test_grid();
    let nf = omega.len();
    let diag = test_kernel(3, true);
    let off = test_kernel(3, false);
    let mut a = vec![0.0; 4 * nf];
    let mut b = vec![0.0; 4 * nf];
    let blocks =
        [(0, &diag, 1.0, 1e7), (1, &off, 1.0, -2e6), (2, &off, -1.0, -2e6), (3, &diag, 1.0, 1e7)];
    for (idx, kern, sign, ainf) in blocks {
        let bump = if idx >= 2 { 1.0 + eps } else { 1.0 };
        for (l, &w) in omega.iter().enumerate() {
            let v = kern.eval_jw(w);
            a[idx * nf + l] = sign * bump * (ainf + v.im / w);
            b[idx * nf + l] = sign * bump * v.re;
        }
    }
    let a_inf = vec![1e7, -2e6, 2e6 * (1.0 + eps), 1e7 * (1.0 + eps)];
    MatrixData::new(2, omega, a, b, Some(a_inf)).unwrap()
}

#[test]
fn couplings_that_repeat_another_share_its_model_with_the_sign() {
    let m = identify_matrix(&repeating(0.0), &MatrixOptions::default()).unwrap();
    let (d1, d2) = (m.model(0, 0).unwrap(), m.model(1, 1).unwrap());
    assert_eq!(d1, d2);
    let (o12, o21) = (m.model(0, 1).unwrap(), m.model(1, 0).unwrap());
    assert_eq!(o12.kernel.den, o21.kernel.den);
    assert_eq!(o12.kernel.num, o21.kernel.num.scale(-1.0));
    assert_eq!(o12.a_inf, -o21.a_inf);
    assert_eq!((o12.r2_a, o12.r2_b, o12.order), (o21.r2_a, o21.r2_b, o21.order));
    // Below SHARE_TOLERANCE the data are the same coupling; well above it they are fitted on
    // their own (a fit to other data gives other coefficients).
    let near = identify_matrix(&repeating(1e-14), &MatrixOptions::default()).unwrap();
    assert_eq!(
        near.model(0, 1).unwrap().kernel.num,
        near.model(1, 0).unwrap().kernel.num.scale(-1.0)
    );
    let far = identify_matrix(&repeating(1e-6), &MatrixOptions::default()).unwrap();
    assert_ne!(far.model(0, 0).unwrap().kernel, far.model(1, 1).unwrap().kernel);
    assert_ne!(
        far.model(0, 1).unwrap().kernel.num,
        far.model(1, 0).unwrap().kernel.num.scale(-1.0)
    );
}

#[test]
fn hermitian_eigenvalues_are_those_of_the_complex_matrix() {
    use crate::Complex64;
    // [[2, j], [−j, 2]] has eigenvalues 1 and 3; a real diagonal entry stays as it is.
    let j = Complex64::new(0.0, 1.0);
    let two = Complex64::new(2.0, 0.0);
    let zero = Complex64::new(0.0, 0.0);
    let h = [two, j, zero, -j, two, zero, zero, zero, Complex64::new(-0.5, 0.0)];
    let ev = crate::matrix::hermitian_eigenvalues(&h, 3).unwrap();
    assert_eq!(ev.len(), 3);
    for (got, want) in ev.iter().zip([-0.5, 1.0, 3.0]) {
        assert!((got - want).abs() < 1e-14, "{ev:?}");
    }
}

/// The small-matrix path (Jacobi, up to 6 DOFs) gives the general solver's eigenvalues: on
/// random Hermitian matrices of every size it takes, and on matrices of known eigenvalues
/// with a double one and one 1e-12 of the others (a group just at the edge of passivity),
/// which it must resolve to the norm's rounding, not lose.
#[test]
fn small_hermitian_eigenvalues_agree_with_the_general_solver() {
    use crate::Complex64;
    use faer::Mat;
    let mut seed = 0x2545_f491_4f6c_dd1du64;
    let mut uniform = || {
        seed ^= seed << 13;
        seed ^= seed >> 7;
        seed ^= seed << 17;
        (seed >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
    };
    let general = |h: &[Complex64], m: usize| {
        let mut ev = Mat::<Complex64>::from_fn(m, m, |r, s| h[r * m + s])
            .self_adjoint_eigenvalues(faer::Side::Lower)
            .unwrap();
        ev.sort_by(f64::total_cmp);
        ev
    };
    for m in 1..=6 {
        for _ in 0..50 {
            let x: Vec<Complex64> =
                (0..m * m).map(|_| Complex64::new(uniform(), uniform())).collect();
            // A Hermitian matrix, and a unitary Q from the QR of a random one.
            let h: Vec<Complex64> =
                (0..m * m).map(|rs| x[rs] + x[(rs % m) * m + rs / m].conj()).collect();
            let got = crate::matrix::hermitian_eigenvalues(&h, m).unwrap();
            let want = general(&h, m);
            let norm = h.iter().map(|v| v.norm_sqr()).sum::<f64>().sqrt();
            for (g, w) in got.iter().zip(&want) {
                assert!((g - w).abs() <= 1e-14 * norm, "m = {m}: {got:?} vs {want:?}");
            }
            let q = Mat::<Complex64>::from_fn(m, m, |r, s| x[r * m + s]).qr().compute_Q();
            let known: Vec<f64> = (0..m).map(|r| [1.0, 1.0, 1e-12, -0.5, 2.0, -3.0][r]).collect();
            let d = Mat::<Complex64>::from_fn(m, m, |r, s| {
                Complex64::new(if r == s { known[r] } else { 0.0 }, 0.0)
            });
            let qdq = &q * &d * q.adjoint();
            let h: Vec<Complex64> = (0..m * m).map(|rs| qdq[(rs / m, rs % m)]).collect();
            let got = crate::matrix::hermitian_eigenvalues(&h, m).unwrap();
            let mut want = known.clone();
            want.sort_by(f64::total_cmp);
            for (g, w) in got.iter().zip(&want) {
                assert!((g - w).abs() <= 1e-14, "m = {m}: {got:?} vs {want:?}");
            }
        }
    }
}
