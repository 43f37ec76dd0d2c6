//! Reproducibility: the model file's `options` hold every effective option and the fdi version,
//! and `fdi fit INPUT --config model.json -o again.json` writes `model.json` again, byte for byte,
//! on the demo, the reader fixtures and the real files of `../shared/data`.

use std::path::Path;

use serde_json::Value;

use crate::snapshots::{demo, fixtures, shared, skip_note, slow_tests};
use crate::{fdi, stderr, tmp, write};

/// Fits `input` with `flags` into `first.<ext>`, replays it with `--config first.<ext>` alone
/// into `again.<ext>` and asserts that both runs exit alike and write the same bytes; returns the
/// first model file's `options` (JSON files) or `Value::Null` (MessagePack).
fn replays(dir: &Path, input: &Path, flags: &[&str], ext: &str) -> Value {
    let input = input.to_str().expect("UTF-8 path");
    let (first, again) = (format!("first.{ext}"), format!("again.{ext}"));
    let mut args = vec!["fit", input, "-o", &first];
    args.extend_from_slice(flags);
    let o1 = fdi(dir, &args);
    assert!(matches!(o1.status.code(), Some(0 | 3)), "{input} {flags:?}: {}", stderr(&o1));
    let o2 = fdi(dir, &["fit", input, "--config", &first, "-o", &again]);
    assert_eq!(o2.status.code(), o1.status.code(), "{input} {flags:?}: {}", stderr(&o2));
    let a = std::fs::read(dir.join(&first)).expect("first model file");
    let b = std::fs::read(dir.join(&again)).expect("replayed model file");
    assert!(a == b, "{input} {flags:?}: the replay differs from the model file it replays");
    if ext != "json" {
        return Value::Null;
    }
    let model: Value = serde_json::from_slice(&a).expect("JSON model file");
    let options = model["options"].clone();
    assert_eq!(options["fdi_version"], model["fdi_version"], "{input}: the version in options");
    options
}

/// The keys every model file's `options` hold: all of FitConfig's (the list fdi-io's config
/// tests check against the TOML parser's own and docs/config.md).
const KEYS: [&str; 21] = [
    "fdi_version",
    "format",
    "rho",
    "ulen",
    "speed",
    "ainf",
    "couplings",
    "max_order",
    "r2",
    "order_rule",
    "method",
    "wmin",
    "wmax",
    "auto_clean",
    "passivity",
    "compact",
    "axes",
    "orders",
    "drop",
    "cleaned",
    "coupling",
];

fn keys(options: &Value) -> Vec<String> {
    let mut k: Vec<String> = options.as_object().expect("options object").keys().cloned().collect();
    k.sort();
    k
}

#[test]
fn the_options_record_every_default_and_the_version() {
    let dir = tmp();
    let options = replays(dir.path(), &demo(), &[], "json");
    let mut expected: Vec<String> = KEYS.iter().map(|k| (*k).to_string()).collect();
    expected.sort();
    assert_eq!(keys(&options), expected);
    let defaults = serde_json::json!({
        "ainf": "auto", "couplings": "all", "max_order": 20, "r2": 0.99, "order_rule": "both",
        "method": "sk", "passivity": "diagonal", "compact": false, "rho": 1025.0, "axes": "input",
        // Cleaning ran; its finds are recorded, so the replay runs without the detector.
        "auto_clean": false,
        "format": null, "ulen": null, "speed": null, "wmin": null, "wmax": null,
        "orders": {}, "drop": [], "coupling": {},
    });
    for (k, v) in defaults.as_object().unwrap() {
        assert_eq!(&options[k], v, "options.{k}");
    }
    assert_eq!(options["fdi_version"], env!("CARGO_PKG_VERSION"));
}

#[test]
fn non_default_options_replay_byte_for_byte() {
    let dir = tmp();
    let d = dir.path();
    let demo = demo();
    let cases: &[&[&str]] = &[
        &["--order-rule", "either", "--passivity", "enforce", "--wmax", "2.5", "--drop", "3-3@1.0"],
        &["--compact"],
        &[
            "--couplings",
            "diag",
            "--method",
            "gn",
            "--ainf",
            "estimate",
            "--max-order",
            "8",
            "--r2",
            "0.995",
            "--order",
            "5-5=4",
            "--no-clean",
            "--wmin",
            "0.2",
            "--drop",
            "*@1.5",
        ],
        &["--couplings", "3-3,5-3", "--passivity", "select", "--method", "levy", "--rho", "1000"],
        &["--axes", "z-down", "--couplings", "1-3,3-1,3-3"],
    ];
    let recorded: Vec<Value> = cases.iter().map(|flags| replays(d, &demo, flags, "json")).collect();
    for (flags, options) in cases.iter().zip(&recorded) {
        assert_eq!(keys(options).len(), KEYS.len(), "{flags:?}");
    }
    let options = &recorded[0];
    assert_eq!(options["order_rule"], "either");
    assert_eq!(options["passivity"], "enforce");
    assert_eq!(options["wmax"], 2.5);
    assert_eq!(options["drop"], serde_json::json!(["3-3@1.0"]));
    assert_eq!(recorded[1]["compact"], true);
    assert_eq!(
        (&recorded[2]["method"], &recorded[2]["auto_clean"], &recorded[2]["cleaned"]),
        (&Value::from("gn"), &Value::from(false), &serde_json::json!([]))
    );
    assert_eq!(recorded[3]["rho"], 1000.0);
    assert_eq!(recorded[4]["axes"], "z-down");
    // A TOML configuration with per-coupling settings, recorded and replayed.
    write(
        d,
        "fdi.toml",
        "couplings = \"3-3,5-5,5-3\"\n[coupling.\"5-5\"]\norder = 3\nwmin = 0.2\ndrop = [0.7]\n[orders]\n\"3-3\" = 4\n",
    );
    let options = replays(d, &demo, &["--config", "fdi.toml"], "json");
    assert_eq!(
        options["coupling"]["5-5"],
        serde_json::json!({"wmin": 0.2, "wmax": null, "order": 3, "drop": [0.7]})
    );
    // MessagePack model files replay as well.
    replays(d, &demo, &["--passivity", "check"], "msgpack");
}

#[test]
fn the_reader_fixtures_replay_byte_for_byte() {
    let dir = tmp();
    let cases = [
        ("capytaine", "sphere_nc3.nc"),
        ("capytaine", "wec_array.nc"),
        ("capytaine", "two_bodies.nc"),
        ("capytaine", "nolid_barge.nc"),
        ("veres", "v2-two-speeds.re7"),
        ("wamit", "twobody.1"),
        ("wamit", "descending.1"),
        ("csv", "heave-pitch.csv"),
        ("json", "other-tool.json"),
        ("nemoh/v2/Results", "RadiationCoefficients.tec"),
    ];
    for (sub, file) in cases {
        let options = replays(dir.path(), &fixtures(sub).join(file), &[], "json");
        assert_eq!(keys(&options).len(), KEYS.len(), "{sub}/{file}");
    }
}

#[test]
fn the_shared_real_files_replay_byte_for_byte() {
    let cases: &[(&str, &str, bool)] = &[
        ("wamit-fpso", "fpso.1", false),
        ("veres-supply", "input.re7", false),
        ("capytaine-sphere", "sphere_hydrodynamics.nc", false),
        ("nemoh-ellipsoid", "RadiationCoefficients.tec", true),
    ];
    let dir = tmp();
    for &(sub, file, slow) in cases {
        if slow && !slow_tests() {
            skip_note(&format!("the replay of {sub}/{file} runs only with FDI_SLOW_TESTS=1"));
            continue;
        }
        if let Some(data) = shared(sub) {
            replays(dir.path(), &data.join(file), &[], "json");
        }
    }
    if let Some(data) = shared("wamit-fpso") {
        let flags =
            ["--order-rule", "either", "--passivity", "enforce", "--wmax", "3", "--compact"];
        replays(dir.path(), &data.join("fpso.1"), &flags, "json");
    }
}

#[test]
fn the_configuration_read_is_not_overwritten() {
    // The replay is compared with the file it replays: writing over it is refused, as every
    // output naming an input is, before any work.
    let dir = tmp();
    let d = dir.path();
    let demo = demo();
    let demo = demo.to_str().unwrap();
    let o = fdi(d, &["fit", demo, "--couplings", "3-3", "-o", "model.json"]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let before = std::fs::read(d.join("model.json")).unwrap();
    let o = fdi(d, &["fit", demo, "--config", "model.json", "-o", "model.json"]);
    assert_eq!(o.status.code(), Some(2));
    assert_eq!(stderr(&o), "error: refusing to overwrite the input model.json\n");
    assert_eq!(std::fs::read(d.join("model.json")).unwrap(), before);
    // The recorded version is read back and does not matter: an older version's options replay.
    let mut model: Value = serde_json::from_slice(&before).unwrap();
    model["options"]["fdi_version"] = "0.0.1".into();
    std::fs::write(d.join("old.json"), serde_json::to_vec(&model).unwrap()).unwrap();
    let o = fdi(d, &["fit", demo, "--config", "old.json", "-o", "again.json"]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert!(std::fs::read(d.join("again.json")).unwrap() == before);
    // A misspelt per-coupling key in a model file's options is refused with the known keys.
    model["options"]["coupling"] = serde_json::json!({"3-3": {"odrer": 4}});
    std::fs::write(d.join("bad.json"), serde_json::to_vec(&model).unwrap()).unwrap();
    let o = fdi(d, &["fit", demo, "--config", "bad.json"]);
    assert_eq!(o.status.code(), Some(1));
    assert_eq!(
        stderr(&o),
        "error: bad.json: the model file's options are not a fit configuration: unknown field `odrer`, expected one of `wmin`, `wmax`, `order`, `drop`\n"
    );
}
