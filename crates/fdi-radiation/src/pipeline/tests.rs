//! The pipeline on a synthetic 3-DOF body: selection, A∞ source, sample sets, cleaning, notes,
//! errors and the report's numbers.

#![allow(clippy::field_reassign_with_default, clippy::float_cmp)]

use crate::tests::{test_grid, test_kernel};
use crate::{MatrixData, PassivityMode, RationalFunction};

use super::*;

/// A∞ of the diagonals of [`body`]: small enough that the kernels carry memory against ω·A
/// (see `survey::NO_MEMORY`).
const DIAG_A_INF: f64 = 1.0e3;

/// A known kernel of coupling `(i, k)`.
type Truth = ((usize, usize), RationalFunction);

/// Three DOFs: diagonals of orders 2, 3, 4 (the last passive by construction), a real 1-3/3-1 coupling, and 1-2/2-1 at 1e-6 of
/// the diagonals (solver noise); the other couplings are zero. Returns the data and the kernels.
/// A physical order-4 diagonal: two damped resonators in parallel,
/// `K = c₁ s/Q₁ + c₂ s/Q₂`, each term with `Re K(jω) ≥ 0`.
fn passive_order_4() -> RationalFunction {
    use crate::Polynomial;
    let q1 = Polynomial::new(vec![0.36, 2.0 * 0.35 * 0.6, 1.0]);
    let q2 = Polynomial::new(vec![3.24, 2.0 * 0.25 * 1.8, 1.0]);
    let (c1, c2) = (2.0e6, 3.0e6);
    let num = &q2.scale(c1).shift_up(1) + &q1.scale(c2).shift_up(1);
    RationalFunction::new(num, &q1 * &q2)
}

fn body(with_a_inf: bool) -> (MatrixData, Vec<Truth>) {
    let omega = test_grid();
    let (n, nf) = (3, omega.len());
    let mut truths: Vec<Truth> = Vec::new();
    for i in 0..2 {
        truths.push(((i, i), test_kernel(2 + i, true)));
    }
    truths.push(((2, 2), passive_order_4()));
    let off = test_kernel(3, false);
    truths.push(((0, 2), off.clone()));
    truths.push(((2, 0), off));
    let tiny = test_kernel(2, true);
    let tiny = RationalFunction::new(tiny.num.scale(1e-6), tiny.den);
    truths.push(((0, 1), tiny.clone()));
    truths.push(((1, 0), tiny));
    let (mut a, mut b, mut a_inf) =
        (vec![0.0; n * n * nf], vec![0.0; n * n * nf], vec![0.0; n * n]);
    for ((i, k), kern) in &truths {
        let ainf = if i == k { DIAG_A_INF } else { 1.0e3 };
        a_inf[i * n + k] = ainf;
        for (l, &w) in omega.iter().enumerate() {
            let v = kern.eval_jw(w);
            a[(i * n + k) * nf + l] = ainf + v.im / w;
            b[(i * n + k) * nf + l] = v.re;
        }
    }
    (MatrixData::new(n, omega, a, b, with_a_inf.then_some(a_inf)).unwrap(), truths)
}

fn fitted(id: &Identification) -> Vec<(usize, usize)> {
    id.matrix.couplings.iter().map(|c| (c.i, c.k)).collect()
}

#[test]
fn all_leaves_out_solver_noise_and_says_so() {
    let (data, _) = body(true);
    let id = run(&data, None, &Plan::default()).unwrap();
    assert_eq!(fitted(&id), [(0, 0), (0, 2), (1, 1), (2, 0), (2, 2)], "{:?}", id.notes);
    // The tiny pair and the declared all-zero pair are noise.
    assert_eq!(id.notes[0], Note::SolverNoise { couplings: vec![(0, 1), (1, 0), (1, 2), (2, 1)] });
    // The off-diagonal pair is strong enough that the data are not passive as a matrix; the
    // models are then as passive as the data, and the notes say so.
    assert!(
        id.notes[1..].iter().all(|n| matches!(
            n,
            Note::DataNotPassive { .. } | Note::MatrixNotPassive { data_limited: true, .. }
        )),
        "{:?}",
        id.notes
    );
    let whole = id.whole_matrix.as_ref().unwrap();
    assert!(whole.acceptable() && whole.enforcement.is_none(), "{whole:?}");
    assert!(!id.a_inf_estimated);
    for c in &id.matrix.couplings {
        assert!(c.model.r2_a.min(c.model.r2_b) > 0.99 && c.model.stable, "{}-{}", c.i, c.k);
        // Every sample is kept and the model was fitted to exactly those.
        let job = id.job(c.i, c.k).unwrap();
        assert_eq!(job.samples.kept.len(), data.omega().len());
        assert_eq!(c.model.n_freqs, job.samples.kept.len());
    }
    let mut plan = Plan::default();
    plan.selection = Selection::Diagonal;
    let id = run(&data, None, &plan).unwrap();
    assert_eq!(fitted(&id), [(0, 0), (1, 1), (2, 2)]);
    assert!(!id.notes.iter().any(|n| matches!(n, Note::SolverNoise { .. })), "{:?}", id.notes);
}

#[test]
fn a_list_fits_what_it_names_and_refuses_a_coupling_without_data() {
    let (data, _) = body(true);
    let mut plan = Plan::default();
    // Noise is fitted when named; duplicates count once.
    plan.selection = Selection::List(vec![(1, 0), (2, 2), (1, 0)]);
    let id = run(&data, None, &plan).unwrap();
    assert_eq!(fitted(&id), [(1, 0), (2, 2)]);
    plan.selection = Selection::List(vec![(2, 2), (1, 2)]);
    assert_eq!(run(&data, None, &plan).unwrap_err(), PlanError::NoData { i: 1, k: 2 });
    // A coupling the data do not declare has no data even if its values are nonzero.
    let mut present = vec![true; 9];
    present[2 * 3 + 2] = false;
    plan.selection = Selection::List(vec![(2, 2)]);
    assert_eq!(run(&data, Some(&present), &plan).unwrap_err(), PlanError::NoData { i: 2, k: 2 });
    plan.selection = Selection::All;
    assert!(!fitted(&run(&data, Some(&present), &plan).unwrap()).contains(&(2, 2)));
}

#[test]
fn a_inf_is_estimated_when_absent_and_refused_when_demanded() {
    let (data, _) = body(false);
    let mut plan = Plan::default();
    plan.selection = Selection::List(vec![(0, 0)]);
    let id = run(&data, None, &plan).unwrap();
    assert!(id.a_inf_estimated);
    assert_eq!(id.notes, [Note::AInfEstimated]);
    let m = id.matrix.model(0, 0).unwrap();
    assert!(
        m.a_inf_estimated && (m.a_inf - DIAG_A_INF).abs() < 1e-3 * DIAG_A_INF,
        "A∞ {}",
        m.a_inf
    );
    plan.a_inf = AInf::Given;
    assert_eq!(run(&data, None, &plan).unwrap_err(), PlanError::NoAInf);
    // Asked for explicitly, the estimate is not a note.
    let (data, _) = body(true);
    plan.a_inf = AInf::Estimate;
    let id = run(&data, None, &plan).unwrap();
    assert!(id.a_inf_estimated && id.notes.is_empty());
}

#[test]
fn drops_and_ranges_make_one_sample_set_that_the_fit_uses() {
    let (data, _) = body(true);
    let omega = data.omega().to_vec();
    let mut plan = Plan::default();
    plan.selection = Selection::List(vec![(0, 0), (2, 2)]);
    plan.wmax = Some(omega[80]);
    plan.couplings.push(CouplingRequest {
        coupling: (2, 2),
        wmin: Some(omega[10]),
        drops: vec![omega[20] * 1.001, omega[20]],
        order: Some(5),
        label: "[coupling.\"3-3\"]".into(),
        ..Default::default()
    });
    plan.drops.push(DropRequest {
        coupling: None,
        omega: omega[40],
        label: "--drop *@x".into(),
        reason: None,
    });
    plan.drops.push(DropRequest {
        coupling: Some((0, 0)),
        omega: omega[5],
        label: "--drop 1-1@x".into(),
        reason: None,
    });
    let id = run(&data, None, &plan).unwrap();
    let s00 = &id.job(0, 0).unwrap().samples;
    assert_eq!(s00.range, Some((0.0, omega[80])));
    assert_eq!(s00.removed, [(5, Removal::User), (40, Removal::User)]);
    assert_eq!(s00.kept.len(), 81 - 2);
    assert!(s00.kept.iter().all(|&f| f <= 80 && f != 5 && f != 40));
    let s22 = &id.job(2, 2).unwrap().samples;
    assert_eq!(s22.range, Some((omega[10], omega[80])));
    assert_eq!(s22.removed, [(20, Removal::Configuration), (40, Removal::User)]);
    assert_eq!(s22.kept.len(), 71 - 2);
    let m22 = id.matrix.model(2, 2).unwrap();
    assert_eq!((m22.order, m22.n_freqs), (5, 69));
    assert_eq!(m22.omega_range, (omega[10], omega[80]));
    assert_eq!(Removal::Configuration.to_string(), "dropped by the configuration");
}

#[test]
fn requests_that_do_not_fit_the_data_are_refused_with_their_label() {
    let (data, _) = body(true);
    let omega = data.omega().to_vec();
    let mut plan = Plan::default();
    plan.selection = Selection::List(vec![(0, 0)]);
    plan.orders.push(OrderRequest { coupling: (1, 1), order: 3, label: "--order 2-2=3".into() });
    assert_eq!(
        run(&data, None, &plan).unwrap_err().to_string(),
        "--order 2-2=3 names coupling 2-2, which is not among the couplings fitted"
    );
    plan.orders.clear();
    plan.wmin = Some(2.0);
    plan.wmax = Some(1.0);
    assert_eq!(
        run(&data, None, &plan).unwrap_err(),
        PlanError::EmptyRange { i: 0, k: 0, lo: 2.0, hi: 1.0 }
    );
    plan.wmin = None;
    plan.wmax = None;
    for w in [omega[3] * 1.01, f64::NAN, f64::INFINITY, -omega[3]] {
        plan.drops = vec![DropRequest {
            coupling: None,
            omega: w,
            label: "--drop *@w".into(),
            reason: None,
        }];
        let err = run(&data, None, &plan).unwrap_err();
        assert!(matches!(err, PlanError::NoSampleNear { .. }), "{w}: {err:?}");
    }
    plan.drops =
        vec![DropRequest { coupling: None, omega: 1.013, label: "--drop x".into(), reason: None }];
    let nearest =
        *omega.iter().min_by(|a, b| (*a - 1.013).abs().total_cmp(&(*b - 1.013).abs())).unwrap();
    assert_eq!(
        run(&data, None, &plan).unwrap_err(),
        PlanError::NoSampleNear { label: "--drop x".into(), omega: 1.013, nearest }
    );
}

#[test]
fn cleaning_removes_a_spike_and_records_why() {
    let (data, _) = body(true);
    let (n, nf) = (3, data.omega().len());
    let omega = data.omega().to_vec();
    let mut a: Vec<f64> =
        (0..n * n).flat_map(|ik| data.added_mass(ik / n, ik % n).to_vec()).collect();
    let b: Vec<f64> = (0..n * n).flat_map(|ik| data.damping(ik / n, ik % n).to_vec()).collect();
    let a_inf: Vec<f64> = (0..n * n).map(|ik| data.a_inf(ik / n, ik % n).unwrap()).collect();
    // A wild point in A_22 at sample 50: the added mass doubled.
    let f = (n + 1) * nf + 50;
    a[f] += (a[f] - DIAG_A_INF).abs().max(0.1 * DIAG_A_INF) * 5.0;
    let data = MatrixData::new(n, omega.clone(), a, b, Some(a_inf)).unwrap();
    let mut plan = Plan::default();
    plan.selection = Selection::Diagonal;
    plan.auto_clean = true;
    let id = run(&data, None, &plan).unwrap();
    let s11 = &id.job(1, 1).unwrap().samples;
    assert_eq!(s11.removed.len(), 1, "{:?}", s11.removed);
    assert_eq!(s11.removed[0].0, 50);
    assert!(matches!(s11.removed[0].1, Removal::WildPoint(_)));
    assert!(s11.removed[0].1.to_string().starts_with("auto-clean: spike in A"));
    let wild: Vec<_> = id.wild_points().filter(|w| w.0 < 2).collect();
    assert_eq!(wild, [(1, 1, omega[50])]);
    assert!(id.job(0, 0).unwrap().samples.removed.is_empty());
    let m = id.matrix.model(1, 1).unwrap();
    assert!(m.r2_a > 0.99 && m.n_freqs == nf - 1);
}

#[test]
fn non_passive_diagonals_are_a_note_only_when_merely_checked() {
    let (data, _) = body(true);
    // A low fixed order on the order-4 diagonal misses it; whether passive or not, the note
    // must agree with the models.
    let mut plan = Plan::default();
    plan.passivity = PassivityMode::Check;
    plan.selection = Selection::Diagonal;
    plan.orders.push(OrderRequest { coupling: (2, 2), order: 2, label: "o".into() });
    let id = run(&data, None, &plan).unwrap();
    let not_passive: Vec<(usize, usize)> = id
        .matrix
        .couplings
        .iter()
        .filter(|c| c.model.passivity.as_ref().is_some_and(|p| !p.passive))
        .map(|c| (c.i, c.k))
        .collect();
    let noted = id.notes.iter().any(|n| matches!(n, Note::NotPassive { .. }));
    assert_eq!(noted, !not_passive.is_empty());
    plan.passivity = PassivityMode::Enforce;
    let id = run(&data, None, &plan).unwrap();
    assert!(!id.notes.iter().any(|n| matches!(n, Note::NotPassive { .. })));
    assert!(id.matrix.couplings.iter().all(|c| c.model.passivity.as_ref().unwrap().passive));
}

#[test]
fn diagnostics_follow_the_sample_sets_and_reach_beyond_the_data() {
    let (data, truths) = body(true);
    let omega = data.omega().to_vec();
    let mut plan = Plan::default();
    plan.selection = Selection::List(vec![(0, 0), (0, 2)]);
    plan.drops.push(DropRequest {
        coupling: None,
        omega: omega[7],
        label: "d".into(),
        reason: None,
    });
    let id = run(&data, None, &plan).unwrap();
    let d = diagnostics(&data, &id);
    assert_eq!(d.couplings.len(), 2);
    for c in &d.couplings {
        assert_eq!(c.omega.len(), omega.len() - 1);
        assert!(!c.omega.contains(&omega[7]));
        assert_eq!(c.removed.len(), 1);
        assert_eq!(c.removed[0].omega, omega[7]);
        assert_eq!(c.removed[0].damping, data.damping(c.i, c.k)[7]);
        let grid = &c.reconstruction.omega;
        assert!((grid[0] - omega[0] / 10.0).abs() < 1e-12 * omega[0]);
        assert!((grid[grid.len() - 1] - omega[omega.len() - 1] * 10.0).abs() < 1e-9);
        // The model follows the true kernel beyond the samples too.
        let truth = &truths.iter().find(|t| t.0 == (c.i, c.k)).unwrap().1;
        let scale = grid.iter().map(|&w| truth.eval_jw(w).norm()).fold(0.0, f64::max);
        for (w, kh) in grid.iter().zip(&c.reconstruction.kernel) {
            assert!((kh - truth.eval_jw(*w)).norm() < 1e-3 * scale, "{}-{} at {w}", c.i, c.k);
        }
        assert!(c.impulse.normalized_difference < 0.05, "{}", c.impulse.normalized_difference);
    }
    // DOF 3 has no diagonal model here: no whole matrix to test, so nothing to plot.
    assert!(d.mimo.is_none() && id.whole_matrix.is_none());
    let all = run(&data, None, &Plan::default()).unwrap();
    let mimo = diagnostics(&data, &all).mimo.unwrap();
    assert_eq!(mimo.omega.len(), 200);
    // The plotted values are the exact test's relative eigenvalues.
    let whole = all.whole_matrix.as_ref().unwrap();
    assert_eq!(
        mimo.min_eigenvalue,
        crate::mimo::min_eigenvalues(&all.matrix, &whole.scale, &mimo.omega)
    );
}

#[test]
fn couplings_without_memory_are_left_out_with_their_added_mass() {
    // Two DOFs: a real heave-like diagonal and a diagonal whose added mass is constant and
    // whose damping is noise (the roll of a sphere about its centre).
    let omega = test_grid();
    let nf = omega.len();
    let k = passive_order_4();
    let mut a = vec![0.0; 4 * nf];
    let mut b = vec![0.0; 4 * nf];
    for (l, &w) in omega.iter().enumerate() {
        let v = k.eval_jw(w);
        a[l] = DIAG_A_INF + v.im / w;
        b[l] = v.re;
        a[3 * nf + l] = 1.7;
        b[3 * nf + l] = 1e-9 * (l as f64).sin();
    }
    let data = MatrixData::new(2, omega, a, b, Some(vec![DIAG_A_INF, 0.0, 0.0, 1.7])).unwrap();
    let id = run(&data, None, &Plan::default()).unwrap();
    assert_eq!(fitted(&id), [(0, 0)]);
    assert!(id.notes.contains(&Note::NoMemory { couplings: vec![(1, 1)] }), "{:?}", id.notes);
    assert!(id.left_out.contains(&LeftOut {
        i: 1,
        k: 1,
        class: CouplingClass::NoMemory { added_mass: 1.7 }
    }));
    assert_ne!(id.verdict(), Verdict::Fail);
}

/// A random passive kernel: two or three damped resonators in parallel (each `c s/Q` with
/// `Re ≥ 0` on the axis).
fn random_passive(rng: &mut fdi_testkit::Rng) -> RationalFunction {
    use crate::Polynomial;
    let n = 2 + (rng.uniform() * 2.0) as usize;
    let terms: Vec<(f64, Polynomial)> = (0..n)
        .map(|_| {
            let (wn, zeta) = (rng.range(0.3, 2.0), rng.range(0.15, 0.6));
            (rng.range(0.5, 2.0) * 1e5, Polynomial::new(vec![wn * wn, 2.0 * zeta * wn, 1.0]))
        })
        .collect();
    let den = terms.iter().fold(Polynomial::constant(1.0), |d, (_, q)| &d * q);
    let mut num = Polynomial::zero();
    for (j, (c, _)) in terms.iter().enumerate() {
        let others = terms
            .iter()
            .enumerate()
            .filter(|&(m, _)| m != j)
            .fold(Polynomial::constant(1.0), |d, (_, (_, q))| &d * q);
        num = &num + &others.scale(*c).shift_up(1);
    }
    RationalFunction::new(num, den)
}

#[test]
fn a_corrupted_band_does_not_pull_the_model_outside_it() {
    let omega = fdi_testkit::log_grid(0.1, 5.0, 60);
    let nf = omega.len();
    let mut rng = fdi_testkit::Rng::new(20261216);
    let mut plan = Plan::default();
    plan.auto_clean = true;
    // Clean data of these kernels are fitted to R² ≥ 0.9999: what is left is the band's pull.
    plan.options.r2_threshold = 0.9999;
    for case in 0..12 {
        let k = random_passive(&mut rng);
        let start = 15 + (rng.uniform() * 30.0) as usize;
        let band = start..start + 3;
        let bmax = omega.iter().map(|&w| k.eval_jw(w).re).fold(0.0, f64::max);
        let fit = |corrupt: bool| {
            let (mut a, mut b) = (vec![0.0; nf], vec![0.0; nf]);
            for (l, &w) in omega.iter().enumerate() {
                let v = k.eval_jw(w);
                a[l] = DIAG_A_INF + v.im / w;
                b[l] = v.re;
                if corrupt && band.contains(&l) {
                    // An irregular frequency: damping off by half its peak, added mass by 20 %.
                    b[l] += 0.5 * bmax;
                    a[l] *= 1.2;
                }
            }
            let data = MatrixData::new(1, omega.clone(), a, b, Some(vec![DIAG_A_INF])).unwrap();
            run(&data, None, &plan).unwrap()
        };
        let (clean, dirty) = (fit(false), fit(true));
        let removed: Vec<usize> =
            dirty.job(0, 0).unwrap().samples.removed.iter().map(|r| r.0).collect();
        assert!(
            band.clone().all(|l| removed.contains(&l)),
            "case {case}: {removed:?} misses {band:?}"
        );
        // The largest error against the true kernel at the samples and between them, relative
        // to max |K|.
        let kmax = omega.iter().map(|&w| k.eval_jw(w).norm()).fold(0.0, f64::max);
        // Outside the samples cleaning removed (the band and the neighbours it took with it),
        // one sample of margin on each side.
        let (lo, hi) = (removed[0], removed[removed.len() - 1]);
        let worst = |id: &Identification| {
            let m = id.matrix.model(0, 0).expect("fitted");
            (0..nf - 1)
                .filter(|&l| l + 2 < lo || l > hi + 1)
                .flat_map(|l| [omega[l], (omega[l] * omega[l + 1]).sqrt()])
                .map(|w| (m.kernel.eval_jw(w) - k.eval_jw(w)).norm() / kmax)
                .fold(0.0, f64::max)
        };
        let (e_clean, e_dirty) = (worst(&clean), worst(&dirty));
        assert!(
            e_dirty <= 1.5 * e_clean + 3e-2,
            "case {case}: |ΔK| {e_dirty:.3e} of max |K| with the band, {e_clean:.3e} without"
        );
    }
}

#[test]
fn data_without_any_coupling_to_fit_is_an_error() {
    let (data, _) = body(true);
    let n = data.n_dofs();
    let nf = data.n_freqs();
    let zeros = vec![0.0; n * n * nf];
    let zero = MatrixData::new(n, data.omega().to_vec(), zeros.clone(), zeros, None).unwrap();
    let e = run(&zero, None, &Plan::default()).unwrap_err();
    assert_eq!(e, PlanError::NothingToFit { n_couplings: 9, declared: 9, noise: 9 });
    assert!(
        e.to_string().starts_with("no coupling has radiation data to fit: all 9 couplings"),
        "{e}"
    );
    // Nothing declared at all.
    let e = run(&data, Some(&[false; 9]), &Plan::default()).unwrap_err();
    assert_eq!(
        e.to_string(),
        "no coupling has radiation data to fit: the data hold none of the 9 couplings"
    );
}

#[test]
fn a_corrupt_frequency_span_is_refused_and_a_range_avoids_it() {
    let (data, _) = body(true);
    let n = data.n_dofs();
    let nf = data.n_freqs();
    // A first sample at 6e-300 rad/s (a period of 1e300 s), values copied from the next one.
    let mut omega = data.omega().to_vec();
    omega.insert(0, 2.0 * std::f64::consts::PI / 1e300);
    let widen = |v: &dyn Fn(usize, usize) -> Vec<f64>| -> Vec<f64> {
        (0..n * n)
            .flat_map(|c| {
                let col = v(c / n, c % n);
                std::iter::once(col[0]).chain(col).collect::<Vec<_>>()
            })
            .collect()
    };
    let a = widen(&|i, k| data.added_mass(i, k).to_vec());
    let b = widen(&|i, k| data.damping(i, k).to_vec());
    let a_inf: Vec<f64> = (0..n * n).map(|c| data.a_inf(c / n, c % n).unwrap()).collect();
    let bad = MatrixData::new(n, omega.clone(), a, b, Some(a_inf)).unwrap();
    assert_eq!(bad.n_freqs(), nf + 1);
    let e = run(&bad, None, &Plan::default()).unwrap_err();
    assert!(matches!(e, PlanError::FrequencySpan { i: 0, k: 0, .. }), "{e}");
    assert!(e.to_string().contains("the frequencies span 6.283e-300 .. "), "{e}");
    let mut plan = Plan::default();
    plan.wmin = Some(omega[1] / 2.0);
    let id = run(&bad, None, &plan).unwrap();
    assert_eq!(fitted(&id), [(0, 0), (0, 2), (1, 1), (2, 0), (2, 2)]);
}

#[test]
fn dense_data_are_thinned_to_the_fit_limit() {
    let kern = passive_order_4();
    let nf = 5 * MAX_FIT_FREQUENCIES + 3;
    let omega: Vec<f64> =
        (0..nf).map(|j| 0.05 * (400.0f64).powf(j as f64 / (nf - 1) as f64)).collect();
    let (a, b): (Vec<f64>, Vec<f64>) = omega
        .iter()
        .map(|&w| {
            let v = kern.eval_jw(w);
            (DIAG_A_INF + v.im / w, v.re)
        })
        .unzip();
    let data = MatrixData::new(1, omega.clone(), a, b, Some(vec![DIAG_A_INF])).unwrap();
    let id = run(&data, None, &Plan::default()).unwrap();
    let Some(Note::Thinned { from, to, stride }) = id.notes.first() else {
        panic!("no thinning note: {:?}", id.notes);
    };
    assert_eq!((*from, *stride), (nf, 6));
    assert!(*to <= MAX_FIT_FREQUENCIES, "{to}");
    assert_eq!(id.omega.len(), *to);
    // Every 6th sample and the last, so the band is the data's.
    assert_eq!(id.omega[1], omega[6]);
    assert_eq!(id.omega.last(), omega.last());
    let (model, samples) = id.coupling(0, 0).unwrap();
    assert_eq!(samples.kept.len(), *to);
    assert!(model.r2_a.min(model.r2_b) > 0.999, "{} {}", model.r2_a, model.r2_b);
    // The report's numbers use the same thinned samples.
    let d = diagnostics(&data, &id);
    assert_eq!(d.couplings[0].omega.len(), *to);
}

/// The state space assembled beside the verdicts is the block sum of the final models, whether
/// the whole matrix was only tested (assembled in parallel with the test) or enforced (after
/// it, from the changed models), with the step limits of its poles.
#[test]
fn the_assembled_state_space_is_that_of_the_final_models() {
    let (data, _) = body(true);
    for (passivity, parallel) in [
        (PassivityMode::Diagonal, true),
        (PassivityMode::Diagonal, false),
        (PassivityMode::Enforce, true),
    ] {
        let mut plan = Plan::default();
        plan.passivity = passivity;
        plan.parallel = parallel;
        let id = run(&data, None, &plan).unwrap();
        let (ss, limits) = &id.state_space;
        let want = id.matrix.to_state_space();
        assert_eq!(ss, &want, "{passivity:?}, parallel {parallel}");
        assert!(want.system.n_states > 0);
        assert_eq!(limits.as_ref(), want.system.step_limits().ok().as_ref());
    }
}
