//! Column realisations: the joint fit on common poles, its order rule and its realisation.

use fdi_testkit::log_grid;

use crate::columns::{self, ColumnOutput, fit_column, smallest_order};
use crate::reduce::{self, CompactMethod, CompactOptions};
use crate::{Complex64, Polynomial, RationalFunction, pipeline};

/// The outputs of a column `K_i = P_i/Q_i` sampled on `omega` (A∞ = 10 for all).
fn outputs(kernels: &[RationalFunction], omega: &[f64]) -> Vec<ColumnOutput> {
    kernels
        .iter()
        .enumerate()
        .map(|(i, k)| {
            let a: Vec<f64> = omega.iter().map(|&w| 10.0 + k.eval_jw(w).im / w).collect();
            let b: Vec<f64> = omega.iter().map(|&w| k.eval_jw(w).re).collect();
            ColumnOutput::new(i, omega, &a, &b, 10.0)
        })
        .collect()
}

/// Three couplings of one column on the common poles of `(s² + 0.4 s + 0.5)(s² + 0.8 s + 2)`,
/// each with a zero at 0 and relative degree 1.
fn common_pole_column() -> Vec<RationalFunction> {
    let q = &Polynomial::new(vec![0.5, 0.4, 1.0]) * &Polynomial::new(vec![2.0, 0.8, 1.0]);
    [vec![0.0, 1.2, 0.7, 2.0], vec![0.0, -0.3, 0.5, 0.4], vec![0.0, 0.05, -0.2, 0.9]]
        .into_iter()
        .map(|p| RationalFunction::new(Polynomial::new(p), q.clone()))
        .collect()
}

fn close(a: &[f64], b: &[f64], tol: f64) -> bool {
    let scale = b.iter().fold(0.0f64, |s, v| s.max(v.abs()));
    a.len() == b.len() && a.iter().zip(b).all(|(x, y)| (x - y).abs() <= tol * scale)
}

#[test]
fn a_column_built_on_common_poles_is_recovered_at_its_order() {
    let kernels = common_pole_column();
    let omega = log_grid(0.05, 5.0, 120);
    let outs = outputs(&kernels, &omega);
    let before = vec![(1.0, 1.0); outs.len()];
    let (fit, r2) = smallest_order(&outs, &before, &CompactOptions::new(1e-9, None), 12)
        .expect("an order meets the rule");
    assert_eq!(fit.order(), 4);
    assert!(r2.iter().all(|&(a, b)| a > 1.0 - 1e-12 && b > 1.0 - 1e-12), "{r2:?}");
    assert!(fit.poles.iter().all(|p| p.re < 0.0));
    // The coefficients: Q monic as built, each P_i with P_i(0) = 0 and degree n − 1.
    let q = fit.denominator();
    assert!(close(q.coeffs(), kernels[0].den.coeffs(), 1e-8), "{:?}", q.coeffs());
    for (o, k) in kernels.iter().enumerate() {
        let p = fit.numerator(o);
        assert!(close(&p.padded(4), k.num.coeffs(), 1e-8), "{o}: {:?}", p.coeffs());
        for &w in &[0.03, 0.7, 1.3, 9.0] {
            let (m, d) = (fit.eval(o, w), k.eval_jw(w));
            assert!((m - d).norm() <= 1e-8 * d.norm(), "{o} at {w}: {m} vs {d}");
        }
    }
}

#[test]
fn the_column_realisation_is_the_fitted_rational_functions() {
    let kernels = common_pole_column();
    let omega = log_grid(0.05, 5.0, 80);
    let fit = fit_column(&outputs(&kernels, &omega), 6).unwrap();
    let ss = fit.to_state_space();
    assert_eq!((ss.n_states, ss.n_inputs, ss.n_outputs), (6, 1, 3));
    let (q, ps): (Polynomial, Vec<Polynomial>) =
        (fit.denominator(), (0..3).map(|o| fit.numerator(o)).collect());
    for &w in &[0.013, 0.21, 0.9876, 2.5, 17.0] {
        let k = ss.eval_jw(w);
        for (o, p) in ps.iter().enumerate() {
            let rational = p.eval_jw(w) / q.eval_jw(w);
            let pr = fit.eval(o, w);
            let scale = rational.norm().max(1e-300);
            assert!(
                (k[o] - rational).norm() <= 1e-10 * scale,
                "{o} at {w}: {} vs {rational}",
                k[o]
            );
            assert!((k[o] - pr).norm() <= 1e-10 * scale, "{o} at {w}");
        }
    }
    // K(0) = 0 for every output.
    for p in &ps {
        assert!(p.coeff(0).abs() <= 1e-10 * p.coeffs().iter().fold(0.0f64, |s, v| s.max(v.abs())));
    }
}

#[test]
fn with_different_poles_the_order_is_the_smallest_that_keeps_every_coupling() {
    let k1 = RationalFunction::new(
        Polynomial::new(vec![0.0, 0.8, 1.0]),
        &Polynomial::new(vec![0.6, 0.3, 1.0]) * &Polynomial::new(vec![1.0, 1.0]),
    );
    let k2 = RationalFunction::new(
        Polynomial::new(vec![0.0, 2.0]),
        Polynomial::new(vec![3.0, 1.0, 1.0]),
    );
    let k3 = RationalFunction::new(
        Polynomial::new(vec![0.0, 0.5, 0.2, 1.5]),
        &Polynomial::new(vec![1.2, 0.5, 1.0]) * &Polynomial::new(vec![4.0, 0.7, 1.0]),
    );
    let omega = log_grid(0.05, 5.0, 100);
    let mut outs = outputs(&[k1, k2, k3], &omega);
    // The second coupling dropped a few samples in cleaning.
    let keep: Vec<usize> = (0..omega.len()).filter(|l| l % 7 != 3).collect();
    outs[1].omega = keep.iter().map(|&l| outs[1].omega[l]).collect();
    outs[1].kernel = keep.iter().map(|&l| outs[1].kernel[l]).collect();
    let before = vec![(1.0, 1.0), (0.999, 1.0), (1.0, 0.998)];
    let options = CompactOptions::new(reduce::DEFAULT_TOLERANCE, None);
    let (fit, r2) = smallest_order(&outs, &before, &options, 9).expect("an order meets the rule");
    let meets = |b: (f64, f64), r: (f64, f64)| r.0.min(r.1) >= b.0.min(b.1) - options.tolerance;
    for (b, r) in before.iter().zip(&r2) {
        assert!(meets(*b, *r), "{b:?} -> {r:?}");
    }
    assert!(fit.order() <= 9 && fit.order() >= 2, "{}", fit.order());
    // The order below misses the rule for some coupling.
    if fit.order() > 2 {
        let lower = fit_column(&outs, fit.order() - 1).unwrap();
        let r2_lower: Vec<(f64, f64)> = outs
            .iter()
            .enumerate()
            .map(|(o, out)| {
                let k: Vec<Complex64> = out.omega.iter().map(|&w| lower.eval(o, w)).collect();
                let a: Vec<f64> =
                    out.kernel.iter().zip(&out.omega).map(|(z, w)| z.im / w).collect();
                let am: Vec<f64> = k.iter().zip(&out.omega).map(|(z, w)| z.im / w).collect();
                let b: Vec<f64> = out.kernel.iter().map(|z| z.re).collect();
                let bm: Vec<f64> = k.iter().map(|z| z.re).collect();
                (crate::r_squared(&a, &am), crate::r_squared(&b, &bm))
            })
            .collect();
        assert!(before.iter().zip(&r2_lower).any(|(b, r)| !meets(*b, *r)), "{r2_lower:?}");
    }
}

/// The shared-pole data of the reduction tests and their identification (one thread).
fn shared_pole_identification() -> (crate::MatrixData, pipeline::Identification) {
    let data = super::reduce::shared_pole_data();
    let mut plan = pipeline::Plan::default();
    plan.parallel = false;
    let id = pipeline::run(&data, None, &plan).unwrap();
    (data, id)
}

#[test]
fn the_columns_of_an_identification_share_their_poles() {
    let (data, id) = shared_pole_identification();
    let full = id.matrix.to_state_space().system.n_states;
    let options = CompactOptions::new(reduce::DEFAULT_TOLERANCE, None);
    let out = columns::columns(&id.fitted(), &data, &options, &|_| reduce::Admission::Accepted)
        .unwrap()
        .expect("smaller than the block sum");
    let c = &out.compact;
    assert_eq!(c.method, CompactMethod::Columns);
    assert_eq!(c.full_states, full);
    assert!(c.states() < full);
    assert_eq!(c.states(), out.columns.iter().map(|c| c.states).sum::<usize>());
    assert_eq!(c.couplings.len(), id.matrix.couplings.len());
    for ch in &c.couplings {
        assert!(ch.after() >= ch.before() - reduce::DEFAULT_TOLERANCE, "{ch:?}");
    }
    assert!(c.system.is_stable());
    let k0 = reduce::static_gain(&c.system).unwrap();
    let peak = data.damping(2, 2).iter().fold(0.0f64, |s, v| s.max(v.abs()));
    assert!(k0.iter().all(|v| v.abs() <= 1e-8 * peak), "{k0:?}");
    // Balanced truncation starts from it as from the block sum.
    let again = reduce::compact_start(
        &id.fitted(),
        &data,
        &options,
        &|_| reduce::Admission::Accepted,
        &c.system,
    )
    .unwrap();
    assert!(again.states() <= c.states());
    for ch in &again.couplings {
        assert!(ch.after() >= ch.before() - reduce::DEFAULT_TOLERANCE, "{ch:?}");
    }
    // An accept that refuses everything gives nothing.
    assert!(
        columns::columns(&id.fitted(), &data, &options, &|_| reduce::Admission::Refused)
            .unwrap()
            .is_none()
    );
}

/// Two couplings of one column with different poles: `(s² + 0.3 s + 0.6)(s² + 0.5 s + 3)` and
/// `(s² + 0.2 s + 1.2)(s² + 0.6 s + 5)`; a common denominator of order 4 fits neither exactly.
fn two_pole_sets() -> Vec<RationalFunction> {
    let q0 = &Polynomial::new(vec![0.6, 0.3, 1.0]) * &Polynomial::new(vec![3.0, 0.5, 1.0]);
    let q1 = &Polynomial::new(vec![1.2, 0.2, 1.0]) * &Polynomial::new(vec![5.0, 0.6, 1.0]);
    vec![
        RationalFunction::new(Polynomial::new(vec![0.0, 1.0, 0.4, 1.5]), q0),
        RationalFunction::new(Polynomial::new(vec![0.0, 0.8, -0.2, 1.1]), q1),
    ]
}

#[test]
fn reweighting_meets_a_tight_requirement_at_an_order_the_plain_fit_misses() {
    let omega = log_grid(0.1, 6.0, 100);
    let outs = outputs(&two_pole_sets(), &omega);
    // Coupling 0 must keep min(R²) ≥ 0.984 (its own model's 0.989 less the tolerance, above
    // the floor 0.98); coupling 1, below the floor, may fall to 0.495.
    let before = vec![(0.989, 0.989), (0.5, 0.5)];
    let options = CompactOptions::new(0.005, Some(0.98));
    let min_r2 = |fit: &columns::ColumnFit, o: usize| {
        let k: Vec<Complex64> = omega.iter().map(|&w| fit.eval(o, w)).collect();
        let a: Vec<f64> = k.iter().zip(&omega).map(|(z, w)| z.im / w).collect();
        let b: Vec<f64> = k.iter().map(|z| z.re).collect();
        let ad: Vec<f64> = outs[o].kernel.iter().zip(&omega).map(|(z, w)| z.im / w).collect();
        let bd: Vec<f64> = outs[o].kernel.iter().map(|z| z.re).collect();
        crate::model::r_squared(&ad, &a).min(crate::model::r_squared(&bd, &b))
    };
    // The fit with the R² weights alone, which minimises the sum of the misfits, misses 0.984.
    let plain = fit_column(&outs, 4).unwrap();
    assert!(min_r2(&plain, 0) < 0.982, "{}", min_r2(&plain, 0));
    // The order rule raises coupling 0's weight and meets both requirements at that order.
    let (fit, r2) = smallest_order(&outs, &before, &options, 4).expect("order 4 meets the rule");
    assert_eq!(fit.order(), 4);
    assert!(r2[0].0.min(r2[0].1) >= 0.984 && r2[1].0.min(r2[1].1) >= 0.495, "{r2:?}");
    assert!((min_r2(&fit, 0) - r2[0].0.min(r2[0].1)).abs() < 1e-12);
    assert!(fit.poles.iter().all(|p| p.re < 0.0));
}

#[test]
fn a_column_on_common_poles_is_exact_from_few_samples() {
    // Three outputs on common poles, 25 samples: the fit at the true order is exact, between
    // and beyond the samples.
    let kernels = common_pole_column();
    let omega = log_grid(0.05, 5.0, 25);
    let fit = fit_column(&outputs(&kernels, &omega), 4).unwrap();
    for (o, k) in kernels.iter().enumerate() {
        for &w in &[0.02, 0.33, 1.1, 4.0, 12.0] {
            let (m, d) = (fit.eval(o, w), k.eval_jw(w));
            assert!((m - d).norm() <= 1e-7 * d.norm(), "{o} at {w}: {m} vs {d}");
        }
    }
}

#[test]
fn a_subsystem_keeps_the_states_its_dofs_drive_and_see_and_their_response() {
    let (data, id) = shared_pole_identification();
    let full = id.matrix.to_state_space().system;
    let options = CompactOptions::new(reduce::DEFAULT_TOLERANCE, None);
    let cols = columns::columns(&id.fitted(), &data, &options, &|_| reduce::Admission::Accepted)
        .unwrap()
        .unwrap();
    for (sys, name) in [(&full, "block sum"), (&cols.compact.system, "columns")] {
        let n = sys.n_inputs;
        for dofs in [vec![n - 1], vec![0, n - 1], (0..n).collect::<Vec<_>>()] {
            let sub = sys.restricted(&dofs);
            // Block sum: the couplings within the DOFs; columns: the columns of the DOFs that
            // one of the DOFs sees.
            let expect: usize = if std::ptr::eq(sys, &full) {
                id.matrix
                    .couplings
                    .iter()
                    .filter(|c| dofs.contains(&c.i) && dofs.contains(&c.k))
                    .map(|c| c.model.order)
                    .sum()
            } else {
                cols.columns
                    .iter()
                    .filter(|c| dofs.contains(&c.k) && c.outputs.iter().any(|o| dofs.contains(o)))
                    .map(|c| c.states)
                    .sum()
            };
            assert_eq!(sub.n_states, expect, "{name} {dofs:?}");
            assert_eq!((sub.n_inputs, sub.n_outputs), (dofs.len(), dofs.len()));
            for &w in &[0.05, 0.6, 2.0, 30.0] {
                let (k, ks) = (sys.eval_jw(w), sub.eval_jw(w));
                for (x, &i) in dofs.iter().enumerate() {
                    for (y, &j) in dofs.iter().enumerate() {
                        let (a, b) = (ks[x * dofs.len() + y], k[i * n + j]);
                        assert!(
                            (a - b).norm() <= 1e-12 * (1.0 + b.norm()),
                            "{name} {i}-{j} at {w}"
                        );
                    }
                }
            }
        }
    }
}
