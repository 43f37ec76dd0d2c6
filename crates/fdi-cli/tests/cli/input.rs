//! Hostile and degenerate input on the command line: standard input, special files, sizes,
//! exit classes of wrong content, and text from files shown escaped.
//! See: "Hostile and degenerate input".

use std::io::Write as _;
use std::path::Path;
use std::process::{Command, Output, Stdio};

use serde_json::Value;

use crate::{fdi, stderr, stdout, tmp, write};

const DATA: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../fdi-io/tests/data");
const DEMO: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/demo/demo.nc");

/// Runs the binary with `args` in `dir`, `input` on its standard input.
fn fdi_stdin(dir: &Path, args: &[&str], input: &[u8]) -> Output {
    let mut child = Command::new(env!("CARGO_BIN_EXE_fdi"))
        .args(args)
        .current_dir(dir)
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("the binary runs");
    let mut pipe = child.stdin.take().expect("stdin piped");
    let input = input.to_vec();
    // A reader that fails early closes the pipe: a failed write is not the test's concern.
    let writer = std::thread::spawn(move || {
        let _ = pipe.write_all(&input);
    });
    let out = child.wait_with_output().expect("the binary finishes");
    writer.join().expect("writer thread");
    out
}

fn json(o: &Output) -> Value {
    serde_json::from_str(&stdout(o)).expect("one JSON object")
}

#[test]
fn fit_reads_standard_input_once_and_records_the_hash_of_its_bytes() {
    let dir = tmp();
    let d = dir.path();
    let bytes = std::fs::read(DEMO).unwrap();
    let args = ["--couplings", "3-3", "--json", "--single-thread"];
    let from_file = fdi(d, &[&["fit", DEMO][..], &args].concat());
    assert_eq!(from_file.status.code(), Some(0), "{}", stderr(&from_file));
    // No format given: NetCDF is detected by its signature, on the bytes read once.
    let piped = fdi_stdin(d, &[&["fit", "-"][..], &args].concat(), &bytes);
    assert_eq!(piped.status.code(), Some(0), "{}", stderr(&piped));
    let (a, b) = (json(&from_file), json(&piped));
    assert_eq!(b["source"]["file"], "<stdin>");
    assert_eq!(b["source"]["format"], "capytaine");
    assert_eq!(a["source"]["sha256"], b["source"]["sha256"]);
    assert_eq!(a["couplings"], b["couplings"]);
}

#[test]
fn inspect_and_convert_read_standard_input() {
    let dir = tmp();
    let d = dir.path();
    let wamit = std::fs::read(format!("{DATA}/wamit/descending.1")).unwrap();
    // WAMIT text has no signature: without --format, standard input cannot be told.
    let o = fdi_stdin(d, &["inspect", "-"], &wamit);
    assert_eq!(o.status.code(), Some(2));
    assert_eq!(
        stderr(&o),
        "error: <stdin>: unrecognised format: standard input has no extension to tell the format \
         by; supported: WAMIT `.1`, Capytaine `.nc`, Nemoh `RadiationCoefficients.tec`, VERES \
         `.re7`, fdi JSON `.json`, fdi CSV `.csv` (or name the format with the format option)\n"
    );
    let o = fdi_stdin(d, &["inspect", "-", "--format", "wamit"], &wamit);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert!(stdout(&o).starts_with("<stdin>: wamit\n"), "{}", stdout(&o));
    // CSV is told by its header, JSON by its schema.
    let csv = std::fs::read(format!("{DATA}/csv/heave-pitch.csv")).unwrap();
    let o = fdi_stdin(d, &["convert", "-", "-o", "-"], &csv);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let converted = stdout(&o);
    assert!(stderr(&o).contains("wrote stdout: "), "{}", stderr(&o));
    let o = fdi_stdin(d, &["inspect", "-", "--json"], converted.as_bytes());
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert_eq!(json(&o)["reader"], "json");
}

#[test]
fn wrong_content_in_a_named_format_is_a_data_error() {
    let dir = tmp();
    let d = dir.path();
    std::fs::write(d.join("zeros.nc"), vec![0u8; 4096]).unwrap();
    for args in
        [&["inspect", "zeros.nc"][..], &["fit", "zeros.nc"], &["convert", "zeros.nc", "-o", "-"]]
    {
        let o = fdi(d, args);
        assert_eq!(o.status.code(), Some(1), "{args:?}");
        assert_eq!(
            stderr(&o),
            "error: zeros.nc: invalid NetCDF file: no `CDF` or HDF5 signature (not a NetCDF file)\n"
        );
        assert!(stdout(&o).is_empty());
    }
    // Only a format that cannot be told at all is a usage error.
    write(d, "notes.txt", "hello\n");
    assert_eq!(fdi(d, &["inspect", "notes.txt"]).status.code(), Some(2));
}

#[test]
fn a_database_without_frequency_samples_is_a_data_error() {
    let dir = tmp();
    let d = dir.path();
    write(
        d,
        "empty.json",
        r#"{"schema": "fdi-hydro-db", "schema_version": 1, "omega": [],
            "added_mass": [[[]]], "damping": [[[]]]}"#,
    );
    write(
        d,
        "RadiationCoefficients.tec",
        " VARIABLES=\"w (rad/s)\"\n\"A   1   1\" \"B   1   1\"\n\
         Zone t=\"Motion of body    1 in DoF   1\",I=     0,F=POINT\n",
    );
    for file in ["empty.json", "RadiationCoefficients.tec"] {
        for args in [&["inspect", file][..], &["convert", file, "-o", "out.json"]] {
            let o = fdi(d, args);
            assert_eq!(o.status.code(), Some(1), "{args:?}: {}", stderr(&o));
            assert_eq!(
                stderr(&o),
                format!(
                    "error: {file}: no frequency samples (added mass and damping at a finite frequency)\n"
                )
            );
        }
    }
    assert!(!d.join("out.json").exists());
}

#[cfg(unix)]
#[test]
fn special_files_directories_and_sizes() {
    let dir = tmp();
    let d = dir.path();
    std::fs::create_dir(d.join("case.1")).unwrap();
    let o = fdi(d, &["inspect", "case.1"]);
    assert_eq!(o.status.code(), Some(1));
    assert_eq!(stderr(&o), "error: case.1: is a directory, expected a file\n");
    std::os::unix::fs::symlink("/dev/zero", d.join("zero.1")).unwrap();
    let o = fdi(d, &["inspect", "zero.1"]);
    assert_eq!(o.status.code(), Some(1));
    assert_eq!(stderr(&o), "error: zero.1: larger than the limit of 268435456 bytes\n");
    // Missing stays a usage error.
    let o = fdi(d, &["inspect", "missing.1"]);
    assert_eq!((o.status.code(), stderr(&o)), (Some(2), "error: missing.1: no such file\n".into()));
}

/// Text from the file reaches the terminal with its control characters escaped.
#[test]
fn text_from_the_file_is_printed_escaped() {
    let dir = tmp();
    let d = dir.path();
    let json = r#"{"schema": "fdi-hydro-db", "schema_version": 1, "omega": [0.5, 1.0],
        "added_mass": [[[2.0, 1.5]]], "damping": [[[0.1, 0.3]]],
        "dof_labels": ["He\u001b[31mave"],
        "warnings": [{"line": null, "code": "x-y", "message": "evil \u001b[2J\rtext"}]}"#;
    write(d, "evil.json", json);
    let o = fdi(d, &["inspect", "evil.json"]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let out = stdout(&o);
    assert!(!out.contains('\u{1b}') && !out.contains('\r'), "{out:?}");
    assert!(out.contains("evil \\u{1b}[2J\\u{d}text"), "{out}");
    assert!(out.contains("He\\u{1b}[31mave"), "{out}");
    let o = fdi(d, &["convert", "evil.json", "-o", "-"]);
    let err = stderr(&o);
    assert!(!err.contains('\u{1b}'), "{err:?}");
    assert!(err.contains("evil \\u{1b}[2J\\u{d}text"), "{err}");
    // JSON on stdout stays valid JSON, the same strings, escaped the JSON way.
    write(d, "bidi.json", &json.replace("He\\u001b[31mave", "He\\u202eave\\u0085"));
    for args in [&["inspect", "bidi.json", "--json"][..], &["convert", "bidi.json", "-o", "-"]] {
        let o = fdi(d, args);
        assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
        let out = stdout(&o);
        assert!(!out.contains(['\u{202e}', '\u{85}', '\u{1b}']), "{out:?}");
        let v: Value = serde_json::from_str(&out).expect("valid JSON");
        assert_eq!(v["dof_labels"][0], "He\u{202e}ave\u{85}", "{args:?}");
    }
}

#[test]
fn fresp_csv_with_a_byte_order_mark() {
    let dir = tmp();
    let d = dir.path();
    let mut csv = String::from("\u{feff}omega,re,im\n");
    for f in 1..=40 {
        let w = f as f64 * 0.1;
        // H(s) = 1 / (s + 1) at s = jω.
        let den = 1.0 + w * w;
        csv.push_str(&format!("{w},{},{}\n", 1.0 / den, -w / den));
    }
    write(d, "h.csv", &csv);
    let o = fdi(d, &["fresp", "fit", "h.csv", "--num", "0", "--den", "1", "--json"]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
}

/// A `.out` declaring a body of which the `.1` has no row: `fdi fit` says so on stderr.
#[test]
fn fit_warns_of_a_body_of_the_out_without_rows() {
    let dir = tmp();
    let d = dir.path();
    let one = std::fs::read_to_string(format!("{DATA}/wamit/descending.1")).unwrap();
    write(d, "run.1", &one);
    write(
        d,
        "run.out",
        " Length scale:        1.000000\n Body number: N=   1   Total panels:   256\n \
         Body number: N=   2   Total panels:   256\n",
    );
    let o = fdi(d, &["fit", "run.1", "--couplings", "3-3"]);
    let err = stderr(&o);
    assert!(
        err.starts_with(
            "warning: run.1: run.out says NBODY = 2 (12 DOFs) but the .1 has no row for DOFs 7 to \
             12 (body 2); their couplings carry no data (check that the .out belongs to the same \
             run) (body-without-data)\n"
        ),
        "{err}"
    );
}

/// A `.tec` that is not Nemoh output names its format by extension: a data error.
#[test]
fn a_tec_without_variables_is_a_data_error() {
    let dir = tmp();
    let d = dir.path();
    write(d, "RadiationCoefficients.tec", "...\n...\n");
    let o = fdi(d, &["inspect", "RadiationCoefficients.tec"]);
    assert_eq!(o.status.code(), Some(1));
    assert_eq!(
        stderr(&o),
        "error: RadiationCoefficients.tec: invalid Nemoh file: no Tecplot `VARIABLES` line \
         (Capytaine's Nemoh-style export writes `...` placeholders; read Capytaine's NetCDF instead)\n"
    );
}

#[cfg(unix)]
#[test]
fn fresp_input_is_bounded() {
    let dir = tmp();
    let d = dir.path();
    std::os::unix::fs::symlink("/dev/zero", d.join("zero.csv")).unwrap();
    let o = fdi(d, &["fresp", "fit", "zero.csv", "--num", "0", "--den", "1"]);
    assert_eq!(o.status.code(), Some(1));
    assert_eq!(stderr(&o), "error: zero.csv: larger than the limit of 268435456 bytes\n");
}

#[test]
fn fresp_reads_standard_input() {
    let dir = tmp();
    let csv = "omega,re,im\n0.5,0.4,0.1\n1,0.5,-0.5\n1.5,0.2,-0.6\n2,0.1,-0.5\n2.5,0.06,-0.4\n";
    let o =
        fdi_stdin(dir.path(), &["fresp", "fit", "-", "--num", "1", "--den", "2"], csv.as_bytes());
    assert_eq!(o.status.code(), Some(0));
    assert!(
        stdout(&o).starts_with("<stdin>: 5 frequencies, 0.5000 .. 2.5000 rad/s;"),
        "{}",
        stdout(&o)
    );
}

/// A HAMS run in HAMS's layout: the first column as its `ControlFile.in` says (frequencies in
/// rad/s here, not periods); a finite-depth run's limits are left out, and `fdi fit` says so
/// on stderr and estimates A∞.
#[test]
fn fit_reads_hams_runs_by_their_control_file() {
    let dir = tmp();
    let d = dir.path();
    let o = fdi(d, &["fit", &format!("{DATA}/hams/lid_frequency/Output/Wamit_format/Buoy.1")]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let out = stdout(&o);
    assert!(out.contains("20 frequencies 0.1500 .. 3.0000 rad/s"), "{out}");
    assert!(stderr(&o).is_empty(), "{}", stderr(&o));
    // Named from inside `Wamit_format` (nothing is written without -o).
    let inside = Path::new(DATA).join("hams/lid_frequency/Output/Wamit_format");
    let o = fdi(&inside, &["fit", "Buoy.1"]);
    assert!(
        stdout(&o).starts_with("Buoy.1: wamit format, 6 DOFs, 20 frequencies 0.1500 .. 3.0000")
    );
    let o = fdi(d, &["fit", &format!("{DATA}/hams/depth20_wavenumber/Output/Wamit_format/Buoy.1")]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert!(
        stderr(&o).starts_with(&format!(
            "warning: {DATA}/hams/depth20_wavenumber/Output/Wamit_format/Buoy.1: HAMS computes \
             the ω = 0 and ω = ∞ rows with the Green function of infinite depth whatever the \
             water depth (20 m here), not with that of the other rows: they were left out (fdi \
             fit then estimates A∞ from the data) (hams-deep-limits)\n"
        )),
        "{}",
        stderr(&o)
    );
    assert!(stdout(&o).contains("* A_inf estimated from the data"), "{}", stdout(&o));
}

/// The same finite-depth HAMS run read as a plain WAMIT `.1` (outside HAMS's layout, so its
/// infinite-depth limits are taken as A∞): roll fails, and the verdict names the file's A∞ as
/// the cause.
#[test]
fn fit_names_a_file_a_inf_that_does_not_fit_the_data() {
    let dir = tmp();
    let d = dir.path();
    let text =
        std::fs::read_to_string(format!("{DATA}/hams/depth20_period/Output/Wamit_format/Buoy.1"))
            .unwrap();
    write(d, "depth20.1", &text);
    let o = fdi(d, &["fit", "depth20.1", "--couplings", "4-4"]);
    assert_eq!(o.status.code(), Some(3), "{}", stderr(&o));
    assert!(
        stdout(&o).contains(
            "fail 4-4: R² 0.8816 below 0.99\nwarn 4-4: the file's A∞ 1.4408e6 does not fit these \
             data: with A∞ estimated from them (1.2441e6, -13.6 %) R² is 0.9902 (--ainf estimate)\n"
        ),
        "{}",
        stdout(&o)
    );
}
