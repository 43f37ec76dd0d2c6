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
        "RadiationCoefficients.tec: unrecognised format: a `.tec` file without a Tecplot `VARIABLES` line (Capytaine's \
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
