//! Tests of the VERES `.re7` reader: the v1 and v2 fixtures (two speeds each), error messages,
//! and the real ShipX supply vessel.

// Exact comparisons are intended: the values are read or copied, not computed.
#![allow(clippy::float_cmp)]
// Fixture files hold rounded periods and frequencies such as 3.14159; they are data, not π.
#![allow(clippy::approx_constant)]

use std::path::{Path, PathBuf};

use super::*;

fn fixture(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/veres").join(name)
}

fn fixture_text(name: &str) -> String {
    std::fs::read_to_string(fixture(name)).unwrap()
}

fn close(got: f64, want: f64) -> bool {
    (got - want).abs() <= 1e-8 * want.abs()
}

/// The fixtures' added mass (see tests/data/veres/README.md).
fn added(speed_idx: usize, f: usize, i: usize, k: usize) -> f64 {
    let base = match (i, k) {
        (1, 1) => 2.0e6,
        (2, 2) => 1.5e7,
        (3, 3) => 5.0e7,
        (4, 4) => 9.0e9,
        (5, 5) => 1.0e9,
        (2, 4) | (4, 2) => -1.0e8,
        (1, 3) | (3, 1) => -4.0e6,
        (1, 5) | (5, 1) => -8.0e6,
        (3, 5) | (5, 3) => -7.0e7,
        _ => 0.0,
    };
    base * (1.0 + 0.1 * f as f64) * (1.0 + 0.01 * speed_idx as f64)
}

#[test]
fn v2_zero_speed_by_default() {
    let db = read(&fixture("v2-two-speeds.re7"), &VeresOptions::default()).unwrap();
    assert_eq!(db.omega, [0.4, 0.8, 1.2]);
    assert_eq!(db.forward_speed, 0.0);
    assert_eq!((db.rho, db.g), (1025.0, 9.8100004));
    assert_eq!(db.bodies, ["Tiny"]);
    assert!(db.a_inf.is_none() && db.a_zero.is_none());
    for f in 0..3 {
        for (i, k) in [(2, 2), (2, 4), (1, 5), (4, 4)] {
            assert!(close(db.added_mass.get(i, k, f), added(0, f, i, k)), "A({i},{k}) at {f}");
            assert!(close(db.damping.get(i, k, f), added(0, f, i, k) * 0.05 * (f + 1) as f64));
        }
    }
    // Strip theory: no surge, so surge couplings carry no data.
    assert!(!db.coupling_has_data(0, 0));
    assert!(!db.coupling_has_data(0, 2));
    assert!(db.coupling_has_data(2, 4));
    let codes: Vec<&str> = db.warnings.iter().map(|w| w.code.as_str()).collect();
    assert_eq!(codes, ["additional-matrices-ignored"]);
    let meta = &db.source.metadata;
    for (k, v) in [
        ("veres_version", "2"),
        ("speeds", "0, 5"),
        ("headings", "2"),
        ("heading_used", "0"),
        ("roll_damping_lines", "yes"),
        ("xmtn", "40"),
        ("zmtn", "6"),
        ("lpp", "80"),
    ] {
        assert!(meta.contains(&(k.to_string(), v.to_string())), "{k} = {v} in {meta:?}");
    }
}

#[test]
fn v2_second_speed_by_option() {
    let db = read(&fixture("v2-two-speeds.re7"), &VeresOptions { speed: Some(5.0) }).unwrap();
    assert_eq!(db.forward_speed, 5.0);
    assert!(close(db.added_mass.get(2, 2, 1), added(1, 1, 2, 2)));
    let e = read(&fixture("v2-two-speeds.re7"), &VeresOptions { speed: Some(2.5) }).unwrap_err();
    assert_eq!(
        e.to_string(),
        format!(
            "{}: missing speed 2.5 m/s in the file (available: 0, 5 m/s; choose one with the speed option)",
            fixture("v2-two-speeds.re7").display()
        )
    );
}

#[test]
fn v1_without_version_line_or_roll_lines() {
    let db = read(&fixture("v1-two-speeds.re7"), &VeresOptions::default()).unwrap();
    // Written 1.0 then 0.5 rad/s: sorted ascending.
    assert_eq!(db.omega, [0.5, 1.0]);
    assert!(close(db.added_mass.get(3, 3, 0), added(0, 1, 3, 3)));
    assert!(close(db.added_mass.get(3, 3, 1), added(0, 0, 3, 3)));
    assert!(db.warnings.is_empty(), "{:?}", db.warnings);
    assert!(db.source.metadata.contains(&("veres_version".into(), "1".into())));
    assert!(db.source.metadata.contains(&("roll_damping_lines".into(), "no".into())));
    let db = parse(&fixture_text("v1-two-speeds.re7"), &VeresOptions { speed: Some(3.0) }).unwrap();
    assert!(close(db.added_mass.get(4, 4, 1), added(1, 0, 4, 4)));
}

#[test]
fn heading_dependence_is_reported() {
    let text = fixture_text("v2-two-speeds.re7");
    // Change the heave added mass of the second heading (90°) at the first frequency.
    let mut lines: Vec<String> = text.split("\r\n").map(str::to_string).collect();
    let heading_90 = lines.iter().position(|l| l.trim() == "90.00").unwrap();
    let heave_row = heading_90 + 2 + 2; // frequency line, then rows 1, 2 of A: row 3 is heave
    lines[heave_row] = lines[heave_row].replacen("0.15000000E+08", "0.15500000E+08", 1);
    let db = parse(&lines.join("\r\n"), &VeresOptions::default()).unwrap();
    let w = db.warnings.iter().find(|w| w.code == WarningCode::HeadingDependent).unwrap();
    assert_eq!(w.line, Some(heave_row));
    // The first heading's values are used.
    assert!(close(db.added_mass.get(2, 2, 0), 1.5e7));
}

#[test]
fn errors_name_the_line_and_what_was_expected() {
    let text = fixture_text("v2-two-speeds.re7");
    let lines: Vec<&str> = text.split("\r\n").collect();
    let with = |idx: usize, replacement: &str| {
        let mut l = lines.clone();
        l[idx] = replacement;
        parse(&l.join("\r\n"), &VeresOptions::default()).unwrap_err().to_string()
    };
    assert_eq!(parse("", &VeresOptions::default()).unwrap_err().to_string(), "the file is empty");
    assert_eq!(with(6, "1025.0"), "line 7: expected 2 numbers (ρ and g), found 1");
    assert_eq!(
        with(10, "     2     2     3     7"),
        "line 11: unsupported: ndof 7 (this reader handles 6 degrees of freedom)"
    );
    assert_eq!(
        with(10, "     2     0     3     6"),
        "line 11: invalid nhead: 0 (must be a positive integer)"
    );
    // Line 22 is row 2 of the added mass at the first frequency (line 20), line 34 row 2 of
    // its damping (after 6 rows of additional added mass).
    assert_eq!(
        with(21, "  0.1 0.2 0.3 0.4 0.5"),
        "line 22: expected 6 numbers (row 2 of the added mass at speed 0, heading 0, ω = 0.4), found 5"
    );
    assert_eq!(
        with(21, "  0.1 0.2 NaN 0.4 0.5 0.6"),
        "line 22: non-finite value NaN in row 2 of the added mass at speed 0, heading 0, ω = 0.4"
    );
    assert_eq!(
        with(33, "  0.1 0.2 0.3 0.4 0.5 x"),
        "line 34: expected a number (row 2 of the damping at speed 0, heading 0, ω = 0.4), found `x`"
    );
    // Truncated after the first frequency block (its roll-damping line is line 57).
    let truncated = lines[..57].join("\r\n");
    assert_eq!(
        parse(&truncated, &VeresOptions::default()).unwrap_err().to_string(),
        "line 58: expected a frequency line (frequency 2 of 3 at speed 0, heading 0), found end of file"
    );
    let extra = format!("{text}  1.0\r\n");
    assert_eq!(
        parse(&extra, &VeresOptions::default()).unwrap_err().to_string(),
        "line 480: expected the end of the file after 2 speeds × 2 headings × 3 frequencies, found more lines"
    );
    // A huge count in the header fails at the end of the file, without allocating for it.
    // Huge counts in the header: the reader follows the file and fails where it disagrees
    // (the 90° heading line read as a 4th frequency), without allocating for the counts.
    assert_eq!(
        with(10, "     999999999     999999999     999999999     6"),
        "line 135: expected 6 numbers (row 1 of the added mass at speed 0, heading 0, ω = 90), found 1"
    );
}

#[test]
fn real_supply_vessel() {
    let path = Path::new(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../../shared/data/veres-supply/input.re7"
    ));
    if !path.is_file() {
        return;
    }
    let db = read(path, &VeresOptions::default()).unwrap();
    assert_eq!(db.n_dofs(), 6);
    assert_eq!(db.n_freqs(), 36);
    assert!((db.omega[0] - 0.1047198).abs() < 1e-12);
    assert!((db.omega[35] - 3.141593).abs() < 1e-12);
    // First frequency block of the file: A22 = 0.28169215E+07, A35 = -0.12841295E+09,
    // B33 = 0.14566249E+07.
    assert_eq!(db.added_mass.get(1, 1, 0), 0.28169215e7);
    assert_eq!(db.added_mass.get(2, 4, 0), -0.12841295e9);
    assert_eq!(db.damping.get(2, 2, 0), 0.14566249e7);
    assert!(!db.coupling_has_data(0, 0));
    assert_eq!((db.rho, db.g), (1025.0, 9.8100004));
    assert!(db.a_inf.is_none());
    let meta = &db.source.metadata;
    assert!(meta.contains(&("headings".into(), "19".into())));
    assert!(meta.contains(&("veres_version".into(), "2".into())));
    assert!(!db.warnings.iter().any(|w| w.code == WarningCode::HeadingDependent));
}

/// A density or gravity that is not positive is rejected at its line.
/// See: "Hostile and degenerate input", reader validation.
#[test]
fn non_positive_rho_and_g_are_rejected_at_their_line() {
    let text = fixture_text("v1-two-speeds.re7");
    let env = "  0.10250000E+04  0.98100004E+01";
    assert!(text.contains(env), "the fixture changed");
    let with = |line: &str| {
        parse(&text.replacen(env, line, 1), &VeresOptions::default()).unwrap_err().to_string()
    };
    assert_eq!(
        with("  -0.10250000E+04  0.00000000E+00"),
        "line 7: invalid density ρ (kg/m³): -1025 (must be positive)"
    );
    assert_eq!(
        with("  0.10250000E+04  0.00000000E+00"),
        "line 7: invalid gravity g (m/s²): 0 (must be positive)"
    );
    assert_eq!(with("  0.10250000E+04  NaN"), "line 7: non-finite value NaN in ρ and g");
}
