//! Tests of the Nemoh reader: snippets per quirk, the v2 and v3 fixtures, the real ellipsoid.

// Exact comparisons are intended: the values are read or copied, not computed.
#![allow(clippy::float_cmp)]

use std::path::{Path, PathBuf};

use super::*;

fn ok(text: &str) -> HydroDatabase {
    parse(text, None, &NemohOptions::default()).unwrap()
}

fn err(text: &str) -> String {
    parse(text, None, &NemohOptions::default()).unwrap_err().to_string()
}

fn fixture(rel: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/nemoh").join(rel)
}

/// One body, force DOFs heave and pitch, radiation in heave and pitch.
const TWO: &str = "VARIABLES=\"w (rad/s)\"\n\"A   1   3\" \"B   1   3\"\n\"A   1   5\" \"B   1   5\"\n\
Zone t=\"Motion of body    1 in DoF   3\",I=   2,F=POINT\n  1.0 10.0 1.0 -3.0 -0.3\n  2.0 9.0 2.0 -2.5 -0.5\n\
Zone t=\"Motion of body    1 in DoF   5\",I=   2,F=POINT\n  1.0 -4.0 -0.4 100.0 10.0\n  2.0 -3.5 -0.6 90.0 20.0\n";

#[test]
fn zones_are_motion_columns_are_force() {
    let db = ok(TWO);
    assert_eq!(db.omega, [1.0, 2.0]);
    assert_eq!(db.n_dofs(), 2);
    assert_eq!(db.dof_labels, ["Body 1__DoF 3", "Body 1__DoF 5"]);
    // Zone "DoF 3" (motion k = 0), pair "A 1 5" (force i = 1): coupling (1, 0).
    assert_eq!(db.added_mass.coupling(1, 0), [-3.0, -2.5]);
    assert_eq!(db.added_mass.coupling(0, 1), [-4.0, -3.5]);
    assert_eq!(db.damping.coupling(1, 1), [10.0, 20.0]);
    assert_eq!(db.a_inf, None);
    assert_eq!(db.rho, 1025.0);
    assert!(db.warnings.is_empty());
}

#[test]
fn crlf_tabs_wrapped_rows_and_other_units() {
    let text = TWO
        .replace('\n', "\r\n")
        .replace("  1.0 10.0 1.0 -3.0 -0.3", "\t1.0 10.0\r\n 1.0 -3.0\r\n -0.3");
    assert_eq!(ok(&text).added_mass.coupling(1, 0), [-3.0, -2.5]);
    let hz = ok(&TWO.replace("w (rad/s)", "f (Hz)"));
    assert!((hz.omega[0] - 2.0 * PI).abs() < 1e-12);
    let period = ok(&TWO.replace("w (rad/s)", "T (s)"));
    assert!((period.omega[0] - PI).abs() < 1e-12);
    assert_eq!(period.added_mass.coupling(1, 0), [-2.5, -3.0]);
}

#[test]
fn missing_zone_is_a_warning() {
    let text = TWO.split("Zone t=\"Motion of body    1 in DoF   5\"").next().unwrap();
    let db = ok(text);
    assert!(db.coupling_has_data(1, 0));
    assert!(!db.coupling_has_data(0, 1));
    assert_eq!(db.warnings[0].code, WarningCode::MissingRadiation);
    assert_eq!(
        db.warnings[0].message,
        "no zone (radiation problem) for Body 1__DoF 5: those motion columns carry no data"
    );
}

#[test]
fn errors_name_the_line() {
    assert_eq!(err(""), "the file is empty");
    assert_eq!(err("...\n...\n"), "line 1: expected a Tecplot `VARIABLES=` line, found `...`");
    assert_eq!(
        err(&TWO.replace("  2.0 9.0 2.0 -2.5 -0.5\n", "  2.0 9.0 2.0 -2.5\n")),
        "line 6: expected 5 numbers per row (the abscissa, then 2 values for each of 2 DOFs), found 4"
    );
    assert_eq!(
        err(&TWO.replace("  2.0 9.0 2.0 -2.5 -0.5\n", "  2.0 9.0 2.0 -2.5 -0.5 7.0\n")),
        "line 6: expected 5 numbers per row (the abscissa, then 2 values for each of 2 DOFs), found 6"
    );
    assert_eq!(
        err(&TWO.replace(
            "  2.0 9.0 2.0 -2.5 -0.5\n",
            "  2.0 9.0 2.0 -2.5 -0.5\n  3.0 8.0 3.0 -2.0 -0.7\n"
        )),
        "line 4: inconsistent data: the zone declares I=2 rows, 3 found before line 8"
    );
    assert_eq!(
        err(&TWO.replace("I=   2,F=POINT\n  1.0 -4.0", "I=   3,F=POINT\n  1.0 -4.0")),
        "line 7: inconsistent data: the zone declares I=3 rows, 2 found before the end of the file"
    );
    assert_eq!(
        err(&TWO.replace("-0.4 100.0", "-0.4 NaN")),
        "line 8: non-finite value NaN in a Tecplot value"
    );
    assert_eq!(
        err(&TWO.replace("  1.0 -4.0", "  1.5 -4.0")),
        "line 8: inconsistent data: frequency 1.5 of this zone, the first zone has 1 in row 1"
    );
    assert_eq!(
        err(&TWO.replace("  2.0 9.0", "  1.0 9.0").replace("  2.0 -3.5", "  1.0 -3.5")),
        "line 6: invalid frequency: 1 rad/s appears twice"
    );
    assert_eq!(
        err(&TWO.replace("  1.0 10.0", "  -1.0 10.0").replace("  1.0 -4.0", "  -1.0 -4.0")),
        "line 5: invalid frequency: -1 rad/s (must be positive)"
    );
    assert_eq!(
        err(&TWO.replace("F=POINT", "F=BLOCK")),
        "line 4: unsupported: Tecplot zone packing `BLOCK` (only POINT is read)"
    );
    assert_eq!(
        err("VARIABLES=\"w\" \"A 1 1\"\nZone I=1\n1 2\n"),
        "line 1: expected the frequency and an `A`, `B` pair per force DOF (an odd number of variables, at least 3), found 2 variables"
    );
    assert_eq!(
        err("VARIABLES=\"w\" \"A 1 1\" \"B 1 1\"\n1 2 3\n"),
        "line 2: expected a `Zone` line after the variable names, found `1 2 3`"
    );
    assert_eq!(err("VARIABLES=\"w\" \"A 1 1\" \"B 1 1\"\n"), "missing zones (no `Zone` line)");
    assert_eq!(
        err(&TWO.replace("Motion of body    1 in DoF   5", "Motion of body    1 in DoF   3")),
        "line 7: inconsistent data: a second zone for the DOF of the zone at line 4"
    );
}

#[test]
fn irf_gives_a_inf() {
    let irf = "VARIABLES=\"t (s)\"\n\"AddedMass 1 3\" \"IRF 1 3\"\n\"AddedMass 1 5\" \"IRF 1 5\"\n\
Zone t=\"Motion of body 1 in DoF 3\",I=2,F=POINT\n0.0 8.0 1.0 -2.0 0.5\n0.1 8.0 0.9 -2.0 0.4\n\
Zone t=\"Motion of body 1 in DoF 5\",I=2,F=POINT\n0.0 -2.1 0.1 80.0 3.0\n0.1 -2.1 0.1 80.0 2.0\n";
    let db = parse(TWO, Some(irf), &NemohOptions::default()).unwrap();
    let a_inf = db.a_inf.unwrap();
    assert_eq!(a_inf.get(0, 0), 8.0);
    assert_eq!(a_inf.get(1, 0), -2.0);
    assert_eq!(a_inf.get(0, 1), -2.1);
    assert_eq!(a_inf.get(1, 1), 80.0);
    assert!(db.warnings.is_empty());
    let varying = irf.replace("0.1 8.0 0.9", "0.1 8.5 0.9");
    let db = parse(TWO, Some(&varying), &NemohOptions::default()).unwrap();
    assert_eq!(db.warnings[0].code, WarningCode::IrfAinfVaries);
    assert_eq!(db.a_inf.unwrap().get(0, 0), 8.0);
    let e = parse(
        TWO,
        Some("VARIABLES=\"t (s)\" \"AddedMass 1 3\" \"IRF 1 3\"\nZone I=1\n0 1 2\n"),
        &NemohOptions::default(),
    )
    .unwrap_err();
    assert_eq!(
        e.to_string(),
        "IRF.tec:1: inconsistent data: 3 variables, expected 5 (t, then A∞ and K for each of the 2 force DOFs of RadiationCoefficients.tec)"
    );
}

#[test]
fn cal_snippets() {
    let v2 = "1000.0  ! RHO ! KG/M**3\n9.81 ! G ! M/S**2\n0. ! DEPTH ! M\n10 0.1 2.0 ! Number of wave frequencies, Min, and Max (rad/s)\n";
    assert_eq!(
        parse_cal(v2).unwrap(),
        CalInfo { rho: Some(1000.0), g: Some(9.81), depth: Some(None), version: Some(2) }
    );
    let v3 = "1025 ! RHO\n9.8 ! G\n30 ! DEPTH\n1 10 0.1 2.0 ! Freq type 1,2,3=[rad/s,Hz,s], Number of wave frequencies/periods, Min, and Max\n";
    assert_eq!(
        parse_cal(v3).unwrap(),
        CalInfo { rho: Some(1025.0), g: Some(9.8), depth: Some(Some(30.0)), version: Some(3) }
    );
    assert_eq!(
        parse_cal("abc ! RHO ! KG/M**3\n").unwrap_err().to_string(),
        "line 1: expected a number (RHO), found `abc`"
    );
    assert_eq!(
        parse_cal("1 ! X\n-5 ! DEPTH\n").unwrap_err().to_string(),
        "line 2: invalid DEPTH: -5 (must be positive)"
    );
}

#[test]
fn v2_fixture_with_irf_and_cal() {
    let db =
        read(&fixture("v2/Results/RadiationCoefficients.tec"), &NemohOptions::default()).unwrap();
    assert_eq!(db.omega, [0.5, 1.0, 1.5]);
    assert_eq!(db.dof_labels, ["Surge", "Sway", "Heave", "Roll", "Pitch", "Yaw"]);
    assert_eq!(db.bodies, ["Body 1"]);
    for i in 0..6 {
        for k in 0..6 {
            for f in 0..3 {
                let want = 1000.0 * (i + 1) as f64 + 100.0 * (k + 1) as f64 + (f + 1) as f64;
                assert_eq!(db.added_mass.get(i, k, f), want, "A({i},{k},{f})");
                assert_eq!(db.damping.get(i, k, f), want / 10.0);
            }
            assert_eq!(
                db.a_inf.as_ref().unwrap().get(i, k),
                900.0 * (i + 1) as f64 + 90.0 * (k + 1) as f64
            );
        }
    }
    assert_eq!(db.rho, 1000.0);
    assert_eq!(db.depth, None);
    assert!(db.warnings.is_empty(), "{:?}", db.warnings);
    let meta = &db.source.metadata;
    assert!(meta.contains(&("nemoh_version".into(), "2".into())));
    assert_eq!(db.source.rho_source, Some(RhoSource::NemohCal));
    assert!(meta.iter().any(|(k, v)| k == "irf_file" && v.ends_with("IRF.tec")));
}

#[test]
fn v3_fixture_two_bodies_wrapped_rows() {
    let db =
        read(&fixture("v3/results/RadiationCoefficients.tec"), &NemohOptions::default()).unwrap();
    assert_eq!(db.n_dofs(), 12);
    assert_eq!(db.omega, [0.4, 0.8]);
    assert_eq!(db.dof_labels[0], "Body 1__Surge");
    assert_eq!(db.dof_labels[8], "Body 2__Heave");
    assert_eq!(db.bodies, ["Body 1", "Body 2"]);
    // File rows are 0.8 then 0.4 rad/s; values 10000 (i+1) + 100 (k+1) + (row+1).
    for (i, k) in [(0, 0), (8, 2), (2, 8), (11, 11), (5, 6)] {
        let base = 10000.0 * (i + 1) as f64 + 100.0 * (k + 1) as f64;
        assert_eq!(db.added_mass.coupling(i, k), [base + 2.0, base + 1.0], "({i},{k})");
        assert_eq!(db.damping.coupling(i, k), [-(base + 2.0) / 100.0, -(base + 1.0) / 100.0]);
    }
    assert_eq!(db.a_inf, None);
    assert_eq!((db.rho, db.g, db.depth), (1025.0, 9.80665, Some(50.0)));
    assert!(db.source.metadata.contains(&("nemoh_version".into(), "3".into())));
}

#[test]
fn real_ellipsoid() {
    let path = Path::new(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../../shared/data/nemoh-ellipsoid/RadiationCoefficients.tec"
    ));
    if !path.is_file() {
        return;
    }
    let db = read(path, &NemohOptions::default()).unwrap();
    assert_eq!(db.n_dofs(), 6);
    assert_eq!(db.n_freqs(), 308);
    assert!((db.omega[0] - 0.03).abs() < 1e-12);
    // First row of zone 1 (surge motion): A11 = 0.2012319E+05, B11 = 0.1998146E-07, and the
    // force-heave pair A31 = 0.1597976E-01.
    assert_eq!(db.added_mass.get(0, 0, 0), 0.2012319e5);
    assert_eq!(db.damping.get(0, 0, 0), 0.1998146e-7);
    assert_eq!(db.added_mass.get(2, 0, 0), 0.1597976e-1);
    assert_eq!(db.added_mass.get(4, 0, 0), 0.7130788e5);
    assert!(db.warnings.is_empty());
}
