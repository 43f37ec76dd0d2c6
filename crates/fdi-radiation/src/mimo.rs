//! Passivity of the whole radiation matrix: the exact test and its enforcement.
//!
//! The memory system `v ↦ μ` of a body (or of several) is passive when the Hermitian part
//! `H(ω) = (K(jω) + K(jω)ᴴ)/2` of the kernel matrix is positive semi-definite at every `ω ≥ 0`.
//! Passive diagonals (`Re Kₖₖ ≥ 0`) are necessary, not sufficient: off-diagonal couplings fitted
//! on their own can make `H` indefinite, and a coupled time-domain simulation can then gain
//! energy.
//!
//! **Scaling.** Eigenvalues are taken of `S H S`, `S = diag(1/√dₖ)` with `dₖ` a positive scale of
//! DOF k (the pipeline uses the peak of the diagonal damping data), so that they are
//! dimensionless (about 1 at a diagonal's damping peak) and comparable between translations
//! and rotations. A congruence keeps the signs of the eigenvalues (Sylvester), so the bands do
//! not depend on it. Every eigenvalue this module reports is of `S H S`: *relative*.
//!
//! **Exact test.** An eigenvalue of `S H(ω) S` equals `−ε/2` exactly where
//! `Φ(s) + εI`, `Φ(s) = K(s) + K(−s)ᵀ` (scaled), is singular at `s = jω`. With
//! `K(s) = C (sI − A)⁻¹ B` and `D = 0`, `Φ + εI` has the invertible direct term `εI`, so these
//! frequencies are the imaginary eigenvalues of the Hamiltonian matrix
//! `[[A − B C/ε, B Bᵀ/ε], [−Cᵀ C/ε, −Aᵀ + Cᵀ Bᵀ/ε]]` (an ordinary eigenproblem, in the variable
//! `s/ω₀`), with `ε = 2·NEGATIVE`: the crossings of the level the test calls negative. (The
//! textbook test at `ε = 0` needs `D + Dᵀ` invertible, which a strictly proper kernel does not
//! have; the Rosenbrock pencil of `Φ` would do, but faer's QZ returned `α = β = 0` for most of
//! its eigenvalues at the demo's size.) The 1/ε makes that matrix ill-conditioned (‖H‖ 1e9
//! and more): its computed imaginary eigenvalues land off the axis and up to 3 % from the
//! crossings, so they are taken as candidates only, and the crossings of `λ_min` are found
//! by bisection about each of them and on a coarse scan (`Group::crossings` says how; the
//! test `the_whole_matrix_bands_agree_with_a_dense_scan` checks the bands against a dense scan
//! on real files). The crossings split `ω ≥ 0` into intervals on which `λ_min` keeps its sign;
//! one evaluation of `H` inside each says whether the interval is a negative band, and a
//! golden-section search finds its smallest eigenvalue. DOFs that no coupling connects are
//! tested apart (their blocks of `H` are independent), which keeps the eigenproblems small.
//! [`test()`] tests the couplings of a [`MatrixModel`]; [`test_system`] a whole state-space
//! system, such as a compact realisation ([`crate::reduce`]), as one group.
//!
//! **Enforcement** (Grivet-Talocia's residue perturbation, in the numerator coefficients):
//! the poles are kept, each coupling's numerator `P` gets `δP(s) = Σₗ θₗ (s/w)ˡ`, `l = 1 … n−1`
//! (so `K(0) = 0` and the relative degree stay), and
//! `Σ_couplings [Σ (Re δK)²/SS_B + Σ (Im δK/ω)²/SS_A]` over the samples the coupling was fitted
//! to (the first-order loss of `R²_B + R²_A`) is minimised subject to the linearised eigenvalue
//! constraints `λ + vᴴ S δH S v ≥ target` at the worst frequencies of every negative band. The
//! cost is made the identity by each coupling's SVD, the constraints accumulate over the rounds,
//! and the least-distance program is solved by NNLS, until the exact test passes.

use faer::{Mat, Side};
use fdi_fit::{Complex64, Polynomial};

use crate::matrix::{MatrixData, MatrixModel, hermitian_eigenvalues};
use crate::model::{r_squared, reconstruct_kernel};
use crate::passivity::check_passivity;
use crate::statespace::StateSpace;
use crate::{RadiationError, nnls};

/// A relative eigenvalue below `−NEGATIVE` counts as negative (rounding of `H` is about 1e-15).
pub const NEGATIVE: f64 = 1e-9;

/// An eigenvalue `λ` of the Hamiltonian (in `s/ω₀`) is a candidate crossing when
/// `|Re λ| ≤ AXIS·|λ|`, or when it has no mirror `−λ̄` among the others (see
/// [`hamiltonian_crossings`]). A false candidate costs [`WINDOW_POINTS`] evaluations; a missed
/// one would hide a band, so both rules are generous (the farthest seen was 1.0e-2).
const AXIS: f64 = 5e-2;

/// A candidate crossing is looked for within a factor `1 ± WINDOW` of it (where the Hamiltonian
/// is accurate, for the bands narrower than a step of the scan; the farthest a candidate was
/// seen from its crossing, 3.0e-2, is a band the scan finds) ...
const WINDOW: f64 = 0.03;

/// ... at this many frequencies (steps of 1 %).
const WINDOW_POINTS: usize = 7;

/// Bisections of a crossing's bracket: 2⁻²⁶ of a 4 % step, 6e-10 relative.
const BISECTIONS: usize = 26;

/// The scan of [`Group::crossings`] that needs no Hamiltonian: six decades in steps of 4 %.
const SCAN_POINTS: usize = 361;

/// The scan of a band for its worst value ([`Group::worst_in`]): steps of at most this (in
/// `ln ω`, 1 %), with at least [`WORST_MIN_POINTS`] and at most [`WORST_MAX_POINTS`] points.
const WORST_STEP: f64 = 0.01;

/// At least this many points in a band's scan.
const WORST_MIN_POINTS: usize = 24;

/// At most this many points in a band's scan (a band to ∞ spans six decades: 3.6 % steps).
const WORST_MAX_POINTS: usize = 192;

/// The golden sections about a band's lowest minima stop at this width in `ln ω` (1e-7
/// relative): the worst value is then exact to its rounding, the minimum being quadratic.
const WORST_TOLERANCE: f64 = 1e-7;

/// Frequencies per task of a scan on the worker threads (one evaluation is a few µs).
const SCAN_CHUNK: usize = 8;

/// Points of the scan below the typical frequency's six decades, from 1e-9 to 1e-3 of it
/// (six per decade).
const LOW_SCAN_POINTS: usize = 37;

/// Margin of the enforced constraints above the target, relative to the size of `S H S` at
/// the constraint's frequency.
const MARGIN: f64 = 1e-6;

/// Eigenvalues below the target plus this (relative) are constrained at every point.
const KEEP: f64 = 1e-3;

/// Rounds of enforcement at most.
const MAX_ROUNDS: usize = 12;

/// A group of DOFs with more states is tested on a grid of 1500 frequencies (sign
/// changes refined by bisection) instead of exactly: the Hamiltonian's eigenvalues cost
/// `O(n³)`, 20 s at 1240 states.
pub const MAX_EXACT_STATES: usize = 300;

/// Whole-matrix enforcement runs on models of at most this many states (its cost grows with
/// the states times the constraints).
pub const MAX_ENFORCE_STATES: usize = 300;

const GRID_POINTS: usize = 1500;

/// The most DOFs one connected group may have for the whole-matrix test (six bodies).
pub const MAX_TEST_DOFS: usize = 36;

/// A band of frequencies where the Hermitian part has a negative eigenvalue.
#[derive(Debug, Clone, Copy, PartialEq)]
#[non_exhaustive]
pub struct MimoBand {
    /// Lower end, rad/s.
    pub lo: f64,
    /// Upper end, rad/s (infinite when the band reaches ω → ∞).
    pub hi: f64,
    /// Where the smallest eigenvalue of the band is, rad/s.
    pub omega_worst: f64,
    /// The smallest relative eigenvalue of the band (negative).
    pub worst: f64,
}

/// The exact whole-matrix passivity test of a model (see the [module](self) documentation).
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub struct MimoTest {
    /// The DOFs tested (zero-based, sorted): those of the identified couplings.
    pub dofs: Vec<usize>,
    /// Whether `H(ω) ⪰ 0` at every `ω ≥ 0` (no band).
    pub passive: bool,
    /// The negative bands, in increasing frequency.
    pub bands: Vec<MimoBand>,
    /// Frequencies (rad/s) where an eigenvalue of `H` may cross zero: the imaginary zeros of `Φ`.
    pub crossings: Vec<f64>,
    /// Whether every group was tested exactly (a group of more than [`MAX_EXACT_STATES`]
    /// states is tested on a grid).
    pub exact: bool,
}

impl MimoTest {
    /// The smallest relative eigenvalue over the bands and its frequency, `None` when passive.
    pub fn worst(&self) -> Option<(f64, f64)> {
        self.bands.iter().map(|b| (b.omega_worst, b.worst)).min_by(|a, b| a.1.total_cmp(&b.1))
    }
}

/// The smallest relative eigenvalue of the data's Hermitian part over their samples.
#[derive(Debug, Clone, Copy, PartialEq)]
#[non_exhaustive]
pub struct DataLevel {
    /// Frequency, rad/s.
    pub omega: f64,
    /// `λ_min(S H S)` of the data there (negative when the data are not passive).
    pub min: f64,
}

/// The change enforcement made to one coupling.
#[derive(Debug, Clone, Copy, PartialEq)]
#[non_exhaustive]
pub struct CouplingChange {
    /// Force DOF, zero-based.
    pub i: usize,
    /// Motion DOF, zero-based.
    pub k: usize,
    /// R² of the added mass before and after.
    pub r2_a: (f64, f64),
    /// R² of the damping before and after.
    pub r2_b: (f64, f64),
    /// `‖δK‖/‖K‖` over the coupling's samples.
    pub relative_change: f64,
}

/// What whole-matrix enforcement did.
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub struct MimoEnforcement {
    /// The relative eigenvalue enforced: 0, or the data's own level when the data are not
    /// passive ([`DataLevel`]).
    pub target: f64,
    /// Rounds of linearised constraints solved.
    pub rounds: usize,
    /// Number of constraints in the last round.
    pub constraints: usize,
    /// Whether the exact test passes (at the target) after the last round.
    pub success: bool,
    /// Every coupling, sorted by `(i, k)`.
    pub changes: Vec<CouplingChange>,
}

/// The kernel matrix restricted to some DOFs: one connected group of couplings.
struct Group<'a> {
    dofs: Vec<usize>,
    /// `(local i, local k, model index)`.
    entries: Vec<(usize, usize, usize)>,
    model: &'a MatrixModel,
    /// `1/√dₖ` per local DOF.
    inv_sqrt: Vec<f64>,
    /// A whole system tested instead of the couplings of `model` (then `entries` is empty),
    /// with the geometric mean of its pole magnitudes.
    system: Option<(&'a StateSpace, f64)>,
    /// `K(jω)` of `system`, its block structure found once.
    eval: Option<Box<dyn Fn(f64) -> Vec<Complex64> + Send + Sync + 'a>>,
    /// Whether its scans of frequencies run on the worker threads.
    parallel: bool,
}

/// The DOFs of the identified couplings, when every one of them has its diagonal coupling (a
/// whole-matrix test of a matrix without diagonals means nothing); `None` otherwise.
pub fn testable_dofs(model: &MatrixModel) -> Option<Vec<usize>> {
    let mut dofs: Vec<usize> = model.couplings.iter().flat_map(|c| [c.i, c.k]).collect();
    dofs.sort_unstable();
    dofs.dedup();
    let complete = dofs.iter().all(|&d| model.couplings.iter().any(|c| c.i == d && c.k == d));
    (complete && !dofs.is_empty() && model.couplings.iter().any(|c| c.i != c.k)).then_some(dofs)
}

/// Connected groups of DOFs (coupled by an identified coupling either way), sorted; `parallel`:
/// whether they scan frequencies on the worker threads.
fn groups<'a>(model: &'a MatrixModel, scale: &[f64], parallel: bool) -> Vec<Group<'a>> {
    let n = model.n_dofs;
    let mut root: Vec<usize> = (0..n).collect();
    fn find(root: &mut [usize], x: usize) -> usize {
        let mut r = x;
        while root[r] != r {
            r = root[r];
        }
        root[x] = r;
        r
    }
    let mut used = vec![false; n];
    for c in &model.couplings {
        used[c.i] = true;
        used[c.k] = true;
        let (a, b) = (find(&mut root, c.i), find(&mut root, c.k));
        root[a.max(b)] = a.min(b);
    }
    let mut out: Vec<Group<'a>> = Vec::new();
    for d in (0..n).filter(|&d| used[d]) {
        let r = find(&mut root, d);
        match out.iter_mut().find(|g| find(&mut root, g.dofs[0]) == r) {
            Some(g) => g.dofs.push(d),
            None => out.push(Group {
                dofs: vec![d],
                entries: Vec::new(),
                model,
                inv_sqrt: Vec::new(),
                system: None,
                eval: None,
                parallel,
            }),
        }
    }
    for g in &mut out {
        let local = |d: usize, dofs: &[usize]| dofs.iter().position(|&x| x == d);
        for (p, c) in model.couplings.iter().enumerate() {
            if let (Some(li), Some(lk)) = (local(c.i, &g.dofs), local(c.k, &g.dofs)) {
                g.entries.push((li, lk, p));
            }
        }
        g.inv_sqrt = g.dofs.iter().map(|&d| positive_scale(scale.get(d).copied())).collect();
    }
    out
}

fn positive_scale(d: Option<f64>) -> f64 {
    match d {
        Some(d) if d > 0.0 && d.is_finite() => 1.0 / d.sqrt(),
        _ => 1.0,
    }
}

/// `(K + Kᴴ)/2` of an `m × m` row-major matrix.
fn hermitian_part(k: &[Complex64], m: usize) -> Vec<Complex64> {
    (0..m * m).map(|rs| 0.5 * (k[rs] + k[(rs % m) * m + rs / m].conj())).collect()
}

/// The real symmetric embedding `[[X, −Y], [Y, X]]` of the `m × m` Hermitian matrix
/// `h = X + jY` (row-major): each eigenvalue of `h` appears twice in it, and an eigenvector
/// `[x; y]` of it gives `x + jy`.
fn hermitian_embedding(h: &[Complex64], m: usize) -> Mat<f64> {
    Mat::<f64>::from_fn(2 * m, 2 * m, |r, s| {
        let v = h[(r % m) * m + s % m];
        match (r < m, s < m) {
            (true, true) | (false, false) => v.re,
            (true, false) => -v.im,
            (false, true) => v.im,
        }
    })
}

/// Eigenvalues (ascending) and eigenvectors of an `m × m` Hermitian matrix (row-major), through
/// its real symmetric embedding ([`hermitian_embedding`]): each eigenvalue appears twice there,
/// and every other one (with its vector `x + jy`) is kept.
fn hermitian_eigen(h: &[Complex64], m: usize) -> Option<Vec<(f64, Vec<Complex64>)>> {
    let emb = hermitian_embedding(h, m);
    let e = emb.self_adjoint_eigen(Side::Lower).ok()?;
    let (u, s) = (e.U(), e.S());
    let mut out: Vec<(f64, Vec<Complex64>)> = Vec::with_capacity(m);
    for j in (0..2 * m).step_by(2) {
        let v: Vec<Complex64> = (0..m).map(|r| Complex64::new(u[(r, j)], u[(r + m, j)])).collect();
        let norm = v.iter().map(|z| z.norm_sqr()).sum::<f64>().sqrt();
        out.push((s[j], v.into_iter().map(|z| z / norm).collect()));
    }
    Some(out)
}

/// Candidates (rad/s, ascending) for the frequencies where an eigenvalue of `Φ(jω) + εI`
/// vanishes, for the system `(A, B, C)` in the variable `s/ω₀` (`A/ω₀`, `B` and `C` over
/// `√ω₀`): the eigenvalues near the imaginary axis ([`AXIS`]) of the Hamiltonian matrix
/// `[[A − B C/ε, B Bᵀ/ε], [−Cᵀ C/ε, −Aᵀ + Cᵀ Bᵀ/ε]]`, ε = 2·[`NEGATIVE`]; `None` when the
/// eigensolver fails.
fn hamiltonian_crossings(am: &Mat<f64>, bm: &Mat<f64>, cm: &Mat<f64>, w0: f64) -> Option<Vec<f64>> {
    let n = am.nrows();
    let eps = 2.0 * NEGATIVE;
    let bc = bm * cm;
    let bbt = bm * bm.transpose();
    let ctc = cm.transpose() * cm;
    let ham = Mat::<f64>::from_fn(2 * n, 2 * n, |r, s| match (r < n, s < n) {
        (true, true) => am[(r, s)] - bc[(r, s)] / eps,
        (true, false) => bbt[(r, s - n)] / eps,
        (false, true) => -ctc[(r - n, s)] / eps,
        (false, false) => -am[(s - n, r - n)] + bc[(s - n, r - n)] / eps,
    });
    let eig: Vec<Complex64> =
        ham.eigenvalues().ok()?.into_iter().map(|z| Complex64::new(z.re, z.im)).collect();
    let mut out = Vec::new();
    for (p, &lambda) in eig.iter().enumerate() {
        let mag = lambda.norm();
        // Farther than 10⁶ ω₀ concerns no simulation.
        if !(mag > 1e-6 && mag < 1e6 && lambda.im > 0.0) {
            continue;
        }
        // The eigenvalues of a real Hamiltonian matrix come as λ, −λ̄ (with their conjugates):
        // one off the axis has its mirror among the others, one on it is its own. The 1/ε in
        // the matrix (‖H‖ 1e9 and more) moves a computed imaginary eigenvalue off the axis by
        // far more than rounding of a well-scaled matrix would (1e-2 relative on the FPSO),
        // but it still has no mirror: a candidate however far it lies.
        let mirror = Complex64::new(-lambda.re, lambda.im);
        let paired =
            eig.iter().enumerate().any(|(q, &mu)| q != p && (mu - mirror).norm() < lambda.re.abs());
        if lambda.re.abs() <= AXIS * mag || !paired {
            out.push(mag * w0);
        }
    }
    out.sort_by(f64::total_cmp);
    out.dedup_by(|a, b| (*a - *b).abs() <= 1e-9 * b.abs());
    Some(out)
}

impl Group<'_> {
    fn m(&self) -> usize {
        self.dofs.len()
    }

    /// `S H(ω) S`, row-major, local DOFs.
    fn hermitian(&self, omega: f64) -> Vec<Complex64> {
        let m = self.m();
        let mut k = vec![Complex64::new(0.0, 0.0); m * m];
        if let (Some((ss, _)), Some(eval)) = (self.system, &self.eval) {
            let full = eval(omega);
            let n = ss.n_inputs;
            for (i, &di) in self.dofs.iter().enumerate() {
                for (j, &dj) in self.dofs.iter().enumerate() {
                    k[i * m + j] = full[di * n + dj] * self.inv_sqrt[i] * self.inv_sqrt[j];
                }
            }
        }
        for &(i, j, p) in &self.entries {
            k[i * m + j] = self.model.couplings[p].model.kernel.eval_jw(omega)
                * self.inv_sqrt[i]
                * self.inv_sqrt[j];
        }
        hermitian_part(&k, m)
    }

    fn min_eigenvalue(&self, omega: f64) -> f64 {
        hermitian_eigenvalues(&self.hermitian(omega), self.m())
            .and_then(|e| e.first().copied())
            .unwrap_or(f64::NAN)
    }

    /// Whether `λ_min(S H(ω) S) < −NEGATIVE`: whether `S H S + NEGATIVE·I` has no Cholesky
    /// factor (a fraction of the work of the eigenvalues, which only the bands' worst values
    /// need); `None` when `H` is not finite.
    fn negative(&self, omega: f64) -> Option<bool> {
        let m = self.m();
        let mut h = self.hermitian(omega);
        if h.iter().any(|z| !(z.re.is_finite() && z.im.is_finite())) {
            return None;
        }
        for d in 0..m {
            h[d * m + d].re += NEGATIVE;
        }
        // h = L Lᴴ in place, L in the lower triangle (row-major).
        for j in 0..m {
            let mut pivot = h[j * m + j].re;
            for k in 0..j {
                pivot -= h[j * m + k].norm_sqr();
            }
            if pivot <= 0.0 {
                return Some(true);
            }
            let l = pivot.sqrt();
            for i in j + 1..m {
                let mut x = h[i * m + j];
                for k in 0..j {
                    x -= h[i * m + k] * h[j * m + k].conj();
                }
                h[i * m + j] = x / l;
            }
            h[j * m + j] = Complex64::new(l, 0.0);
        }
        Some(false)
    }

    /// [`Self::negative`] for the scans: a frequency where `H` is not finite counts as not
    /// negative (the probe of its interval then finds it).
    fn scan_negative(&self, omega: f64) -> bool {
        self.negative(omega).unwrap_or(false)
    }

    /// Frequencies where `λ_min` crosses `−NEGATIVE`, from sign changes on a logarithmic grid
    /// refined by bisection (for groups too large for the Hamiltonian's eigenvalues).
    fn grid_crossings(&self) -> Vec<f64> {
        self.search(GRID_POINTS, &[], 40)
    }

    /// The crossings of `−NEGATIVE`, ascending: every sign change of [`Self::scan_negative`]
    /// on `scan_points` over six decades about the typical frequency and on
    /// [`LOW_SCAN_POINTS`] over the six decades below them, and in a window of
    /// [`WINDOW_POINTS`] within a factor `1 ± WINDOW` of each of `candidates`, bisected
    /// `bisections` times; with the candidates whose window shows no sign change.
    fn search(&self, scan_points: usize, candidates: &[f64], bisections: usize) -> Vec<f64> {
        let typical = self.typical_frequency();
        // Six decades about the typical frequency, and six more below them: a band that
        // reaches ω → 0 and ends there is found on the second, which the Hamiltonian's
        // eigenvalues that close to the origin do not find reliably.
        let mut windows: Vec<Vec<f64>> = vec![
            fdi_fit::log_grid(typical * 1e-9, typical * 1e-3, LOW_SCAN_POINTS),
            fdi_fit::log_grid(typical * 1e-3, typical * 1e3, scan_points),
        ];
        // The scans come first, then one window per candidate.
        let scans = windows.len();
        windows.extend(
            candidates
                .iter()
                .map(|&c| fdi_fit::log_grid(c / (1.0 + WINDOW), c * (1.0 + WINDOW), WINDOW_POINTS)),
        );
        let points: Vec<f64> = windows.iter().flatten().copied().collect();
        let negative = self.each(&points, SCAN_CHUNK, |w| self.scan_negative(w));
        let mut brackets: Vec<(f64, f64, bool)> = Vec::new();
        let mut kept = Vec::new();
        let mut start = 0;
        for (j, w) in windows.iter().enumerate() {
            let v = &negative[start..start + w.len()];
            start += w.len();
            let before = brackets.len();
            for q in 1..w.len() {
                if v[q - 1] != v[q] {
                    brackets.push((w[q - 1], w[q], v[q - 1]));
                }
            }
            if j >= scans && brackets.len() == before {
                kept.push(candidates[j - scans]);
            }
        }
        let mut out =
            self.each(&brackets, 1, |(a, b, a_negative)| self.bisect(a, b, a_negative, bisections));
        out.extend(kept);
        out.sort_by(f64::total_cmp);
        out.dedup_by(|a, b| (*a - *b).abs() <= 1e-9 * b.abs());
        out
    }

    /// The crossing of `−NEGATIVE` in `[a, b]`, where [`Self::scan_negative`] is `a_negative`
    /// at `a` and not at `b`: `steps` geometric bisections.
    fn bisect(&self, mut a: f64, mut b: f64, a_negative: bool, steps: usize) -> f64 {
        for _ in 0..steps {
            let mid = (a * b).sqrt();
            if self.scan_negative(mid) == a_negative { a = mid } else { b = mid }
        }
        (a * b).sqrt()
    }

    /// `f` of each of `items`, in order: on the worker threads, in tasks of at least
    /// `min_len` items, when the group is tested in parallel (each value is computed alone, so
    /// the results are those of the serial loop).
    fn each<T: Copy + Sync, R: Send, F: Fn(T) -> R + Sync>(
        &self,
        items: &[T],
        min_len: usize,
        f: F,
    ) -> Vec<R> {
        if self.parallel && items.len() > min_len {
            use rayon::prelude::*;
            items.par_iter().with_min_len(min_len).map(|&x| f(x)).collect()
        } else {
            items.iter().map(|&x| f(x)).collect()
        }
    }

    fn n_states(&self) -> usize {
        if let Some((ss, _)) = self.system {
            return ss.n_states;
        }
        self.entries.iter().map(|&(_, _, p)| self.model.couplings[p].model.order).sum()
    }

    /// The frequencies (rad/s, ascending) that bound the negative bands: where `λ_min`
    /// crosses `−NEGATIVE`, found about the Hamiltonian's candidates ([`Self::candidates`])
    /// and on a scan; `None` when the eigensolver fails. Groups larger than
    /// [`MAX_EXACT_STATES`] are scanned finely instead ([`Self::grid_crossings`]).
    ///
    /// The candidates are not the crossings themselves: the 1/ε in the Hamiltonian (‖H‖ about
    /// 1e9 with balanced `B` and `C`, 1e15 for a compact realisation whose `B` is 1e-3 where
    /// its `C` is 1e3) moves its imaginary eigenvalues by up to 3 % (relative) on the FPSO,
    /// and scatters them entirely on such a realisation. So each candidate only says where
    /// to look: `λ_min + NEGATIVE` is evaluated at [`WINDOW_POINTS`] frequencies within a
    /// factor `1 ± WINDOW` of it, and on [`SCAN_POINTS`] over six decades about the group's
    /// typical frequency, and every sign change there is bisected. A candidate whose window
    /// shows none (a crossing of another eigenvalue, or a false candidate) is kept as it is: it
    /// only splits an interval in two.
    fn crossings(&self) -> Option<Vec<f64>> {
        if self.n_states() > MAX_EXACT_STATES {
            return Some(self.grid_crossings());
        }
        let candidates = self.candidates()?;
        Some(self.search(SCAN_POINTS, &candidates, BISECTIONS))
    }

    /// The Hamiltonian's candidate crossings, rad/s, ascending; `None` when the eigensolver
    /// fails.
    fn candidates(&self) -> Option<Vec<f64>> {
        if let Some((ss, w0)) = self.system {
            return self.system_crossings(ss, w0);
        }
        let m = self.m();
        let blocks: Vec<(usize, usize, crate::StateSpace)> = self
            .entries
            .iter()
            .map(|&(i, k, p)| (i, k, self.model.couplings[p].model.to_state_space()))
            .collect();
        let n: usize = blocks.iter().map(|b| b.2.n_states).sum();
        // ω₀: geometric mean of the pole magnitudes.
        let mut log_sum = 0.0;
        let mut count = 0usize;
        for &(_, _, p) in &self.entries {
            for z in &self.model.couplings[p].model.poles {
                if z.norm() > 0.0 {
                    log_sum += z.norm().ln();
                    count += 1;
                }
            }
        }
        let w0 = if count > 0 { (log_sum / count as f64).exp() } else { 1.0 };
        let root_w0 = w0.sqrt();
        let mut bm = Mat::<f64>::zeros(n, m);
        let mut cm = Mat::<f64>::zeros(m, n);
        let mut am = Mat::<f64>::zeros(n, n);
        let mut off = 0;
        for (i, k, ss) in &blocks {
            let ns = ss.n_states;
            for r in 0..ns {
                for s in 0..ns {
                    am[(off + r, off + s)] = ss.a[r * ns + s] / w0;
                }
                bm[(off + r, *k)] = ss.b[r] * self.inv_sqrt[*k] / root_w0;
                cm[(*i, off + r)] = ss.c[r] * self.inv_sqrt[*i] / root_w0;
            }
            off += ns;
        }
        hamiltonian_crossings(&am, &bm, &cm, w0)
    }

    /// [`Self::crossings`] of a whole system: `A/ω₀`, and the columns of `B` and rows of `C` of
    /// the group's DOFs, scaled.
    fn system_crossings(&self, ss: &StateSpace, w0: f64) -> Option<Vec<f64>> {
        let (n, m, nd) = (ss.n_states, self.m(), ss.n_inputs);
        let root_w0 = w0.sqrt();
        let am = Mat::<f64>::from_fn(n, n, |r, c| ss.a[r * n + c] / w0);
        let bm = Mat::<f64>::from_fn(n, m, |r, j| {
            ss.b[r * nd + self.dofs[j]] * self.inv_sqrt[j] / root_w0
        });
        let cm = Mat::<f64>::from_fn(m, n, |i, c| {
            ss.c[self.dofs[i] * n + c] * self.inv_sqrt[i] / root_w0
        });
        hamiltonian_crossings(&am, &bm, &cm, w0)
    }

    /// The negative bands from the crossings.
    fn bands(&self, crossings: &[f64]) -> Vec<MimoBand> {
        let mut edges = vec![0.0];
        edges.extend_from_slice(crossings);
        edges.push(f64::INFINITY);
        let probe = |lo: f64, hi: f64| -> f64 {
            match (lo > 0.0, hi.is_finite()) {
                (true, true) => (lo * hi).sqrt(),
                (false, true) => 0.5 * hi,
                (true, false) => 2.0 * lo,
                (false, false) => 1.0,
            }
        };
        let mut bands: Vec<MimoBand> = Vec::new();
        // Whether the previous interval was negative: then this one continues its band.
        let mut previous = false;
        for w in edges.windows(2) {
            let (lo, hi) = (w[0], w[1]);
            let probe_w =
                if lo == 0.0 && !hi.is_finite() { self.typical_frequency() } else { probe(lo, hi) };
            // A probe where `H` is not finite is a band, whose worst value is then NaN: an error.
            if self.negative(probe_w) == Some(false) {
                previous = false;
                continue;
            }
            match bands.last_mut() {
                Some(b) if previous => b.hi = hi,
                _ => bands.push(MimoBand { lo, hi, omega_worst: probe_w, worst: 0.0 }),
            }
            previous = true;
        }
        let edges: Vec<(f64, f64)> = bands.iter().map(|b| (b.lo, b.hi)).collect();
        let worst = self.each(&edges, 1, |(lo, hi)| self.worst_in(lo, hi));
        for (b, (w, v)) in bands.iter_mut().zip(worst) {
            b.omega_worst = w;
            b.worst = v;
        }
        bands
    }

    fn typical_frequency(&self) -> f64 {
        if let Some((_, w0)) = self.system {
            return w0;
        }
        let mut log_sum = 0.0;
        let mut count = 0;
        for &(_, _, p) in &self.entries {
            let (lo, hi) = self.model.couplings[p].model.omega_range;
            if lo > 0.0 && hi > 0.0 {
                log_sum += 0.5 * (lo.ln() + hi.ln());
                count += 1;
            }
        }
        if count > 0 { (log_sum / count as f64).exp() } else { 1.0 }
    }

    /// The smallest eigenvalue over `[lo, hi]`: a log scan and golden section about its best.
    fn worst_in(&self, lo: f64, hi: f64) -> (f64, f64) {
        let lo_s = if lo > 0.0 { lo } else { hi.min(self.typical_frequency()) * 1e-3 };
        let hi_s = if hi.is_finite() { hi } else { lo_s.max(self.typical_frequency()) * 1e3 };
        let (a0, b0) = (lo_s.ln(), hi_s.ln());
        let n =
            (((b0 - a0) / WORST_STEP).ceil() as usize).clamp(WORST_MIN_POINTS, WORST_MAX_POINTS);
        let pts: Vec<f64> = (0..=n).map(|j| (a0 + (b0 - a0) * j as f64 / n as f64).exp()).collect();
        let vals = self.each(&pts, SCAN_CHUNK, |w| self.min_eigenvalue(w));
        // Golden section about each of the three lowest local minima of the scan.
        let mut minima: Vec<usize> = (0..=n)
            .filter(|&j| (j == 0 || vals[j] <= vals[j - 1]) && (j == n || vals[j] <= vals[j + 1]))
            .collect();
        minima.sort_by(|&x, &y| vals[x].total_cmp(&vals[y]));
        let mut best =
            (pts[minima.first().copied().unwrap_or(0)], vals[minima.first().copied().unwrap_or(0)]);
        let g = 0.5 * (5f64.sqrt() - 1.0);
        let f = |x: f64| self.min_eigenvalue(x.exp());
        let golden = |j: usize| {
            let mut a = pts[j.saturating_sub(1)].ln();
            let mut b = pts[(j + 1).min(n)].ln();
            let (mut c, mut d) = (b - g * (b - a), a + g * (b - a));
            let (mut fc, mut fd) = (f(c), f(d));
            for _ in 0..60 {
                if b - a <= WORST_TOLERANCE {
                    break;
                }
                if fc < fd {
                    b = d;
                    d = c;
                    fd = fc;
                    c = b - g * (b - a);
                    fc = f(c);
                } else {
                    a = c;
                    c = d;
                    fc = fd;
                    d = a + g * (b - a);
                    fd = f(d);
                }
            }
            let w = (0.5 * (a + b)).exp();
            (w, self.min_eigenvalue(w))
        };
        let starts: Vec<usize> = minima.iter().take(3).copied().collect();
        for (w, v) in self.each(&starts, 1, golden) {
            if v < best.1 {
                best = (w, v);
            }
        }
        best
    }
}

/// The exact whole-matrix passivity test of `model`, eigenvalues relative to the DOF scales
/// `scale` (`scale[d]` for DOF d; a missing or non-positive scale counts as 1).
///
/// Returns `None` when the test means nothing ([`testable_dofs`]) or a group of coupled DOFs
/// has more than [`MAX_TEST_DOFS`] (bounded work: each evaluation is an eigenproblem of twice
/// that size).
///
/// # Errors
///
/// [`RadiationError::Eigensolver`] when QZ or a Hermitian eigenproblem fails.
pub fn test(model: &MatrixModel, scale: &[f64]) -> Result<Option<MimoTest>, RadiationError> {
    test_in(model, scale, false)
}

/// [`test()`], the groups of coupled DOFs (independent eigenproblems: a ship's symmetric and
/// antisymmetric DOFs are two) tested in parallel when `parallel` is set.
pub(crate) fn test_in(
    model: &MatrixModel,
    scale: &[f64],
    parallel: bool,
) -> Result<Option<MimoTest>, RadiationError> {
    test_beside(model, scale, parallel, || ()).0
}

/// [`test_in`], with `beside` run on the worker threads during the test when `parallel` is
/// set (after it otherwise): the work that does not depend on the test, scheduled behind the
/// groups' eigenproblems so that those start first, one per idle thread.
pub(crate) fn test_beside<R: Send>(
    model: &MatrixModel,
    scale: &[f64],
    parallel: bool,
    beside: impl FnOnce() -> R + Send,
) -> (Result<Option<MimoTest>, RadiationError>, R) {
    let Some(dofs) = testable_dofs(model) else { return (Ok(None), beside()) };
    let groups = groups(model, scale, parallel);
    if groups.iter().any(|g| g.m() > MAX_TEST_DOFS) {
        return (Ok(None), beside());
    }
    /// A group's crossings and bands.
    type Found = Option<(Vec<f64>, Vec<MimoBand>)>;
    let one = |g: &Group<'_>| -> Found {
        let c = g.crossings()?;
        let b = g.bands(&c);
        Some((c, b))
    };
    let mut results: Vec<Found> = (0..groups.len()).map(|_| None).collect();
    let side = if parallel {
        // Largest first: each group's eigenproblem is one serial task, and a thief takes the
        // oldest job of this thread's queue. So the other groups are queued in descending size,
        // then `beside`, while this thread takes the largest group; a thread free of its group
        // takes the next one, or `beside`.
        let mut order: Vec<usize> = (0..groups.len()).collect();
        order.sort_by_key(|&g| std::cmp::Reverse(groups[g].n_states()));
        let mut slots: Vec<Option<&mut Found>> = results.iter_mut().map(Some).collect();
        let (one, groups) = (&one, &groups);
        rayon::scope(|s| {
            for &g in order.iter().skip(1) {
                if let Some(slot) = slots[g].take() {
                    s.spawn(move |_| *slot = one(&groups[g]));
                }
            }
            let largest = order.first().and_then(|&g| Some((g, slots[g].take()?)));
            let run_largest = || {
                if let Some((g, slot)) = largest {
                    *slot = one(&groups[g]);
                }
            };
            rayon::join(run_largest, beside).1
        })
    } else {
        for (slot, g) in results.iter_mut().zip(&groups) {
            *slot = one(g);
        }
        beside()
    };
    (finish(&groups, dofs, results), side)
}

/// The whole-matrix result from each group's crossings and bands (`None`: its eigensolver
/// failed): the bands of different groups that overlap merged.
fn finish(
    groups: &[Group<'_>],
    dofs: Vec<usize>,
    results: Vec<Option<(Vec<f64>, Vec<MimoBand>)>>,
) -> Result<Option<MimoTest>, RadiationError> {
    let mut crossings = Vec::new();
    let mut bands: Vec<MimoBand> = Vec::new();
    let exact = groups.iter().all(|g| g.n_states() <= MAX_EXACT_STATES);
    for r in results {
        let (c, b) = r.ok_or(RadiationError::Eigensolver { omega: f64::NAN })?;
        bands.extend(b);
        crossings.extend(c);
    }
    crossings.sort_by(f64::total_cmp);
    bands.sort_by(|a, b| a.lo.total_cmp(&b.lo));
    // Bands of different groups that overlap are one band of the whole matrix.
    let mut merged: Vec<MimoBand> = Vec::new();
    for b in bands {
        match merged.last_mut() {
            Some(m) if b.lo <= m.hi => {
                m.hi = m.hi.max(b.hi);
                if b.worst < m.worst {
                    m.worst = b.worst;
                    m.omega_worst = b.omega_worst;
                }
            }
            _ => merged.push(b),
        }
    }
    if merged.iter().any(|b| !b.worst.is_finite()) {
        return Err(RadiationError::Eigensolver { omega: f64::NAN });
    }
    Ok(Some(MimoTest { dofs, passive: merged.is_empty(), bands: merged, crossings, exact }))
}

/// The exact whole-matrix passivity test of a state-space system `ss` (inputs the DOF
/// velocities, outputs the memory forces, `D = 0`), on the DOFs `dofs` (zero-based) as one
/// group, eigenvalues relative to `scale` as in [`test()`]. `None` when `dofs` is empty, names a
/// DOF the system does not have, or has more than [`MAX_TEST_DOFS`].
///
/// # Errors
///
/// [`RadiationError::Eigensolver`] when an eigenproblem fails.
pub fn test_system(
    ss: &StateSpace,
    dofs: &[usize],
    scale: &[f64],
) -> Result<Option<MimoTest>, RadiationError> {
    let square = ss.n_inputs == ss.n_outputs;
    if !square
        || dofs.is_empty()
        || dofs.len() > MAX_TEST_DOFS
        || dofs.iter().any(|&d| d >= ss.n_inputs)
    {
        return Ok(None);
    }
    // Only the states these DOFs drive and see: a diagonal of a column realisation is tested on
    // its column's states, not the whole system's.
    let sub = ss.restricted(dofs);
    let ss = &sub;
    let named = dofs;
    if ss.n_states == 0 {
        // No state reaches these DOFs: K is D there, zero for fdi's strictly proper kernels.
        let passive = ss.d.iter().all(|v| v.abs() <= 0.0);
        if passive {
            let (bands, crossings) = (Vec::new(), Vec::new());
            return Ok(Some(MimoTest {
                dofs: named.to_vec(),
                passive,
                bands,
                crossings,
                exact: true,
            }));
        }
    }
    let local: Vec<usize> = (0..dofs.len()).collect();
    let scale: Vec<f64> = dofs.iter().map(|&d| scale.get(d).copied().unwrap_or(f64::NAN)).collect();
    let (dofs, scale) = (&local[..], &scale[..]);
    let poles = ss.eigenvalues().map_err(|_| RadiationError::Eigensolver { omega: f64::NAN })?;
    let magnitudes: Vec<f64> = poles.iter().map(|z| z.norm()).filter(|&m| m > 0.0).collect();
    let w0 = if magnitudes.is_empty() {
        1.0
    } else {
        (magnitudes.iter().map(|m| m.ln()).sum::<f64>() / magnitudes.len() as f64).exp()
    };
    let empty = MatrixModel {
        n_dofs: ss.n_inputs,
        couplings: Vec::new(),
        zero_couplings: Vec::new(),
        skipped: Vec::new(),
        failures: Vec::new(),
    };
    let group = Group {
        dofs: dofs.to_vec(),
        entries: Vec::new(),
        model: &empty,
        inv_sqrt: dofs.iter().map(|&d| positive_scale(scale.get(d).copied())).collect(),
        system: Some((ss, w0)),
        eval: Some(Box::new(ss.evaluator())),
        parallel: false,
    };
    let exact = group.n_states() <= MAX_EXACT_STATES;
    let crossings = group.crossings().ok_or(RadiationError::Eigensolver { omega: f64::NAN })?;
    let bands = group.bands(&crossings);
    if bands.iter().any(|b| !b.worst.is_finite()) {
        return Err(RadiationError::Eigensolver { omega: f64::NAN });
    }
    Ok(Some(MimoTest { dofs: named.to_vec(), passive: bands.is_empty(), bands, crossings, exact }))
}

/// The smallest relative eigenvalue of the data's Hermitian part, `K = B + jω(A − A∞)` with each
/// coupling's A∞ from its model, over the frequencies `usable(f)` says every coupling of the
/// model was fitted to (couplings without a model count as zero).
pub fn data_level(
    data: &MatrixData,
    model: &MatrixModel,
    scale: &[f64],
    usable: &dyn Fn(usize, usize, usize) -> bool,
) -> Option<DataLevel> {
    let mut best: Option<DataLevel> = None;
    for g in groups(model, scale, false) {
        let m = g.m();
        for (f, &w) in data.omega().iter().enumerate() {
            let coupling_ok = g.entries.iter().all(|&(_, _, p)| {
                let c = &model.couplings[p];
                usable(c.i, c.k, f)
            });
            if !coupling_ok {
                continue;
            }
            let mut k = vec![Complex64::new(0.0, 0.0); m * m];
            for &(i, j, p) in &g.entries {
                let c = &model.couplings[p];
                let a = data.added_mass(c.i, c.k)[f] - c.model.a_inf;
                let b = data.damping(c.i, c.k)[f];
                k[i * m + j] = Complex64::new(b, w * a) * g.inv_sqrt[i] * g.inv_sqrt[j];
            }
            let Some(v) =
                hermitian_eigenvalues(&hermitian_part(&k, m), m).and_then(|e| e.first().copied())
            else {
                continue;
            };
            if best.is_none_or(|b| v < b.min) {
                best = Some(DataLevel { omega: w, min: v });
            }
        }
    }
    best
}

/// One coupling's perturbation basis: `δK(jω) = Σₗ θₗ (jω/w)ˡ / Q(jω)`, `θ = T y`.
struct Basis {
    /// Index of the coupling in the model.
    p: usize,
    w: f64,
    /// `T`, `(n − 1) × r`, row-major.
    t: Vec<f64>,
    n_theta: usize,
    r: usize,
    /// Offset of its `y` in the stacked unknowns.
    offset: usize,
}

impl Basis {
    /// `δK(jω)` per unknown `y` (the columns of `T` applied to `φ`).
    fn response(&self, model: &MatrixModel, omega: f64) -> Vec<Complex64> {
        let phi = self.phi(model, omega);
        (0..self.r)
            .map(|j| phi.iter().enumerate().map(|(l, ph)| ph * self.t[l * self.r + j]).sum())
            .collect()
    }

    /// `φₗ(jω)`, `l = 1 … n − 1`.
    fn phi(&self, model: &MatrixModel, omega: f64) -> Vec<Complex64> {
        let q = model.couplings[self.p].model.kernel.den.eval_jw(omega);
        let x = Complex64::new(0.0, omega / self.w);
        let mut pw = x;
        (0..self.n_theta)
            .map(|_| {
                let v = pw / q;
                pw *= x;
                v
            })
            .collect()
    }
}

/// The equalities every passive matrix model needs, as `z = z_p + N w`: `K'(0)` (= `p₁/q₀`) and
/// the leading numerator coefficient (`K ~ p_{n−1}/s` as `s → ∞`, `Q` monic) equal in `(i, k)`
/// and `(k, i)`, and zero for a coupling whose transpose has no model. An antisymmetric part of
/// `K(jω)` of order `ω` (or `1/ω`) outweighs the symmetric `ω²` (or `1/ω²`) near 0 (or ∞), so
/// without these no finite set of constraints could make the matrix passive. Returns `z_p`, the
/// minimum-norm solution, and `N`, an orthonormal basis of the null space of the equalities.
fn asymptote_equalities(
    model: &MatrixModel,
    bases: &[Basis],
    n_y: usize,
) -> Result<(Vec<f64>, Mat<f64>), RadiationError> {
    // (row over y, value the original model has) of p₁/q₀ and of p_{n−1}.
    let ends = |p: usize| -> [(Vec<f64>, f64); 2] {
        let kern = &model.couplings[p].model.kernel;
        let num = kern.num.coeffs();
        let q0 = kern.den.coeffs().first().copied().unwrap_or(1.0);
        let n = model.couplings[p].model.order;
        let p1 = num.get(1).copied().unwrap_or(0.0);
        let lead = num.get(n - 1).copied().unwrap_or(0.0);
        let (mut r0, mut r1) = (vec![0.0; n_y], vec![0.0; n_y]);
        if let Some(bs) = bases.iter().find(|b| b.p == p) {
            let last = bs.n_theta - 1;
            for j in 0..bs.r {
                r0[bs.offset + j] = bs.t[j] / bs.w / q0;
                r1[bs.offset + j] = bs.t[last * bs.r + j] / bs.w.powi(bs.n_theta as i32);
            }
        }
        [(r0, p1 / q0), (r1, lead)]
    };
    let mut rows: Vec<Vec<f64>> = Vec::new();
    let mut f: Vec<f64> = Vec::new();
    for (p, c) in model.couplings.iter().enumerate() {
        if c.i == c.k {
            continue;
        }
        let transpose = model.couplings.iter().position(|t| t.i == c.k && t.k == c.i);
        match transpose {
            Some(q) if q < p => continue,
            Some(q) => {
                for (a, b) in ends(p).into_iter().zip(ends(q)) {
                    rows.push(a.0.iter().zip(&b.0).map(|(x, y)| x - y).collect());
                    f.push(b.1 - a.1);
                }
            }
            None => {
                for a in ends(p) {
                    rows.push(a.0);
                    f.push(-a.1);
                }
            }
        }
    }
    // Unit rows; rows that touch no parameter (both couplings without a basis) are dropped.
    let mut keep = Vec::new();
    for (r, row) in rows.iter_mut().enumerate() {
        let norm = row.iter().map(|x| x * x).sum::<f64>().sqrt();
        if norm > 0.0 {
            row.iter_mut().for_each(|x| *x /= norm);
            f[r] /= norm;
            keep.push(r);
        }
    }
    if keep.is_empty() || n_y == 0 {
        return Ok((vec![0.0; n_y], Mat::<f64>::identity(n_y, n_y)));
    }
    let e = Mat::<f64>::from_fn(n_y.max(keep.len()), n_y, |r, c| {
        if r < keep.len() { rows[keep[r]][c] } else { 0.0 }
    });
    let svd = e.svd().map_err(|_| RadiationError::Eigensolver { omega: f64::NAN })?;
    let (u, sig, v) = (svd.U(), svd.S(), svd.V());
    // V is square (n_y × n_y); its columns with a singular value above the tolerance span the
    // rows of E, the others its null space (whatever order the SVD returns them in).
    let n_sig = n_y.min(e.nrows());
    let smax = (0..n_sig).map(|j| sig[j]).fold(0.0, f64::max);
    let range: Vec<usize> = (0..n_sig).filter(|&j| sig[j] > 1e-10 * smax).collect();
    let null_cols: Vec<usize> = (0..n_y).filter(|j| !range.contains(j)).collect();
    let mut z_p = vec![0.0; n_y];
    for &j in &range {
        let ut_f: f64 = (0..keep.len()).map(|r| u[(r, j)] * f[keep[r]]).sum();
        for c in 0..n_y {
            z_p[c] += v[(c, j)] * ut_f / sig[j];
        }
    }
    let null = Mat::<f64>::from_fn(n_y, null_cols.len(), |c, j| v[(c, null_cols[j])]);

    Ok((z_p, null))
}

/// The samples of one coupling, for the cost and the R².
pub struct CouplingSamples<'a> {
    /// Force DOF.
    pub i: usize,
    /// Motion DOF.
    pub k: usize,
    /// The indices into `data.omega()` the coupling was fitted to.
    pub kept: &'a [usize],
}

/// Makes `model` passive as a whole matrix (relative eigenvalues `≥ target`), changing the
/// numerators of its couplings as little as the R² measure allows (see the [module](self)
/// documentation); the poles stay. `samples` gives each coupling's fitted samples (a coupling
/// without an entry keeps its model). Each changed coupling gets its R² and, for diagonals,
/// its exact passivity report recomputed.
///
/// # Errors
///
/// [`RadiationError::Eigensolver`] when the exact test fails numerically.
pub fn enforce(
    model: &mut MatrixModel,
    data: &MatrixData,
    samples: &[CouplingSamples<'_>],
    scale: &[f64],
    target: f64,
) -> Result<MimoEnforcement, RadiationError> {
    enforce_in(model, data, samples, scale, target, false)
}

/// [`enforce`], each round's exact test run on its groups in parallel when `parallel` is set
/// ([`test_in`]; the test is most of enforcement's cost).
pub(crate) fn enforce_in(
    model: &mut MatrixModel,
    data: &MatrixData,
    samples: &[CouplingSamples<'_>],
    scale: &[f64],
    target: f64,
    parallel: bool,
) -> Result<MimoEnforcement, RadiationError> {
    let before: Vec<(f64, f64)> =
        model.couplings.iter().map(|c| (c.model.r2_a, c.model.r2_b)).collect();
    let original: Vec<Polynomial> =
        model.couplings.iter().map(|c| c.model.kernel.num.clone()).collect();
    // Per coupling: the whitening of its cost.
    let mut bases: Vec<Basis> = Vec::new();
    let mut offset = 0;
    for (p, c) in model.couplings.iter().enumerate() {
        let Some(s) = samples.iter().find(|s| s.i == c.i && s.k == c.k) else { continue };
        let n = c.model.order;
        if n < 2 || s.kept.is_empty() {
            continue;
        }
        let n_theta = n - 1;
        let w = {
            let mags: Vec<f64> =
                c.model.poles.iter().map(|z| z.norm()).filter(|&m| m > 0.0).collect();
            if mags.is_empty() {
                1.0
            } else {
                (mags.iter().map(|m| m.ln()).sum::<f64>() / mags.len() as f64).exp()
            }
        };
        let omega: Vec<f64> = s.kept.iter().map(|&f| data.omega()[f]).collect();
        let a: Vec<f64> = s.kept.iter().map(|&f| data.added_mass(c.i, c.k)[f]).collect();
        let b: Vec<f64> = s.kept.iter().map(|&f| data.damping(c.i, c.k)[f]).collect();
        let ss = |x: &[f64]| {
            let mean = x.iter().sum::<f64>() / x.len() as f64;
            let v: f64 = x.iter().map(|y| (y - mean) * (y - mean)).sum();
            let mag: f64 = x.iter().map(|y| y * y).sum();
            if v > 1e-12 * mag { v } else { mag.max(f64::MIN_POSITIVE) }
        };
        let (wa, wb) = (1.0 / ss(&a).sqrt(), 1.0 / ss(&b).sqrt());
        let basis = Basis { p, w, t: Vec::new(), n_theta, r: 0, offset: 0 };
        let rows = 2 * omega.len();
        let mut cost = Mat::<f64>::zeros(rows, n_theta);
        for (f, &wf) in omega.iter().enumerate() {
            for (l, v) in basis.phi(model, wf).into_iter().enumerate() {
                cost[(2 * f, l)] = v.re * wb;
                cost[(2 * f + 1, l)] = if wf > 0.0 { v.im / wf * wa } else { 0.0 };
            }
        }
        let svd = cost.thin_svd().map_err(|_| RadiationError::Eigensolver { omega: f64::NAN })?;
        let (v, sig) = (svd.V(), svd.S());
        let smax = (0..n_theta).map(|j| sig[j]).fold(0.0, f64::max);
        let keep: Vec<usize> =
            (0..n_theta).filter(|&j| sig[j] > 1e-10 * smax && sig[j] > 0.0).collect();
        let r = keep.len();
        let mut t = vec![0.0; n_theta * r];
        for l in 0..n_theta {
            for (jj, &j) in keep.iter().enumerate() {
                t[l * r + jj] = v[(l, j)] / sig[j];
            }
        }
        bases.push(Basis { t, r, offset, ..basis });
        offset += r;
    }
    let n_y = offset;
    let (z_p, null) = asymptote_equalities(model, &bases, n_y)?;
    let mut z = vec![0.0; n_y];
    let mut rows: Vec<Vec<f64>> = Vec::new();
    let mut rhs: Vec<f64> = Vec::new();
    let mut rounds = 0;
    let mut n_constraints = 0;
    let mut success = false;
    let apply = |model: &mut MatrixModel, z: &[f64]| {
        for bs in &bases {
            let mut num = original[bs.p].coeffs().to_vec();
            num.resize(bs.n_theta + 1, 0.0);
            let mut scale_l = 1.0;
            for l in 0..bs.n_theta {
                scale_l /= bs.w;
                let theta: f64 = (0..bs.r).map(|j| bs.t[l * bs.r + j] * z[bs.offset + j]).sum();
                num[l + 1] += theta * scale_l;
            }
            num[0] = 0.0;
            model.couplings[bs.p].model.kernel.num = Polynomial::new(num);
        }
    };
    for round in 0..=MAX_ROUNDS {
        let t = test_in(model, scale, parallel)?;
        let Some(t) = t else {
            success = true;
            break;
        };
        let violating: Vec<&MimoBand> =
            t.bands.iter().filter(|b| b.worst < target - NEGATIVE).collect();
        // The diagonals stay passive on their own (exact SISO test): with a negative target the
        // matrix test alone would let them go below zero.
        let diagonal_cuts: Vec<(usize, f64)> = bases
            .iter()
            .filter(|bs| model.couplings[bs.p].i == model.couplings[bs.p].k)
            .filter_map(|bs| {
                let rep = check_passivity(&model.couplings[bs.p].model.kernel, &[]).ok()?;
                let worst = rep.min_re_k?;
                Some((bs.p, worst.omega))
            })
            .collect();
        if violating.is_empty() && diagonal_cuts.is_empty() {
            success = true;
            break;
        }
        if round == MAX_ROUNDS || n_y == 0 {
            break;
        }
        rounds = round + 1;
        let points = cut_points(violating.iter().copied());
        // Cuts `vᴴ S H(z) S v ≥ target + margin` with `v` an eigenvector of the current model at
        // each point: `H` is affine in `z`, so each cut is exact and stays valid in every later
        // round (a cutting-plane method for the convex set `H(z) ⪰ target`).
        for &w in &points {
            // `δK` of every coupling per unknown y at w, once for all its eigenvectors.
            let responses: Vec<Vec<Complex64>> =
                bases.iter().map(|bs| bs.response(model, w)).collect();
            for g in groups(model, scale, false) {
                let m = g.m();
                let h = g.hermitian(w);
                // The margin is relative to the size of H here: near ω = 0 and ∞ every
                // eigenvalue is small, and an absolute margin would demand a large change.
                let size = (0..m).map(|d| h[d * m + d].norm()).fold(0.0, f64::max);
                let margin = MARGIN * size;
                let Some(eig) = hermitian_eigen(&h, m) else { continue };
                for (lambda, v) in eig.into_iter().filter(|e| e.0 < target + KEEP) {
                    let mut row = vec![0.0; n_y];
                    for (bs, response) in bases.iter().zip(&responses) {
                        let Some(&(li, lk, _)) = g.entries.iter().find(|e| e.2 == bs.p) else {
                            continue;
                        };
                        let weight = v[li].conj() * v[lk] * g.inv_sqrt[li] * g.inv_sqrt[lk];
                        for (j, r) in response.iter().enumerate() {
                            row[bs.offset + j] += (weight * r).re;
                        }
                    }
                    let gz: f64 = row.iter().zip(&z).map(|(a, b)| a * b).sum();
                    rhs.push(target + margin - lambda + gz);
                    rows.push(row);
                }
            }
        }
        for &(p, w) in &diagonal_cuts {
            let c = &model.couplings[p];
            let d = positive_scale(scale.get(c.i).copied()).powi(2);
            let Some(bs) = bases.iter().find(|b| b.p == p) else { continue };
            let mut row = vec![0.0; n_y];
            for (j, r) in bs.response(model, w).iter().enumerate() {
                row[bs.offset + j] = r.re * d;
            }
            let kw = c.model.kernel.eval_jw(w);
            let value = kw.re * d;
            let gz: f64 = row.iter().zip(&z).map(|(a, b)| a * b).sum();
            rhs.push(MARGIN * kw.norm() * d - value + gz);
            rows.push(row);
        }
        n_constraints = rows.len();
        // z = z_p + N w: the equalities hold, and ‖z‖² = ‖z_p‖² + ‖w‖² (z_p ⊥ range N).
        let g = Mat::<f64>::from_fn(rows.len(), n_y, |r, c| rows[r][c]);
        let gn = &g * &null;
        let h: Vec<f64> = (0..rows.len())
            .map(|r| rhs[r] - (0..n_y).map(|c| rows[r][c] * z_p[c]).sum::<f64>())
            .collect();
        let Some(w) = nnls::ldp(&gn, &h) else { break };
        z = (0..n_y)
            .map(|c| z_p[c] + (0..null.ncols()).map(|j| null[(c, j)] * w[j]).sum::<f64>())
            .collect();
        apply(model, &z);
    }
    // Recompute what the numerators decide.
    let mut changes = Vec::with_capacity(model.couplings.len());
    for (p, c) in model.couplings.iter_mut().enumerate() {
        let changed = bases.iter().any(|b| b.p == p && (0..b.r).any(|j| z[b.offset + j] != 0.0));
        let mut relative_change = 0.0;
        if changed {
            if let Some(s) = samples.iter().find(|s| s.i == c.i && s.k == c.k) {
                let omega: Vec<f64> = s.kept.iter().map(|&f| data.omega()[f]).collect();
                let rec = reconstruct_kernel(&c.model.kernel, c.model.a_inf, &omega);
                let a: Vec<f64> = s.kept.iter().map(|&f| data.added_mass(c.i, c.k)[f]).collect();
                let b: Vec<f64> = s.kept.iter().map(|&f| data.damping(c.i, c.k)[f]).collect();
                c.model.r2_a = r_squared(&a, &rec.added_mass);
                c.model.r2_b = r_squared(&b, &rec.damping);
                let old =
                    crate::RationalFunction::new(original[p].clone(), c.model.kernel.den.clone());
                let (mut dn, mut kn) = (0.0, 0.0);
                for (&w, knew) in omega.iter().zip(&rec.kernel) {
                    let ko = old.eval_jw(w);
                    dn += (knew - ko).norm_sqr();
                    kn += ko.norm_sqr();
                }
                relative_change = if kn > 0.0 { (dn / kn).sqrt() } else { 0.0 };
            }
            if c.i == c.k && c.model.passivity.is_some() {
                c.model.passivity = check_passivity(&c.model.kernel, &[]).ok();
            }
        }
        changes.push(CouplingChange {
            i: c.i,
            k: c.k,
            r2_a: (before[p].0, c.model.r2_a),
            r2_b: (before[p].1, c.model.r2_b),
            relative_change,
        });
    }
    Ok(MimoEnforcement { target, rounds, constraints: n_constraints, success, changes })
}

/// The frequencies of a round of cuts about `bands`: each band's worst, and two more inside
/// it, so that a wide band is not pushed up at one frequency only.
pub(crate) fn cut_points<'a>(bands: impl IntoIterator<Item = &'a MimoBand>) -> Vec<f64> {
    let mut points = Vec::new();
    for b in bands {
        points.push(b.omega_worst);
        if b.lo > 0.0 {
            let hi = if b.hi.is_finite() { b.hi } else { 16.0 * b.lo.max(b.omega_worst) };
            points.push(b.lo.powf(0.75) * hi.powf(0.25));
            points.push(b.lo.powf(0.25) * hi.powf(0.75));
        } else if b.hi.is_finite() {
            points.push(0.5 * b.hi);
            points.push(0.125 * b.hi);
        }
    }
    points
}

/// Whole-matrix passivity as a matrix fit ran it: the test, the data's level and what
/// enforcement did.
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub struct WholeMatrix {
    /// The DOF scales `dₖ` of the relative eigenvalues (the peak of each diagonal damping).
    pub scale: Vec<f64>,
    /// The test of the models as the per-coupling identification left them.
    pub before: MimoTest,
    /// The data's own level over the samples the couplings were fitted to.
    pub data: Option<DataLevel>,
    /// The level the models are held to: 0, or (a little below) the data's own level when the
    /// data are not passive beyond [`DATA_TOLERANCE`].
    pub target: f64,
    /// What enforcement did, when it ran.
    pub enforcement: Option<MimoEnforcement>,
    /// The test after enforcement, when it ran and was applied.
    pub after: Option<MimoTest>,
    /// Enforcement that was not applied because it cost a coupling more than [`MAX_LOSS`] of
    /// `min(R²_A, R²_B)` below the R² threshold: that coupling, its value before and after.
    pub rejected: Option<((usize, usize), f64, f64)>,
}

impl WholeMatrix {
    /// The test of the final models.
    pub fn test(&self) -> &MimoTest {
        self.after.as_ref().unwrap_or(&self.before)
    }

    /// Whether the final models pass the test at [`target`](Self::target).
    pub fn acceptable(&self) -> bool {
        self.test().worst().is_none_or(|(_, v)| v >= self.target - NEGATIVE)
    }
}

/// The most whole-matrix enforcement may lower a coupling's `min(R²_A, R²_B)` below the
/// smaller of its own value and the R² threshold; enforcement that costs more is not applied
/// (a model that no longer fits its data is no better than a slightly non-passive one).
pub const MAX_LOSS: f64 = 0.02;

/// Data whose relative eigenvalue is below `−DATA_TOLERANCE` are not passive beyond what solver
/// rounding explains; enforcement then stops at their level instead of 0.
pub const DATA_TOLERANCE: f64 = 1e-3;

/// The smallest relative eigenvalue of the model's Hermitian part at each of `omega` (rad/s),
/// over the DOFs of the identified couplings (NaN where an eigenproblem fails).
pub fn min_eigenvalues(model: &MatrixModel, scale: &[f64], omega: &[f64]) -> Vec<f64> {
    let groups = groups(model, scale, false);
    omega
        .iter()
        .map(|&w| groups.iter().map(|g| g.min_eigenvalue(w)).fold(f64::INFINITY, f64::min))
        .collect()
}
