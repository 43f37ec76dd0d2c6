//! The largest stable time step of the explicit integrators simulators use on a state-space
//! model, from the eigenvalues of its state matrix.
//!
//! For the test equation `y' = λ y` a method with step `h` multiplies the solution by a factor
//! (one-step methods) or has a characteristic polynomial (multistep methods) that depends only
//! on `z = hλ`; the step is absolutely stable when `z` lies in the method's stability region.
//! Since the radiation system `ẋ = A x + B ν` is linear and `A` is diagonalisable (modal blocks),
//! the integration of the whole system is stable exactly when `hλ` is in the region for every
//! eigenvalue `λ` of `A`. The limits here are the largest `h` such that `h′λ` stays in the
//! region for all `0 < h′ ≤ h` (the first exit of the ray `z = hλ`, `h > 0`), for every `λ`:
//!
//! - **Forward Euler**, `y₊ = (1 + z) y`: `|1 + z| ≤ 1`, in closed form `h ≤ −2 Re λ / |λ|²`
//!   (zero for an undamped `λ`).
//! - **RK4**, the classical Runge–Kutta method, `y₊ = R(z) y` with
//!   `R(z) = 1 + z + z²/2 + z³/6 + z⁴/24`: `|R(hλ)| ≤ 1`. On the negative real axis the limit
//!   is `h|λ| = 2.785293563405282…`, on the imaginary axis `h|λ| = 2√2`.
//! - **ABM4**, the scheme of OpenFAST HydroDyn's `SS_Radiation` module (`SS_Rad_ABM4` in
//!   `modules/hydrodyn/src/SS_Radiation.f90`, the integration method its `SS_Rad_UpdateStates`
//!   hard-codes): the 4-step Adams–Bashforth predictor
//!   `p = yₙ + h/24 (55 fₙ − 59 fₙ₋₁ + 37 fₙ₋₂ − 9 fₙ₋₃)`, then the 4th-order (3-step)
//!   Adams–Moulton corrector `yₙ₊₁ = yₙ + h/24 (9 f(p) + 19 fₙ − 5 fₙ₋₁ + fₙ₋₂)`, in PECE mode:
//!   the history `fⱼ = f(yⱼ)` is evaluated at the corrected values (HydroDyn's `SS_Rad_AB4`
//!   recomputes `xdot(1)` from the corrected state at the start of every step), and the
//!   derivative at the predicted state is used only once, in the corrector. The first steps
//!   are RK4 there, which does not change the limit of the steady recursion. With `a = z/24`
//!   the recursion `yₙ₊₁ = (1 + 28a + 495a²) yₙ − (5a + 531a²) yₙ₋₁ + (a + 333a²) yₙ₋₂ − 81a² yₙ₋₃`
//!   has the characteristic polynomial
//!   `ζ⁴ − (1 + 28a + 495a²) ζ³ + (5a + 531a²) ζ² − (a + 333a²) ζ + 81a²`; the step is stable
//!   when every root has `|ζ| ≤ 1`. On the negative real axis the limit is
//!   `h|λ| = 1.284816…` (the tests compare it with the literal scheme). The region meets the
//!   imaginary axis only at 0: on `z = jy` the largest root is about `1 + 0.16 y⁶`, so a
//!   lightly damped pole limits the ABM4 step far more than the RK4 step (damping ratio 0.01:
//!   `h|λ| ≈ 0.76` against 2.8), and for an undamped one the value returned is only where
//!   that excess reaches the tolerance below (`h|λ| ≈ 0.0136`); no step is stable there in
//!   exact arithmetic.
//!
//! The boundary of each region along the ray is found by a scan in `r = h|λ|` (steps of 0.01
//! for RK4, 0.02 for ABM4, from 0 to a radius beyond which the method is unstable for every
//! `λ`) followed by bisection to a relative width of 1e-13; a point counts as unstable when its
//! amplification exceeds 1 by more than 1e-12 (so that an undamped `λ`, on the boundary of
//! the RK4 region near 0, is not declared unstable by rounding). The roots of the ABM4
//! polynomial are the eigenvalues of its complex companion matrix (faer), polished by Newton
//! steps: its coefficients are complex for complex `z`, which fdi-poly's real polynomials do
//! not cover.
//!
//! Sans-IO and deterministic. The limits of an eigenvalue and of its conjugate are equal
//! (the methods have real coefficients), so each pair is evaluated once.

use fdi_fit::Complex64;

/// Largest stable steps (s) of three explicit integrators on a linear system, and the pole
/// that limits the step of HydroDyn's integrator.
///
/// See the [module documentation](self) for the schemes and how the limits are found.
#[derive(Debug, Clone, Copy, PartialEq)]
#[non_exhaustive]
pub struct StepLimits {
    /// Forward (explicit) Euler, `h ≤ min −2 Re λ / |λ|²`, s.
    pub forward_euler: f64,
    /// Classical fourth-order Runge–Kutta, s.
    pub rk4: f64,
    /// Adams–Bashforth–Moulton 4 in PECE mode as OpenFAST HydroDyn integrates its radiation
    /// states, s.
    pub abm4: f64,
    /// The eigenvalue (rad/s, `Im ≥ 0` of a conjugate pair) that sets [`StepLimits::abm4`].
    pub limiting_pole: Complex64,
}

/// Why step limits cannot be given.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum StepLimitsError {
    /// No eigenvalue other than zero: any step is stable, there is no limit to give.
    #[error("no nonzero eigenvalue: the step is not limited")]
    NoPoles,
    /// An eigenvalue with a positive real part (the system itself grows) or not finite.
    #[error("eigenvalue {re} + {im}j is unstable or not finite")]
    Unstable {
        /// Real part, 1/s.
        re: f64,
        /// Imaginary part, rad/s.
        im: f64,
    },
    /// The eigenvalues of the state matrix could not be computed.
    #[error("the eigenvalues of the state matrix could not be computed")]
    Eigensolver,
}

/// Amplification above 1 that counts as unstable (rounding on the boundary is not).
const GROWTH_TOL: f64 = 1e-12;
/// Relative width of the final bisection bracket.
const REL_WIDTH: f64 = 1e-13;
/// `|R(z)| ≥ |z|⁴/24 − |z|³/6 − |z|²/2 − |z| − 1 > 1` for `|z| ≥ 8`: RK4 is unstable beyond.
const RK4_BOUND: f64 = 8.0;
/// The four roots of the ABM4 polynomial multiply to modulus `81|z|²/576`, so one has
/// `|ζ| > 1` once `|z| > 8/3`: ABM4 is unstable beyond 3.
const ABM4_BOUND: f64 = 3.0;

impl StepLimits {
    /// The limits for the eigenvalues `poles` (rad/s) of a state matrix.
    ///
    /// Eigenvalues equal to zero do not limit the step and are skipped; undamped ones
    /// (`Re λ = 0`) are accepted (the Euler limit is then zero).
    ///
    /// # Errors
    ///
    /// [`StepLimitsError::Unstable`] for an eigenvalue with `Re λ > 0` or not finite,
    /// [`StepLimitsError::NoPoles`] if no eigenvalue is nonzero.
    pub fn from_eigenvalues(poles: &[Complex64]) -> Result<StepLimits, StepLimitsError> {
        let mut distinct: Vec<Complex64> = Vec::with_capacity(poles.len());
        for &p in poles {
            if !(p.re.is_finite() && p.im.is_finite()) || p.re > 0.0 {
                return Err(StepLimitsError::Unstable { re: p.re, im: p.im });
            }
            if p.re == 0.0 && p.im == 0.0 {
                continue;
            }
            distinct.push(Complex64::new(p.re, p.im.abs()));
        }
        distinct.sort_by(|a, b| a.re.total_cmp(&b.re).then(a.im.total_cmp(&b.im)));
        distinct.dedup();
        let first = *distinct.first().ok_or(StepLimitsError::NoPoles)?;
        let mut out = StepLimits {
            forward_euler: f64::INFINITY,
            rk4: f64::INFINITY,
            abm4: f64::INFINITY,
            limiting_pole: first,
        };
        for &p in &distinct {
            out.forward_euler = out.forward_euler.min(forward_euler_limit(p));
            out.rk4 = out.rk4.min(rk4_limit(p));
            let h = abm4_limit(p);
            if h < out.abm4 {
                out.abm4 = h;
                out.limiting_pole = p;
            }
        }
        Ok(out)
    }
}

/// Largest stable forward-Euler step for `y' = λy`: `−2 Re λ / |λ|²` (zero when `Re λ ≥ 0`;
/// infinite for `λ = 0`).
pub fn forward_euler_limit(lambda: Complex64) -> f64 {
    let m2 = lambda.norm_sqr();
    if m2 == 0.0 {
        return f64::INFINITY;
    }
    (-2.0 * lambda.re / m2).max(0.0)
}

/// Largest `h` with `|R(h′λ)| ≤ 1` for all `0 < h′ ≤ h`, `R` the RK4 amplification factor
/// (infinite for `λ = 0`).
pub fn rk4_limit(lambda: Complex64) -> f64 {
    first_exit(lambda, RK4_BOUND, 0.01, |z| rk4_growth(z) > 1.0 + GROWTH_TOL)
}

/// Largest `h` such that the AB4–AM4 PECE scheme (HydroDyn's ABM4) is stable for `h′λ`,
/// `0 < h′ ≤ h`: every root of its characteristic polynomial in the closed unit disc
/// (infinite for `λ = 0`).
pub fn abm4_limit(lambda: Complex64) -> f64 {
    first_exit(lambda, ABM4_BOUND, 0.02, abm4_unstable)
}

/// `|R(z)|` of RK4.
fn rk4_growth(z: Complex64) -> f64 {
    let r = 1.0 + z * (1.0 + z * (0.5 + z * (1.0 / 6.0 + z / 24.0)));
    r.norm()
}

/// The coefficients `[c₀, c₁, c₂, c₃]` of the monic ABM4 (PECE) characteristic polynomial
/// `ζ⁴ + c₃ζ³ + c₂ζ² + c₁ζ + c₀` at `z = hλ`.
fn abm4_coefficients(z: Complex64) -> [Complex64; 4] {
    let a = z / 24.0;
    let a2 = a * a;
    [a2 * 81.0, -(a + a2 * 333.0), a * 5.0 + a2 * 531.0, -(1.0 + a * 28.0 + a2 * 495.0)]
}

/// Whether a root of the ABM4 characteristic polynomial at `z` lies outside the disc of radius
/// `1 + GROWTH_TOL`: the Schur–Cohn test of `p(ρζ)`, `ρ = 1 + GROWTH_TOL`. Each step maps
/// `q` to `(conj(q_top) q(ζ) − q₀ q*(ζ)) / ζ`, of one degree less and with as many roots in
/// the open unit disc as `q` when `|q_top| > |q₀|`, where `q*` is `q` with its coefficients
/// reversed and conjugated; all roots are inside exactly when that holds at every step.
fn abm4_unstable(z: Complex64) -> bool {
    let c = abm4_coefficients(z);
    let rho = 1.0 + GROWTH_TOL;
    // q(ζ) = p(ρζ)/ρ⁴, coefficients from ζ⁰ up.
    let mut q = [
        c[0] / rho.powi(4),
        c[1] / rho.powi(3),
        c[2] / rho.powi(2),
        c[3] / rho,
        Complex64::new(1.0, 0.0),
    ];
    for degree in (1..=4).rev() {
        let (top, low) = (q[degree], q[0]);
        if top.norm_sqr() <= low.norm_sqr() {
            return true;
        }
        let mut next = [Complex64::new(0.0, 0.0); 5];
        for (j, slot) in next.iter_mut().enumerate().take(degree) {
            // Coefficient of ζ^(j+1) in conj(top) q − low q*, q*_m = conj(q_{degree−m}).
            *slot = top.conj() * q[j + 1] - low * q[degree - j - 1].conj();
        }
        q = next;
    }
    false
}

/// The largest root modulus of the ABM4 characteristic polynomial at `z`.
#[cfg(test)]
fn abm4_growth(z: Complex64) -> f64 {
    let c = abm4_coefficients(z);
    // Companion matrix: ones on the subdiagonal, −cⱼ in the last column.
    let comp = faer::Mat::<Complex64>::from_fn(4, 4, |i, j| {
        if j == 3 {
            -c[i]
        } else if i == j + 1 {
            Complex64::new(1.0, 0.0)
        } else {
            Complex64::new(0.0, 0.0)
        }
    });
    let Ok(roots) = comp.eigenvalues() else {
        return f64::INFINITY;
    };
    roots.into_iter().map(|r| polish(&c, r).norm()).fold(0.0, f64::max)
}

/// Two Newton steps on the monic quartic with coefficients `c`, kept only while they reduce
/// the residual.
#[cfg(test)]
fn polish(c: &[Complex64; 4], mut root: Complex64) -> Complex64 {
    let eval = |x: Complex64| {
        let p = (((x + c[3]) * x + c[2]) * x + c[1]) * x + c[0];
        let dp = ((x * 4.0 + c[3] * 3.0) * x + c[2] * 2.0) * x + c[1];
        (p, dp)
    };
    for _ in 0..2 {
        let (p, dp) = eval(root);
        if dp.norm() == 0.0 {
            break;
        }
        let next = root - p / dp;
        if eval(next).0.norm() < p.norm() {
            root = next;
        } else {
            break;
        }
    }
    root
}

/// The first `h` at which `unstable(hλ)`: scan `r = h|λ|` in steps `dr` up to `r_max`, then
/// bisect the bracket.
fn first_exit(lambda: Complex64, r_max: f64, dr: f64, unstable: impl Fn(Complex64) -> bool) -> f64 {
    let modulus = lambda.norm();
    if modulus == 0.0 {
        return f64::INFINITY;
    }
    let dir = lambda / modulus;
    let unstable = |r: f64| unstable(dir * r);
    let steps = (r_max / dr).ceil() as usize;
    let mut lo = 0.0;
    let mut hi = r_max;
    for s in 1..=steps {
        let r = s as f64 * dr;
        if unstable(r) {
            hi = r;
            break;
        }
        lo = r;
    }
    if lo >= hi {
        return r_max / modulus;
    }
    while hi - lo > REL_WIDTH * hi {
        let mid = 0.5 * (lo + hi);
        if unstable(mid) {
            hi = mid;
        } else {
            lo = mid;
        }
    }
    lo / modulus
}

#[cfg(test)]
mod tests;
