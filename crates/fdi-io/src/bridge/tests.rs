//! The database as radiation data, value by value, and an identification as a model file.

// Exact equality is meant: values pass through unchanged.
#![allow(clippy::float_cmp)]

use fdi_radiation::pipeline::{DropRequest, Plan, Selection, run};
use fdi_radiation::{Polynomial, RationalFunction};

use crate::HydroDatabase;
use crate::model::{ModelFile, SourceInfo};
use crate::testutil::sample;

#[test]
fn the_matrix_data_hold_every_value_where_the_database_has_it() {
    let db = sample(2, 1, 4);
    let data = db.to_matrix_data().unwrap();
    let n = db.n_dofs();
    assert_eq!((data.n_dofs(), data.omega()), (13, db.omega.as_slice()));
    for i in 0..n {
        for k in 0..n {
            assert_eq!(data.added_mass(i, k), db.added_mass.coupling(i, k), "A {i}-{k}");
            assert_eq!(data.damping(i, k), db.damping.coupling(i, k), "B {i}-{k}");
            assert_eq!(data.a_inf(i, k), db.a_inf.as_ref().map(|m| m.get(i, k)));
        }
    }
    let mut without = db.clone();
    without.a_inf = None;
    assert_eq!(without.to_matrix_data().unwrap().a_inf(3, 4), None);
}

/// One body whose heave (2-2) and heave-pitch (2-4, zero-based) follow known kernels, the rest
/// zero, on 60 frequencies.
fn heave_body() -> (HydroDatabase, RationalFunction) {
    let mut db = sample(1, 0, 60);
    db.omega = (0..60).map(|l| 0.05 * 1.07f64.powi(l)).collect();
    db.added_mass.values.iter_mut().for_each(|v| *v = 0.0);
    db.damping.values.iter_mut().for_each(|v| *v = 0.0);
    // K(s) = 4e6 s (s + 0.3) / ((s + 0.5)(s² + 0.6 s + 0.8)).
    let num = Polynomial::new(vec![0.0, 1.2e6, 4e6]);
    let den = &Polynomial::new(vec![0.5, 1.0]) * &Polynomial::new(vec![0.8, 0.6, 1.0]);
    let heave = RationalFunction::new(num, den);
    let a_inf = db.a_inf.as_mut().unwrap();
    a_inf.values.iter_mut().for_each(|v| *v = 0.0);
    for (i, k, scale) in [(2, 2, 1.0), (2, 4, -0.1), (4, 2, -0.1)] {
        a_inf.set(i, k, 1.7e8 * scale);
        for (f, &w) in db.omega.iter().enumerate() {
            let v = heave.eval_jw(w) * scale;
            db.added_mass.set(i, k, f, 1.7e8 * scale + v.im / w);
            db.damping.set(i, k, f, v.re);
        }
    }
    (db, heave)
}

#[test]
fn an_identification_becomes_a_model_file_with_one_based_descending_coefficients() {
    let (db, heave) = heave_body();
    let data = db.to_matrix_data().unwrap();
    let mut plan = Plan::default();
    plan.selection = Selection::List(vec![(2, 2), (4, 2)]);
    // The synthetic heave is not passive: checked only, its model is the kernel itself.
    plan.passivity = fdi_radiation::PassivityMode::Check;
    plan.drops.push(DropRequest {
        coupling: Some((2, 2)),
        omega: db.omega[9],
        label: "d".into(),
        reason: None,
    });
    let id = run(&data, Some(&db.has_data), &plan).unwrap();
    let source = SourceInfo {
        file: "x.1".into(),
        format: "wamit".into(),
        sha256: "0".repeat(64),
        conversions: Vec::new(),
    };
    let file = ModelFile::from_identification(
        "9.9.9",
        source,
        serde_json::json!({"r2": 0.99}),
        db.dof_labels.clone(),
        &id,
    );
    file.validate().unwrap();
    assert_eq!(file.fdi_version, "9.9.9");
    let ik: Vec<(usize, usize)> = file.couplings.iter().map(|c| (c.i, c.k)).collect();
    assert_eq!(ik, [(3, 3), (5, 3)]);
    let c33 = &file.couplings[0];
    assert_eq!(c33.order, 3);
    assert_eq!(c33.dropped, [db.omega[9]]);
    assert_eq!(c33.n_points, Some(59));
    // Descending, monic, the zero at s = 0 last; the same polynomials as the kernel.
    let m = id.matrix.model(2, 2).unwrap();
    assert_eq!(c33.den, m.kernel.den.to_descending());
    assert_eq!(c33.den[0], 1.0);
    assert_eq!(c33.num.len(), 3);
    assert_eq!(c33.num[2], 0.0);
    let rebuilt = RationalFunction::new(
        Polynomial::from_descending(&c33.num),
        Polynomial::from_descending(&c33.den),
    );
    for w in [0.07, 0.7, 7.0] {
        let (a, b) = (rebuilt.eval_jw(w), heave.eval_jw(w));
        assert!((a - b).norm() < 1e-6 * b.norm(), "{w}: {a} vs {b}");
    }
    assert!(file.couplings[1].dropped.is_empty());
    let ss = file.state_space.as_ref().unwrap();
    assert_eq!(ss.n_states, 3 + file.couplings[1].order);
    assert_eq!(ss.b.len(), ss.n_states);
    assert_eq!(ss.c.len(), 6);
    // Both couplings are driven by heave velocity (motion DOF 3): their states come first in
    // the motion-grouped layout, force row 3 then 5.
    let blocks: Vec<(usize, usize, usize)> =
        ss.states_per_coupling.iter().map(|b| (b.i, b.k, b.start)).collect();
    assert_eq!(blocks, [(3, 3, 0), (5, 3, 3)]);
    // The step limits are those of the assembled system, value by value.
    let want = id.matrix.to_state_space().step_limits().unwrap();
    let got = ss.step_limits.unwrap();
    assert_eq!(got.forward_euler, want.forward_euler);
    assert_eq!(got.rk4, want.rk4);
    assert_eq!(got.abm4, want.abm4);
    assert_eq!(got.limiting_pole, [want.limiting_pole.re, want.limiting_pole.im]);
    assert!(got.forward_euler > 0.0 && got.forward_euler < got.abm4 && got.abm4 < got.rk4);
}
