//! The BEMIO file read back with the pure-Rust `hdf5-reader`: every dataset `readBEMIOH5.m`
//! reads, with the shape MATLAB's layout gives it, the values normalised as BEMIO stores them,
//! and the state-space blocks reproducing the models.

// Exact equality is meant where values pass through unchanged.
#![allow(clippy::float_cmp)]

use fdi_radiation::pipeline::{Plan, Selection, run};
use fdi_radiation::{Complex64, Polynomial, RationalFunction};
use hdf5_reader::Hdf5File;

use super::{Bemio, IRF_FREQUENCIES, IRF_TIMES, bemio_irf, linspace};
use crate::HydroDatabase;
use crate::testutil::sample;

/// Two bodies (12 DOFs): heave of each (2-2, 8-8, zero-based) follows a known kernel, the
/// heave-heave interaction (2-8, 8-2) a tenth of another, the rest is zero; 60 frequencies.
type Kernels = Vec<((usize, usize), RationalFunction)>;

fn two_bodies() -> (HydroDatabase, Kernels) {
    let mut db = sample(2, 0, 60);
    db.omega = (0..60).map(|l| 0.05 * 1.07f64.powi(l)).collect();
    db.added_mass.values.iter_mut().for_each(|v| *v = 0.0);
    db.damping.values.iter_mut().for_each(|v| *v = 0.0);
    db.depth = Some(40.0);
    let heave = |gain: f64, a: f64| {
        // K(s) = gain s (s + 0.3) / ((s + a)(s² + 0.6 s + 0.8)).
        let num = Polynomial::new(vec![0.0, 0.3 * gain, gain]);
        let den = &Polynomial::new(vec![a, 1.0]) * &Polynomial::new(vec![0.8, 0.6, 1.0]);
        RationalFunction::new(num, den)
    };
    let kernels = vec![
        ((2, 2), heave(4e6, 0.5)),
        ((8, 8), heave(3e6, 0.4)),
        ((2, 8), heave(4e5, 0.7)),
        ((8, 2), heave(4e5, 0.7)),
    ];
    let a_inf = db.a_inf.as_mut().unwrap();
    a_inf.values.iter_mut().for_each(|v| *v = 0.0);
    for ((i, k), kernel) in &kernels {
        let ainf = if i == k { 1.7e8 } else { 1.1e7 };
        a_inf.set(*i, *k, ainf);
        for (f, &w) in db.omega.iter().enumerate() {
            let v = kernel.eval_jw(w);
            db.added_mass.set(*i, *k, f, ainf + v.im / w);
            db.damping.set(*i, *k, f, v.re);
        }
    }
    (db, kernels)
}

fn fitted() -> (HydroDatabase, Bemio, fdi_radiation::pipeline::Identification) {
    let (db, kernels) = two_bodies();
    let data = db.to_matrix_data().unwrap();
    let mut plan = Plan::default();
    plan.selection = Selection::List(kernels.iter().map(|(ik, _)| *ik).collect());
    plan.passivity = fdi_radiation::PassivityMode::Check;
    let id = run(&data, Some(&db.has_data), &plan).unwrap();
    let bemio = Bemio::from_fit(&db, &id).unwrap();
    (db, bemio, id)
}

/// A dataset's shape and values (C order).
fn read(file: &Hdf5File, path: &str) -> (Vec<u64>, Vec<f64>) {
    let ds = file.dataset(path).unwrap_or_else(|e| panic!("{path}: {e}"));
    let shape = ds.shape().to_vec();
    let values: Vec<f64> = ds.read_array::<f64>().unwrap().iter().copied().collect();
    (shape, values)
}

fn close(a: f64, b: f64, rel: f64) -> bool {
    (a - b).abs() <= rel * a.abs().max(b.abs()).max(f64::MIN_POSITIVE)
}

#[test]
fn every_dataset_read_by_read_bemio_h5_is_there_with_matlab_s_shape() {
    let (db, bemio, _) = fitted();
    let bytes = bemio.to_bytes().unwrap();
    let file = Hdf5File::from_bytes(&bytes).unwrap();
    let (n, nf, nt) = (12u64, 60u64, IRF_TIMES as u64);
    let o = bemio.state_space.max_order as u64;
    assert_eq!(o, 3, "the kernels are of order 3");
    for (path, shape) in [
        ("simulation_parameters/scaled", vec![1, 1]),
        ("simulation_parameters/wave_dir", vec![1, 1]),
        ("simulation_parameters/water_depth", vec![1, 1]),
        ("simulation_parameters/w", vec![nf, 1]),
        ("simulation_parameters/T", vec![nf, 1]),
        ("simulation_parameters/rho", vec![1, 1]),
        ("simulation_parameters/g", vec![1, 1]),
    ] {
        assert_eq!(read(&file, path).0, shape, "{path}");
    }
    for b in 1..=2u64 {
        let p = format!("body{b}/properties");
        let h = format!("body{b}/hydro_coeffs");
        let rd = format!("{h}/radiation_damping");
        let s = format!("{rd}/state_space");
        for (path, shape) in [
            (format!("{p}/body_number"), vec![1, 1]),
            (format!("{p}/cg"), vec![3, 1]),
            (format!("{p}/cb"), vec![3, 1]),
            (format!("{p}/disp_vol"), vec![1, 1]),
            (format!("{p}/dof"), vec![1, 1]),
            (format!("{p}/dof_start"), vec![1, 1]),
            (format!("{p}/dof_end"), vec![1, 1]),
            (format!("{h}/linear_restoring_stiffness"), vec![6, 6]),
            (format!("{h}/excitation/re"), vec![6, 1, nf]),
            (format!("{h}/excitation/im"), vec![6, 1, nf]),
            (format!("{h}/excitation/impulse_response_fun/f"), vec![6, 1, nt]),
            (format!("{h}/excitation/impulse_response_fun/t"), vec![nt, 1]),
            (format!("{h}/added_mass/all"), vec![6, n, nf]),
            (format!("{h}/added_mass/inf_freq"), vec![6, n]),
            (format!("{rd}/all"), vec![6, n, nf]),
            (format!("{rd}/impulse_response_fun/K"), vec![6, n, nt]),
            (format!("{rd}/impulse_response_fun/t"), vec![nt, 1]),
            (format!("{rd}/impulse_response_fun/w"), vec![IRF_FREQUENCIES as u64, 1]),
            (format!("{s}/it"), vec![6, n]),
            (format!("{s}/A/all"), vec![6, n, o, o]),
            (format!("{s}/B/all"), vec![6, n, o, 1]),
            (format!("{s}/C/all"), vec![6, n, 1, o]),
            (format!("{s}/D/all"), vec![6, n]),
            (format!("{s}/K/all"), vec![6, n, nt, 1]),
        ] {
            assert_eq!(read(&file, &path).0, shape, "{path}");
        }
        let name = file.dataset(&format!("{p}/name")).unwrap().read_string().unwrap();
        assert_eq!(name, db.bodies[b as usize - 1]);
        let start = read(&file, &format!("{p}/dof_start")).1[0];
        let end = read(&file, &format!("{p}/dof_end")).1[0];
        assert_eq!((start, end), (6.0 * (b - 1) as f64 + 1.0, 6.0 * b as f64));
    }
    let code = file.dataset("bem_data/code").unwrap().read_string().unwrap();
    assert_eq!(code, "WAMIT");
    let axes = file.dataset("bem_data/axes").unwrap().read_string().unwrap();
    assert_eq!(axes, "z-up: x forward, y to port, z up (WAMIT, Capytaine, Nemoh)");
    let units = file.dataset("simulation_parameters/w").unwrap().attribute("units").unwrap();
    assert_eq!(units.read_string().unwrap(), "rad/s");
}

#[test]
fn the_values_are_normalised_as_bemio_stores_them() {
    let (db, bemio, id) = fitted();
    let file = Hdf5File::from_bytes(&bemio.to_bytes().unwrap()).unwrap();
    let (rho, n, nf) = (db.rho, 12, 60);
    assert_eq!(read(&file, "simulation_parameters/rho").1, [rho]);
    assert_eq!(read(&file, "simulation_parameters/g").1, [db.g]);
    assert_eq!(read(&file, "simulation_parameters/water_depth").1, [40.0]);
    assert_eq!(read(&file, "simulation_parameters/w").1, db.omega);
    let t = read(&file, "simulation_parameters/T").1;
    assert!(t.iter().zip(&db.omega).all(|(t, w)| close(t * w, 2.0 * std::f64::consts::PI, 1e-15)));
    // Body 2 holds rows 7-12 (zero-based 6-11): heave is its local row 2 (global 8).
    let a = read(&file, "body2/hydro_coeffs/added_mass/all").1;
    let b = read(&file, "body2/hydro_coeffs/radiation_damping/all").1;
    let ainf = read(&file, "body2/hydro_coeffs/added_mass/inf_freq").1;
    for (local, global) in [(2, 8), (0, 6)] {
        for k in 0..n {
            for f in 0..nf {
                let at = (local * n + k) * nf + f;
                assert_eq!(a[at], db.added_mass.get(global, k, f) / rho);
                assert_eq!(b[at], db.damping.get(global, k, f) / (rho * db.omega[f]));
            }
        }
    }
    // A∞ is the one fdi used (given here), divided by ρ.
    let used = id.matrix.model(8, 2).unwrap().a_inf;
    assert!(close(ainf[2 * n + 2], used / rho, 1e-15));
    assert!(close(ainf[2 * n + 8], 1.7e8 / rho, 1e-15));
    let it = read(&file, "body2/hydro_coeffs/radiation_damping/state_space/it").1;
    let mut expected = vec![0.0; 6 * n];
    expected[2 * n + 8] = 3.0;
    expected[2 * n + 2] = 3.0;
    assert_eq!(it, expected);
    // Excitation, stiffness, cg: zeros (fdi reads none of them).
    assert!(read(&file, "body1/hydro_coeffs/excitation/re").1.iter().all(|&v| v == 0.0));
    assert!(read(&file, "body1/properties/cg").1.iter().all(|&v| v == 0.0));
}

/// K(jω) of coupling (row `r` of body `b`, column `j`) from the padded blocks read back, with
/// WEC-Sim's rule: the leading `it` states, C times ρ.
fn kernel_from_file(
    file: &Hdf5File,
    body: usize,
    r: usize,
    j: usize,
    w: f64,
    rho: f64,
) -> Complex64 {
    let s = format!("body{body}/hydro_coeffs/radiation_damping/state_space");
    let n = 12;
    let (shape, a) = read(file, &format!("{s}/A/all"));
    let o = shape[2] as usize;
    let (_, bv) = read(file, &format!("{s}/B/all"));
    let (_, cv) = read(file, &format!("{s}/C/all"));
    let it = read(file, &format!("{s}/it")).1[r * n + j] as usize;
    let idx = r * n + j;
    // (jωI − A) x = B by Gaussian elimination (m ≤ Omax, small).
    let mut m: Vec<Vec<Complex64>> = (0..it)
        .map(|p| {
            let mut row: Vec<Complex64> = (0..it)
                .map(|q| {
                    let diag =
                        if p == q { Complex64::new(0.0, w) } else { Complex64::new(0.0, 0.0) };
                    diag - a[(idx * o + p) * o + q]
                })
                .collect();
            row.push(Complex64::new(bv[idx * o + p], 0.0));
            row
        })
        .collect();
    for col in 0..it {
        let pivot =
            (col..it).max_by(|&x, &y| m[x][col].norm().total_cmp(&m[y][col].norm())).unwrap();
        m.swap(col, pivot);
        for row in col + 1..it {
            let factor = m[row][col] / m[col][col];
            let pivot_row = m[col].clone();
            for (target, v) in m[row].iter_mut().zip(&pivot_row).skip(col) {
                *target -= factor * v;
            }
        }
    }
    let mut x = vec![Complex64::new(0.0, 0.0); it];
    for p in (0..it).rev() {
        let mut acc = m[p][it];
        for q in p + 1..it {
            acc -= m[p][q] * x[q];
        }
        x[p] = acc / m[p][p];
    }
    (0..it).map(|q| cv[idx * o + q] * rho * x[q]).sum()
}

#[test]
fn the_state_space_blocks_reproduce_the_models_at_every_frequency() {
    let (db, bemio, id) = fitted();
    let file = Hdf5File::from_bytes(&bemio.to_bytes().unwrap()).unwrap();
    for (i, k) in [(2, 2), (8, 8), (2, 8), (8, 2)] {
        let model = id.matrix.model(i, k).unwrap();
        for w in [0.05, 0.3, 1.0, 4.0, 20.0] {
            let expected = model.kernel.eval_jw(w);
            let got = kernel_from_file(&file, i / 6 + 1, i % 6, k, w, db.rho);
            assert!(
                (got - expected).norm() <= 1e-8 * expected.norm(),
                "{i}-{k} at {w}: {got} vs {expected}"
            );
        }
    }
    // A coupling without a model has no states.
    assert_eq!(kernel_from_file(&file, 1, 0, 0, 1.0, db.rho), Complex64::new(0.0, 0.0));
}

#[test]
fn the_irf_is_bemio_s_trapezoid_rule_and_the_model_s_impulse_response_matches_it() {
    let (db, bemio, id) = fitted();
    let nt = IRF_TIMES;
    let idx = 2 * 12 + 2;
    let k_data = &bemio.irf_k[idx * nt..(idx + 1) * nt];
    let k_ss = &bemio.state_space.k[idx * nt..(idx + 1) * nt];
    // The model's impulse response is C e^{At} B / ρ of its realisation. = (2/π) ∫ B dω / ρ: the trapezoid rule on a piecewise-linear B̄ω is close to the
    // integral of the kernel over the data range.
    let model = id.matrix.model(2, 2).unwrap();
    let ss = model.to_state_space();
    let exact0 = ss.impulse_response(&[0.0], 0, 0)[0] / db.rho;
    assert!(close(k_ss[0], exact0, 1e-12));
    // K(0⁺) = lim s K(s) = the gain 4e6 of the kernel (monic denominator of degree 3).
    assert!(close(k_ss[0], 4e6 / db.rho, 1e-6), "{}", k_ss[0]);
    // The data stop at ω = 13.5 rad/s and start at 0.05: BEMIO's K(t) misses the tails (its
    // K(0) is 20 % low), and BEMIO's R² of the model against it says how close they are.
    let r2 = bemio.state_space.r2t[idx];
    assert!(r2 > 0.95 && r2 <= 1.0, "r2t = {r2}");
    let peak = k_data.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    assert!(k_data.iter().zip(k_ss).all(|(a, b)| (a - b).abs() < 0.25 * peak));
    // conv: 2 for a verdict `fail` (BEMIO's "not converged"), else 1; 0 without a model.
    for (i, k) in [(2, 2), (8, 8), (2, 8)] {
        let verdict = id.job(i, k).and_then(|j| j.assessment.as_ref()).map(|a| a.verdict);
        let expected =
            if verdict == Some(fdi_radiation::pipeline::Verdict::Fail) { 2.0 } else { 1.0 };
        assert_eq!(bemio.state_space.conv[i * 12 + k], expected, "{i}-{k}: {verdict:?}");
    }
    assert_eq!(bemio.state_space.conv[0], 0.0);
}

#[test]
fn bemio_irf_integrates_a_known_damping_exactly_enough() {
    // B̄ = B/(ρω) = 2 on [0.5, 3]: K(t) = (2/π) ∫ 2 w cos(wt) dw, in closed form
    // (2/π) 2 [cos(wt)/t² + w sin(wt)/t] from 0.5 to 3, and (2/π)(3² − 0.5²) at t = 0.
    let omega = [0.5, 1.0, 2.0, 3.0];
    let b_norm = [2.0; 4];
    let t = [0.0, 0.5, 2.0, 7.0];
    let w = linspace(0.5, 3.0, IRF_FREQUENCIES);
    // Two couplings: the second the first times −3 (the sums are one matrix product).
    let both: Vec<f64> = b_norm.iter().chain(&[-6.0; 4]).copied().collect();
    let k2 = bemio_irf(&omega, &both, &w, &t);
    let (k, minus3) = k2.split_at(t.len());
    assert!(k.iter().zip(minus3).all(|(a, b)| close(*b, -3.0 * a, 1e-14)));
    let pi = std::f64::consts::PI;
    let prim = |w: f64, t: f64| (w * t).cos() / (t * t) + w * (w * t).sin() / t;
    assert!(close(k[0], 2.0 / pi * (9.0 - 0.25), 1e-14));
    for (p, &tp) in t.iter().enumerate().skip(1) {
        let exact = 2.0 / pi * 2.0 * (prim(3.0, tp) - prim(0.5, tp));
        // Trapezoid error ~ (b − a) Δw² max|f''| / 12 with Δw = 2.5e-3.
        assert!((k[p] - exact).abs() < 1e-4, "t = {tp}: {} vs {exact}", k[p]);
    }
    // All-zero damping gives zero without work; one frequency gives zero (no interval).
    assert_eq!(bemio_irf(&omega, &[0.0; 4], &w, &t), vec![0.0; 4]);
    let one = linspace(1.0, 1.0, IRF_FREQUENCIES);
    let k1 = bemio_irf(&[1.0], &[3.0], &one, &t);
    assert!(k1.iter().all(|&v| v == 0.0));
}

#[test]
fn inputs_the_file_cannot_hold_are_errors() {
    let (db, _, id) = fitted();
    let mut odd = sample(1, 1, 4);
    odd.rho = 1025.0;
    let data = odd.to_matrix_data().unwrap();
    let mut plan = Plan::default();
    plan.selection = Selection::List(vec![]);
    let odd_id = run(&data, Some(&odd.has_data), &plan);
    if let Ok(odd_id) = odd_id {
        let e = Bemio::from_fit(&odd, &odd_id).unwrap_err();
        assert!(e.to_string().contains("7 is not 6 per body"), "{e}");
    }
    // 132 DOFs: refused for its size, before anything else is looked at.
    let e = Bemio::from_fit(&sample(22, 0, 2), &id).unwrap_err().to_string();
    assert!(
        e.contains("132: the impulse-response arrays") && e.contains("at most 129 DOFs"),
        "{e}"
    );
    let mut bad = db.clone();
    bad.rho = 0.0;
    assert!(Bemio::from_fit(&bad, &id).unwrap_err().to_string().contains("rho"));
    let mut no_depth = db.clone();
    no_depth.depth = None;
    let bemio = Bemio::from_fit(&no_depth, &id).unwrap();
    let file = Hdf5File::from_bytes(&bemio.to_bytes().unwrap()).unwrap();
    let depth = file.dataset("simulation_parameters/water_depth").unwrap().read_string().unwrap();
    assert_eq!(depth, "infinite");
    // Inconsistent sizes are refused before encoding.
    let mut broken = bemio.clone();
    broken.added_mass.pop();
    assert!(broken.to_bytes().unwrap_err().to_string().contains("added_mass"));
    let mut nan = bemio;
    nan.a_inf[0] = f64::NAN;
    assert!(nan.check_finite().is_err());
}
