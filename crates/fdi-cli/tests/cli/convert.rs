//! `fdi convert`: the tool-neutral JSON written, its content, and the error paths.

use std::path::Path;

use serde_json::Value;

use crate::{fdi, listing, stderr, stdout, tmp, write};

/// The reader fixtures of fdi-io.
const DATA: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../fdi-io/tests/data");

/// The embedded demo dataset.
const DEMO: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/demo/demo.nc");

fn data(rel: &str) -> String {
    format!("{DATA}/{rel}")
}

fn read_json(path: &Path) -> Value {
    let text = std::fs::read_to_string(path).expect("the output file exists");
    serde_json::from_str(&text).expect("the output is JSON")
}

fn floats(v: &Value) -> Vec<f64> {
    v.as_array().expect("an array").iter().map(|x| x.as_f64().expect("a number")).collect()
}

/// Asserts `got` equals `want` within `rel` relative to the largest |want|.
fn assert_close(got: &[f64], want: &[f64], rel: f64) {
    assert_eq!(got.len(), want.len(), "{got:?} vs {want:?}");
    let scale = want.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
    for (g, w) in got.iter().zip(want) {
        assert!((g - w).abs() <= rel * scale, "{got:?} vs {want:?}");
    }
}

/// `[n][n][nf]` dimensions of a nested array.
fn shape3(v: &Value) -> (usize, usize, usize) {
    let rows = v.as_array().expect("rows");
    let cols = rows[0].as_array().expect("columns");
    for r in rows {
        assert_eq!(r.as_array().unwrap().len(), cols.len(), "ragged rows");
        for c in r.as_array().unwrap() {
            assert_eq!(c.as_array().unwrap().len(), cols[0].as_array().unwrap().len());
        }
    }
    (rows.len(), cols.len(), cols[0].as_array().unwrap().len())
}

#[test]
fn capytaine_sphere_keeps_grid_limits_values_and_provenance() {
    let dir = tmp();
    let o = fdi(dir.path(), &["convert", &data("capytaine/sphere_nc3.nc"), "-o", "sphere.json"]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(stdout(&o).is_empty());
    assert_eq!(
        stderr(&o),
        "wrote sphere.json: 6 DOFs, 5 frequencies 0.5..3 rad/s, A∞ and A(0) present, rho 1025 kg/m³ (from the file)\n"
    );
    let v = read_json(&dir.path().join("sphere.json"));
    assert_eq!(v["schema"], "fdi-hydro-db");
    assert_eq!(v["schema_version"], 1);
    assert_eq!(v["source"]["format"], "capytaine");
    assert!(v["source"]["path"].as_str().unwrap().ends_with("sphere_nc3.nc"));
    // ω = 0 and ω = ∞ are taken out of the grid into a_zero and a_inf.
    let omega = floats(&v["omega"]);
    assert_close(&omega, &[0.5, 1.0, 1.5, 2.0, 3.0], 1e-15);
    assert!(omega.windows(2).all(|w| w[0] < w[1]));
    assert_eq!(shape3(&v["added_mass"]), (6, 6, 5));
    assert_eq!(shape3(&v["damping"]), (6, 6, 5));
    assert_eq!(v["rho"], 1025.0);
    assert_eq!(v["g"], 9.81);
    assert!(v["depth"].is_null());
    let labels: Vec<&str> =
        v["dof_labels"].as_array().unwrap().iter().map(|l| l.as_str().unwrap()).collect();
    assert_eq!(labels, ["Surge", "Sway", "Heave", "Roll", "Pitch", "Yaw"]);
    // Golden values of the Capytaine run (fdi-io/tests/data/capytaine/README.md), [i][k][f].
    assert_close(
        &floats(&v["added_mass"][2][2]),
        &[1792.763208823, 1779.734104552, 1595.114100193, 1328.337251599, 920.48502025],
        1e-12,
    );
    assert_close(
        &floats(&v["damping"][2][2]),
        &[57.423138313, 376.523914557, 914.098466044, 1406.670053859, 1656.840300359],
        1e-12,
    );
    assert_close(&[v["a_inf"][2][2].as_f64().unwrap()], &[1033.330388728], 1e-12);
    assert_close(&[v["a_zero"][2][2].as_f64().unwrap()], &[1714.944026085], 1e-12);
    // Force DOF first: surge force per pitch motion, and the other way round.
    assert_close(&[v["a_zero"][0][4].as_f64().unwrap()], &[-12.731149002], 1e-10);
    assert_close(&[v["a_zero"][4][0].as_f64().unwrap()], &[-12.716534218], 1e-10);
}

#[test]
fn two_bodies_without_limits_write_null_and_keep_the_body_names() {
    let dir = tmp();
    let o = fdi(dir.path(), &["convert", &data("capytaine/two_bodies.nc"), "-o", "two.json"]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(
        stderr(&o),
        "wrote two.json: 12 DOFs, 5 frequencies 0.5..2.5 rad/s, no A∞, rho 1025 kg/m³ (from the file)\n"
    );
    let v = read_json(&dir.path().join("two.json"));
    assert!(v["a_inf"].is_null());
    assert!(v["a_zero"].is_null());
    assert_eq!(shape3(&v["added_mass"]), (12, 12, 5));
    assert_eq!(v["bodies"], serde_json::json!(["sphere_1", "cylinder_2"]));
    assert_eq!(v["dof_labels"][8], "cylinder_2__Heave");
    // Body-to-body heave couplings, both ways.
    assert_close(
        &floats(&v["added_mass"][2][8]),
        &[162.022953968, 91.988847049, -69.619874391, -140.177300314, -47.973485205],
        1e-11,
    );
    assert_close(
        &floats(&v["added_mass"][8][2]),
        &[161.762323744, 91.497238879, -69.195508333, -137.92364897, -46.623027126],
        1e-11,
    );
}

#[test]
fn wamit_rho_dimensionalises_and_is_recorded() {
    let dir = tmp();
    let input = data("wamit/twobody.1");
    let o = fdi(dir.path(), &["convert", &input, "--rho", "1000", "-o", "rho1000.json"]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(
        stderr(&o),
        "wrote rho1000.json: 12 DOFs, 2 frequencies 1..2 rad/s, A∞ and A(0) present, rho 1000 kg/m³ (option --rho)\n"
    );
    let o = fdi(dir.path(), &["convert", &input, "-o", "default.json"]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(stderr(&o).ends_with("rho 1025 kg/m³ (default option; set with --rho)\n"));
    let a = read_json(&dir.path().join("rho1000.json"));
    let b = read_json(&dir.path().join("default.json"));
    assert_eq!(a["rho"], 1000.0);
    assert_eq!(b["rho"], 1025.0);
    // Length scale, gravity and depth from the .out beside the file.
    assert_eq!(a["source"]["metadata"]["ulen"], "2");
    assert_eq!(a["g"], 9.80665);
    assert_eq!(a["depth"], 50.0);
    // Every coefficient is proportional to rho.
    let mut compared = 0;
    for q in ["added_mass", "damping"] {
        for i in 0..12 {
            for k in 0..12 {
                for (x, y) in floats(&a[q][i][k]).iter().zip(floats(&b[q][i][k])) {
                    assert!((x * 1.025 - y).abs() <= 1e-12 * y.abs(), "{q}[{i}][{k}]: {x} {y}");
                    compared += usize::from(y != 0.0);
                }
            }
        }
    }
    assert!(compared > 10, "only {compared} nonzero values");
    let heave = a["a_inf"][2][2].as_f64().unwrap();
    assert!((heave * 1.025 - b["a_inf"][2][2].as_f64().unwrap()).abs() <= 1e-12 * heave * 1.025);
}

#[test]
fn dash_writes_the_same_json_to_stdout() {
    let dir = tmp();
    let input = data("wamit/descending.1");
    let file = fdi(dir.path(), &["convert", &input, "-o", "d.json"]);
    assert!(file.status.success(), "{}", stderr(&file));
    let piped = fdi(dir.path(), &["convert", &input, "-o", "-"]);
    assert!(piped.status.success(), "{}", stderr(&piped));
    assert_eq!(stdout(&piped), std::fs::read_to_string(dir.path().join("d.json")).unwrap());
    assert_eq!(listing(dir.path()), ["d.json"]);
    // The reader's warnings are notes on stderr, then the summary.
    let err = stderr(&piped);
    let lines: Vec<&str> = err.lines().collect();
    assert_eq!(lines.len(), 3, "{err}");
    assert!(lines[0].starts_with("note: ") && lines[0].ends_with("(ulen-assumed)"), "{err}");
    assert!(lines[1].contains("(1,5) at 2 of 3 (missing-rows)"), "{err}");
    assert!(lines[2].starts_with("wrote stdout: 6 DOFs, 3 frequencies 0.05..5 rad/s"), "{err}");
    let v: Value = serde_json::from_str(&stdout(&piped)).unwrap();
    let codes: Vec<&str> =
        v["warnings"].as_array().unwrap().iter().map(|w| w["code"].as_str().unwrap()).collect();
    assert_eq!(codes, ["ulen-assumed", "missing-rows"]);
}

#[test]
fn converted_json_reads_back_to_the_same_database() {
    let dir = tmp();
    let o = fdi(dir.path(), &["convert", DEMO, "-o", "demo.json"]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(
        stderr(&o),
        "wrote demo.json: 6 DOFs, 53 frequencies 0.1..2.7 rad/s, A∞ and A(0) present, rho 1025 kg/m³ (from the file)\n"
    );
    let v = read_json(&dir.path().join("demo.json"));
    assert_eq!(shape3(&v["added_mass"]), (6, 6, 53));
    assert!(floats(&v["omega"]).windows(2).all(|w| w[0] < w[1]));
    // JSON is an input format: converting the converted file changes nothing.
    let again = fdi(dir.path(), &["convert", "demo.json", "-o", "again.json"]);
    assert!(again.status.success(), "{}", stderr(&again));
    assert_eq!(
        std::fs::read(dir.path().join("again.json")).unwrap(),
        std::fs::read(dir.path().join("demo.json")).unwrap()
    );
    // And inspect sees the same database in both.
    let original = fdi(dir.path(), &["inspect", DEMO, "--json"]);
    let converted = fdi(dir.path(), &["inspect", "demo.json", "--json"]);
    assert!(converted.status.success(), "{}", stderr(&converted));
    let x: Value = serde_json::from_str(&stdout(&original)).unwrap();
    let y: Value = serde_json::from_str(&stdout(&converted)).unwrap();
    assert_eq!(y["reader"], "json");
    assert_eq!(y["source"]["format"], "capytaine");
    assert_eq!(y["n_dofs"], 6);
    assert_eq!(y["n_freqs"], 53);
    for field in ["n_dofs", "n_freqs", "omega_min", "omega_max", "a_inf", "a_zero", "couplings"] {
        assert_eq!(x[field], y[field], "{field}");
    }
    assert_eq!(x["symmetry"], y["symmetry"]);
}

#[test]
fn missing_input_is_a_usage_error() {
    let dir = tmp();
    let o = fdi(dir.path(), &["convert", "missing.nc", "-o", "out.json"]);
    assert_eq!(o.status.code(), Some(2));
    assert_eq!(stderr(&o), "error: missing.nc: no such file\n");
    assert!(stdout(&o).is_empty());
    assert!(!dir.path().join("out.json").exists());
}

#[test]
fn unknown_format_is_a_usage_error_naming_the_file() {
    let dir = tmp();
    write(dir.path(), "junk.txt", "this is not hydrodynamic data\n1 2 3\n");
    let o = fdi(dir.path(), &["convert", "junk.txt", "-o", "out.json"]);
    assert_eq!(o.status.code(), Some(2));
    let err = stderr(&o);
    assert!(
        err.starts_with(
            "error: junk.txt: unrecognised format: extension `.txt`; supported: WAMIT `.1`"
        ),
        "{err}"
    );
    assert!(stdout(&o).is_empty());
    assert_eq!(listing(dir.path()), ["junk.txt"]);
}

#[test]
fn malformed_file_is_a_data_error_with_the_line_and_writes_nothing() {
    let dir = tmp();
    write(
        dir.path(),
        "bad.1",
        " -0.100000E+01     3     3  2.000000E+00\n  0.000000E+00     3     3  1.000000E+00\n  \
         0.628319E+01     3     3  1.500000E+00  3.000000E-01\n  0.314159E+01     3     3  1.4000\n",
    );
    let o = fdi(dir.path(), &["convert", "bad.1", "-o", "out.json"]);
    assert_eq!(o.status.code(), Some(1));
    assert_eq!(stderr(&o), "error: bad.1:4: expected 5 columns `PER I J A B`, found 4\n");
    assert!(stdout(&o).is_empty());
    assert_eq!(listing(dir.path()), ["bad.1"]);
    // An existing output file is left as it was.
    write(dir.path(), "out.json", "old");
    let o = fdi(dir.path(), &["convert", "bad.1", "-o", "out.json"]);
    assert_eq!(o.status.code(), Some(1));
    assert_eq!(std::fs::read_to_string(dir.path().join("out.json")).unwrap(), "old");
    assert_eq!(listing(dir.path()), ["bad.1", "out.json"]);
}

#[test]
fn truncated_netcdf_is_a_data_error_naming_the_file() {
    let dir = tmp();
    let bytes = std::fs::read(data("capytaine/sphere_nc3.nc")).unwrap();
    std::fs::write(dir.path().join("cut.nc"), &bytes[..bytes.len() / 3]).unwrap();
    let o = fdi(dir.path(), &["convert", "cut.nc", "-o", "-"]);
    assert_eq!(o.status.code(), Some(1));
    assert!(stderr(&o).starts_with("error: cut.nc: "), "{}", stderr(&o));
    assert!(stdout(&o).is_empty());
}

#[test]
fn unwritable_output_names_the_path() {
    let dir = tmp();
    let o = fdi(dir.path(), &["convert", &data("wamit/descending.1"), "-o", "no-dir/out.json"]);
    assert_eq!(o.status.code(), Some(1));
    let err = stderr(&o);
    assert!(err.contains("error: writing no-dir/out.json: "), "{err}");
    assert!(!err.contains("wrote"), "{err}");
    assert!(stdout(&o).is_empty());
    assert!(!dir.path().join("no-dir").exists());
}
