//! The per-coupling drivers: WA (A∞ given) and NA (A∞ estimated), with the order search.
//!
//! For each order `n` the drivers
//! 1. fit the data with fdi-fit (Sanathanan–Koerner by default, poles reflected into the left
//!    half-plane): WA fits `K(jω) = B + jω(A − A∞)` (10) by `s P'(s)/Q(s)`, `deg P' = n − 2`;
//!    NA fits `A(jω) = A + B/(jω)` (26) by `R(s)/Q(s)`, `deg R = deg Q = n` (29);
//! 2. keep the denominator `Q` and re-estimate the numerator by linear least squares in the
//!    structured form `a + P'(s)/Q(s)` (`a = 0` for WA, `a = Â∞` for NA), so that relative
//!    degree 1 of `K(s) = s P'(s)/Q(s)` holds for the estimate itself (see [`NaStructure`]);
//! 3. refine `(a, P', Q)` by Levenberg–Marquardt on `(1 − R²_A) + (1 − R²_B)`, keeping `Q` stable
//!    ([`RadiationOptions::refine`]);
//! 4. compute R² of the reconstructed added mass and damping (23) and, unless passivity is
//!    ignored, the exact passivity test.
//!
//! The search stops at the smallest order the [`OrderRule`](crate::OrderRule) accepts (and that
//! is passive, with [`PassivityMode::Select`]). Its cost is bounded: it also stops after
//! [`STALL_ORDERS`] orders that did not remove [`STALL_GAIN`] of the remaining misfit of the best
//! order so far (nor, close to the threshold, [`GAP_GAIN`] of what separates it from the
//! threshold), and before an order with more parameters than 3/4 of the real equations.
//!
//! Every candidate is made admissible ([`crate::admissible`]) before it is judged: poles the
//! samples cannot resolve get the smallest admissible damping, negligible modes are removed.
//!
//! **Why WA fits `K(jω)` with a prescribed zero rather than `K(jω)/(jω)`.** The toolbox fits
//! `K/(jω)` by `P'/Q` with `deg P' = n − 2`. Fitting `K` by `s P'(s)/Q(s)` (fdi-fit with
//! `zeros_at_origin = 1`, `num_degree = n − 1`) is the same family of models, and with weights
//! `1/ω²` the same least-squares problem, since `|Q K/(jω) − P'|² = |Q K − jω P'|²/ω²`
//! ([`Weighting::AddedMass`], the default). Doing it this way keeps the weighting a free choice
//! ([`Weighting`]), returns the kernel in the form the rest of the crate uses, and lets fdi-fit's
//! stability enforcement act on the kernel's own denominator. Either way the zero at s = 0 and the
//! relative degree are exact (the numerator coefficient of s⁰ is not a parameter).

use fdi_fit::{FitOptions, FrequencyResponse, Method, Stability};

use crate::admissible::{self, Band};
use crate::model::{
    Admissibility, OrderScanEntry, OrderSelection, RefinementReport, r_squared, reconstruct_kernel,
};
use crate::options::{NaStructure, OrderRule, PassivityMode, Weighting};
use crate::passivity::{self, check_passivity};
use crate::structured::{Problem, total_sum_of_squares};
use crate::{
    Complex64, DataError, EnforcementReport, RadiationData, RadiationError, RadiationModel,
    RadiationOptions,
};
use fdi_fit::{FitReport, Polynomial, RationalFunction};

/// Identifies the fluid-memory model of one coupling when the infinite-frequency added mass
/// `a_inf` is known (the toolbox's "WA" case).
///
/// # Errors
///
/// [`RadiationError::NonFiniteAInf`], [`RadiationError::InvalidOrders`],
/// [`RadiationError::InvalidThreshold`], [`DataError::AllZero`] (wrapped),
/// [`RadiationError::TooFewFrequencies`] when even the smallest order has more parameters than
/// real equations, and the fit and root-finding errors of the layers below.
///
/// # Examples
///
/// ```
/// use fdi_radiation::{identify, RadiationData, RadiationOptions};
/// use fdi_poly::{Polynomial, RationalFunction};
///
/// // Data from K(s) = (3s² + 2s) / (s³ + 2s² + 2.5s + 1), A∞ = 10.
/// let k = RationalFunction::new(Polynomial::new(vec![0.0, 2.0, 3.0]), Polynomial::new(vec![1.0, 2.5, 2.0, 1.0]));
/// let omega: Vec<f64> = (0..80).map(|l| 0.02 * 1.08f64.powi(l)).collect();
/// let added_mass = omega.iter().map(|&w| 10.0 + k.eval_jw(w).im / w).collect();
/// let damping = omega.iter().map(|&w| k.eval_jw(w).re).collect();
/// let data = RadiationData::new(omega, added_mass, damping)?;
/// let mut options = RadiationOptions::default();
/// options.r2_threshold = 0.9999; // order 2 already reaches 0.99
/// let model = identify(&data, 10.0, &options)?;
/// assert_eq!(model.order, 3);
/// assert!(model.r2_a > 0.999999 && model.r2_b > 0.999999);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn identify(
    data: &RadiationData,
    a_inf: f64,
    options: &RadiationOptions,
) -> Result<RadiationModel, RadiationError> {
    if !a_inf.is_finite() {
        return Err(RadiationError::NonFiniteAInf { value: a_inf });
    }
    run(data, Some(a_inf), options)
}

/// Identifies the fluid-memory model and the infinite-frequency added mass of one coupling from
/// `A(ω)`, `B(ω)` alone (the toolbox's "NA" case, for strip-theory codes without A∞).
///
/// # Errors
///
/// As [`identify`], without the A∞ check.
///
/// # Examples
///
/// ```
/// use fdi_radiation::{identify_estimating_a_inf, RadiationData, RadiationOptions};
/// use fdi_poly::{Polynomial, RationalFunction};
///
/// let k = RationalFunction::new(Polynomial::new(vec![0.0, 2.0]), Polynomial::new(vec![1.0, 0.8, 1.0]));
/// let omega: Vec<f64> = (1..=80).map(|l| 0.05 * l as f64).collect();
/// let added_mass = omega.iter().map(|&w| 7.5 + k.eval_jw(w).im / w).collect();
/// let damping = omega.iter().map(|&w| k.eval_jw(w).re).collect();
/// let model = identify_estimating_a_inf(&RadiationData::new(omega, added_mass, damping)?, &RadiationOptions::default())?;
/// assert!(model.a_inf_estimated);
/// assert!((model.a_inf - 7.5).abs() < 1e-8);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn identify_estimating_a_inf(
    data: &RadiationData,
    options: &RadiationOptions,
) -> Result<RadiationModel, RadiationError> {
    run(data, None, options)
}

/// How much lower than the previous order's relative RMS error the first SK run of an order must
/// end for the second start to be skipped.
const SECOND_START_GAIN: f64 = 0.98;

/// The order search stops after this many orders without a gain of [`STALL_GAIN`].
const STALL_ORDERS: usize = 6;

/// A new order counts as a gain when it removes at least this fraction of the remaining
/// misfit `1 − min(R²_A, R²_B)` of the best order so far.
const STALL_GAIN: f64 = 0.05;

/// A new order also counts as a gain when it closes at least this fraction of the gap between
/// the best `min(R²_A, R²_B)` so far and the threshold: a coupling just short of the threshold
/// (the FPSO's 1-3 at 0.9894 from order 8, 0.9898 at 12, 0.9900 at 14) is not left there by
/// the 5 % rule, whose steps are then smaller than the gap.
const GAP_GAIN: f64 = 0.25;

/// The out-of-reach rule looks at the best misfit's decrease over this many orders.
const REACH_WINDOW: usize = 3;

/// The out-of-reach rule applies from this order on (below it one more resonance captured can
/// still change the misfit by orders of magnitude).
const REACH_FROM: usize = 7;

/// The out-of-reach rule applies only to a misfit at least this many times the allowed one,
/// and at least [`REACH_POOR`]: a plateau just short of the threshold may be one resonance away
/// from it.
const REACH_FAR: f64 = 10.0;

/// The smallest misfit the out-of-reach rule applies to (R² below 0.9), whatever the threshold:
/// a fit that good may still be worth refining towards a strict threshold.
const REACH_POOR: f64 = 0.1;

/// The out-of-reach rule stops when the misfit extrapolated to the largest order is still this
/// many times the misfit the threshold allows.
const REACH_MARGIN: f64 = 4.0;

/// Whether the threshold is out of reach: `best[j]` is the best misfit of the rule up to the
/// `j`-th order tried (`first + j`); when the misfit is [`REACH_FAR`] times `allowed` (and at
/// least [`REACH_POOR`]) and,
/// decreasing at its geometric rate over the last [`REACH_WINDOW`] orders, would still be
/// [`REACH_MARGIN`] times `allowed` at order `last`, no order up to `last` is expected to meet
/// the rule.
fn out_of_reach(best: &[f64], first: usize, last: usize, allowed: f64) -> bool {
    let j = best.len().saturating_sub(1);
    let n = first + j;
    if j < REACH_WINDOW || n < REACH_FROM || n >= last {
        return false;
    }
    let (now, then) = (best[j], best[j - REACH_WINDOW]);
    if !(now > (REACH_FAR * allowed).max(REACH_POOR) && then > 0.0) {
        return false;
    }
    let rate = (now / then).min(1.0).powf(1.0 / REACH_WINDOW as f64);
    now * rate.powi((last - n) as i32) > REACH_MARGIN * allowed
}

/// An SK start carried through the structured step.
struct Finished {
    /// `(1 − R²_A) + (1 − R²_B)` of the result.
    cost: f64,
    a_inf: f64,
    kernel: RationalFunction,
    refinement: Option<RefinementReport>,
    /// The SK fit's report.
    report: FitReport,
}

/// One fitted order.
#[derive(Debug, Clone)]
struct Candidate {
    order: usize,
    kernel: RationalFunction,
    poles: Vec<Complex64>,
    a_inf: f64,
    r2_a: f64,
    r2_b: f64,
    stable: bool,
    fit_report: FitReport,
    refinement: Option<RefinementReport>,
    passivity: Option<crate::PassivityReport>,
    /// The lowest relative RMS error of the SK runs at this order (gates the second start of
    /// the next order).
    sk_error: f64,
    /// What the admissibility rule changed.
    admissibility: Admissibility,
}

impl Candidate {
    fn entry(&self) -> OrderScanEntry {
        OrderScanEntry {
            order: self.order,
            r2_a: self.r2_a,
            r2_b: self.r2_b,
            stable: self.stable,
            passive: self.passivity.as_ref().map(|p| p.passive),
            a_inf: self.a_inf,
        }
    }
}

/// The data of one identification, prepared once for all orders.
struct Ctx<'a> {
    data: &'a RadiationData,
    /// Given A∞ (WA) or `None` (NA).
    a_inf: Option<f64>,
    options: &'a RadiationOptions,
    /// The samples' band, for the admissibility rule.
    band: Band,
    /// What fdi-fit fits: `K(jω)` (WA) or `A(jω)` (NA), with the weights of the initial fit.
    response: FrequencyResponse,
    problem: Problem,
}

impl<'a> Ctx<'a> {
    fn new(
        data: &'a RadiationData,
        a_inf: Option<f64>,
        options: &'a RadiationOptions,
        max_order: usize,
    ) -> Result<Self, RadiationError> {
        let omega = data.omega();
        let s_a = total_sum_of_squares(data.added_mass());
        let s_b = total_sum_of_squares(data.damping());
        // Weights on |ΔK(jω)|²; the NA fit works on A(jω) = K(jω)/(jω) + A∞, so it takes ω² times them.
        let (sa, sb) = (s_a.max(f64::MIN_POSITIVE), s_b.max(f64::MIN_POSITIVE));
        let mut u: Vec<f64> = omega
            .iter()
            .map(|&w| match options.weighting {
                Weighting::Balanced => 1.0 / sb + 1.0 / (w * w * sa),
                Weighting::Kernel => 1.0,
                Weighting::AddedMass => 1.0 / (w * w),
            })
            .collect();
        let (response, h) = match a_inf {
            Some(a) => (
                data.kernel_response(a),
                data.complex_added_mass().iter().map(|v| v - a).collect::<Vec<_>>(),
            ),
            None => {
                for (ul, &w) in u.iter_mut().zip(omega) {
                    *ul *= w * w;
                }
                (data.complex_added_mass(), data.complex_added_mass())
            }
        };
        let umax = u.iter().copied().fold(0.0, f64::max);
        if umax.is_finite() && umax > 0.0 {
            for ul in &mut u {
                *ul /= umax;
            }
        } else {
            u = vec![1.0; omega.len()];
        }
        let response = FrequencyResponse::new(omega.to_vec(), response)
            .and_then(|r| r.with_weights(u))
            .map_err(fdi_fit::FitError::from)?;
        let problem = Problem::new(omega, &h, s_a, s_b, a_inf.is_none(), max_order);
        Ok(Ctx { data, a_inf, options, band: Band::new(omega), response, problem })
    }

    fn n_params(&self, n: usize) -> usize {
        // The initial fit has the most parameters: n (Q) + n − 1 (sP', WA) or n + 1 (R, NA).
        match self.a_inf {
            Some(_) => 2 * n - 1,
            None => 2 * n + 1,
        }
    }

    /// Fits order `n`; `previous` is the fit of order `n − 1`, if any.
    fn fit_order(
        &self,
        n: usize,
        previous: Option<&Candidate>,
    ) -> Result<Candidate, RadiationError> {
        let needed = self.n_params(n);
        let n_freqs = self.data.n_freqs();
        if 2 * n_freqs < needed {
            return Err(RadiationError::TooFewFrequencies {
                order: n,
                needed,
                n_freqs,
                equations: 2 * n_freqs,
            });
        }
        let o = self.options;
        let mut fo = match self.a_inf {
            Some(_) => {
                let mut fo = FitOptions::new(n - 1, n);
                fo.zeros_at_origin = 1;
                fo.strictly_proper = true;
                fo
            }
            None => FitOptions::new(n, n),
        };
        fo.method = o.method;
        fo.max_iterations = o.max_iterations;
        fo.stability = Stability::Enforce;
        fo.second_start = false;
        // Two SK starts: Levy's, and poles spread over the band (fdi-fit's second start, run
        // here so that both can be carried through the structured refinement). The second runs
        // only where the first did not find the improvement over order n − 1 that the nested
        // model family promises: a first run at least `SECOND_START_GAIN` below the previous
        // order's error is in a good basin.
        let first = fdi_fit::fit(&self.response, &fo)?;
        let mut sk_error = first.report.rms_rel_error;
        let gate = previous.map(|p| SECOND_START_GAIN * p.sk_error).unwrap_or(0.0).max(1e-12);
        // Each start goes through the structured step and the lower final cost wins: SK's
        // weighted output error is not (1 − R²_A) + (1 − R²_B), so the better SK run is not
        // always the better model.
        let finish = |fit: fdi_fit::Fit| -> Result<Finished, RadiationError> {
            let (a_inf, kernel, refinement) = self.structured(&fit, n)?;
            let (r2_a, r2_b) = self.r2(&kernel, a_inf);
            let cost = (1.0 - r2_a) + (1.0 - r2_b);
            Ok(Finished { cost, a_inf, kernel, refinement, report: fit.report })
        };
        let mut best = finish(first)?;
        if o.method != Method::Levy && sk_error > gate {
            let omega = self.data.omega();
            fo.initial_poles = Some(fdi_fit::spread_poles(omega[0], omega[omega.len() - 1], n));
            let second = finish(fdi_fit::fit(&self.response, &fo)?)?;
            sk_error = sk_error.min(second.report.rms_rel_error);
            if second.cost < best.cost {
                best = second;
            }
        }
        let Finished { a_inf, kernel, refinement, mut report, .. } = best;
        let (kernel, a_inf, reflected, roots) = self.stabilised(kernel, a_inf, n)?;
        report.n_reflected_poles += reflected;
        let (kernel, a_inf, roots, admissibility) = self.admissible(kernel, a_inf, roots, n)?;
        let order = roots.len();
        let mut c = self.candidate(order, kernel, a_inf, report, refinement, roots)?;
        c.sk_error = sk_error;
        c.admissibility = admissibility;
        Ok(c)
    }

    /// The structured step for one SK fit: `(A∞, K, refinement)` with relative degree 1 built
    /// in (re-estimated numerator, then the Levenberg–Marquardt refinement), or the toolbox's
    /// truncation with [`NaStructure::TruncatedOriginal`].
    fn structured(
        &self,
        fit: &fdi_fit::Fit,
        n: usize,
    ) -> Result<(f64, RationalFunction, Option<RefinementReport>), RadiationError> {
        let o = self.options;
        let q = &fit.model.den;
        let mut refinement = None;
        let (a_inf, kernel) = match (self.a_inf, o.na_structure) {
            (None, NaStructure::TruncatedOriginal) => {
                // The toolbox: Â∞ = r_n, P'' = R − Â∞ Q (degree n − 1), K = s P'' with the sⁿ term dropped.
                let r = &fit.model.num;
                let a = r.coeff(n);
                let pp = r - &q.scale(a);
                let p = Polynomial::new((0..n - 1).map(|k| pp.coeff(k)).collect());
                (a, RationalFunction::new(p.shift_up(1), q.clone()))
            }
            (Some(a), _) if !o.refine => (a, fit.model.clone()),
            _ => {
                let start = self
                    .problem
                    .numerator(&self.problem.scale_den(q))
                    .ok_or(RadiationError::Breakdown { stage: "numerator", order: n })?;
                let m = if o.refine {
                    let r = self.problem.refine(start, o.refine_iterations);
                    refinement = Some(RefinementReport {
                        iterations: r.steps,
                        termination: r.termination,
                        cost_before: r.cost_before,
                        cost_after: r.cost_after,
                    });
                    r.model
                } else {
                    start
                };
                let (a, kernel) = passivity::kernel_of(&self.problem, &m);
                (self.a_inf.unwrap_or(a), kernel)
            }
        };
        Ok((a_inf, kernel, refinement))
    }

    /// Guarantees a stable kernel: the fit and the refinement only produce stable denominators,
    /// but the conversion between scaled and unscaled coefficients can move a pole that sits
    /// within rounding of the imaginary axis across it. Such poles are reflected and the
    /// numerator re-estimated for the reflected denominator.
    fn stabilised(
        &self,
        kernel: RationalFunction,
        a_inf: f64,
        order: usize,
    ) -> Result<(RationalFunction, f64, usize, Vec<Complex64>), RadiationError> {
        let q = self.problem.scale_den(&kernel.den);
        let roots = q.roots()?;
        if roots.iter().all(|p| p.re < 0.0) {
            return Ok((kernel, a_inf, 0, roots));
        }
        let (q, reflected) = q.reflect_unstable_roots()?;
        let m = self
            .problem
            .numerator(&q)
            .ok_or(RadiationError::Breakdown { stage: "numerator", order })?;
        let (a, kernel) = passivity::kernel_of(&self.problem, &m);
        let roots = self.problem.scale_den(&kernel.den).roots()?;
        Ok((kernel, self.a_inf.unwrap_or(a), reflected, roots))
    }

    /// Makes a stable kernel admissible ([`crate::admissible`]): inadmissible poles get the
    /// smallest admissible damping at their natural frequency and negligible modes are removed,
    /// each time with the numerator re-estimated for the new denominator. Returns the roots of
    /// the scaled denominator of the result.
    fn admissible(
        &self,
        mut kernel: RationalFunction,
        mut a_inf: f64,
        mut roots: Vec<Complex64>,
        order: usize,
    ) -> Result<(RationalFunction, f64, Vec<Complex64>, Admissibility), RadiationError> {
        let w0 = self.problem.w0;
        let mut report = Admissibility::default();
        let refit = |scaled: &[Complex64]| -> Result<(RationalFunction, f64), RadiationError> {
            let q = Polynomial::from_roots(scaled)?;
            let m = self
                .problem
                .numerator(&q)
                .ok_or(RadiationError::Breakdown { stage: "numerator", order })?;
            let (a, kernel) = passivity::kernel_of(&self.problem, &m);
            Ok((kernel, self.a_inf.unwrap_or(a)))
        };
        let poles: Vec<Complex64> = roots.iter().map(|p| p * w0).collect();
        if let Some(moved) = self.band.project(&poles) {
            report.poles_moved = moved.iter().zip(&poles).filter(|(a, b)| a != b).count();
            // Poles moved onto the same bound can land next to each other; a near double pole
            // makes the modal residues huge and cancelling, so one of the two goes.
            let moved = admissible::merge_close(&moved);
            report.modes_removed += poles.len() - moved.len();
            let scaled: Vec<Complex64> = moved.iter().map(|p| p / w0).collect();
            (kernel, a_inf) = refit(&scaled)?;
            roots = scaled;
        }
        // Minimal realisation: drop the modes that carry nothing, smallest first, while at
        // least two poles remain (relative degree 1 with the zero at s = 0 needs two). An order
        // the user fixed is kept.
        let k_max =
            kernel.freq_response(self.data.omega()).iter().map(|v| v.norm()).fold(0.0, f64::max);
        loop {
            if roots.len() <= 2
                || k_max.is_nan()
                || k_max <= 0.0
                || self.options.fixed_order.is_some()
            {
                break;
            }
            let dq = kernel.den.derivative();
            let peaks: Vec<f64> = roots
                .iter()
                .map(|&r| {
                    let p = r * w0;
                    let residue = kernel.num.eval_complex(p) / dq.eval_complex(p);
                    let pair = if p.im != 0.0 { 2.0 } else { 1.0 };
                    pair * residue.norm() / (-p.re).max(f64::MIN_POSITIVE)
                })
                .collect();
            let (weakest, peak) = peaks
                .iter()
                .copied()
                .enumerate()
                .min_by(|a, b| a.1.total_cmp(&b.1))
                .expect("at least three poles");
            if peak.is_nan() || peak >= admissible::NEGLIGIBLE_MODE * k_max {
                break;
            }
            let r = roots[weakest];
            let mut rest: Vec<Complex64> = roots.clone();
            rest.remove(weakest);
            if r.im != 0.0 {
                // Its conjugate goes with it.
                let (j, _) = rest
                    .iter()
                    .enumerate()
                    .min_by(|a, b| (a.1 - r.conj()).norm().total_cmp(&(b.1 - r.conj()).norm()))
                    .expect("a pair has a partner");
                rest.remove(j);
            }
            if rest.len() < 2 {
                break;
            }
            (kernel, a_inf) = refit(&rest)?;
            roots = rest;
            report.modes_removed += usize::from(r.im == 0.0) + 2 * usize::from(r.im != 0.0);
        }
        Ok((kernel, a_inf, roots, report))
    }

    /// The candidate of one order, given the roots of its scaled denominator.
    fn candidate(
        &self,
        order: usize,
        kernel: RationalFunction,
        a_inf: f64,
        fit_report: FitReport,
        refinement: Option<RefinementReport>,
        scaled_roots: Vec<Complex64>,
    ) -> Result<Candidate, RadiationError> {
        let poles: Vec<Complex64> = scaled_roots.into_iter().map(|p| p * self.problem.w0).collect();
        let stable = poles.iter().all(|p| p.re < 0.0);
        let (r2_a, r2_b) = self.r2(&kernel, a_inf);
        let passivity = match self.options.passivity {
            PassivityMode::Ignore => None,
            _ => Some(check_passivity(&kernel, self.data.omega())?),
        };
        let sk_error = fit_report.rms_rel_error;
        Ok(Candidate {
            admissibility: Admissibility::default(),
            order,
            kernel,
            poles,
            a_inf,
            r2_a,
            r2_b,
            stable,
            fit_report,
            refinement,
            passivity,
            sk_error,
        })
    }

    fn r2(&self, kernel: &RationalFunction, a_inf: f64) -> (f64, f64) {
        let rec = reconstruct_kernel(kernel, a_inf, self.data.omega());
        (
            r_squared(self.data.added_mass(), &rec.added_mass),
            r_squared(self.data.damping(), &rec.damping),
        )
    }

    /// Passivity enforcement of a candidate (see [`crate::passivity`]).
    fn enforce(&self, c: &mut Candidate) -> Result<EnforcementReport, RadiationError> {
        let bands_before =
            c.passivity.as_ref().map(|p| p.negative_bands.clone()).unwrap_or_default();
        let q = self.problem.scale_den(&c.kernel.den);
        let e = passivity::enforce(&self.problem, &q, self.data.omega())
            .ok_or(RadiationError::Breakdown { stage: "passivity enforcement", order: c.order })?;
        let (r2_a_before, r2_b_before) = (c.r2_a, c.r2_b);
        let mut success = false;
        if e.success {
            // Keep the denominator bit for bit; only the numerator (and Â∞) was re-estimated.
            let kernel = RationalFunction::new(e.kernel.num, c.kernel.den.clone());
            let a_inf = self.a_inf.unwrap_or(e.a);
            let roots = self.problem.scale_den(&kernel.den).roots()?;
            let (report, refinement) = (c.fit_report.clone(), c.refinement.clone());
            let updated = self.candidate(c.order, kernel, a_inf, report, refinement, roots)?;
            // The exact test of the returned kernel has the last word.
            if updated.passivity.as_ref().is_some_and(|p| p.passive) {
                *c = updated;
                success = true;
            }
        }
        Ok(EnforcementReport {
            success,
            r2_a_before,
            r2_b_before,
            r2_a_after: c.r2_a,
            r2_b_after: c.r2_b,
            bands_before,
            rounds: e.rounds,
            n_constraints: e.n_constraints,
            margin: e.margin,
        })
    }
}

fn run(
    data: &RadiationData,
    a_inf: Option<f64>,
    options: &RadiationOptions,
) -> Result<RadiationModel, RadiationError> {
    let orders = options.orders()?;
    if data.is_zero() {
        return Err(DataError::AllZero.into());
    }
    let ctx = Ctx::new(data, a_inf, options, *orders.end())?;
    let fixed = options.fixed_order.is_some();
    let mut cands: Vec<Candidate> = Vec::new();
    let mut chosen: Option<(usize, OrderSelection)> = None;
    let mut first_r2: Option<usize> = None;
    let mut enforced_at: Option<(usize, EnforcementReport)> = None;
    // The best passive model that enforcement made at an order that met the rule before it,
    // for when no order meets the rule once passive.
    let mut best_enforced: Option<(usize, Candidate, EnforcementReport)> = None;
    // The best min(R²_A, R²_B) so far and the order that reached it, for the stall rule.
    let mut best_key = f64::NEG_INFINITY;
    let mut best_at = 0;
    // The best misfit of the order rule so far, per order tried, for the out-of-reach rule.
    let mut best_misfit: Vec<f64> = Vec::new();
    let (first, last) = (*orders.start(), *orders.end());
    for n in orders {
        if !fixed && !cands.is_empty() {
            // Bounded cost: stop when more parameters have stopped paying, when the threshold is
            // out of reach, or when the data cannot support them (fewer than 4/3 real equations
            // per parameter).
            let stalled = !options.scan_to_max
                && (n >= best_at + STALL_ORDERS
                    || out_of_reach(&best_misfit, first, last, 1.0 - options.r2_threshold));
            if stalled || 2 * ctx.n_params(n) > 3 * data.n_freqs() {
                break;
            }
        }
        let previous = cands.last().filter(|c| c.order + 1 == n);
        let cand = match ctx.fit_order(n, previous) {
            Ok(c) => c,
            // Running out of equations ends the search; it is an error only if nothing was fitted.
            Err(e @ RadiationError::TooFewFrequencies { .. }) if cands.is_empty() => return Err(e),
            Err(RadiationError::TooFewFrequencies { .. }) => break,
            Err(e) => return Err(e),
        };
        let idx = cands.len();
        let key = cand.r2_a.min(cand.r2_b);
        let gap = options.r2_threshold - best_key;
        let mut gain = STALL_GAIN * (1.0 - best_key).max(0.0);
        if gap > 0.0 {
            gain = gain.min(GAP_GAIN * gap);
        }
        if cands.is_empty() || key > best_key + gain {
            (best_key, best_at) = (key, n);
        }
        let rule_misfit = 1.0
            - match options.order_rule {
                OrderRule::Both => cand.r2_a.min(cand.r2_b),
                OrderRule::Either => cand.r2_a.max(cand.r2_b),
            };
        best_misfit.push(best_misfit.last().map_or(rule_misfit, |&b: &f64| b.min(rule_misfit)));
        let meets = options.order_rule.accepts(cand.r2_a, cand.r2_b, options.r2_threshold);
        let passive = cand.passivity.as_ref().is_some_and(|p| p.passive);
        cands.push(cand);
        if fixed {
            chosen = Some((idx, OrderSelection::Fixed));
            break;
        }
        if meets && first_r2.is_none() {
            first_r2 = Some(idx);
        }
        if chosen.is_none() {
            match options.passivity {
                PassivityMode::Select if meets && passive => {
                    chosen = Some((idx, OrderSelection::ThresholdPassive));
                }
                m if m.enforces() && meets && !passive => {
                    // Enforce at this order; if the constrained numerator still meets the R² rule
                    // take it, else go on to the next order, where the denominator has more
                    // freedom and enforcement usually costs less (a low-order fit that dips
                    // below zero outside the data band can lose several percent of R²).
                    let mut enforced = cands[idx].clone();
                    let report = ctx.enforce(&mut enforced)?;
                    let ok = report.success
                        && options.order_rule.accepts(
                            enforced.r2_a,
                            enforced.r2_b,
                            options.r2_threshold,
                        );
                    if ok {
                        cands[idx] = enforced;
                        enforced_at = Some((idx, report));
                        chosen = Some((idx, OrderSelection::Threshold));
                    } else if report.success {
                        let key = |c: &Candidate| c.r2_a.min(c.r2_b);
                        if best_enforced.as_ref().is_none_or(|b| key(&enforced) > key(&b.1)) {
                            best_enforced = Some((idx, enforced, report));
                        }
                    }
                }
                m if (m == PassivityMode::Select || m.enforces()) && meets && passive => {
                    chosen = Some((idx, OrderSelection::ThresholdPassive));
                }
                m if m == PassivityMode::Select || m.enforces() => {}
                _ if meets => chosen = Some((idx, OrderSelection::Threshold)),
                _ => {}
            }
        }
        if chosen.is_some() && !options.scan_to_max {
            break;
        }
    }
    if chosen.is_none()
        && let Some((idx, enforced, report)) = best_enforced
    {
        cands[idx] = enforced;
        enforced_at = Some((idx, report));
        chosen = Some((idx, OrderSelection::BestAvailable));
    }
    let (idx, selection) = match (chosen, first_r2) {
        (Some(c), _) => c,
        (None, Some(i)) => (i, OrderSelection::Threshold),
        (None, None) => {
            let key = |c: &Candidate| c.r2_a.min(c.r2_b);
            let mut best = 0;
            for (i, c) in cands.iter().enumerate() {
                if key(c) > key(&cands[best]) {
                    best = i;
                }
            }
            (best, OrderSelection::BestAvailable)
        }
    };
    let order_scan = cands.iter().map(Candidate::entry).collect();
    let mut c = cands.swap_remove(idx);
    let enforcement = match (&options.passivity, &c.passivity, enforced_at) {
        (_, _, Some((at, report))) if at == idx => Some(report),
        (m, Some(p), _) if m.enforces() && !p.passive => Some(ctx.enforce(&mut c)?),
        _ => None,
    };
    let omega = data.omega();
    let mut admissibility = c.admissibility;
    admissibility.checks = ctx.band.check_all(&c.poles);
    Ok(RadiationModel {
        admissibility,
        order: c.order,
        kernel: c.kernel,
        poles: c.poles,
        a_inf: c.a_inf,
        a_inf_estimated: a_inf.is_none(),
        r2_a: c.r2_a,
        r2_b: c.r2_b,
        stable: c.stable,
        selection,
        passivity: c.passivity,
        order_scan,
        fit_report: c.fit_report,
        refinement: c.refinement,
        enforcement,
        omega_range: (omega[0], omega[omega.len() - 1]),
        n_freqs: data.n_freqs(),
        realised: crate::model::Realised::default(),
    })
}

#[cfg(test)]
mod reach_tests {
    use super::out_of_reach;

    #[test]
    fn a_plateau_far_from_the_threshold_is_out_of_reach() {
        // Orders 2..=8: the misfit creeps from 0.5 to 0.36; at that rate order 20 still has
        // about 0.2, far above the 0.01 that R² = 0.99 allows.
        let best = [0.9, 0.5, 0.45, 0.42, 0.4, 0.38, 0.36];
        assert!(out_of_reach(&best, 2, 20, 0.01));
        // One order earlier (order 7) it is too soon to say.
        assert!(!out_of_reach(&best[..5], 2, 20, 0.01));
        // A plateau within 10 times the allowed misfit may be one resonance away.
        assert!(!out_of_reach(&[0.9, 0.5, 0.09, 0.09, 0.09, 0.09, 0.09], 2, 20, 0.01));
        // A misfit that halves every order reaches the threshold well before order 20.
        let fast = [0.9, 0.8, 0.7, 0.6, 0.4, 0.25, 0.15];
        assert!(!out_of_reach(&fast, 2, 20, 0.01));
        // A strict threshold does not make a good fit hopeless.
        let good = [0.5, 0.2, 0.05, 0.02, 0.015, 0.012, 0.01];
        assert!(!out_of_reach(&good, 2, 20, 1e-4));
        // No order left to try, or the threshold met: not this rule's business.
        assert!(!out_of_reach(&best, 2, 8, 0.01));
        assert!(!out_of_reach(&[0.9, 0.5, 0.2, 0.1, 0.05, 0.01, 0.005], 2, 20, 0.01));
    }
}
