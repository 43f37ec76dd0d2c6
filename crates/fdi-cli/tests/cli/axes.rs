//! `--axes`: the data converted before the fit, so that every coupling, A∞ and state space is in
//! the axes asked, recorded in the model file, the table and the `.ss`; the outputs whose readers
//! need other axes refused (`--wamit`, `--bemio` with z-down) or kept in theirs (`--mss`).

use std::path::Path;

use serde_json::Value;

use crate::snapshots::{demo, fixtures};
use crate::{fdi, listing, stderr, stdout, tmp};

fn json(path: &Path) -> Value {
    serde_json::from_slice(&std::fs::read(path).expect("model file")).expect("JSON")
}

fn numbers(v: &Value) -> Vec<f64> {
    v.as_array().expect("array").iter().map(|x| x.as_f64().expect("number")).collect()
}

fn close(a: f64, b: f64) -> bool {
    (a - b).abs() <= 1e-9 * a.abs().max(b.abs()).max(1e-300)
}

/// Asserts that every coupling `(i, k)` of `converted` is that of `original` multiplied by
/// `t_i t_k` (A∞ and numerator; the denominator, the order and the R² unchanged); returns the
/// couplings (1-based) that changed sign.
fn assert_signs(original: &Value, converted: &Value, t: [f64; 6]) -> Vec<(usize, usize)> {
    let couplings = |m: &Value| m["couplings"].as_array().expect("couplings").clone();
    let (a, b) = (couplings(original), couplings(converted));
    assert_eq!(a.len(), b.len());
    assert!(a.len() >= 12, "{} couplings", a.len());
    let mut flipped = Vec::new();
    for (x, y) in a.iter().zip(&b) {
        let (i, k) = (x["i"].as_u64().unwrap() as usize, x["k"].as_u64().unwrap() as usize);
        assert_eq!((y["i"].as_u64(), y["k"].as_u64()), (Some(i as u64), Some(k as u64)));
        let s = t[(i - 1) % 6] * t[(k - 1) % 6];
        let what = format!("{i}-{k}");
        assert!(close(y["ainf"].as_f64().unwrap(), s * x["ainf"].as_f64().unwrap()), "A∞ {what}");
        let (nx, ny) = (numbers(&x["num"]), numbers(&y["num"]));
        assert_eq!(nx.len(), ny.len(), "{what}");
        assert!(nx.iter().zip(&ny).all(|(p, q)| close(*q, s * p)), "num {what}: {nx:?} {ny:?}");
        assert_eq!(numbers(&x["den"]), numbers(&y["den"]), "den {what}");
        assert_eq!(x["order"], y["order"], "{what}");
        assert_eq!(x["r2_a"], y["r2_a"], "{what}");
        if s < 0.0 {
            flipped.push((i, k));
        }
    }
    flipped
}

#[test]
fn z_down_multiplies_each_coupling_of_a_z_up_input_by_the_signs_of_its_dofs() {
    let dir = tmp();
    let d = dir.path();
    let demo = demo();
    let demo = demo.to_str().unwrap();
    let o = fdi(d, &["fit", demo, "-o", "in.json", "--hydrodyn", "in.ss"]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let first = stdout(&o).lines().next().unwrap().to_string();
    assert!(!first.contains(" axes (converted"), "{first}");
    let o = fdi(d, &["fit", demo, "--axes", "z-down", "-o", "zd.json", "--hydrodyn", "zd.ss"]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let first = stdout(&o).lines().next().unwrap().to_string();
    assert!(first.ends_with(", in z-down axes (converted: z_up_to_z_down)"), "{first}");

    let (input, z_down) = (json(&d.join("in.json")), json(&d.join("zd.json")));
    let flipped = assert_signs(&input, &z_down, [1.0, -1.0, -1.0, 1.0, -1.0, -1.0]);
    // y and z reverse with their rotations: surge-heave, sway-roll, surge-pitch and roll-yaw
    // change sign, the diagonals, heave-pitch and sway-yaw do not.
    for c in [(1, 3), (3, 1), (2, 4), (4, 2), (1, 5), (5, 1), (4, 6), (6, 4)] {
        assert!(flipped.contains(&c), "{c:?} in {flipped:?}");
    }
    for c in [(1, 1), (3, 3), (5, 5), (3, 5), (5, 3), (2, 6), (6, 2)] {
        assert!(!flipped.contains(&c), "{c:?} in {flipped:?}");
    }
    let c13 = |m: &Value| {
        m["couplings"].as_array().unwrap().iter().find(|c| c["i"] == 1 && c["k"] == 3).unwrap()["ainf"].as_f64().unwrap()
    };
    assert!(c13(&input).abs() > 1e3 && close(c13(&z_down), -c13(&input)));

    // Recorded in the model file: the axes, the conversion and the option.
    assert_eq!(input["axes"], "z-up");
    assert_eq!(input["source"].get("conversions"), None);
    assert_eq!(input["options"]["axes"], "input");
    assert_eq!(z_down["axes"], "z-down");
    assert_eq!(z_down["source"]["conversions"], serde_json::json!(["z_up_to_z_down"]));
    assert_eq!(z_down["options"]["axes"], "z-down");

    // And on line 1 of the `.ss`, the only free line; the other lines keep HydroDyn's layout.
    let (a, b) = (
        std::fs::read_to_string(d.join("in.ss")).unwrap(),
        std::fs::read_to_string(d.join("zd.ss")).unwrap(),
    );
    let title = |s: &str| s.lines().next().unwrap().to_string();
    let prefix = format!("fdi {} radiation state space of {demo} in ", env!("CARGO_PKG_VERSION"));
    assert!(title(&a).starts_with(&format!("{prefix}z-up axes; max stable dt: ")), "{}", title(&a));
    assert!(
        title(&b).starts_with(&format!("{prefix}z-down axes; max stable dt: ")),
        "{}",
        title(&b)
    );
    assert_eq!(a.lines().count(), b.lines().count());
    assert_eq!(a.lines().nth(1), b.lines().nth(1));
    assert_eq!(a.lines().nth(3), b.lines().nth(3));
}

#[test]
fn veres_to_z_up_is_the_rotation_about_z_composed_of_the_two_named_steps() {
    let dir = tmp();
    let d = dir.path();
    let re7 = fixtures("veres").join("v2-two-speeds.re7");
    let re7 = re7.to_str().unwrap();
    let o = fdi(d, &["fit", re7, "-o", "in.json"]);
    assert_eq!(o.status.code(), Some(3), "{}", stderr(&o));
    let o = fdi(d, &["fit", re7, "--axes", "z-up", "-o", "zu.json"]);
    assert_eq!(o.status.code(), Some(3), "{}", stderr(&o));
    assert!(
        stdout(&o)
            .lines()
            .next()
            .unwrap()
            .ends_with(", in z-up axes (converted: veres_to_fossen, z_up_to_z_down)"),
        "{}",
        stdout(&o)
    );
    let (input, z_up) = (json(&d.join("in.json")), json(&d.join("zu.json")));
    // π about y (VERES to Fossen) then π about x (Fossen to z-up): π about z.
    let flipped = assert_signs(&input, &z_up, [-1.0, -1.0, 1.0, -1.0, -1.0, 1.0]);
    for c in [(3, 5), (5, 3), (2, 6), (6, 2), (4, 6), (6, 4)] {
        assert!(flipped.contains(&c), "{c:?} in {flipped:?}");
    }
    for c in [(2, 4), (4, 2), (3, 3), (5, 5)] {
        assert!(!flipped.contains(&c), "{c:?} in {flipped:?}");
    }
    assert_eq!(input["axes"], "veres");
    assert_eq!(z_up["axes"], "z-up");
    assert_eq!(
        z_up["source"]["conversions"],
        serde_json::json!(["veres_to_fossen", "z_up_to_z_down"])
    );
}

#[test]
fn outputs_whose_readers_take_z_up_axes_refuse_z_down_data() {
    let dir = tmp();
    let d = dir.path();
    let demo = demo();
    let demo = demo.to_str().unwrap();
    for (flag, file, what) in [
        (
            "--wamit",
            "m.1",
            "a WAMIT .1, in WAMIT's z-up axes (HydroDyn reads it with the .ss in one frame)",
        ),
        ("--bemio", "m.h5", "a BEMIO .h5, in WEC-Sim's z-up axes"),
    ] {
        let o = fdi(d, &["fit", demo, "--axes", "z-down", "-o", "m.json", flag, file]);
        assert_eq!(o.status.code(), Some(2), "{flag}: {}", stderr(&o));
        assert_eq!(
            stderr(&o),
            format!(
                "error: {flag} writes {what}, but the data of {demo} are in z-down axes: use --axes z-up, or leave out {flag}\n"
            )
        );
        assert!(listing(d).is_empty(), "{:?}", listing(d));
    }
    // A word that names no axes is refused by the parser.
    let o = fdi(d, &["fit", demo, "--axes", "fossen"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("[possible values: input, z-down, z-up]"), "{}", stderr(&o));
}

#[test]
fn data_of_unknown_axes_cannot_be_converted() {
    // fdi's CSV layout records no axes: a data error naming the file, nothing written.
    let dir = tmp();
    let d = dir.path();
    std::fs::copy(fixtures("csv").join("heave-pitch.csv"), d.join("db.csv")).unwrap();
    for command in [
        vec!["fit", "db.csv", "--axes", "z-down", "-o", "m.json"],
        vec!["convert", "db.csv", "--axes", "z-up", "-o", "db.json"],
    ] {
        let o = fdi(d, &command);
        assert_eq!(o.status.code(), Some(1), "{command:?}: {}", stderr(&o));
        let to = command[3];
        assert_eq!(
            stderr(&o),
            format!(
                "error: db.csv: the axes of these csv data are not recorded, so they cannot be converted to {to} axes (--axes {to}): leave out --axes, or write the data in the axes wanted\n"
            )
        );
        assert_eq!(listing(d), ["db.csv"]);
    }
    // Without a conversion the CSV fits as before.
    let o = fdi(d, &["fit", "db.csv", "--axes", "input"]);
    assert!(matches!(o.status.code(), Some(0 | 3)), "{}", stderr(&o));
}

#[test]
fn the_mss_file_stays_in_mss_axes_whatever_the_fit_is_in() {
    // VERES data fitted in z-up axes give the `.mat` of the VERES data fitted as they are: both
    // in z-down axes, and the run says so.
    let dir = tmp();
    let d = dir.path();
    let re7 = fixtures("veres").join("v2-two-speeds.re7");
    let re7 = re7.to_str().unwrap();
    let o = fdi(d, &["fit", re7, "--axes", "z-up", "--mss", "up.mat"]);
    assert_eq!(o.status.code(), Some(3), "{}", stderr(&o));
    assert!(
        stdout(&o).contains(
            "note: up.mat is in MSS's z-down axes (MSS needs them); the other outputs are in z-up axes (--axes z-up)\n"
        ),
        "{}",
        stdout(&o)
    );
    let o = fdi(d, &["fit", re7, "--mss", "in.mat"]);
    assert_eq!(o.status.code(), Some(3), "{}", stderr(&o));
    assert!(!stdout(&o).contains("z-down axes"), "{}", stdout(&o));
    let (a, b) =
        (std::fs::read(d.join("up.mat")).unwrap(), std::fs::read(d.join("in.mat")).unwrap());
    // The 116-byte text header carries the time of writing; the data follow it.
    assert_eq!(a.len(), b.len());
    assert!(a[128..] == b[128..], "the .mat files differ beyond the header");

    // Fitted in z-down axes, the data need no further conversion: the same `.mat` as from the
    // z-up data converted by the writer.
    let demo = demo();
    let demo = demo.to_str().unwrap();
    let o = fdi(d, &["fit", demo, "--axes", "z-down", "--mss", "zd.mat"]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert!(!stdout(&o).contains("MSS's z-down axes"), "{}", stdout(&o));
    let o = fdi(d, &["fit", demo, "--mss", "zu.mat"]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let (a, b) =
        (std::fs::read(d.join("zd.mat")).unwrap(), std::fs::read(d.join("zu.mat")).unwrap());
    assert_eq!(a.len(), b.len());
    assert!(a[128..] == b[128..], "the .mat files differ beyond the header");
}

#[test]
fn convert_writes_the_database_in_the_axes_asked() {
    let dir = tmp();
    let d = dir.path();
    let demo = demo();
    let demo = demo.to_str().unwrap();
    let o = fdi(d, &["convert", demo, "-o", "in.json"]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let o = fdi(d, &["convert", demo, "--axes", "z-down", "-o", "zd.json"]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert!(
        stderr(&o).trim_end().ends_with(", in z-down axes (converted: z_up_to_z_down)"),
        "{}",
        stderr(&o)
    );
    let (a, b) = (json(&d.join("in.json")), json(&d.join("zd.json")));
    assert_eq!(b["source"]["metadata"]["conversion"], "z_up_to_z_down");
    let at = |db: &Value, i: usize, k: usize| db["a_inf"][i][k].as_f64().unwrap();
    assert!(at(&a, 0, 2).abs() > 0.0);
    assert!(close(at(&b, 0, 2), -at(&a, 0, 2)));
    assert!(close(at(&b, 2, 4), at(&a, 2, 4)));
    assert!(close(at(&b, 4, 4), at(&a, 4, 4)));
    // The converted database fitted as it is: already in z-down axes.
    let o = fdi(d, &["fit", "zd.json", "--couplings", "3-3", "-o", "m.json"]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert_eq!(json(&d.join("m.json"))["axes"], "z-down");
}

#[test]
fn the_bemio_file_names_the_axes_of_its_data() {
    // VERES data turned into WEC-Sim's z-up axes, and as they are.
    let dir = tmp();
    let d = dir.path();
    let re7 = fixtures("veres").join("v2-two-speeds.re7");
    let re7 = re7.to_str().unwrap();
    for (flags, axes) in [
        (&["--axes", "z-up"][..], "z-up: x forward, y to port, z up (WAMIT, Capytaine, Nemoh)"),
        (&[][..], "VERES: x to the stern, y to starboard, z up"),
    ] {
        let mut args = vec!["fit", re7, "--bemio", "m.h5"];
        args.extend_from_slice(flags);
        let o = fdi(d, &args);
        assert_eq!(o.status.code(), Some(3), "{}", stderr(&o));
        let bytes = std::fs::read(d.join("m.h5")).unwrap();
        let file = hdf5_reader::Hdf5File::from_bytes(&bytes).unwrap();
        let got = file.dataset("bem_data/axes").unwrap().read_string().unwrap();
        assert_eq!(got, axes, "{flags:?}");
    }
}
