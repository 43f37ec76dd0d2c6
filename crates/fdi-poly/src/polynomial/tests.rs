//! Tests of polynomial arithmetic, roots and passivity polynomials.

use num_complex::Complex64;
use proptest::prelude::*;

use crate::passivity::{negative_bands, real_part_numerator};
use crate::{PolyError, Polynomial};

fn c(re: f64, im: f64) -> Complex64 {
    Complex64::new(re, im)
}

/// Checks that `roots` of the monic polynomial built from `expected` match `expected` up to
/// ordering, within `tol` relative to each root's magnitude.
fn check(expected: &[Complex64], tol: f64) {
    let p = Polynomial::from_roots(expected).unwrap();
    let got = p.roots().unwrap();
    assert_eq!(got.len(), expected.len(), "{got:?}");
    let mut used = vec![false; got.len()];
    for e in expected {
        let (j, d) = got
            .iter()
            .enumerate()
            .filter(|(j, _)| !used[*j])
            .map(|(j, g)| (j, (g - e).norm()))
            .min_by(|a, b| a.1.total_cmp(&b.1))
            .unwrap();
        used[j] = true;
        assert!(d <= tol * e.norm().max(1e-300), "root {e} recovered as {} (error {d:e})", got[j]);
    }
}

#[test]
fn coefficient_order_is_ascending_and_descending_converts() {
    let p = Polynomial::from_descending(&[1.0, 3.0, 2.0]);
    assert_eq!(p.coeffs(), &[2.0, 3.0, 1.0]);
    assert_eq!(p.to_descending(), vec![1.0, 3.0, 2.0]);
    assert_eq!(p.degree(), Some(2));
    assert!((p.eval(2.0) - 12.0).abs() < 1e-15);
    let v = p.eval_jw(1.0);
    assert!((v - c(1.0, 3.0)).norm() < 1e-15);
}

#[test]
fn evaluation_on_the_imaginary_axis_matches_complex_horner() {
    // Degrees 0 to 9 (odd and even lengths), mixed signs and magnitudes, several frequencies.
    for len in 0..=10 {
        let p =
            Polynomial::new((0..len).map(|k| (k as f64 * 0.7 - 2.0) * 3f64.powi(k % 4)).collect());
        for w in [0.0, 1e-3, 0.37, 1.0, 2.5, 40.0] {
            let (fast, slow) = (p.eval_jw(w), p.eval_complex(Complex64::new(0.0, w)));
            let scale: f64 =
                p.coeffs().iter().enumerate().map(|(k, c)| c.abs() * w.powi(k as i32)).sum();
            assert!(
                (fast - slow).norm() <= 1e-14 * scale.max(f64::MIN_POSITIVE),
                "len {len}, w {w}: {fast} vs {slow}"
            );
        }
    }
    // p(s) = 2 + 3s + s²: p(2j) = 2 − 4 + 6j.
    assert_eq!(Polynomial::new(vec![2.0, 3.0, 1.0]).eval_jw(2.0), c(-2.0, 6.0));
}

#[test]
fn arithmetic_and_derivative() {
    let a = Polynomial::new(vec![1.0, 1.0]); // 1 + s
    let b = Polynomial::new(vec![-1.0, 1.0]); // -1 + s
    assert_eq!((&a * &b).coeffs(), &[-1.0, 0.0, 1.0]);
    assert_eq!((&a + &b).coeffs(), &[0.0, 2.0]);
    assert_eq!((&a - &a).coeffs(), &[] as &[f64]);
    assert_eq!(Polynomial::new(vec![5.0, 3.0, 2.0, 1.0]).derivative().coeffs(), &[3.0, 4.0, 3.0]);
    assert_eq!(Polynomial::new(vec![2.0, 4.0]).monic().unwrap().coeffs(), &[0.5, 1.0]);
    assert_eq!(Polynomial::zero().monic(), Err(PolyError::Zero));
    assert_eq!(Polynomial::new(vec![1.0, 2.0]).scale_variable(3.0).coeffs(), &[1.0, 6.0]);
    assert_eq!(Polynomial::new(vec![0.0, 0.0, 1.0, 2.0]).zeros_at_origin(), 2);
}

#[test]
fn roots_of_known_polynomials() {
    check(&[c(-1.0, 0.0), c(-2.0, 0.0), c(-3.0, 0.0)], 1e-13);
    check(&[c(-0.1, 2.0), c(-0.1, -2.0), c(-5.0, 0.0)], 1e-13);
    // Magnitudes from 1e-3 to 1e3 in one polynomial.
    check(&[c(-1e-3, 0.0), c(-0.05, 0.5), c(-0.05, -0.5), c(-20.0, 0.0), c(-1e3, 0.0)], 1e-10);
    check(&[c(-2e-3, 1e-3), c(-2e-3, -1e-3), c(-300.0, 800.0), c(-300.0, -800.0)], 1e-10);
    // Exact zeros are split off.
    check(&[c(0.0, 0.0), c(0.0, 0.0), c(-4.0, 0.0)], 1e-14);
    // Unstable roots are found as they are.
    check(&[c(0.5, 1.0), c(0.5, -1.0), c(-1.0, 0.0)], 1e-13);
}

#[test]
fn repeated_roots_are_found_to_the_attainable_accuracy() {
    // A root of multiplicity m is determined to about eps^(1/m).
    check(&[c(-1.0, 0.0), c(-1.0, 0.0)], 1e-7);
    check(&[c(-2.0, 0.0), c(-2.0, 0.0), c(-2.0, 0.0)], 1e-4);
    check(&[c(-0.3, 1.0), c(-0.3, -1.0), c(-0.3, 1.0), c(-0.3, -1.0)], 1e-6);
}

#[test]
fn from_roots_rejects_unpaired_complex_root() {
    assert_eq!(
        Polynomial::from_roots(&[c(-1.0, 2.0)]),
        Err(PolyError::UnpairedRoot { re: -1.0, im: 2.0 })
    );
    assert!(matches!(
        Polynomial::from_roots(&[c(f64::NAN, 0.0)]),
        Err(PolyError::NonFinite { .. })
    ));
}

#[test]
fn reflection_moves_unstable_roots_and_keeps_leading_coefficient() {
    let p = Polynomial::from_roots(&[c(0.5, 1.0), c(0.5, -1.0), c(-2.0, 0.0)]).unwrap().scale(3.0);
    let (r, n) = p.reflect_unstable_roots().unwrap();
    assert_eq!(n, 2);
    let expected =
        Polynomial::from_roots(&[c(-0.5, 1.0), c(-0.5, -1.0), c(-2.0, 0.0)]).unwrap().scale(3.0);
    for (a, b) in r.coeffs().iter().zip(expected.coeffs()) {
        assert!((a - b).abs() < 1e-12, "{r:?} vs {expected:?}");
    }
    let stable = Polynomial::new(vec![2.0, 3.0, 1.0]);
    assert_eq!(stable.reflect_unstable_roots().unwrap(), (stable.clone(), 0));
}

#[test]
fn real_part_numerator_matches_direct_evaluation() {
    let p = Polynomial::new(vec![0.3, -1.2, 0.7, 2.0]);
    let q = Polynomial::new(vec![1.5, 0.4, 2.2, 0.9, 1.0]);
    let e = real_part_numerator(&p, &q);
    assert!(
        e.coeffs().iter().skip(1).step_by(2).all(|&x| x == 0.0),
        "odd powers must vanish: {e:?}"
    );
    for &w in &[0.0, 0.3, 1.0, 2.7, 10.0] {
        let direct = (p.eval_jw(w) * q.eval_jw(-w)).re;
        assert!((direct - e.eval(w)).abs() <= 1e-12 * e.eval_abs(w).max(1.0), "w = {w}");
    }
}

#[test]
fn negative_band_edges_are_exact() {
    // K(s) = s (s² - a s + b)/Q(s) style: choose E(ω) = (ω² - 1)(ω² - 4) · 1 directly through
    // P = s(s + 0)... Instead build P, Q with a known real part: Q = 1, P(s) = s⁴ + 5 s² + 4 gives
    // P(jω) = ω⁴ - 5ω² + 4 = (ω² - 1)(ω² - 4), negative for 1 < ω < 2.
    let p = Polynomial::new(vec![4.0, 0.0, 5.0, 0.0, 1.0]);
    let q = Polynomial::constant(1.0);
    let bands = negative_bands(&p, &q).unwrap();
    assert_eq!(bands.len(), 1, "{bands:?}");
    assert!((bands[0].0 - 1.0).abs() < 1e-12 && (bands[0].1 - 2.0).abs() < 1e-12, "{bands:?}");
    // A double root (touching zero) is not a violation: (ω² - 1)² = ω⁴ - 2ω² + 1.
    let touching = Polynomial::new(vec![1.0, 0.0, 2.0, 0.0, 1.0]);
    assert!(negative_bands(&touching, &q).unwrap().is_empty());
    // Negative at high frequency: P(jω) = 1 - ω², from P = 1 + s².
    let tail = negative_bands(&Polynomial::new(vec![1.0, 0.0, 1.0]), &q).unwrap();
    assert_eq!(tail.len(), 1);
    assert!((tail[0].0 - 1.0).abs() < 1e-14 && tail[0].1.is_infinite());
}

#[test]
fn passive_first_order_kernel_has_no_band() {
    // K(s) = s / (s² + s + 1): Re K(jω) = ω² / |Q|² ≥ 0.
    let bands =
        negative_bands(&Polynomial::new(vec![0.0, 1.0]), &Polynomial::new(vec![1.0, 1.0, 1.0]))
            .unwrap();
    assert!(bands.is_empty(), "{bands:?}");
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    /// from_roots followed by roots recovers well-separated roots up to ordering.
    #[test]
    fn roots_round_trip(spec in prop::collection::vec((0.05f64..20.0, 0.02f64..1.0, any::<bool>()), 1..6)) {
        let mut roots = Vec::new();
        for (wn, zeta, pair) in spec {
            if pair {
                let re = -zeta * wn;
                let im = wn * (1.0 - zeta * zeta).sqrt();
                roots.push(c(re, im));
                roots.push(c(re, -im));
            } else {
                roots.push(c(-wn, 0.0));
            }
        }
        // Skip nearly coincident roots: they are ill-conditioned by nature (tested above).
        for i in 0..roots.len() {
            for j in 0..i {
                prop_assume!((roots[i] - roots[j]).norm() > 1e-2 * roots[i].norm().max(roots[j].norm()));
            }
        }
        let p = Polynomial::from_roots(&roots).unwrap();
        let got = p.roots().unwrap();
        prop_assert_eq!(got.len(), roots.len());
        for r in &roots {
            let d = got.iter().map(|g| (g - r).norm()).fold(f64::INFINITY, f64::min);
            prop_assert!(d <= 1e-6 * r.norm(), "root {} error {:e} in {:?}", r, d, got);
        }
    }
}

#[test]
fn routh_hurwitz_agrees_with_the_roots() {
    let stable =
        Polynomial::from_roots(&[c(-0.1, 2.0), c(-0.1, -2.0), c(-5.0, 0.0), c(-1e-3, 0.0)])
            .unwrap();
    assert!(stable.is_hurwitz());
    assert!(stable.scale(-2.0).is_hurwitz(), "the sign of the leading coefficient does not matter");
    let unstable = Polynomial::from_roots(&[c(0.01, 2.0), c(0.01, -2.0), c(-5.0, 0.0)]).unwrap();
    assert!(!unstable.is_hurwitz());
    let on_axis = Polynomial::from_roots(&[c(0.0, 1.0), c(0.0, -1.0), c(-1.0, 0.0)]).unwrap();
    assert!(!on_axis.is_hurwitz());
    assert!(
        !Polynomial::new(vec![0.0, 1.0]).is_hurwitz(),
        "a root at 0 is not in the open half-plane"
    );
    assert!(Polynomial::new(vec![3.0, 1.0]).is_hurwitz());
    assert!(Polynomial::constant(2.0).is_hurwitz());
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(256))]

    /// The Routh–Hurwitz test agrees with the signs of the computed roots.
    #[test]
    fn hurwitz_matches_roots(re in prop::collection::vec(-5.0f64..5.0, 1..5), im in prop::collection::vec(0.0f64..5.0, 1..5)) {
        let mut roots = Vec::new();
        for (r, i) in re.iter().zip(&im) {
            prop_assume!(r.abs() > 1e-3);
            if *i > 0.5 { roots.push(c(*r, *i)); roots.push(c(*r, -*i)); } else { roots.push(c(*r, 0.0)); }
        }
        let p = Polynomial::from_roots(&roots).unwrap();
        prop_assert_eq!(p.is_hurwitz(), roots.iter().all(|r| r.re < 0.0));
    }
}
