//! Tests of the fdi CSV layout: snippets per rule, exact errors, the fixture and round trips.

// Exact comparisons are intended: the values are read or copied, not computed.
#![allow(clippy::float_cmp)]

use std::path::Path;

use super::*;
use crate::testutil::sample;

fn ok(text: &str) -> HydroDatabase {
    parse(text, &CsvOptions::default()).unwrap()
}

fn err(text: &str) -> String {
    parse(text, &CsvOptions::default()).unwrap_err().to_string()
}

#[test]
fn limits_rows_any_order_and_directives() {
    let db = ok(
        "# made by hand\n# rho = 1000\n# depth = 40\n\n\"omega\", \"i\", \"k\", \"added_mass\", \"damping\"\r\n\
                 2.0,3,3,4.0,0.5\r\ninf,3,3,3.0,\r\n0,3,3,5.0\r\n1.0,3,3,4.5,0.25\r\n# a comment\r\n1.0,3,5,0.1,0.01\r\n2.0,3,5,0.2,0.02\r\n",
    );
    assert_eq!(db.omega, [1.0, 2.0]);
    assert_eq!(db.n_dofs(), 5);
    assert_eq!(db.added_mass.coupling(2, 2), [4.5, 4.0]);
    assert_eq!(db.damping.coupling(2, 4), [0.01, 0.02]);
    assert_eq!(db.a_inf.as_ref().unwrap().get(2, 2), 3.0);
    assert_eq!(db.a_zero.as_ref().unwrap().get(2, 2), 5.0);
    assert_eq!(db.rho, 1000.0);
    assert_eq!(db.g, 9.81);
    assert_eq!(db.depth, Some(40.0));
    assert_eq!(db.dof_labels, ["Surge", "Sway", "Heave", "Roll", "Pitch"]);
    assert!(db.coupling_has_data(2, 4));
    assert!(!db.coupling_has_data(4, 2));
    assert!(db.warnings.is_empty());
    assert_eq!(
        db.source.metadata,
        [("g_source".to_string(), "option (no `# g` directive)".to_string())]
    );
    assert_eq!(db.source.rho_source, None);
}

#[test]
fn errors_name_the_line() {
    let h = format!("{HEADER}\n");
    assert_eq!(
        err("omega;i;k;added_mass;damping\n"),
        "line 1: expected the header `omega,i,k,added_mass,damping`, found `omega;i;k;added_mass;damping`"
    );
    assert_eq!(
        err(&format!("{h}1.0,1,1\n")),
        "line 2: expected 5 fields `omega,i,k,added_mass,damping`, found 3"
    );
    assert_eq!(
        err(&format!("{h}1.0,1,1,2.0,\n")),
        "line 2: expected a damping value (omega is finite), found an empty field"
    );
    assert_eq!(err(&format!("{h}1.0,1,1,NaN,0\n")), "line 2: non-finite value NaN in added_mass");
    assert_eq!(
        err(&format!("{h}x,1,1,1,0\n")),
        "line 2: expected a frequency in rad/s, `inf` or `0` (omega), found `x`"
    );
    assert_eq!(
        err(&format!("{h}-1,1,1,1,0\n")),
        "line 2: invalid frequency: -1 rad/s (must not be negative)"
    );
    assert_eq!(err(&format!("{h}nan,1,1,1,0\n")), "line 2: non-finite value nan in omega");
    assert_eq!(
        err(&format!("{h}1,0,1,1,0\n")),
        "line 2: invalid DOF index i: 0 (indices start at 1)"
    );
    assert_eq!(
        err(&format!("{h}1,1,1,1,0\n1,1,1,1,0.5\n")),
        "line 3: inconsistent data: row omega 1 i 1 k 1 repeats line 2 with different values (A 1 B 0 there, A 1 B 0.5 here)"
    );
    assert_eq!(err("# rho = -3\n"), "line 1: invalid rho: -3 (must be positive)");
    assert_eq!(err("# only comments\n"), "the file is empty");
    assert_eq!(err(&h), "the file is empty");
    assert_eq!(
        err(&format!("# dof_labels = a,b\n{h}1,3,1,1,0\n")),
        "line 1: inconsistent data: 2 DOF labels but rows use index 3"
    );
}

#[test]
fn warnings_for_duplicates_missing_rows_and_limit_damping() {
    let db = ok(&format!(
        "{HEADER}\n1,1,1,1,0.1\n1,1,1,1,0.1\n2,1,1,2,0.2\n2,2,2,2,0.2\ninf,1,1,1,0.3\n"
    ));
    let codes: Vec<&str> = db.warnings.iter().map(|w| w.code.as_str()).collect();
    assert_eq!(codes, ["duplicate-row", "limit-damping-ignored", "missing-rows"]);
    assert_eq!(db.warnings[1].line, Some(6));
    assert_eq!(db.added_mass.coupling(1, 1), [0.0, 2.0]);
}

#[test]
fn round_trip_through_csv() {
    let db = sample(2, 1, 3);
    let back = parse(&to_csv(&db), &CsvOptions::default()).unwrap();
    assert_eq!(back.omega, db.omega);
    assert_eq!(back.added_mass, db.added_mass);
    assert_eq!(back.damping, db.damping);
    assert_eq!(back.a_inf, db.a_inf);
    assert_eq!(back.a_zero, db.a_zero);
    assert_eq!(back.dof_labels, db.dof_labels);
    assert_eq!(back.bodies, db.bodies);
    assert_eq!(back.has_data, db.has_data);
    assert_eq!((back.rho, back.g, back.depth), (db.rho, db.g, db.depth));
    assert!(back.warnings.is_empty());
    // Couplings without data are left out and read back as no data.
    let mut db = sample(1, 0, 2);
    db.has_data[1] = false;
    db.added_mass.coupling_mut(0, 1).fill(0.0);
    db.damping.coupling_mut(0, 1).fill(0.0);
    db.a_inf.as_mut().unwrap().set(0, 1, 0.0);
    db.a_zero.as_mut().unwrap().set(0, 1, 0.0);
    let back = parse(&to_csv(&db), &CsvOptions::default()).unwrap();
    assert_eq!(back.has_data, db.has_data);
    assert_eq!(back.added_mass, db.added_mass);
}

#[test]
fn fixture_file() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/csv/heave-pitch.csv");
    let db = read(&path, &CsvOptions::default()).unwrap();
    assert_eq!(db.n_dofs(), 6);
    assert_eq!(db.omega, [0.2, 0.5, 1.0, 2.0]);
    assert_eq!(db.added_mass.get(4, 2, 3), -1.1e6);
    assert_eq!(db.a_inf.as_ref().unwrap().get(2, 2), 1.6e5);
    assert_eq!(db.rho, 1025.0);
    assert_eq!(db.g, 9.80665);
    assert_eq!(db.depth, None);
    assert!(db.warnings.is_empty(), "{:?}", db.warnings);
    assert_eq!(db.source.path.as_deref(), Some(path.display().to_string().as_str()));
}

/// Only the word `inf` means ω = ∞: a number that overflows is an error at its line.
/// See: "Hostile and degenerate input", reader validation.
#[test]
fn an_overflowing_omega_is_not_the_infinite_frequency() {
    let head = "omega,i,k,added_mass,damping\n0.5,3,3,2.0,0.1\n";
    assert_eq!(
        err(&format!("{head}1e999,3,3,1.0,\n")),
        "line 3: invalid frequency: `1e999` overflows to infinity (write `inf` for the infinite frequency)"
    );
    assert_eq!(
        err(&format!("{head}-inf,3,3,1.0,\n")),
        "line 3: invalid frequency: -inf rad/s (must not be negative)"
    );
    for word in ["inf", "INF", "+inf", "Infinity"] {
        let db = ok(&format!("{head}{word},3,3,1.0,\n"));
        assert_eq!(db.a_inf.map(|m| m.get(2, 2)), Some(1.0), "{word}");
    }
}

/// DOF labels must be distinct and not empty. See: "Hostile and degenerate input".
#[test]
fn duplicate_and_empty_dof_labels_are_rejected() {
    let rows = "omega,i,k,added_mass,damping\n0.5,1,1,2.0,0.1\n";
    assert_eq!(
        err(&format!("# dof_labels = a,a,\n{rows}")),
        "line 1: invalid dof_labels: `a` appears twice (labels 1 and 2)"
    );
    assert_eq!(
        err(&format!("# rho = 1025\n# dof_labels = a,,c\n{rows}")),
        "line 2: invalid dof_labels: label 2 is empty"
    );
    assert_eq!(ok(&format!("# dof_labels = a,b\n{rows}")).dof_labels, ["a", "b"]);
}
