//! Round trips of the model file in JSON and MessagePack, validation, atomic writing, and a check
//! that docs/model-file.md documents every field.

// Round trips must reproduce every number bit for bit.
#![allow(clippy::float_cmp)]

use super::*;

/// A model of two couplings with a 3-state assembly (numbers chosen to exercise signs,
/// exponents and fractions that do not print exactly in decimal).
pub(crate) fn sample() -> ModelFile {
    let source = SourceInfo {
        file: "data/fpso.1".into(),
        format: "wamit".into(),
        sha256: "0f".repeat(32),
        conversions: vec!["z_up_to_z_down".into()],
    };
    let options = serde_json::json!({
        "ainf": "given", "max_order": 20, "r2": 0.99, "order_rule": "both",
        "drop": ["3-3@2.51"], "wmin": null, "couplings": "all"
    });
    let dofs = ["Surge", "Sway", "Heave", "Roll", "Pitch", "Yaw"].map(String::from).to_vec();
    let mut m = ModelFile::new("0.1.0", source, options, dofs);
    m.axes = Some("z-down".into());
    m.couplings.push(CouplingModel {
        i: 3,
        k: 3,
        order: 2,
        method: "levy".into(),
        ainf: 1.234_567_890_123e7,
        ainf_estimated: false,
        num: vec![3.3e6, 0.1],
        den: vec![1.0, 0.7, 1.0 / 3.0],
        poles: vec![[-0.35, 0.458_257_569_495_584], [-0.35, -0.458_257_569_495_584]],
        r2_a: 0.998_765,
        r2_b: 0.999_1,
        stable: true,
        passive: Some(true),
        dropped: vec![2.51, 6.0e-1],
        order_scan: vec![
            OrderScanEntry { order: 1, r2_a: 0.5, r2_b: 0.75, stable: true, passive: None },
            OrderScanEntry {
                order: 2,
                r2_a: 0.998_765,
                r2_b: 0.999_1,
                stable: true,
                passive: Some(true),
            },
        ],
        negative_bands: vec![],
        rms_rel_error: Some(1.5e-3),
        n_points: Some(57),
        removed: vec![RemovedSample { omega: 2.51, reason: "dropped by the user".into() }],
        verdict: Some("warn".into()),
        concerns: vec![ConcernEntry {
            code: "impulse_response".into(),
            severity: "warn".into(),
            message: "impulse response differs from K(t) of the damping data by 23 %".into(),
        }],
        impulse_error: Some(0.23),
        min_damping_ratio: Some(0.607),
    });
    m.couplings.push(CouplingModel {
        i: 5,
        k: 3,
        order: 1,
        method: "sk".into(),
        ainf: -4.2e-310, // subnormal, to check exact round trips
        ainf_estimated: true,
        num: vec![-1.0e5],
        den: vec![1.0, 2.5],
        poles: vec![[-2.5, 0.0]],
        r2_a: 0.97,
        r2_b: 0.96,
        stable: true,
        passive: None,
        dropped: vec![],
        order_scan: vec![],
        negative_bands: vec![(1.0, Some(2.0)), (3.0, None)],
        rms_rel_error: None,
        n_points: None,
        removed: vec![],
        verdict: None,
        concerns: vec![],
        impulse_error: None,
        min_damping_ratio: None,
    });
    let mut b = vec![vec![0.0; 6]; 3];
    b[0][2] = 1.0;
    b[2][2] = 1.0;
    let mut c = vec![vec![0.0; 3]; 6];
    c[2] = vec![0.1, 3.3e6, 0.0];
    c[4] = vec![0.0, 0.0, -1.0e5];
    m.state_space = Some(StateSpaceFile {
        a: vec![vec![0.0, 1.0, 0.0], vec![-1.0 / 3.0, -0.7, 0.0], vec![0.0, 0.0, -2.5]],
        b,
        c,
        n_states: 3,
        states_per_coupling: vec![
            CouplingStates { i: 3, k: 3, start: 0, n_states: 2 },
            CouplingStates { i: 5, k: 3, start: 2, n_states: 1 },
        ],
        step_limits: Some(StepLimitsFile {
            forward_euler: 0.5,
            rk4: 1.1,
            abm4: 0.51,
            limiting_pole: [-2.5, 0.0],
        }),
        compact: None,
    });
    m
}

#[test]
fn json_round_trip_is_exact() {
    let m = sample();
    let text = to_json_string(&m).unwrap();
    let back = parse_json(&text).unwrap();
    assert_eq!(back, m);
    assert_eq!(back.couplings[1].ainf.to_bits(), m.couplings[1].ainf.to_bits());
    // Field names as documented, 1-based indices, descending monic denominator.
    let v: serde_json::Value = serde_json::from_str(&text).unwrap();
    assert_eq!(v["schema"], "fdi-model");
    assert_eq!(v["schema_version"], 1);
    assert_eq!(v["couplings"][0]["i"], 3);
    assert_eq!(v["couplings"][0]["den"][0], 1.0);
    assert_eq!(v["couplings"][1]["passive"], serde_json::Value::Null);
    assert_eq!(v["state_space"]["states_per_coupling"][1]["start"], 2);
}

#[test]
fn msgpack_round_trip_is_exact_and_has_the_same_schema() {
    let m = sample();
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("model.msgpack");
    write_msgpack(&path, &m).unwrap();
    assert_eq!(read_msgpack(&path).unwrap(), m);
    assert_eq!(read_model(&path).unwrap(), m);
    // The MessagePack document, decoded generically, is the JSON document.
    let bytes = std::fs::read(&path).unwrap();
    let from_mp: serde_json::Value = rmp_serde::from_slice(&bytes).unwrap();
    assert_eq!(from_mp, serde_json::to_value(&m).unwrap());
}

#[test]
fn files_round_trip_by_extension() {
    let m = sample();
    let dir = tempfile::tempdir().unwrap();
    for name in ["m.json", "m.msgpack", "m.MPK", "m.txt"] {
        let path = dir.path().join(name);
        write_model(&path, &m).unwrap();
        let bytes = std::fs::read(&path).unwrap();
        assert_eq!(bytes.first() == Some(&b'{'), !is_msgpack_path(&path), "{name}");
        assert_eq!(read_model(&path).unwrap(), m, "{name}");
    }
    assert_eq!(read_json(&dir.path().join("m.json")).unwrap(), m);
    // Only the four files: no temporary file left behind.
    assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 4);
}

#[test]
fn fields_added_later_default_and_unknown_fields_are_ignored() {
    let mut v = serde_json::to_value(sample()).unwrap();
    let c = v["couplings"][0].as_object_mut().unwrap();
    c.remove("negative_bands");
    c.remove("rms_rel_error");
    c.remove("n_points");
    c.insert("a_field_from_the_future".into(), serde_json::json!(1));
    v["state_space"].as_object_mut().unwrap().remove("step_limits");
    let m = parse_json(&v.to_string()).unwrap();
    assert_eq!(m.state_space.unwrap().step_limits, None);
    assert_eq!(m.couplings[0].negative_bands, Vec::<(f64, Option<f64>)>::new());
    assert_eq!(m.couplings[0].rms_rel_error, None);
}

fn kind(r: Result<(), WriteError>) -> WriteErrorKind {
    r.expect_err("must be rejected").kind
}

#[test]
fn validation_names_the_field() {
    let mut m = sample();
    m.couplings[1].r2_b = f64::NAN;
    let WriteErrorKind::NonFinite { what, value } = kind(m.validate()) else {
        panic!("non-finite")
    };
    assert_eq!((what.as_str(), value.is_nan()), ("couplings[1].r2_b", true));

    let mut m = sample();
    m.state_space.as_mut().unwrap().step_limits.as_mut().unwrap().rk4 = f64::INFINITY;
    let WriteErrorKind::NonFinite { what, .. } = kind(m.validate()) else { panic!("infinite") };
    assert_eq!(what, "state_space.step_limits");

    let mut m = sample();
    m.couplings[0].den[0] = 2.0;
    assert_eq!(
        kind(m.validate()),
        WriteErrorKind::Invalid {
            what: "couplings[0].den".into(),
            detail: "not monic: leading coefficient 2".into()
        }
    );
    // Read back, the same finding is a read error with the same message.
    let read = parse_json(&serde_json::to_string(&m).unwrap()).unwrap_err();
    assert_eq!(read.to_string(), m.validate().unwrap_err().to_string());
    assert!(matches!(read.kind, ReadErrorKind::Invalid { .. }));
    let mut m = sample();
    m.couplings[0].k = 7;
    assert_eq!(
        kind(m.validate()),
        WriteErrorKind::Invalid {
            what: "couplings[0].k".into(),
            detail: "DOF index 7 outside 1..=6".into()
        }
    );
    let mut m = sample();
    m.couplings[0].order = 3;
    assert!(
        matches!(kind(m.validate()), WriteErrorKind::Invalid { what, .. } if what == "couplings[0].den")
    );
    let mut m = sample();
    m.state_space.as_mut().unwrap().b[1].pop();
    assert_eq!(
        kind(m.validate()),
        WriteErrorKind::Invalid {
            what: "state_space.b".into(),
            detail: "row 2 has 5 columns, expected 6".into()
        }
    );
    let mut m = sample();
    m.state_space.as_mut().unwrap().states_per_coupling[1].start = 1;
    assert_eq!(
        kind(m.validate()),
        WriteErrorKind::Invalid {
            what: "state_space.states_per_coupling[1]".into(),
            detail: "overlaps another block".into()
        }
    );
    let mut m = sample();
    m.schema_version = 2;
    assert_eq!(
        kind(m.validate()),
        WriteErrorKind::Unsupported("model schema version 2 (this fdi reads version 1)".into())
    );
}

#[test]
fn invalid_model_writes_nothing_and_keeps_the_old_file() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("model.json");
    std::fs::write(&path, "old").unwrap();
    let mut m = sample();
    m.couplings[0].ainf = f64::INFINITY;
    for write in [write_json, write_msgpack] {
        let err = write(&path, &m).unwrap_err();
        assert_eq!(err.path.as_deref(), Some(path.as_path()));
        assert_eq!(std::fs::read_to_string(&path).unwrap(), "old");
    }
    assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 1);
    // A directory that does not exist: an I/O error naming the file, nothing created.
    let err = write_json(&dir.path().join("no/such/dir/m.json"), &sample()).unwrap_err();
    assert!(matches!(err.kind, WriteErrorKind::Io(_)));
    assert!(err.to_string().contains("no/such/dir/m.json"), "{err}");
}

#[test]
fn malformed_files_are_rejected_with_a_line() {
    assert_eq!(parse_json("  \n").unwrap_err().kind, ReadErrorKind::Empty);
    let text = to_json_string(&sample()).unwrap();
    // Remove the `"k": 3,` line of the first coupling.
    let broken: String =
        text.lines().filter(|l| l.trim() != "\"k\": 3,").collect::<Vec<_>>().join("\n");
    let err = parse_json(&broken).unwrap_err();
    let ReadErrorKind::Syntax { found, .. } = &err.kind else { panic!("{err}") };
    assert!(found.starts_with("missing field `k`"), "{found}");
    assert!(err.line.is_some());
    let err = parse_json("{\"schema\": \"fdi-model\",\n \"schema_version\": \"one\"}").unwrap_err();
    assert_eq!(err.line, Some(2));
    // Another document type.
    let mut v = serde_json::to_value(sample()).unwrap();
    v["schema"] = "fdi-database".into();
    assert!(matches!(
        parse_json(&v.to_string()).unwrap_err().kind,
        ReadErrorKind::UnknownFormat(_)
    ));
    // Truncated MessagePack at every length: an error, never a panic.
    let bytes = rmp_serde::to_vec_named(&sample()).unwrap();
    for len in 0..bytes.len() {
        assert!(parse_msgpack(&bytes[..len]).is_err(), "length {len}");
    }
}

#[test]
fn sha256_of_known_input() {
    // FIPS 180-2 test vector.
    assert_eq!(
        sha256_hex(b"abc"),
        "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad"
    );
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("x.1");
    let text = b" -1.0 3 3 1.0\n 6.28 3 3 1.5 0.3\n";
    std::fs::write(&path, text).unwrap();
    let read = crate::read(&path, &crate::ReadOptions::default()).unwrap();
    let s = SourceInfo::from_read(&read);
    assert_eq!(s.sha256, sha256_hex(text));
    assert_eq!(s.format, "wamit");
    assert_eq!(s.file, path.display().to_string());
    assert!(s.conversions.is_empty());
    // A conversion applied after reading is recorded.
    let mut read = read;
    crate::convention::convert_axes(&mut read.database, crate::convention::Axes::ZDown).unwrap();
    assert_eq!(SourceInfo::from_read(&read).conversions, ["z_up_to_z_down"]);
}

#[test]
fn files_without_axes_or_conversions_read() {
    // Older files have neither field; a file without conversions writes none.
    let mut v = serde_json::to_value(sample()).unwrap();
    v.as_object_mut().unwrap().remove("axes");
    v["source"].as_object_mut().unwrap().remove("conversions");
    let m: ModelFile = serde_json::from_value(v).unwrap();
    assert_eq!((m.axes, m.source.conversions.len()), (None, 0));
    let mut m = sample();
    m.source.conversions.clear();
    assert_eq!(serde_json::to_value(&m).unwrap()["source"].get("conversions"), None);
}

/// Every key the schema can write appears, as `key`, in docs/model-file.md.
#[test]
fn every_field_is_documented() {
    let doc_path = concat!(env!("CARGO_MANIFEST_DIR"), "/../../docs/model-file.md");
    let doc = std::fs::read_to_string(doc_path).expect("docs/model-file.md exists");
    fn keys(v: &serde_json::Value, out: &mut Vec<String>) {
        match v {
            serde_json::Value::Object(map) => {
                for (k, val) in map {
                    out.push(k.clone());
                    if k != "options" {
                        keys(val, out);
                    }
                }
            }
            serde_json::Value::Array(items) => items.iter().for_each(|x| keys(x, out)),
            _ => {}
        }
    }
    let mut all = Vec::new();
    keys(&serde_json::to_value(sample()).unwrap(), &mut all);
    for k in all {
        assert!(doc.contains(&format!("`{k}`")), "docs/model-file.md does not document `{k}`");
    }
}
