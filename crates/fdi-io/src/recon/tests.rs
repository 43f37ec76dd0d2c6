//! The reconstruction CSV against a kernel with a known closed form.

use super::*;
use crate::error::WriteErrorKind;

/// K(s) = 1/(s + 1) with A∞ = 2: K(jω) = (1 − jω)/(1 + ω²), so B = 1/(1 + ω²),
/// A = A∞ − 1/(1 + ω²), |K| = 1/√(1 + ω²), arg K = −atan ω.
fn first_order(omega: &[f64]) -> CouplingReconstruction {
    let b: Vec<f64> = omega.iter().map(|w| 1.0 / (1.0 + w * w)).collect();
    let a: Vec<f64> = b.iter().map(|x| 2.0 - x).collect();
    CouplingReconstruction {
        omega: omega.to_vec(),
        added_mass: a.clone(),
        damping: b.clone(),
        added_mass_hat: a,
        damping_hat: b,
        a_inf: 2.0,
    }
}

fn parse(text: &str) -> Vec<Vec<Option<f64>>> {
    let mut lines = text.lines();
    assert_eq!(lines.next(), Some(HEADER));
    lines
        .map(|l| {
            let cells: Vec<Option<f64>> = l
                .split(',')
                .map(|c| if c.is_empty() { None } else { Some(c.parse().unwrap()) })
                .collect();
            assert_eq!(cells.len(), 9, "{l}");
            cells
        })
        .collect()
}

/// Within rounding: forming A − A∞ cancels digits (up to 2/(1 + ω²) relative, 2e-4 at ω = 100
/// gives ~1e-12), so allow 1e-10.
fn close(x: f64, y: f64) -> bool {
    (x - y).abs() <= 1e-10 * y.abs()
}

#[test]
fn columns_match_the_closed_form() {
    let omega = [0.01, 0.5, 1.0, 3.0, 100.0];
    let text = to_csv_string(&first_order(&omega)).unwrap();
    let rows = parse(&text);
    assert_eq!(rows.len(), omega.len());
    for (row, &w) in rows.iter().zip(&omega) {
        let v: Vec<f64> = row.iter().map(|c| c.unwrap()).collect();
        let b = 1.0 / (1.0 + w * w);
        assert_eq!(v[0].to_bits(), w.to_bits());
        assert!(close(v[1], 2.0 - b) && close(v[2], 2.0 - b), "A at {w}");
        assert!(close(v[3], b) && close(v[4], b), "B at {w}");
        let abs_k = 1.0 / (1.0 + w * w).sqrt();
        assert!(close(v[5], abs_k) && close(v[7], abs_k), "|K| at {w}: {} vs {abs_k}", v[5]);
        assert!(
            close(v[6], -w.atan()) && close(v[8], -w.atan()),
            "arg K at {w}: {} vs {}",
            v[6],
            -w.atan()
        );
    }
    assert!(text.ends_with('\n') && !text.contains('\r'));
}

#[test]
fn rows_without_data_leave_the_data_cells_empty() {
    let mut r = first_order(&[0.5, 1.0, 2.0]);
    r.added_mass[2] = f64::NAN;
    r.damping[2] = f64::NAN;
    let text = to_csv_string(&r).unwrap();
    let rows = parse(&text);
    assert_eq!(rows[2][0], Some(2.0));
    assert_eq!((rows[2][1], rows[2][3], rows[2][5], rows[2][6]), (None, None, None, None));
    assert!(
        rows[2][2].is_some()
            && rows[2][4].is_some()
            && rows[2][7].is_some()
            && rows[2][8].is_some()
    );
    assert!(rows[1].iter().all(Option::is_some));
}

#[test]
fn bad_input_is_rejected_and_nothing_is_written() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("3-3.csv");
    let mut r = first_order(&[0.5, 1.0]);
    r.damping_hat.pop();
    let err = write_csv(&path, &r).unwrap_err();
    assert_eq!(
        err.kind,
        WriteErrorKind::Invalid {
            what: "damping_hat".into(),
            detail: "1 values for 2 frequencies".into()
        }
    );
    assert_eq!(err.path.as_deref(), Some(path.as_path()));
    let mut r = first_order(&[1.0, 0.5]);
    assert_eq!(
        to_csv_string(&r).unwrap_err().kind,
        WriteErrorKind::Invalid {
            what: "omega".into(),
            detail: "not ascending at entry 2 (0.5 after 1)".into()
        }
    );
    r = first_order(&[0.5, 1.0]);
    r.added_mass_hat[1] = f64::NAN;
    assert_eq!(
        to_csv_string(&r).unwrap_err().to_string(),
        "non-finite value NaN in added_mass_hat at omega = 1 rad/s"
    );
    assert!(!path.exists());
    write_csv(&path, &first_order(&[0.5, 1.0])).unwrap();
    assert_eq!(parse(&std::fs::read_to_string(&path).unwrap()).len(), 2);
    assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 1);
}
