//! Databases built by hand for the tests of the conversions and writers of this crate.

use crate::database::{Coefficients, Format, HydroDatabase, Matrix, Source, Warning, WarningCode};

/// A database of `n_bodies` rigid bodies plus `n_generalised` modes on `n_freqs` frequencies,
/// every value distinct (`A(i,k,f) = 1000 i + 100 k + f + 1`, damping the same plus 0.5,
/// `A∞ = −(10 i + k + 1)`, `A(0) = 10 i + k + 2`), all couplings carrying data.
pub(crate) fn sample(n_bodies: usize, n_generalised: usize, n_freqs: usize) -> HydroDatabase {
    let n = 6 * n_bodies + n_generalised;
    let mut added_mass = Coefficients::zeros(n, n_freqs);
    let mut damping = Coefficients::zeros(n, n_freqs);
    let mut a_inf = Matrix::zeros(n);
    let mut a_zero = Matrix::zeros(n);
    for i in 0..n {
        for k in 0..n {
            for f in 0..n_freqs {
                let v = 1000.0 * i as f64 + 100.0 * k as f64 + f as f64 + 1.0;
                added_mass.set(i, k, f, v);
                damping.set(i, k, f, v + 0.5);
            }
            a_inf.set(i, k, -(10.0 * i as f64 + k as f64 + 1.0));
            a_zero.set(i, k, 10.0 * i as f64 + k as f64 + 2.0);
        }
    }
    HydroDatabase {
        omega: (0..n_freqs).map(|f| 0.25 * (f + 1) as f64).collect(),
        added_mass,
        damping,
        a_inf: Some(a_inf),
        a_zero: Some(a_zero),
        rho: 1025.0,
        g: 9.81,
        depth: None,
        forward_speed: 0.0,
        bodies: (1..=n_bodies).map(|b| format!("Body {b}")).collect(),
        dof_labels: HydroDatabase::dof_labels_for_bodies(n_bodies, n),
        has_data: vec![true; n * n],
        source: Source {
            path: Some("sample.1".into()),
            format: Format::Wamit,
            rho_source: None,
            metadata: vec![
                ("ulen".into(), "1".into()),
                ("note".into(), "a \"quoted\" value".into()),
            ],
        },
        warnings: vec![Warning {
            line: Some(3),
            code: WarningCode::DuplicateRow,
            message: "one row repeated".into(),
        }],
    }
}

/// The names in `dir`, sorted.
pub(crate) fn dir_names(dir: &std::path::Path) -> Vec<String> {
    let mut names: Vec<String> = std::fs::read_dir(dir)
        .expect("read dir")
        .map(|e| e.expect("entry").file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    names
}
