//! Compact realisations of the assembled radiation system by balanced truncation.
//!
//! The assembled MIMO system ([`MatrixModel::to_state_space`](crate::MatrixModel::to_state_space))
//! is the block sum of the per-coupling realisations: coupling `(i, k)` has its own states, so
//! poles shared by several couplings (the same hull resonance seen in surge, heave and pitch) are
//! paid for once per coupling. Balanced truncation finds a realisation of far lower order with
//! an a-priori error bound (Moore 1981; Glover 1984; the square-root method of Tombs and
//! Postlethwaite 1987):
//!
//! 1. **Gramians, exactly.** `A` is block diagonal (1×1 and 2×2 modal blocks, a larger block for a
//!    coupling realised in companion form), so `A P + P Aᵀ + B Bᵀ = 0` splits into one small
//!    Sylvester equation `Aᵢ Xᵢⱼ + Xᵢⱼ Aⱼᵀ = −(B Bᵀ)ᵢⱼ` per pair of blocks, each solved exactly by
//!    its Kronecker form (at most 4 × 4 for modal blocks; `nᵢ nⱼ` unknowns for a companion block);
//!    likewise `Aᵀ Q + Q A + Cᵀ C = 0`. Pairs whose right-hand side is zero have the zero solution
//!    (the operator is nonsingular for stable blocks): `P` couples only states driven by the same
//!    motion DOF, `Q` only states seen by the same force DOF. [`gramians`].
//! 2. **Square root balancing.** `P = L_c L_cᵀ`, `Q = L_o L_oᵀ` from symmetric eigendecompositions
//!    (eigenvalues below zero by roundoff clipped, so semidefinite Gramians of non-minimal systems
//!    are fine), `L_oᵀ L_c = Z Σ Yᵀ` (SVD); the Hankel singular values are `Σ`, and the order-`r`
//!    model is `T_l A T_r`, `T_l B`, `C T_r` with `T_r = L_c Y_r Σ_r^{-1/2}`,
//!    `T_l = Σ_r^{-1/2} Z_rᵀ L_oᵀ`. It is stable when `σ_r > σ_{r+1}` and satisfies
//!    `‖K − K_r‖_∞ ≤ 2 Σ_{j>r} σⱼ` ([`balance`], [`Balanced::truncate`]).
//! 3. **Physics.** Balanced truncation keeps `D = 0` and stability but not the exact zero of the
//!    kernel at `s = 0` (no memory force at constant velocity). [`zero_static_gain`] restores it
//!    by the minimum-norm change of `C`: with `X = −A_r⁻¹ B_r`, `K_r(0) = C_r X`, and
//!    `C_r ← C_r (I − X X⁺)` is the smallest (Frobenius) `δC` with `(C_r + δC) X = 0`. Balanced
//!    residualisation (singular perturbation) would keep `K(0)` exactly but gives `D ≠ 0`, which
//!    the Cummins kernel may not have.
//! 4. **Scaling.** Balanced truncation is not invariant to the scaling of inputs and outputs, and
//!    the entries of the radiation matrix differ by orders of magnitude (kg, kg·m, kg·m²). DOF `k`'s
//!    input and output are both multiplied by `sₖ = 1/√(max_ω |K_kk(jω)|)`, the peak of its
//!    diagonal kernel over the samples it was fitted to, so that `K̃ = S K S` has diagonal peaks of
//!    1 and off-diagonal entries of order 1 (for a passive matrix `|K_ik|² ≤ K_ii K_kk` in the
//!    Hermitian part); the reduction is done on `K̃` and undone (`B_r S⁻¹`, `S⁻¹ C_r`). The bound
//!    `2 Σ_{j>r} σⱼ` is for `K̃`: entry `(i, k)` of the error is at most that over `sᵢ sₖ`. A DOF
//!    without a fitted diagonal uses the peak of the couplings of its row and column.
//! 5. **Order.** [`compact`] looks for the smallest `r` at which every identified coupling keeps
//!    `min(R²_A, R²_B)` (of the reconstructed added mass and damping against the samples that
//!    coupling was fitted to, as [`identify`](crate::identify) computes them) within `tolerance`
//!    of the block sum's, and the caller's `accept` (a passivity test, in the pipeline) passes.
//!    Each order is tried by truncation alone, then with `C` re-estimated on the truncated
//!    poles (a least-squares problem per output; up to [`MAX_REFIT_STATES`] states). Orders are searched by bisection (an
//!    eigenproblem and a response per order tried, about 2 log₂ n of them instead of n): first
//!    for the R² rule alone, then upward from that order in doubling steps until `accept` passes
//!    too (bisecting back), and by a bisection of both rules over every order; the smaller
//!    result is kept. Neither rule is monotone in `r`, so an order a little above the smallest
//!    may be returned; never one that misses a requirement.
//!
//! Sans-IO and deterministic, like the rest of the crate.
//!
//! # References
//!
//! - B. C. Moore, "Principal component analysis in linear systems: controllability,
//!   observability, and model reduction", IEEE Trans. Automatic Control 26(1), 1981.
//! - K. Glover, "All optimal Hankel-norm approximations of linear multivariable systems and their
//!   L∞-error bounds", Int. J. Control 39(6), 1984.
//! - M. S. Tombs and I. Postlethwaite, "Truncated balanced realization of a stable non-minimal
//!   state-space system", Int. J. Control 46(4), 1987.

use faer::Mat;
use faer::Side;
use faer::linalg::solvers::Solve;
use fdi_fit::Complex64;

use crate::matrix::{MatrixData, MatrixModel};
use crate::model::r_squared;
use crate::statespace::{Realization, StateSpace};
use crate::{RadiationError, reconstruct_kernel};

/// The default tolerance of [`compact`]: a coupling's `min(R²_A, R²_B)` may drop by at most this.
pub const DEFAULT_TOLERANCE: f64 = 0.005;

/// The largest diagonal block of `A` [`gramians`] accepts (the largest companion block of a
/// coupling, [`MAX_ORDER`](crate::MAX_ORDER)); a pair of such blocks is a Kronecker system of
/// 1600 unknowns.
pub const MAX_BLOCK: usize = crate::MAX_ORDER;

/// How often [`compact`] re-estimates `C` at one order, the weights of the couplings that
/// miss their requirement multiplied by 4 each time.
const REFIT_ROUNDS: usize = 3;

/// [`compact`] re-estimates `C` only at orders of at most this many states: the least squares
/// per output grows with the states squared times the samples of every input (an 18-DOF array
/// spent 20 s of its 24 s there, at orders the column realisation beats anyway).
pub const MAX_REFIT_STATES: usize = 160;

/// Controllability and observability Gramians, `n × n`, row-major, symmetric.
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub struct Gramians {
    /// `P`: `A P + P Aᵀ + B Bᵀ = 0`.
    pub controllability: Vec<f64>,
    /// `Q`: `Aᵀ Q + Q A + Cᵀ C = 0`.
    pub observability: Vec<f64>,
}

/// The finest partition of a block-diagonal `A` (`n × n`, row-major) into contiguous diagonal
/// blocks, as `(start, size)`; a dense `A` is one block.
pub fn diagonal_blocks(n: usize, a: &[f64]) -> Vec<(usize, usize)> {
    let mut blocks = Vec::new();
    let mut start = 0;
    while start < n {
        let mut end = start + 1;
        let mut r = start;
        while r < end {
            if let Some(last) = (end..n).rev().find(|&c| a[r * n + c] != 0.0 || a[c * n + r] != 0.0)
            {
                end = last + 1;
            }
            r += 1;
        }
        blocks.push((start, end - start));
        start = end;
    }
    blocks
}

/// Solves `F X + X Gᵀ = −W` (`F` `p × p`, `G` `q × q`, `W` and `X` `p × q`, row-major) by its
/// Kronecker form `(F ⊗ I + I ⊗ G) vec(X) = −vec(W)` (row-major `vec`), LU with full pivoting.
fn sylvester(f: &[f64], p: usize, g: &[f64], q: usize, w: &[f64]) -> Option<Vec<f64>> {
    let nn = p * q;
    let x: Vec<f64> = if nn == 1 {
        vec![-w[0] / (f[0] + g[0])]
    } else {
        let m = Mat::<f64>::from_fn(nn, nn, |row, col| {
            let (r, c) = (row / q, row % q);
            let (t, u) = (col / q, col % q);
            let mut v = 0.0;
            if u == c {
                v += f[r * p + t];
            }
            if t == r {
                v += g[c * q + u];
            }
            v
        });
        let rhs = Mat::<f64>::from_fn(nn, 1, |row, _| -w[row]);
        let sol = m.full_piv_lu().solve(&rhs);
        (0..nn).map(|k| sol[(k, 0)]).collect()
    };
    x.iter().all(|v| v.is_finite()).then_some(x)
}

/// The diagonal block `(start, size)` of an `n × n` row-major matrix, optionally transposed.
fn block(a: &[f64], n: usize, (start, size): (usize, usize), transpose: bool) -> Vec<f64> {
    let mut out = vec![0.0; size * size];
    for r in 0..size {
        for c in 0..size {
            let v = a[(start + r) * n + start + c];
            if transpose {
                out[c * size + r] = v;
            } else {
                out[r * size + c] = v;
            }
        }
    }
    out
}

/// Solves `F X + X Fᵀ + W = 0` block pair by block pair for block-diagonal `F` (`A` or `Aᵀ`)
/// with `W = Σ_l v_l v_lᵀ` given by the rows `factor(state) = v(state)` (`width` columns).
fn lyapunov(
    a: &[f64],
    n: usize,
    blocks: &[(usize, usize)],
    transpose: bool,
    factor: &dyn Fn(usize, usize) -> f64,
    width: usize,
) -> Result<Vec<f64>, RadiationError> {
    let diag: Vec<Vec<f64>> = blocks.iter().map(|&b| block(a, n, b, transpose)).collect();
    // Which columns of the factor each block touches, to skip pairs with zero right-hand side.
    let touches: Vec<Vec<usize>> = blocks
        .iter()
        .map(|&(s, m)| (0..width).filter(|&l| (s..s + m).any(|r| factor(r, l) != 0.0)).collect())
        .collect();
    let mut x = vec![0.0; n * n];
    for (bi, &(si, ni)) in blocks.iter().enumerate() {
        for (bj, &(sj, nj)) in blocks.iter().enumerate().skip(bi) {
            let shared: Vec<usize> =
                touches[bi].iter().copied().filter(|l| touches[bj].contains(l)).collect();
            if shared.is_empty() {
                continue;
            }
            let mut w = vec![0.0; ni * nj];
            for r in 0..ni {
                for c in 0..nj {
                    w[r * nj + c] =
                        shared.iter().map(|&l| factor(si + r, l) * factor(sj + c, l)).sum();
                }
            }
            let sol =
                sylvester(&diag[bi], ni, &diag[bj], nj, &w).ok_or(RadiationError::Reduction {
                    reason: "singular Lyapunov equation (a pole on the imaginary axis?)",
                })?;
            for r in 0..ni {
                for c in 0..nj {
                    x[(si + r) * n + sj + c] = sol[r * nj + c];
                    x[(sj + c) * n + si + r] = sol[r * nj + c];
                }
            }
        }
    }
    Ok(x)
}

/// The Gramians of a stable system with block-diagonal `A`, solved exactly block pair by block
/// pair (module docs).
///
/// # Errors
///
/// [`RadiationError::Reduction`] if a diagonal block is larger than [`MAX_BLOCK`], has an
/// eigenvalue with a non-negative real part, or a block pair's Sylvester equation is singular.
pub fn gramians(ss: &StateSpace) -> Result<Gramians, RadiationError> {
    let n = ss.n_states;
    let blocks = diagonal_blocks(n, &ss.a);
    if blocks.iter().any(|b| b.1 > MAX_BLOCK) {
        return Err(RadiationError::Reduction {
            reason: "A is not block diagonal with small blocks",
        });
    }
    for &b in &blocks {
        let d = block(&ss.a, n, b, false);
        let stable = if b.1 == 1 {
            d[0] < 0.0
        } else {
            Mat::<f64>::from_fn(b.1, b.1, |r, c| d[r * b.1 + c])
                .eigenvalues()
                .is_ok_and(|e| e.iter().all(|p| p.re < 0.0))
        };
        if !stable {
            return Err(RadiationError::Reduction { reason: "the system is not stable" });
        }
    }
    let (m, p) = (ss.n_inputs, ss.n_outputs);
    let controllability = lyapunov(&ss.a, n, &blocks, false, &|r, l| ss.b[r * m + l], m)?;
    let observability = lyapunov(&ss.a, n, &blocks, true, &|r, l| ss.c[l * n + r], p)?;
    Ok(Gramians { controllability, observability })
}

/// A balanced realisation of a system, computed once and truncated at any order.
#[derive(Debug, Clone)]
pub struct Balanced {
    /// Hankel singular values, nonincreasing, one per state of the system.
    pub hankel: Vec<f64>,
    /// The numerical rank: states beyond it have Hankel values at roundoff and are never kept.
    pub rank: usize,
    system: StateSpace,
    /// `T_l`, `rank × n`.
    left: Mat<f64>,
    /// `T_r`, `n × rank`.
    right: Mat<f64>,
}

/// An order-`r` balanced truncation.
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub struct Truncation {
    /// The reduced system (`D = 0`, realisation [`Realization::Balanced`]).
    pub system: StateSpace,
    /// The a-priori bound `2 Σ_{j>r} σⱼ` on `max_ω σ_max(K(jω) − K_r(jω))`.
    pub bound: f64,
}

/// `L` with `L Lᵀ = S` for a symmetric positive semidefinite `S` (eigenvalues clipped at 0).
fn psd_factor(s: &[f64], n: usize) -> Result<Mat<f64>, RadiationError> {
    let mat = Mat::<f64>::from_fn(n, n, |r, c| 0.5 * (s[r * n + c] + s[c * n + r]));
    let evd = mat.self_adjoint_eigen(Side::Lower).map_err(|_| RadiationError::Reduction {
        reason: "Gramian eigensolver did not converge",
    })?;
    let (u, d) = (evd.U(), evd.S().column_vector());
    Ok(Mat::<f64>::from_fn(n, n, |r, c| u[(r, c)] * d[c].max(0.0).sqrt()))
}

/// Balances `ss` (stable, block-diagonal `A`) by the square-root method (module docs).
///
/// # Errors
///
/// As [`gramians`]; [`RadiationError::Reduction`] if an eigensolver or the SVD fails.
pub fn balance(ss: &StateSpace) -> Result<Balanced, RadiationError> {
    let n = ss.n_states;
    let g = gramians(ss)?;
    let lc = psd_factor(&g.controllability, n)?;
    let lo = psd_factor(&g.observability, n)?;
    let prod = lo.transpose() * &lc;
    let svd = prod
        .thin_svd()
        .map_err(|_| RadiationError::Reduction { reason: "SVD did not converge" })?;
    let s = svd.S().column_vector();
    let hankel: Vec<f64> = (0..n).map(|j| s[j]).collect();
    let top = hankel.first().copied().unwrap_or(0.0);
    let cut = top * f64::EPSILON * (n.max(1) as f64) * 10.0;
    let rank = hankel.iter().take_while(|&&v| v > cut && v > 0.0).count();
    let (z, y) = (svd.U(), svd.V());
    let mut right = &lc * y.subcols(0, rank);
    let mut left = z.subcols(0, rank).transpose() * lo.transpose();
    for (j, h) in hankel.iter().take(rank).enumerate() {
        let f = 1.0 / h.sqrt();
        right.col_mut(j).iter_mut().for_each(|v| *v *= f);
        left.row_mut(j).iter_mut().for_each(|v| *v *= f);
    }
    Ok(Balanced { hankel, rank, system: ss.clone(), left, right })
}

impl Balanced {
    /// `2 Σ_{j>r} σⱼ`, the bound on the error of the order-`r` truncation.
    pub fn bound(&self, r: usize) -> f64 {
        2.0 * self.hankel.iter().skip(r).sum::<f64>()
    }

    /// The order-`r` truncation (`r` at most [`rank`](Self::rank)).
    ///
    /// # Panics
    ///
    /// Panics if `r > rank` (caller bug).
    pub fn truncate(&self, r: usize) -> Truncation {
        assert!(r <= self.rank, "truncate: order {r} above the numerical rank {}", self.rank);
        let ss = &self.system;
        let (n, m, p) = (ss.n_states, ss.n_inputs, ss.n_outputs);
        let a = Mat::<f64>::from_fn(n, n, |i, j| ss.a[i * n + j]);
        let b = Mat::<f64>::from_fn(n, m, |i, j| ss.b[i * m + j]);
        let c = Mat::<f64>::from_fn(p, n, |i, j| ss.c[i * n + j]);
        let tl = self.left.subrows(0, r);
        let tr = self.right.subcols(0, r);
        let ar = tl * (&a * tr);
        let br = tl * &b;
        let cr = &c * tr;
        Truncation {
            system: StateSpace {
                n_states: r,
                n_inputs: m,
                n_outputs: p,
                a: (0..r * r).map(|k| ar[(k / r, k % r)]).collect(),
                b: (0..r * m).map(|k| br[(k / m, k % m)]).collect(),
                c: (0..p * r).map(|k| cr[(k / r, k % r)]).collect(),
                d: vec![0.0; p * m],
                realization: Realization::Balanced,
            },
            bound: self.bound(r),
        }
    }
}

/// `K(0) = −C A⁻¹ B + D` of a system with nonsingular `A`, `p × m` row-major (`None` if `A` is
/// singular to working precision).
pub fn static_gain(ss: &StateSpace) -> Option<Vec<f64>> {
    let x = static_states(ss)?;
    let (n, m, p) = (ss.n_states, ss.n_inputs, ss.n_outputs);
    Some(
        (0..p * m)
            .map(|k| {
                let (i, j) = (k / m, k % m);
                ss.d[k] + (0..n).map(|t| ss.c[i * n + t] * x[(t, j)]).sum::<f64>()
            })
            .collect(),
    )
}

/// `X = −A⁻¹ B`, the steady states under unit inputs.
fn static_states(ss: &StateSpace) -> Option<Mat<f64>> {
    let (n, m) = (ss.n_states, ss.n_inputs);
    let a = Mat::<f64>::from_fn(n, n, |i, j| -ss.a[i * n + j]);
    let b = Mat::<f64>::from_fn(n, m, |i, j| ss.b[i * m + j]);
    let x = a.full_piv_lu().solve(&b);
    (0..n).all(|i| (0..m).all(|j| x[(i, j)].is_finite())).then_some(x)
}

/// Restores `K(0) = 0` (with `D = 0`) by the minimum-norm change of `C`:
/// `C ← C (I − X X⁺)` with `X = −A⁻¹ B` (module docs). Returns the largest `|K_ik(0)|` before.
///
/// # Errors
///
/// [`RadiationError::Reduction`] if `A` is singular or the SVD of `X` fails.
pub fn zero_static_gain(ss: &mut StateSpace) -> Result<f64, RadiationError> {
    let (n, m, p) = (ss.n_states, ss.n_inputs, ss.n_outputs);
    ss.d.iter_mut().for_each(|v| *v = 0.0);
    if n == 0 {
        return Ok(0.0);
    }
    let x = static_states(ss).ok_or(RadiationError::Reduction { reason: "singular reduced A" })?;
    let before = static_gain(ss).map_or(0.0, |k| k.iter().fold(0.0f64, |s, v| s.max(v.abs())));
    // Orthonormal basis of range(X) from its SVD; Π = U_k U_kᵀ.
    let svd =
        x.thin_svd().map_err(|_| RadiationError::Reduction { reason: "SVD did not converge" })?;
    let s = svd.S().column_vector();
    let u = svd.U();
    let kmax = s.nrows();
    let top = if kmax > 0 { s[0] } else { 0.0 };
    let rank = (0..kmax).take_while(|&j| s[j] > top * f64::EPSILON * (n.max(m) as f64)).count();
    for i in 0..p {
        // c ← c − (c U_k) U_kᵀ.
        let row = &mut ss.c[i * n..(i + 1) * n];
        for j in 0..rank {
            let dot: f64 = (0..n).map(|t| row[t] * u[(t, j)]).sum();
            for t in 0..n {
                row[t] -= dot * u[(t, j)];
            }
        }
    }
    Ok(before)
}

/// `ss` with input `k` multiplied by `input[k]` and output `i` by `output[i]`.
pub fn scaled(ss: &StateSpace, input: &[f64], output: &[f64]) -> StateSpace {
    let (n, m) = (ss.n_states, ss.n_inputs);
    let mut out = ss.clone();
    for r in 0..n {
        for (k, &s) in input.iter().enumerate() {
            out.b[r * m + k] *= s;
        }
    }
    for (i, &s) in output.iter().enumerate() {
        for t in 0..n {
            out.c[i * n + t] *= s;
        }
    }
    for (i, &so) in output.iter().enumerate() {
        for (k, &si) in input.iter().enumerate() {
            out.d[i * m + k] *= so * si;
        }
    }
    out
}

/// The real modal form of a stable system with a diagonalisable `A` (any `A`, not only block
/// diagonal): `A = T M T⁻¹` with `M` block diagonal, `σ` for a real pole, `[[σ, ω], [−ω, σ]]` for
/// a pair `σ ± jω`, real poles first then pairs, each by increasing magnitude; `B ← T⁻¹ B`,
/// `C ← C T`. `None` when the eigenvector matrix is ill conditioned (condition number above
/// 1e8) or the eigensolver fails; the caller keeps the original realisation then.
pub fn to_modal(ss: &StateSpace) -> Option<StateSpace> {
    let (n, m, p) = (ss.n_states, ss.n_inputs, ss.n_outputs);
    if n == 0 {
        return Some(ss.clone());
    }
    let a = Mat::<f64>::from_fn(n, n, |i, j| ss.a[i * n + j]);
    let evd = a.eigen().ok()?;
    let (u, lam) = (evd.U(), evd.S().column_vector());
    let tol = |z: Complex64| 1e-12 * z.norm().max(f64::MIN_POSITIVE);
    let mut real: Vec<usize> = (0..n).filter(|&j| lam[j].im.abs() <= tol(lam[j])).collect();
    let mut pairs: Vec<usize> = (0..n).filter(|&j| lam[j].im > tol(lam[j])).collect();
    if real.len() + 2 * pairs.len() != n {
        return None;
    }
    real.sort_by(|&x, &y| lam[x].norm().total_cmp(&lam[y].norm()));
    pairs.sort_by(|&x, &y| lam[x].norm().total_cmp(&lam[y].norm()));
    let mut t = Mat::<f64>::zeros(n, n);
    let mut am = vec![0.0; n * n];
    let mut pos = 0;
    for &j in &real {
        let norm = (0..n).map(|r| u[(r, j)].re * u[(r, j)].re).sum::<f64>().sqrt();
        if norm == 0.0 {
            return None;
        }
        (0..n).for_each(|r| t[(r, pos)] = u[(r, j)].re / norm);
        am[pos * n + pos] = lam[j].re;
        pos += 1;
    }
    for &j in &pairs {
        let norm = (0..n).map(|r| u[(r, j)].norm_sqr()).sum::<f64>().sqrt();
        if norm == 0.0 {
            return None;
        }
        for r in 0..n {
            t[(r, pos)] = u[(r, j)].re / norm;
            t[(r, pos + 1)] = u[(r, j)].im / norm;
        }
        let (sigma, w) = (lam[j].re, lam[j].im);
        am[pos * n + pos] = sigma;
        am[pos * n + pos + 1] = w;
        am[(pos + 1) * n + pos] = -w;
        am[(pos + 1) * n + pos + 1] = sigma;
        pos += 2;
    }
    let sv = t.singular_values().ok()?;
    let (hi, lo) = (sv[0], sv[n - 1]);
    if !(lo > 0.0 && hi / lo <= 1e8) {
        return None;
    }
    let b = Mat::<f64>::from_fn(n, m, |i, j| ss.b[i * m + j]);
    let c = Mat::<f64>::from_fn(p, n, |i, j| ss.c[i * n + j]);
    let bm = t.full_piv_lu().solve(&b);
    let cm = &c * &t;
    let out = StateSpace {
        n_states: n,
        n_inputs: m,
        n_outputs: p,
        a: am,
        b: (0..n * m).map(|k| bm[(k / m, k % m)]).collect(),
        c: (0..p * n).map(|k| cm[(k / n, k % n)]).collect(),
        d: ss.d.clone(),
        realization: Realization::Modal,
    };
    (out.b.iter().chain(&out.c).all(|v| v.is_finite())).then_some(out)
}

/// `(jωI − A)⁻¹ B`, `n × m` row-major, for a system in the form of [`to_modal`] (1×1 and
/// rotation 2×2 diagonal blocks); by LU otherwise.
pub(crate) fn state_response(ss: &StateSpace, modal: bool, omega: f64) -> Vec<Complex64> {
    let (n, m) = (ss.n_states, ss.n_inputs);
    let s = Complex64::new(0.0, omega);
    let mut x = vec![Complex64::new(0.0, 0.0); n * m];
    if modal {
        let mut r = 0;
        while r < n {
            if r + 1 < n && ss.a[r * n + r + 1] != 0.0 {
                let (sigma, w0) = (ss.a[r * n + r], ss.a[r * n + r + 1]);
                let z = s - sigma;
                let g = 1.0 / (z * z + w0 * w0);
                for j in 0..m {
                    let (b0, b1) = (ss.b[r * m + j], ss.b[(r + 1) * m + j]);
                    x[r * m + j] = (z * b0 + w0 * b1) * g;
                    x[(r + 1) * m + j] = (z * b1 - w0 * b0) * g;
                }
                r += 2;
            } else {
                let g = 1.0 / (s - ss.a[r * n + r]);
                for j in 0..m {
                    x[r * m + j] = g * ss.b[r * m + j];
                }
                r += 1;
            }
        }
        return x;
    }
    let mat = Mat::<Complex64>::from_fn(n, n, |i, j| {
        let v = Complex64::new(-ss.a[i * n + j], 0.0);
        if i == j { v + s } else { v }
    });
    let rhs = Mat::<Complex64>::from_fn(n, m, |i, j| Complex64::new(ss.b[i * m + j], 0.0));
    let sol = mat.partial_piv_lu().solve(&rhs);
    for i in 0..n {
        for j in 0..m {
            x[i * m + j] = sol[(i, j)];
        }
    }
    x
}

/// One coupling's fit before and after the reduction.
#[derive(Debug, Clone, Copy, PartialEq)]
#[non_exhaustive]
pub struct CouplingChange {
    /// Force DOF, zero-based.
    pub i: usize,
    /// Motion DOF, zero-based.
    pub k: usize,
    /// R² of the added mass of the coupling's own model (the block sum).
    pub r2_a_before: f64,
    /// R² of the damping of the coupling's own model.
    pub r2_b_before: f64,
    /// R² of the added mass of entry `(i, k)` of the compact model.
    pub r2_a_after: f64,
    /// R² of the damping of entry `(i, k)` of the compact model.
    pub r2_b_after: f64,
}

impl CouplingChange {
    /// `min(R²_A, R²_B)` before.
    pub fn before(&self) -> f64 {
        self.r2_a_before.min(self.r2_b_before)
    }

    /// `min(R²_A, R²_B)` after.
    pub fn after(&self) -> f64 {
        self.r2_a_after.min(self.r2_b_after)
    }
}

/// How a compact realisation was found.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
#[non_exhaustive]
pub enum CompactMethod {
    /// Balanced truncation of the block sum ([`compact`]).
    Balanced,
    /// The column realisation: one common denominator per motion DOF
    /// ([`columns`](crate::columns)).
    Columns,
    /// Balanced truncation of the column realisation ([`compact_start`]).
    ColumnsBalanced,
}

impl CompactMethod {
    /// `"balanced"`, `"columns"` or `"columns+balanced"`.
    pub fn name(self) -> &'static str {
        match self {
            CompactMethod::Balanced => "balanced",
            CompactMethod::Columns => "columns",
            CompactMethod::ColumnsBalanced => "columns+balanced",
        }
    }
}

/// What the `accept` of a compaction ([`compact`]) says of a candidate system.
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub enum Admission {
    /// Refused.
    Refused,
    /// Accepted as it is.
    Accepted,
    /// Accepted once changed (a passivity repair): the R² rule is checked again on `system`.
    Repaired {
        /// The changed system: the same `A` and `B`, `D = 0`, `K(0) = 0`.
        system: StateSpace,
        /// The diagonals (zero-based) whose rows of `C` were changed.
        diagonals: Vec<usize>,
    },
}

/// The outcome of [`compact`].
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub struct Compact {
    /// The compact system (dimensional, inputs the velocities, outputs the memory forces as in
    /// [`MimoStateSpace`](crate::MimoStateSpace)): `D = 0`, `K(0) = 0`, stable. The block sum
    /// itself when no smaller order keeps every coupling within the tolerance.
    pub system: StateSpace,
    /// States of the block sum.
    pub full_states: usize,
    /// Whether a smaller order met the tolerance ([`system`](Self::system) is the truncation).
    pub reduced: bool,
    /// Whether `C` was re-estimated ([`compact`]): the truncation alone did not meet the
    /// tolerance at this order, the least-squares output matrix on the same poles did.
    pub refitted: bool,
    /// How the system was found.
    pub method: CompactMethod,
    /// Hankel singular values of the scaled block sum, nonincreasing.
    pub hankel: Vec<f64>,
    /// The DOF scaling `sₖ` (module docs).
    pub scaling: Vec<f64>,
    /// `2 Σ_{j>r} σⱼ` for the scaled system before the static correction; entry `(i, k)` of the
    /// truncation error is at most `bound / (sᵢ sₖ)`.
    pub bound: f64,
    /// Largest `|K̃_ik(0)|` (scaled) of the truncation, removed by [`zero_static_gain`].
    pub static_correction: f64,
    /// Every identified coupling, in `(i, k)` order.
    pub couplings: Vec<CouplingChange>,
    /// The diagonals (zero-based) whose rows of `C` were changed to make them passive
    /// ([`Admission::Repaired`]); empty when none was.
    pub repaired: Vec<usize>,
}

impl Compact {
    /// States of the compact system.
    pub fn states(&self) -> usize {
        self.system.n_states
    }
}

/// Whether a coupling whose own model has the R² pair `before` meets the requirement of
/// [`CompactOptions`] with the pair `now` (`floor` `-∞` when there is none): a coupling at or
/// above the floor stays there, one below it loses at most the tolerance; NaN fails.
pub(crate) fn meets(before: (f64, f64), now: (f64, f64), tolerance: f64, floor: f64) -> bool {
    now.0.min(now.1) >= need(before, tolerance, floor)
}

/// The `min(R²_A, R²_B)` that [`meets`] asks of a coupling whose own model has `before`.
pub(crate) fn need(before: (f64, f64), tolerance: f64, floor: f64) -> f64 {
    let before = before.0.min(before.1);
    if before >= floor { (before - tolerance).max(floor) } else { before - tolerance }
}

/// Every identified coupling's before-and-after record.
pub(crate) fn changes(targets: &[Target], after: &[(f64, f64)]) -> Vec<CouplingChange> {
    targets
        .iter()
        .zip(after)
        .map(|(t, &(a, b))| CouplingChange {
            i: t.i,
            k: t.k,
            r2_a_before: t.before.0,
            r2_b_before: t.before.1,
            r2_a_after: a,
            r2_b_after: b,
        })
        .collect()
}

/// What a compaction is judged against: the union grid of the samples the couplings were fitted
/// to, every identified coupling's samples on it, and the DOF scaling (module docs).
pub(crate) struct Targets {
    /// The frequencies some coupling was fitted to, ascending, rad/s.
    pub(crate) grid: Vec<f64>,
    /// Every identified coupling with kept samples, in `(i, k)` order.
    pub(crate) targets: Vec<Target>,
    /// `sₖ` per DOF.
    pub(crate) scaling: Vec<f64>,
}

impl Targets {
    /// The targets of `fitted` against `data`, after the checks of [`compact`].
    pub(crate) fn new(
        fitted: &Fitted<'_>,
        data: &MatrixData,
        options: &CompactOptions,
    ) -> Result<Targets, RadiationError> {
        let tolerance = options.tolerance;
        if !(tolerance.is_finite() && tolerance >= 0.0) {
            return Err(RadiationError::Reduction { reason: "tolerance must be finite and >= 0" });
        }
        if options.floor.is_some_and(|f| !f.is_finite()) {
            return Err(RadiationError::Reduction { reason: "floor must be finite" });
        }
        let n = fitted.matrix.n_dofs;
        if data.omega() != fitted.omega || data.n_dofs() != n {
            return Err(RadiationError::Reduction {
                reason: "the data are not those of the identification",
            });
        }
        let omega = data.omega();
        // Targets: every identified coupling with its kept samples.
        let mut used = vec![false; omega.len()];
        let mut raw = Vec::new();
        for c in &fitted.matrix.couplings {
            let Some(kept) = fitted.kept(c.i, c.k) else { continue };
            if kept.is_empty() {
                continue;
            }
            kept.iter().for_each(|&f| used[f] = true);
            let w: Vec<f64> = kept.iter().map(|&f| omega[f]).collect();
            let added_mass: Vec<f64> = kept.iter().map(|&f| data.added_mass(c.i, c.k)[f]).collect();
            let damping: Vec<f64> = kept.iter().map(|&f| data.damping(c.i, c.k)[f]).collect();
            let rec = reconstruct_kernel(&c.model.kernel, c.model.a_inf, &w);
            let before =
                (r_squared(&added_mass, &rec.added_mass), r_squared(&damping, &rec.damping));
            let peak = kept
                .iter()
                .zip(&rec.kernel)
                .map(|(&f, kr)| {
                    let kd = Complex64::new(
                        data.damping(c.i, c.k)[f],
                        omega[f] * (data.added_mass(c.i, c.k)[f] - c.model.a_inf),
                    );
                    kd.norm().max(kr.norm())
                })
                .fold(0.0f64, f64::max);
            raw.push((c.i, c.k, c.model.a_inf, kept.to_vec(), added_mass, damping, before, peak));
        }
        // The union grid and each target's indices into it.
        let grid_index: Vec<Option<usize>> = {
            let mut next = 0;
            used.iter()
                .map(|&u| {
                    u.then(|| {
                        next += 1;
                        next - 1
                    })
                })
                .collect()
        };
        let grid: Vec<f64> = (0..omega.len()).filter(|&f| used[f]).map(|f| omega[f]).collect();
        // Scaling: the diagonal peak, else the largest peak of the row and column.
        let mut diag_peak = vec![0.0f64; n];
        let mut cross_peak = vec![0.0f64; n];
        for r in &raw {
            let (i, k, peak) = (r.0, r.1, r.7);
            if i == k {
                diag_peak[i] = diag_peak[i].max(peak);
            } else {
                cross_peak[i] = cross_peak[i].max(peak);
                cross_peak[k] = cross_peak[k].max(peak);
            }
        }
        let scaling: Vec<f64> = (0..n)
            .map(|d| {
                let peak = if diag_peak[d] > 0.0 { diag_peak[d] } else { cross_peak[d] };
                if peak > 0.0 && peak.is_finite() { 1.0 / peak.sqrt() } else { 1.0 }
            })
            .collect();
        let targets: Vec<Target> = raw
            .into_iter()
            .map(|(i, k, a_inf, kept, added_mass, damping, before, _)| Target {
                i,
                k,
                a_inf,
                at: kept
                    .iter()
                    .map(|&f| grid_index[f].expect("a kept sample is on the grid"))
                    .collect(),
                added_mass,
                damping,
                before,
            })
            .collect();
        Ok(Targets { grid, targets, scaling })
    }
}

/// The samples one coupling is judged on.
pub(crate) struct Target {
    pub(crate) i: usize,
    pub(crate) k: usize,
    pub(crate) a_inf: f64,
    /// Indices into the union frequency grid.
    pub(crate) at: Vec<usize>,
    pub(crate) added_mass: Vec<f64>,
    pub(crate) damping: Vec<f64>,
    /// `(R²_A, R²_B)` of the coupling's own model.
    pub(crate) before: (f64, f64),
}

/// R² of entry `(i, k)` of `response` (on the union grid `omega`) against a target.
pub(crate) fn r2_of(
    t: &Target,
    omega: &[f64],
    response: &[Vec<Complex64>],
    n: usize,
) -> (f64, f64) {
    let mut a = Vec::with_capacity(t.at.len());
    let mut b = Vec::with_capacity(t.at.len());
    for &f in &t.at {
        let kv = response[f][t.i * n + t.k];
        a.push(t.a_inf + kv.im / omega[f]);
        b.push(kv.re);
    }
    (r_squared(&t.added_mass, &a), r_squared(&t.damping, &b))
}

/// `K(jω)` of `sys` at every frequency of `grid`, `p × m` row-major each.
pub(crate) fn responses(sys: &StateSpace, modal: bool, grid: &[f64]) -> Vec<Vec<Complex64>> {
    let (n, m, p) = (sys.n_states, sys.n_inputs, sys.n_outputs);
    grid.iter()
        .map(|&w| {
            let x = state_response(sys, modal, w);
            let mut k = vec![Complex64::new(0.0, 0.0); p * m];
            for i in 0..p {
                for t in 0..n {
                    let c = sys.c[i * n + t];
                    if c != 0.0 {
                        for j in 0..m {
                            k[i * m + j] += x[t * m + j] * c;
                        }
                    }
                }
            }
            k
        })
        .collect()
}

/// The denominator `r_squared` uses for `data` (its total sum of squares, or the sum of
/// squares when the data are nearly constant); 1 when that is 0.
pub(crate) fn r2_scale(data: &[f64]) -> f64 {
    let mean = data.iter().sum::<f64>() / data.len().max(1) as f64;
    let ss_tot: f64 = data.iter().map(|x| (x - mean) * (x - mean)).sum();
    let magnitude: f64 = data.iter().map(|x| x * x).sum();
    let scale = if ss_tot > 1e-12 * magnitude { ss_tot } else { magnitude };
    if scale > 0.0 { scale } else { 1.0 }
}

/// The smallest order in `lo..=hi` at which `try_at` succeeds, with its result, found by
/// bisection: `hi` is tried first, and an order that succeeds is assumed to imply that the
/// orders above it do. R² is not monotone in the order, so this may return a larger order than
/// the smallest that succeeds (never one that fails); `None` when `hi` fails or `lo > hi`.
fn bisect<T>(
    mut lo: usize,
    hi: usize,
    mut try_at: impl FnMut(usize) -> Option<T>,
) -> Option<(usize, T)> {
    if lo > hi {
        return None;
    }
    let mut best = (hi, try_at(hi)?);
    let mut hi = hi;
    while lo < hi {
        let mid = lo + (hi - lo) / 2;
        match try_at(mid) {
            Some(t) => {
                hi = mid;
                best = (mid, t);
            }
            None => lo = mid + 1,
        }
    }
    Some(best)
}

/// The free coordinates of a row of `C` that keep `K(0) = 0`: an orthonormal basis of the
/// complement of `range(A⁻¹B)`, column-major `n × q`, and `q`; `None` when `A` is singular or
/// no freedom is left.
pub(crate) fn free_basis(sys: &StateSpace) -> Option<(Vec<f64>, usize)> {
    let (n, m) = (sys.n_states, sys.n_inputs);
    let x0 = static_states(sys)?;
    let svd = x0.svd().ok()?;
    let sv = svd.S().column_vector();
    let top = if sv.nrows() > 0 { sv[0] } else { 0.0 };
    let rank =
        (0..sv.nrows()).take_while(|&j| sv[j] > top * f64::EPSILON * (n.max(m) as f64)).count();
    let q = n - rank;
    if q == 0 {
        return None;
    }
    let u = svd.U();
    // Column-major copy (faer indexing is slow unoptimised).
    let basis: Vec<f64> = (0..q).flat_map(|c| (0..n).map(move |t| u[(t, rank + c)])).collect();
    Some((basis, q))
}

/// Re-estimation of `C` for the poles and `B` of a system ([`Refitter::fit`]): row `i`
/// minimises `Σₖ (1 − R²_A,ik) + (1 − R²_B,ik)` over the identified couplings of that row (both
/// are linear in the row), plus the mean squared scaled magnitude `|sᵢ sₖ K_ik|²` of the
/// entries without a model (which the block sum has at zero), subject to `K_ik(0) = 0` (the
/// row is kept orthogonal to `range(−A⁻¹B)`). Least squares by fdi's column-equilibrated QR
/// (truncated SVD when rank deficient).
struct Refitter<'a> {
    sys: &'a StateSpace,
    /// The free coordinates of a row of `C` (orthogonal to `range(−A⁻¹B)`), column-major `n × q`.
    basis: Vec<f64>,
    q: usize,
    /// `φ N` per grid point and input: the regressor in the free coordinates.
    projected: Vec<Vec<Vec<Complex64>>>,
}

impl<'a> Refitter<'a> {
    /// What every weighting of [`Refitter::fit`] shares for `sys`: the free coordinates and the
    /// regressors; `None` when `A` is singular or no freedom is left.
    fn new(sys: &'a StateSpace, modal: bool, grid: &[f64]) -> Option<Refitter<'a>> {
        let (n, m) = (sys.n_states, sys.n_inputs);
        let (basis, q) = free_basis(sys)?;
        let xs: Vec<Vec<Complex64>> = grid.iter().map(|&w| state_response(sys, modal, w)).collect();
        // φ N for state response column k at grid point f: the regressor in the free coordinates,
        // computed once for every row.
        let projected: Vec<Vec<Vec<Complex64>>> = (0..grid.len())
            .map(|f| {
                (0..m)
                    .map(|k| {
                        (0..q)
                            .map(|c| {
                                let col = &basis[c * n..(c + 1) * n];
                                (0..n).map(|t| xs[f][t * m + k] * col[t]).sum::<Complex64>()
                            })
                            .collect()
                    })
                    .collect()
            })
            .collect();
        Some(Refitter { sys, basis, q, projected })
    }

    /// The re-estimated system, coupling `j`'s terms multiplied by `weights[j]`; `None` when
    /// a solve fails.
    fn fit(
        &self,
        targets: &[Target],
        grid: &[f64],
        scaling: &[f64],
        weights: &[f64],
    ) -> Option<StateSpace> {
        let Refitter { sys, basis, q, projected } = self;
        let (sys, q) = (*sys, *q);
        let (n, m, p) = (sys.n_states, sys.n_inputs, sys.n_outputs);
        let project = |f: usize, k: usize| -> &[Complex64] { &projected[f][k] };
        let mut out = sys.clone();
        for i in 0..p {
            let mut rows: Vec<Vec<f64>> = Vec::new();
            let mut rhs: Vec<f64> = Vec::new();
            let mut modelled = vec![false; m];
            for (t, &weight) in targets.iter().zip(weights).filter(|(t, _)| t.i == i) {
                modelled[t.k] = true;
                let added: Vec<f64> = t.added_mass.iter().map(|a| a - t.a_inf).collect();
                let w = weight.sqrt();
                let (wa, wb) =
                    (w / r2_scale(&t.added_mass).sqrt(), w / r2_scale(&t.damping).sqrt());
                for (l, &f) in t.at.iter().enumerate() {
                    let phi = project(f, t.k);
                    rows.push(phi.iter().map(|z| wa * z.im / grid[f]).collect());
                    rhs.push(wa * added[l]);
                    rows.push(phi.iter().map(|z| wb * z.re).collect());
                    rhs.push(wb * t.damping[l]);
                }
            }
            if rows.is_empty() {
                continue;
            }
            for k in (0..m).filter(|&k| !modelled[k]) {
                let w = scaling[i] * scaling[k] / (grid.len() as f64).sqrt();
                for f in 0..grid.len() {
                    let phi = project(f, k);
                    rows.push(phi.iter().map(|z| w * z.re).collect());
                    rhs.push(0.0);
                    rows.push(phi.iter().map(|z| w * z.im).collect());
                    rhs.push(0.0);
                }
            }
            // fdi's least squares equilibrates the columns itself and falls back to a truncated SVD
            // when the problem is rank deficient.
            let mut a = crate::lstsq::ColMajor::zeros(rows.len(), q);
            for c in 0..q {
                let col = a.col_mut(c);
                for (r, row) in rows.iter().enumerate() {
                    col[r] = row[c];
                }
            }
            let y = crate::lstsq::solve_cm(a, &rhs)?;
            for t in 0..n {
                out.c[i * n + t] = (0..q).map(|c| basis[c * n + t] * y[c]).sum();
            }
        }
        out.c.iter().all(|v| v.is_finite()).then_some(out)
    }
}

/// What a compaction needs of an identification: the models, the frequency grid of the data
/// they were fitted to and, per coupling, the indices of the samples it was fitted to
/// ([`Identification::fitted`](crate::pipeline::Identification::fitted)).
#[derive(Debug, Clone)]
#[non_exhaustive]
pub struct Fitted<'a> {
    /// The identified couplings.
    pub matrix: &'a MatrixModel,
    /// The frequencies of the data, rad/s.
    pub omega: &'a [f64],
    /// `((i, k), kept)` for every identified coupling, sorted by `(i, k)`.
    pub kept: Vec<((usize, usize), &'a [usize])>,
}

impl<'a> Fitted<'a> {
    /// The fit of `matrix` to data on `omega`, coupling `(i, k)` fitted to the samples
    /// `kept(i, k)`.
    pub fn new(
        matrix: &'a MatrixModel,
        omega: &'a [f64],
        kept: Vec<((usize, usize), &'a [usize])>,
    ) -> Self {
        Fitted { matrix, omega, kept }
    }

    fn kept(&self, i: usize, k: usize) -> Option<&'a [usize]> {
        self.kept.binary_search_by_key(&(i, k), |e| e.0).ok().map(|p| self.kept[p].1)
    }
}

/// What [`compact`] asks of every identified coupling.
#[derive(Debug, Clone, Copy, PartialEq)]
#[non_exhaustive]
pub struct CompactOptions {
    /// `min(R²_A, R²_B)` may drop by at most this from the coupling's own model's.
    pub tolerance: f64,
    /// And a coupling whose own model meets this (e.g. the R² threshold of the order rule)
    /// must still meet it; one below it may lose at most `tolerance`.
    pub floor: Option<f64>,
}

impl CompactOptions {
    /// Options with `tolerance` and `floor`.
    pub fn new(tolerance: f64, floor: Option<f64>) -> Self {
        CompactOptions { tolerance, floor }
    }
}

impl Default for CompactOptions {
    fn default() -> Self {
        CompactOptions { tolerance: DEFAULT_TOLERANCE, floor: None }
    }
}

/// The compact realisation of a fit: the block sum of its couplings
/// (`fitted.matrix.to_state_space()`), scaled, balanced and truncated at the smallest order at
/// which every identified coupling's `min(R²_A, R²_B)`, computed against the samples it was
/// fitted to, meets `options` ([`CompactOptions`]) and `accept` accepts the system (for example
/// a passivity test; asked after the R² rule passes, at every order the search tries); `K(0) =
/// 0` is restored and stability checked at every order tried (module docs). When `C` is
/// re-estimated and some coupling still misses its requirement, the fit is repeated (twice at
/// most) with that coupling's weight multiplied by 4. Most callers use
/// [`Identification::compaction`](crate::pipeline::Identification::compaction).
///
/// # Errors
///
/// [`RadiationError::Reduction`] when `data` is not on the grid of the fit or has another DOF
/// count, or the tolerance or the floor is not a finite number (the tolerance non-negative);
/// errors of [`balance`] and [`zero_static_gain`].
pub fn compact(
    fitted: &Fitted<'_>,
    data: &MatrixData,
    options: &CompactOptions,
    accept: &dyn Fn(&StateSpace) -> Admission,
) -> Result<Compact, RadiationError> {
    let start = fitted.matrix.to_state_space().system;
    compact_start(fitted, data, options, accept, &start)
}

/// [`compact`] from another realisation `start` of the same couplings (stable, block-diagonal
/// `A` with blocks of at most [`MAX_BLOCK`] states, `D = 0`, inputs and outputs as the block
/// sum's), e.g. the column realisation of [`columns`](crate::columns): `start` is balanced and
/// truncated in its place, and returned (with [`Compact::reduced`] false) when no smaller order
/// meets the requirements. The requirements are still those of [`compact`]: each coupling's
/// `min(R²_A, R²_B)` is compared with its own model's (not with `start`'s), and
/// [`Compact::full_states`] is the block sum's.
///
/// # Errors
///
/// As [`compact`]; [`RadiationError::Reduction`] when `start` has other dimensions.
pub fn compact_start(
    fitted: &Fitted<'_>,
    data: &MatrixData,
    options: &CompactOptions,
    accept: &dyn Fn(&StateSpace) -> Admission,
    start: &StateSpace,
) -> Result<Compact, RadiationError> {
    let Targets { grid, targets, scaling } = Targets::new(fitted, data, options)?;
    let n = fitted.matrix.n_dofs;
    if start.n_inputs != n || start.n_outputs != n {
        return Err(RadiationError::Reduction {
            reason: "the start realisation has other dimensions than the fit",
        });
    }
    let full = start.clone();
    let block_states: usize = fitted.matrix.couplings.iter().map(|c| c.model.order).sum();
    let (tolerance, floor) = (options.tolerance, options.floor.unwrap_or(f64::NEG_INFINITY));
    let changes = |after: &[(f64, f64)]| changes(&targets, after);
    let inverse: Vec<f64> = scaling.iter().map(|s| 1.0 / s).collect();
    let balanced = balance(&scaled(&full, &scaling, &scaling))?;
    let upper = balanced.rank.min(full.n_states.saturating_sub(1));
    // Per coupling: the R² pair, and whether it meets the requirement (NaN fails).
    let judge = |sys: &StateSpace, modal: bool| -> (Vec<(f64, f64)>, Vec<bool>) {
        let response = responses(sys, modal, &grid);
        targets
            .iter()
            .map(|t| {
                let r2 = r2_of(t, &grid, &response, n);
                (r2, meets(t.before, r2, tolerance, floor))
            })
            .unzip()
    };
    // The order-r candidate: truncated, K(0) = 0 restored, stable, unscaled, in modal form.
    let candidate = |r: usize| -> Option<(StateSpace, bool, Truncation, f64)> {
        let trunc = balanced.truncate(r);
        let mut sys = trunc.system.clone();
        let correction = zero_static_gain(&mut sys).ok()?;
        let sys = scaled(&sys, &inverse, &inverse);
        // The modal form has the real parts of the poles on its diagonal: one eigenproblem
        // decides stability and gives the form.
        match to_modal(&sys) {
            Some(m) => {
                let stable = (0..r).all(|j| m.a[j * r + j] < 0.0);
                stable.then_some((m, true, trunc, correction))
            }
            None => sys.is_stable().then_some((sys, false, trunc, correction)),
        }
    };
    // `accept` where `check` asks for it; a repaired system is judged again.
    let admit = |sys: StateSpace, modal: bool, after: Vec<(f64, f64)>, check: bool| {
        if !check {
            return Some((sys, after, Vec::new()));
        }
        match accept(&sys) {
            Admission::Refused => None,
            Admission::Accepted => Some((sys, after, Vec::new())),
            Admission::Repaired { system, diagonals } => {
                let (after, ok) = judge(&system, modal);
                ok.iter().all(|&o| o).then_some((system, after, diagonals))
            }
        }
    };
    let found = |(sys, after, repaired): (StateSpace, Vec<(f64, f64)>, Vec<usize>),
                 trunc: &Truncation,
                 correction: f64,
                 refitted: bool| Compact {
        system: sys,
        full_states: block_states,
        reduced: true,
        refitted,
        method: CompactMethod::Balanced,
        hankel: balanced.hankel.clone(),
        scaling: scaling.clone(),
        bound: trunc.bound,
        static_correction: correction,
        couplings: changes(&after),
        repaired,
    };
    // The R² rule first, `accept` (which may be costly) only where the R² rule passes; each
    // order is tried by truncation alone, then with C re-estimated (a least-squares problem per
    // row), which can pass at a lower order.
    let truncate_at = |r: usize, check: bool| -> Option<Compact> {
        let (sys, modal, trunc, correction) = candidate(r)?;
        let (after, ok) = judge(&sys, modal);
        if !ok.iter().all(|&o| o) {
            return None;
        }
        Some(found(admit(sys, modal, after, check)?, &trunc, correction, false))
    };
    let refit_at = |r: usize, check: bool| -> Option<Compact> {
        if r > MAX_REFIT_STATES {
            return None;
        }
        let (sys, modal, trunc, correction) = candidate(r)?;
        let refitter = Refitter::new(&sys, modal, &grid)?;
        let mut weights = vec![1.0; targets.len()];
        for _ in 0..REFIT_ROUNDS {
            let refit = refitter.fit(&targets, &grid, &scaling, &weights)?;
            let (after, ok) = judge(&refit, modal);
            if ok.iter().all(|&o| o) {
                return Some(found(admit(refit, modal, after, check)?, &trunc, correction, true));
            }
            weights.iter_mut().zip(&ok).filter(|(_, o)| !**o).for_each(|(w, _)| *w *= 4.0);
        }
        None
    };
    let either_at = |r: usize, check: bool| truncate_at(r, check).or_else(|| refit_at(r, check));
    // 1. The smallest order the R² rule passes: truncation by bisection, then the refit below it.
    let r2_order = match bisect(1, upper, |r| truncate_at(r, false)) {
        Some((r, _)) => Some(bisect(1, r - 1, |r| refit_at(r, false)).map_or(r, |(q, _)| q)),
        None => bisect(1, upper, |r| refit_at(r, false)).map(|(q, _)| q),
    };
    // 2. From there upward, steps doubling, until `accept` passes too; then bisection back
    // between the last order refused and the first accepted.
    let upward = r2_order.and_then(|r0| {
        let (mut refused, mut step, mut r) = (r0 - 1, 1, r0);
        loop {
            if let Some(c) = either_at(r, true) {
                return Some(
                    bisect(refused + 1, r - 1, |q| either_at(q, true)).map_or(c, |(_, c)| c),
                );
            }
            if r >= upper {
                return None;
            }
            refused = r;
            r = (r + step).min(upper);
            step *= 2;
        }
    });
    // 3. `accept` need not be monotone in the order either: a bisection over every order, as
    // for the R² rule, may find a smaller one; the smaller of the two is kept.
    let bisected = match bisect(1, upper, |r| truncate_at(r, true)) {
        Some((r, c)) => Some(bisect(1, r - 1, |q| refit_at(q, true)).map_or(c, |(_, c)| c)),
        None => bisect(1, upper, |q| refit_at(q, true)).map(|(_, c)| c),
    };
    let best = match (upward, bisected) {
        (Some(a), Some(b)) => Some(if b.states() < a.states() { b } else { a }),
        (a, b) => a.or(b),
    };
    if let Some(compact) = best {
        return Ok(compact);
    }
    let before: Vec<(f64, f64)> = targets.iter().map(|t| t.before).collect();
    Ok(Compact {
        full_states: block_states,
        system: full,
        reduced: false,
        refitted: false,
        method: CompactMethod::Balanced,
        hankel: balanced.hankel.clone(),
        scaling,
        bound: 0.0,
        static_correction: 0.0,
        couplings: changes(&before),
        repaired: Vec::new(),
    })
}
