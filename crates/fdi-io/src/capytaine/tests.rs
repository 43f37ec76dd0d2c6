//! Tests of the Capytaine NetCDF reader: synthetic NetCDF-3 files written by a small encoder
//! below (every layout quirk, known values), the project's Capytaine fixtures, the real sphere
//! file of the shared data when present, and malformed input.

// The reader copies numbers bit for bit from the file, so exact equality is the property checked.
#![allow(clippy::float_cmp)]

use std::path::{Path, PathBuf};

use super::*;

// ---------------------------------------------------------------------------------------------
// A minimal NetCDF-3 (CDF-2, 64-bit offset) encoder, written from the NetCDF classic format
// specification, so that tests control every byte of the layout.
// ---------------------------------------------------------------------------------------------

#[derive(Clone)]
enum Data {
    F64(Vec<f64>),
    F32(Vec<f32>),
    I32(Vec<i32>),
    Chars(Vec<u8>),
}

impl Data {
    fn type_code(&self) -> u32 {
        match self {
            Data::Chars(_) => 2,
            Data::I32(_) => 4,
            Data::F32(_) => 5,
            Data::F64(_) => 6,
        }
    }

    fn bytes(&self) -> Vec<u8> {
        match self {
            Data::F64(v) => v.iter().flat_map(|x| x.to_be_bytes()).collect(),
            Data::F32(v) => v.iter().flat_map(|x| x.to_be_bytes()).collect(),
            Data::I32(v) => v.iter().flat_map(|x| x.to_be_bytes()).collect(),
            Data::Chars(v) => v.clone(),
        }
    }
}

#[derive(Default)]
struct Nc3 {
    dims: Vec<(String, usize)>,
    vars: Vec<(String, Vec<usize>, Data)>,
    attrs: Vec<(String, String)>,
}

fn push_name(out: &mut Vec<u8>, name: &str) {
    out.extend_from_slice(&(name.len() as u32).to_be_bytes());
    out.extend_from_slice(name.as_bytes());
    pad4(out);
}

fn pad4(out: &mut Vec<u8>) {
    while !out.len().is_multiple_of(4) {
        out.push(0);
    }
}

impl Nc3 {
    fn dim(&mut self, name: &str, size: usize) {
        if !self.dims.iter().any(|(n, _)| n == name) {
            self.dims.push((name.to_string(), size));
        }
    }

    fn var(&mut self, name: &str, dims: &[&str], data: Data) {
        let ids = dims
            .iter()
            .map(|d| self.dims.iter().position(|(n, _)| n == d).expect("dimension declared"))
            .collect();
        self.vars.push((name.to_string(), ids, data));
    }

    /// A char-array label variable along `dim`, as xarray writes string coordinates.
    fn labels(&mut self, dim: &str, labels: &[&str]) {
        let len = labels.iter().map(|l| l.len()).max().unwrap_or(1).max(1);
        let sdim = format!("string{len}");
        self.dim(dim, labels.len());
        self.dim(&sdim, len);
        let mut chars = Vec::new();
        for l in labels {
            chars.extend_from_slice(l.as_bytes());
            chars.resize(chars.len() + len - l.len(), 0);
        }
        self.var(dim, &[dim, &sdim], Data::Chars(chars));
    }

    fn to_bytes(&self) -> Vec<u8> {
        let mut h = Vec::new();
        h.extend_from_slice(b"CDF\x02");
        h.extend_from_slice(&0u32.to_be_bytes());
        h.extend_from_slice(&10u32.to_be_bytes());
        h.extend_from_slice(&(self.dims.len() as u32).to_be_bytes());
        for (name, size) in &self.dims {
            push_name(&mut h, name);
            h.extend_from_slice(&(*size as u32).to_be_bytes());
        }
        if self.attrs.is_empty() {
            h.extend_from_slice(&[0; 8]);
        } else {
            h.extend_from_slice(&12u32.to_be_bytes());
            h.extend_from_slice(&(self.attrs.len() as u32).to_be_bytes());
            for (name, value) in &self.attrs {
                push_name(&mut h, name);
                h.extend_from_slice(&2u32.to_be_bytes());
                push_name(&mut h, value);
            }
        }
        h.extend_from_slice(&11u32.to_be_bytes());
        h.extend_from_slice(&(self.vars.len() as u32).to_be_bytes());
        let mut begin_pos = Vec::new();
        let mut payloads = Vec::new();
        for (name, ids, data) in &self.vars {
            push_name(&mut h, name);
            h.extend_from_slice(&(ids.len() as u32).to_be_bytes());
            for id in ids {
                h.extend_from_slice(&(*id as u32).to_be_bytes());
            }
            h.extend_from_slice(&[0; 8]);
            h.extend_from_slice(&data.type_code().to_be_bytes());
            let mut payload = data.bytes();
            pad4(&mut payload);
            h.extend_from_slice(&(payload.len() as u32).to_be_bytes());
            begin_pos.push(h.len());
            h.extend_from_slice(&0u64.to_be_bytes());
            payloads.push(payload);
        }
        for (pos, payload) in begin_pos.into_iter().zip(payloads) {
            let begin = h.len() as u64;
            h[pos..pos + 8].copy_from_slice(&begin.to_be_bytes());
            h.extend_from_slice(&payload);
        }
        h
    }
}

// ---------------------------------------------------------------------------------------------
// Capytaine-like datasets with known values.
// ---------------------------------------------------------------------------------------------

/// Known added mass for force DOF label index `i`, motion DOF label index `k` at ω.
fn a_known(i: usize, k: usize, w: f64) -> f64 {
    let limit = if w == 0.0 {
        0.25
    } else if w.is_infinite() {
        0.5
    } else {
        w
    };
    1000.0 * (i + 1) as f64 + 100.0 * (k + 1) as f64 + limit
}

fn b_known(i: usize, k: usize, w: f64) -> f64 {
    if w.is_finite() && w > 0.0 { 10.0 * (i + 1) as f64 + (k + 1) as f64 + 0.001 * w } else { 0.0 }
}

const SIX: [&str; 6] = ["Surge", "Sway", "Heave", "Roll", "Pitch", "Yaw"];

struct Spec {
    /// Values of the main frequency coordinate (ω unless `freq_dim` says otherwise).
    axis: Vec<f64>,
    freq_dim: &'static str,
    /// Also write an `omega` variable along a non-omega axis.
    omega_var: bool,
    rad: Vec<String>,
    inf: Vec<String>,
    /// Order of (frequency, radiating, influenced) in the variables.
    order: [usize; 3],
    /// Entries (frequency entry, radiating index, influenced index) set to NaN.
    nan: Vec<(usize, usize, usize)>,
    damping: bool,
    dtype: &'static str,
    wave_directions: usize,
    scalars: Vec<(&'static str, f64)>,
    attrs: Vec<(String, String)>,
}

impl Spec {
    fn new(omega: &[f64]) -> Self {
        Spec {
            axis: omega.to_vec(),
            freq_dim: "omega",
            omega_var: true,
            rad: SIX.iter().map(|s| s.to_string()).collect(),
            inf: SIX.iter().map(|s| s.to_string()).collect(),
            order: [0, 1, 2],
            nan: Vec::new(),
            damping: true,
            dtype: "f64",
            wave_directions: 0,
            scalars: vec![
                ("rho", 1025.0),
                ("g", 9.81),
                ("water_depth", f64::INFINITY),
                ("forward_speed", 0.0),
            ],
            attrs: vec![("capytaine_version".into(), "test".into())],
        }
    }

    fn omega(&self) -> Vec<f64> {
        let two_pi = 2.0 * std::f64::consts::PI;
        self.axis.iter().map(|&x| if self.freq_dim == "period" { two_pi / x } else { x }).collect()
    }

    /// Label index (in `SIX`-like label space of the union) of a label, for the known values.
    fn label_idx(label: &str) -> usize {
        let dof = label.rsplit_once("__").map_or(label, |(_, d)| d);
        let body = label
            .rsplit_once("__")
            .map_or(0, |(b, _)| if b.ends_with('2') || b == "other" { 1 } else { 0 });
        6 * body + SIX.iter().position(|s| *s == dof).unwrap_or(0)
    }

    fn bytes(&self) -> Vec<u8> {
        let mut nc = Nc3 { attrs: self.attrs.clone(), ..Nc3::default() };
        let n_f = self.axis.len();
        nc.dim(self.freq_dim, n_f);
        let rad: Vec<&str> = self.rad.iter().map(String::as_str).collect();
        let inf: Vec<&str> = self.inf.iter().map(String::as_str).collect();
        nc.labels("radiating_dof", &rad);
        nc.labels("influenced_dof", &inf);
        let mut names = vec![self.freq_dim, "radiating_dof", "influenced_dof"];
        let mut sizes = vec![n_f, rad.len(), inf.len()];
        names = self.order.iter().map(|&a| names[a]).collect();
        sizes = self.order.iter().map(|&a| sizes[a]).collect();
        if self.wave_directions > 0 {
            nc.dim("wave_direction", self.wave_directions);
            names.insert(1, "wave_direction");
            sizes.insert(1, self.wave_directions);
        }
        let omega = self.omega();
        let mut am = Vec::new();
        let mut bd = Vec::new();
        let total: usize = sizes.iter().product();
        for flat in 0..total {
            // Decode the C-order multi-index.
            let mut rem = flat;
            let mut idx = vec![0; sizes.len()];
            for a in (0..sizes.len()).rev() {
                idx[a] = rem % sizes[a];
                rem /= sizes[a];
            }
            let get = |n: &str| idx[names.iter().position(|x| *x == n).unwrap()];
            let (f, r, i) = (get(self.freq_dim), get("radiating_dof"), get("influenced_dof"));
            let (li, lk) = (Self::label_idx(inf[i]), Self::label_idx(rad[r]));
            let nan = self.nan.contains(&(f, r, i));
            am.push(if nan { f64::NAN } else { a_known(li, lk, omega[f]) });
            bd.push(if nan { f64::NAN } else { b_known(li, lk, omega[f]) });
        }
        let data = |v: Vec<f64>| match self.dtype {
            "f32" => Data::F32(v.iter().map(|&x| x as f32).collect()),
            "i32" => Data::I32(v.iter().map(|&x| x as i32).collect()),
            _ => Data::F64(v),
        };
        nc.var("added_mass", &names, data(am));
        if self.damping {
            nc.var("radiation_damping", &names, data(bd));
        }
        nc.var(self.freq_dim, &[self.freq_dim], Data::F64(self.axis.clone()));
        if self.freq_dim != "omega" && self.omega_var {
            nc.var("omega", &[self.freq_dim], Data::F64(omega));
        }
        for (name, v) in &self.scalars {
            nc.var(name, &[], Data::F64(vec![*v]));
        }
        nc.to_bytes()
    }
}

fn label_strings(labels: &[&str]) -> Vec<String> {
    labels.iter().map(|s| s.to_string()).collect()
}

/// Checks every coupling of `db` against the known values.
fn check_known(db: &HydroDatabase) {
    let n = db.n_dofs();
    for i in 0..n {
        for k in 0..n {
            if !db.coupling_has_data(i, k) {
                continue;
            }
            let (li, lk) = (Spec::label_idx(&db.dof_labels[i]), Spec::label_idx(&db.dof_labels[k]));
            for (f, &w) in db.omega.iter().enumerate() {
                assert_eq!(db.added_mass.get(i, k, f), a_known(li, lk, w), "A({i},{k}) at {w}");
                assert_eq!(db.damping.get(i, k, f), b_known(li, lk, w), "B({i},{k}) at {w}");
            }
            if let Some(a) = &db.a_inf {
                assert_eq!(a.get(i, k), a_known(li, lk, f64::INFINITY));
            }
            if let Some(a) = &db.a_zero {
                assert_eq!(a.get(i, k), a_known(li, lk, 0.0));
            }
        }
    }
}

fn err_kind(bytes: &[u8]) -> ReadErrorKind {
    parse(bytes).expect_err("the input must be rejected").kind
}

// ---------------------------------------------------------------------------------------------
// Layouts.
// ---------------------------------------------------------------------------------------------

#[test]
fn reads_known_values_in_every_dimension_order() {
    let orders = [[0, 1, 2], [0, 2, 1], [1, 0, 2], [1, 2, 0], [2, 0, 1], [2, 1, 0]];
    for order in orders {
        let mut spec = Spec::new(&[0.5, 1.0, 2.0]);
        spec.order = order;
        let db = parse(&spec.bytes()).unwrap();
        assert_eq!(db.omega, vec![0.5, 1.0, 2.0]);
        assert_eq!(db.n_dofs(), 6);
        assert_eq!(db.dof_labels, label_strings(&SIX));
        assert!(db.has_data.iter().all(|&h| h), "order {order:?}");
        // Force DOF Heave (i = 2), motion DOF Pitch (k = 4): 1000·3 + 100·5 + ω.
        assert_eq!(db.added_mass.get(2, 4, 1), 3501.0);
        assert_eq!(db.damping.get(4, 2, 0), 53.0005);
        check_known(&db);
        assert!(db.warnings.is_empty(), "{:?}", db.warnings);
        assert_eq!(db.rho, 1025.0);
        assert_eq!(db.g, 9.81);
        assert_eq!(db.depth, None);
        assert_eq!(db.source.format, Format::Capytaine);
        assert!(
            db.source.metadata.contains(&("netcdf_format".into(), "NetCDF-3 64-bit offset".into()))
        );
        assert!(db.source.metadata.contains(&("capytaine_version".into(), "test".into())));
    }
}

#[test]
fn omega_zero_and_infinity_become_the_limits_and_frequencies_are_sorted() {
    let spec = Spec::new(&[2.0, f64::INFINITY, 0.0, 0.5, 1.0]);
    let db = parse(&spec.bytes()).unwrap();
    assert_eq!(db.omega, vec![0.5, 1.0, 2.0]);
    let a_inf = db.a_inf.as_ref().expect("omega = inf present");
    let a_zero = db.a_zero.as_ref().expect("omega = 0 present");
    assert_eq!(a_inf.get(2, 2), 3300.5);
    assert_eq!(a_zero.get(0, 4), 1500.25);
    check_known(&db);
}

#[test]
fn no_limits_give_none() {
    let db = parse(&Spec::new(&[0.5, 1.0]).bytes()).unwrap();
    assert_eq!(db.a_inf, None);
    assert_eq!(db.a_zero, None);
}

#[test]
fn period_axis_uses_the_omega_variable_and_sorts_ascending() {
    let mut spec = Spec::new(&[2.0, 4.0, 8.0]);
    spec.freq_dim = "period";
    let db = parse(&spec.bytes()).unwrap();
    let two_pi = 2.0 * std::f64::consts::PI;
    assert_eq!(db.omega, vec![two_pi / 8.0, two_pi / 4.0, two_pi / 2.0]);
    check_known(&db);
    assert!(db.source.metadata.contains(&("frequency_dimension".into(), "period".into())));
}

#[test]
fn period_axis_without_omega_variable_is_converted() {
    let mut spec = Spec::new(&[2.0, 4.0]);
    spec.freq_dim = "period";
    spec.omega_var = false;
    let db = parse(&spec.bytes()).unwrap();
    let two_pi = 2.0 * std::f64::consts::PI;
    assert_eq!(db.omega, vec![two_pi / 4.0, two_pi / 2.0]);
}

#[test]
fn two_bodies_give_labels_bodies_and_twelve_dofs() {
    let labels: Vec<String> = ["ball", "other"]
        .iter()
        .flat_map(|b| SIX.iter().map(move |d| format!("{b}__{d}")))
        .collect();
    let mut spec = Spec::new(&[0.5, 1.0]);
    spec.rad = labels.clone();
    spec.inf = labels.clone();
    spec.order = [0, 2, 1];
    let db = parse(&spec.bytes()).unwrap();
    assert_eq!(db.n_dofs(), 12);
    assert_eq!(db.dof_labels, labels);
    assert_eq!(db.bodies, vec!["ball".to_string(), "other".to_string()]);
    // Force on other's Heave (i = 8) from ball's Surge (k = 0).
    assert_eq!(db.added_mass.get(8, 0, 0), 1000.0 * 9.0 + 100.0 + 0.5);
    check_known(&db);
}

#[test]
fn radiating_subset_fills_one_column() {
    // Only the surge radiation problem was solved: column k = Surge has data, nothing else.
    let mut spec = Spec::new(&[0.5, 1.0]);
    spec.rad = vec!["Surge".into()];
    let db = parse(&spec.bytes()).unwrap();
    assert_eq!(db.n_dofs(), 6);
    for i in 0..6 {
        for k in 0..6 {
            assert_eq!(db.coupling_has_data(i, k), k == 0, "({i},{k})");
        }
    }
    assert_eq!(db.added_mass.get(4, 0, 1), 5101.0);
    assert_eq!(db.added_mass.get(0, 4, 1), 0.0);
    check_known(&db);
}

#[test]
fn wave_direction_dimension_with_equal_values_is_ignored() {
    let mut spec = Spec::new(&[0.5, 1.0]);
    spec.wave_directions = 3;
    let db = parse(&spec.bytes()).unwrap();
    check_known(&db);
}

#[test]
fn finite_depth_and_speed_are_read() {
    let mut spec = Spec::new(&[0.5, 1.0]);
    spec.scalars =
        vec![("rho", 1000.0), ("g", 9.80665), ("water_depth", 50.0), ("forward_speed", 2.5)];
    let db = parse(&spec.bytes()).unwrap();
    assert_eq!(db.depth, Some(50.0));
    assert_eq!(db.rho, 1000.0);
    assert_eq!(db.g, 9.80665);
    assert_eq!(db.forward_speed, 2.5);
}

#[test]
fn missing_scalars_are_defaulted_with_named_warnings() {
    let mut spec = Spec::new(&[0.5]);
    spec.scalars.clear();
    let db = parse(&spec.bytes()).unwrap();
    assert_eq!(db.rho, 1000.0);
    assert_eq!(db.g, 9.81);
    let codes: Vec<&str> = db.warnings.iter().map(|w| w.code.as_str()).collect();
    assert_eq!(codes, vec!["missing-rho", "missing-g"]);
}

#[test]
fn single_precision_data_are_accepted() {
    let mut spec = Spec::new(&[0.5, 1.0]);
    spec.dtype = "f32";
    let db = parse(&spec.bytes()).unwrap();
    assert_eq!(db.added_mass.get(2, 2, 0), 3300.5);
}

// ---------------------------------------------------------------------------------------------
// NaN from failed solves.
// ---------------------------------------------------------------------------------------------

#[test]
fn nan_frequency_is_skipped_with_a_warning() {
    let mut spec = Spec::new(&[0.5, 1.0, 2.0]);
    // A failed radiation problem: heave motion at ω = 1.0, every influenced DOF.
    spec.nan = (0..6).map(|i| (1, 2, i)).collect();
    let db = parse(&spec.bytes()).unwrap();
    assert_eq!(db.omega, vec![0.5, 2.0]);
    check_known(&db);
    assert_eq!(db.warnings.len(), 1);
    assert_eq!(db.warnings[0].code, WarningCode::NanSkipped);
    assert_eq!(
        db.warnings[0].message,
        "omega = 1 rad/s skipped: 6 of 36 couplings are NaN (failed solve)"
    );
}

#[test]
fn coupling_nan_everywhere_has_no_data() {
    let mut spec = Spec::new(&[0.5, 1.0]);
    spec.nan = vec![(0, 5, 0), (1, 5, 0)];
    let db = parse(&spec.bytes()).unwrap();
    assert_eq!(db.omega, vec![0.5, 1.0]);
    assert!(!db.coupling_has_data(0, 5));
    assert_eq!(db.has_data.iter().filter(|&&h| h).count(), 35);
    assert_eq!(db.added_mass.coupling(0, 5), &[0.0, 0.0]);
    assert_eq!(db.warnings.len(), 1);
    assert_eq!(db.warnings[0].code, WarningCode::NanCoupling);
    assert!(
        db.warnings[0].message.starts_with("coupling 1-6 (force `Surge`, motion `Yaw`)"),
        "{}",
        db.warnings[0].message
    );
}

#[test]
fn nan_limit_is_dropped_with_a_warning() {
    let mut spec = Spec::new(&[0.5, f64::INFINITY]);
    spec.nan = vec![(1, 0, 0)];
    let db = parse(&spec.bytes()).unwrap();
    assert_eq!(db.a_inf, None);
    assert_eq!(db.warnings.len(), 1);
    assert_eq!(db.warnings[0].code, WarningCode::NanLimit);
}

#[test]
fn all_frequencies_nan_is_an_error() {
    let mut spec = Spec::new(&[0.5, 1.0]);
    spec.nan =
        (0..2).flat_map(|f| (0..6).flat_map(move |r| (0..6).map(move |i| (f, r, i)))).collect();
    assert_eq!(
        err_kind(&spec.bytes()),
        ReadErrorKind::Missing(
            "a coupling with a finite value: `added_mass` or `radiation_damping` is NaN at every one of \
             the 2 finite frequencies"
                .into()
        )
    );
    // NaN at every finite frequency, but not in the same couplings: nothing is left either.
    let mut spec = Spec::new(&[0.5, 1.0]);
    spec.nan = vec![(0, 0, 0), (1, 1, 1)];
    assert!(
        matches!(err_kind(&spec.bytes()), ReadErrorKind::Missing(m) if m.starts_with("a finite positive frequency"))
    );
}

// ---------------------------------------------------------------------------------------------
// Errors.
// ---------------------------------------------------------------------------------------------

#[test]
fn missing_damping_is_an_error() {
    let mut spec = Spec::new(&[0.5]);
    spec.damping = false;
    assert_eq!(
        err_kind(&spec.bytes()),
        ReadErrorKind::Missing("variable `radiation_damping`".into())
    );
}

#[test]
fn integer_data_are_rejected() {
    let mut spec = Spec::new(&[0.5]);
    spec.dtype = "i32";
    assert_eq!(
        err_kind(&spec.bytes()),
        ReadErrorKind::Invalid {
            what: "type of variable `added_mass`".into(),
            detail: "expected float or double, found Int".into()
        }
    );
}

#[test]
fn no_added_mass_is_an_error() {
    let mut nc = Nc3::default();
    nc.dim("omega", 2);
    nc.var("omega", &["omega"], Data::F64(vec![1.0, 2.0]));
    assert_eq!(
        err_kind(&nc.to_bytes()),
        ReadErrorKind::Missing("variable `added_mass` (no radiation results in this file?)".into())
    );
}

#[test]
fn unexpected_shape_is_an_error() {
    // added_mass over (omega, radiating_dof) only.
    let mut nc = Nc3::default();
    nc.dim("omega", 2);
    nc.labels("radiating_dof", &["Heave"]);
    nc.var("added_mass", &["omega", "radiating_dof"], Data::F64(vec![1.0, 2.0]));
    nc.var("radiation_damping", &["omega", "radiating_dof"], Data::F64(vec![1.0, 2.0]));
    assert_eq!(
        err_kind(&nc.to_bytes()),
        ReadErrorKind::Missing("dimension `influenced_dof` of `added_mass`".into())
    );
    // No frequency dimension.
    let mut nc = Nc3::default();
    nc.labels("radiating_dof", &["Heave"]);
    nc.labels("influenced_dof", &["Heave"]);
    nc.dim("time", 2);
    nc.var("added_mass", &["time", "radiating_dof", "influenced_dof"], Data::F64(vec![1.0, 2.0]));
    nc.var(
        "radiation_damping",
        &["time", "radiating_dof", "influenced_dof"],
        Data::F64(vec![1.0, 2.0]),
    );
    let ReadErrorKind::Missing(m) = err_kind(&nc.to_bytes()) else { panic!("expected Missing") };
    assert!(m.starts_with("a frequency dimension"), "{m}");
    assert!(m.ends_with("found [\"time\", \"radiating_dof\", \"influenced_dof\"]"), "{m}");
}

#[test]
fn damping_with_other_dimensions_is_an_error() {
    let mut nc = Nc3::default();
    nc.dim("omega", 1);
    nc.labels("radiating_dof", &["Heave"]);
    nc.labels("influenced_dof", &["Heave"]);
    nc.var("added_mass", &["omega", "radiating_dof", "influenced_dof"], Data::F64(vec![1.0]));
    nc.var("radiation_damping", &["omega", "radiating_dof"], Data::F64(vec![1.0]));
    nc.var("omega", &["omega"], Data::F64(vec![1.0]));
    assert_eq!(
        err_kind(&nc.to_bytes()),
        ReadErrorKind::Invalid {
            what: "variable `radiation_damping`".into(),
            detail: "expected a dimension `influenced_dof`, found [\"omega\", \"radiating_dof\"]"
                .into()
        }
    );
}

#[test]
fn several_water_depths_are_unsupported() {
    let mut nc = Nc3::default();
    nc.dim("omega", 1);
    nc.dim("water_depth", 2);
    nc.labels("radiating_dof", &["Heave"]);
    nc.labels("influenced_dof", &["Heave"]);
    let dims = ["water_depth", "omega", "radiating_dof", "influenced_dof"];
    nc.var("added_mass", &dims, Data::F64(vec![1.0, 2.0]));
    nc.var("radiation_damping", &dims, Data::F64(vec![1.0, 2.0]));
    nc.var("omega", &["omega"], Data::F64(vec![1.0]));
    assert_eq!(
        err_kind(&nc.to_bytes()),
        ReadErrorKind::Unsupported(
            "`added_mass` varies along `water_depth` (2 values); select one case before exporting"
                .into()
        )
    );
}

#[test]
fn negative_and_nan_frequencies_are_errors() {
    assert_eq!(
        err_kind(&Spec::new(&[0.5, -1.0]).bytes()),
        ReadErrorKind::Invalid {
            what: "omega".into(),
            detail: "entry 2 is negative (-1 rad/s)".into()
        }
    );
    assert!(matches!(
        err_kind(&Spec::new(&[f64::NAN, 1.0]).bytes()),
        ReadErrorKind::NonFinite { .. }
    ));
}

#[test]
fn duplicate_labels_and_frequencies() {
    let mut spec = Spec::new(&[0.5]);
    spec.inf = vec!["Heave".into(), "Heave".into()];
    assert_eq!(
        err_kind(&spec.bytes()),
        ReadErrorKind::Inconsistent("DOF label `Heave` appears twice in `influenced_dof`".into())
    );
    // The same frequency twice with the same values: kept once, with a warning.
    let db = parse(&Spec::new(&[0.5, 1.0, 0.5]).bytes()).unwrap();
    assert_eq!(db.omega, vec![0.5, 1.0]);
    assert_eq!(db.warnings[0].code, WarningCode::DuplicateFrequency);
}

#[test]
fn infinite_coefficient_is_an_error() {
    let mut nc = Nc3::default();
    nc.dim("omega", 1);
    nc.labels("radiating_dof", &["Heave"]);
    nc.labels("influenced_dof", &["Heave"]);
    let dims = ["omega", "radiating_dof", "influenced_dof"];
    nc.var("added_mass", &dims, Data::F64(vec![f64::INFINITY]));
    nc.var("radiation_damping", &dims, Data::F64(vec![1.0]));
    nc.var("omega", &["omega"], Data::F64(vec![1.0]));
    assert_eq!(
        err_kind(&nc.to_bytes()),
        ReadErrorKind::NonFinite {
            what: "added_mass at omega = 1 rad/s, force DOF `Heave`, motion DOF `Heave`".into(),
            value: "inf".into()
        }
    );
}

#[test]
fn not_netcdf_and_empty() {
    assert_eq!(err_kind(b""), ReadErrorKind::Empty);
    // Named (by extension or option) as NetCDF, the content is at fault: a data error, not an
    // unrecognised format.
    assert_eq!(
        err_kind(b"PER I J A B\n"),
        ReadErrorKind::Invalid {
            what: "NetCDF file".into(),
            detail: "no `CDF` or HDF5 signature (not a NetCDF file)".into()
        }
    );
    assert_eq!(err_kind(&[0u8; 4096]), err_kind(b"PER I J A B\n"));
    assert!(is_netcdf(b"CDF\x01rest"));
    assert!(!is_netcdf(b"CDF\x03"));
}

#[test]
fn read_attaches_the_path() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("bad.nc");
    std::fs::write(&path, b"CDF\x02\0\0").unwrap();
    let err = read(&path).unwrap_err();
    assert_eq!(err.path.as_deref(), Some(path.as_path()));
    assert!(
        err.to_string().starts_with(&format!("{}: invalid NetCDF file", path.display())),
        "{err}"
    );
    let missing = read(&dir.path().join("none.nc")).unwrap_err();
    assert!(matches!(missing.kind, ReadErrorKind::Io(_)));
    let good = dir.path().join("good.nc");
    std::fs::write(&good, Spec::new(&[1.0]).bytes()).unwrap();
    assert_eq!(read(&good).unwrap().source.path, Some(good.display().to_string()));
}

// ---------------------------------------------------------------------------------------------
// Malformed bytes: never a panic.
// ---------------------------------------------------------------------------------------------

#[test]
fn truncated_files_are_rejected() {
    let bytes = Spec::new(&[0.0, 0.5, 1.0, f64::INFINITY]).bytes();
    assert!(parse(&bytes).is_ok());
    for len in (0..bytes.len()).step_by(7).chain([4, 8, bytes.len() - 1]) {
        assert!(parse(&bytes[..len]).is_err(), "truncated at {len} of {}", bytes.len());
    }
}

#[test]
fn huge_declared_dimension_is_rejected() {
    // A dimension declared with 2^31 entries in a file of a few hundred bytes.
    let mut spec = Nc3::default();
    spec.dim("omega", 1 << 31);
    spec.labels("radiating_dof", &["Heave"]);
    spec.labels("influenced_dof", &["Heave"]);
    let dims = ["omega", "radiating_dof", "influenced_dof"];
    spec.var("added_mass", &dims, Data::F64(vec![1.0]));
    spec.var("radiation_damping", &dims, Data::F64(vec![1.0]));
    assert!(parse(&spec.to_bytes()).is_err());
}

mod mutation {
    use proptest::prelude::*;

    use super::*;

    fn seed() -> Vec<u8> {
        let mut spec = Spec::new(&[0.0, 0.5, 1.0, f64::INFINITY]);
        spec.rad = vec!["Surge".into(), "Heave".into()];
        spec.inf = vec!["Surge".into(), "Heave".into()];
        spec.bytes()
    }

    /// 256 cases by default; `FDI_FUZZ_CASES=N` runs a longer campaign.
    fn cases() -> u32 {
        std::env::var("FDI_FUZZ_CASES").ok().and_then(|v| v.parse().ok()).unwrap_or(256)
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(cases()))]

        #[test]
        fn byte_flips_never_panic(flips in prop::collection::vec((any::<prop::sample::Index>(), any::<u8>()), 1..6)) {
            let mut bytes = seed();
            for (at, v) in flips {
                let n = bytes.len();
                bytes[at.index(n)] = v;
            }
            // Either a database or an error; what matters is the absence of a panic.
            if let Ok(db) = parse(&bytes) {
                prop_assert_eq!(db.added_mass.values.len(), db.n_dofs() * db.n_dofs() * db.n_freqs());
                prop_assert!(db.omega.windows(2).all(|w| w[0] < w[1]));
            }
        }

        #[test]
        fn byte_flips_of_the_netcdf4_fixture_never_panic(
            flips in prop::collection::vec((any::<prop::sample::Index>(), any::<u8>()), 1..6),
        ) {
            let Some(path) = fixture("sphere_nc4.nc") else { return Ok(()) };
            let mut bytes = std::fs::read(path).unwrap();
            for (at, v) in flips {
                let n = bytes.len();
                bytes[at.index(n)] = v;
            }
            if let Ok(db) = parse(&bytes) {
                prop_assert_eq!(db.added_mass.values.len(), db.n_dofs() * db.n_dofs() * db.n_freqs());
            }
        }

        #[test]
        fn any_truncation_is_an_error(cut in any::<prop::sample::Index>()) {
            let bytes = seed();
            let cut = cut.index(bytes.len());
            prop_assert!(parse(&bytes[..cut]).is_err(), "truncated at {} of {}", cut, bytes.len());
        }
    }
}

// ---------------------------------------------------------------------------------------------
// Fixtures generated with Capytaine, and the real sphere file.
// ---------------------------------------------------------------------------------------------

fn fixture(name: &str) -> Option<PathBuf> {
    let p = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/capytaine").join(name);
    p.exists().then_some(p)
}

fn shared_data() -> Option<PathBuf> {
    let p = Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/../../../shared/data"));
    p.exists().then(|| p.to_path_buf())
}

fn rel_close(a: f64, b: f64, tol: f64) -> bool {
    (a - b).abs() <= tol * a.abs().max(b.abs()).max(1e-300) || (a - b).abs() < 1e-9
}

fn assert_same_database(a: &HydroDatabase, b: &HydroDatabase, tol: f64) {
    assert_eq!(a.dof_labels, b.dof_labels);
    assert_eq!(a.has_data, b.has_data);
    assert_eq!(a.omega.len(), b.omega.len());
    for (x, y) in a.omega.iter().zip(&b.omega) {
        assert!(rel_close(*x, *y, tol), "omega {x} vs {y}");
    }
    let scale = |c: &Coefficients| c.values.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    for (ca, cb) in [(&a.added_mass, &b.added_mass), (&a.damping, &b.damping)] {
        let s = scale(ca);
        for (x, y) in ca.values.iter().zip(&cb.values) {
            assert!((x - y).abs() <= tol * s.max(x.abs()), "{x} vs {y}");
        }
    }
    assert_eq!(a.a_inf.is_some(), b.a_inf.is_some());
    assert_eq!(a.rho, b.rho);
    assert_eq!(a.depth, b.depth);
}

// Golden values: crates/fdi-io/tests/data/capytaine/README.md (printed from the files by xarray,
// i.e. Capytaine's own numbers rounded to 9 decimals; i = influenced/force, k = radiating/motion).

/// `x` equals the golden value `g` to the 9 decimals the README gives.
fn golden(x: f64, g: f64) {
    assert!((x - g).abs() <= 1e-9, "{x} vs golden {g}");
}

#[test]
fn fixture_netcdf3_and_netcdf4_agree() {
    let (Some(p3), Some(p4)) = (fixture("sphere_nc3.nc"), fixture("sphere_nc4.nc")) else { return };
    let a = read(&p3).unwrap();
    let b = read(&p4).unwrap();
    assert!(
        a.source.metadata.iter().any(|(k, v)| k == "netcdf_format" && v.starts_with("NetCDF-3"))
    );
    assert!(
        b.source.metadata.iter().any(|(k, v)| k == "netcdf_format" && v.starts_with("NetCDF-4"))
    );
    // The README says bitwise identical; the acceptance criterion is 1e-6.
    assert_same_database(&a, &b, 1e-6);
    for db in [&a, &b] {
        assert_eq!(db.omega, vec![0.5, 1.0, 1.5, 2.0, 3.0]);
        assert_eq!(db.dof_labels, label_strings(&SIX));
        assert_eq!(db.rho, 1025.0);
        assert_eq!(db.depth, None);
        for (f, g) in [1792.763208823, 1779.734104552, 1595.114100193, 1328.337251599, 920.48502025]
            .into_iter()
            .enumerate()
        {
            golden(db.added_mass.get(2, 2, f), g);
        }
        golden(db.damping.get(2, 2, 0), 57.423138313);
        golden(db.damping.get(2, 2, 4), 1656.840300359);
        golden(db.added_mass.get(0, 0, 1), 1118.244019226);
        let (a_zero, a_inf) = (db.a_zero.as_ref().unwrap(), db.a_inf.as_ref().unwrap());
        golden(a_zero.get(2, 2), 1714.944026085);
        golden(a_inf.get(2, 2), 1033.330388728);
        golden(a_inf.get(0, 0), 602.419659481);
        // Force Surge / motion Pitch is Capytaine's (influenced Surge, radiating Pitch); the
        // transpose differs in the fourth digit, so a swapped index order fails here.
        golden(a_zero.get(0, 4), -12.731149002);
        golden(a_zero.get(4, 0), -12.716534218);
        golden(a_inf.get(0, 4), -8.372732717);
        golden(a_inf.get(4, 0), -8.363227743);
        assert!(db.warnings.is_empty(), "{:?}", db.warnings);
        check_physics(db, 1e-2);
    }
    // Heave added mass of a floating hemisphere at ω → ∞: half its displaced mass
    // (0.5·ρ·(2/3)πr³); the displaced mass of the fixture's mesh is in the file.
    let file = NcFile::open(&p3).unwrap();
    let disp_mass = file.read_variable_as_f64("disp_mass").unwrap().iter().copied().next().unwrap();
    let a33 = a.a_inf.as_ref().unwrap().get(2, 2);
    assert!(
        (a33 - 0.5 * disp_mass).abs() < 0.01 * a33,
        "A33(inf) = {a33}, displaced mass {disp_mass}"
    );
}

#[test]
fn fixture_two_bodies() {
    let Some(p) = fixture("two_bodies.nc") else { return };
    let db = read(&p).unwrap();
    assert_eq!(db.n_dofs(), 12);
    assert_eq!(db.bodies, vec!["sphere_1".to_string(), "cylinder_2".to_string()]);
    assert_eq!(db.dof_labels[0], "sphere_1__Surge");
    assert_eq!(db.dof_labels[8], "cylinder_2__Heave");
    assert_eq!(db.omega, vec![0.5, 1.0, 1.5, 2.0, 2.5]);
    assert!(db.has_data.iter().all(|&h| h));
    assert_eq!((db.a_inf.is_some(), db.a_zero.is_some()), (false, false));
    golden(db.added_mass.get(2, 2, 0), 1793.484601631);
    golden(db.added_mass.get(8, 8, 4), 798.466570583);
    // Force on the sphere's heave from the cylinder's heave, and the transpose.
    golden(db.added_mass.get(2, 8, 0), 162.022953968);
    golden(db.added_mass.get(8, 2, 0), 161.762323744);
    golden(db.added_mass.get(8, 2, 3), -137.92364897);
    golden(db.damping.get(2, 8, 4), -170.852493404);
    // Interaction terms of two coarse meshes are symmetric to a few percent only.
    check_physics(&db, 5e-2);
}

#[test]
fn fixture_finite_depth() {
    let Some(p) = fixture("finite_depth.nc") else { return };
    let db = read(&p).unwrap();
    assert_eq!(db.depth, Some(6.0));
    assert_eq!(db.omega, vec![0.5, 1.0, 1.5, 2.0, 3.0]);
    assert_eq!(db.a_zero, None);
    golden(db.added_mass.get(2, 2, 0), 1802.335441358);
    golden(db.damping.get(2, 2, 3), 1359.105532439);
    golden(db.a_inf.as_ref().unwrap().get(2, 2), 1027.283636185);
    check_physics(&db, 1e-2);
}

#[test]
fn fixture_with_nan() {
    let Some(p) = fixture("with_nan.nc") else { return };
    let db = read(&p).unwrap();
    assert_eq!(db.omega, vec![0.5, 1.0, 1.5, 2.0, 3.0]);
    assert_eq!(db.warnings.len(), 1, "{:?}", db.warnings);
    assert_eq!(db.warnings[0].code, WarningCode::NanSkipped);
    assert_eq!(
        db.warnings[0].message,
        "omega = 0.1 rad/s skipped: 36 of 36 couplings are NaN (failed solve)"
    );
    assert!(db.has_data.iter().all(|&h| h));
    assert!(db.added_mass.values.iter().chain(&db.damping.values).all(|v| v.is_finite()));
    // The frequencies left equal the finite-depth run (same body and depth).
    if let Some(q) = fixture("finite_depth.nc") {
        let other = read(&q).unwrap();
        assert_eq!(db.added_mass, other.added_mass);
        assert_eq!(db.damping, other.damping);
    }
}

#[test]
fn fixture_period_dimension() {
    let Some(p) = fixture("period_dim.nc") else { return };
    let db = read(&p).unwrap();
    assert!(db.source.metadata.contains(&("frequency_dimension".into(), "period".into())));
    // Periods inf and 0 in the file are ω = 0 and ω = ∞; ascending periods, descending ω.
    let two_pi = 2.0 * std::f64::consts::PI;
    assert_eq!(db.omega, vec![two_pi / 8.0, two_pi / 5.0, two_pi / 3.0, two_pi / 2.0]);
    golden(db.a_zero.as_ref().unwrap().get(2, 2), 1714.944026085);
    golden(db.a_inf.as_ref().unwrap().get(2, 2), 1033.330388728);
    for (f, g) in
        [1807.221078467, 1702.837839414, 1278.34354585, 888.222949131].into_iter().enumerate()
    {
        golden(db.added_mass.get(2, 2, f), g);
    }
    golden(db.damping.get(2, 2, 0), 202.066501818);
    check_physics(&db, 1e-2);
}

#[test]
fn fixture_barge_without_lid_is_read_with_its_wild_points() {
    let Some(p) = fixture("nolid_barge.nc") else { return };
    let db = read(&p).unwrap();
    assert_eq!(db.n_freqs(), 36);
    // Irregular frequency: negative heave damping at 1.56 rad/s is data, kept as read.
    let f = db.omega.iter().position(|&w| (w - 1.56).abs() < 1e-9).unwrap();
    assert!(db.damping.get(2, 2, f) < 0.0);
    assert!(db.warnings.is_empty());
}

/// Physical checks valid for any zero-speed Capytaine run: diagonal damping non-negative
/// (radiated power), added mass and damping symmetric (Timman–Newman).
fn check_physics(db: &HydroDatabase, sym_tol: f64) {
    let n = db.n_dofs();
    for i in 0..n {
        if !db.coupling_has_data(i, i) {
            continue;
        }
        let b = db.damping.coupling(i, i);
        let scale = b.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        assert!(
            b.iter().all(|&v| v >= -1e-6 * scale.max(1.0)),
            "negative damping in {}",
            db.dof_labels[i]
        );
    }
    for i in 0..n {
        for k in 0..i {
            if !(db.coupling_has_data(i, k) && db.coupling_has_data(k, i)) {
                continue;
            }
            for c in [&db.added_mass, &db.damping] {
                let scale = (0..n)
                    .map(|j| c.coupling(j, j).iter().fold(0.0f64, |m, v| m.max(v.abs())))
                    .fold(0.0, f64::max);
                let (x, y) = (c.coupling(i, k), c.coupling(k, i));
                for (a, b) in x.iter().zip(y) {
                    assert!(
                        (a - b).abs() <= sym_tol * a.abs().max(b.abs()) + 1e-3 * scale,
                        "asymmetric {i}-{k}: {a} vs {b}"
                    );
                }
            }
        }
    }
}

#[test]
fn real_sphere_file() {
    let Some(dir) = shared_data() else { return };
    let path = dir.join("capytaine-sphere/sphere_hydrodynamics.nc");
    if !path.exists() {
        return;
    }
    let db = read(&path).unwrap();
    assert_eq!(db.dof_labels, label_strings(&SIX));
    assert_eq!(db.bodies, vec!["floating_sphere".to_string()]);
    // 420 frequencies 0.02 ... 8.4 rad/s, the first three NaN (failed solves).
    assert_eq!(db.n_freqs(), 417);
    assert_eq!(db.omega[0], 0.08);
    assert!((db.omega[416] - 8.4).abs() < 1e-12);
    let skipped: Vec<&Warning> =
        db.warnings.iter().filter(|w| w.code == WarningCode::NanSkipped).collect();
    assert_eq!(skipped.len(), 3);
    assert_eq!(
        skipped[0].message,
        "omega = 0.02 rad/s skipped: 36 of 36 couplings are NaN (failed solve)"
    );
    assert_eq!(db.a_inf, None);
    assert_eq!(db.rho, 1000.0);
    assert_eq!(db.g, 9.81);
    assert_eq!(db.depth, Some(50.0));
    assert!(db.has_data.iter().all(|&h| h));
    check_physics(&db, 1e-2);
    // Sphere of radius 5 m (mass ρ·(2/3)πr³ = 261 364 kg in the file): heave added mass at high
    // frequency tends to the ω → ∞ limit 0.5·ρ·(2/3)πr³ = 130 900 kg.
    let r = 5.0f64;
    let limit = 0.5 * 1000.0 * (2.0 / 3.0) * std::f64::consts::PI * r.powi(3);
    let a33 = db.added_mass.get(2, 2, 416);
    assert!((a33 - limit).abs() < 0.01 * limit, "A33(8.4) = {a33}, limit {limit}");
    // Surge-pitch coupling from the rotation centre: symmetric and nonzero.
    assert!(db.added_mass.get(4, 0, 416) > 1e5);
}

#[test]
fn forward_speed_uses_the_encounter_frequency() {
    // Capytaine at U = 1 m/s, one heading: `encounter_omega(forward_speed, wave_direction, omega)`.
    let build = |with_encounter: bool, headings: usize| {
        let mut nc = Nc3::default();
        nc.dim("omega", 2);
        nc.labels("radiating_dof", &["Heave"]);
        nc.labels("influenced_dof", &["Heave"]);
        nc.dim("forward_speed", 1);
        nc.dim("wave_direction", headings);
        let dims = ["omega", "radiating_dof", "influenced_dof"];
        nc.var("added_mass", &dims, Data::F64(vec![10.0, 20.0]));
        nc.var("radiation_damping", &dims, Data::F64(vec![1.0, 2.0]));
        nc.var("omega", &["omega"], Data::F64(vec![0.5, 1.0]));
        nc.var("forward_speed", &["forward_speed"], Data::F64(vec![1.0]));
        if with_encounter {
            let values: Vec<f64> = (0..headings)
                .flat_map(|h| [0.474_515_8 + h as f64, 0.898_063_2 + h as f64])
                .collect();
            nc.var(
                "encounter_omega",
                &["forward_speed", "wave_direction", "omega"],
                Data::F64(values),
            );
        }
        nc.to_bytes()
    };
    let db = parse(&build(true, 1)).unwrap();
    assert_eq!(db.omega, vec![0.474_515_8, 0.898_063_2]);
    assert_eq!(db.forward_speed, 1.0);
    assert_eq!(db.added_mass.get(0, 0, 1), 20.0);
    assert!(db.source.metadata.contains(&("frequency".into(), "encounter".into())));
    let db = parse(&build(false, 1)).unwrap();
    assert_eq!(db.omega, vec![0.5, 1.0]);
    assert_eq!(db.warnings[0].code, WarningCode::WaveFrequencyAtSpeed);
    assert_eq!(
        err_kind(&build(true, 2)),
        ReadErrorKind::Unsupported(
            "`encounter_omega` varies along `wave_direction` (2 values); select one heading and speed before exporting"
                .into()
        )
    );
}

/// A small NetCDF-4 declaring 1.5 M frequencies of compressed zeros (432 MB per variable when
/// decoded) is rejected on its declared dimensions, before any data are read or decompressed.
/// See: "Hostile and degenerate input", NetCDF-4 decompression bomb.
#[test]
fn declared_dimensions_are_checked_before_reading_data() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/capytaine/bomb_nc4.nc");
    let mut bytes = std::fs::read(path).unwrap();
    assert!(bytes.len() < 100_000);
    // Padding makes the file large enough that the decoded size no longer looks impossible
    // for its size (the expansion check), as in the 2 MB file of the report.
    bytes.resize(bytes.len() + 2_000_000, 0);
    let started = std::time::Instant::now();
    let err = parse(&bytes).unwrap_err();
    assert_eq!(
        err.to_string(),
        "unsupported: 6 × 6 couplings × 1500000 frequencies exceed the limit of 16777216 values"
    );
    // Rejected from the header alone: nothing decompressed (a read of the data takes seconds).
    assert!(started.elapsed().as_secs_f64() < 5.0);
}
