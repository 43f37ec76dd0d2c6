//! Tests of the WAMIT `.1` reader: one inline snippet per quirk, the hand-written fixtures in
//! `tests/data/wamit/`, and the real MSS FPSO when `../shared/data` is present.

// Exact comparisons are intended: the values are read or copied, not computed.
#![allow(clippy::float_cmp)]
// Fixture files hold rounded periods and frequencies such as 3.14159; they are data, not π.
#![allow(clippy::approx_constant)]

use std::path::{Path, PathBuf};

use super::*;

const RHO: f64 = 1025.0;

fn ok(text: &str) -> HydroDatabase {
    parse(text, &WamitOptions::default()).unwrap()
}

fn err(text: &str) -> String {
    parse(text, &WamitOptions::default()).unwrap_err().to_string()
}

fn close(got: f64, want: f64) -> bool {
    (got - want).abs() <= 1e-12 * want.abs().max(1e-300)
}

fn fixture(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/wamit").join(name)
}

fn codes(db: &HydroDatabase) -> Vec<&str> {
    db.warnings.iter().map(|w| w.code.as_str()).collect()
}

#[test]
fn limits_and_one_period() {
    let db = ok(
        " -0.100000E+01     3     3  2.0E+00\n  0.000000E+00     3     3  1.0E+00\n  0.200000E+01     3     3  1.5E+00  3.0E-01\n",
    );
    assert_eq!(db.n_dofs(), 6);
    assert_eq!(db.omega.len(), 1);
    assert!(close(db.omega[0], PI));
    assert!(close(db.added_mass.get(2, 2, 0), 1.5 * RHO));
    // B = B̄ ρ ω L³
    assert!(close(db.damping.get(2, 2, 0), 0.3 * RHO * PI));
    assert!(close(db.a_zero.as_ref().unwrap().get(2, 2), 2.0 * RHO));
    assert!(close(db.a_inf.as_ref().unwrap().get(2, 2), 1.0 * RHO));
    assert!(db.coupling_has_data(2, 2));
    assert!(!db.coupling_has_data(0, 0));
    assert_eq!(db.added_mass.get(0, 0, 0), 0.0);
    assert_eq!(db.rho, RHO);
    assert_eq!(codes(&db), ["ulen-assumed"]);
    assert_eq!(db.dof_labels, ["Surge", "Sway", "Heave", "Roll", "Pitch", "Yaw"]);
}

#[test]
fn length_scale_exponents() {
    // k = 3 translation-translation, 4 mixed, 5 rotation-rotation.
    let text = "1.0 1 1 1.0 1.0\n1.0 1 5 1.0 1.0\n1.0 5 1 1.0 1.0\n1.0 4 6 1.0 1.0\n";
    let options = WamitOptions { ulen: Some(2.0), rho: 1000.0, ..WamitOptions::default() };
    let db = parse(text, &options).unwrap();
    let w = 2.0 * PI;
    assert!(close(db.added_mass.get(0, 0, 0), 1000.0 * 8.0));
    assert!(close(db.added_mass.get(0, 4, 0), 1000.0 * 16.0));
    assert!(close(db.added_mass.get(4, 0, 0), 1000.0 * 16.0));
    assert!(close(db.added_mass.get(3, 5, 0), 1000.0 * 32.0));
    assert!(close(db.damping.get(3, 5, 0), 1000.0 * 32.0 * w));
    assert_eq!(db.rho, 1000.0);
    assert!(codes(&db).is_empty());
    assert!(db.source.metadata.contains(&("ulen_source".into(), "option".into())));
}

#[test]
fn fortran_d_exponents_tabs_crlf_and_blank_lines() {
    let db = ok("\r\n -1.0D+00\t1\t1\t2.0D+03\r\n\r\n\t 1.0D+00\t1\t1\t1.5D+03\t2.0D-01 \r\n\r\n");
    assert!(close(db.added_mass.get(0, 0, 0), 1.5e3 * RHO));
    assert!(close(db.a_zero.as_ref().unwrap().get(0, 0), 2.0e3 * RHO));
    assert!(db.a_inf.is_none());
}

#[test]
fn rows_in_any_order_are_sorted_by_omega() {
    let db = ok(
        "2.0 1 1 2.0 0.2\n1.0 1 1 1.0 0.1\n4.0 1 1 4.0 0.4\n1.0 2 2 1.5 0.1\n4.0 2 2 4.5 0.4\n2.0 2 2 2.5 0.2\n",
    );
    let want = [2.0 * PI / 4.0, 2.0 * PI / 2.0, 2.0 * PI];
    assert_eq!(db.omega.len(), 3);
    assert!(db.omega.iter().zip(want).all(|(&g, w)| close(g, w)));
    assert_eq!(db.added_mass.coupling(0, 0), [4.0 * RHO, 2.0 * RHO, RHO]);
    assert_eq!(db.added_mass.coupling(1, 1), [4.5 * RHO, 2.5 * RHO, 1.5 * RHO]);
}

#[test]
fn partially_missing_pair_is_zero_with_warning() {
    let db = ok("1.0 1 1 1.0 0.1\n1.0 3 3 1.0 0.1\n2.0 1 1 2.0 0.2\n");
    assert_eq!(db.added_mass.coupling(2, 2), [0.0, RHO]);
    let w = db.warnings.iter().find(|w| w.code == WarningCode::MissingRows).unwrap();
    assert_eq!(
        w.message,
        "couplings present at only some frequencies, set to 0 at the others: (3,3) at 1 of 2"
    );
}

#[test]
fn column_count_errors_name_the_line() {
    assert_eq!(
        err("1.0 1 1 1.0 0.1\n\n1.0 1 2\n"),
        "line 3: expected 5 columns `PER I J A B`, found 3"
    );
    assert_eq!(err("1.0 1 1 1.0\n"), "line 1: expected 5 columns `PER I J A B`, found 4");
    assert_eq!(err("1.0 1 1 1.0 0.1 7\n"), "line 1: expected 5 columns `PER I J A B`, found 6");
    assert_eq!(err("-1.0 1 1\n"), "line 1: expected 4 columns `PER I J A`, found 3");
}

#[test]
fn bad_values_are_errors() {
    assert_eq!(err("1.0 1 1 NaN 0.1\n"), "line 1: non-finite value NaN in A");
    assert_eq!(err("1.0 1 1 1.0 -inf\n"), "line 1: non-finite value -inf in B");
    assert_eq!(
        err("1.0 1 1 1.0 0.1\n1.0 1 x 1.0 0.1\n"),
        "line 2: expected an integer DOF index (J), found `x`"
    );
    assert_eq!(err("1.0 0 1 1.0 0.1\n"), "line 1: invalid DOF index I: 0 (indices start at 1)");
    assert_eq!(err("1.0 1 1 1,5 0.1\n"), "line 1: expected a number (A), found `1,5`");
    assert_eq!(
        err("1.0 1 1 1.0 0.1\n-2.0 1 1 1.0 0.1\n"),
        "line 2: invalid period: -2 s (the only negative value allowed is -1, the infinite period)"
    );
    assert_eq!(err(""), "the file is empty");
    assert_eq!(err("\n \r\n\t\n"), "the file is empty");
}

#[test]
fn duplicate_rows() {
    assert_eq!(
        err("1.0 1 1 1.0 0.1\n2.0 1 1 1.0 0.1\n1.0 1 1 1.0 0.2\n"),
        "line 3: inconsistent data: row PER 1 I 1 J 1 repeats line 1 with different values (A 1 B 0.1 there, A 1 B 0.2 here)"
    );
    assert_eq!(
        err("-1.0 1 1 1.0\n-1.0 1 1 2.0\n"),
        "line 2: inconsistent data: row PER -1 I 1 J 1 repeats line 1 with different values (A 1 there, A 2 here)"
    );
    let db = ok("1.0 1 1 1.0 0.1\n1.0 1 1 1.0 0.1\n0.1E+01 1 1 0.1E+01 0.1\n");
    let w = db.warnings.iter().find(|w| w.code == WarningCode::DuplicateRow).unwrap();
    assert_eq!(w.line, Some(2));
    assert_eq!(
        w.message,
        "2 row(s) repeat an earlier row with identical values and were ignored (first: line 2 repeats line 1)"
    );
    assert_eq!(db.omega.len(), 1);
}

#[test]
fn limit_rows_with_five_columns_drop_the_damping() {
    let db = ok("-1.0 1 1 2.0 0.0\n0.0 1 1 1.0 0.5\n1.0 1 1 1.5 0.1\n");
    assert!(close(db.a_inf.as_ref().unwrap().get(0, 0), RHO));
    let w = db.warnings.iter().find(|w| w.code == WarningCode::LimitDampingIgnored).unwrap();
    assert_eq!(w.line, Some(2));
}

#[test]
fn iperout_two_reads_omega() {
    let options = WamitOptions { iperout: Some(2), ..WamitOptions::default() };
    let db = parse("-1 1 1 2.0\n0 1 1 1.0\n3.0 1 1 1.5 0.1\n0.5 1 1 1.7 0.2\n", &options).unwrap();
    assert_eq!(db.omega, [0.5, 3.0]);
    assert!(close(db.damping.get(0, 0, 0), 0.2 * RHO * 0.5));
    assert!(close(db.a_zero.as_ref().unwrap().get(0, 0), 2.0 * RHO));
    let e = parse("1.0 1 1 1.0 0.1\n-0.5 1 1 1.0 0.1\n", &options).unwrap_err();
    assert_eq!(
        e.to_string(),
        "line 2: invalid frequency: -0.5 rad/s (the only negative value allowed is -1, the infinite period)"
    );
}

#[test]
fn other_iperout_values_are_unsupported() {
    let options = WamitOptions { iperout: Some(3), ..WamitOptions::default() };
    assert_eq!(
        parse("1.0 1 1 1.0 0.1\n", &options).unwrap_err().to_string(),
        "unsupported: IPEROUT 3 (infinite-depth nondimensional wavenumber KL; this reader handles 1 = period in s and 2 = frequency in rad/s)"
    );
}

#[test]
fn header_line_is_skipped() {
    let db = ok(" WAMIT  .1 file  NUMHDR=1\n1.0 1 1 1.0 0.1\n");
    assert_eq!(db.omega.len(), 1);
    assert!(db.source.metadata.contains(&("header".into(), "WAMIT  .1 file  NUMHDR=1".into())));
    assert_eq!(err("text\nmore text\n"), "line 2: expected 5 columns `PER I J A B`, found 2");
}

#[test]
fn generalised_modes() {
    let text = "1.0 1 1 1.0 0.1\n1.0 7 7 2.0 0.2\n1.0 5 7 3.0 0.3\n";
    let one_body = WamitOptions { nbody: Some(1), ulen: Some(1.0), ..WamitOptions::default() };
    let db = parse(text, &one_body).unwrap();
    assert_eq!(db.n_dofs(), 7);
    assert_eq!(db.dof_labels[6], "Mode7");
    assert_eq!(db.bodies, ["Body 1"]);
    assert!(close(db.added_mass.get(6, 6, 0), 2.0 * RHO));
    assert!(db.source.metadata.contains(&("generalised_modes".into(), "1".into())));
    let scaled = WamitOptions { ulen: Some(2.0), ..one_body.clone() };
    assert_eq!(
        parse(text, &scaled).unwrap_err().to_string(),
        "unsupported: generalised modes (indices 7 to 7 above 6·NBODY = 6) with length scale 2 m; \
         their nondimensionalisation depends on the mode shape, so ULEN must be 1 (as in HydroDyn)"
    );
    // Without NBODY, index 7 is the surge of a second body.
    let db = parse(text, &WamitOptions::default()).unwrap();
    assert_eq!(db.n_dofs(), 12);
    assert_eq!(db.dof_labels[6], "Body 2__Surge");
}

#[test]
fn bad_options_are_errors() {
    let options = WamitOptions { rho: -1.0, ..WamitOptions::default() };
    assert_eq!(
        parse("1 1 1 1 1\n", &options).unwrap_err().to_string(),
        "invalid density: -1 kg/m³ (must be positive)"
    );
    let options = WamitOptions { ulen: Some(0.0), ..WamitOptions::default() };
    assert_eq!(
        parse("1 1 1 1 1\n", &options).unwrap_err().to_string(),
        "invalid length scale: 0 m (must be positive)"
    );
}

#[test]
fn huge_indices_do_not_allocate() {
    assert_eq!(
        err("1.0 1000000 1 1.0 0.1\n"),
        "line 1: invalid DOF index I: 1000000 exceeds the supported maximum 1000"
    );
    let many: String = (1..=200).map(|p| format!("{p}.0 1000 1000 1.0 0.1\n")).collect();
    assert_eq!(
        err(&many),
        "unsupported: 1002 × 1002 couplings × 200 frequencies exceed the limit of 16777216 values"
    );
    let few: String = (1..=4).map(|p| format!("{p}.0 1000 1000 1.0 0.1\n")).collect();
    assert_eq!(
        err(&few),
        "invalid DOF indices: the largest index is 1002 but the file has only 4 rows; 1002 × 1002 couplings × 4 \
         frequencies would need 4016016 values (a corrupt index?)"
    );
}

#[test]
fn out_and_cfg_snippets() {
    let out = parse_out(" Gravity:     9.81000                Length scale:        1.00000\n Water depth:        infinite\n XBODY =    0.0000 YBODY =    0.0000\n").unwrap();
    assert_eq!(
        out,
        OutInfo {
            ulen: Some(1.0),
            g: Some(9.81),
            depth: Some(None),
            nbody: Some(1),
            version: None
        }
    );
    assert_eq!(
        parse_out(" Gravity:     9.81000                Length scale:       -3.0\n")
            .unwrap_err()
            .to_string(),
        "line 1: invalid length scale: -3 (must be positive)"
    );
    assert_eq!(
        parse_cfg("IPERIO=1\nipErout = 2 ! omega\n").unwrap(),
        CfgInfo { iperout: Some(2), numhdr: None }
    );
    assert_eq!(
        parse_cfg("IPERIO=1\r\nNUMHDR=1\r\n").unwrap(),
        CfgInfo { iperout: Some(1), numhdr: Some(true) }
    );
    assert_eq!(
        parse_cfg("IPEROUT=x\n").unwrap_err().to_string(),
        "line 1: expected an integer value of IPEROUT, found `x`"
    );
}

#[test]
fn two_body_fixture_with_out() {
    let db = read(&fixture("twobody.1"), &WamitOptions::default()).unwrap();
    assert_eq!(db.n_dofs(), 12);
    assert_eq!(db.bodies, ["Body 1", "Body 2"]);
    assert_eq!(db.dof_labels[8], "Body 2__Heave");
    assert_eq!(db.g, 9.80665);
    assert_eq!(db.depth, Some(50.0));
    assert!(codes(&db).is_empty(), "{:?}", db.warnings);
    let l: f64 = 2.0;
    // Periods 3.14159 s and 6.28319 s -> ascending omega.
    let w = [2.0 * PI / 6.28319, 2.0 * PI / 3.14159];
    assert!(db.omega.iter().zip(w).all(|(&g, w)| close(g, w)));
    assert!(close(db.added_mass.get(0, 0, 0), 0.9 * RHO * l.powi(3)));
    assert!(close(db.added_mass.get(2, 8, 1), 0.3 * RHO * l.powi(3)));
    assert!(close(db.damping.get(8, 2, 1), 0.1 * RHO * w[1] * l.powi(3)));
    assert!(close(db.added_mass.get(4, 4, 0), 2.8 * RHO * l.powi(5)));
    assert!(close(db.added_mass.get(2, 4, 0), 0.35 * RHO * l.powi(4)));
    assert!(close(db.a_zero.as_ref().unwrap().get(4, 4), 3.0 * RHO * l.powi(5)));
    assert!(close(db.a_inf.as_ref().unwrap().get(2, 8), 0.25 * RHO * l.powi(3)));
    assert!(!db.coupling_has_data(4, 2));
    let meta = &db.source.metadata;
    for (k, v) in [
        ("ulen", "2"),
        ("ulen_source", ".out"),
        ("nbody", "2"),
        ("nbody_source", ".out"),
        ("wamit_version", "7.062"),
    ] {
        assert!(meta.contains(&(k.to_string(), v.to_string())), "{k} = {v} in {meta:?}");
    }
    // An option overrides the .out, with a warning.
    let db =
        read(&fixture("twobody.1"), &WamitOptions { ulen: Some(1.0), ..WamitOptions::default() })
            .unwrap();
    assert!(close(db.added_mass.get(4, 4, 0), 2.8 * RHO));
    assert_eq!(codes(&db), ["ulen-overridden"]);
}

#[test]
fn iperout_from_cfg_fixture() {
    let db = read(&fixture("omega.1"), &WamitOptions::default()).unwrap();
    assert_eq!(db.omega, [0.5, 1.0, 1.5]);
    assert!(close(db.damping.get(0, 0, 2), 0.4 * RHO * 1.5));
    assert!(db.source.metadata.contains(&("iperout_source".into(), ".cfg".into())));
    // The option wins over the .cfg.
    let db =
        read(&fixture("omega.1"), &WamitOptions { iperout: Some(1), ..WamitOptions::default() })
            .unwrap();
    assert!(close(db.omega[0], 2.0 * PI / 1.5));
}

#[test]
fn descending_fixture_with_missing_pairs() {
    let db = read(&fixture("descending.1"), &WamitOptions::default()).unwrap();
    assert_eq!(db.omega.len(), 3);
    assert!(db.omega.windows(2).all(|w| w[0] < w[1]));
    assert!(close(db.omega[0], 2.0 * PI / 125.664));
    assert_eq!(db.added_mass.coupling(0, 4), [0.9 * RHO, 0.7 * RHO, 0.0]);
    assert!(!db.coupling_has_data(1, 1));
    assert_eq!(codes(&db), ["ulen-assumed", "missing-rows"]);
    assert!(db.source.path.as_deref().unwrap().ends_with("descending.1"));
}

#[test]
fn read_names_the_path() {
    let e = read(&fixture("missing.1"), &WamitOptions::default()).unwrap_err();
    assert!(e.to_string().starts_with(&format!("{}: ", fixture("missing.1").display())), "{e}");
    let e = read(&fixture("omega.cfg"), &WamitOptions::default()).unwrap_err();
    assert_eq!(
        e.to_string(),
        format!("{}:2: expected 5 columns `PER I J A B`, found 1", fixture("omega.cfg").display())
    );
}

/// The real MSS FPSO against the MSS `vessel` struct of the same run (z-down axes).
#[test]
fn real_fpso_matches_mss() {
    let data = Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/../../../shared/data"));
    if !data.join("wamit-fpso/fpso.1").is_file() {
        return;
    }
    let db = read(&data.join("wamit-fpso/fpso.1"), &WamitOptions::default()).unwrap();
    assert_eq!(db.n_dofs(), 6);
    assert_eq!(db.n_freqs(), 58);
    assert!(db.warnings.is_empty(), "{:?}", db.warnings);
    assert_eq!(db.depth, None);
    let json: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(data.join("mss-fpso-demo/fpso.json")).unwrap(),
    )
    .unwrap();
    let freqs: Vec<f64> = serde_json::from_value(json["freqs"].clone()).unwrap();
    let a: Vec<Vec<Vec<f64>>> = serde_json::from_value(json["A"].clone()).unwrap();
    let b: Vec<Vec<Vec<f64>>> = serde_json::from_value(json["B"].clone()).unwrap();
    let a_inf: Vec<Vec<f64>> = serde_json::from_value(json["Ainf"].clone()).unwrap();
    assert_eq!(freqs.len(), 59);
    let t = [1.0, -1.0, -1.0, 1.0, -1.0, -1.0];
    let rel = |got: f64, want: f64| (got - want).abs() <= 1e-6 * want.abs().max(1e-9);
    let mut checked = 0;
    for f in 0..58 {
        assert!(rel(db.omega[f], freqs[f + 1]), "omega[{f}]");
        for i in 0..6 {
            for k in 0..6 {
                let s = t[i] * t[k];
                assert!(rel(db.added_mass.get(i, k, f) * s, a[i][k][f + 1]), "A({i},{k}) at {f}");
                assert!(rel(db.damping.get(i, k, f) * s, b[i][k][f + 1]), "B({i},{k}) at {f}");
                checked += 1;
            }
        }
    }
    assert_eq!(checked, 58 * 36);
    for i in 0..6 {
        for k in 0..6 {
            let s = t[i] * t[k];
            assert!(rel(db.a_inf.as_ref().unwrap().get(i, k) * s, a_inf[i][k]), "Ainf({i},{k})");
            assert!(rel(db.a_zero.as_ref().unwrap().get(i, k) * s, a[i][k][0]), "A0({i},{k})");
        }
    }
    // Spot values: heave-heave and heave-pitch at the first frequency (A̅33 = 1.675587E+05 at
    // PER = 1.05 s, so A33 = 1.675587E+05 * 1025 kg).
    assert!(rel(db.added_mass.get(2, 2, 57), 1.675587e5 * RHO));
    assert!(rel(db.added_mass.get(2, 4, 57), -3.683649e4 * RHO));
}

/// A `.out` declaring two bodies beside a `.1` with rows for the first only: the twelve DOFs
/// are kept (a `.1` may omit a fixed body's modes), with a warning naming both files.
/// See: "Hostile and degenerate input", reader validation.
#[test]
fn a_body_of_the_out_without_rows_in_the_1_is_a_warning() {
    let dir = tempfile::tempdir().unwrap();
    let one = dir.path().join("run.1");
    std::fs::write(&one, " -1.0 3 3 2.0\n 0.0 3 3 1.0\n 6.283185307179586 3 3 1.5 0.3\n").unwrap();
    let out = dir.path().join("run.out");
    std::fs::write(
        &out,
        " Length scale:        1.000000\n Body number: N=   1   Total panels:   256\n \
         Body number: N=   2   Total panels:   256\n",
    )
    .unwrap();
    let db = read(&one, &WamitOptions::default()).unwrap();
    assert_eq!(db.n_dofs(), 12);
    let w: Vec<_> = db.warnings.iter().filter(|w| w.code == WarningCode::BodyWithoutData).collect();
    assert_eq!(w.len(), 1, "{:?}", db.warnings);
    assert_eq!(
        w[0].message,
        format!(
            "{} says NBODY = 2 (12 DOFs) but the .1 has no row for DOFs 7 to 12 (body 2); their \
             couplings carry no data (check that the .out belongs to the same run)",
            out.display()
        )
    );
    // A second body with rows: no warning.
    std::fs::write(&one, " 6.283185307179586 3 3 1.5 0.3\n 6.283185307179586 9 9 1.5 0.3\n")
        .unwrap();
    let db = read(&one, &WamitOptions::default()).unwrap();
    assert!(db.warnings.iter().all(|w| w.code != WarningCode::BodyWithoutData));
}

/// The `.out` values given only after the first "Wave period" line are still found, at their
/// line, and the header's own values win over later ones.
#[test]
fn out_values_after_the_header_are_found_at_their_line() {
    let out = parse_out(
        " WAMIT  Version\n Gravity:  9.8\n XBODY = 0\n Wave period = infinite\n XBODY = 1\n \
         Length scale:   2.5\n Gravity:  1.0\n Body number: N=   3\n Water depth:  INFINITE\n \
         WAMIT  Version 7.1\n",
    )
    .unwrap();
    assert_eq!(
        out,
        OutInfo {
            ulen: Some(2.5),
            g: Some(9.8),
            depth: Some(None),
            nbody: Some(3),
            version: Some("7.1".into())
        }
    );
    assert_eq!(
        parse_out(" Wave period = zero\r\n x\r\n Water depth:  -4\r\n Length scale: -1\r\n")
            .unwrap_err()
            .to_string(),
        "line 3: invalid water depth: -4 (must be positive)"
    );
    // Two labels on one line after the header: checked in the header's order.
    assert_eq!(
        parse_out(" Wave period\n Gravity: -1  Length scale: -2\n").unwrap_err().to_string(),
        "line 2: invalid length scale: -2 (must be positive)"
    );
}

mod out_equivalence {
    use proptest::prelude::*;

    use super::*;

    /// The line-by-line reading of the whole `.out` that [`parse_out`] replaced (kept as the
    /// reference: the faster reading must give the same answer, or the same error).
    fn parse_out_by_lines(text: &str) -> Result<OutInfo, ReadError> {
        fn value_after<'a>(line: &'a str, label: &str) -> Option<&'a str> {
            let pos = line.find(label)?;
            line[pos + label.len()..].split_whitespace().next()
        }
        let mut info = OutInfo::default();
        let (mut xbody_lines, mut max_body_number, mut in_results) = (0usize, 0usize, false);
        for (line_no, line) in text::lines(text) {
            if line.contains("Wave period") {
                in_results = true;
            }
            if info.version.is_none()
                && let Some(v) = value_after(line, "WAMIT  Version")
            {
                info.version = Some(v.to_string());
            }
            if info.ulen.is_none()
                && let Some(v) = value_after(line, "Length scale:")
            {
                info.ulen = Some(text::positive_number(v, line_no, "length scale")?);
            }
            if info.g.is_none()
                && let Some(v) = value_after(line, "Gravity:")
            {
                info.g = Some(text::positive_number(v, line_no, "gravity")?);
            }
            if info.depth.is_none()
                && let Some(v) = value_after(line, "Water depth:")
            {
                info.depth = Some(if v.eq_ignore_ascii_case("infinite") {
                    None
                } else {
                    Some(text::positive_number(v, line_no, "water depth")?)
                });
            }
            if !in_results && line.trim_start().starts_with("XBODY =") {
                xbody_lines += 1;
            }
            if let Some(v) = value_after(line, "Body number: N=")
                && let Ok(n) = v.parse::<usize>()
                && n <= text::MAX_DOFS / 6
            {
                max_body_number = max_body_number.max(n);
            }
        }
        let nbody = xbody_lines.max(max_body_number);
        info.nbody = (nbody > 0).then_some(nbody);
        Ok(info)
    }

    /// Pieces of `.out` lines: every label, values good and bad, and separators.
    fn piece() -> impl Strategy<Value = &'static str> {
        prop::sample::select(vec![
            "WAMIT  Version",
            "Length scale:",
            "Gravity:",
            "Water depth:",
            "Body number: N=",
            "XBODY =",
            "Wave period",
            " ",
            "   ",
            "\n",
            "\r\n",
            "\u{feff}",
            "é",
            "1.5",
            "-2",
            "0",
            "7",
            "200",
            "infinite",
            "x",
        ])
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(2048))]

        #[test]
        fn parse_out_reads_as_the_whole_log_line_by_line(pieces in prop::collection::vec(piece(), 0..40)) {
            let text: String = pieces.concat();
            let got = parse_out(&text).map_err(|e| e.to_string());
            let want = parse_out_by_lines(&text).map_err(|e| e.to_string());
            prop_assert_eq!(got, want, "{:?}", text);
        }
    }
}

/// A `.out` is read only as far as its header when the header answers every value: the
/// results after it (here 120 kB, with bytes that are not UTF-8 and a further "Body number"
/// line that a reading of the whole log would count) are neither read nor decoded. A header
/// that leaves a value unanswered sends the reader on through the results, as before.
#[test]
fn the_out_is_read_to_its_header_when_the_header_answers_every_value() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("run.out");
    let results = |bytes: &mut Vec<u8>| {
        for _ in 0..4000 {
            bytes.extend_from_slice(b"    1   1   1.0E+00   2.0E+00 \xff\xfe\n");
        }
        bytes.extend_from_slice(b" Body number: N=   7\n Water depth:   50.0\n");
    };
    let header = " WAMIT  Version 7.4\n Gravity:  9.80665   Length scale:  2.0\n \
                  Water depth:  infinite\n XBODY =  0.0 0.0 0.0 0.0\n Wave period (sec) = 1.0\n";
    let mut bytes = header.as_bytes().to_vec();
    results(&mut bytes);
    std::fs::write(&out, &bytes).unwrap();
    assert_eq!(
        read_out(&out).unwrap(),
        OutInfo {
            ulen: Some(2.0),
            g: Some(9.80665),
            depth: Some(None),
            nbody: Some(1),
            version: Some("7.4".into())
        }
    );
    assert_eq!(parse_out(&String::from_utf8_lossy(&bytes)).unwrap().nbody, Some(7));

    // No depth in the header: the whole log is read, the depth found after the results.
    let mut bytes = header.replace(" Water depth:  infinite\n", "").into_bytes();
    results(&mut bytes);
    std::fs::write(&out, &bytes).unwrap();
    let info = read_out(&out).unwrap();
    assert_eq!((info.depth, info.nbody), (Some(Some(50.0)), Some(7)));
}

fn hams(case: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/data/hams")
        .join(case)
        .join("Output/Wamit_format/Buoy.1")
}

fn meta<'a>(db: &'a HydroDatabase, key: &str) -> Option<&'a str> {
    db.source.metadata.iter().find(|(k, _)| k == key).map(|(_, v)| v.as_str())
}

/// The largest relative difference between two slices of equal length.
fn max_rel(a: &[f64], b: &[f64]) -> f64 {
    assert_eq!(a.len(), b.len());
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y).abs() / x.abs().max(y.abs()).max(1e-300))
        .fold(0.0, f64::max)
}

/// HAMS runs that differ only in what the first column holds read to the same database as the
/// run that writes periods: ω within the seven digits HAMS prints, the coefficients (the same
/// printed numbers) exactly, B through ω; the limits, flagged 0 and -1 the other way round for
/// the columns that grow with ω, in their places.
#[test]
fn hams_output_types_read_alike() {
    for (truth, cases) in [
        ("lid_period", &["lid_frequency", "lid_wavenumber", "lid_wavelength"][..]),
        ("depth20_period", &["depth20_wavenumber"][..]),
    ] {
        let want = read(&hams(truth), &WamitOptions::default()).unwrap();
        assert_eq!(want.omega.len(), 20, "{truth}");
        assert!((want.omega[0] - 0.15).abs() < 1e-6 && (want.omega[19] - 3.0).abs() < 1e-6);
        let finite_depth = want.depth.is_some();
        let warned: &[&str] = if finite_depth { &["hams-deep-limits"] } else { &[] };
        assert_eq!(codes(&want), warned, "{truth}");
        assert_eq!(want.a_inf.is_none(), finite_depth, "{truth}");
        for case in cases {
            let got = read(&hams(case), &WamitOptions::default()).unwrap();
            assert!(max_rel(&got.omega, &want.omega) < 2e-6, "{case}: {:?}", got.omega);
            assert_eq!(got.added_mass.values, want.added_mass.values, "{case}");
            assert!(max_rel(&got.damping.values, &want.damping.values) < 2e-6, "{case}");
            assert_eq!(got.a_inf, want.a_inf, "{case}");
            assert_eq!(got.a_zero, want.a_zero, "{case}");
            assert_eq!((got.depth, got.g), (want.depth, want.g), "{case}");
            assert_eq!(codes(&got), warned, "{case}");
        }
    }
}

/// What a HAMS control file gives: the depth, HAMS's gravity, ULEN = 1 without a warning, and
/// the first column's type in the metadata; A(0) is the larger heave added mass (the -1 row of
/// a period file, the 0 row of a frequency file).
#[test]
fn hams_control_file_facts() {
    let db = read(&hams("depth20_wavenumber"), &WamitOptions::default()).unwrap();
    assert_eq!(db.depth, Some(20.0));
    assert_eq!(db.g, HAMS_GRAVITY);
    assert_eq!(meta(&db, "first_column"), Some("wavenumber in 1/m (HAMS Output_frequency_type 2)"));
    assert_eq!(meta(&db, "first_column_source"), Some("ControlFile.in"));
    assert_eq!(meta(&db, "iperout"), None);
    assert_eq!(meta(&db, "ulen_source"), Some("HAMS"));
    assert!(meta(&db, "hams_control_file").unwrap().ends_with("Input/ControlFile.in"));
    let db = read(&hams("lid_frequency"), &WamitOptions::default()).unwrap();
    assert_eq!(db.depth, None);
    assert_eq!(meta(&db, "depth_source"), None);
    let (a0, ainf) = (db.a_zero.as_ref().unwrap().get(2, 2), db.a_inf.as_ref().unwrap().get(2, 2));
    assert!(close(a0, 2.908901e2 * RHO) && close(ainf, 2.371480e2 * RHO), "{a0} {ainf}");
    // The .1 and its control file are what a front end protects.
    let companions = companion_files(&hams("lid_frequency"));
    assert_eq!(companions.len(), 1);
    assert!(companions[0].ends_with("lid_frequency/Input/ControlFile.in"));
    // An iperout option wins (with WAMIT's meaning): the frequencies are then taken as periods.
    let db = read(&hams("lid_frequency"), &WamitOptions { iperout: Some(1), ..Default::default() })
        .unwrap();
    assert!(close(db.omega[0], 2.0 * PI / 3.0));
}

/// The quirk behind `hams-deep-limits`: the ω = 0 and ω = ∞ rows of the 20 m run are those of
/// the infinite-depth run, to every printed digit, while its finite frequencies differ.
#[test]
fn hams_finite_depth_limits_are_those_of_infinite_depth() {
    let rows = |case: &str, limits: bool| -> Vec<String> {
        let text = std::fs::read_to_string(hams(case)).unwrap();
        text.lines()
            .filter(|l| {
                let first = l.split_whitespace().next().unwrap_or("");
                (first == "-1.000000E+00" || first == "0.000000E+00") == limits
            })
            .map(str::to_string)
            .collect()
    };
    assert_eq!(rows("depth20_period", true).len(), 72);
    assert_eq!(rows("depth20_period", true), rows("lid_period", true));
    assert_ne!(rows("depth20_period", false), rows("lid_period", false));
    let db = read(&hams("depth20_period"), &WamitOptions::default()).unwrap();
    assert!(db.a_inf.is_none() && db.a_zero.is_none());
    assert_eq!(
        db.warnings[0].message,
        "HAMS computes the ω = 0 and ω = ∞ rows with the Green function of infinite depth \
         whatever the water depth (20 m here), not with that of the other rows: they were left \
         out (fdi fit then estimates A∞ from the data)"
    );
}

#[test]
fn hams_control_parse_and_errors() {
    let text = "   Waterdepth  -100.0D0\n    Output_frequency_type   3\n";
    assert_eq!(
        parse_hams_control(text).unwrap(),
        HamsControl { output_frequency_type: Some(3), depth: Some(None) }
    );
    let text = "   Waterdepth  2.5D1\n";
    assert_eq!(parse_hams_control(text).unwrap().depth, Some(Some(25.0)));
    assert_eq!(
        parse_hams_control("  Output_frequency_type  x\n").unwrap_err().to_string(),
        "line 1: expected an integer value of Output_frequency_type, found `x`"
    );
    // A type HAMS does not define is refused, naming the control file.
    let dir = std::env::temp_dir().join(format!("fdi-hams-type-{}", std::process::id()));
    let (input, output) = (dir.join("Input"), dir.join("Output/Wamit_format"));
    std::fs::create_dir_all(&input).unwrap();
    std::fs::create_dir_all(&output).unwrap();
    std::fs::write(input.join("ControlFile.in"), "    Output_frequency_type   6\n").unwrap();
    std::fs::write(output.join("Buoy.1"), "  1.0  3  3  1.0  0.1\n").unwrap();
    let e = read(&output.join("Buoy.1"), &WamitOptions::default()).unwrap_err().to_string();
    // In a frequency file -1 flags ω = ∞; no other negative value is allowed.
    std::fs::write(input.join("ControlFile.in"), "    Output_frequency_type   3\n").unwrap();
    std::fs::write(output.join("Buoy.1"), "  1.0  3  3  1.0  0.1\n -0.5  3  3  1.0  0.1\n")
        .unwrap();
    let negative = read(&output.join("Buoy.1"), &WamitOptions::default()).unwrap_err();
    std::fs::remove_dir_all(&dir).unwrap();
    assert_eq!(
        negative.to_string(),
        format!(
            "{}:2: invalid frequency: -0.5 rad/s (the only negative value allowed is -1, \
             HAMS's flag of ω = ∞)",
            output.join("Buoy.1").display()
        )
    );
    assert_eq!(
        e,
        format!(
            "{}: unsupported: HAMS Output_frequency_type 6 (HAMS defines 1 = infinite-depth \
             wavenumber, 2 = wavenumber, 3 = frequency, 4 = period, 5 = wavelength)",
            input.join("ControlFile.in").display()
        )
    );
}

/// The control file is found whichever way the `.1` is named: plainly, or through `..` (from
/// inside `Wamit_format`: the CLI test `fit_reads_hams_runs_by_their_control_file`); a `.1`
/// elsewhere has none.
#[test]
fn hams_control_file_is_found_from_relative_paths() {
    let case = hams("lid_frequency");
    let wamit_format = case.parent().unwrap();
    let control = wamit_format.join("../../Input/ControlFile.in").canonicalize().unwrap();
    let found = |p: &Path| hams_control_file(p).map(|c| c.canonicalize().unwrap());
    assert_eq!(found(&case), Some(control.clone()));
    let dotted = wamit_format.join("../Wamit_format/Buoy.1");
    assert_eq!(found(&dotted), Some(control));
    let elsewhere = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/wamit/omega.1");
    assert_eq!(hams_control_file(&elsewhere), None);
}
