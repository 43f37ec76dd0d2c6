//! The step limits against closed forms, known values and the literal schemes on y' = λy.

// The limits of a set are the same computations as those of its members: compared exactly.
#![allow(clippy::float_cmp)]

use super::*;
use fdi_testkit::Rng;

fn c(re: f64, im: f64) -> Complex64 {
    Complex64::new(re, im)
}

/// Forward Euler on `y' = λy`, literally.
fn simulate_euler(lambda: Complex64, h: f64, steps: usize) -> f64 {
    let mut y = c(1.0, 0.0);
    let mut peak: f64 = 1.0;
    for _ in 0..steps {
        y += h * lambda * y;
        peak = peak.max(y.norm());
    }
    peak
}

fn rk4_step(lambda: Complex64, h: f64, y: Complex64) -> Complex64 {
    let f = |y: Complex64| lambda * y;
    let k1 = f(y) * h;
    let k2 = f(y + k1 * 0.5) * h;
    let k3 = f(y + k2 * 0.5) * h;
    let k4 = f(y + k3) * h;
    y + k1 / 6.0 + k2 / 3.0 + k3 / 3.0 + k4 / 6.0
}

fn simulate_rk4(lambda: Complex64, h: f64, steps: usize) -> f64 {
    let mut y = c(1.0, 0.0);
    let mut peak: f64 = 1.0;
    for _ in 0..steps {
        y = rk4_step(lambda, h, y);
        peak = peak.max(y.norm());
    }
    peak
}

/// HydroDyn's `SS_Rad_ABM4` on `y' = λy`, literally: RK4 for the first three steps, then the
/// AB4 predictor, the derivative at the prediction, the AM corrector, and the history of
/// derivatives evaluated at the corrected values.
fn simulate_abm4(lambda: Complex64, h: f64, steps: usize) -> f64 {
    let f = |y: Complex64| lambda * y;
    let mut y = c(1.0, 0.0);
    // f at t, t − h, t − 2h, t − 3h.
    let mut hist = [c(0.0, 0.0); 4];
    let mut peak: f64 = 1.0;
    for n in 0..steps {
        hist = [f(y), hist[0], hist[1], hist[2]];
        y = if n <= 2 {
            rk4_step(lambda, h, y)
        } else {
            let pred =
                y + (hist[0] * 55.0 - hist[1] * 59.0 + hist[2] * 37.0 - hist[3] * 9.0) * (h / 24.0);
            y + (f(pred) * 9.0 + hist[0] * 19.0 - hist[1] * 5.0 + hist[2]) * (h / 24.0)
        };
        peak = peak.max(y.norm());
    }
    peak
}

fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs()
}

#[test]
fn euler_limit_of_minus_one_is_two() {
    assert_eq!(forward_euler_limit(c(-1.0, 0.0)), 2.0);
    assert_eq!(forward_euler_limit(c(0.0, 1.0)), 0.0);
    // |1 + hλ| = 1 at the limit.
    let l = c(-0.3, 2.0);
    let h = forward_euler_limit(l);
    assert!(((1.0 + h * l).norm() - 1.0).abs() < 1e-14);
}

#[test]
fn rk4_limit_on_the_real_and_imaginary_axes() {
    let h = rk4_limit(c(-1.0, 0.0));
    assert!(rel(h, 2.785293563405282) < 1e-12, "{h}");
    let h = rk4_limit(c(0.0, 1.0));
    assert!(rel(h, 2.0 * 2f64.sqrt()) < 1e-10, "{h}");
    // Scaling: h(cλ) = h(λ)/c.
    let h = rk4_limit(c(-4.0, 0.0));
    assert!(rel(h, 2.785293563405282 / 4.0) < 1e-12, "{h}");
}

#[test]
fn abm4_limit_on_the_negative_real_axis_matches_the_literal_scheme() {
    let h = abm4_limit(c(-1.0, 0.0));
    assert!(rel(h, 1.284816263108442) < 1e-12, "{h}");
    // Just inside the limit the literal scheme stays bounded, just outside it grows.
    assert!(simulate_abm4(c(-1.0, 0.0), 0.998 * h, 200_000) < 10.0);
    assert!(simulate_abm4(c(-1.0, 0.0), 1.002 * h, 200_000) > 1e6);
    // At the limit the largest root is on the unit circle.
    assert!((abm4_growth(c(-h, 0.0)) - 1.0).abs() < 1e-9);
}

#[test]
fn limits_hold_for_the_literal_schemes_on_random_poles() {
    let mut rng = Rng::new(13);
    for _ in 0..12 {
        // Angles from lightly to fully damped, moduli over three decades.
        let theta = rng.range(0.52 * std::f64::consts::PI, std::f64::consts::PI);
        let modulus = 10f64.powf(rng.range(-1.0, 2.0));
        let lambda = Complex64::from_polar(modulus, theta);
        let steps = 100_000;
        let e = forward_euler_limit(lambda);
        assert!(simulate_euler(lambda, 0.99 * e, steps) <= 1.0 + 1e-9, "{lambda}");
        assert!(simulate_euler(lambda, 1.01 * e, steps) > 1e3, "{lambda}");
        let r = rk4_limit(lambda);
        assert!(simulate_rk4(lambda, 0.99 * r, steps) <= 1.0 + 1e-9, "{lambda}");
        assert!(simulate_rk4(lambda, 1.01 * r, steps) > 1e3, "{lambda}");
        let a = abm4_limit(lambda);
        assert!(simulate_abm4(lambda, 0.99 * a, steps) < 10.0, "{lambda} {a}");
        assert!(simulate_abm4(lambda, 1.01 * a, steps) > 1e3, "{lambda} {a}");
    }
}

#[test]
fn the_set_takes_the_smallest_limit_and_names_its_pole() {
    let poles = [c(-0.1, 2.0), c(-0.1, -2.0), c(-5.0, 0.0), c(0.0, 0.0), c(-0.5, 0.3)];
    let s = StepLimits::from_eigenvalues(&poles).unwrap();
    let each = [c(-0.1, 2.0), c(-5.0, 0.0), c(-0.5, 0.3)];
    let min = |f: fn(Complex64) -> f64| each.iter().map(|&p| f(p)).fold(f64::INFINITY, f64::min);
    assert_eq!(s.forward_euler, min(forward_euler_limit));
    assert_eq!(s.rk4, min(rk4_limit));
    assert_eq!(s.abm4, min(abm4_limit));
    assert_eq!(abm4_limit(s.limiting_pole), s.abm4);
    assert!(s.limiting_pole.im >= 0.0);
    // RK4 allows the longest step, Euler the shortest, for these damped poles.
    assert!(s.forward_euler < s.abm4 && s.abm4 < s.rk4, "{s:?}");
}

#[test]
fn unstable_or_empty_sets_are_refused() {
    assert_eq!(
        StepLimits::from_eigenvalues(&[c(-1.0, 0.0), c(0.1, 1.0)]),
        Err(StepLimitsError::Unstable { re: 0.1, im: 1.0 })
    );
    assert!(matches!(
        StepLimits::from_eigenvalues(&[c(f64::NAN, 0.0)]),
        Err(StepLimitsError::Unstable { .. })
    ));
    assert_eq!(StepLimits::from_eigenvalues(&[]), Err(StepLimitsError::NoPoles));
    assert_eq!(StepLimits::from_eigenvalues(&[c(0.0, 0.0)]), Err(StepLimitsError::NoPoles));
}
#[test]
fn abm4_region_meets_the_imaginary_axis_only_at_zero() {
    // The largest root grows like 1 + 0.16 y⁶ on z = jy: weakly unstable for every y > 0.
    for y in [0.05, 0.1, 0.3] {
        let g = abm4_growth(c(0.0, y)) - 1.0;
        assert!(g > 0.1 * y.powi(6) && g < 0.3 * y.powi(6), "{y} {g}");
    }
    // So an undamped pole gets only the step where that excess reaches the tolerance, and a
    // lightly damped one far less than RK4's.
    assert!(abm4_limit(c(0.0, 1.0)) < 0.02);
    let light = Complex64::from_polar(1.0, std::f64::consts::FRAC_PI_2 + 0.01);
    let h = abm4_limit(light);
    assert!(h > 0.5 && h < 1.0, "{h}");
    assert!(simulate_abm4(light, 0.99 * h, 100_000) < 10.0);
    // Outside, the growth per step is small this close to the axis: simulate long enough.
    let g = abm4_growth(light * (1.01 * h));
    assert!(g > 1.0 + 1e-6, "{g}");
    let steps = ((10.0 / (g - 1.0)) as usize).min(5_000_000);
    assert!(simulate_abm4(light, 1.01 * h, steps) > 1e3, "{g} {steps}");
}

#[test]
fn limits_of_an_assembled_system_are_those_of_its_poles() {
    use crate::{MimoStateSpace, Realization, StateBlock, StateSpace};
    // A modal 2×2 block σ ± jω and a real pole, driven by two DOFs.
    let (sigma, omega, real) = (-0.05, 1.5, -8.0);
    let system = StateSpace {
        n_states: 3,
        n_inputs: 2,
        n_outputs: 2,
        a: vec![sigma, omega, 0.0, -omega, sigma, 0.0, 0.0, 0.0, real],
        b: vec![0.0, 0.0, 1.0, 0.0, 0.0, 1.0],
        c: vec![0.3, 0.7, 0.0, 0.0, 0.0, 2.0],
        d: vec![0.0; 4],
        realization: Realization::Assembled,
    };
    let mimo = MimoStateSpace {
        system,
        blocks: vec![
            StateBlock { i: 0, k: 0, offset: 0, n_states: 2 },
            StateBlock { i: 1, k: 1, offset: 2, n_states: 1 },
        ],
        states_per_dof: vec![2, 1],
    };
    let got = mimo.step_limits().unwrap();
    let want = StepLimits::from_eigenvalues(&[c(sigma, omega), c(real, 0.0)]).unwrap();
    assert!(rel(got.forward_euler, want.forward_euler) < 1e-12);
    assert!(rel(got.rk4, want.rk4) < 1e-10);
    assert!(rel(got.abm4, want.abm4) < 1e-10);
    assert!((got.limiting_pole - want.limiting_pole).norm() < 1e-12);
    // The light pair limits Euler (−2σ/|λ|² < 2/8 s of the real pole), the stiff real pole
    // ABM4 (1.28/8 s).
    assert!(rel(got.forward_euler, -2.0 * sigma / (sigma * sigma + omega * omega)) < 1e-12);
    assert!((got.limiting_pole - c(real, 0.0)).norm() < 1e-12);
    assert!(rel(got.abm4, 1.284816263108442 / 8.0) < 1e-10);
}

#[test]
fn the_schur_cohn_test_agrees_with_the_roots() {
    // Random points of the left half-plane out to |z| = 3, away from the boundary: the
    // polynomial test says unstable exactly where the largest root is outside the unit disc.
    let mut rng = Rng::new(29);
    let mut checked = 0;
    for _ in 0..4000 {
        let z = c(rng.range(-3.0, 0.0), rng.range(0.0, 3.0));
        let g = abm4_growth(z);
        if (g - 1.0).abs() < 1e-6 {
            continue;
        }
        assert_eq!(abm4_unstable(z), g > 1.0, "{z} {g}");
        checked += 1;
    }
    assert!(checked > 3900);
    assert!(!abm4_unstable(c(-0.1, 0.0)) && abm4_unstable(c(-2.0, 0.0)));
}

#[test]
fn a_slow_light_pole_sets_the_limit_below_a_fast_damped_one() {
    // The ABM4 region meets the imaginary axis only at 0: a lightly damped pole at 1 rad/s
    // allows a far smaller step than a real one of larger modulus, whatever their order.
    let (fast, light) = (c(-1.2, 0.0), c(-0.001, 1.0));
    let limit = abm4_limit(light);
    assert!(limit < 0.5 * abm4_limit(fast), "{limit}");
    for poles in [[fast, light, light.conj()], [light, light.conj(), fast]] {
        let s = StepLimits::from_eigenvalues(&poles).unwrap();
        assert_eq!(s.abm4, limit);
        assert_eq!(s.limiting_pole, light);
    }
}
