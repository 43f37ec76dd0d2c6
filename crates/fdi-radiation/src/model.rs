//! The identified model of one coupling, its diagnostics, and reconstruction of A(ω), B(ω), K(jω).

use fdi_fit::{Complex64, FitReport, Polynomial, RationalFunction, Termination};

use crate::statespace::{self, StateSpace};

/// The fluid-memory model of one coupling, `K(s) = P(s)/Q(s)`, with how it was obtained.
///
/// `K(s)` maps the velocity of DOF k to the memory force (or moment) on DOF i:
/// `μ(t) = ∫₀ᵗ K(t − τ) ξ̇ₖ(τ) dτ`. `Q` is monic of degree [`order`](Self::order), `P` has an exact
/// zero at s = 0 and degree `order − 1`.
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub struct RadiationModel {
    /// Order `n = deg Q` (number of states of the realisation).
    pub order: usize,
    /// `K(s) = P(s)/Q(s)`, ascending coefficients, `Q` monic.
    pub kernel: RationalFunction,
    /// Poles of `K` (roots of `Q`), rad/s.
    pub poles: Vec<Complex64>,
    /// Infinite-frequency added mass used (WA) or estimated (NA), same units as the added mass.
    pub a_inf: f64,
    /// Whether [`a_inf`](Self::a_inf) was estimated from the data (NA) rather than given (WA).
    pub a_inf_estimated: bool,
    /// R² (eq. 23) of the reconstructed added mass `Â(ω) = A∞ + Im K̂(jω)/ω` against the data.
    pub r2_a: f64,
    /// R² of the reconstructed damping `B̂(ω) = Re K̂(jω)` against the data.
    pub r2_b: f64,
    /// Whether every pole has a negative real part (always true for the drivers' output).
    pub stable: bool,
    /// How the order was chosen.
    pub selection: OrderSelection,
    /// Exact passivity test of the returned kernel (`None` with [`PassivityMode::Ignore`](crate::PassivityMode::Ignore)).
    pub passivity: Option<PassivityReport>,
    /// Every order fitted, in increasing order.
    pub order_scan: Vec<OrderScanEntry>,
    /// Report of the initial rational fit (fdi-fit) at the returned order.
    pub fit_report: FitReport,
    /// Report of the structured refinement, when it ran.
    pub refinement: Option<RefinementReport>,
    /// Report of passivity enforcement, when it ran.
    pub enforcement: Option<EnforcementReport>,
    /// What the pole admissibility rule changed, and the check of every pole
    /// ([`crate::admissible`]).
    pub admissibility: Admissibility,
    /// Frequency range of the data used, rad/s.
    pub omega_range: (f64, f64),
    /// Number of frequencies used.
    pub n_freqs: usize,
    /// The realisation of [`kernel`](Self::kernel), made once ([`Self::to_state_space`]).
    pub(crate) realised: Realised,
}

/// A model's realisation, kept with the kernel and poles it realises: the whole-matrix test,
/// the verdict and the assembly each need it, and a model whose kernel or poles were changed
/// since (enforcement rewrites numerators in place) is realised again. It is not part of the
/// model's value: two models compare equal whatever their caches hold.
#[derive(Clone, Default)]
pub(crate) struct Realised(std::sync::OnceLock<(RationalFunction, Vec<Complex64>, StateSpace)>);

impl PartialEq for Realised {
    fn eq(&self, _: &Self) -> bool {
        true
    }
}

impl std::fmt::Debug for Realised {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(if self.0.get().is_some() { "Realised(kept)" } else { "Realised(none)" })
    }
}

/// What the admissibility rule ([`crate::admissible`]) did to a model, and where its poles stand.
#[derive(Debug, Clone, Default, PartialEq)]
#[non_exhaustive]
pub struct Admissibility {
    /// Poles moved to the smallest admissible damping at their natural frequency.
    pub poles_moved: usize,
    /// States removed as negligible modes (near pole-zero cancellations).
    pub modes_removed: usize,
    /// The check of every pole of the model.
    pub checks: Vec<crate::admissible::PoleCheck>,
}

impl Admissibility {
    /// Whether every pole is admissible.
    pub fn admissible(&self) -> bool {
        self.checks.iter().all(crate::admissible::PoleCheck::admissible)
    }
}

/// How [`RadiationModel::order`] was chosen.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
#[non_exhaustive]
pub enum OrderSelection {
    /// Given by [`RadiationOptions::fixed_order`](crate::RadiationOptions::fixed_order).
    Fixed,
    /// The smallest order meeting the R² rule.
    Threshold,
    /// The smallest order meeting the R² rule whose fit is passive ([`PassivityMode::Select`](crate::PassivityMode::Select)).
    ThresholdPassive,
    /// No order up to the maximum met the rule: the one with the largest `min(R²_A, R²_B)`.
    BestAvailable,
}

/// One order of the automatic search.
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub struct OrderScanEntry {
    /// Order `n`.
    pub order: usize,
    /// R² of the added mass.
    pub r2_a: f64,
    /// R² of the damping.
    pub r2_b: f64,
    /// Whether the fit is stable.
    pub stable: bool,
    /// Exact passivity of the fit (`None` when passivity is ignored).
    pub passive: Option<bool>,
    /// A∞ of the fit (given or estimated).
    pub a_inf: f64,
}

/// Exact passivity test of a kernel over all ω ≥ 0.
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub struct PassivityReport {
    /// Whether `Re K(jω) ≥ 0` for every ω ≥ 0.
    pub passive: bool,
    /// Bands `[ω_lo, ω_hi]` (rad/s) where `Re K(jω) < 0`; `ω_hi` may be infinite.
    pub negative_bands: Vec<(f64, f64)>,
    /// The most negative value of `Re K(jω)` and where it occurs (`None` if passive).
    pub min_re_k: Option<MinRealPart>,
}

/// The minimum of `Re K(jω)` over the negative bands.
#[derive(Debug, Clone, Copy, PartialEq)]
#[non_exhaustive]
pub struct MinRealPart {
    /// Frequency, rad/s.
    pub omega: f64,
    /// `Re K(jω)` there (units of the damping).
    pub value: f64,
    /// `value / max |K(jωₗ)|` over the data frequencies.
    pub relative: f64,
}

/// The structured Levenberg–Marquardt refinement of `(1 − R²_A) + (1 − R²_B)`.
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub struct RefinementReport {
    /// Accepted steps.
    pub iterations: usize,
    /// Why it stopped.
    pub termination: Termination,
    /// Cost of the starting point (linear least-squares numerator for the fitted denominator).
    pub cost_before: f64,
    /// Cost of the returned model.
    pub cost_after: f64,
}

/// What passivity enforcement did.
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub struct EnforcementReport {
    /// Whether the enforced model passes the exact test (if not, the model was left unchanged).
    pub success: bool,
    /// R² of the added mass before enforcement.
    pub r2_a_before: f64,
    /// R² of the damping before enforcement.
    pub r2_b_before: f64,
    /// R² of the added mass after enforcement (equal to before when it failed).
    pub r2_a_after: f64,
    /// R² of the damping after enforcement.
    pub r2_b_after: f64,
    /// Negative bands of the model before enforcement, rad/s.
    pub bands_before: Vec<(f64, f64)>,
    /// Constraint rounds (a round adds the points where the exact test still finds `Re K < 0`).
    pub rounds: usize,
    /// Number of frequency constraints in the last round.
    pub n_constraints: usize,
    /// Relative margin of the last round (`Re K ≥ margin · ρ(ω)`, see [`passivity`](crate::passivity)).
    pub margin: f64,
}

/// `Â(ω)`, `B̂(ω)` and `K̂(jω)` of a model on a frequency grid.
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub struct Reconstruction {
    /// Frequencies, rad/s.
    pub omega: Vec<f64>,
    /// `Â(ω) = A∞ + Im K̂(jω)/ω` (the limit `A∞ + Re[P'(0)/Q(0)]` at ω = 0).
    pub added_mass: Vec<f64>,
    /// `B̂(ω) = Re K̂(jω)`.
    pub damping: Vec<f64>,
    /// `K̂(jω)`.
    pub kernel: Vec<Complex64>,
}

/// Coefficient of determination (eq. 23): `1 − Σ (xₖ − x̂ₖ)² / Σ (xₖ − x̄)²`.
///
/// Always finite for finite input. Data that barely vary (total sum of squares below 1e-12 of
/// `Σ xₖ²`, e.g. a constant added mass at two frequencies) are measured against their
/// magnitude instead, `1 − Σ (xₖ − x̂ₖ)² / Σ xₖ²`: against a zero variance any misfit would
/// be −∞, which says nothing and cannot be written to a model file. All-zero data give 1 for
/// an exact fit and 0 otherwise.
///
/// # Panics
///
/// Panics if the slices have different lengths (caller bug).
pub fn r_squared(data: &[f64], fitted: &[f64]) -> f64 {
    assert_eq!(data.len(), fitted.len(), "r_squared needs equal lengths");
    if data.is_empty() {
        return f64::NAN;
    }
    let mean = data.iter().sum::<f64>() / data.len() as f64;
    let ss_tot: f64 = data.iter().map(|x| (x - mean) * (x - mean)).sum();
    let ss_res: f64 = data.iter().zip(fitted).map(|(x, y)| (x - y) * (x - y)).sum();
    let magnitude: f64 = data.iter().map(|x| x * x).sum();
    let scale = if ss_tot > 1e-12 * magnitude { ss_tot } else { magnitude };
    if scale > 0.0 {
        1.0 - ss_res / scale
    } else if ss_res == 0.0 {
        1.0
    } else {
        0.0
    }
}

/// `P'(s) = P(s)/s` when `P(0) = 0` exactly.
pub(crate) fn reduced_numerator(kernel: &RationalFunction) -> Option<Polynomial> {
    let c = kernel.num.coeffs();
    match c.first() {
        None => Some(Polynomial::zero()),
        Some(0.0) => Some(Polynomial::new(c[1..].to_vec())),
        Some(_) => None,
    }
}

/// `Â(ω)`, `B̂(ω)` and `K̂(jω)` of kernel `kernel` with infinite-frequency added mass `a_inf`.
pub fn reconstruct_kernel(kernel: &RationalFunction, a_inf: f64, omega: &[f64]) -> Reconstruction {
    let reduced = reduced_numerator(kernel);
    let mut added_mass = Vec::with_capacity(omega.len());
    let mut damping = Vec::with_capacity(omega.len());
    let mut k = Vec::with_capacity(omega.len());
    for &w in omega {
        let kv = kernel.eval_jw(w);
        // Im K/ω = Re[P'(jω)/Q(jω)]: the second form is exact at ω = 0 and avoids the division.
        let a = match &reduced {
            Some(pp) => a_inf + (pp.eval_jw(w) / kernel.den.eval_jw(w)).re,
            None => a_inf + kv.im / w,
        };
        added_mass.push(a);
        damping.push(kv.re);
        k.push(kv);
    }
    Reconstruction { omega: omega.to_vec(), added_mass, damping, kernel: k }
}

impl RadiationModel {
    /// The model of the negated data `−A(ω)`, `−B(ω)`: the numerator and A∞ change sign, the
    /// poles, R² and reports do not. (Used for off-diagonal couplings that repeat another's
    /// data with the opposite sign; passivity, which concerns diagonals, is kept as it is.)
    pub fn negated(&self) -> RadiationModel {
        let mut m = self.clone();
        m.kernel.num = m.kernel.num.scale(-1.0);
        m.realised = Realised::default();
        m.a_inf = -m.a_inf;
        for e in &mut m.order_scan {
            e.a_inf = -e.a_inf;
        }
        m
    }

    /// `Â(ω)`, `B̂(ω)`, `K̂(jω)` on any grid (rad/s), including beyond the data range.
    ///
    /// # Examples
    ///
    /// ```
    /// use fdi_radiation::{identify, RadiationData, RadiationOptions};
    /// use fdi_poly::{Polynomial, RationalFunction};
    ///
    /// // K(s) = 2s / (s² + 0.8 s + 1), A∞ = 5.
    /// let k = RationalFunction::new(Polynomial::new(vec![0.0, 2.0]), Polynomial::new(vec![1.0, 0.8, 1.0]));
    /// let omega: Vec<f64> = (1..=60).map(|l| 0.05 * l as f64).collect();
    /// let (a, b): (Vec<f64>, Vec<f64>) =
    ///     omega.iter().map(|&w| { let v = k.eval_jw(w); (5.0 + v.im / w, v.re) }).unzip();
    /// let model = identify(&RadiationData::new(omega, a, b)?, 5.0, &RadiationOptions::default())?;
    /// let rec = model.reconstruct(&[0.0, 1.0, 100.0]);
    /// assert!((rec.damping[1] - k.eval_jw(1.0).re).abs() < 1e-9);
    /// assert!((rec.added_mass[2] - 5.0).abs() < 0.01); // Â → A∞ at high frequency
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn reconstruct(&self, omega: &[f64]) -> Reconstruction {
        reconstruct_kernel(&self.kernel, self.a_inf, omega)
    }

    /// A well-conditioned real state-space realisation of the kernel (see [`StateSpace`]).
    ///
    /// The first call realises the kernel and keeps the result; later calls copy it, as long as
    /// the kernel and poles are those it was made from.
    pub fn to_state_space(&self) -> StateSpace {
        let kept = self.realised.0.get_or_init(|| {
            let ss = statespace::realize(&self.kernel, &self.poles);
            (self.kernel.clone(), self.poles.clone(), ss)
        });
        let bits = |a: &[f64], b: &[f64]| {
            a.len() == b.len() && a.iter().zip(b).all(|(x, y)| x.to_bits() == y.to_bits())
        };
        let same = bits(kept.0.num.coeffs(), self.kernel.num.coeffs())
            && bits(kept.0.den.coeffs(), self.kernel.den.coeffs())
            && kept.1.len() == self.poles.len()
            && kept.1.iter().zip(&self.poles).all(|(x, y)| bits(&[x.re, x.im], &[y.re, y.im]));
        if same { kept.2.clone() } else { statespace::realize(&self.kernel, &self.poles) }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{RadiationData, RadiationOptions, identify};

    /// A model of `K(s) = 2s / (s² + 0.8 s + 1)`, A∞ = 5.
    fn model() -> RadiationModel {
        let k = RationalFunction::new(
            Polynomial::new(vec![0.0, 2.0]),
            Polynomial::new(vec![1.0, 0.8, 1.0]),
        );
        let omega: Vec<f64> = (1..=60).map(|l| 0.05 * l as f64).collect();
        let (a, b): (Vec<f64>, Vec<f64>) = omega
            .iter()
            .map(|&w| {
                let v = k.eval_jw(w);
                (5.0 + v.im / w, v.re)
            })
            .unzip();
        let data = RadiationData::new(omega, a, b).unwrap();
        identify(&data, 5.0, &RadiationOptions::default()).unwrap()
    }

    /// The largest `|H(jω) − K(jω)|` of a realisation against a kernel, relative to `max |K|`.
    fn mismatch(ss: &StateSpace, kernel: &RationalFunction) -> f64 {
        let grid: Vec<f64> = (0..200).map(|l| 1e-2 * 1.05f64.powi(l)).collect();
        let peak = grid.iter().map(|&w| kernel.eval_jw(w).norm()).fold(0.0, f64::max);
        grid.iter().map(|&w| (ss.eval_jw(w)[0] - kernel.eval_jw(w)).norm()).fold(0.0, f64::max)
            / peak
    }

    #[test]
    fn a_realisation_kept_is_the_realisation_of_the_kernel_as_it_is_now() {
        let mut m = model();
        let first = m.to_state_space();
        assert!(mismatch(&first, &m.kernel) < 1e-10);
        // The copy kept is the realisation itself.
        assert_eq!(m.to_state_space(), first);
        // A numerator changed in place (as whole-matrix enforcement changes them) is realised
        // again, not answered from the copy.
        m.kernel.num = m.kernel.num.scale(0.5);
        let second = m.to_state_space();
        assert!(mismatch(&second, &m.kernel) < 1e-10);
        assert!(mismatch(&first, &m.kernel) > 0.4);
        // So is a negated model, which starts without a copy.
        let negated = m.negated();
        assert!(mismatch(&negated.to_state_space(), &negated.kernel) < 1e-10);
    }

    #[test]
    fn the_kept_realisation_is_not_part_of_the_models_value() {
        let fresh = model();
        let realised = fresh.clone();
        let _ = realised.to_state_space();
        assert_eq!(fresh, realised);
    }
}
