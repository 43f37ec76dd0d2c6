//! Dense real least squares for the small tall problems of rational fitting (public, because
//! fdi-radiation's structured refinement solves the same kind of problems) (a few hundred rows,
//! at most a few dozen columns): column equilibration, Householder QR, and faer's SVD as the
//! fallback when the equilibrated matrix is numerically rank deficient.
//!
//! Why a Householder loop here rather than faer's `Qr`: the fitter solves thousands of
//! problems of size about 200 × 10 per identification, and faer's general QR, built for large
//! blocked factorisations with overflow-safe three-accumulator norms, spends most of its time in
//! that machinery at this size (19 µs for 200 × 8 against about 3 µs here, measured with the
//! `fit` benchmark). After equilibration every column has unit norm, so plain sums of squares
//! cannot overflow, and the simple algorithm is backward stable as usual. faer keeps the hard
//! part: the SVD for rank-deficient systems and every eigenvalue problem.

use std::cell::RefCell;

use faer::Mat;

/// Condition estimate beyond which the QR solution is replaced by the minimum-norm truncated-SVD
/// solution: past it, the system is rank deficient to working precision.
pub const QR_CONDITION_LIMIT: f64 = 1e13;

/// Relative singular-value cut-off of the SVD fallback.
pub const SVD_CUTOFF: f64 = 1e-13;

/// A dense column-major matrix being assembled for a least-squares solve.
#[derive(Debug, Clone)]
pub struct Dense {
    rows: usize,
    cols: usize,
    data: Vec<f64>,
}

impl Dense {
    /// A `rows × cols` matrix of zeros.
    pub fn zeros(rows: usize, cols: usize) -> Self {
        Dense { rows, cols, data: vec![0.0; rows * cols] }
    }

    /// A `rows × cols` matrix from its entries in column-major order (column `j` is
    /// `data[j * rows..(j + 1) * rows]`), for callers that write every entry: no zeroing pass.
    ///
    /// # Panics
    ///
    /// If `data.len() != rows * cols` (a caller bug).
    pub fn from_col_major(rows: usize, cols: usize, data: Vec<f64>) -> Self {
        assert_eq!(data.len(), rows * cols, "Dense::from_col_major: {rows} × {cols} entries");
        Dense { rows, cols, data }
    }

    /// Column `j`, to fill a matrix column by column (contiguous writes).
    ///
    /// # Panics
    ///
    /// If `j >= cols` (a caller bug).
    pub fn col_mut(&mut self, j: usize) -> &mut [f64] {
        assert!(j < self.cols, "Dense::col_mut: column {j} of {}", self.cols);
        &mut self.data[j * self.rows..(j + 1) * self.rows]
    }

    /// Sets entry `(i, j)`.
    #[inline]
    pub fn set(&mut self, i: usize, j: usize, v: f64) {
        self.data[j * self.rows + i] = v;
    }
}

/// Result of one least-squares solve.
#[derive(Debug, Clone)]
pub struct Solution {
    /// Minimiser of `‖A x - b‖`.
    pub x: Vec<f64>,
    /// Condition-number estimate of the column-equilibrated matrix.
    pub condition: f64,
    /// Numerical rank (`cols` unless the SVD fallback truncated).
    pub rank: usize,
}

/// Solves `min ‖A x - b‖₂` for a tall matrix (rows ≥ cols).
///
/// Columns are scaled to unit 2-norm before factorisation (and the solution unscaled), which
/// removes the spread of magnitudes between powers of `ω` in monomial bases. The condition
/// estimate is `max|Rᵢᵢ| / min|Rᵢᵢ|`; above [`QR_CONDITION_LIMIT`] the exact condition comes from
/// faer's SVD and the solution is the minimum-norm one over the singular values above
/// [`SVD_CUTOFF`] times the largest. Returns `None` if non-finite values appear.
///
/// The SVD is that of the triangular factor `R` (`cols × cols`), not of `A`: with `A = Q R`,
/// `A` and `R` have the same singular values and right singular vectors, and the least-squares
/// problem reduces to `R x ≈ (Qᵀ b)₁..cols`. Householder QR is backward stable, so this loses
/// nothing against an SVD of `A`, and it is much cheaper.
pub fn solve(mut a: Dense, b: &[f64]) -> Option<Solution> {
    let (rows, cols) = (a.rows, a.cols);
    let mut rhs = b.to_vec();
    let mut scale = vec![1.0; cols];
    let mut diag = vec![0.0; cols];
    let mut x = vec![0.0; cols];
    let (condition, rank) =
        solve_slices(&mut a.data, rows, cols, &mut rhs, &mut scale, &mut diag, &mut x)?;
    Some(Solution { x, condition, rank })
}

/// Reusable buffers for [`solve`]'s problems: an iteration that solves a least-squares problem
/// every step assembles it in [`Workspace::system`] and solves it with [`Workspace::solve`], with
/// no allocation once the buffers have grown to the largest size seen. The results are those
/// of [`solve`], bit for bit.
#[derive(Debug, Clone, Default)]
pub struct Workspace {
    rows: usize,
    cols: usize,
    a: Vec<f64>,
    rhs: Vec<f64>,
    scale: Vec<f64>,
    diag: Vec<f64>,
    x: Vec<f64>,
}

impl Workspace {
    /// An empty workspace; buffers grow on first use.
    pub fn new() -> Self {
        Self::default()
    }

    /// The matrix (column-major, column `j` at `j * rows..(j + 1) * rows`) and the right-hand
    /// side of a `rows × cols` problem, to be filled by the caller: every entry must be written,
    /// the buffers keep whatever the previous problem left in them.
    pub fn system(&mut self, rows: usize, cols: usize) -> (&mut [f64], &mut [f64]) {
        self.rows = rows;
        self.cols = cols;
        // Grown, never shrunk: problems of two sizes alternate (SK's step and its numerator),
        // and a shrunk buffer would be zeroed again each time it grows back.
        if self.a.len() < rows * cols {
            self.a.resize(rows * cols, 0.0);
        }
        if self.rhs.len() < rows {
            self.rhs.resize(rows, 0.0);
        }
        (&mut self.a[..rows * cols], &mut self.rhs[..rows])
    }

    /// Solves the problem last set up by [`Workspace::system`] as [`solve`] does (the matrix and
    /// right-hand side are overwritten); returns `(condition, rank)`, the minimiser in
    /// [`Workspace::x`], or `None` if non-finite values appear.
    pub fn solve(&mut self) -> Option<(f64, usize)> {
        let (rows, cols) = (self.rows, self.cols);
        self.scale.clear();
        self.scale.resize(cols, 1.0);
        self.diag.clear();
        self.diag.resize(cols, 0.0);
        self.x.clear();
        self.x.resize(cols, 0.0);
        solve_slices(
            &mut self.a[..rows * cols],
            rows,
            cols,
            &mut self.rhs[..rows],
            &mut self.scale,
            &mut self.diag,
            &mut self.x,
        )
    }

    /// The minimiser found by the last [`Workspace::solve`].
    pub fn x(&self) -> &[f64] {
        &self.x
    }
}

/// Sizes of solve counted separately by [`take_solve_counts`]; further sizes share the last slot.
const COUNTED_SIZES: usize = 16;

thread_local! {
    /// `(rows, cols, count)` of the solves on this thread since the last [`take_solve_counts`].
    static SOLVES: RefCell<[(usize, usize, u64); COUNTED_SIZES]> =
        const { RefCell::new([(0, 0, 0); COUNTED_SIZES]) };
}

/// Counts one solve of size `rows × cols`.
fn count_solve(rows: usize, cols: usize) {
    SOLVES.with_borrow_mut(|counts| {
        let slot = counts
            .iter()
            .position(|&(r, c, n)| n == 0 || (r, c) == (rows, cols))
            .unwrap_or(COUNTED_SIZES - 1);
        let entry = &mut counts[slot];
        if entry.2 == 0 {
            *entry = (rows, cols, 0);
        }
        entry.2 += 1;
    });
}

/// The least-squares solves (QR factorisations: [`solve`], [`Workspace::solve`],
/// [`Factored::refactor`] and each damped solve) this thread has done since the last call, as
/// `(rows, cols, count)` in order of first appearance, and resets the count. For benchmarks
/// that compare a fit with the cost of its solves; more than 16 distinct sizes are lumped
/// into the 16th.
pub fn take_solve_counts() -> Vec<(usize, usize, u64)> {
    SOLVES.with_borrow_mut(|counts| {
        let taken = counts.iter().copied().filter(|c| c.2 > 0).collect();
        *counts = [(0, 0, 0); COUNTED_SIZES];
        taken
    })
}

/// [`solve`] on caller-owned buffers: `a` (column-major `rows × cols`) and `rhs` are
/// overwritten, `scale` must hold ones and `diag` and `x` zeros (`cols` entries each); the
/// minimiser goes to `x`. Returns `(condition, rank)`.
fn solve_slices(
    a: &mut [f64],
    rows: usize,
    cols: usize,
    rhs: &mut [f64],
    scale: &mut [f64],
    diag: &mut [f64],
    x: &mut [f64],
) -> Option<(f64, usize)> {
    count_solve(rows, cols);
    factorise_slices(a, rows, cols, rhs, scale, diag);
    let (mut dmax, mut dmin) = (0.0f64, f64::INFINITY);
    for d in diag.iter() {
        dmax = dmax.max(d.abs());
        dmin = dmin.min(d.abs());
    }
    let estimate = if dmin > 0.0 { dmax / dmin } else { f64::INFINITY };
    if estimate.is_finite() && estimate <= QR_CONDITION_LIMIT {
        // Back substitution R x = Qᵀ b; R's strict upper part is in `a`, its diagonal in `diag`.
        for j in (0..cols).rev() {
            let mut acc = rhs[j];
            for (k, xk) in x.iter().enumerate().skip(j + 1) {
                acc -= a[k * rows + j] * xk;
            }
            x[j] = acc / diag[j];
        }
        for (xj, s) in x.iter_mut().zip(scale.iter()) {
            *xj *= s;
        }
        if x.iter().all(|v| v.is_finite()) {
            return Some((estimate, cols));
        }
    }
    let sol = svd_solve(a, rows, cols, diag, &rhs[..cols], scale)?;
    x.copy_from_slice(&sol.x);
    Some((sol.condition, sol.rank))
}

/// The QR factorisation of a column-equilibrated tall matrix `A` with `Qᵀ b`, kept to solve the
/// damped problems `min ‖A x − b‖² + λ ‖D x‖²` of Levenberg–Marquardt for several `λ`, where `D`
/// holds the column norms of `A` (Marquardt's scaling). Each damped solve is a small
/// `2n × n` least-squares problem `[R; √λ I] y ≈ [Qᵀb; 0]` in the equilibrated variables
/// `y = D x`, instead of a new factorisation of the tall matrix.
#[derive(Debug, Clone, Default)]
pub struct Factored {
    cols: usize,
    /// `R`, upper triangular, column-major `cols × cols`.
    r: Vec<f64>,
    /// `Qᵀ b`; its first `cols` entries are the ones the damped solves use.
    c: Vec<f64>,
    /// `1 / ‖A_j‖` (1 for a zero column).
    scale: Vec<f64>,
    /// `R`'s diagonal during the factorisation.
    diag: Vec<f64>,
}

impl Factored {
    /// Factorises `a` (rows ≥ cols) with right-hand side `b`.
    pub fn new(mut a: Dense, b: &[f64]) -> Self {
        Self::new_in_place(&mut a, b)
    }

    /// As [`Factored::new`], factorising `a` in place: its entries are overwritten (with the
    /// reflectors), so that an iteration that rebuilds its matrix every step needs no copy.
    pub fn new_in_place(a: &mut Dense, b: &[f64]) -> Self {
        let mut f = Factored::default();
        f.refactor(a, b);
        f
    }

    /// As [`Factored::new_in_place`], into `self`'s buffers: an iteration that factorises a new
    /// Jacobian every step keeps one `Factored` and allocates nothing once it has grown.
    pub fn refactor(&mut self, a: &mut Dense, b: &[f64]) {
        let (rows, cols) = (a.rows, a.cols);
        debug_assert!(rows >= cols && b.len() == rows);
        self.cols = cols;
        self.c.clear();
        self.c.extend_from_slice(b);
        self.scale.clear();
        self.scale.resize(cols, 1.0);
        self.diag.clear();
        self.diag.resize(cols, 0.0);
        count_solve(rows, cols);
        factorise_slices(&mut a.data, rows, cols, &mut self.c, &mut self.scale, &mut self.diag);
        self.r.clear();
        self.r.resize(cols * cols, 0.0);
        for j in 0..cols {
            for i in 0..j {
                self.r[j * cols + i] = a.data[j * rows + i];
            }
            self.r[j * cols + j] = self.diag[j];
        }
        self.c.truncate(cols);
    }

    /// Minimiser of `‖A x − b‖² + λ ‖D x‖²` (`λ ≥ 0`), or `None` if non-finite values appear.
    pub fn solve_damped(&self, lambda: f64) -> Option<Vec<f64>> {
        let mut ws = Workspace::new();
        self.solve_damped_in(lambda, &mut ws).map(<[f64]>::to_vec)
    }

    /// As [`Factored::solve_damped`], in the buffers of `ws` (the result borrows them).
    pub fn solve_damped_in<'w>(&self, lambda: f64, ws: &'w mut Workspace) -> Option<&'w [f64]> {
        let n = self.cols;
        let (m, rhs) = ws.system(2 * n, n);
        m.fill(0.0);
        for j in 0..n {
            let col = &mut m[j * 2 * n..(j + 1) * 2 * n];
            col[..=j].copy_from_slice(&self.r[j * n..j * n + j + 1]);
            col[n + j] = lambda.sqrt();
        }
        rhs[..n].copy_from_slice(&self.c);
        rhs[n..].fill(0.0);
        ws.solve()?;
        for (yj, s) in ws.x.iter_mut().zip(&self.scale) {
            *yj *= s;
        }
        Some(&ws.x)
    }
}

/// Equilibrates and factorises the column-major `rows × cols` matrix `a` (rows ≥ cols) in place,
/// applying the reflections to `rhs`: `a` receives the reflectors below the diagonal and `R`'s
/// strict upper part above it, `diag` `R`'s diagonal, `scale` (ones on entry) the column scaling
/// `1 / ‖A_j‖`.
fn factorise_slices(
    a: &mut [f64],
    rows: usize,
    cols: usize,
    rhs: &mut [f64],
    scale: &mut [f64],
    diag: &mut [f64],
) {
    debug_assert!(rows >= cols && rhs.len() == rows && a.len() == rows * cols);
    // The kernel runs with the widest SIMD instruction set the processor has (AVX2 on most
    // x86-64), chosen at run time; the paths differ only in rounding.
    pulp::Arch::new().dispatch(Qr { a, rows, cols, rhs, scale, diag });
}

/// The equilibration and QR kernel as a [`pulp::WithSimd`] operation, so that pulp compiles it
/// once per instruction set and runs the best one the processor has.
struct Qr<'a> {
    a: &'a mut [f64],
    rows: usize,
    cols: usize,
    rhs: &'a mut [f64],
    scale: &'a mut [f64],
    diag: &'a mut [f64],
}

impl pulp::WithSimd for Qr<'_> {
    type Output = ();

    #[inline(always)]
    fn with_simd<S: pulp::Simd>(self, simd: S) {
        let rows = self.rows;
        for (j, s) in self.scale.iter_mut().enumerate() {
            let col = &mut self.a[j * rows..(j + 1) * rows];
            let norm = dot(simd, col, col).sqrt();
            if norm > 0.0 && norm.is_finite() {
                *s = 1.0 / norm;
                for v in col.iter_mut() {
                    *v *= *s;
                }
            }
        }
        householder_qr(simd, self.a, rows, self.cols, self.rhs, self.diag);
    }
}

/// In-place Householder QR of the column-major `rows × cols` matrix `a`, applying the
/// reflections to `rhs` as well. On return the strict upper triangle of `a` holds `R` without
/// its diagonal, which goes to `diag`.
#[inline(always)]
fn householder_qr<S: pulp::Simd>(
    simd: S,
    a: &mut [f64],
    rows: usize,
    cols: usize,
    rhs: &mut [f64],
    diag: &mut [f64],
) {
    for j in 0..cols {
        let (head, tail) = a.split_at_mut((j + 1) * rows);
        let v = &mut head[j * rows + j..(j + 1) * rows];
        let norm = dot(simd, v, v).sqrt();
        if norm == 0.0 {
            diag[j] = 0.0;
            continue;
        }
        let alpha = if v[0] > 0.0 { -norm } else { norm };
        v[0] -= alpha;
        let vnorm2 = dot(simd, v, v);
        diag[j] = alpha;
        if vnorm2 == 0.0 {
            continue;
        }
        let beta = 2.0 / vnorm2;
        let len = rows - j;
        // The columns to the right two at a time: `v` is read once for both, and each column
        // sees the same operations in the same order as alone (the same bits).
        let right = cols - j - 1;
        for c in (0..right / 2).map(|p| 2 * p) {
            let (first, second) = tail[c * rows..(c + 2) * rows].split_at_mut(rows);
            let (x, y) = (&mut first[j..j + len], &mut second[j..j + len]);
            let (dx, dy) = dot2(simd, v, x, y);
            axpy2(simd, (-(beta * dx), x), (-(beta * dy), y), v);
        }
        if right % 2 == 1 {
            let c = right - 1;
            let col = &mut tail[c * rows + j..c * rows + j + len];
            let s = beta * dot(simd, v, col);
            axpy(simd, -s, v, col);
        }
        let r = &mut rhs[j..];
        let s = beta * dot(simd, v, r);
        axpy(simd, -s, v, r);
    }
}

/// Dot product in SIMD registers of the processor's width, with four independent
/// accumulators (a single chain would make a dot product of a hundred terms latency-bound).
#[inline(always)]
fn dot<S: pulp::Simd>(simd: S, a: &[f64], b: &[f64]) -> f64 {
    let (ha, ta) = S::as_simd_f64s(a);
    let (hb, tb) = S::as_simd_f64s(b);
    let zero = simd.splat_f64s(0.0);
    let mut acc = [zero; 4];
    let (ca, cb) = (ha.chunks_exact(4), hb.chunks_exact(4));
    let (ra, rb) = (ca.remainder(), cb.remainder());
    for (x, y) in ca.zip(cb) {
        for k in 0..4 {
            acc[k] = simd.mul_add_e_f64s(x[k], y[k], acc[k]);
        }
    }
    for (k, (x, y)) in ra.iter().zip(rb).enumerate() {
        acc[k] = simd.mul_add_e_f64s(*x, *y, acc[k]);
    }
    let total = simd.add_f64s(simd.add_f64s(acc[0], acc[1]), simd.add_f64s(acc[2], acc[3]));
    let tail: f64 = ta.iter().zip(tb).map(|(x, y)| x * y).sum();
    simd.reduce_sum_f64s(total) + tail
}

/// `(v · x, v · y)`, each summed exactly as [`dot`] sums it: one pass over `v`.
#[inline(always)]
fn dot2<S: pulp::Simd>(simd: S, v: &[f64], x: &[f64], y: &[f64]) -> (f64, f64) {
    let (hv, tv) = S::as_simd_f64s(v);
    let (hx, tx) = S::as_simd_f64s(x);
    let (hy, ty) = S::as_simd_f64s(y);
    let zero = simd.splat_f64s(0.0);
    let (mut ax, mut ay) = ([zero; 4], [zero; 4]);
    let (cv, cx, cy) = (hv.chunks_exact(4), hx.chunks_exact(4), hy.chunks_exact(4));
    let (rv, rx, ry) = (cv.remainder(), cx.remainder(), cy.remainder());
    for ((a, b), c) in cv.zip(cx).zip(cy) {
        for k in 0..4 {
            ax[k] = simd.mul_add_e_f64s(a[k], b[k], ax[k]);
            ay[k] = simd.mul_add_e_f64s(a[k], c[k], ay[k]);
        }
    }
    for (k, ((a, b), c)) in rv.iter().zip(rx).zip(ry).enumerate() {
        ax[k] = simd.mul_add_e_f64s(*a, *b, ax[k]);
        ay[k] = simd.mul_add_e_f64s(*a, *c, ay[k]);
    }
    let sum = |acc: [S::f64s; 4]| {
        simd.reduce_sum_f64s(
            simd.add_f64s(simd.add_f64s(acc[0], acc[1]), simd.add_f64s(acc[2], acc[3])),
        )
    };
    let tail_x: f64 = tv.iter().zip(tx).map(|(a, b)| a * b).sum();
    let tail_y: f64 = tv.iter().zip(ty).map(|(a, c)| a * c).sum();
    (sum(ax) + tail_x, sum(ay) + tail_y)
}

/// `x += α v` and `y += β v` (given as `(α, x)`, `(β, y)`), each exactly as [`axpy`] does it:
/// one pass over `v`.
#[inline(always)]
fn axpy2<S: pulp::Simd>(simd: S, (a, x): (f64, &mut [f64]), (b, y): (f64, &mut [f64]), v: &[f64]) {
    let (hv, tv) = S::as_simd_f64s(v);
    let (hx, tx) = S::as_mut_simd_f64s(x);
    let (hy, ty) = S::as_mut_simd_f64s(y);
    let (va, vb) = (simd.splat_f64s(a), simd.splat_f64s(b));
    for ((xv, yv), w) in hx.iter_mut().zip(hy.iter_mut()).zip(hv) {
        *xv = simd.mul_add_e_f64s(va, *w, *xv);
        *yv = simd.mul_add_e_f64s(vb, *w, *yv);
    }
    for ((xk, yk), w) in tx.iter_mut().zip(ty.iter_mut()).zip(tv) {
        *xk += a * w;
        *yk += b * w;
    }
}

/// `y += alpha x` in SIMD registers.
#[inline(always)]
fn axpy<S: pulp::Simd>(simd: S, alpha: f64, x: &[f64], y: &mut [f64]) {
    let (hx, tx) = S::as_simd_f64s(x);
    let (hy, ty) = S::as_mut_simd_f64s(y);
    let va = simd.splat_f64s(alpha);
    for (yv, xv) in hy.iter_mut().zip(hx) {
        *yv = simd.mul_add_e_f64s(va, *xv, *yv);
    }
    for (yk, xk) in ty.iter_mut().zip(tx) {
        *yk += alpha * xk;
    }
}

/// Minimum-norm truncated-SVD solution of `R x ≈ c` (faer's SVD of the `cols × cols` factor),
/// with `R`'s strict upper part in `qr` and its diagonal in `diag`, unscaled by `scale`.
fn svd_solve(
    qr: &[f64],
    rows: usize,
    cols: usize,
    diag: &[f64],
    c: &[f64],
    scale: &[f64],
) -> Option<Solution> {
    let r = Mat::<f64>::from_fn(cols, cols, |i, j| match i.cmp(&j) {
        std::cmp::Ordering::Less => qr[j * rows + i],
        std::cmp::Ordering::Equal => diag[i],
        std::cmp::Ordering::Greater => 0.0,
    });
    let svd = r.svd().ok()?;
    let (u, s, v) = (svd.U(), svd.S().column_vector(), svd.V());
    let smax = s[0];
    if smax.is_nan() || smax <= 0.0 || smax.is_infinite() {
        return None;
    }
    let mut x = vec![0.0; cols];
    let mut rank = 0;
    for k in 0..cols {
        let sk = s[k];
        if sk <= SVD_CUTOFF * smax {
            break;
        }
        rank += 1;
        let mut utc = 0.0;
        for (i, ci) in c.iter().enumerate() {
            utc += u[(i, k)] * ci;
        }
        let coef = utc / sk;
        for (j, xj) in x.iter_mut().enumerate() {
            *xj += coef * v[(j, k)];
        }
    }
    for (xj, s) in x.iter_mut().zip(scale) {
        *xj *= s;
    }
    let condition = smax / s[cols - 1].max(f64::MIN_POSITIVE);
    x.iter().all(|v| v.is_finite()).then_some(Solution { x, condition, rank })
}

#[cfg(test)]
mod tests {
    // Index loops build the small test matrices row by row.
    #![allow(clippy::needless_range_loop)]

    use super::{Dense, solve};

    #[test]
    fn solves_an_overdetermined_system_exactly_when_consistent() {
        // b = A [1, -2, 3] with a Vandermonde-like A.
        let rows = 20;
        let mut a = Dense::zeros(rows, 3);
        let mut b = vec![0.0; rows];
        for i in 0..rows {
            let t = 0.1 * i as f64;
            a.set(i, 0, 1.0);
            a.set(i, 1, t);
            a.set(i, 2, t * t * 100.0);
            b[i] = 1.0 - 2.0 * t + 300.0 * t * t;
        }
        let s = solve(a, &b).unwrap();
        for (x, e) in s.x.iter().zip([1.0, -2.0, 3.0]) {
            assert!((x - e).abs() < 1e-12, "{:?}", s.x);
        }
        assert_eq!(s.rank, 3);
    }

    #[test]
    fn least_squares_residual_is_orthogonal_to_the_columns() {
        let rows = 30;
        let mut a = Dense::zeros(rows, 2);
        let mut b = vec![0.0; rows];
        for i in 0..rows {
            let t = i as f64;
            a.set(i, 0, 1.0);
            a.set(i, 1, t);
            b[i] = (t * 0.7).sin();
        }
        let s = solve(a.clone(), &b).unwrap();
        for j in 0..2 {
            let dot: f64 =
                (0..rows).map(|i| a.data[j * rows + i] * (b[i] - s.x[0] - s.x[1] * i as f64)).sum();
            assert!(dot.abs() < 1e-10, "column {j}: {dot}");
        }
    }

    #[test]
    fn rank_deficient_system_falls_back_to_minimum_norm() {
        // Two identical columns: the minimum-norm solution splits the coefficient equally.
        let rows = 10;
        let mut a = Dense::zeros(rows, 2);
        let mut b = vec![0.0; rows];
        for i in 0..rows {
            a.set(i, 0, i as f64 + 1.0);
            a.set(i, 1, i as f64 + 1.0);
            b[i] = 2.0 * (i as f64 + 1.0);
        }
        let s = solve(a, &b).unwrap();
        assert_eq!(s.rank, 1);
        assert!((s.x[0] - 1.0).abs() < 1e-12 && (s.x[1] - 1.0).abs() < 1e-12, "{:?}", s.x);
    }

    /// The paired kernels against the single ones, under the instruction set the processor
    /// runs (AVX2 on most x86-64): the same bits, for lengths that exercise every remainder.
    struct Pairs;

    impl pulp::WithSimd for Pairs {
        type Output = Vec<(usize, bool)>;

        fn with_simd<S: pulp::Simd>(self, simd: S) -> Self::Output {
            let value = |k: usize, seed: f64| {
                ((k as f64 + 1.0) * seed).sin() * 10f64.powi(k as i32 % 7 - 3)
            };
            (0..70)
                .map(|len| {
                    let v: Vec<f64> = (0..len).map(|k| value(k, 0.731)).collect();
                    let x: Vec<f64> = (0..len).map(|k| value(k, 1.913)).collect();
                    let y: Vec<f64> = (0..len).map(|k| value(k, 2.377)).collect();
                    let (dx, dy) = super::dot2(simd, &v, &x, &y);
                    let same_dots = dx.to_bits() == super::dot(simd, &v, &x).to_bits()
                        && dy.to_bits() == super::dot(simd, &v, &y).to_bits();
                    let (mut x1, mut y1, mut x2, mut y2) = (x.clone(), y.clone(), x.clone(), y);
                    super::axpy(simd, -dx, &v, &mut x1);
                    super::axpy(simd, 0.37 * dy, &v, &mut y1);
                    super::axpy2(simd, (-dx, &mut x2), (0.37 * dy, &mut y2), &v);
                    let bits = |a: &[f64], b: &[f64]| {
                        a.iter().zip(b).all(|(p, q)| p.to_bits() == q.to_bits())
                    };
                    (len, same_dots && bits(&x1, &x2) && bits(&y1, &y2))
                })
                .collect()
        }
    }

    #[test]
    fn two_columns_at_a_time_give_the_bits_of_one_at_a_time() {
        let failed: Vec<usize> =
            pulp::Arch::new().dispatch(Pairs).into_iter().filter(|r| !r.1).map(|r| r.0).collect();
        assert!(failed.is_empty(), "lengths {failed:?}");
    }
}
