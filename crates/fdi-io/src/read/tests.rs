//! Tests of format detection and of the dispatching reader on the fixtures.

// Exact comparisons are intended: the values are read or copied, not computed.
#![allow(clippy::float_cmp)]

use std::path::{Path, PathBuf};

use super::*;

fn data(rel: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data").join(rel)
}

#[test]
fn detection_by_content_and_extension() {
    let p = Path::new;
    assert_eq!(detect(p("x.dat"), b"CDF\x02\0\0\0\0").unwrap(), Format::Capytaine);
    assert_eq!(detect(p("x.bin"), b"\x89HDF\r\n\x1a\n").unwrap(), Format::Capytaine);
    assert_eq!(detect(p("fpso.1"), b" -0.1E+01 1 1 2.0").unwrap(), Format::Wamit);
    assert_eq!(detect(p("r.NC"), b"").unwrap(), Format::Capytaine);
    assert_eq!(
        detect(p("RadiationCoefficients.tec"), b"VARIABLES=\"w (rad/s)\"").unwrap(),
        Format::Nemoh
    );
    assert_eq!(detect(p("input.re7"), b" HYDRODYNAMIC").unwrap(), Format::Veres);
    assert_eq!(detect(p("db.json"), b"{").unwrap(), Format::Json);
    assert_eq!(detect(p("db.csv"), b"omega").unwrap(), Format::Csv);
    // Without a telling extension: by content.
    assert_eq!(detect(p("db.txt"), b"\n{\"schema\": \"fdi-hydro-db\"").unwrap(), Format::Json);
    assert_eq!(
        detect(p("db.txt"), b"# rho = 1025\nomega, i, k, added_mass, damping\n").unwrap(),
        Format::Csv
    );
    assert_eq!(detect(p("results"), b" VARIABLES=\"w (rad/s)\"\n").unwrap(), Format::Nemoh);
    assert_eq!(
        detect(p("ship.dat"), b" HYDRODYNAMIC COEFFICIENTS (Version 2)\n").unwrap(),
        Format::Veres
    );
}

#[test]
fn unknown_formats_say_what_is_supported() {
    let e = detect(Path::new("data/fpso.3"), b" 0.105E+01 0.0 1 1.0 2.0 3.0 4.0").unwrap_err();
    assert_eq!(
        e.to_string(),
        "data/fpso.3: unrecognised format: extension `.3`; this is another WAMIT file: the added mass and damping are in the `.1` beside it; \
         supported: WAMIT `.1`, Capytaine `.nc`, Nemoh `RadiationCoefficients.tec`, VERES `.re7`, fdi JSON `.json`, fdi CSV `.csv` \
         (or name the format with the format option)"
    );
    let e = detect(Path::new("notes"), b"hello").unwrap_err();
    assert!(
        e.to_string()
            .starts_with("notes: unrecognised format: no extension; supported: WAMIT `.1`"),
        "{e}"
    );
    let e = detect(Path::new("RadiationCoefficients.tec"), b"...\n...\n").unwrap_err();
    assert_eq!(
        e.to_string(),
        "RadiationCoefficients.tec: invalid Nemoh file: no Tecplot `VARIABLES` line (Capytaine's \
         Nemoh-style export writes `...` placeholders; read Capytaine's NetCDF instead)"
    );
    assert_eq!(
        detect(Path::new("empty"), b"").unwrap_err().to_string(),
        "empty: the file is empty"
    );
}

#[test]
fn read_dispatches_and_passes_options() {
    let read_wamit =
        read(&data("wamit/twobody.1"), &ReadOptions { rho: 1000.0, ..ReadOptions::default() })
            .unwrap();
    assert_eq!(read_wamit.reader, Format::Wamit);
    let db = read_wamit.database;
    assert_eq!(db.source.format, Format::Wamit);
    assert_eq!(db.rho, 1000.0);
    assert_eq!(db.added_mass.get(0, 0, 0), 0.9 * 1000.0 * 8.0);
    let db = read(
        &data("veres/v2-two-speeds.re7"),
        &ReadOptions { speed: Some(5.0), ulen: Some(2.0), ..ReadOptions::default() },
    )
    .unwrap()
    .database;
    assert_eq!(db.source.format, Format::Veres);
    assert_eq!(db.forward_speed, 5.0);
    let ignored: Vec<&str> = db
        .warnings
        .iter()
        .filter(|w| w.code == WarningCode::OptionIgnored)
        .map(|w| w.message.as_str())
        .collect();
    assert_eq!(ignored, ["the ulen option does not apply to veres files and was ignored"]);
    let r =
        read(&data("nemoh/v2/Results/RadiationCoefficients.tec"), &ReadOptions::default()).unwrap();
    assert_eq!((r.reader, r.database.source.format), (Format::Nemoh, Format::Nemoh));
    let r = read(&data("csv/heave-pitch.csv"), &ReadOptions::default()).unwrap();
    assert_eq!((r.reader, r.database.source.format), (Format::Csv, Format::Csv));
    // --format overrides detection.
    let e = read(
        &data("csv/heave-pitch.csv"),
        &ReadOptions { format: Some(Format::Wamit), ..ReadOptions::default() },
    )
    .unwrap_err();
    assert_eq!(
        e.to_string(),
        format!(
            "{}:2: expected 5 columns `PER I J A B`, found 4",
            data("csv/heave-pitch.csv").display()
        )
    );
    let e = read(&data("nothing-here.1"), &ReadOptions::default()).unwrap_err();
    assert!(matches!(e.kind, ReadErrorKind::Io(_)));
    assert_eq!(e.path.as_deref(), Some(data("nothing-here.1").as_path()));
}

#[test]
fn json_written_by_convert_reads_back() {
    let dir = tempfile::tempdir().unwrap();
    let db = read(&data("wamit/twobody.1"), &ReadOptions::default()).unwrap().database;
    let out = dir.path().join("twobody.json");
    crate::output::write_atomic(&out, neutral::to_json(&db).unwrap().as_bytes()).unwrap();
    let back = read(&out, &ReadOptions::default()).unwrap();
    // The JSON reader ran; the database still names the code the data came from.
    assert_eq!(back.reader, Format::Json);
    assert_eq!(back.database, db);
    let csv_out = dir.path().join("twobody.csv");
    crate::output::write_atomic(&csv_out, csv::to_csv(&db).as_bytes()).unwrap();
    let back = read(&csv_out, &ReadOptions::default()).unwrap().database;
    assert_eq!(back.added_mass, db.added_mass);
    assert_eq!(back.a_inf, db.a_inf);
}

/// Every real file in ../shared/data goes through `read` with detection.
#[test]
fn real_files_read_by_detection() {
    let root = Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/../../../shared/data"));
    let files = [
        ("wamit-fpso/fpso.1", Format::Wamit, 6, 58),
        ("nemoh-ellipsoid/RadiationCoefficients.tec", Format::Nemoh, 6, 308),
        ("veres-supply/input.re7", Format::Veres, 6, 36),
    ];
    for (rel, format, n_dofs, n_freqs) in files {
        let path = root.join(rel);
        if !path.is_file() {
            continue;
        }
        let db = read(&path, &ReadOptions::default()).unwrap().database;
        assert_eq!(
            (db.source.format, db.n_dofs(), db.n_freqs()),
            (format, n_dofs, n_freqs),
            "{rel}"
        );
        let back = neutral::parse(&neutral::to_json(&db).unwrap()).unwrap();
        assert_eq!(back, db, "{rel} through JSON");
    }
}

#[test]
fn format_names_round_trip() {
    for f in Format::ALL {
        assert_eq!(f.name().parse::<Format>(), Ok(f));
        assert_eq!(f.name().to_uppercase().parse::<Format>(), Ok(f));
        assert!(!f.description().ends_with('.'));
    }
    assert_eq!("auto".parse::<Format>().unwrap_err().given, "auto");
}

// ---------------------------------------------------------------------------------------------
// Hostile and degenerate input. See: "Hostile and degenerate input".

const WAMIT_TEXT: &str = " -1.0 3 3 2.0\n 0.0 3 3 1.0\n 6.283185307179586 3 3 1.5 0.3\n";

#[test]
fn the_sha256_is_of_the_bytes_parsed() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("heave.1");
    std::fs::write(&path, WAMIT_TEXT).unwrap();
    let read = read(&path, &ReadOptions::default()).unwrap();
    assert_eq!(read.sha256, crate::model::sha256_hex(WAMIT_TEXT.as_bytes()));
    assert_eq!(read.name, path.display().to_string());
    assert_eq!(read.database.source.path.as_deref(), Some(read.name.as_str()));
}

#[test]
fn a_directory_is_an_error_naming_it() {
    let dir = tempfile::tempdir().unwrap();
    let sub = dir.path().join("case.1");
    std::fs::create_dir(&sub).unwrap();
    let err = read(&sub, &ReadOptions::default()).unwrap_err();
    assert_eq!(err.to_string(), format!("{}: is a directory, expected a file", sub.display()));
}

/// A FIFO is opened once (a second open would wait for a writer that has gone), and detection
/// by content does not consume what the reader needs.
#[cfg(unix)]
#[test]
fn a_fifo_is_read_once_and_detected_by_content() {
    let dir = tempfile::tempdir().unwrap();
    let fifo = dir.path().join("pipe");
    let made = std::process::Command::new("mkfifo").arg(&fifo).status();
    if !made.is_ok_and(|s| s.success()) {
        return; // no mkfifo on this machine
    }
    // Longer than the detection head, so that a detection that consumed the head would lose
    // rows.
    let mut csv = String::from("omega,i,k,added_mass,damping\n");
    for f in 1..=400 {
        csv.push_str(&format!("{},3,3,{}.5,0.25\n", f as f64 * 0.01, 1000 + f));
    }
    let writer = {
        let (fifo, csv) = (fifo.clone(), csv.clone());
        std::thread::spawn(move || std::fs::write(fifo, csv).unwrap())
    };
    let read = read(&fifo, &ReadOptions::default()).unwrap();
    writer.join().unwrap();
    assert_eq!(read.reader, Format::Csv);
    assert_eq!(read.database.n_freqs(), 400);
    assert_eq!(read.sha256, crate::model::sha256_hex(csv.as_bytes()));
}

/// A link to `/dev/zero` stops at the text limit instead of reading until allocation fails;
/// a regular file larger than the limit fails without being read.
#[cfg(unix)]
#[test]
fn inputs_beyond_the_size_limit_are_rejected() {
    let dir = tempfile::tempdir().unwrap();
    let zero = dir.path().join("zero.1");
    std::os::unix::fs::symlink("/dev/zero", &zero).unwrap();
    let err = read(&zero, &ReadOptions::default()).unwrap_err();
    assert_eq!(err.kind, ReadErrorKind::TooLarge { limit: text::MAX_TEXT_BYTES });
    assert_eq!(
        err.to_string(),
        format!("{}: larger than the limit of 268435456 bytes", zero.display())
    );
    // Sparse: no disk space used.
    let big = dir.path().join("big.csv");
    std::fs::File::create(&big).unwrap().set_len(text::MAX_TEXT_BYTES + 1).unwrap();
    let started = std::time::Instant::now();
    let err = read(&big, &ReadOptions::default()).unwrap_err();
    assert_eq!(err.kind, ReadErrorKind::TooLarge { limit: text::MAX_TEXT_BYTES });
    assert!(started.elapsed().as_secs_f64() < 1.0, "read instead of rejected by its size");
    // NetCDF (by signature or by the format option) has the binary limit.
    let nc = dir.path().join("big.nc");
    let file = std::fs::File::create(&nc).unwrap();
    file.set_len(text::MAX_BINARY_BYTES + 1).unwrap();
    let options = ReadOptions { format: Some(Format::Capytaine), ..ReadOptions::default() };
    let err = read(&nc, &options).unwrap_err();
    assert_eq!(
        err.to_string(),
        format!("{}: larger than the limit of 1073741824 bytes", nc.display())
    );
}

#[test]
fn stdin_without_a_telling_content_says_it_has_no_extension() {
    let err = detect(Path::new("-"), b"hello\n").unwrap_err();
    assert_eq!(
        err.to_string(),
        "<stdin>: unrecognised format: standard input has no extension to tell the format by; \
         supported: WAMIT `.1`, Capytaine `.nc`, Nemoh `RadiationCoefficients.tec`, VERES `.re7`, \
         fdi JSON `.json`, fdi CSV `.csv` (or name the format with the format option)"
    );
    assert_eq!(detect(Path::new("-"), b"omega,i,k,added_mass,damping\n").unwrap(), Format::Csv);
}

#[test]
fn a_byte_order_mark_does_not_hide_the_format() {
    let p = Path::new;
    let bom = |s: &str| format!("\u{feff}{s}").into_bytes();
    assert_eq!(
        detect(p("RadiationCoefficients.tec"), &bom("VARIABLES=\"w (rad/s)\"\n")).unwrap(),
        Format::Nemoh
    );
    assert_eq!(detect(p("results"), &bom("VARIABLES=\"w (rad/s)\"\n")).unwrap(), Format::Nemoh);
    assert_eq!(detect(p("db.txt"), &bom("omega,i,k,added_mass,damping\n")).unwrap(), Format::Csv);
    assert_eq!(
        detect(p("ship"), &bom(" HYDRODYNAMIC COEFFICIENTS - VERES\n")).unwrap(),
        Format::Veres
    );
    // And the readers parse it: a Nemoh file with a BOM reads as without.
    let dir = tempfile::tempdir().unwrap();
    let tec = std::fs::read(data("nemoh/v2/Results/RadiationCoefficients.tec")).unwrap();
    let plain = dir.path().join("plain.tec");
    let marked = dir.path().join("marked.tec");
    std::fs::write(&plain, &tec).unwrap();
    std::fs::write(&marked, [b"\xef\xbb\xbf".as_slice(), &tec].concat()).unwrap();
    let a = read(&plain, &ReadOptions::default()).unwrap().database;
    let b = read(&marked, &ReadOptions::default()).unwrap().database;
    assert_eq!((a.omega, a.added_mass, a.damping), (b.omega, b.added_mass, b.damping));
}

/// A file of zeros named `.nc` is a data error (the extension named the format; the content
/// is wrong), not an unrecognised format.
#[test]
fn zeros_named_nc_are_a_data_error() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("zeros.nc");
    std::fs::write(&path, vec![0u8; 10_000]).unwrap();
    let err = read(&path, &ReadOptions::default()).unwrap_err();
    assert!(!matches!(err.kind, ReadErrorKind::UnknownFormat(_)), "{err}");
    assert_eq!(
        err.to_string(),
        format!(
            "{}: invalid NetCDF file: no `CDF` or HDF5 signature (not a NetCDF file)",
            path.display()
        )
    );
}

#[test]
fn a_database_without_frequency_samples_is_an_error() {
    let dir = tempfile::tempdir().unwrap();
    let json = dir.path().join("empty.json");
    std::fs::write(
        &json,
        r#"{"schema": "fdi-hydro-db", "schema_version": 1, "omega": [],
            "added_mass": [[[]]], "damping": [[[]]]}"#,
    )
    .unwrap();
    let tec = dir.path().join("RadiationCoefficients.tec");
    let mut text = String::from(" VARIABLES=\"w (rad/s)\"\n\"A   1   1\" \"B   1   1\"\n");
    text.push_str("Zone t=\"Motion of body    1 in DoF   1\",I=     0,F=POINT\n");
    std::fs::write(&tec, text).unwrap();
    let limits = dir.path().join("limits.1");
    std::fs::write(&limits, " -1.0 3 3 2.0\n 0.0 3 3 1.0\n").unwrap();
    for path in [json, tec, limits] {
        let err = read(&path, &ReadOptions::default()).unwrap_err();
        assert_eq!(
            err.to_string(),
            format!(
                "{}: no frequency samples (added mass and damping at a finite frequency)",
                path.display()
            ),
            "{}",
            path.display()
        );
    }
}

#[test]
fn the_files_read_beside_the_input_are_named() {
    let opts = ReadOptions::default();
    let nemoh = read(&data("nemoh/v3/results/RadiationCoefficients.tec"), &opts).unwrap();
    assert_eq!(nemoh.companions, [data("nemoh/v3/Nemoh.cal")]);
    let v2 = read(&data("nemoh/v2/Results/RadiationCoefficients.tec"), &opts).unwrap();
    assert_eq!(v2.companions, [data("nemoh/v2/Results/IRF.tec"), data("nemoh/v2/Nemoh.cal")]);
    let wamit = read(&data("wamit/twobody.1"), &opts).unwrap();
    assert_eq!(wamit.companions, [data("wamit/twobody.out")]);
    let csv = read(&data("csv/heave-pitch.csv"), &opts).unwrap();
    assert!(csv.companions.is_empty());
}
