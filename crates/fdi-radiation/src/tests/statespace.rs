//! State-space realisations reproduce the kernels.

use fdi_testkit::log_grid;

use super::{synth, synth_noisy, test_grid, test_kernel};
use crate::{Complex64, Polynomial, RadiationOptions, RationalFunction, Realization, identify};

fn max_rel_diff(ss: &crate::StateSpace, k: &RationalFunction, grid: &[f64]) -> f64 {
    let kmax = grid.iter().map(|&w| k.eval_jw(w).norm()).fold(0.0, f64::max);
    grid.iter().map(|&w| (ss.eval_jw(w)[0] - k.eval_jw(w)).norm()).fold(0.0, f64::max) / kmax
}

#[test]
fn modal_realisation_reproduces_identified_kernels() {
    let omega = test_grid();
    let grid = log_grid(1e-3, 1e3, 300);
    for order in 2..=8 {
        for diagonal in [true, false] {
            let data =
                synth_noisy(&test_kernel(order, diagonal), 1.0e6, &omega, 0.01, order as u64);
            let mut o = RadiationOptions::default();
            o.fixed_order = Some(order);
            let m = identify(&data, 1.0e6, &o).unwrap();
            let ss = m.to_state_space();
            assert_eq!(ss.realization, Realization::Modal, "order {order}");
            assert_eq!((ss.n_states, ss.n_inputs, ss.n_outputs), (order, 1, 1));
            assert!(ss.is_stable());
            assert_eq!(ss.d, vec![0.0]);
            let d = max_rel_diff(&ss, &m.kernel, &grid);
            assert!(d < 1e-8, "order {order} diagonal {diagonal}: {d:e}");
            // Block diagonal with 1×1 and 2×2 blocks: at most one off-diagonal entry per row.
            for i in 0..order {
                let off = (0..order).filter(|&j| j != i && ss.a[i * order + j] != 0.0).count();
                assert!(off <= 1, "row {i} of A has {off} off-diagonal entries");
            }
        }
    }
}

#[test]
fn repeated_poles_fall_back_to_the_balanced_companion_form() {
    // K(s) = 2 s / (s + 0.5)² (s² + 0.4 s + 1): a double real pole, no modal form.
    let den = &Polynomial::new(vec![0.25, 1.0, 1.0]) * &Polynomial::new(vec![1.0, 0.4, 1.0]);
    let k = RationalFunction::new(Polynomial::new(vec![0.0, 2.0, 1.0]), den);
    let m = identify(&synth(&k, 0.0, &test_grid()), 0.0, &{
        let mut o = RadiationOptions::default();
        o.fixed_order = Some(4);
        o.refine = false;
        o
    })
    .unwrap();
    // The identified poles are split by rounding; force the exact double pole into the model.
    let mut m = m;
    m.kernel = k.clone();
    m.poles = k.den.roots().unwrap();
    m.poles[0] = Complex64::new(-0.5, 0.0);
    m.poles[1] = Complex64::new(-0.5, 0.0);
    let ss = m.to_state_space();
    assert_eq!(ss.realization, Realization::BalancedCompanion);
    assert!(ss.is_stable());
    let d = max_rel_diff(&ss, &k, &log_grid(1e-3, 1e3, 300));
    assert!(d < 1e-8, "{d:e}");
    // Impulse response by the matrix exponential against the analytic one: with
    // K = N/((s + a)² R), h(t) = e^{−at} [(N/R)'(−a) + t (N/R)(−a)] + Σ_pair rᵢ e^{pᵢt}.
    let t: Vec<f64> = (0..60).map(|i| 0.25 * i as f64).collect();
    let h = ss.impulse_response(&t, 0, 0);
    let (n, r) = (k.num.clone(), Polynomial::new(vec![1.0, 0.4, 1.0]));
    let a = Complex64::new(-0.5, 0.0);
    let g = n.eval_complex(a) / r.eval_complex(a);
    let dg = (n.derivative().eval_complex(a) * r.eval_complex(a)
        - n.eval_complex(a) * r.derivative().eval_complex(a))
        / (r.eval_complex(a) * r.eval_complex(a));
    let pair = r.roots().unwrap();
    let hmax = h.iter().map(|v| v.abs()).fold(0.0, f64::max);
    for (&ti, &hi) in t.iter().zip(&h) {
        let mut exact = (a * ti).exp() * (dg + g * ti);
        for &p in &pair {
            let other: Complex64 = pair.iter().filter(|&&q| q != p).map(|&q| p - q).product();
            exact += n.eval_complex(p) / ((p + 0.5) * (p + 0.5) * other) * (p * ti).exp();
        }
        assert!((hi - exact.re).abs() < 1e-9 * hmax, "t = {ti}: {hi} vs {}", exact.re);
    }
}

#[test]
fn impulse_response_of_the_modal_form_is_the_residue_sum() {
    let k = test_kernel(5, false);
    let m = identify(&synth(&k, 0.0, &test_grid()), 0.0, &RadiationOptions::default()).unwrap();
    let ss = m.to_state_space();
    let t: Vec<f64> = (0..200).map(|i| 0.1 * i as f64).collect();
    let h = ss.impulse_response(&t, 0, 0);
    // h(t) = Σ rᵢ e^{pᵢ t}, rᵢ = P(pᵢ)/Q'(pᵢ).
    let poles = m.kernel.den.roots().unwrap();
    let dq = m.kernel.den.derivative();
    let hmax = h.iter().map(|v| v.abs()).fold(0.0, f64::max);
    for (&ti, &hi) in t.iter().zip(&h) {
        let exact: Complex64 = poles
            .iter()
            .map(|&p| m.kernel.num.eval_complex(p) / dq.eval_complex(p) * (p * ti).exp())
            .sum();
        assert!((hi - exact.re).abs() < 1e-9 * hmax, "t = {ti}: {hi} vs {}", exact.re);
    }
    // K(0⁺) = leading numerator coefficient for a monic denominator of relative degree 1.
    assert!((h[0] - m.kernel.num.leading()).abs() < 1e-9 * hmax);
}

proptest::proptest! {
    #![proptest_config(proptest::prelude::ProptestConfig { cases: 32, max_global_rejects: 8192, ..proptest::prelude::ProptestConfig::default() })]

    /// Random stable kernels: WA at the true order recovers the coefficients, and the modal
    /// realisation reproduces the identified kernel on a wide grid.
    #[test]
    fn random_kernels_are_recovered_and_realised(
        n_pairs in 1usize..=3,
        real in proptest::bool::ANY,
        w in proptest::collection::vec(0.2f64..2.5, 4),
        zeta in proptest::collection::vec(0.1f64..0.8, 4),
        z in proptest::collection::vec(0.1f64..3.0, 6),
        gain in 1.0e5f64..1.0e7,
    ) {
        let mut specs: Vec<fdi_testkit::PoleSpec> =
            (0..n_pairs).map(|k| fdi_testkit::PoleSpec { omega_n: w[k] * (1.0 + 0.5 * k as f64), zeta: zeta[k] }).collect();
        if real {
            specs.push(fdi_testkit::PoleSpec { omega_n: w[3], zeta: 1.0 });
        }
        let order = 2 * n_pairs + usize::from(real);
        // Zeros closer than 15 % of each other make the coefficients ill-conditioned (a double
        // zero moves by √ε under rounding of the data): no fit can recover them to 1e-6.
        let zs = &z[..order - 2];
        proptest::prop_assume!(zs.iter().enumerate().all(|(a, za)| zs[a + 1..]
            .iter()
            .all(|zb| (za - zb).abs() > 0.15 * za.max(*zb))));
        let truth = fdi_testkit::kernel(gain, zs, &specs);
        let omega = test_grid();
        let data = synth(&truth, 1.0e6, &omega);
        let mut o = RadiationOptions::default();
        o.fixed_order = Some(order);
        let m = identify(&data, 1.0e6, &o).unwrap();
        let w0 = (omega[0] * omega[omega.len() - 1]).sqrt();
        let err = super::kernel_error(&m.kernel, &truth, w0);
        proptest::prop_assert!(err <= 1e-6, "order {order}: coefficient error {err:e}");
        let ss = m.to_state_space();
        proptest::prop_assert!(ss.is_stable());
        let d = max_rel_diff(&ss, &m.kernel, &log_grid(1e-3, 1e3, 200));
        proptest::prop_assert!(d < 1e-8, "order {order}: realisation error {d:e} ({:?})", ss.realization);
    }
}

#[test]
fn block_evaluation_agrees_with_the_lu_solve() {
    // Modal realisations are evaluated block by block in closed form; the LU solve of
    // (jωI − A) X = B is the reference, for single couplings and for an assembled MIMO system.
    let omega = test_grid();
    let grid = log_grid(1e-3, 1e3, 120);
    let mut models = Vec::new();
    for (order, diagonal) in [(2, true), (5, false), (8, true)] {
        let data = synth_noisy(&test_kernel(order, diagonal), 1.0e6, &omega, 0.01, order as u64);
        let mut o = RadiationOptions::default();
        o.fixed_order = Some(order);
        models.push(identify(&data, 1.0e6, &o).unwrap());
    }
    for m in &models {
        let ss = m.to_state_space();
        for &w in &grid {
            let (fast, lu) = (ss.eval_jw(w)[0], ss.eval_lu(w)[0]);
            assert!((fast - lu).norm() <= 1e-10 * lu.norm(), "ω = {w}: {fast} vs {lu}");
        }
    }
    // Two DOFs: 1-1, 2-1 and 2-2 in one block-diagonal system.
    let mut matrix = crate::MatrixModel {
        n_dofs: 2,
        couplings: Vec::new(),
        zero_couplings: Vec::new(),
        skipped: Vec::new(),
        failures: Vec::new(),
    };
    for (m, (i, k)) in models.iter().zip([(0, 0), (1, 0), (1, 1)]) {
        matrix.couplings.push(crate::CouplingModel { i, k, model: m.clone() });
    }
    let mimo = matrix.to_state_space().system;
    assert_eq!(mimo.realization, Realization::Assembled);
    let response = mimo.frequency_response(&grid);
    for (&w, fast) in grid.iter().zip(&response) {
        let lu = mimo.eval_lu(w);
        let scale = lu.iter().fold(0.0f64, |s, v| s.max(v.norm()));
        for (f, l) in fast.iter().zip(&lu) {
            assert!((f - l).norm() <= 1e-10 * scale, "ω = {w}: {f} vs {l}");
        }
    }
}
