//! Writer of the HDF5 file that WEC-Sim reads with BEMIO's `readBEMIOH5.m`, in the layout of
//! BEMIO's own writer `writeBEMIOH5.m` (WEC-Sim, `source/functions/BEMIO/`), with the
//! pure-Rust crate `hdf5-writer`. `docs/bemio.md` lists every dataset with its shape and units.
//!
//! **Layout.** `/simulation_parameters/{scaled, g, rho, T, w, water_depth, wave_dir}`,
//! `/bem_data/code`, and per body `b` (6 DOFs each, rows `6(b−1)+1 … 6b` of the matrices,
//! columns all DOFs) `/body<b>/properties/{name, body_number, cg, cb, disp_vol, dof,
//! dof_start, dof_end}` and `/body<b>/hydro_coeffs/…`: `linear_restoring_stiffness`,
//! `added_mass/{all, inf_freq}`, `radiation_damping/all`,
//! `radiation_damping/impulse_response_fun/{K, t, w}`,
//! `radiation_damping/state_space/{A/all, B/all, C/all, D/all, K/all, it, r2t, conv}` and the
//! excitation groups. MATLAB's `h5create` stores an array of size `s₁ × … × sₙ` with the HDF5
//! dimensions reversed, and `writeBEMIOH5` permutes every array before writing it, so in C order
//! (h5py, Rust) each dataset has the natural index order of BEMIO's `hydro` structure:
//! `added_mass/all[i][j][f]` with `i` the force DOF of the body, `j` any motion DOF, `f` the
//! frequency; `state_space/A/all[i][j][r][c]`; a vector of length N is stored as `N × 1` and a
//! scalar as `1 × 1`, as MATLAB writes them.
//!
//! **Normalisation** (BEMIO's, `normalizeBEM.m`, the WAMIT convention with unit length): the
//! file holds A/ρ, A∞/ρ, B/(ρω), K(t)/ρ, and the state-space `C/ρ` (WEC-Sim multiplies `C` by ρ
//! and ignores `D`); `A` and `B` of the state space are SI. Excitation and stiffness would be
//! divided by ρg; fdi reads neither and writes **zeros** (below).
//!
//! **The radiation IRF** is what BEMIO's `radiationIRF.m` computes with its defaults:
//! `t = linspace(0, 100, 1001)` s, `w = linspace(ω_min, ω_max, 1001)` over the data's range,
//! B/(ρω) interpolated linearly onto `w` and `K̄(t) = (2/π) trapz(w, B̄(w) w cos(wt))` — the
//! damping data as read (samples fdi removed from a fit included), no tail beyond `ω_max`.
//! `state_space/K/all` is the impulse response `C e^{At} B / ρ` of fdi's model on the same
//! times, and `r2t` BEMIO's measure of the two against each other,
//! `1 − (‖K̄ − K̄_ss‖ / ‖K̄ − mean K̄‖)²`.
//!
//! **State space.** Coupling `(i, j)` holds the realisation of fdi's model of it, zero-padded to
//! `Omax` (the largest order of any coupling, at least 1): `it[i][j]` states, `A/all[i][j]` its
//! leading `it × it` block, `B/all[i][j][:, 0]`, `C/all[i][j][0, :]` (÷ρ), `D = 0`. A coupling
//! without a model has `it = 0` (WEC-Sim then adds no states for it, as for BEMIO's own zero
//! couplings). `conv` is 1 for a model whose verdict is not `fail`, 2 for `fail` (BEMIO: 2 = not
//! converged), 0 without a model.
//!
//! **What fdi does not know** is written as BEMIO requires it, and the documentation says so:
//! excitation (`re`, `im`, `mag`, `phase`, scattering, Froude–Krylov, its IRF) as zeros on one
//! wave direction 0°, because `readBEMIOH5` reads `excitation/re` and `im` unconditionally (a
//! WEC-Sim run with waves needs the real excitation from the BEM code); hydrostatic stiffness,
//! `cg`, `cb` and the displaced volume as zeros (set the body's mass in WEC-Sim rather than
//! `'equilibrium'`). The water depth is the database's, or the string `infinite` (BEMIO's
//! spelling) when it has none. `bem_data/code` is the name of the code the data came from,
//! upper case (`WAMIT`, `CAPYTAINE`, ...). A∞ is the one fdi used (given or estimated); for a
//! coupling without a model, the file's A∞, else the added mass at the highest frequency (as
//! `normalizeBEM` starts it).

use fdi_radiation::pipeline::{CouplingClass, Identification, Verdict};

use crate::HydroDatabase;
use crate::error::WriteError;
mod encode;
#[cfg(test)]
mod tests;

/// DOFs per body in the file (rigid bodies; generalised modes are not written).
pub const DOFS_PER_BODY: usize = 6;
/// Number of times of the IRF grid (BEMIO's default `nDt`).
pub const IRF_TIMES: usize = 1001;
/// Last time of the IRF grid, s (BEMIO's default `tEnd`).
pub const IRF_T_END: f64 = 100.0;
/// Number of frequencies of the IRF integration (BEMIO's default `nDw`).
pub const IRF_FREQUENCIES: usize = 1001;

/// The radiation state space of every coupling, BEMIO's per-coupling blocks padded to a common
/// order. Arrays are flat over all DOFs, coupling-major (`(i * n + j) * …`).
#[derive(Debug, Clone, PartialEq)]
pub struct BemioStateSpace {
    /// `Omax`: the size the blocks are padded to (the largest order, at least 1).
    pub max_order: usize,
    /// States per coupling (`it`), `n × n`.
    pub order: Vec<usize>,
    /// `A`, `n × n × Omax × Omax`, 1/s.
    pub a: Vec<f64>,
    /// `B`, `n × n × Omax`.
    pub b: Vec<f64>,
    /// `C / ρ`, `n × n × Omax`.
    pub c: Vec<f64>,
    /// The model's impulse response divided by ρ on [`Bemio::irf_t`], `n × n × Nt`.
    pub k: Vec<f64>,
    /// BEMIO's R² of `k` against [`Bemio::irf_k`], `n × n` (0 without a model).
    pub r2t: Vec<f64>,
    /// 1 (model accepted), 2 (verdict `fail`), 0 (no model), `n × n`.
    pub conv: Vec<f64>,
}

/// Everything the BEMIO file holds, normalised as the file stores it (module documentation).
/// Arrays are flat over all DOFs, coupling-major with the force DOF first.
#[derive(Debug, Clone, PartialEq)]
pub struct Bemio {
    /// `bem_data/code`: the code the data came from.
    pub code: String,
    /// `bem_data/axes`: the axes of the data ([`Axes::description`](crate::convention::Axes::description)),
    /// or `not recorded`; fdi's own dataset, which BEMIO does not read.
    pub axes: String,
    /// Water density, kg/m³.
    pub rho: f64,
    /// Gravitational acceleration, m/s².
    pub g: f64,
    /// Water depth, m; `None` is written as `infinite`.
    pub water_depth: Option<f64>,
    /// Wave frequencies, rad/s, ascending.
    pub omega: Vec<f64>,
    /// Body names, one per 6 DOFs.
    pub bodies: Vec<String>,
    /// A/ρ, `n × n × Nf`.
    pub added_mass: Vec<f64>,
    /// A∞/ρ, `n × n`.
    pub a_inf: Vec<f64>,
    /// B/(ρω), `n × n × Nf`.
    pub damping: Vec<f64>,
    /// IRF times, s.
    pub irf_t: Vec<f64>,
    /// IRF integration frequencies, rad/s.
    pub irf_w: Vec<f64>,
    /// K(t)/ρ from the damping by BEMIO's rule, `n × n × Nt`.
    pub irf_k: Vec<f64>,
    /// The state space.
    pub state_space: BemioStateSpace,
}

/// `n` points from `a` to `b`, both included, as MATLAB's `linspace`.
fn linspace(a: f64, b: f64, n: usize) -> Vec<f64> {
    if n < 2 {
        return vec![b; n];
    }
    let step = (b - a) / (n - 1) as f64;
    (0..n).map(|k| if k == n - 1 { b } else { a + step * k as f64 }).collect()
}

/// BEMIO's retardation function (`radiationIRF.m`) of every coupling: `b_norm` holds B/(ρω) at
/// `omega`, `omega.len()` values per coupling; each is interpolated linearly onto the uniform
/// grid `w` and `K(t) = (2/π) trapz(w, b_norm(w) w cos(w t))` at the times `t`. Returns
/// `t.len()` values per coupling. The sums over `w` of all couplings are one matrix product
/// (faer, sequential): `(couplings × w) · (w × t)`.
fn bemio_irf(omega: &[f64], b_norm: &[f64], w: &[f64], t: &[f64]) -> Vec<f64> {
    let (nf, nw, nt) = (omega.len(), w.len(), t.len());
    let n_couplings = b_norm.len().checked_div(nf).unwrap_or(0);
    let mut out = vec![0.0; n_couplings * nt];
    if nw < 2 || nf == 0 {
        return out;
    }
    let dw = (w[nw - 1] - w[0]) / (nw - 1) as f64;
    // h(w) = interp1(omega, b_norm, w) · w, times the trapezoid weights, Δw and 2/π.
    let weights: Vec<f64> = w
        .iter()
        .enumerate()
        .map(|(q, &wq)| {
            let end = if q == 0 || q == nw - 1 { 0.5 } else { 1.0 };
            wq * end * dw * 2.0 / std::f64::consts::PI
        })
        .collect();
    let nonzero: Vec<usize> = (0..n_couplings)
        .filter(|&c| b_norm[c * nf..(c + 1) * nf].iter().any(|&v| v != 0.0))
        .collect();
    if nonzero.is_empty() {
        return out;
    }
    let mut h = faer::Mat::<f64>::zeros(nonzero.len(), nw);
    for (row, &c) in nonzero.iter().enumerate() {
        let b = &b_norm[c * nf..(c + 1) * nf];
        let mut seg = 0;
        for (q, &wq) in w.iter().enumerate() {
            while seg + 2 < nf && wq > omega[seg + 1] {
                seg += 1;
            }
            let v = if nf == 1 {
                b[0]
            } else {
                let (w0, w1) = (omega[seg], omega[seg + 1]);
                let x = ((wq - w0) / (w1 - w0)).clamp(0.0, 1.0);
                b[seg] + x * (b[seg + 1] - b[seg])
            };
            h[(row, q)] = v * weights[q];
        }
    }
    let cos = faer::Mat::<f64>::from_fn(nw, nt, |q, p| (w[q] * t[p]).cos());
    let k = &h * &cos;
    for (row, &c) in nonzero.iter().enumerate() {
        for (p, slot) in out[c * nt..(c + 1) * nt].iter_mut().enumerate() {
            *slot = k[(row, p)];
        }
    }
    out
}

impl Bemio {
    /// The BEMIO file of a fit: the data of `db` (normalised by its ρ) and the models of
    /// `identification` (fitted to `db`).
    ///
    /// # Errors
    /// [`crate::WriteErrorKind::Invalid`] when the DOFs are not 6 per body or more than 126 (the
    /// impulse-response arrays, n² × 1001 values, are bounded like a reader's), the database has
    /// no frequency or a non-positive ρ or g, or the identification does not match the database;
    /// [`crate::WriteErrorKind::NonFinite`] for a non-finite value to be written.
    pub fn from_fit(
        db: &HydroDatabase,
        identification: &Identification,
    ) -> Result<Bemio, WriteError> {
        let n = db.n_dofs();
        if n == 0 || !n.is_multiple_of(DOFS_PER_BODY) {
            return Err(WriteError::invalid(
                "number of DOFs",
                format!("{n} is not 6 per body (the BEMIO file holds rigid bodies of 6 DOFs each)"),
            ));
        }
        // The IRF arrays hold n² × 1001 values each: bounded like a reader's arrays.
        let irf_values = n * n * IRF_TIMES.max(IRF_FREQUENCIES);
        if irf_values > crate::text::MAX_VALUES {
            return Err(WriteError::invalid(
                "number of DOFs",
                format!(
                    "{n}: the impulse-response arrays would hold {irf_values} values, beyond the \
                     limit of {} (at most {} DOFs, docs/limits.md)",
                    crate::text::MAX_VALUES,
                    (crate::text::MAX_VALUES / IRF_TIMES.max(IRF_FREQUENCIES)).isqrt()
                ),
            ));
        }
        if identification.matrix.n_dofs != n {
            return Err(WriteError::invalid(
                "identification",
                format!("{} DOFs for a database of {n}", identification.matrix.n_dofs),
            ));
        }
        for (what, v) in [("rho", db.rho), ("g", db.g)] {
            if !(v.is_finite() && v > 0.0) {
                return Err(WriteError::invalid(what, format!("{v} is not a positive number")));
            }
        }
        let nf = db.n_freqs();
        if nf == 0 || db.omega.iter().any(|w| !(w.is_finite() && *w > 0.0)) {
            return Err(WriteError::invalid("frequencies", "none, or not positive"));
        }
        let rho = db.rho;
        let n_bodies = n / DOFS_PER_BODY;
        let bodies = if db.bodies.len() == n_bodies {
            db.bodies.iter().map(|b| b.replace('\0', " ")).collect()
        } else {
            (1..=n_bodies).map(|b| format!("body{b}")).collect()
        };
        let added_mass: Vec<f64> = db.added_mass.values.iter().map(|v| v / rho).collect();
        let damping: Vec<f64> = db
            .damping
            .values
            .iter()
            .enumerate()
            .map(|(idx, v)| v / (rho * db.omega[idx % nf]))
            .collect();

        // A∞: the model's, else the left-out coupling's constant, else the file's, else A(ω_max).
        let mut a_inf = vec![f64::NAN; n * n];
        for c in &identification.matrix.couplings {
            if c.i < n && c.k < n {
                a_inf[c.i * n + c.k] = c.model.a_inf;
            }
        }
        for l in &identification.left_out {
            if let (CouplingClass::NoMemory { added_mass }, true) = (&l.class, l.i < n && l.k < n) {
                a_inf[l.i * n + l.k] = *added_mass;
            }
        }
        for (idx, slot) in a_inf.iter_mut().enumerate() {
            if slot.is_nan() {
                *slot = match &db.a_inf {
                    Some(m) if m.values.len() == n * n => m.values[idx],
                    _ => db.added_mass.values[idx * nf + nf - 1],
                };
            }
            *slot /= rho;
        }

        let irf_t = linspace(0.0, IRF_T_END, IRF_TIMES);
        let irf_w = linspace(db.omega[0], db.omega[nf - 1], IRF_FREQUENCIES);
        let irf_k = bemio_irf(&db.omega, &damping, &irf_w, &irf_t);

        let state_space = state_space(db, identification, &irf_t, &irf_k)?;
        let bemio = Bemio {
            code: db.source.format.name().to_uppercase(),
            axes: crate::convention::axes(db)
                .map_or("not recorded", crate::convention::Axes::description)
                .to_string(),
            rho,
            g: db.g,
            water_depth: db.depth.filter(|d| d.is_finite() && *d > 0.0),
            omega: db.omega.clone(),
            bodies,
            added_mass,
            a_inf,
            damping,
            irf_t,
            irf_w,
            irf_k,
            state_space,
        };
        bemio.check_finite()?;
        Ok(bemio)
    }

    /// Number of DOFs (6 per body).
    pub fn n_dofs(&self) -> usize {
        self.bodies.len() * DOFS_PER_BODY
    }

    fn check_finite(&self) -> Result<(), WriteError> {
        let ss = &self.state_space;
        let arrays: [(&str, &[f64]); 12] = [
            ("w", &self.omega),
            ("added_mass/all", &self.added_mass),
            ("added_mass/inf_freq", &self.a_inf),
            ("radiation_damping/all", &self.damping),
            ("impulse_response_fun/K", &self.irf_k),
            ("impulse_response_fun/w", &self.irf_w),
            ("state_space/A", &ss.a),
            ("state_space/B", &ss.b),
            ("state_space/C", &ss.c),
            ("state_space/K", &ss.k),
            ("state_space/r2t", &ss.r2t),
            ("water_depth", self.water_depth.as_slice()),
        ];
        for (what, values) in arrays {
            if let Some(v) = values.iter().find(|v| !v.is_finite()) {
                return Err(WriteError::non_finite(what, *v));
            }
        }
        Ok(())
    }

    /// The file's bytes (HDF5, superblock version 2, little-endian `f64` datasets).
    ///
    /// # Errors
    /// [`crate::WriteErrorKind::Invalid`] when the arrays do not have the sizes the DOFs and
    /// frequencies make; [`crate::WriteErrorKind::Serialize`] when the HDF5 encoder fails.
    pub fn to_bytes(&self) -> Result<Vec<u8>, WriteError> {
        self.check_sizes()?;
        encode::encode(self)
    }

    fn check_sizes(&self) -> Result<(), WriteError> {
        let n = self.n_dofs();
        let (nf, nt, o) = (self.omega.len(), self.irf_t.len(), self.state_space.max_order);
        let ss = &self.state_space;
        let sizes: [(&str, usize, usize); 11] = [
            ("added_mass", self.added_mass.len(), n * n * nf),
            ("a_inf", self.a_inf.len(), n * n),
            ("damping", self.damping.len(), n * n * nf),
            ("irf_k", self.irf_k.len(), n * n * nt),
            ("state_space.order", ss.order.len(), n * n),
            ("state_space.a", ss.a.len(), n * n * o * o),
            ("state_space.b", ss.b.len(), n * n * o),
            ("state_space.c", ss.c.len(), n * n * o),
            ("state_space.k", ss.k.len(), n * n * nt),
            ("state_space.r2t", ss.r2t.len(), n * n),
            ("state_space.conv", ss.conv.len(), n * n),
        ];
        if n == 0 || nf == 0 || nt == 0 || o == 0 {
            return Err(WriteError::invalid(
                "BEMIO file",
                format!("{n} DOFs, {nf} frequencies, {nt} times, Omax {o}: none may be 0"),
            ));
        }
        for (what, got, expected) in sizes {
            if got != expected {
                return Err(WriteError::invalid(
                    what,
                    format!("{got} values, expected {expected}"),
                ));
            }
        }
        if ss.order.iter().any(|&m| m > o) {
            return Err(WriteError::invalid("state_space.order", format!("above Omax = {o}")));
        }
        Ok(())
    }
}

/// The padded per-coupling realisations of the models, their impulse responses and BEMIO's R².
fn state_space(
    db: &HydroDatabase,
    identification: &Identification,
    t: &[f64],
    irf_k: &[f64],
) -> Result<BemioStateSpace, WriteError> {
    let n = db.n_dofs();
    let nt = t.len();
    let mut realisations = Vec::new();
    for c in &identification.matrix.couplings {
        if c.i >= n || c.k >= n {
            return Err(WriteError::invalid(
                format!("coupling {}-{}", c.i + 1, c.k + 1),
                format!("outside the {n} DOFs"),
            ));
        }
        let ss = c.model.to_state_space();
        let m = ss.n_states;
        let siso = ss.n_inputs == 1 && ss.n_outputs == 1;
        if !siso || ss.a.len() != m * m || ss.b.len() != m || ss.c.len() != m {
            return Err(WriteError::invalid(
                format!("realisation of coupling {}-{}", c.i + 1, c.k + 1),
                "not single-input single-output",
            ));
        }
        realisations.push((c.i, c.k, ss));
    }
    let o = realisations.iter().map(|r| r.2.n_states).max().unwrap_or(0).max(1);
    let mut out = BemioStateSpace {
        max_order: o,
        order: vec![0; n * n],
        a: vec![0.0; n * n * o * o],
        b: vec![0.0; n * n * o],
        c: vec![0.0; n * n * o],
        k: vec![0.0; n * n * nt],
        r2t: vec![0.0; n * n],
        conv: vec![0.0; n * n],
    };
    for (i, k, ss) in &realisations {
        let idx = i * n + k;
        let m = ss.n_states;
        out.order[idx] = m;
        for r in 0..m {
            for col in 0..m {
                out.a[(idx * o + r) * o + col] = ss.a[r * m + col];
            }
            out.b[idx * o + r] = ss.b[r];
            out.c[idx * o + r] = ss.c[r] / db.rho;
        }
        let response: Vec<f64> = if m == 0 { vec![0.0; nt] } else { ss.impulse_response(t, 0, 0) };
        let k_ss = &mut out.k[idx * nt..(idx + 1) * nt];
        for (slot, v) in k_ss.iter_mut().zip(&response) {
            *slot = v / db.rho;
        }
        let k_data = &irf_k[idx * nt..(idx + 1) * nt];
        let mean = k_data.iter().sum::<f64>() / nt.max(1) as f64;
        let spread = k_data.iter().map(|v| (v - mean).powi(2)).sum::<f64>().sqrt();
        let miss = k_data.iter().zip(k_ss.iter()).map(|(a, b)| (a - b).powi(2)).sum::<f64>().sqrt();
        out.r2t[idx] = if spread > 0.0 { 1.0 - (miss / spread).powi(2) } else { 0.0 };
        let failed = identification
            .job(*i, *k)
            .and_then(|j| j.assessment.as_ref())
            .is_some_and(|a| a.verdict == Verdict::Fail);
        out.conv[idx] = if failed { 2.0 } else { 1.0 };
    }
    Ok(out)
}
