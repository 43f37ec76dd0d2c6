//! Time domain: the retardation function `K(t)` from the damping data by (9), the impulse
//! response of the identified model, and their normalised difference.
//!
//! `K(t) = (2/π) ∫₀^∞ B(ω) cos(ωt) dω` is evaluated with `B` piecewise linear between the data
//! (and between `B(0) = 0`, the deep-water limit, and the first frequency); each segment's
//! integral against `cos(ωt)` is computed exactly (a Filon-type rule, so long times are not
//! limited by the grid spacing; a Taylor expansion about the segment start where `Δω·t < 0.02`, which avoids the
//! cancellation of the closed form). The truncation at `ω_max` is handled by [`Tail`]:
//! - [`Tail::Model`] continues the damping by the fitted model's `B̂(ω) = Re K̂(jω)` on a fine
//!   logarithmic grid up to `ω_far = 100 max(ω_max, |pᵢ|)`, and beyond `ω_far` as below: the
//!   model's asymptote is right by construction, whereas the data often stop before `B` has reached
//!   its asymptotic decay (for the comparison with a model this is the natural choice);
//! - [`Tail::InverseSquare`] continues it as `B(ω_max) (ω_max/ω)²`, the asymptote of every strictly
//!   proper kernel with a zero at the origin (`Re K(jω) ~ c/ω²`), integrated in closed form with
//!   the sine integral: `∫_W^∞ B_W (W/ω)² cos(ωt) dω = B_W W [cos(Wt) − Wt (π/2 − Si(Wt))]`;
//! - [`Tail::Truncate`] stops at `ω_max`, which produces a ringing at period `2π/ω_max`.

use std::f64::consts::PI;

use num_complex::Complex64;

use crate::{RadiationData, RadiationError, RadiationModel, RationalFunction};

/// How the cosine transform treats frequencies above the last data point (module docs).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
#[non_exhaustive]
pub enum Tail<'a> {
    /// Continue the damping as `B(ω_max) (ω_max/ω)²` (default).
    #[default]
    InverseSquare,
    /// Continue it by `Re K̂(jω)` of this kernel, then by its `ω⁻²` asymptote.
    Model(&'a RationalFunction),
    /// Integrate the data range only.
    Truncate,
}

/// `K(t)` at times `t` (s) from the damping `B(ω)` by (9). Units: damping units per second
/// (kg/s² for translation–translation couplings).
///
/// # Errors
///
/// [`RadiationError::Data`] for frequency/damping arrays that [`RadiationData::new`] would
/// reject (empty, mismatched, non-finite, not positive and increasing).
pub fn retardation_from_damping(
    omega: &[f64],
    damping: &[f64],
    t: &[f64],
    tail: Tail<'_>,
) -> Result<Vec<f64>, RadiationError> {
    // Validation only: the added mass is irrelevant here.
    let data = RadiationData::new(omega.to_vec(), vec![0.0; omega.len()], damping.to_vec())?;
    Ok(cosine_transform(data.omega(), data.damping(), t, tail))
}

fn cosine_transform(omega: &[f64], damping: &[f64], t: &[f64], tail: Tail<'_>) -> Vec<f64> {
    let mut w = Vec::with_capacity(omega.len() + 1);
    let mut b = Vec::with_capacity(omega.len() + 1);
    w.push(0.0);
    b.push(0.0);
    w.extend_from_slice(omega);
    b.extend_from_slice(damping);
    if let Tail::Model(k) = tail {
        // Continue with the model on a fine logarithmic grid, then its asymptote.
        let wmax = w[w.len() - 1];
        let pmax =
            k.den.roots().map(|r| r.iter().map(|p| p.norm()).fold(0.0, f64::max)).unwrap_or(0.0);
        let far = 100.0 * wmax.max(pmax);
        for wl in fdi_fit::log_grid(wmax, far, 240).into_iter().skip(1) {
            w.push(wl);
            b.push(k.eval_jw(wl).re);
        }
    }
    let nw = w.len();
    let (wn, bn) = (w[nw - 1], b[nw - 1]);
    // Segment slopes, and the narrowest segment: at times with `h_min t >= 0.02` every segment
    // takes the closed form, whose first term telescopes (see `segment`).
    let slope: Vec<f64> = (0..nw - 1).map(|s| (b[s + 1] - b[s]) / (w[s + 1] - w[s])).collect();
    let h_min = w.windows(2).map(|p| p[1] - p[0]).fold(f64::INFINITY, f64::min);
    // Summation by parts: Σ_s m_s (cos_{s+1} − cos_s) = Σ_l μ_l cos_l, μ_l = m_{l−1} − m_l
    // (no slope outside the nodes), one product per node and time.
    let mu: Vec<f64> = (0..nw)
        .map(|l| {
            let before = if l > 0 { slope[l - 1] } else { 0.0 };
            let after = slope.get(l).copied().unwrap_or(0.0);
            before - after
        })
        .collect();
    let (mut sn, mut cs) = (vec![0.0; nw], vec![0.0; nw]);
    let step = uniform_step(t);
    // On a uniform grid the (sin, cos) of every node advance by one rotation per time step
    // and are recomputed exactly every RESYNC steps, which bounds the accumulated rounding.
    let (rot_s, rot_c): (Vec<f64>, Vec<f64>) = match step {
        Some(dt) => w.iter().map(|&wl| (wl * dt).sin_cos()).unzip(),
        None => (Vec::new(), Vec::new()),
    };
    t.iter()
        .enumerate()
        .map(|(k, &ti)| {
            let ti = ti.abs();
            let closed = h_min * ti >= SEGMENT_SERIES;
            // sin and cos at every node once per time; each segment uses its two end points.
            let mut curvature = None;
            if step.is_some() && k % RESYNC != 0 {
                let kernel = Rotate { sn: &mut sn, cs: &mut cs, rs: &rot_s, rc: &rot_c, mu: &mu };
                let dot = pulp::Arch::new().dispatch(kernel);
                curvature = closed.then_some(dot);
            } else {
                for l in 0..nw {
                    (sn[l], cs[l]) = (w[l] * ti).sin_cos();
                }
            }
            let mut acc = if closed {
                // Σ (b₊ sin₊ − b sin)/t telescopes; Σ m (cos₊ − cos)/t² remains.
                let curvature = curvature
                    .unwrap_or_else(|| mu.iter().zip(&cs).map(|(m, c)| m * c).sum::<f64>());
                (b[nw - 1] * sn[nw - 1] - b[0] * sn[0]) / ti + curvature / (ti * ti)
            } else {
                (0..nw - 1)
                    .map(|s| {
                        let (ends, sc) =
                            ((w[s], w[s + 1]), ((sn[s], cs[s]), (sn[s + 1], cs[s + 1])));
                        segment(ends, (b[s], b[s + 1]), ti, sc)
                    })
                    .sum()
            };
            if !matches!(tail, Tail::Truncate) {
                // ∫_W^∞ B_N (W/ω)² cos(ωt) dω = B_N W [cos(Wt) − Wt (π/2 − Si(Wt))].
                let x = wn * ti;
                acc += bn * wn * (cs[nw - 1] - x * (0.5 * PI - sine_integral(x)));
            }
            2.0 / PI * acc
        })
        .collect()
}

/// One time step of the rotated node phases, `(sin, cos) ← (sin, cos)` rotated by
/// `(rs, rc)` at every node, and `Σ μ cos` of the rotated cosines, in SIMD registers (the step
/// of every K(t) on a uniform grid: a few hundred nodes, hundreds of times per coupling).
struct Rotate<'a> {
    sn: &'a mut [f64],
    cs: &'a mut [f64],
    rs: &'a [f64],
    rc: &'a [f64],
    mu: &'a [f64],
}

impl pulp::WithSimd for Rotate<'_> {
    type Output = f64;

    #[inline(always)]
    fn with_simd<S: pulp::Simd>(self, simd: S) -> f64 {
        let Rotate { sn, cs, rs, rc, mu } = self;
        let (hs, ts) = S::as_mut_simd_f64s(sn);
        let (hc, tc) = S::as_mut_simd_f64s(cs);
        let (hrs, trs) = S::as_simd_f64s(rs);
        let (hrc, trc) = S::as_simd_f64s(rc);
        let (hmu, tmu) = S::as_simd_f64s(mu);
        let mut acc = simd.splat_f64s(0.0);
        for ((((s, c), &a), &b), &m) in hs.iter_mut().zip(hc.iter_mut()).zip(hrs).zip(hrc).zip(hmu)
        {
            let (s0, c0) = (*s, *c);
            *s = simd.mul_add_e_f64s(s0, b, simd.mul_f64s(c0, a));
            *c = simd.mul_add_e_f64s(c0, b, simd.neg_f64s(simd.mul_f64s(s0, a)));
            acc = simd.mul_add_e_f64s(m, *c, acc);
        }
        let mut tail = 0.0;
        for ((((s, c), &a), &b), &m) in ts.iter_mut().zip(tc.iter_mut()).zip(trs).zip(trc).zip(tmu)
        {
            let (s0, c0) = (*s, *c);
            *s = s0.mul_add(b, c0 * a);
            *c = c0.mul_add(b, -(s0 * a));
            tail += m * *c;
        }
        simd.reduce_sum_f64s(acc) + tail
    }
}

/// Below this `h t` a segment is integrated by its Taylor expansion instead of the closed form
/// (see [`segment`]).
const SEGMENT_SERIES: f64 = 0.02;

/// On a uniform time grid the node phases are advanced by rotation and recomputed exactly
/// every this many steps (the rotation's rounding grows by about one ulp per step).
const RESYNC: usize = 64;

/// The step of `t` if it is uniform, non-negative and increasing to within rounding
/// (`|t_k − t_0 − k Δt| ≤ 1e-14 max|t|`), as [`time_grid`] makes it.
fn uniform_step(t: &[f64]) -> Option<f64> {
    let n = t.len();
    if n < 3 || t[0] < 0.0 {
        return None;
    }
    let dt = (t[n - 1] - t[0]) / (n - 1) as f64;
    let tol = 1e-14 * t[n - 1].abs();
    let uniform = dt > 0.0
        && dt.is_finite()
        && t.iter().enumerate().all(|(k, &tk)| (tk - t[0] - k as f64 * dt).abs() <= tol);
    uniform.then_some(dt)
}

/// `∫_a^b f(ω) cos(ωt) dω` for `f` linear from `(a, fa)` to `(b, fb)`, given
/// `(sin at, cos at)` and `(sin bt, cos bt)`.
///
/// The closed form loses about `ε/(ht)²` relative accuracy to cancellation (`h = b − a`), so
/// below `ht = 0.02` (a loss of at most ~5e-13) the integral is expanded about `a` instead:
/// with `x = ht` and `ω = a + hu`, `cos(ωt) = cos(at) cos(xu) − sin(at) sin(xu)`, and the
/// moments `∫₀¹ uᵏ cos(xu) du`, `∫₀¹ uᵏ sin(xu) du` (k = 0, 1) are their Taylor series, five
/// terms (truncation below 1e-18 there), with no cancellation and no further sine or cosine.
fn segment(
    (a, b): (f64, f64),
    (fa, fb): (f64, f64),
    t: f64,
    ((sa, ca), (sb, cb)): ((f64, f64), (f64, f64)),
) -> f64 {
    let h = b - a;
    let x = h * t;
    if x < SEGMENT_SERIES {
        let (c0, s0, c1, s1) = small_moments(x);
        return h * (fa * (ca * c0 - sa * s0) + (fb - fa) * (ca * c1 - sa * s1));
    }
    let m = (fb - fa) / h;
    (fb * sb - fa * sa) / t + m * (cb - ca) / (t * t)
}

/// `(∫₀¹ cos(xu) du, ∫₀¹ sin(xu) du, ∫₀¹ u cos(xu) du, ∫₀¹ u sin(xu) du)` for small `x` by
/// their Taylor series: `Σⱼ (−1)ʲ x²ʲ / ((2j)! (2j + k + 1))` and
/// `Σⱼ (−1)ʲ x²ʲ⁺¹ / ((2j + 1)! (2j + k + 2))`, `j = 0..5`.
fn small_moments(x: f64) -> (f64, f64, f64, f64) {
    let x2 = x * x;
    let (mut c0, mut s0, mut c1, mut s1) = (0.0, 0.0, 0.0, 0.0);
    // term_c = (−1)ʲ x²ʲ/(2j)!, term_s = (−1)ʲ x²ʲ⁺¹/(2j+1)!.
    let (mut term_c, mut term_s) = (1.0, x);
    for j in 0..5 {
        let n = (2 * j) as f64;
        c0 += term_c / (n + 1.0);
        c1 += term_c / (n + 2.0);
        s0 += term_s / (n + 2.0);
        s1 += term_s / (n + 3.0);
        term_c *= -x2 / ((n + 1.0) * (n + 2.0));
        term_s *= -x2 / ((n + 2.0) * (n + 3.0));
    }
    (c0, s0, c1, s1)
}

/// The sine integral `Si(x) = ∫₀ˣ sin(u)/u du` (series for |x| ≤ 4, continued fraction for E₁(jx) beyond).
pub fn sine_integral(x: f64) -> f64 {
    let ax = x.abs();
    let v = if ax <= 4.0 {
        let x2 = ax * ax;
        let mut term = ax; // x^(2k+1)/(2k+1)!
        let mut sum = ax;
        let mut k = 0usize;
        loop {
            k += 1;
            term *= -x2 / ((2 * k) as f64 * (2 * k + 1) as f64);
            let add = term / (2 * k + 1) as f64;
            sum += add;
            if add.abs() < 1e-17 * sum.abs() || k > 60 {
                break;
            }
        }
        sum
    } else {
        // E₁(jx) = −Ci(x) + j(Si(x) − π/2), by the modified Lentz continued fraction.
        let tiny = 1e-300;
        let mut b = Complex64::new(1.0, ax);
        let mut c = Complex64::new(1.0 / tiny, 0.0);
        let mut d = 1.0 / b;
        let mut h = d;
        for i in 2..200 {
            let a = -((i - 1) as f64).powi(2);
            b += 2.0;
            d = 1.0 / (d * a + b);
            c = b + a / c;
            let del = c * d;
            h *= del;
            if (del - 1.0).norm() < 1e-16 {
                break;
            }
        }
        h *= Complex64::new(ax.cos(), -ax.sin());
        0.5 * PI + h.im
    };
    if x < 0.0 { -v } else { v }
}

/// `n` equally spaced times from 0 to `t_max` (s), both included.
///
/// # Errors
///
/// [`RadiationError::TimeGrid`] unless `t_max > 0` is finite and `n >= 2`.
pub fn time_grid(t_max: f64, n: usize) -> Result<Vec<f64>, RadiationError> {
    if !(t_max.is_finite() && t_max > 0.0) || n < 2 {
        return Err(RadiationError::TimeGrid { t_max, n });
    }
    Ok((0..n).map(|k| t_max * k as f64 / (n - 1) as f64).collect())
}

/// A default time grid for a model: 512 points up to the time at which the slowest mode has
/// decayed by e⁻⁸ (≈ 3·10⁻⁴), at most `4π/ω_min` of the data.
pub fn default_time_grid(model: &RadiationModel) -> Vec<f64> {
    let sigma =
        model.poles.iter().map(|p| -p.re).filter(|&s| s > 0.0).fold(f64::INFINITY, f64::min);
    let cap = 4.0 * PI / model.omega_range.0;
    let t_max = if sigma.is_finite() { (8.0 / sigma).min(cap) } else { cap };
    (0..512).map(|k| t_max * k as f64 / 511.0).collect()
}

/// The retardation function from the data against the model's impulse response.
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub struct ImpulseComparison {
    /// Times, s.
    pub t: Vec<f64>,
    /// `K(t)` from the damping data by (9).
    pub from_data: Vec<f64>,
    /// `C e^{At} B` of the model's realisation.
    pub from_model: Vec<f64>,
    /// `‖K_model − K_data‖₂ / ‖K_data‖₂` over the grid.
    pub normalized_difference: f64,
}

/// Compares the model's impulse response with `K(t)` from the damping data on the times `t` (s),
/// the cosine transform continuing beyond the data as `tail` says (usually
/// `Tail::Model(&model.kernel)`).
pub fn compare_impulse(
    data: &RadiationData,
    model: &RadiationModel,
    t: &[f64],
    tail: Tail<'_>,
) -> ImpulseComparison {
    let from_data = cosine_transform(data.omega(), data.damping(), t, tail);
    let from_model = model.to_state_space().impulse_response(t, 0, 0);
    let num: f64 =
        from_data.iter().zip(&from_model).map(|(a, b)| (a - b) * (a - b)).sum::<f64>().sqrt();
    let den: f64 = from_data.iter().map(|a| a * a).sum::<f64>().sqrt();
    let normalized_difference = if den > 0.0 { num / den } else { num };
    ImpulseComparison { t: t.to_vec(), from_data, from_model, normalized_difference }
}
