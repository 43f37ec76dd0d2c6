//! Balanced truncation: Gramians, Hankel values, the bound, the static correction, `compact`.

use faer::Mat;
use fdi_testkit::log_grid;

use super::{test_grid, test_kernel};
use crate::reduce::{self, balance, gramians, static_gain, zero_static_gain};
use crate::statespace::realize;
use crate::{
    Complex64, MatrixData, Polynomial, RationalFunction, Realization, StateSpace, pipeline,
};

/// The block sum of SISO realisations `(i, k, K_ik)` on `n` DOFs (the layout of
/// `MatrixModel::to_state_space`).
fn block_sum(n: usize, parts: &[(usize, usize, RationalFunction)]) -> StateSpace {
    let ss: Vec<(usize, usize, StateSpace)> = parts
        .iter()
        .map(|(i, k, kern)| (*i, *k, realize(kern, &kern.den.roots().unwrap())))
        .collect();
    let ns: usize = ss.iter().map(|p| p.2.n_states).sum();
    let mut a = vec![0.0; ns * ns];
    let mut b = vec![0.0; ns * n];
    let mut c = vec![0.0; n * ns];
    let mut off = 0;
    for (i, k, s) in &ss {
        let m = s.n_states;
        for r in 0..m {
            for q in 0..m {
                a[(off + r) * ns + off + q] = s.a[r * m + q];
            }
            b[(off + r) * n + k] = s.b[r];
            c[i * ns + off + r] = s.c[r];
        }
        off += m;
    }
    StateSpace {
        n_states: ns,
        n_inputs: n,
        n_outputs: n,
        a,
        b,
        c,
        d: vec![0.0; n * n],
        realization: Realization::Assembled,
    }
}

/// A 3 × 3 kernel matrix with the same 4 poles in every coupling and rank-one residues:
/// `K(s) = u vᵀ s/((s + 0.3)(s + 1.1)) + w zᵀ s/((s + 0.2)² + 0.81)`, McMillan degree 4,
/// block sum 36 states, `K(0) = 0`.
fn shared_pole_matrix() -> Vec<(usize, usize, RationalFunction)> {
    // Symmetric positive semidefinite residues: the diagonals are passive.
    let (u, w) = ([1.0, -0.4, 2.0], [0.3, 1.5, -1.0]);
    let (v, z) = (u, w);
    let d1 = &Polynomial::new(vec![0.3, 1.0]) * &Polynomial::new(vec![1.1, 1.0]);
    let n1 = Polynomial::new(vec![0.0, 1.0]);
    let d2 = Polynomial::new(vec![0.04 + 0.81, 0.4, 1.0]);
    let n2 = Polynomial::new(vec![0.0, 1.0]);
    let den = &d1 * &d2;
    let mut parts = Vec::new();
    for i in 0..3 {
        for k in 0..3 {
            let num = &(&n1 * &d2).scale(u[i] * v[k]) + &(&n2 * &d1).scale(w[i] * z[k]);
            parts.push((i, k, RationalFunction::new(num, den.clone())));
        }
    }
    parts
}

/// A vessel-like block sum: three diagonals and two cross couplings with different poles.
fn vessel_like() -> Vec<(usize, usize, RationalFunction)> {
    vec![
        (0, 0, test_kernel(4, true)),
        (1, 1, test_kernel(5, true)),
        (2, 2, test_kernel(3, true)),
        (0, 2, test_kernel(3, false)),
        (2, 0, test_kernel(3, false)),
    ]
}

fn mat(v: &[f64], r: usize, c: usize) -> Mat<f64> {
    Mat::<f64>::from_fn(r, c, |i, j| v[i * c + j])
}

fn fro(m: &Mat<f64>) -> f64 {
    m.norm_l2()
}

/// Largest singular value of a complex `n × n` row-major matrix.
fn sigma_max(m: &[Complex64], n: usize) -> f64 {
    let a = Mat::<Complex64>::from_fn(n, n, |i, j| m[i * n + j]);
    a.singular_values().unwrap()[0]
}

#[test]
fn gramians_solve_the_lyapunov_equations() {
    // Modal blocks, plus a coupling with a double pole realised in companion form.
    let mut parts = vessel_like();
    let double = &Polynomial::new(vec![0.25, 1.0, 1.0]) * &Polynomial::new(vec![1.0, 0.4, 1.0]);
    parts.push((1, 0, RationalFunction::new(Polynomial::new(vec![0.0, 2.0, 1.0]), double)));
    let ss = block_sum(3, &parts);
    let companion = realize(&parts[5].2, &parts[5].2.den.roots().unwrap());
    assert_eq!(companion.realization, Realization::BalancedCompanion);
    assert!(reduce::diagonal_blocks(ss.n_states, &ss.a).iter().any(|b| b.1 == 4));
    let g = gramians(&ss).unwrap();
    let n = ss.n_states;
    let (a, b, c) = (mat(&ss.a, n, n), mat(&ss.b, n, 3), mat(&ss.c, 3, n));
    let (p, q) = (mat(&g.controllability, n, n), mat(&g.observability, n, n));
    let bbt = &b * b.transpose();
    let ctc = c.transpose() * &c;
    let rp = &(&(&a * &p) + &(&p * a.transpose())) + &bbt;
    let rq = &(&(a.transpose() * &q) + &(&q * &a)) + &ctc;
    let scale_p = 2.0 * fro(&a) * fro(&p) + fro(&bbt);
    let scale_q = 2.0 * fro(&a) * fro(&q) + fro(&ctc);
    assert!(fro(&rp) <= 1e-12 * scale_p, "P residual {:e}", fro(&rp) / scale_p);
    assert!(fro(&rq) <= 1e-12 * scale_q, "Q residual {:e}", fro(&rq) / scale_q);
    // Symmetric and positive semidefinite.
    for r in 0..n {
        for s in 0..n {
            assert_eq!(p[(r, s)], p[(s, r)]);
        }
        assert!(p[(r, r)] >= 0.0 && q[(r, r)] >= 0.0);
    }
}

#[test]
fn shared_poles_reduce_to_the_mcmillan_degree() {
    let parts = shared_pole_matrix();
    let ss = block_sum(3, &parts);
    assert_eq!(ss.n_states, 36);
    let bal = balance(&ss).unwrap();
    let h = &bal.hankel;
    assert!(h[3] > 1e-3 * h[0], "σ₄/σ₁ = {:e}", h[3] / h[0]);
    assert!(h[4] < 1e-7 * h[0], "σ₅/σ₁ = {:e}", h[4] / h[0]);
    let t = bal.truncate(4);
    assert_eq!(t.system.n_states, 4);
    assert!(t.system.is_stable());
    let grid = log_grid(1e-3, 1e3, 400);
    let (mut err, mut peak) = (0.0f64, 0.0f64);
    for &w in &grid {
        let (full, red) = (ss.eval_jw(w), t.system.eval_jw(w));
        for (f, r) in full.iter().zip(&red) {
            err = err.max((f - r).norm());
            peak = peak.max(f.norm());
        }
    }
    assert!(err < 1e-10 * peak, "relative error {:e}", err / peak);
    // The truth has K(0) = 0 and so has the minimal realisation, to roundoff.
    let k0 = static_gain(&t.system).unwrap();
    assert!(k0.iter().all(|v| v.abs() < 1e-10 * peak), "{k0:?}");
}

#[test]
fn the_error_bound_holds_on_a_dense_grid() {
    let ss = block_sum(3, &vessel_like());
    let bal = balance(&ss).unwrap();
    assert!(bal.hankel.windows(2).all(|w| w[0] >= w[1]));
    let grid = log_grid(1e-3, 1e3, 2000);
    let full: Vec<Vec<Complex64>> = ss.frequency_response(&grid);
    for r in 1..bal.rank {
        let t = bal.truncate(r);
        assert!(t.system.is_stable(), "order {r} unstable");
        assert_eq!(t.system.d, vec![0.0; 9]);
        let red = t.system.frequency_response(&grid);
        let worst = full
            .iter()
            .zip(&red)
            .map(|(f, g)| {
                let e: Vec<Complex64> = f.iter().zip(g).map(|(x, y)| x - y).collect();
                sigma_max(&e, 3)
            })
            .fold(0.0f64, f64::max);
        assert!(
            worst <= t.bound * (1.0 + 1e-9),
            "order {r}: error {worst:e} > bound {:e}",
            t.bound
        );
        // The bound is not vacuous: the largest error is at least the first discarded value.
        assert!(worst >= bal.hankel[r] * 0.999, "order {r}: {worst:e} < σ = {:e}", bal.hankel[r]);
    }
}

#[test]
fn the_static_correction_restores_a_zero_at_the_origin() {
    let ss = block_sum(3, &vessel_like());
    let bal = balance(&ss).unwrap();
    let peak = log_grid(1e-2, 1e2, 200)
        .iter()
        .map(|&w| ss.eval_jw(w).iter().fold(0.0f64, |s, v| s.max(v.norm())))
        .fold(0.0f64, f64::max);
    for r in [2, 4, 6] {
        let mut sys = bal.truncate(r).system;
        let before = zero_static_gain(&mut sys).unwrap();
        assert!(before > 1e-8 * peak, "order {r}: K(0) already zero, the test tests nothing");
        let k0 = static_gain(&sys).unwrap();
        assert!(k0.iter().all(|v| v.abs() <= 1e-12 * peak), "order {r}: {k0:?}");
        assert!(sys.is_stable());
        assert_eq!(sys.d, vec![0.0; 9]);
    }
}

#[test]
fn an_unstable_system_is_refused() {
    let mut ss = block_sum(3, &vessel_like());
    assert!(gramians(&ss).is_ok());
    // Mirror the first 2×2 block into the right half-plane (the Lyapunov equation is still
    // solvable, but its solution is no Gramian).
    let n = ss.n_states;
    ss.a[0] = -ss.a[0];
    ss.a[n + 1] = -ss.a[n + 1];
    assert!(matches!(gramians(&ss), Err(crate::RadiationError::Reduction { .. })));
    assert!(balance(&ss).is_err());
}

/// Data of a 3-DOF body with the shared-pole kernel matrix and A∞ given.
pub(super) fn shared_pole_data() -> MatrixData {
    let parts = shared_pole_matrix();
    let omega = test_grid();
    let (n, nf) = (3, omega.len());
    let mut a = vec![0.0; n * n * nf];
    let mut b = vec![0.0; n * n * nf];
    let mut a_inf = vec![0.0; n * n];
    for (i, k, kern) in &parts {
        // Physical units apart: DOF 2 is a rotation (×100 per index).
        let s = 1.0e6 * 100f64.powi(((*i == 2) as i32) + ((*k == 2) as i32));
        a_inf[i * n + k] = 3.0 * s * if i == k { 1.0 } else { 0.1 };
        for (l, &w) in omega.iter().enumerate() {
            let v = kern.eval_jw(w) * s;
            a[(i * n + k) * nf + l] = a_inf[i * n + k] + v.im / w;
            b[(i * n + k) * nf + l] = v.re;
        }
    }
    MatrixData::new(n, omega, a, b, Some(a_inf)).unwrap()
}

#[test]
fn compact_finds_the_shared_poles_of_an_identification() {
    let data = shared_pole_data();
    let mut plan = pipeline::Plan::default();
    plan.parallel = false;
    let id = pipeline::run(&data, None, &plan).unwrap();
    let full = id.matrix.to_state_space().system.n_states;
    let out = id
        .compaction(&data, &reduce::CompactOptions::new(reduce::DEFAULT_TOLERANCE, None))
        .unwrap();
    assert!(out.reduced);
    assert_eq!(out.full_states, full);
    // Each coupling is fitted on its own (poles equal to fitting accuracy, a weak coupling at a
    // lower order), so the identification is not exactly of degree 4; still far below the sum.
    assert_eq!(id.matrix.couplings.len(), 9);
    assert!(out.states() <= 12 && 2 * out.states() <= full, "{} states of {full}", out.states());
    assert_eq!(out.couplings.len(), id.matrix.couplings.len());
    for c in &out.couplings {
        assert!(c.after() >= c.before() - reduce::DEFAULT_TOLERANCE, "{c:?}");
        assert!(c.after() > 0.99, "{c:?}");
    }
    assert!(out.system.is_stable());
    assert_eq!(out.system.d, vec![0.0; 9]);
    let k0 = static_gain(&out.system).unwrap();
    let peak = data.damping(2, 2).iter().fold(0.0f64, |s, v| s.max(v.abs()));
    assert!(k0.iter().all(|v| v.abs() <= 1e-10 * peak), "{k0:?}");
    // A tolerance of zero and another grid are handled.
    assert!(id.compaction(&data, &reduce::CompactOptions::new(f64::NAN, None)).is_err());
    let other = data.thinned(10).unwrap();
    assert!(id.compaction(&other, &reduce::CompactOptions::new(0.005, None)).is_err());
}

#[test]
fn the_modal_form_of_a_truncation_is_the_same_system() {
    let ss = block_sum(3, &vessel_like());
    let bal = balance(&ss).unwrap();
    let grid = log_grid(1e-3, 1e3, 300);
    for r in [3, 6, 9] {
        let t = bal.truncate(r).system;
        let m = reduce::to_modal(&t).unwrap();
        assert_eq!(m.realization, Realization::Modal);
        // Block diagonal with 1×1 and rotation 2×2 blocks.
        assert!(reduce::diagonal_blocks(r, &m.a).iter().all(|b| b.1 <= 2));
        let (mut err, mut peak) = (0.0f64, 0.0f64);
        for &w in &grid {
            for (x, y) in t.eval_lu(w).iter().zip(&m.eval_jw(w)) {
                err = err.max((x - y).norm());
                peak = peak.max(x.norm());
            }
        }
        assert!(err <= 1e-10 * peak, "order {r}: {:e}", err / peak);
    }
}

#[test]
fn a_coupling_at_the_floor_stays_there_and_one_below_loses_at_most_the_tolerance() {
    let data = shared_pole_data();
    let mut plan = pipeline::Plan::default();
    plan.parallel = false;
    let id = pipeline::run(&data, None, &plan).unwrap();
    let mut options = reduce::CompactOptions::default();
    for floor in [0.9999, 0.99999] {
        options.floor = Some(floor);
        let out = id.compaction(&data, &options).unwrap();
        for c in &out.couplings {
            if c.before() >= floor {
                assert!(c.after() >= floor, "floor {floor}: {c:?}");
            } else {
                assert!(c.after() >= c.before() - options.tolerance, "floor {floor}: {c:?}");
            }
        }
        if !out.reduced {
            assert_eq!(out.system, id.matrix.to_state_space().system);
        }
    }
    // A floor no coupling meets asks only the tolerance of every one: as no floor.
    options.floor = Some(1.5);
    let high = id.compaction(&data, &options).unwrap();
    let none = id.compaction(&data, &reduce::CompactOptions::new(options.tolerance, None)).unwrap();
    assert_eq!(high.system, none.system);
    options.floor = Some(f64::INFINITY);
    assert!(id.compaction(&data, &options).is_err());
}
