//! `fdi inspect`: the summary of a hydrodynamic file, its checks, and the error paths.

use std::path::Path;

use serde_json::Value;

use crate::{fdi, stderr, stdout, tmp, write};

/// The reader fixtures of fdi-io.
const DATA: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../fdi-io/tests/data");

/// The embedded demo dataset.
const DEMO: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/demo/demo.nc");

fn data(rel: &str) -> String {
    format!("{DATA}/{rel}")
}

/// Runs `fdi inspect --json` on `path` and parses the object.
fn inspect_json(dir: &Path, path: &str) -> Value {
    let o = fdi(dir, &["inspect", path, "--json"]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(stderr(&o).is_empty(), "{}", stderr(&o));
    serde_json::from_str(&stdout(&o)).expect("one JSON object")
}

fn strings(v: &Value) -> Vec<String> {
    v.as_array().expect("an array").iter().map(|s| s.as_str().unwrap().to_string()).collect()
}

#[test]
fn demo_human_summary() {
    let dir = tmp();
    let o = fdi(dir.path(), &["inspect", DEMO]);
    assert!(o.status.success(), "{}", stderr(&o));
    let out = stdout(&o);
    let lines: Vec<&str> = out.lines().collect();
    assert!(lines[0].ends_with("demo.nc: capytaine"), "{out}");
    assert_eq!(lines[1], "1 body: ship; 6 DOFs");
    assert_eq!(lines[2], "DOFs: 1 Surge, 2 Sway, 3 Heave, 4 Roll, 5 Pitch, 6 Yaw");
    assert_eq!(lines[3], "frequencies: 53, 0.1 .. 2.7 rad/s (periods 2.33 .. 62.8 s)");
    assert_eq!(lines[4], "A∞ present, A(0) present");
    assert_eq!(
        lines[5],
        "rho 1025 kg/m³ (from the file), g 9.81 m/s², depth infinite, forward speed 0 m/s"
    );
    assert!(out.contains("couplings with data: 36 of 36 (i-k: i = force DOF, k = motion DOF)\n"));
    // Port-starboard symmetry: the sway/roll/yaw by surge/heave/pitch couplings are mesh noise.
    assert!(out.contains("\n   1  x  ~  x  ~  x  ~\n   2  ~  x  ~  x  ~  x\n"), "{out}");
    assert!(out.contains("negative diagonal damping: none\n"), "{out}");
    assert!(out.contains("suspected wild points: none\n"), "{out}");
    assert!(out.ends_with("reader warnings: none\n"), "{out}");
    assert!(stderr(&o).is_empty());
}

#[test]
fn demo_json_facts_and_checks() {
    let dir = tmp();
    let v = inspect_json(dir.path(), DEMO);
    assert_eq!(v["reader"], "capytaine");
    assert_eq!(v["source"]["format"], "capytaine");
    assert_eq!(v["source"]["metadata"]["capytaine_version"], "3.0.0");
    assert_eq!(v["bodies"], serde_json::json!(["ship"]));
    assert_eq!(v["n_dofs"], 6);
    assert_eq!(v["n_freqs"], 53);
    let (w0, w1) = (v["omega_min"].as_f64().unwrap(), v["omega_max"].as_f64().unwrap());
    assert!((w0 - 0.1).abs() < 1e-12 && (w1 - 2.7).abs() < 1e-12, "{w0} {w1}");
    let t0 = v["period_min"].as_f64().unwrap();
    assert!((t0 - 2.0 * std::f64::consts::PI / 2.7).abs() < 1e-12);
    assert_eq!(v["a_inf"], true);
    assert_eq!(v["a_zero"], true);
    assert_eq!(v["rho"], 1025.0);
    assert_eq!(v["rho_source"], "from the file");
    assert!(v["depth"].is_null());
    assert_eq!(strings(&v["couplings"]).len(), 36);
    // Symmetric modes (surge, heave, pitch) and antisymmetric ones (sway, roll, yaw) of a
    // port-starboard symmetric hull do not couple: exactly those 18 are negligible.
    let mut want = Vec::new();
    for i in 1..=6 {
        for k in 1..=6 {
            if (i + k) % 2 == 1 {
                want.push(format!("{i}-{k}"));
            }
        }
    }
    assert_eq!(strings(&v["negligible"]), want);
    for q in ["a", "b", "a_inf"] {
        let s = &v["symmetry"][q];
        assert_eq!(s["symmetric"], true, "{q}: {s}");
        assert!(s["relative"].as_f64().unwrap() < 5e-3, "{q}: {s}");
    }
    assert_eq!(v["negative_damping"], serde_json::json!([]));
    assert_eq!(v["wild_points"], serde_json::json!([]));
    assert_eq!(v["warnings"], serde_json::json!([]));
}

#[test]
fn barge_without_lid_shows_negative_damping_and_wild_points() {
    // Irregular frequencies from 1.54 rad/s on (fdi-io/tests/data/capytaine/README.md).
    let dir = tmp();
    let v = inspect_json(dir.path(), &data("capytaine/nolid_barge.nc"));
    let neg = v["negative_damping"].as_array().unwrap();
    let dofs: Vec<u64> = neg.iter().map(|d| d["dof"].as_u64().unwrap()).collect();
    assert_eq!(dofs, [3, 4, 5]);
    let at = |d: usize| -> Vec<f64> {
        neg[d]["omega"].as_array().unwrap().iter().map(|w| w.as_f64().unwrap()).collect()
    };
    let close = |got: Vec<f64>, want: &[f64]| {
        got.len() == want.len() && got.iter().zip(want).all(|(g, w)| (g - w).abs() < 1e-9)
    };
    assert!(close(at(0), &[1.56, 1.60, 1.84, 2.00, 2.12, 2.16, 2.20]), "{:?}", at(0));
    assert!(close(at(1), &[1.80]), "{:?}", at(1));
    assert!(close(at(2), &[1.92, 2.08, 2.12, 2.16, 2.20]), "{:?}", at(2));
    assert_eq!(neg[0]["label"], "Heave");
    let rel = neg[0]["min_relative"].as_f64().unwrap();
    assert!(rel < -0.1 && rel > -0.2, "{rel}");

    let wild: Vec<(String, String, f64)> = v["wild_points"]
        .as_array()
        .unwrap()
        .iter()
        .map(|p| {
            let s = |f: &str| p[f].as_str().unwrap().to_string();
            (s("coupling"), s("quantity"), p["omega"].as_f64().unwrap())
        })
        .collect();
    let has = |c: &str, q: &str, w: f64| {
        wild.iter().any(|(wc, wq, ww)| wc == c && wq == q && (ww - w).abs() < 1e-9)
    };
    // The spike at 1.56 rad/s in heave and pitch, the roll/sway band at 1.80-1.84 rad/s.
    assert!(has("3-3", "B", 1.56), "{wild:?}");
    assert!(has("5-5", "A", 1.56), "{wild:?}");
    assert!(has("4-4", "A", 1.84), "{wild:?}");
    assert!(has("4-2", "B", 1.80), "{wild:?}");
    // Below the first irregular frequency the coefficients are smooth.
    assert!(wild.iter().all(|p| p.2 > 1.48 - 1e-9), "{wild:?}");
    assert_eq!(v["symmetry"]["b"]["symmetric"], false);
}

#[test]
fn two_bodies_labels_and_missing_limits() {
    let dir = tmp();
    let v = inspect_json(dir.path(), &data("capytaine/two_bodies.nc"));
    assert_eq!(v["bodies"], serde_json::json!(["sphere_1", "cylinder_2"]));
    assert_eq!(v["n_dofs"], 12);
    assert_eq!(v["dof_labels"][8], "cylinder_2__Heave");
    assert_eq!(v["a_inf"], false);
    assert_eq!(v["a_zero"], false);
    assert!(v["symmetry"]["a_inf"].is_null());
    let o = fdi(dir.path(), &["inspect", &data("capytaine/two_bodies.nc")]);
    let out = stdout(&o);
    assert!(out.contains("2 bodies: sphere_1, cylinder_2; 12 DOFs\n"), "{out}");
    assert!(out.contains("A∞ absent, A(0) absent\n"), "{out}");
    // The 12 x 12 matrix has a header of the 12 motion DOFs.
    assert!(out.contains("\n      1  2  3  4  5  6  7  8  9 10 11 12\n"), "{out}");
}

#[test]
fn wamit_couplings_and_reader_warnings() {
    let dir = tmp();
    let v = inspect_json(dir.path(), &data("wamit/descending.1"));
    assert_eq!(v["reader"], "wamit");
    assert_eq!(strings(&v["couplings"]), ["1-1", "1-5", "3-3", "5-1"]);
    assert_eq!(v["rho_source"], "default option; set with --rho");
    let codes: Vec<&str> =
        v["warnings"].as_array().unwrap().iter().map(|w| w["code"].as_str().unwrap()).collect();
    assert_eq!(codes, ["ulen-assumed", "missing-rows"]);
    // (1,5) is missing at the last period and read as 0, so 1-5 and 5-1 differ there.
    assert_eq!(v["symmetry"]["a"]["pair"], "1-5");
    assert_eq!(v["symmetry"]["a"]["symmetric"], false);
    let o = fdi(dir.path(), &["inspect", &data("wamit/descending.1"), "--rho", "1000"]);
    let out = stdout(&o);
    assert!(out.contains("rho 1000 kg/m³ (option --rho),"), "{out}");
    assert!(out.contains("reader warnings:\n  ulen-assumed: no .out beside the file"), "{out}");
}

#[test]
fn converted_json_names_its_origin() {
    let dir = tmp();
    let o = fdi(dir.path(), &["convert", &data("capytaine/sphere_nc4.nc"), "-o", "s.json"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let o = fdi(dir.path(), &["inspect", "s.json"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let out = stdout(&o);
    let first = out.lines().next().unwrap();
    assert!(first.starts_with("s.json: json, converted from capytaine `"), "{first}");
    assert!(first.ends_with("sphere_nc4.nc`"), "{first}");
    assert!(out.contains("frequencies: 5, 0.5 .. 3 rad/s (periods 2.09 .. 12.6 s)\n"), "{out}");
}

#[test]
fn fpso_from_the_shared_data_when_present() {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../../../shared/data/wamit-fpso/fpso.1");
    if !Path::new(path).exists() {
        return;
    }
    let dir = tmp();
    let v = inspect_json(dir.path(), path);
    assert_eq!(v["n_freqs"], 58);
    assert_eq!(strings(&v["couplings"]).len(), 18);
    assert_eq!(v["a_inf"], true);
    assert_eq!(v["source"]["metadata"]["ulen_source"], ".out");
    // Irregular-frequency removal was off: wild points in heave-pitch near 1.06-1.65 rad/s.
    let wild = v["wild_points"].as_array().unwrap();
    assert!(
        wild.iter()
            .any(|p| p["coupling"] == "3-5" && (1.0..1.7).contains(&p["omega"].as_f64().unwrap()))
    );
    assert!(
        wild.iter()
            .any(|p| p["coupling"] == "5-3" && (1.0..1.7).contains(&p["omega"].as_f64().unwrap()))
    );
    assert_eq!(v["negative_damping"].as_array().unwrap().len(), 6);
}

#[test]
fn errors_exit_with_the_right_code_and_print_nothing_on_stdout() {
    let dir = tmp();
    let o = fdi(dir.path(), &["inspect", "missing.1"]);
    assert_eq!(o.status.code(), Some(2));
    assert_eq!(stderr(&o), "error: missing.1: no such file\n");
    assert!(stdout(&o).is_empty());

    write(dir.path(), "notes.txt", "hello\n");
    let o = fdi(dir.path(), &["inspect", "notes.txt", "--json"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).starts_with("error: notes.txt: unrecognised format: "), "{}", stderr(&o));
    assert!(stdout(&o).is_empty());

    write(
        dir.path(),
        "bad.1",
        " -0.100000E+01     3     3  2.000000E+00\n  0.628319E+01     3     3  1.5  abc\n",
    );
    let o = fdi(dir.path(), &["inspect", "bad.1"]);
    assert_eq!(o.status.code(), Some(1));
    assert_eq!(stderr(&o), "error: bad.1:2: expected a number (B), found `abc`\n");
    assert!(stdout(&o).is_empty());

    // --format overrides detection: a NetCDF file read as WAMIT fails as WAMIT text.
    let o = fdi(dir.path(), &["inspect", &data("capytaine/sphere_nc3.nc"), "--format", "wamit"]);
    assert_eq!(o.status.code(), Some(1));
    assert!(stderr(&o).contains("sphere_nc3.nc"), "{}", stderr(&o));
    assert!(stdout(&o).is_empty());
}
