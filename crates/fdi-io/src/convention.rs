//! Explicit conversions between axis and index conventions. No reader applies any of them: a
//! database keeps the producing code's conventions until one of these functions is called, and
//! each call is recorded in [`Source::metadata`](crate::Source::metadata) under `conversion`.
//!
//! - [`z_up_to_z_down`]: WAMIT, Capytaine and Nemoh axes (x forward, z up) to Fossen's
//!   (x forward, y starboard, z down), as MSS does with `[1 −1 −1 1 −1 −1]`.
//! - [`veres_to_fossen`]: ShipX/VERES axes to Fossen's, `[−1 1 −1 −1 1 −1]` (MSS
//!   `read_veres_ABC.m`); the reference point is not moved, see [`move_reference_point`].
//! - [`transpose_couplings`]: swaps the force and motion indices, for data written
//!   radiating-DOF-first (Capytaine's WAMIT export, a WEC-Sim-style Nemoh table).
//! - [`move_reference_point`]: re-expresses the matrices of one body about another point.
//! - [`axes`] and [`signs_to_z_down`]: which axes a database is in (its code's, followed through
//!   the conversions recorded), for writers that must convert (the MSS `.mat`).
//! - [`convert_axes`]: from whatever axes a database is in to the ones asked
//!   ([`AxesRequest`], `fdi fit --axes`), composing the conversions above (VERES to z-up is
//!   [`veres_to_fossen`] then [`z_up_to_z_down`], [`VERES_TO_Z_UP`]).
//!
//! A sign change `t` multiplies coupling `(i, k)` by `t_i t_k` (a change of the sign of DOF `i`
//! flips the force `i` and the motion `i`); it is its own inverse. It applies to the six
//! rigid-body DOFs of every body; generalised modes are left as they are, because their sign is
//! fixed by the user's mode shape.

use crate::database::{Coefficients, HydroDatabase};

/// Sign pattern from z-up axes (x forward, y port, z up) to z-down axes (x forward, y
/// starboard, z down): a rotation of π about x.
pub const Z_UP_TO_Z_DOWN: [f64; 6] = [1.0, -1.0, -1.0, 1.0, -1.0, -1.0];

/// Sign pattern from VERES axes to Fossen axes (MSS `read_veres_ABC.m`): a rotation of π about
/// y, since VERES has x towards the stern and z up.
pub const VERES_TO_FOSSEN: [f64; 6] = [-1.0, 1.0, -1.0, -1.0, 1.0, -1.0];

/// Sign pattern from VERES axes to z-up axes (x forward, y port, z up): a rotation of π about
/// z, which reverses x and y and keeps z (translations and rotations alike, a proper rotation
/// turning angular velocities as vectors). It is the composition of [`VERES_TO_FOSSEN`] (π about
/// y) and [`Z_UP_TO_Z_DOWN`] (π about x), element by element, which is how [`convert_axes`]
/// applies it.
pub const VERES_TO_Z_UP: [f64; 6] = [-1.0, -1.0, 1.0, -1.0, -1.0, 1.0];

/// Number of rigid-body DOFs: 6 per body listed in [`HydroDatabase::bodies`] (or `n_dofs / 6`
/// bodies when none is listed), at most `n_dofs`; the DOFs after them are generalised modes.
/// The sign changes apply to these DOFs, and their kinds (translations 1–3, rotations 4–6 of
/// each body) give the units of a coupling.
pub fn n_rigid_dofs(db: &HydroDatabase) -> usize {
    n_rigid(db)
}

fn n_rigid(db: &HydroDatabase) -> usize {
    let n_bodies = if db.bodies.is_empty() { db.n_dofs() / 6 } else { db.bodies.len() };
    (6 * n_bodies).min(db.n_dofs())
}

fn record(db: &mut HydroDatabase, what: String) {
    db.source.metadata.push(("conversion".into(), what));
}

/// Multiplies every coupling `(i, k)` of `A(ω)`, `B(ω)`, `A∞` and `A(0)` by `t_i t_k`, with
/// `t = signs` repeated for every body (generalised modes keep sign +1).
pub fn change_axis_signs(db: &mut HydroDatabase, signs: [f64; 6]) {
    flip(db, signs);
    record(db, format!("axis signs {signs:?}"));
}

fn flip(db: &mut HydroDatabase, signs: [f64; 6]) {
    let n = db.n_dofs();
    let rigid = n_rigid(db);
    let t = |d: usize| if d < rigid { signs[d % 6] } else { 1.0 };
    for i in 0..n {
        for k in 0..n {
            let s = t(i) * t(k);
            if s < 0.0 {
                db.added_mass.coupling_mut(i, k).iter_mut().for_each(|v| *v = -*v);
                db.damping.coupling_mut(i, k).iter_mut().for_each(|v| *v = -*v);
                for m in [db.a_inf.as_mut(), db.a_zero.as_mut()].into_iter().flatten() {
                    m.set(i, k, -m.get(i, k));
                }
            }
        }
    }
}

/// WAMIT/Capytaine/Nemoh axes (z up) to Fossen axes (z down): [`change_axis_signs`] with
/// [`Z_UP_TO_Z_DOWN`]. Applying it twice restores the data.
pub fn z_up_to_z_down(db: &mut HydroDatabase) {
    flip(db, Z_UP_TO_Z_DOWN);
    record(db, "z_up_to_z_down".into());
}

/// VERES axes to Fossen axes: [`change_axis_signs`] with [`VERES_TO_FOSSEN`]. The reference
/// point stays where VERES put it (the motion reference point `XMTN, ZMTN` of the `.re7`
/// speed line); MSS also moves it to midships, which is [`move_reference_point`] with the
/// offset of the VERES origin from the new one, in Fossen axes.
pub fn veres_to_fossen(db: &mut HydroDatabase) {
    flip(db, VERES_TO_FOSSEN);
    record(db, "veres_to_fossen".into());
}

/// The axes a database's data are in, as far as its provenance tells ([`axes`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[non_exhaustive]
pub enum Axes {
    /// x forward, y to port, z up (WAMIT, Capytaine, Nemoh).
    ZUp,
    /// x to the stern, y to starboard, z up (ShipX/VERES).
    Veres,
    /// x forward, y to starboard, z down (Fossen, MSS).
    ZDown,
}

impl Axes {
    /// The short name of the axes, as the model file's `axes` field and the `.ss` title write
    /// it: `z-up`, `veres` or `z-down`.
    pub fn name(self) -> &'static str {
        match self {
            Axes::ZUp => "z-up",
            Axes::Veres => "veres",
            Axes::ZDown => "z-down",
        }
    }

    /// How the axes are named in files fdi writes (the `axes` field of an MSS `.mat`).
    pub fn description(self) -> &'static str {
        match self {
            Axes::ZUp => "z-up: x forward, y to port, z up (WAMIT, Capytaine, Nemoh)",
            Axes::Veres => "VERES: x to the stern, y to starboard, z up",
            Axes::ZDown => "z-down: x forward, y to starboard, z down (Fossen, MSS)",
        }
    }
}

/// The axes a fit is asked to be in (`fdi fit --axes`, the configuration key `axes`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
#[non_exhaustive]
pub enum AxesRequest {
    /// The axes of the code that produced the data, unconverted (the default).
    #[default]
    Input,
    /// Fossen's and MSS's z-down axes: x forward, y to starboard, z down.
    ZDown,
    /// WAMIT's, Capytaine's and Nemoh's z-up axes: x forward, y to port, z up.
    ZUp,
}

impl AxesRequest {
    /// Every request, in the order documented.
    pub const ALL: [AxesRequest; 3] = [AxesRequest::Input, AxesRequest::ZDown, AxesRequest::ZUp];

    /// The word of the request: `input`, `z-down` or `z-up`.
    pub fn name(self) -> &'static str {
        match self {
            AxesRequest::Input => "input",
            AxesRequest::ZDown => "z-down",
            AxesRequest::ZUp => "z-up",
        }
    }

    /// One line of help, as `--help` shows it.
    pub fn description(self) -> &'static str {
        match self {
            AxesRequest::Input => "The input's own axes, unconverted (default)",
            AxesRequest::ZDown => "x forward, y starboard, z down (Fossen, MSS)",
            AxesRequest::ZUp => {
                "x forward, y port, z up (WAMIT, Capytaine, Nemoh, HydroDyn, WEC-Sim)"
            }
        }
    }

    /// The axes asked, or `None` for [`AxesRequest::Input`].
    pub fn target(self) -> Option<Axes> {
        match self {
            AxesRequest::Input => None,
            AxesRequest::ZDown => Some(Axes::ZDown),
            AxesRequest::ZUp => Some(Axes::ZUp),
        }
    }
}

/// The axes of a database cannot be told, so it cannot be converted ([`convert_axes`]).
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error(
    "the axes of these {} data are not recorded, so they cannot be converted to {} axes",
    format.name(),
    to.name()
)]
#[non_exhaustive]
pub struct UnknownAxes {
    /// The format the data came from.
    pub format: crate::Format,
    /// The axes asked.
    pub to: Axes,
}

/// Converts `db` from its axes ([`axes`]) to `to`, recording each step; returns the axes it was
/// in. Nothing changes when it already is in `to`. The steps: [`z_up_to_z_down`] between z-up
/// and z-down, [`veres_to_fossen`] between VERES and z-down, both (VERES to z-down, then z-down
/// to z-up) between VERES and z-up, which is the rotation [`VERES_TO_Z_UP`].
///
/// # Errors
/// [`UnknownAxes`] when the axes of `db` cannot be told (fdi's CSV layout), `db` unchanged.
///
/// ```
/// use fdi_io::convention::{Axes, axes, convert_axes};
/// # let mut db = fdi_io::wamit::parse(" 6.283185307179586 3 3 0.6 0.1\n", &Default::default())?;
/// assert_eq!(convert_axes(&mut db, Axes::ZDown), Ok(Axes::ZUp));
/// assert_eq!(axes(&db), Some(Axes::ZDown));
/// # Ok::<(), fdi_io::ReadError>(())
/// ```
pub fn convert_axes(db: &mut HydroDatabase, to: Axes) -> Result<Axes, UnknownAxes> {
    let from = axes(db).ok_or(UnknownAxes { format: db.source.format, to })?;
    match (from, to) {
        (Axes::ZUp, Axes::ZUp) | (Axes::Veres, Axes::Veres) | (Axes::ZDown, Axes::ZDown) => {}
        (Axes::ZUp, Axes::ZDown) | (Axes::ZDown, Axes::ZUp) => z_up_to_z_down(db),
        (Axes::Veres, Axes::ZDown) | (Axes::ZDown, Axes::Veres) => veres_to_fossen(db),
        (Axes::Veres, Axes::ZUp) => {
            veres_to_fossen(db);
            z_up_to_z_down(db);
        }
        (Axes::ZUp, Axes::Veres) => {
            z_up_to_z_down(db);
            veres_to_fossen(db);
        }
    }
    Ok(from)
}

/// The conversions recorded in the metadata of `db`, in the order applied.
pub fn conversions(db: &HydroDatabase) -> Vec<String> {
    db.source
        .metadata
        .iter()
        .filter(|(key, _)| key == "conversion")
        .map(|(_, what)| what.clone())
        .collect()
}

/// The axes of `db`: those of the code that produced it ([`Source::format`](crate::Source)),
/// followed through the conversions its metadata record; `None` when they cannot be told (fdi's
/// CSV layout records no axes; a sign change other than the named ones).
///
/// ```
/// use fdi_io::convention::{Axes, axes, z_up_to_z_down};
/// # let mut db = fdi_io::wamit::parse(" 6.283185307179586 3 3 0.6 0.1\n", &Default::default())?;
/// assert_eq!(axes(&db), Some(Axes::ZUp));
/// z_up_to_z_down(&mut db);
/// assert_eq!(axes(&db), Some(Axes::ZDown));
/// # Ok::<(), fdi_io::ReadError>(())
/// ```
pub fn axes(db: &HydroDatabase) -> Option<Axes> {
    use crate::Format;
    let mut axes = match db.source.format {
        Format::Wamit | Format::Capytaine | Format::Nemoh => Axes::ZUp,
        Format::Veres => Axes::Veres,
        Format::Csv | Format::Json => return None,
    };
    for (key, what) in &db.source.metadata {
        if key != "conversion" {
            continue;
        }
        axes = match (what.as_str(), axes) {
            ("z_up_to_z_down", Axes::ZUp) | ("veres_to_fossen", Axes::Veres) => Axes::ZDown,
            ("z_up_to_z_down", Axes::ZDown) => Axes::ZUp,
            ("veres_to_fossen", Axes::ZDown) => Axes::Veres,
            (w, a) if w == "transpose_couplings" || w.starts_with("move_reference_point") => a,
            _ => return None,
        };
    }
    Some(axes)
}

/// The sign of each DOF of `db` from its axes ([`axes`]) to z-down axes (a coupling `(i, k)`
/// changes by `t_i t_k`): [`Z_UP_TO_Z_DOWN`], [`VERES_TO_FOSSEN`] or none, for the rigid-body
/// DOFs of every body; generalised modes keep +1. `None` when the axes cannot be told.
pub fn signs_to_z_down(db: &HydroDatabase) -> Option<Vec<f64>> {
    let signs = match axes(db)? {
        Axes::ZUp => Z_UP_TO_Z_DOWN,
        Axes::Veres => VERES_TO_FOSSEN,
        Axes::ZDown => [1.0; 6],
    };
    let rigid = n_rigid(db);
    Some((0..db.n_dofs()).map(|d| if d < rigid { signs[d % 6] } else { 1.0 }).collect())
}

/// Swaps the force and motion indices: coupling `(i, k)` becomes `(k, i)` in `A(ω)`, `B(ω)`,
/// `A∞`, `A(0)` and `has_data`. For data stored radiating-DOF-first.
pub fn transpose_couplings(db: &mut HydroDatabase) {
    let n = db.n_dofs();
    for i in 0..n {
        for k in (i + 1)..n {
            swap_couplings(&mut db.added_mass, i, k);
            swap_couplings(&mut db.damping, i, k);
            db.has_data.swap(i * n + k, k * n + i);
            for m in [db.a_inf.as_mut(), db.a_zero.as_mut()].into_iter().flatten() {
                let (a, b) = (m.get(i, k), m.get(k, i));
                m.set(i, k, b);
                m.set(k, i, a);
            }
        }
    }
    record(db, "transpose_couplings".into());
}

fn swap_couplings(c: &mut Coefficients, i: usize, k: usize) {
    for f in 0..c.n_freqs {
        let (a, b) = (c.get(i, k, f), c.get(k, i, f));
        c.set(i, k, f, b);
        c.set(k, i, f, a);
    }
}

/// Re-expresses the matrices of body `body` (0-based) about a new reference point O, given
/// `r`, the position of the old reference point P relative to O, in the database's axes (m).
///
/// A rigid-body velocity about P is `ν_P = H(r) ν_O` with `H(r) = [[I, S(r)ᵀ], [0, I]]` and
/// `S(r) x = r × x`, so a matrix `M` relating forces and motions about P becomes `Hᵀ M H`
/// about O (Fossen 2011, §3.3, the transformation of `M_RB` from CG to CO). Couplings with
/// other bodies transform on this body's side only. Applies to `A(ω)`, `B(ω)`, `A∞`, `A(0)`;
/// a coupling that becomes nonzero is marked as carrying data.
///
/// # Panics
/// If `body` has no six rigid-body DOFs in the database (a caller bug).
pub fn move_reference_point(db: &mut HydroDatabase, body: usize, r: [f64; 3]) {
    let n = db.n_dofs();
    assert!(
        6 * body + 6 <= n_rigid(db),
        "body {body} has no rigid-body DOFs in a database of {n} DOFs"
    );
    let h = transfer_matrix(r);
    let offset = 6 * body;
    let mut dense = vec![0.0; n * n];
    for c in [&mut db.added_mass, &mut db.damping] {
        for f in 0..c.n_freqs {
            for i in 0..n {
                for k in 0..n {
                    dense[i * n + k] = c.get(i, k, f);
                }
            }
            congruence(&mut dense, n, offset, &h);
            for i in 0..n {
                for k in 0..n {
                    c.set(i, k, f, dense[i * n + k]);
                }
            }
        }
    }
    for m in [db.a_inf.as_mut(), db.a_zero.as_mut()].into_iter().flatten() {
        congruence(&mut m.values, n, offset, &h);
    }
    for i in 0..n {
        for k in 0..n {
            let nonzero = db
                .added_mass
                .coupling(i, k)
                .iter()
                .chain(db.damping.coupling(i, k))
                .any(|&v| v != 0.0);
            db.has_data[i * n + k] |= nonzero;
        }
    }
    record(db, format!("move_reference_point body {body} by {r:?}"));
}

/// `H(r) = [[I, S(r)ᵀ], [0, I]]`, row-major.
fn transfer_matrix(r: [f64; 3]) -> [[f64; 6]; 6] {
    let mut h = [[0.0; 6]; 6];
    for (d, row) in h.iter_mut().enumerate() {
        row[d] = 1.0;
    }
    // S(r)ᵀ = −S(r) = [[0, r3, −r2], [−r3, 0, r1], [r2, −r1, 0]].
    h[0][4] = r[2];
    h[0][5] = -r[1];
    h[1][3] = -r[2];
    h[1][5] = r[0];
    h[2][3] = r[1];
    h[2][4] = -r[0];
    h
}

/// `M ← Tᵀ M T` where `T` is the identity except for the 6 × 6 block `h` at `offset`.
fn congruence(m: &mut [f64], n: usize, offset: usize, h: &[[f64; 6]; 6]) {
    // M T: columns offset..offset+6 become Σ_d M[., offset+d] h[d][c].
    for i in 0..n {
        let old: [f64; 6] = std::array::from_fn(|d| m[i * n + offset + d]);
        for c in 0..6 {
            m[i * n + offset + c] = (0..6).map(|d| old[d] * h[d][c]).sum();
        }
    }
    // Tᵀ (M T): rows offset..offset+6 become Σ_d h[d][r] X[offset+d, .].
    for k in 0..n {
        let old: [f64; 6] = std::array::from_fn(|d| m[(offset + d) * n + k]);
        for r in 0..6 {
            m[(offset + r) * n + k] = (0..6).map(|d| h[d][r] * old[d]).sum();
        }
    }
}

#[cfg(test)]
mod tests;
