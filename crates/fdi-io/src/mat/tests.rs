//! The `.mat` writer: read back with matrw, cell by cell and number by number.

// The file must hold exactly the numbers written.
#![allow(clippy::float_cmp)]

use super::*;

/// Coupling 3-3 (2 states) and 5-3 (1 state) of one body, A∞ with distinct entries.
pub(crate) fn sample() -> MssRadiation {
    let ma = (0..6)
        .map(|i| (0..6).map(|k| 1.0e3 * (i + 1) as f64 + (k + 1) as f64 / 3.0).collect())
        .collect();
    MssRadiation {
        n_dofs: 6,
        ma,
        couplings: vec![
            CouplingRealisation {
                i: 2,
                k: 2,
                a: vec![vec![0.0, 1.0], vec![-1.0 / 3.0, -0.7]],
                b: vec![0.0, 1.0],
                c: vec![0.1, 3.3e6],
                d: 0.0,
            },
            CouplingRealisation {
                i: 4,
                k: 2,
                a: vec![vec![-2.5e-3]],
                b: vec![1.0],
                c: vec![-9.87e10],
                d: 0.0,
            },
        ],
    }
}

#[test]
fn written_file_reads_back_cell_by_cell() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("fpso_ABC.mat");
    let model = sample();
    write_mat(&path, "vesselABC", &model).unwrap();
    let bytes = std::fs::read(&path).unwrap();
    assert!(bytes.starts_with(b"MATLAB 5.0 MAT-file"));
    let (cells, ma) = read_back(&bytes, "vesselABC", 6).unwrap();
    // Cell {3,3} (column-major index 2 + 2·6): Ar 2×2 in row order, Br 2×1, Cr 1×2, Dr 1×1.
    let idx = 2 + 2 * 6;
    assert_eq!(cells[0][idx], (2, 2, vec![0.0, 1.0, -1.0 / 3.0, -0.7]));
    assert_eq!(cells[1][idx], (2, 1, vec![0.0, 1.0]));
    assert_eq!(cells[2][idx], (1, 2, vec![0.1, 3.3e6]));
    assert_eq!(cells[3][idx], (1, 1, vec![0.0]));
    // Cell {5,3}: force pitch (row 5), motion heave (column 3).
    assert_eq!(cells[2][4 + 2 * 6], (1, 1, vec![-9.87e10]));
    // Cell {3,5} has no model: scalar zeros.
    for field in &cells {
        assert_eq!(field[2 + 4 * 6], (1, 1, vec![0.0]));
    }
    // MA row-major equals the input; MA(2,5) = 2000 + 5/3.
    assert_eq!(ma.0, 6);
    assert_eq!(ma.2, model.ma.iter().flatten().copied().collect::<Vec<_>>());
    assert_eq!(ma.2[6 + 4], 2000.0 + 5.0 / 3.0);
    assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 1);
}

#[test]
fn invalid_models_and_names_are_rejected_without_a_file() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("m.mat");
    let mut m = sample();
    m.couplings[1].c.push(1.0);
    let err = write_mat(&path, "vesselABC", &m).unwrap_err();
    let WriteErrorKind::Invalid { what, .. } = &err.kind else { panic!("{err}") };
    assert_eq!(what, "coupling 5-3");
    let mut m = sample();
    m.couplings.push(m.couplings[0].clone());
    assert_eq!(
        write_mat(&path, "vesselABC", &m).unwrap_err().kind,
        WriteErrorKind::Invalid { what: "coupling 3-3".into(), detail: "given twice".into() }
    );
    let mut m = sample();
    m.ma[0][0] = f64::NAN;
    assert!(matches!(
        write_mat(&path, "vesselABC", &m).unwrap_err().kind,
        WriteErrorKind::NonFinite { .. }
    ));
    assert_eq!(
        write_mat(&path, "1abc", &sample()).unwrap_err().kind,
        WriteErrorKind::Invalid { what: "MATLAB variable name".into(), detail: "`1abc`".into() }
    );
    assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 0);
}

#[test]
fn rewriting_replaces_the_file_whole() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("m.mat");
    write_mat(&path, "vesselABC", &sample()).unwrap();
    let mut m = sample();
    m.couplings.clear();
    write_mat(&path, "vesselABC", &m).unwrap();
    let (cells, _) = read_back(&std::fs::read(&path).unwrap(), "vesselABC", 6).unwrap();
    assert!(cells[0].iter().all(|c| *c == (1, 1, vec![0.0])));
    assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 1);
}
