//! Tests of the tool-neutral JSON: round trips, the layout, defaults and every validation error.

// Exact comparisons are intended: the values are read or copied, not computed.
#![allow(clippy::float_cmp)]

use super::*;
use crate::WarningCode;
use crate::testutil::sample;

fn err(text: &str) -> String {
    parse(text).unwrap_err().to_string()
}

const MINIMAL: &str = r#"{"schema": "fdi-hydro-db", "schema_version": 1, "omega": [0.5, 1.0],
 "added_mass": [[[2.0, 1.5]]], "damping": [[[0.1, 0.3]]]}"#;

#[test]
fn round_trip_is_exact() {
    for db in [sample(1, 0, 4), sample(2, 1, 3)] {
        let json = to_json(&db).unwrap();
        assert_eq!(parse(&json).unwrap(), db);
    }
    let mut db = sample(1, 0, 2);
    db.a_inf = None;
    db.depth = Some(35.5);
    db.added_mass.set(2, 4, 1, 1.0 / 3.0);
    db.damping.set(0, 0, 0, -7.25e-310);
    assert_eq!(parse(&to_json(&db).unwrap()).unwrap(), db);
}

#[test]
fn layout_keeps_leaf_arrays_on_one_line() {
    let mut db = sample(1, 0, 2);
    db.source.metadata.truncate(1);
    db.warnings.clear();
    let json = to_json(&db).unwrap();
    let head: Vec<&str> = json.lines().take(12).collect();
    assert_eq!(
        head,
        [
            "{",
            "  \"schema\": \"fdi-hydro-db\",",
            "  \"schema_version\": 1,",
            "  \"source\": {",
            "    \"path\": \"sample.1\",",
            "    \"format\": \"wamit\",",
            "    \"metadata\": {",
            "      \"ulen\": \"1\"",
            "    }",
            "  },",
            "  \"warnings\": [],",
            "  \"rho\": 1025.0,",
        ]
    );
    assert!(json.contains("\n  \"omega\": [0.25, 0.5],\n"), "{json}");
    assert!(
        json.contains("\n  \"added_mass\": [\n    [\n      [1.0, 2.0],\n      [101.0, 102.0],\n"),
        "{json}"
    );
    assert!(json.contains("\n  \"depth\": null,\n"));
    assert!(json.ends_with("}\n"));
    let value: serde_json::Value = serde_json::from_str(&json).unwrap();
    assert_eq!(value["has_data"][5][5], serde_json::Value::Bool(true));
}

#[test]
fn metadata_keeps_its_order() {
    let mut db = sample(1, 0, 1);
    db.source.metadata =
        vec![("z".into(), "1".into()), ("a".into(), "2".into()), ("m".into(), "3".into())];
    let back = parse(&to_json(&db).unwrap()).unwrap();
    assert_eq!(back.source.metadata, db.source.metadata);
}

#[test]
fn minimal_file_gets_documented_defaults() {
    let db = parse(MINIMAL).unwrap();
    assert_eq!(db.n_dofs(), 1);
    assert_eq!(db.omega, [0.5, 1.0]);
    assert_eq!(db.rho, 1025.0);
    assert_eq!(db.g, 9.81);
    assert_eq!(db.depth, None);
    assert_eq!(db.a_inf, None);
    assert_eq!(db.has_data, [true]);
    assert_eq!(db.dof_labels, ["Surge"]);
    assert_eq!(db.bodies, ["Body 1"]);
    assert_eq!(db.source.format, Format::Json);
    assert_eq!(db.source.rho_source, Some(RhoSource::JsonDefault));
    assert_eq!(
        db.source.metadata,
        [("g_source".to_string(), "default (absent from the JSON)".to_string())]
    );
    assert_eq!(
        db.source.metadata_with_rho_source(),
        [
            ("rho_source", "default (absent from the JSON)"),
            ("g_source", "default (absent from the JSON)")
        ]
    );
}

#[test]
fn rho_source_and_warning_codes_are_written_where_they_were() {
    // The JSON of a Nemoh database written before `rho_source` was typed: read and written
    // again byte for byte, the entry typed in memory.
    let mut db = sample(1, 0, 2);
    db.source.metadata = vec![
        ("abscissa".into(), "w (rad/s) [rad/s]".into()),
        ("rho_source".into(), "Nemoh.cal".into()),
        ("g_source".into(), "Nemoh.cal".into()),
        ("cal_file".into(), "Nemoh.cal".into()),
    ];
    db.warnings.push(Warning {
        line: None,
        code: WarningCode::Other("from-another-tool".into()),
        message: "kept".into(),
    });
    let old = to_json(&db).unwrap();
    let back = parse(&old).unwrap();
    assert_eq!(back.source.rho_source, Some(RhoSource::NemohCal));
    assert!(back.source.metadata.iter().all(|(k, _)| k != "rho_source"));
    assert_eq!(back.warnings[0].code, WarningCode::DuplicateRow);
    assert_eq!(back.warnings[1].code, WarningCode::Other("from-another-tool".into()));
    assert_eq!(to_json(&back).unwrap(), old);
    assert!(old.contains("\"code\": \"duplicate-row\""), "{old}");
    // A CSV without `# rho` but with `# g`: the entry alone, then a conversion.
    let mut db = sample(1, 0, 1);
    db.source.rho_source = Some(RhoSource::CsvOption);
    db.source.metadata = vec![("conversion".into(), "z_up_to_z_down".into())];
    let keys: Vec<&str> = db.source.metadata_with_rho_source().iter().map(|e| e.0).collect();
    assert_eq!(keys, ["rho_source", "conversion"]);
    assert_eq!(parse(&to_json(&db).unwrap()).unwrap(), db);
}

#[test]
fn json_syntax_errors_keep_line_and_column() {
    assert_eq!(
        err("{\n  \"schema\": \"fdi-hydro-db\",\n  \"omega\": [1.0,,]\n}"),
        "line 3: expected value (column 17)"
    );
    assert_eq!(err(""), "the file is empty");
    assert_eq!(err("\n [1, 2]"), "line 2: expected a JSON object `{ ... }`, found `[`");
    let e = parse(&MINIMAL.replace("\"omega\"", "\"omegas\"")).unwrap_err();
    assert_eq!(e.to_string(), "line 2: missing field `omega` (column 57)");
    let e = parse(&MINIMAL.replace("[0.1, 0.3]", "[0.1, \"x\"]")).unwrap_err();
    assert_eq!(e.to_string(), "line 2: invalid type: string \"x\", expected f64 (column 53)");
}

#[test]
fn schema_errors() {
    assert_eq!(
        err(r#"{"freqs": [0.0, 1.0]}"#),
        "invalid schema: missing (not an fdi hydrodynamic database: expected \"schema\": \"fdi-hydro-db\")"
    );
    assert_eq!(err(r#"{"schema": "other"}"#), "invalid schema: `other` (expected `fdi-hydro-db`)");
    assert_eq!(
        err(&MINIMAL.replace("\"schema_version\": 1", "\"schema_version\": 2")),
        "unsupported: schema_version 2 (this version of fdi reads 1)"
    );
}

#[test]
fn shape_and_value_errors_name_the_json_path() {
    let cases = [
        (
            "[[[2.0, 1.5]]], \"damping\"",
            "[[[2.0]]], \"damping\"",
            "invalid added_mass[0][0]: expected 2 values (one per frequency), found 1",
        ),
        (
            "\"damping\": [[[0.1, 0.3]]]",
            "\"damping\": [[[0.1, 0.3]], [[0.1, 0.3]]]",
            "invalid damping: expected 1 rows (one per force DOF), found 2",
        ),
        (
            "[0.5, 1.0]",
            "[1.0, 0.5]",
            "invalid omega[1]: 0.5 is not above omega[0] = 1 (frequencies must be strictly ascending)",
        ),
        (
            "[0.5, 1.0]",
            "[0.0, 1.0]",
            "invalid omega[0]: 0 (frequencies must be finite and positive; ω = 0 and ω = ∞ go to a_zero and a_inf)",
        ),
        (
            "\"schema_version\": 1,",
            "\"schema_version\": 1, \"a_inf\": [[1.0, 2.0]],",
            "invalid a_inf[0]: expected 1 values (one per motion DOF), found 2",
        ),
        (
            "\"schema_version\": 1,",
            "\"schema_version\": 1, \"rho\": 0,",
            "invalid rho: 0 (must be positive)",
        ),
        (
            "\"schema_version\": 1,",
            "\"schema_version\": 1, \"depth\": -5,",
            "invalid depth: -5 (must be positive)",
        ),
        (
            "\"schema_version\": 1,",
            "\"schema_version\": 1, \"dof_labels\": [],",
            "invalid dof_labels: expected 1 labels (one per DOF), found 0",
        ),
        (
            "\"schema_version\": 1,",
            "\"schema_version\": 1, \"has_data\": [[true, false]],",
            "invalid has_data[0]: expected 1 values (one per DOF), found 2",
        ),
        (
            "\"added_mass\": [[[2.0, 1.5]]]",
            "\"added_mass\": []",
            "invalid added_mass: empty (at least one DOF is needed)",
        ),
    ];
    for (from, to, want) in cases {
        let text = MINIMAL.replace(from, to);
        assert_ne!(text, MINIMAL, "{from}");
        assert_eq!(err(&text), want);
    }
    assert_eq!(
        err(&MINIMAL.replace("[0.5, 1.0]", "[0.5, 1e999]")),
        "line 1: number out of range (column 68)"
    );
}

#[test]
fn fixture_written_like_another_tool() {
    let path =
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/json/other-tool.json");
    let db = read(&path).unwrap();
    assert_eq!(db.n_dofs(), 2);
    assert_eq!(db.dof_labels, ["Heave", "Pitch"]);
    assert_eq!(db.omega, [0.5, 1.0, 2.0]);
    assert_eq!(db.added_mass.coupling(0, 1), [-1.3e6, -1.2e6, -1.1e6]);
    assert_eq!(db.damping.get(1, 1, 2), 2.0e7);
    assert_eq!(db.a_inf.as_ref().unwrap().get(1, 1), 4.0e8);
    assert_eq!(db.source.format, Format::Json);
    let e = read(&path.with_file_name("absent.json")).unwrap_err();
    assert!(
        e.to_string().starts_with(&format!("{}: ", path.with_file_name("absent.json").display()))
    );
}
