//! Property and regression tests of the fitter against known rational functions.

// Exact comparisons are meant where a structural zero must be exactly zero.
#![allow(clippy::float_cmp)]

use fdi_testkit::{PoleSpec, Rng, add_noise, log_grid, rational, sample};
use proptest::prelude::*;

use crate::{
    Complex64, DataError, FitError, FitOptions, FrequencyResponse, Method, Polynomial,
    RationalFunction, Stability, Termination, fit, fit_numerator, rel_rms_error,
};

fn rel_vec_error(a: &[f64], b: &[f64]) -> f64 {
    let n = a.len().max(b.len());
    let get = |v: &[f64], k: usize| v.get(k).copied().unwrap_or(0.0);
    let num: f64 = (0..n).map(|k| (get(a, k) - get(b, k)).powi(2)).sum::<f64>().sqrt();
    let den: f64 = b.iter().map(|x| x * x).sum::<f64>().sqrt();
    num / den
}

/// Relative error between two polynomials after scaling the variable by `w0`, so that every
/// coefficient counts, not only the largest: `q(w0 s̃)` normalised to a monic polynomial.
fn scaled_error(got: &Polynomial, truth: &Polynomial, w0: f64) -> f64 {
    let n = truth.degree().unwrap_or(0) as i32;
    let g = got.scale_variable(w0).scale(w0.powi(-n));
    let t = truth.scale_variable(w0).scale(w0.powi(-n));
    rel_vec_error(g.coeffs(), t.coeffs())
}

fn data_for(h: &RationalFunction, omega: &[f64]) -> FrequencyResponse {
    FrequencyResponse::new(omega.to_vec(), sample(h, omega)).unwrap()
}

/// A random strictly proper stable rational function: `n` poles from `(omega_n, zeta)` specs and
/// `m < n` real zeros, gain 1..10.
fn random_model(
    specs: &[(f64, f64, bool)],
    zeros: &[f64],
    gain: f64,
) -> (RationalFunction, Vec<PoleSpec>) {
    let poles: Vec<PoleSpec> = specs
        .iter()
        .map(|&(w, zeta, pair)| PoleSpec { omega_n: w, zeta: if pair { zeta } else { 1.0 } })
        .collect();
    let mut num = Polynomial::constant(gain);
    for &z in zeros {
        num = &num * &Polynomial::new(vec![z, 1.0]);
    }
    (rational(num, &poles), poles)
}

fn pole_band(poles: &[PoleSpec]) -> (f64, f64) {
    let lo = poles.iter().map(|p| p.omega_n).fold(f64::INFINITY, f64::min);
    let hi = poles.iter().map(|p| p.omega_n).fold(0.0, f64::max);
    (lo, hi)
}

#[test]
fn exact_second_order_is_recovered_by_every_method() {
    let truth = RationalFunction::new(
        Polynomial::new(vec![0.0, 2.0]),
        Polynomial::new(vec![1.5, 0.3, 1.0]),
    );
    let omega = log_grid(0.05, 20.0, 60);
    let data = data_for(&truth, &omega);
    for method in [Method::Levy, Method::SanathananKoerner, Method::GaussNewton] {
        let mut o = FitOptions::new(1, 2);
        o.method = method;
        let f = fit(&data, &o).unwrap();
        assert!(
            rel_vec_error(f.model.den.coeffs(), truth.den.coeffs()) < 1e-10,
            "{method:?}: {:?}",
            f.model
        );
        assert!(
            rel_vec_error(f.model.num.coeffs(), truth.num.coeffs()) < 1e-10,
            "{method:?}: {:?}",
            f.model
        );
        assert!(f.report.rms_rel_error < 1e-10);
        assert!(f.report.stable);
        assert_eq!(f.report.termination, Termination::Converged, "{method:?}");
    }
}

#[test]
fn zeros_at_origin_are_exact() {
    let truth = fdi_testkit::kernel(
        3.0,
        &[0.7],
        &[PoleSpec { omega_n: 1.0, zeta: 0.3 }, PoleSpec { omega_n: 2.0, zeta: 1.0 }],
    );
    let omega = log_grid(0.05, 20.0, 80);
    let mut o = FitOptions::new(2, 3);
    o.zeros_at_origin = 1;
    let f = fit(&data_for(&truth, &omega), &o).unwrap();
    assert_eq!(f.model.num.coeff(0), 0.0, "prescribed zero at s = 0 must be exact");
    assert!(rel_vec_error(f.model.num.coeffs(), truth.num.coeffs()) < 1e-9);
}

#[test]
fn scaling_the_response_scales_only_the_numerator() {
    let truth = RationalFunction::new(
        Polynomial::new(vec![1.0, 0.5]),
        Polynomial::new(vec![2.0, 0.2, 1.0]),
    );
    let omega = log_grid(0.1, 10.0, 50);
    let h = sample(&truth, &omega);
    let c = 1234.5;
    let f1 =
        fit(&FrequencyResponse::new(omega.clone(), h.clone()).unwrap(), &FitOptions::new(1, 2))
            .unwrap();
    let hc: Vec<Complex64> = h.iter().map(|v| v * c).collect();
    let f2 = fit(&FrequencyResponse::new(omega, hc).unwrap(), &FitOptions::new(1, 2)).unwrap();
    assert!(rel_vec_error(f2.model.den.coeffs(), f1.model.den.coeffs()) < 1e-10);
    assert!(rel_vec_error(f2.model.num.scale(1.0 / c).coeffs(), f1.model.num.coeffs()) < 1e-10);
}

#[test]
fn scaling_frequency_scales_poles() {
    let truth = rational(
        Polynomial::new(vec![1.0, 1.0]),
        &[PoleSpec { omega_n: 0.8, zeta: 0.1 }, PoleSpec { omega_n: 3.0, zeta: 1.0 }],
    );
    let omega = log_grid(0.05, 30.0, 70);
    let f1 = fit(&data_for(&truth, &omega), &FitOptions::new(1, 3)).unwrap();
    // H₂(jω) = H(jω/c) has poles c·p.
    let c = 50.0;
    let omega2: Vec<f64> = omega.iter().map(|w| w * c).collect();
    let h2 = sample(&truth, &omega);
    let f2 = fit(&FrequencyResponse::new(omega2, h2).unwrap(), &FitOptions::new(1, 3)).unwrap();
    for p in &f1.poles().unwrap() {
        let d =
            f2.poles().unwrap().iter().map(|q| (q - p * c).norm()).fold(f64::INFINITY, f64::min);
        assert!(d < 1e-8 * (p * c).norm(), "pole {p} scaled not found in {:?}", f2.poles());
    }
}

#[test]
fn degrees_above_the_true_ones_still_fit() {
    let truth = rational(Polynomial::new(vec![2.0, 1.0]), &[PoleSpec { omega_n: 1.0, zeta: 0.2 }]);
    let omega = log_grid(0.05, 20.0, 60);
    let f = fit(&data_for(&truth, &omega), &FitOptions::new(3, 4)).unwrap();
    assert!(f.report.rms_rel_error < 1e-8, "{:?}", f.report);
    assert!(f.model.den.coeffs().iter().all(|c| c.is_finite()));
}

#[test]
fn unstable_estimate_is_reflected_and_numerator_refitted() {
    // Data from an unstable system: the enforced fit must be stable and report the reflection.
    let truth =
        RationalFunction::new(Polynomial::new(vec![1.0]), Polynomial::new(vec![1.0, -0.2, 1.0]));
    let omega = log_grid(0.1, 10.0, 50);
    let data = data_for(&truth, &omega);
    let mut o = FitOptions::new(0, 2);
    o.stability = Stability::Ignore;
    let free = fit(&data, &o).unwrap();
    assert!(!free.report.stable);
    assert_eq!(free.report.n_reflected_poles, 0);
    o.stability = Stability::Enforce;
    let f = fit(&data, &o).unwrap();
    assert!(f.report.stable);
    assert_eq!(f.report.n_reflected_poles, 2);
    assert!(f.poles().unwrap().iter().all(|p| p.re < 0.0));
    // The reflected poles are the mirror images of the true ones, -0.1 ± j√0.99.
    let im = 0.99f64.sqrt();
    for p in &f.poles().unwrap() {
        assert!((p.re + 0.1).abs() < 1e-8 && (p.im.abs() - im).abs() < 1e-8, "{:?}", f.poles());
    }
    // The numerator is the output-error optimum for the reflected denominator.
    let best = fit_numerator(&data, &f.model.den, 0, 0).unwrap();
    assert!((best.coeff(0) - f.model.num.coeff(0)).abs() < 1e-10 * best.coeff(0).abs());
}

#[test]
fn fit_numerator_recovers_numerator_for_known_denominator() {
    let truth = rational(
        Polynomial::new(vec![0.0, 3.0, -0.5]),
        &[PoleSpec { omega_n: 1.3, zeta: 0.4 }, PoleSpec { omega_n: 0.3, zeta: 1.0 }],
    );
    let omega = log_grid(0.02, 20.0, 40);
    let p = fit_numerator(&data_for(&truth, &omega), &truth.den, 2, 1).unwrap();
    assert_eq!(p.coeff(0), 0.0);
    assert!(rel_vec_error(p.coeffs(), truth.num.coeffs()) < 1e-11, "{p:?}");
}

#[test]
fn levy_bias_towards_high_frequencies() {
    // Under-modelling a 6th-order response with 4th-order models: Levy weights the equation error
    // by |Q(jω)|², which grows like ω⁸, so it sacrifices the low-frequency band. SK removes that
    // weighting and gets a clearly lower output error, mostly at low frequency.
    let truth = rational(
        Polynomial::new(vec![1.0, 0.3]),
        &[
            PoleSpec { omega_n: 0.3, zeta: 0.1 },
            PoleSpec { omega_n: 1.0, zeta: 0.15 },
            PoleSpec { omega_n: 4.0, zeta: 0.2 },
        ],
    );
    let omega = log_grid(0.05, 20.0, 100);
    let data = data_for(&truth, &omega);
    let mut o = FitOptions::new(1, 4);
    o.method = Method::Levy;
    let levy = fit(&data, &o).unwrap();
    o.method = Method::SanathananKoerner;
    let sk = fit(&data, &o).unwrap();
    assert!(
        levy.report.rms_rel_error > 1.5 * sk.report.rms_rel_error,
        "levy {} sk {}",
        levy.report.rms_rel_error,
        sk.report.rms_rel_error
    );
    let low: Vec<usize> = (0..omega.len()).filter(|&l| omega[l] < 0.5).collect();
    let err = |m: &RationalFunction| {
        low.iter().map(|&l| (m.eval_jw(omega[l]) - data.response()[l]).norm()).sum::<f64>()
    };
    assert!(
        err(&levy.model) > 2.0 * err(&sk.model),
        "Levy's error must concentrate at low frequency"
    );
}

#[test]
fn gauss_newton_never_worse_than_sk_on_noisy_data() {
    let truth = rational(
        Polynomial::new(vec![0.0, 1.0, 0.2]),
        &[PoleSpec { omega_n: 0.5, zeta: 0.2 }, PoleSpec { omega_n: 2.0, zeta: 0.5 }],
    );
    let omega = log_grid(0.05, 20.0, 80);
    let mut rng = Rng::new(7);
    let noisy = add_noise(&sample(&truth, &omega), 0.05, &mut rng);
    let data = FrequencyResponse::new(omega, noisy).unwrap();
    let mut o = FitOptions::new(2, 4);
    let sk = fit(&data, &o).unwrap();
    o.method = Method::GaussNewton;
    let gn = fit(&data, &o).unwrap();
    assert!(gn.report.rms_rel_error <= sk.report.rms_rel_error * (1.0 + 1e-12));
    assert!(gn.report.stable);
    assert!((rel_rms_error(&data, &gn.model) - gn.report.rms_rel_error).abs() < 1e-9);
}

#[test]
fn high_order_wide_band_fit_stays_usable() {
    // A 20th-order response spread over four decades: ten resonances of equal peak height,
    // H(s) = Σ 2ζₖωₖ s / (s² + 2ζₖωₖ s + ωₖ²), fitted at orders 12 and 16.
    let mut rng = Rng::new(42);
    let mut num = Polynomial::zero();
    let mut den = Polynomial::constant(1.0);
    for k in 0..10 {
        let w = 10f64.powf(-1.8 + 3.6 * k as f64 / 9.0);
        let zeta = rng.range(0.05, 0.5);
        let qk = Polynomial::new(vec![w * w, 2.0 * zeta * w, 1.0]);
        let pk = Polynomial::new(vec![0.0, 2.0 * zeta * w]);
        num = &(&num * &qk) + &(&pk * &den);
        den = &den * &qk;
    }
    let truth = RationalFunction::new(num, den);
    let omega = log_grid(1e-2, 1e2, 200);
    let data = data_for(&truth, &omega);
    let f12 = fit(&data, &FitOptions::new(11, 12)).unwrap();
    let f16 = fit(&data, &FitOptions::new(15, 16)).unwrap();
    for f in [&f12, &f16] {
        assert!(f.model.num.coeffs().iter().chain(f.model.den.coeffs()).all(|c| c.is_finite()));
        assert!(f.report.stable && f.poles().unwrap().iter().all(|p| p.re < 0.0));
    }
    assert!(
        f16.report.rms_rel_error <= f12.report.rms_rel_error,
        "order 16: {} order 12: {}",
        f16.report.rms_rel_error,
        f12.report.rms_rel_error
    );
}

#[test]
fn starting_from_the_true_poles_converges_at_once() {
    // Noise-free data of a fourth-order response: SK weighted by the true denominator solves
    // the output-error problem in its first iteration (at the rounding floor, or confirmed by
    // the second).
    let truth = rational(
        Polynomial::new(vec![0.0, 1.0, 0.3]),
        &[PoleSpec { omega_n: 0.4, zeta: 0.1 }, PoleSpec { omega_n: 1.5, zeta: 0.3 }],
    );
    let omega = log_grid(0.05, 10.0, 90);
    let data = data_for(&truth, &omega);
    let mut o = FitOptions::new(2, 4);
    o.second_start = false;
    let levy = fit(&data, &o).unwrap();
    o.initial_poles = Some(truth.den.roots().unwrap());
    let warm = fit(&data, &o).unwrap();
    assert!(warm.report.iterations <= 2, "{:?}", warm.report);
    assert!(scaled_error(&warm.model.den, &truth.den, 1.0) < 1e-9);
    assert!(scaled_error(&warm.model.num, &truth.num, 1.0) < 1e-9);
    // Poles on the axis (or non-finite ones) would make the weights vanish: Levy's start is
    // used instead, with the same result as no initial poles at all.
    o.initial_poles = Some(vec![Complex64::new(0.0, omega[10])]);
    let fallback = fit(&data, &o).unwrap();
    assert_eq!(fallback.model, levy.model);
}

#[test]
fn the_second_start_runs_only_above_its_threshold() {
    // A response with a weak resonance that Levy's start can miss: the runs with and without
    // the second start differ, and `second_start_above` chooses between them.
    let truth = rational(
        Polynomial::new(vec![0.0, 1.0]),
        &[PoleSpec { omega_n: 0.3, zeta: 0.05 }, PoleSpec { omega_n: 3.0, zeta: 0.02 }],
    );
    let omega = log_grid(0.05, 20.0, 60);
    let mut rng = Rng::new(11);
    let data =
        FrequencyResponse::new(omega.clone(), add_noise(&sample(&truth, &omega), 0.05, &mut rng))
            .unwrap();
    let mut o = FitOptions::new(3, 4);
    let both = fit(&data, &o).unwrap();
    o.second_start = false;
    let first = fit(&data, &o).unwrap();
    assert_ne!(both.model, first.model, "the case does not tell the two runs apart");
    o.second_start = true;
    // Above the first run's error: the second start runs, as by default.
    o.second_start_above = Some(0.5 * first.report.rms_rel_error);
    assert_eq!(fit(&data, &o).unwrap().model, both.model);
    // At or below it: the first run is kept.
    o.second_start_above = Some(first.report.rms_rel_error);
    assert_eq!(fit(&data, &o).unwrap().model, first.model);
    assert!(both.report.rms_rel_error <= first.report.rms_rel_error);
}

#[test]
fn input_errors_are_typed() {
    let omega = vec![1.0, 2.0, 3.0];
    let h = vec![Complex64::new(1.0, 0.0); 3];
    assert_eq!(
        FrequencyResponse::new(vec![1.0, 3.0, 2.0], h.clone()),
        Err(DataError::NotIncreasing { index: 2, value: 2.0, previous: 3.0 })
    );
    assert_eq!(
        FrequencyResponse::new(vec![0.0, 1.0, 2.0], h.clone()).unwrap_err().to_string(),
        "frequency at index 0 is 0 rad/s; frequencies must be positive (drop w = 0)"
    );
    let mut bad = h.clone();
    bad[1] = Complex64::new(f64::NAN, 0.0);
    assert!(matches!(
        FrequencyResponse::new(omega.clone(), bad),
        Err(DataError::NonFinite { index: 1, .. })
    ));
    let data = FrequencyResponse::new(omega.clone(), h.clone()).unwrap();
    assert_eq!(
        fit(&data, &FitOptions::new(3, 4)).unwrap_err(),
        FitError::TooFewSamples { needed: 8, got: 3, equations: 6 }
    );
    let mut o = FitOptions::new(2, 2);
    o.strictly_proper = true;
    assert_eq!(
        fit(&data, &o).unwrap_err().to_string(),
        "a strictly proper fit needs num_degree < den_degree, got 2 >= 2"
    );
    assert!(matches!(
        data.clone().with_weights(vec![1.0, -1.0, 1.0]),
        Err(DataError::BadWeight { index: 1, .. })
    ));
}

prop_compose! {
    fn model_spec()(n_pairs in 0usize..=5, n_real in 0usize..=2)
        (pairs in prop::collection::vec((0.05f64..20.0, 0.02f64..1.0), n_pairs),
         reals in prop::collection::vec(0.05f64..20.0, n_real),
         zeros in prop::collection::vec(0.05f64..20.0, 0..=4),
         gain in 1.0f64..10.0,
         n_samples in 40usize..=200)
        -> (Vec<(f64, f64, bool)>, Vec<f64>, f64, usize)
    {
        let mut specs: Vec<(f64, f64, bool)> = pairs.into_iter().map(|(w, z)| (w, z, true)).collect();
        specs.extend(reals.into_iter().map(|w| (w, 1.0, false)));
        (specs, zeros, gain, n_samples)
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 64, max_global_rejects: 8192, ..ProptestConfig::default() })]

    /// Exact data of a random stable model are recovered to 1e-6 by SK and GN.
    #[test]
    fn exact_data_recovered((specs, zeros, gain, n_samples) in model_spec()) {
        let n: usize = specs.iter().map(|s| if s.2 { 2 } else { 1 }).sum();
        prop_assume!(n >= 1);
        let zeros: Vec<f64> = zeros.into_iter().take(n - 1).collect();
        let (truth, poles) = random_model(&specs, &zeros, gain);
        // Clusters of poles or zeros make the coefficients nearly unobservable (a seen case:
        // five poles within 10 % of 0.05 rad/s fitted to 1e-15 with coefficients off by 2e-5):
        // keep roots 15 % apart.
        let mut roots: Vec<Complex64> = truth.den.roots().unwrap();
        roots.extend(zeros.iter().map(|z| Complex64::new(-z, 0.0)));
        for i in 0..roots.len() {
            for j in 0..i {
                prop_assume!((roots[i] - roots[j]).norm() > 0.15 * roots[i].norm().max(roots[j].norm()));
            }
        }
        let (lo, hi) = pole_band(&poles);
        let omega = log_grid(lo / 10.0, hi * 10.0, n_samples);
        let data = data_for(&truth, &omega);
        let w0 = (omega[0] * omega[omega.len() - 1]).sqrt();
        for method in [Method::SanathananKoerner, Method::GaussNewton] {
            let mut o = FitOptions::new(zeros.len(), n);
            o.method = method;
            let f = fit(&data, &o).unwrap();
            let eden = scaled_error(&f.model.den, &truth.den, w0);
            let enum_ = scaled_error(&f.model.num, &truth.num, w0);
            prop_assert!(eden <= 1e-6 && enum_ <= 1e-6, "{:?}: den {:e} num {:e} report {:?}", method, eden, enum_, f.report);
        }
    }

    /// With 1 % complex noise the output error is of the noise level, not more than twice it.
    #[test]
    fn noisy_data_fit_within_twice_the_noise((specs, zeros, gain, n_samples) in model_spec(), seed in any::<u64>()) {
        let n: usize = specs.iter().map(|s| if s.2 { 2 } else { 1 }).sum();
        prop_assume!(n >= 1);
        let zeros: Vec<f64> = zeros.into_iter().take(n - 1).collect();
        let (truth, poles) = random_model(&specs, &zeros, gain);
        // Resonances closer than 25 % in frequency whose half-power bands overlap are a
        // local-minimum problem under noise for every method (a seen case: 11.9 and 12.6 rad/s at
        // ζ ≈ 0.1, where SK and GN merge the pair); keep the draws identifiable.
        for i in 0..poles.len() {
            for j in 0..i {
                let r = poles[i].omega_n.max(poles[j].omega_n) / poles[i].omega_n.min(poles[j].omega_n);
                prop_assume!(r > 1.25);
            }
        }
        let (lo, hi) = pole_band(&poles);
        let omega = log_grid(lo / 10.0, hi * 10.0, n_samples);
        // Each resonance must be resolved by the grid (two samples in its half-power band, of
        // relative width 2ζ), and no zero may nearly cancel a pole: otherwise the noise, not the
        // data, decides where that pole goes.
        let step = omega[1] / omega[0] - 1.0;
        prop_assume!(poles.iter().all(|p| p.zeta >= 1.0 || 2.0 * p.zeta >= 2.0 * step));
        let roots = truth.den.roots().unwrap();
        for z in &zeros {
            prop_assume!(roots.iter().all(|r| (r + z).norm() > 0.1 * r.norm()));
        }
        let noise = 0.01;
        let noisy = add_noise(&sample(&truth, &omega), noise, &mut Rng::new(seed));
        let data = FrequencyResponse::new(omega, noisy).unwrap();
        for method in [Method::SanathananKoerner, Method::GaussNewton] {
            // The estimator's accuracy is judged unconstrained: under noise the least-squares
            // optimum can have a near-cancelling right-half-plane pole-zero pair, which
            // reflection then costs accuracy (seen once in 400 draws).
            let mut o = FitOptions::new(zeros.len(), n);
            o.method = method;
            o.stability = Stability::Ignore;
            let f = fit(&data, &o).unwrap();
            prop_assert!(f.report.rms_rel_error <= 2.0 * noise, "{:?}: {:?}", method, f.report);
            // With enforcement the model is always stable.
            o.stability = Stability::Enforce;
            let f = fit(&data, &o).unwrap();
            prop_assert!(f.report.stable && f.poles().unwrap().iter().all(|p| p.re < 0.0), "{:?}: {:?}", method, f.poles());
        }
    }
}

#[test]
fn method_names_round_trip() {
    for m in Method::ALL {
        assert_eq!(m.name().parse::<Method>(), Ok(m));
        assert_eq!(m.name().to_uppercase().parse::<Method>(), Ok(m));
        assert!(!m.description().ends_with('.'));
    }
    let e = "".parse::<Method>().unwrap_err();
    assert_eq!(e.expected, ["levy", "sk", "gn"]);
}
