//! `fdi fresp fit`.

use num_complex::Complex64;

use crate::{fdi, stderr, stdout, tmp, write};

/// CSV samples of H(s) = (2s + 1)/(s² + 0.4s + 4) on 80 log-spaced frequencies.
fn csv() -> String {
    let mut s = String::from("omega,re,im\n");
    for k in 0..80 {
        let w = 10f64.powf(-2.0 + 3.0 * k as f64 / 79.0);
        let sj = Complex64::new(0.0, w);
        let h = (sj * 2.0 + 1.0) / (sj * sj + sj * 0.4 + 4.0);
        s.push_str(&format!("{w:e},{:e},{:e}\n", h.re, h.im));
    }
    s
}

#[test]
fn json_output_recovers_the_model() {
    let dir = tmp();
    write(dir.path(), "h.csv", &csv());
    let o = fdi(dir.path(), &["fresp", "fit", "h.csv", "--num", "1", "--den", "2", "--json"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let v: serde_json::Value = serde_json::from_str(&stdout(&o)).expect("one JSON object");
    let num: Vec<f64> = serde_json::from_value(v["num"].clone()).unwrap();
    let den: Vec<f64> = serde_json::from_value(v["den"].clone()).unwrap();
    // Highest power first, denominator monic.
    for (got, want) in num.iter().zip([2.0, 1.0]) {
        assert!((got - want).abs() < 1e-9, "num {num:?}");
    }
    for (got, want) in den.iter().zip([1.0, 0.4, 4.0]) {
        assert!((got - want).abs() < 1e-9, "den {den:?}");
    }
    assert_eq!(v["method"], "sk");
    assert_eq!(v["stable"], true);
    assert!(v["rel_rms_error"].as_f64().unwrap() < 1e-10);
    assert_eq!(v["poles"].as_array().unwrap().len(), 2);
    assert!(v["iterations"].as_u64().unwrap() >= 1);
}

#[test]
fn human_output_lists_poles_and_error() {
    let dir = tmp();
    write(dir.path(), "h.csv", &csv());
    let o = fdi(
        dir.path(),
        &["fresp", "fit", "h.csv", "--num", "1", "--den", "2", "--method", "gn", "--stable"],
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let out = stdout(&o);
    assert!(out.contains("method gn, numerator degree 1, denominator degree 2"), "{out}");
    assert!(out.contains("ωn 2.000000e0 rad/s, ζ 0.1000"), "{out}");
    assert!(out.contains("stable: yes"), "{out}");
}

#[test]
fn malformed_csv_names_the_line_and_prints_nothing_on_stdout() {
    let dir = tmp();
    write(dir.path(), "bad.csv", "omega,re,im\n0.1,1,2\n0.2,1\n");
    let o = fdi(dir.path(), &["fresp", "fit", "bad.csv", "--num", "0", "--den", "1", "--json"]);
    assert_eq!(o.status.code(), Some(1));
    assert!(stdout(&o).is_empty());
    assert_eq!(stderr(&o), "error: bad.csv:3: expected 3 fields `omega,re,im`, found 2\n");

    write(dir.path(), "word.csv", "omega,re,im\n0.1,abc,2\n");
    let o = fdi(dir.path(), &["fresp", "fit", "word.csv", "--num", "0", "--den", "1"]);
    assert_eq!(o.status.code(), Some(1));
    assert_eq!(stderr(&o), "error: word.csv:2: expected a number in column `re`, found `abc`\n");

    write(dir.path(), "dec.csv", "omega,re,im\n0.2,1,2\n0.1,1,2\n");
    let o = fdi(dir.path(), &["fresp", "fit", "dec.csv", "--num", "0", "--den", "1"]);
    assert_eq!(o.status.code(), Some(1));
    assert_eq!(
        stderr(&o),
        "error: invalid data in dec.csv: frequencies must be strictly increasing: index 1 has 0.1 rad/s after 0.2 rad/s\n"
    );
}

#[test]
fn too_few_frequencies_is_a_data_error() {
    let dir = tmp();
    write(dir.path(), "few.csv", "omega,re,im\n0.1,1,2\n0.2,1,2\n");
    let o = fdi(dir.path(), &["fresp", "fit", "few.csv", "--num", "2", "--den", "4"]);
    assert_eq!(o.status.code(), Some(1));
    assert_eq!(
        stderr(&o),
        "error: few.csv: fit failed: too few frequencies: 2 samples give 4 real equations, 7 parameters need at least as many\n"
    );
}

#[test]
fn usage_errors_exit_with_2() {
    let dir = tmp();
    let o = fdi(dir.path(), &["fresp", "fit", "missing.csv", "--num", "1", "--den", "2"]);
    assert_eq!(o.status.code(), Some(2));
    assert_eq!(stderr(&o), "error: missing.csv: no such file\n");
    let o = fdi(dir.path(), &["fresp", "fit", "x.csv", "--num", "1"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("--den <N>"), "{}", stderr(&o));
}
