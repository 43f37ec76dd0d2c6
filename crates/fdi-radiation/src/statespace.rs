//! Real state-space realisations `ẋ = A x + B u, y = C x + D u` of the kernels.
//!
//! **Per coupling: the real modal (block-diagonal) form.** With distinct poles,
//! `K(s) = Σ rᵢ/(s − pᵢ)`. A real pole `p` with residue `r` gets one state
//! (`A = p`, `B = √|r|`, `C = r/√|r|`); a complex pair `σ ± jω` (ω > 0) with residue `α + jβ`
//! gets the 2×2 block `[[σ, ω], [−ω, σ]]` with `B = [0, b]ᵀ`, `C = [−2β/b, 2α/b]`,
//! `b = √(2|r|)`. Each block is a normal matrix (its eigenvector matrix is unitary up to scale)
//! and `|B| = |C|` per block, so the realisation is as well conditioned as the partial-fraction
//! expansion itself; residues come from `P(pᵢ)/Πⱼ≠ᵢ(pᵢ − pⱼ)` with the fitted poles.
//! Every realisation is checked against `P(jω)/Q(jω)` on a grid spanning the poles; if the
//! relative difference exceeds 1e-10 (close or repeated poles, where residues cancel), the
//! fallback is the controllable canonical form of `K` in the scaled variable `s/ω₀`
//! (`ω₀` the geometric mean of the pole magnitudes), diagonally balanced. The form used is
//! reported in [`StateSpace::realization`].
//!
//! **Storage.** Matrices are flat, row-major: `a[i * n_states + j]`, `b[i * n_inputs + j]`,
//! `c[i * n_states + j]`, `d[i * n_inputs + j]`.

use faer::Mat;
use fdi_fit::{Complex64, Polynomial, RationalFunction, log_grid};

use crate::stepping::{StepLimits, StepLimitsError};

/// Which realisation a [`StateSpace`] is.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
#[non_exhaustive]
pub enum Realization {
    /// Real block-diagonal (modal) form: 1×1 blocks for real poles, 2×2 for complex pairs.
    Modal,
    /// Frequency-scaled, diagonally balanced controllable canonical form (fallback).
    BalancedCompanion,
    /// Assembled from per-coupling blocks (block-diagonal `A`).
    Assembled,
    /// A balanced truncation ([`crate::reduce`]): dense `A`.
    Balanced,
}

/// A continuous-time real state-space system, matrices flat and row-major.
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub struct StateSpace {
    /// Number of states `n`.
    pub n_states: usize,
    /// Number of inputs `m`.
    pub n_inputs: usize,
    /// Number of outputs `p`.
    pub n_outputs: usize,
    /// `A`, `n × n`, row-major, 1/s.
    pub a: Vec<f64>,
    /// `B`, `n × m`, row-major.
    pub b: Vec<f64>,
    /// `C`, `p × n`, row-major.
    pub c: Vec<f64>,
    /// `D`, `p × m`, row-major (zero for the strictly proper kernels).
    pub d: Vec<f64>,
    /// Which realisation this is.
    pub realization: Realization,
}

impl StateSpace {
    /// Transfer matrix `C (jωI − A)⁻¹ B + D` at `omega` (rad/s), `p × m` row-major.
    ///
    /// Block-diagonal (modal and assembled) systems are evaluated block by block in closed
    /// form, O(n) per frequency; others by LU with partial pivoting (faer). Entries are NaN or
    /// infinite if `jωI − A` is singular.
    pub fn eval_jw(&self, omega: f64) -> Vec<Complex64> {
        match diagonal_blocks(self.n_states, &self.a) {
            Some(blocks) => self.eval_blocks(&blocks, omega),
            None => self.eval_lu(omega),
        }
    }

    /// The subsystem from the inputs `dofs` (each below both the inputs and the outputs) to the
    /// same outputs (`dofs.len()` square, in that order). For block-diagonal `A` only the blocks that one of these inputs drives and one of
    /// these outputs sees are kept: the others add nothing to that part of the transfer matrix,
    /// and a column realisation or block sum tested on a few DOFs shrinks to their couplings'
    /// states. Other systems keep every state.
    // Exact comparisons: a block is dropped only where B or C is exactly zero, as assembled.
    #[allow(clippy::float_cmp)]
    pub(crate) fn restricted(&self, dofs: &[usize]) -> StateSpace {
        let (n, m, p) = (self.n_states, self.n_inputs, self.n_outputs);
        debug_assert!(dofs.iter().all(|&d| d < m.min(p)));
        let keep: Vec<usize> = match diagonal_blocks(n, &self.a) {
            Some(blocks) => blocks
                .iter()
                .filter(|&&(start, size)| {
                    let rows = start..start + size;
                    let driven =
                        rows.clone().any(|r| dofs.iter().any(|&j| self.b[r * m + j] != 0.0));
                    let seen = rows.clone().any(|r| dofs.iter().any(|&i| self.c[i * n + r] != 0.0));
                    driven && seen
                })
                .flat_map(|&(start, size)| start..start + size)
                .collect(),
            None => (0..n).collect(),
        };
        let (r, q) = (keep.len(), dofs.len());
        let mut a = vec![0.0; r * r];
        for (x, &i) in keep.iter().enumerate() {
            for (y, &j) in keep.iter().enumerate() {
                a[x * r + y] = self.a[i * n + j];
            }
        }
        let b = keep.iter().flat_map(|&i| dofs.iter().map(move |&j| self.b[i * m + j])).collect();
        let c = dofs.iter().flat_map(|&o| keep.iter().map(move |&i| self.c[o * n + i])).collect();
        let d = dofs.iter().flat_map(|&o| dofs.iter().map(move |&j| self.d[o * m + j])).collect();
        StateSpace {
            n_states: r,
            n_inputs: q,
            n_outputs: q,
            a,
            b,
            c,
            d,
            realization: self.realization,
        }
    }

    /// [`StateSpace::eval_jw`] at every frequency of `omega`, the block structure found once.
    pub fn frequency_response(&self, omega: &[f64]) -> Vec<Vec<Complex64>> {
        let evaluator = self.evaluator();
        omega.iter().map(|&w| evaluator(w)).collect()
    }

    /// [`StateSpace::eval_jw`] as a function, the block structure found once.
    pub(crate) fn evaluator(&self) -> impl Fn(f64) -> Vec<Complex64> + '_ {
        let blocks = diagonal_blocks(self.n_states, &self.a);
        move |w| match &blocks {
            Some(b) => self.eval_blocks(b, w),
            None => self.eval_lu(w),
        }
    }

    /// `C (jωI − A)⁻¹ B + D` for block-diagonal `A` with the blocks of [`diagonal_blocks`]:
    /// a 1×1 block `a` contributes `c b / (jω − a)`, a rotation block `[[σ, ω₀], [−ω₀, σ]]`
    /// has `(sI − A)⁻¹ = [[s − σ, ω₀], [−ω₀, s − σ]] / ((s − σ)² + ω₀²)`.
    fn eval_blocks(&self, blocks: &[(usize, usize)], omega: f64) -> Vec<Complex64> {
        let mut out = vec![Complex64::new(0.0, 0.0); self.d.len()];
        self.eval_blocks_into(blocks, omega, &mut out);
        out
    }

    /// [`Self::eval_blocks`] into `out` (`n_outputs × n_inputs`, row-major), which it overwrites.
    fn eval_blocks_into(&self, blocks: &[(usize, usize)], omega: f64, out: &mut [Complex64]) {
        let n = self.n_states;
        let (m, p) = (self.n_inputs, self.n_outputs);
        for (o, &v) in out.iter_mut().zip(&self.d) {
            *o = Complex64::new(v, 0.0);
        }
        let s = Complex64::new(0.0, omega);
        for &(start, size) in blocks {
            if size == 1 {
                let g = 1.0 / (s - self.a[start * n + start]);
                for j in 0..m {
                    let b = self.b[start * m + j];
                    // Blocks of block sums and column realisations are driven by one input.
                    if b.abs() <= 0.0 {
                        continue;
                    }
                    let x = g * b;
                    for i in 0..p {
                        out[i * m + j] += x * self.c[i * n + start];
                    }
                }
            } else {
                let sigma = self.a[start * n + start];
                let w0 = self.a[start * n + start + 1];
                let z = s - sigma;
                let g = 1.0 / (z * z + w0 * w0);
                for j in 0..m {
                    let (b0, b1) = (self.b[start * m + j], self.b[(start + 1) * m + j]);
                    if b0.abs() + b1.abs() <= 0.0 {
                        continue;
                    }
                    let x0 = (z * b0 + w0 * b1) * g;
                    let x1 = (z * b1 - w0 * b0) * g;
                    for i in 0..p {
                        out[i * m + j] +=
                            x0 * self.c[i * n + start] + x1 * self.c[i * n + start + 1];
                    }
                }
            }
        }
    }

    /// `C (jωI − A)⁻¹ B + D` by LU with partial pivoting, for any `A`.
    pub(crate) fn eval_lu(&self, omega: f64) -> Vec<Complex64> {
        let n = self.n_states;
        let (m, p) = (self.n_inputs, self.n_outputs);
        let mut out: Vec<Complex64> = self.d.iter().map(|&v| Complex64::new(v, 0.0)).collect();
        if n == 0 {
            return out;
        }
        let jw = Complex64::new(0.0, omega);
        let mat = Mat::<Complex64>::from_fn(n, n, |i, j| {
            let v = Complex64::new(-self.a[i * n + j], 0.0);
            if i == j { v + jw } else { v }
        });
        let rhs = Mat::<Complex64>::from_fn(n, m, |i, j| Complex64::new(self.b[i * m + j], 0.0));
        let lu = mat.partial_piv_lu();
        let x = faer::linalg::solvers::Solve::solve(&lu, &rhs);
        for i in 0..p {
            for j in 0..m {
                let mut acc = Complex64::new(0.0, 0.0);
                for k in 0..n {
                    acc += x[(k, j)] * self.c[i * n + k];
                }
                out[i * m + j] += acc;
            }
        }
        out
    }

    /// Eigenvalues of `A` (rad/s).
    ///
    /// # Errors
    ///
    /// [`fdi_fit::PolyError::NoConvergence`] if the eigenvalue iteration fails.
    pub fn eigenvalues(&self) -> Result<Vec<Complex64>, fdi_fit::PolyError> {
        let n = self.n_states;
        if n == 0 {
            return Ok(Vec::new());
        }
        if let Some(blocks) = diagonal_blocks(n, &self.a) {
            // Modal and assembled systems: the eigenvalues of each 1×1 or rotation block.
            let mut out = Vec::with_capacity(n);
            for (start, size) in blocks {
                let sigma = self.a[start * n + start];
                if size == 1 {
                    out.push(Complex64::new(sigma, 0.0));
                } else {
                    let w = self.a[start * n + start + 1].abs();
                    out.push(Complex64::new(sigma, w));
                    out.push(Complex64::new(sigma, -w));
                }
            }
            return Ok(out);
        }
        let a = Mat::<f64>::from_fn(n, n, |i, j| self.a[i * n + j]);
        a.eigenvalues().map_err(|_| fdi_fit::PolyError::NoConvergence { degree: n })
    }

    /// The largest stable steps of forward Euler, RK4 and HydroDyn's ABM4 on `ẋ = A x + B u`,
    /// from the eigenvalues of `A` (see [`crate::stepping`]).
    ///
    /// # Errors
    ///
    /// [`StepLimitsError::Eigensolver`] if the eigenvalues cannot be computed, otherwise as
    /// [`StepLimits::from_eigenvalues`] (an unstable `A`, or no states).
    pub fn step_limits(&self) -> Result<StepLimits, StepLimitsError> {
        let poles = self.eigenvalues().map_err(|_| StepLimitsError::Eigensolver)?;
        StepLimits::from_eigenvalues(&poles)
    }

    /// Whether every eigenvalue of `A` has a negative real part (false if they cannot be computed).
    pub fn is_stable(&self) -> bool {
        self.eigenvalues().map(|e| e.iter().all(|p| p.re < 0.0)).unwrap_or(false)
    }

    /// Impulse response `C e^{At} B + D δ(t)` (without the δ term) at times `t` (s), for
    /// input `input` and output `output`.
    ///
    /// Block-diagonal (modal and assembled) systems are evaluated block by block in closed
    /// form; other systems by the matrix exponential (scaling and squaring, Padé degree 8).
    ///
    /// # Panics
    ///
    /// Panics if `input` or `output` is out of range (caller bug).
    pub fn impulse_response(&self, t: &[f64], output: usize, input: usize) -> Vec<f64> {
        assert!(
            input < self.n_inputs && output < self.n_outputs,
            "impulse_response: index out of range"
        );
        let n = self.n_states;
        let (m, _) = (self.n_inputs, self.n_outputs);
        let blocks = diagonal_blocks(n, &self.a);
        match blocks {
            Some(blocks) => t
                .iter()
                .map(|&ti| {
                    let mut acc = 0.0;
                    for &(start, size) in &blocks {
                        let b0 = self.b[start * m + input];
                        let c0 = self.c[output * n + start];
                        if size == 1 {
                            acc += c0 * (self.a[start * n + start] * ti).exp() * b0;
                        } else {
                            let sigma = self.a[start * n + start];
                            let w = self.a[start * n + start + 1];
                            let w2 = -self.a[(start + 1) * n + start];
                            debug_assert!((w - w2).abs() <= 1e-12 * w.abs().max(1.0));
                            let b1 = self.b[(start + 1) * m + input];
                            let c1 = self.c[output * n + start + 1];
                            let (sn, cs) = (w * ti).sin_cos();
                            let e = (sigma * ti).exp();
                            // e^{At} = e^{σt} [[cos, sin], [−sin, cos]].
                            let x0 = e * (cs * b0 + sn * b1);
                            let x1 = e * (-sn * b0 + cs * b1);
                            acc += c0 * x0 + c1 * x1;
                        }
                    }
                    acc
                })
                .collect(),
            None => t
                .iter()
                .map(|&ti| {
                    let e = expm(&self.a, n, ti);
                    let mut acc = 0.0;
                    for i in 0..n {
                        let mut xi = 0.0;
                        for k in 0..n {
                            xi += e[i * n + k] * self.b[k * m + input];
                        }
                        acc += self.c[output * n + i] * xi;
                    }
                    acc
                })
                .collect(),
        }
    }
}

/// The 1×1 and 2×2 diagonal blocks of `A` if it is block diagonal with rotation-form 2×2 blocks.
// Exact comparisons: the structure is tested as written by `modal`, not as computed.
#[allow(clippy::float_cmp)]
pub(crate) fn diagonal_blocks(n: usize, a: &[f64]) -> Option<Vec<(usize, usize)>> {
    let mut blocks = Vec::new();
    let mut i = 0;
    while i < n {
        let size = if i + 1 < n && a[i * n + i + 1] != 0.0 { 2 } else { 1 };
        for r in i..i + size {
            for cidx in 0..n {
                if (cidx < i || cidx >= i + size) && a[r * n + cidx] != 0.0 {
                    return None;
                }
            }
        }
        if size == 2 {
            let (p, q, r, s) =
                (a[i * n + i], a[i * n + i + 1], a[(i + 1) * n + i], a[(i + 1) * n + i + 1]);
            if p != s || q != -r {
                return None;
            }
        } else if i + 1 < n && a[(i + 1) * n + i] != 0.0 {
            return None;
        }
        blocks.push((i, size));
        i += size;
    }
    Some(blocks)
}

/// `e^{A t}` for a flat row-major `n × n` matrix (scaling and squaring with a degree-8 Padé
/// approximant; ample for the stable, moderately sized systems here).
fn expm(a: &[f64], n: usize, t: f64) -> Vec<f64> {
    let at = Mat::<f64>::from_fn(n, n, |i, j| a[i * n + j] * t);
    let norm = (0..n).map(|i| (0..n).map(|j| at[(i, j)].abs()).sum::<f64>()).fold(0.0, f64::max);
    let squarings = if norm > 0.5 { (norm / 0.5).log2().ceil() as i32 } else { 0 };
    let scaled = &at * faer::Scale(0.5f64.powi(squarings));
    // Padé(8,8): N = Σ cₖ Xᵏ, D = Σ (−1)ᵏ cₖ Xᵏ.
    let q = 8;
    let mut c = 1.0;
    let ident = Mat::<f64>::identity(n, n);
    let mut x = ident.clone();
    let mut num = ident.clone();
    let mut den = ident.clone();
    for k in 1..=q {
        c *= (q - k + 1) as f64 / ((k * (2 * q - k + 1)) as f64);
        x = &x * &scaled;
        num = &num + &(&x * faer::Scale(c));
        let sign = if k % 2 == 0 { 1.0 } else { -1.0 };
        den = &den + &(&x * faer::Scale(sign * c));
    }
    let lu = den.partial_piv_lu();
    let mut e = faer::linalg::solvers::Solve::solve(&lu, &num);
    for _ in 0..squarings {
        e = &e * &e;
    }
    (0..n * n).map(|k| e[(k / n, k % n)]).collect()
}

/// Relative difference `max |H_ss − K| / max |K|` on a grid spanning the poles.
fn reproduction_error(ss: &StateSpace, kernel: &RationalFunction, poles: &[Complex64]) -> f64 {
    let mags: Vec<f64> = poles.iter().map(|p| p.norm()).filter(|&m| m > 0.0).collect();
    let lo = mags.iter().copied().fold(f64::INFINITY, f64::min);
    let hi = mags.iter().copied().fold(0.0, f64::max);
    let (lo, hi) = if lo.is_finite() && hi > 0.0 { (lo * 1e-2, hi * 1e2) } else { (1e-3, 1e3) };
    let grid = log_grid(lo, hi, 200);
    let blocks = diagonal_blocks(ss.n_states, &ss.a);
    // Squared moduli, one square root at the end: this check runs at every realisation.
    let (mut e2, mut k2) = (0.0f64, 0.0f64);
    let mut h = [Complex64::new(0.0, 0.0)];
    for &w in &grid {
        match &blocks {
            Some(b) => ss.eval_blocks_into(b, w, &mut h),
            None => h[0] = ss.eval_lu(w)[0],
        }
        let k = kernel.eval_jw(w);
        e2 = e2.max((h[0] - k).norm_sqr());
        k2 = k2.max(k.norm_sqr());
    }
    let (emax, kmax) = (e2.sqrt(), k2.sqrt());
    if kmax > 0.0 { emax / kmax } else { emax }
}

/// The realisation of a strictly proper kernel with the given poles (module docs).
pub(crate) fn realize(kernel: &RationalFunction, poles: &[Complex64]) -> StateSpace {
    let n = kernel.den.degree().unwrap_or(0);
    if n == 0 {
        return StateSpace {
            n_states: 0,
            n_inputs: 1,
            n_outputs: 1,
            a: Vec::new(),
            b: Vec::new(),
            c: Vec::new(),
            d: vec![0.0],
            realization: Realization::Modal,
        };
    }
    let poles: Vec<Complex64> =
        if poles.len() == n { poles.to_vec() } else { kernel.den.roots().unwrap_or_default() };
    if poles.len() == n
        && let Some(ss) = modal(kernel, &poles)
        && reproduction_error(&ss, kernel, &poles) <= 1e-10
    {
        return ss;
    }
    balanced_companion(kernel, &poles)
}

fn modal(kernel: &RationalFunction, poles: &[Complex64]) -> Option<StateSpace> {
    let n = poles.len();
    let lead = kernel.den.leading();
    let mut a = vec![0.0; n * n];
    let mut b = vec![0.0; n];
    let mut c = vec![0.0; n];
    let mut used = vec![false; n];
    let mut pos = 0;
    // Real poles first, then the pairs, each in the order of the root finder.
    let order: Vec<usize> = (0..n)
        .filter(|&i| poles[i].im == 0.0)
        .chain((0..n).filter(|&i| poles[i].im > 0.0))
        .collect();
    for i in order {
        if used[i] {
            continue;
        }
        let p = poles[i];
        let mut dq = Complex64::new(lead, 0.0);
        for (j, &pj) in poles.iter().enumerate() {
            if j != i {
                dq *= p - pj;
            }
        }
        let r = kernel.num.eval_complex(p) / dq;
        if !(r.re.is_finite() && r.im.is_finite()) {
            return None;
        }
        used[i] = true;
        if p.im == 0.0 {
            let mag = r.re.abs().sqrt();
            a[pos * n + pos] = p.re;
            if mag > 0.0 {
                b[pos] = mag;
                c[pos] = r.re / mag;
            } else {
                b[pos] = 1.0;
            }
            pos += 1;
        } else {
            // Mark the conjugate partner used.
            let partner = (0..n).filter(|&j| !used[j] && poles[j].im < 0.0).min_by(|&x, &y| {
                (poles[x] - p.conj()).norm().total_cmp(&(poles[y] - p.conj()).norm())
            })?;
            used[partner] = true;
            let (sigma, w) = (p.re, p.im);
            a[pos * n + pos] = sigma;
            a[pos * n + pos + 1] = w;
            a[(pos + 1) * n + pos] = -w;
            a[(pos + 1) * n + pos + 1] = sigma;
            let bb = (2.0 * r.norm()).sqrt();
            if bb > 0.0 {
                b[pos + 1] = bb;
                c[pos] = -2.0 * r.im / bb;
                c[pos + 1] = 2.0 * r.re / bb;
            } else {
                b[pos + 1] = 1.0;
            }
            pos += 2;
        }
    }
    (pos == n).then_some(StateSpace {
        n_states: n,
        n_inputs: 1,
        n_outputs: 1,
        a,
        b,
        c,
        d: vec![0.0],
        realization: Realization::Modal,
    })
}

fn balanced_companion(kernel: &RationalFunction, poles: &[Complex64]) -> StateSpace {
    let n = kernel.den.degree().unwrap_or(0);
    let logs: Vec<f64> = poles.iter().map(|p| p.norm()).filter(|&m| m > 0.0).map(f64::ln).collect();
    let w0 =
        if logs.is_empty() { 1.0 } else { (logs.iter().sum::<f64>() / logs.len() as f64).exp() };
    // Scaled polynomials in s̃ = s/ω₀: Q̃ = Q(ω₀ s̃)/(lead ω₀ⁿ), P̃ = P(ω₀ s̃)/(lead ω₀ⁿ).
    let norm = kernel.den.leading() * w0.powi(n as i32);
    let q: Polynomial = kernel.den.scale_variable(w0).scale(1.0 / norm);
    let p: Polynomial = kernel.num.scale_variable(w0).scale(1.0 / norm);
    // Controllable canonical form in s̃; A = ω₀ Ã, B = ω₀ eₙ, C = p̃ reproduces P/Q in s.
    let mut a = vec![0.0; n * n];
    for i in 0..n - 1 {
        a[i * n + i + 1] = w0;
    }
    for j in 0..n {
        a[(n - 1) * n + j] = -w0 * q.coeff(j);
    }
    let mut b = vec![0.0; n];
    b[n - 1] = w0;
    let mut c: Vec<f64> = (0..n).map(|j| p.coeff(j)).collect();
    // Osborne balancing: diagonal similarity T⁻¹AT equalising row and column norms.
    let mut d = vec![1.0; n];
    for _ in 0..20 {
        let mut changed = false;
        for i in 0..n {
            let (mut rn, mut cn) = (0.0, 0.0);
            for j in 0..n {
                if j != i {
                    rn += (a[i * n + j]).abs();
                    cn += (a[j * n + i]).abs();
                }
            }
            if rn > 0.0 && cn > 0.0 {
                let f = (rn / cn).sqrt();
                if !(0.95..=1.05).contains(&f) {
                    changed = true;
                    // Column i times f, row i divided by f (T = diag, T_ii = f).
                    for j in 0..n {
                        a[j * n + i] *= f;
                        a[i * n + j] /= f;
                    }
                    d[i] *= f;
                }
            }
        }
        if !changed {
            break;
        }
    }
    // x = T x̃: B̃ = T⁻¹ B, C̃ = C T.
    for i in 0..n {
        b[i] /= d[i];
        c[i] *= d[i];
    }
    // Equalise the input and output scales.
    let bn = b.iter().map(|v| v * v).sum::<f64>().sqrt();
    let cn = c.iter().map(|v| v * v).sum::<f64>().sqrt();
    if bn > 0.0 && cn > 0.0 {
        let f = (cn / bn).sqrt();
        b.iter_mut().for_each(|v| *v *= f);
        c.iter_mut().for_each(|v| *v /= f);
    }
    StateSpace {
        n_states: n,
        n_inputs: 1,
        n_outputs: 1,
        a,
        b,
        c,
        d: vec![0.0],
        realization: Realization::BalancedCompanion,
    }
}
