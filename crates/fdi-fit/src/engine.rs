//! The fitting engine: scaling, the linearised (Levy / Sanathanan–Koerner) solves, the
//! Levenberg–Marquardt refinement and stability enforcement.
//!
//! All work happens in scaled variables: `s̃ = s/ω₀` with `ω₀ = √(ω_min ω_max)`, and `H̃ = H/h₀`
//! with `h₀ = max |H|`. A model `P̃(s̃)/Q̃(s̃)` with `Q̃` monic maps back to
//! `Q(s) = ω₀ⁿ Q̃(s/ω₀)` (monic) and `P(s) = h₀ ω₀ⁿ P̃(s/ω₀)`.

// Index loops here mirror the sums of the equations (row l, power k); iterator chains over
// several parallel arrays would hide them.
#![allow(clippy::needless_range_loop)]
use std::cell::{Cell, RefCell};

use num_complex::Complex64;

use crate::{
    FitError, FitOptions, FitReport, FrequencyResponse, Method, Polynomial, RationalFunction,
    Stability, Termination, lstsq,
};

/// Fits `P(s)/Q(s)` to `data` as `options` specify.
///
/// # Errors
///
/// [`FitError::TooFewSamples`] when there are fewer real equations than parameters,
/// [`FitError::NotStrictlyProper`] and [`FitError::TooManyZerosAtOrigin`] for inconsistent
/// degrees, [`FitError::Breakdown`] if a least-squares solve produces non-finite values,
/// [`FitError::Poly`] if root finding fails.
pub fn fit(data: &FrequencyResponse, options: &FitOptions) -> Result<crate::Fit, FitError> {
    check_options(data, options)?;
    let ctx = Ctx::new(data, options.num_degree.max(options.den_degree));
    let n = options.den_degree;

    // Levy's start unless given poles that leave the weights finite and nonzero on the samples.
    let start = options
        .initial_poles
        .as_ref()
        .filter(|_| options.method != Method::Levy)
        .map(|poles| ctx.pole_weights(poles))
        .filter(|w| usable_weights(w))
        .unwrap_or_else(|| vec![Complex64::new(1.0, 0.0); ctx.len()]);
    let mut run = sk_run(&ctx, options, &start)?;
    if options.second_start
        && options.method != Method::Levy
        && n >= 2
        && run.best.cost.sqrt() > options.second_start_above.unwrap_or(0.0).max(1e-12)
    {
        // A second start, from n lightly damped poles spread log-uniformly over the band (the
        // starting poles of vector fitting): Levy's start can sit in the basin of a spurious
        // resonance that SK then cannot leave. Keep the run with the lower output error.
        let omega = data.omega();
        let spread = spread_poles(omega[0], omega[omega.len() - 1], n);
        let alt = sk_run(&ctx, options, &ctx.pole_weights(&spread))?;
        if alt.best.cost < run.best.cost {
            run = alt;
        }
    }
    let SkRun {
        best,
        mut history,
        mut iterations,
        mut termination,
        last_condition,
        rank_deficient,
    } = run;
    let mut best = best;

    let n_reflected = best.reflected;

    if options.method == Method::GaussNewton {
        let (refined, steps, term) = ctx.levenberg_marquardt(best, options, &mut history);
        best = refined;
        iterations += steps;
        termination = term;
    }

    // The Routh test, not the roots: most callers never ask for the poles (`Fit::poles`).
    let stable = best.q.is_hurwitz();
    let model = ctx.unscale(&best.p, &best.q);
    let (rms, max) = ctx.errors(&best);
    let report = FitReport {
        method: options.method,
        termination,
        iterations,
        cost_history: history,
        rms_rel_error: rms,
        max_rel_error: max,
        condition: last_condition,
        rank_deficient,
        n_reflected_poles: n_reflected,
        stable,
    };
    Ok(crate::Fit::new(model, report, best.q, ctx.w0))
}

/// `n` starting poles spread over the band `[omega_min, omega_max]` (rad/s), the starting poles
/// of vector fitting: pairs `−0.01β ± jβ` with `β` log-spaced from `omega_min` to `omega_max`,
/// and one real pole at `−√(omega_min omega_max)` when `n` is odd. The second start of
/// [`fit`] uses them; give them as [`FitOptions::initial_poles`](crate::FitOptions) to run that
/// start alone.
///
/// # Examples
///
/// ```
/// let p = fdi_fit::spread_poles(0.1, 10.0, 5);
/// assert_eq!(p.len(), 5);
/// assert!(p.iter().all(|p| p.re < 0.0));
/// assert_eq!(p[0].re, -1.0); // the real pole at the geometric mid-band
/// ```
pub fn spread_poles(omega_min: f64, omega_max: f64, n: usize) -> Vec<Complex64> {
    let pairs = n / 2;
    let mut poles = Vec::with_capacity(n);
    if n % 2 == 1 {
        poles.push(Complex64::new(-(omega_min * omega_max).sqrt(), 0.0));
    }
    for k in 0..pairs {
        let t = if pairs > 1 { k as f64 / (pairs - 1) as f64 } else { 0.5 };
        let beta = omega_min * (omega_max / omega_min).powf(t);
        let alpha = 0.01 * beta;
        poles.push(Complex64::new(-alpha, beta));
        poles.push(Complex64::new(-alpha, -beta));
    }
    poles
}

/// Whether SK weights `1/|Q₀(s̃ₗ)|` can be formed: every `Q₀(s̃ₗ)` finite and nonzero.
fn usable_weights(q_values: &[Complex64]) -> bool {
    q_values.iter().all(|d| d.norm_sqr() > 0.0 && d.is_finite())
}

/// Outcome of one Sanathanan–Koerner run.
struct SkRun {
    best: Candidate,
    history: Vec<f64>,
    iterations: usize,
    termination: Termination,
    last_condition: f64,
    rank_deficient: bool,
}

/// Safeguarded Sanathanan–Koerner iterations from the initial denominator values `init` (`Q₀(s̃ₗ)`).
fn sk_run(ctx: &Ctx, options: &FitOptions, init: &[Complex64]) -> Result<SkRun, FitError> {
    let (n, m, z) = (options.den_degree, options.num_degree, options.zeros_at_origin);
    let mut history = Vec::new();
    let mut iterations = 0;
    let mut termination = Termination::Converged;
    let mut weights = init.to_vec();
    let mut last_condition = 1.0;
    let mut rank_deficient = false;
    let sk_iterations = match options.method {
        Method::Levy => 1,
        _ => options.max_iterations.max(1),
    };
    // A denominator without its own numerator (a shortened step) is judged with the
    // output-error-optimal numerator for it.
    // (Its values at the samples go to `judge_qv`.)
    let mut judge_qv = Vec::with_capacity(ctx.len());
    let judge = |q: Polynomial, qv: &mut Vec<Complex64>| -> Result<Candidate, FitError> {
        ctx.q_values_into(&q, qv);
        let p = ctx.numerator_with(qv, m, z).ok_or(FitError::Breakdown { iteration: 0 })?;
        Ok(ctx.candidate_with(q, qv, p))
    };
    // What may be returned: the iterate itself if stable (or if stability is not enforced), else
    // its reflection with a refitted numerator. The SK trajectory itself is not reflected:
    // unstable transients are normal in SK, and reflecting them derails it.
    let admissible = |c: &Candidate| -> Result<Candidate, FitError> {
        if options.stability == Stability::Ignore {
            return Ok(c.clone());
        }
        let (q, reflected) = c.q.reflect_unstable_roots()?;
        if reflected == 0 {
            return Ok(c.clone());
        }
        let p = ctx.numerator_for(&q, m, z).ok_or(FitError::Breakdown { iteration: 0 })?;
        Ok(Candidate { reflected, ..ctx.candidate(q, p) })
    };
    let floor = |c: &Candidate, low: f64| c.cost <= low * (1.0 + 1e-9) || c.cost.sqrt() <= 1e-13;
    // `trajectory` holds every iterate (its last one drives the SK weights), from which the
    // best admissible one is picked at the end; `lowest` is the lowest output error on it.
    let mut lowest: Option<f64> = None;
    let mut trajectory: Vec<Candidate> = Vec::new();
    let mut misses = 0;
    let mut qv = Vec::with_capacity(ctx.len());
    for it in 1..=sk_iterations {
        let sol =
            ctx.linear_step(n, m, z, &weights).ok_or(FitError::Breakdown { iteration: it })?;
        iterations = it;
        last_condition = sol.condition;
        rank_deficient = sol.rank_deficient;
        // Each iterate is judged by its true output error with the output-error-optimal
        // numerator for its denominator: SK's own numerator carries the linearisation's bias,
        // and judging by it lets the iteration wander off under noise.
        ctx.q_values_into(&sol.q, &mut qv);
        let mut cand = match ctx.numerator_with(&qv, m, z) {
            Some(p) => ctx.candidate_with(sol.q, &qv, p),
            None => ctx.candidate_with(sol.q, &qv, sol.p),
        };
        let mut cand_qv = true;
        if let (Some(prev), Some(low)) = (trajectory.last(), lowest)
            && !floor(&cand, low)
        {
            // Safeguard: the plain SK step did not lower the output error (SK is not a descent
            // method and can drift under noise). Try the half step along the change of the
            // denominator; if it does not help either, go on with the plain step. (Quarter and
            // eighth steps as well helped in under 1 % of the cases on real data, at the cost
            // of two more numerator solves each time.)
            let (q0, q1) = (prev.q.coeffs(), cand.q.coeffs());
            let coeff = |c: &[f64], k: usize| c.get(k).copied().unwrap_or(0.0);
            let half: Vec<f64> = (0..=n)
                .map(|k| {
                    let (a, b) = (coeff(q0, k), coeff(q1, k));
                    a + 0.5 * (b - a)
                })
                .collect();
            let c = judge(Polynomial::new(half), &mut judge_qv)?;
            if c.cost < low {
                cand = c;
                cand_qv = false;
            }
        }
        // Progress means a decrease of the output error by more than 1e-8 relative; three
        // iterations without progress end the run (the toolbox always runs 20).
        let improved = lowest.is_none_or(|l| cand.cost < l * (1.0 - 1e-8));
        let lower = lowest.is_none_or(|l| cand.cost < l);
        let stationary = lowest.is_some_and(|l| (cand.cost - l).abs() <= 1e-6 * l);
        history.push(cand.cost.sqrt());
        let change = trajectory.last().map(|c| rel_change(c.q.coeffs(), cand.q.coeffs()));
        if cand_qv {
            std::mem::swap(&mut weights, &mut qv);
        } else {
            std::mem::swap(&mut weights, &mut judge_qv);
        }
        if lower {
            lowest = Some(cand.cost);
        }
        if improved {
            misses = 0;
        } else {
            misses += 1;
        }
        trajectory.push(cand);
        // Converged when the denominator stops changing, or when the output error is at the
        // rounding floor and no iteration can lower it.
        let at_floor = lowest.is_some_and(|l| l.sqrt() <= 64.0 * f64::EPSILON);
        if change.is_some_and(|c| c <= options.rel_tolerance) || at_floor {
            termination = Termination::Converged;
            break;
        }
        if misses >= 3 {
            termination = if stationary { Termination::Converged } else { Termination::Stalled };
            break;
        }
        if it == sk_iterations && options.method != Method::Levy {
            termination = Termination::MaxIterations;
        }
        if !usable_weights(&weights) {
            // The denominator vanished on the axis (a pole exactly on a sample).
            termination = Termination::Stalled;
            break;
        }
    }
    // The best admissible iterate. Reflection (roots, then a numerator refit) is only worth
    // computing for an iterate whose own error beats the best admissible one found so far:
    // reflecting moves a model away from the unconstrained optimum its numerator was fitted
    // for. Taking iterates in order of increasing error, the search ends at the first one that
    // cannot win. At most `MAX_REFLECTIONS` unstable iterates are reflected: the iterates of a
    // converging run are near copies of each other, and so are their reflections; past that
    // only stable iterates (a Routh test each) are considered.
    const MAX_REFLECTIONS: usize = 2;
    trajectory.sort_by(|a, b| a.cost.total_cmp(&b.cost));
    let mut best: Option<Candidate> = None;
    let mut reflections = 0;
    for c in &trajectory {
        if best.as_ref().is_some_and(|b| c.cost >= b.cost) {
            break;
        }
        let stable = options.stability == Stability::Ignore || c.q.is_hurwitz();
        if !stable && reflections >= MAX_REFLECTIONS {
            continue;
        }
        reflections += usize::from(!stable);
        let adm = admissible(c)?;
        if best.as_ref().is_none_or(|b| adm.cost < b.cost) {
            best = Some(adm);
        }
    }
    let best = best.ok_or(FitError::Breakdown { iteration: 1 })?;
    Ok(SkRun { best, history, iterations, termination, last_condition, rank_deficient })
}

/// Least-squares numerator of degree `num_degree` (with a factor `s^zeros_at_origin`) for a fixed
/// denominator `den`, minimising the weighted output error `Σ wₗ |H - P/Q|²`.
///
/// # Errors
///
/// [`FitError::Denominator`] for a zero or non-finite denominator, [`FitError::TooFewSamples`],
/// [`FitError::TooManyZerosAtOrigin`], [`FitError::Breakdown`].
pub fn fit_numerator(
    data: &FrequencyResponse,
    den: &Polynomial,
    num_degree: usize,
    zeros_at_origin: usize,
) -> Result<Polynomial, FitError> {
    if den.is_zero() || den.check_finite().is_err() {
        return Err(FitError::Denominator(format!("{:?}", den.coeffs())));
    }
    if zeros_at_origin > num_degree {
        return Err(FitError::TooManyZerosAtOrigin { zeros: zeros_at_origin, num: num_degree });
    }
    let needed = num_degree + 1 - zeros_at_origin;
    if 2 * data.len() < needed {
        return Err(FitError::TooFewSamples { needed, got: data.len(), equations: 2 * data.len() });
    }
    let ctx = Ctx::new(data, num_degree.max(den.degree().unwrap_or(0)));
    let n = den.degree().unwrap_or(0);
    // Scaled denominator Q̃(s̃) = Q(ω₀ s̃) / ω₀ⁿ (leading coefficient kept as given).
    let q = den.scale_variable(ctx.w0).scale(ctx.w0.powi(-(n as i32)));
    let p = ctx
        .numerator_for(&q, num_degree, zeros_at_origin)
        .ok_or(FitError::Breakdown { iteration: 1 })?;
    Ok(ctx.unscale_num(&p, n))
}

/// Relative RMS error `sqrt(Σ wₗ |H - Ĥ|² / Σ wₗ |H|²)` of `model` on `data`.
pub fn rel_rms_error(data: &FrequencyResponse, model: &RationalFunction) -> f64 {
    let (mut num, mut den) = (0.0, 0.0);
    for ((&w, &h), &wt) in data.omega().iter().zip(data.response()).zip(data.weights()) {
        num += wt * (h - model.eval_jw(w)).norm_sqr();
        den += wt * h.norm_sqr();
    }
    if den > 0.0 { (num / den).sqrt() } else { num.sqrt() }
}

fn check_options(data: &FrequencyResponse, o: &FitOptions) -> Result<(), FitError> {
    if o.zeros_at_origin > o.num_degree {
        return Err(FitError::TooManyZerosAtOrigin { zeros: o.zeros_at_origin, num: o.num_degree });
    }
    if o.strictly_proper && o.num_degree >= o.den_degree {
        return Err(FitError::NotStrictlyProper { num: o.num_degree, den: o.den_degree });
    }
    let needed = o.n_params();
    if 2 * data.len() < needed {
        return Err(FitError::TooFewSamples { needed, got: data.len(), equations: 2 * data.len() });
    }
    Ok(())
}

fn rel_change(a: &[f64], b: &[f64]) -> f64 {
    let num: f64 = a.iter().zip(b).map(|(x, y)| (x - y) * (x - y)).sum::<f64>().sqrt();
    let den: f64 = b.iter().map(|y| y * y).sum::<f64>().sqrt();
    if den > 0.0 { num / den } else { num }
}

/// A model in scaled variables with its weighted squared relative cost.
#[derive(Debug, Clone)]
struct Candidate {
    q: Polynomial,
    p: Polynomial,
    cost: f64,
    /// Poles reflected from the right half-plane to obtain `q`.
    reflected: usize,
}

/// Result of one linearised solve, in scaled variables.
struct LinearSolution {
    q: Polynomial,
    p: Polynomial,
    condition: f64,
    rank_deficient: bool,
}

/// Iteration state: scaled samples and powers of `s̃ₗ = jωₗ/ω₀`.
struct Ctx {
    w0: f64,
    h0: f64,
    s: Vec<Complex64>,
    h: Vec<Complex64>,
    sqrt_w: Vec<f64>,
    /// The powers by degree, `by_degree[k][l] = s̃ₗᵏ` for `k = 0..=max_degree`: the columns of
    /// the least-squares matrices.
    by_degree: Vec<Vec<Complex64>>,
    /// `Σ wₗ |H̃ₗ|²`, the normalisation of the relative cost.
    norm: f64,
    /// The buffers of the iterations, borrowed by one method at a time.
    work: RefCell<Work>,
}

/// The reusable buffers of one fit: the least-squares workspace and the per-sample factors of
/// the linearised systems. A thread keeps the buffers of its last fit ([`SPARE`]) for the next,
/// so that the fits of successive orders and couplings allocate none of them again.
#[derive(Default)]
struct Work {
    ls: lstsq::Workspace,
    inv_q: Vec<Complex64>,
    inv: Vec<Complex64>,
    hl: Vec<Complex64>,
}

thread_local! {
    /// The buffers of the last fit that ended on this thread.
    static SPARE: Cell<Option<Work>> = const { Cell::new(None) };
}

impl Drop for Ctx {
    fn drop(&mut self) {
        let work = std::mem::take(self.work.get_mut());
        SPARE.with(|spare| spare.set(Some(work)));
    }
}

impl Ctx {
    fn new(data: &FrequencyResponse, max_degree: usize) -> Self {
        let omega = data.omega();
        let w0 = (omega[0] * omega[omega.len() - 1]).sqrt();
        let h0 = data.response().iter().map(|h| h.norm()).fold(0.0, f64::max);
        let h0 = if h0 > 0.0 { h0 } else { 1.0 };
        let s: Vec<Complex64> = omega.iter().map(|&w| Complex64::new(0.0, w / w0)).collect();
        let h: Vec<Complex64> = data.response().iter().map(|&v| v / h0).collect();
        let sqrt_w: Vec<f64> = data.weights().iter().map(|w| w.sqrt()).collect();
        let norm = h.iter().zip(&sqrt_w).map(|(h, sw)| sw * sw * h.norm_sqr()).sum::<f64>();
        // Degree by degree, each the previous times s̃ (the same products, in the same order,
        // as a running power per sample).
        let mut by_degree: Vec<Vec<Complex64>> = Vec::with_capacity(max_degree + 1);
        by_degree.push(vec![Complex64::new(1.0, 0.0); s.len()]);
        for k in 1..=max_degree {
            let next = by_degree[k - 1].iter().zip(&s).map(|(p, &sl)| p * sl).collect();
            by_degree.push(next);
        }
        let norm = if norm > 0.0 { norm } else { 1.0 };
        let work = RefCell::new(SPARE.with(Cell::take).unwrap_or_default());
        Ctx { w0, h0, s, h, sqrt_w, by_degree, norm, work }
    }

    fn len(&self) -> usize {
        self.s.len()
    }

    /// `Q₀(s̃ₗ) = ∏ (s̃ₗ − pᵢ/ω₀)` for poles `pᵢ` in rad/s; non-finite poles are skipped.
    fn pole_weights(&self, poles: &[Complex64]) -> Vec<Complex64> {
        self.s
            .iter()
            .map(|&s| {
                poles
                    .iter()
                    .filter(|p| p.is_finite())
                    .fold(Complex64::new(1.0, 0.0), |acc, &p| acc * (s - p / self.w0))
            })
            .collect()
    }

    /// One linearised solve: minimise `Σ |wₗ/dₗ|² |Q̃(s̃ₗ) H̃ₗ - P̃(s̃ₗ)|²` with `Q̃` monic.
    /// With `dₗ = 1` this is Levy's problem; with `dₗ = |Q̃₋₁(s̃ₗ)|` it is one SK iteration.
    fn linear_step(
        &self,
        n: usize,
        m: usize,
        z: usize,
        qprev: &[Complex64],
    ) -> Option<LinearSolution> {
        self.relaxed_step(n, m, z, qprev).or_else(|| self.monic_step(n, m, z, qprev))
    }

    /// The monic form: `q̃ₙ = 1` fixed, the rest by least squares.
    fn monic_step(
        &self,
        n: usize,
        m: usize,
        z: usize,
        qprev: &[Complex64],
    ) -> Option<LinearSolution> {
        let np = m + 1 - z;
        let cols = n + np;
        let rows = 2 * self.len();
        let mut a = lstsq::Dense::zeros(rows, cols);
        let mut b = vec![0.0; rows];
        for l in 0..self.len() {
            let c = self.sqrt_w[l] / qprev[l].norm();
            let pw = |k: usize| self.by_degree[k][l];
            let hl = self.h[l] * c;
            for k in 0..n {
                let v = hl * pw(k);
                a.set(2 * l, k, v.re);
                a.set(2 * l + 1, k, v.im);
            }
            for k in 0..np {
                let v = -pw(k + z) * c;
                a.set(2 * l, n + k, v.re);
                a.set(2 * l + 1, n + k, v.im);
            }
            let r = -hl * pw(n);
            b[2 * l] = r.re;
            b[2 * l + 1] = r.im;
        }
        let sol = lstsq::solve(a, &b)?;
        let mut q = sol.x[..n].to_vec();
        q.push(1.0);
        let mut p = vec![0.0; z];
        p.extend_from_slice(&sol.x[n..]);
        Some(LinearSolution {
            q: Polynomial::new(q),
            p: Polynomial::new(p),
            condition: sol.condition,
            rank_deficient: sol.rank < cols,
        })
    }

    /// The relaxed form (Gustavsen 2006, "relaxed vector fitting", here applied to SK): all
    /// `n + 1` denominator coefficients are free, and the scale is fixed instead by one extra
    /// equation `(1/L) Σₗ Re[Q̃(s̃ₗ)/Q̃₋₁(s̃ₗ)] = 1`. Fixing the mean of `Q/Q₋₁` rather than the
    /// leading coefficient keeps the iteration from being pulled by the normalisation, which
    /// markedly improves convergence on noisy data. Returns `None` when the leading coefficient
    /// comes out (numerically) zero, so the caller falls back to the monic form.
    fn relaxed_step(
        &self,
        n: usize,
        m: usize,
        z: usize,
        qprev: &[Complex64],
    ) -> Option<LinearSolution> {
        let np = m + 1 - z;
        let cols = n + 1 + np;
        let len = self.len();
        let rows = 2 * len + 1;
        let mut work = self.work.borrow_mut();
        let Work { ls, inv_q, inv, hl, .. } = &mut *work;
        // Per sample: 1/Q₋₁, w/Q₋₁ and w H/Q₋₁.
        inv_q.clear();
        inv_q.extend(qprev.iter().map(|q| 1.0 / q));
        inv.clear();
        inv.extend(inv_q.iter().zip(&self.sqrt_w).map(|(q, w)| q * w));
        hl.clear();
        hl.extend(self.h.iter().zip(inv.iter()).map(|(h, i)| h * i));
        let scale: f64 = hl.iter().fold(0.0, |acc, h| acc + h.norm_sqr());
        // The relaxation row, weighted like the data rows: ‖w H/Q₋₁‖ / L.
        let beta = scale.sqrt() / len as f64;
        // Column by column (the matrix is column-major), every entry written once.
        let (a, b) = ls.system(rows, cols);
        let mut out = a.chunks_exact_mut(rows);
        for (column, col) in self.by_degree[..=n].iter().zip(&mut out) {
            // Σₗ s̃ₗᵏ/Q₋₁(s̃ₗ), the column's entry in the relaxation row.
            let mut mean = 0.0;
            for (((pw, iq), h), pair) in
                column.iter().zip(inv_q.iter()).zip(hl.iter()).zip(col.chunks_exact_mut(2))
            {
                mean += (pw * iq).re;
                let v = h * pw;
                (pair[0], pair[1]) = (v.re, v.im);
            }
            col[rows - 1] = beta * mean / len as f64;
        }
        for (column, col) in self.by_degree[z..z + np].iter().zip(out) {
            for ((pw, i), pair) in column.iter().zip(inv.iter()).zip(col.chunks_exact_mut(2)) {
                let v = -pw * i;
                (pair[0], pair[1]) = (v.re, v.im);
            }
            col[rows - 1] = 0.0;
        }
        b.fill(0.0);
        b[2 * len] = beta;
        let (condition, rank) = ls.solve()?;
        let x = ls.x();
        let lead = x[n];
        let qmax = x[..=n].iter().fold(0.0f64, |acc, v| acc.max(v.abs()));
        if lead.is_nan() || lead.abs() <= 1e-10 * qmax {
            return None;
        }
        let q: Vec<f64> = x[..=n].iter().map(|v| v / lead).collect();
        let mut p = Vec::with_capacity(z + np);
        p.resize(z, 0.0);
        p.extend(x[n + 1..].iter().map(|v| v / lead));
        Some(LinearSolution {
            q: Polynomial::new(q),
            p: Polynomial::new(p),
            condition,
            rank_deficient: rank < cols,
        })
    }

    /// `Q̃(s̃ₗ)` at every sample.
    fn q_values(&self, q: &Polynomial) -> Vec<Complex64> {
        let mut v = Vec::with_capacity(self.len());
        self.q_values_into(q, &mut v);
        v
    }

    /// As [`Ctx::q_values`], into `out` (its previous contents replaced).
    fn q_values_into(&self, q: &Polynomial, out: &mut Vec<Complex64>) {
        out.clear();
        out.extend(self.s.iter().map(|s| q.eval_jw(s.im)));
    }

    /// Output-error least-squares numerator for a fixed scaled denominator.
    fn numerator_for(&self, q: &Polynomial, m: usize, z: usize) -> Option<Polynomial> {
        self.numerator_with(&self.q_values(q), m, z)
    }

    /// As [`Ctx::numerator_for`], given the denominator's values `qv` at the samples.
    fn numerator_with(&self, qv: &[Complex64], m: usize, z: usize) -> Option<Polynomial> {
        let np = m + 1 - z;
        let len = self.len();
        let rows = 2 * len;
        let mut work = self.work.borrow_mut();
        let Work { ls, inv_q, .. } = &mut *work;
        inv_q.clear();
        inv_q.extend(self.sqrt_w.iter().zip(qv).map(|(&w, q)| Complex64::new(w, 0.0) / q));
        // Column by column (the matrix is column-major), every entry written once.
        let (a, b) = ls.system(rows, np);
        for (column, out) in self.by_degree[z..z + np].iter().zip(a.chunks_exact_mut(rows)) {
            for ((pw, iq), pair) in column.iter().zip(inv_q.iter()).zip(out.chunks_exact_mut(2)) {
                let v = pw * iq;
                (pair[0], pair[1]) = (v.re, v.im);
            }
        }
        for ((h, w), pair) in self.h.iter().zip(&self.sqrt_w).zip(b.chunks_exact_mut(2)) {
            let r = h * w;
            (pair[0], pair[1]) = (r.re, r.im);
        }
        ls.solve()?;
        let mut p = Vec::with_capacity(z + np);
        p.resize(z, 0.0);
        p.extend_from_slice(ls.x());
        Some(Polynomial::new(p))
    }

    fn candidate(&self, q: Polynomial, p: Polynomial) -> Candidate {
        let cost = self.cost(&q, &p);
        Candidate { q, p, cost, reflected: 0 }
    }

    /// As [`Ctx::candidate`], given the denominator's values `qv` at the samples.
    fn candidate_with(&self, q: Polynomial, qv: &[Complex64], p: Polynomial) -> Candidate {
        let cost = self.cost_with(qv, &p);
        Candidate { q, p, cost, reflected: 0 }
    }

    /// `Σ wₗ |H̃ₗ - P̃/Q̃|² / Σ wₗ |H̃ₗ|²` (infinite if the model is not finite on the samples).
    fn cost(&self, q: &Polynomial, p: &Polynomial) -> f64 {
        // The values of `q` computed on the way (no buffer).
        self.cost_by(p, |l| q.eval_jw(self.s[l].im))
    }

    /// As [`Ctx::cost`], given the denominator's values `qv` at the samples.
    fn cost_with(&self, qv: &[Complex64], p: &Polynomial) -> f64 {
        self.cost_by(p, |l| qv[l])
    }

    /// The relative cost with the denominator's value at sample `l` given by `q_at(l)`.
    fn cost_by(&self, p: &Polynomial, q_at: impl Fn(usize) -> Complex64) -> f64 {
        let mut acc = 0.0;
        for l in 0..self.len() {
            let e = self.h[l] - p.eval_jw(self.s[l].im) / q_at(l);
            acc += self.sqrt_w[l] * self.sqrt_w[l] * e.norm_sqr();
        }
        let c = acc / self.norm;
        if c.is_finite() { c } else { f64::INFINITY }
    }

    fn errors(&self, c: &Candidate) -> (f64, f64) {
        // The largest squared moduli, one square root each (no `hypot` per sample).
        let hmax = self.h.iter().map(|h| h.norm_sqr()).fold(0.0, f64::max).sqrt();
        let emax = self
            .s
            .iter()
            .zip(&self.h)
            .map(|(s, &h)| (h - c.p.eval_jw(s.im) / c.q.eval_jw(s.im)).norm_sqr())
            .fold(0.0, f64::max)
            .sqrt();
        (c.cost.sqrt(), if hmax > 0.0 { emax / hmax } else { emax })
    }

    /// Levenberg–Marquardt on the true output error, parameters `q̃₀..q̃ₙ₋₁, p̃_z..p̃ₘ`.
    fn levenberg_marquardt(
        &self,
        start: Candidate,
        o: &FitOptions,
        history: &mut Vec<f64>,
    ) -> (Candidate, usize, Termination) {
        let (n, m, z) = (o.den_degree, o.num_degree, o.zeros_at_origin);
        let np = m + 1 - z;
        let cols = n + np;
        let rows = 2 * self.len();
        let mut cur = start;
        let mut lambda: f64 = 1e-3;
        let mut steps = 0;
        // Every entry of the Jacobian and the residual is rewritten each iteration.
        let mut jac = lstsq::Dense::zeros(rows, cols);
        let mut rhs = vec![0.0; rows];
        let mut factored = lstsq::Factored::default();
        let mut damped = lstsq::Workspace::new();
        for _ in 0..o.refine_iterations {
            // Residual r = √w (H̃ - P̃/Q̃); ∂r/∂p̃ₖ = -√w s̃^(k+z)/Q̃; ∂r/∂q̃ₖ = √w P̃ s̃ᵏ/Q̃².
            for l in 0..self.len() {
                let sw = self.sqrt_w[l];
                let qv = cur.q.eval_jw(self.s[l].im);
                let pv = cur.p.eval_jw(self.s[l].im);
                let r = (self.h[l] - pv / qv) * sw;
                rhs[2 * l] = -r.re;
                rhs[2 * l + 1] = -r.im;
                let dq = pv / (qv * qv) * sw;
                for k in 0..n {
                    let v = dq * self.by_degree[k][l];
                    jac.set(2 * l, k, v.re);
                    jac.set(2 * l + 1, k, v.im);
                }
                let dp = -Complex64::new(sw, 0.0) / qv;
                for k in 0..np {
                    let v = dp * self.by_degree[k + z][l];
                    jac.set(2 * l, n + k, v.re);
                    jac.set(2 * l + 1, n + k, v.im);
                }
            }
            // One factorisation serves every trial λ (damping scaled by the column norms).
            factored.refactor(&mut jac, &rhs);
            let mut improved = false;
            while lambda < 1e12 {
                let Some(dx) = factored.solve_damped_in(lambda, &mut damped) else { break };
                let mut q = cur.q.padded(n + 1);
                for (qk, dk) in q.iter_mut().zip(&dx[..n]) {
                    *qk += dk;
                }
                q[n] = 1.0;
                let mut p = cur.p.padded(m + 1);
                for k in 0..np {
                    p[k + z] += dx[n + k];
                }
                let cand = self.candidate(Polynomial::new(q), Polynomial::new(p));
                let admissible = o.stability == Stability::Ignore || cand.q.is_hurwitz();
                if admissible && cand.cost < cur.cost {
                    let decrease = (cur.cost - cand.cost) / cur.cost.max(f64::MIN_POSITIVE);
                    cur = Candidate { reflected: cur.reflected, ..cand };
                    lambda = (lambda / 3.0).max(1e-12);
                    steps += 1;
                    history.push(cur.cost.sqrt());
                    improved = true;
                    if decrease <= o.rel_tolerance {
                        return (cur, steps, Termination::Converged);
                    }
                    break;
                }
                lambda *= 4.0;
            }
            if !improved {
                let term = if steps == 0 { Termination::Stalled } else { Termination::Converged };
                return (cur, steps, term);
            }
        }
        (cur, steps, Termination::MaxIterations)
    }

    /// Maps a scaled model back to the original frequency variable.
    fn unscale(&self, p: &Polynomial, q: &Polynomial) -> RationalFunction {
        let n = q.degree().unwrap_or(0);
        let qn = q.scale_variable(1.0 / self.w0).scale(self.w0.powi(n as i32));
        RationalFunction::new(self.unscale_num(p, n), qn)
    }

    fn unscale_num(&self, p: &Polynomial, n: usize) -> Polynomial {
        p.scale_variable(1.0 / self.w0).scale(self.h0 * self.w0.powi(n as i32))
    }
}
