//! Snapshot of the full result on the heave–pitch couplings 3-3, 3-5, 5-3, 5-5 of a vessel
//! generated here from known kernels (to be switched to the project's demo data).

use std::fmt::Write;

use fdi_testkit::{PoleSpec, kernel, log_grid};

use super::synth_noisy;
use crate::passivity::check_passivity;
use crate::{
    Complex64, MatrixData, MatrixModel, MatrixOptions, Polynomial, RadiationModel,
    RationalFunction, identify_matrix,
};

/// `Σ cᵢ s/(s² + 2ζᵢωᵢ s + ωᵢ²)`: positive real whenever every `cᵢ > 0`.
fn passive_kernel(sections: &[(f64, f64, f64)]) -> RationalFunction {
    let mut k = RationalFunction::new(Polynomial::zero(), Polynomial::constant(1.0));
    for &(c, wn, zeta) in sections {
        let den = Polynomial::new(vec![wn * wn, 2.0 * zeta * wn, 1.0]);
        k = RationalFunction::new(
            &(&k.num * &den) + &(&Polynomial::new(vec![0.0, c]) * &k.den),
            &k.den * &den,
        );
    }
    k
}

/// Heave–pitch of an FPSO-sized vessel: passive K33 and K55 of order 4, K35 = K53 of order 5,
/// 1 % noise.
fn demo() -> MatrixData {
    let omega = log_grid(0.04, 6.0, 58);
    let k33 = passive_kernel(&[(1.4e7, 0.45, 0.45), (0.9e7, 1.2, 0.6)]);
    let k55 = passive_kernel(&[(3.0e10, 0.55, 0.4), (2.5e10, 1.4, 0.55)]);
    assert!(
        check_passivity(&k33, &omega).unwrap().passive
            && check_passivity(&k55, &omega).unwrap().passive
    );
    let k35 = kernel(
        -4.0e8,
        &[-0.3, 0.5, 1.5],
        &[
            PoleSpec { omega_n: 0.5, zeta: 0.4 },
            PoleSpec { omega_n: 0.25, zeta: 1.0 },
            PoleSpec { omega_n: 1.3, zeta: 0.5 },
        ],
    );
    let n = 6;
    let nf = omega.len();
    let mut a = vec![0.0; n * n * nf];
    let mut b = vec![0.0; n * n * nf];
    let mut a_inf = vec![0.0; n * n];
    for (seed, (i, k, kern, ainf)) in
        [(2, 2, &k33, 1.73e8), (2, 4, &k35, -3.57e7), (4, 2, &k35, -3.57e7), (4, 4, &k55, 3.92e11)]
            .into_iter()
            .enumerate()
    {
        let d = synth_noisy(kern, ainf, &omega, 0.01, 1000 + seed as u64);
        a_inf[i * n + k] = ainf;
        a[(i * n + k) * nf..(i * n + k + 1) * nf].copy_from_slice(d.added_mass());
        b[(i * n + k) * nf..(i * n + k + 1) * nf].copy_from_slice(d.damping());
    }
    MatrixData::new(n, omega, a, b, Some(a_inf)).unwrap()
}

fn pole(p: &Complex64) -> String {
    if p.im == 0.0 { format!("{:.3e}", p.re) } else { format!("{:.3e}{:+.3e}j", p.re, p.im) }
}

fn summary(m: &MatrixModel) -> String {
    let mut s = String::new();
    for c in &m.couplings {
        let r: &RadiationModel = &c.model;
        let passive = match &r.passivity {
            None => "not checked".to_string(),
            Some(p) if p.passive => "passive".to_string(),
            Some(p) => format!(
                "not passive, bands {:?}",
                p.negative_bands.iter().map(|(a, b)| format!("{a:.4}-{b:.4}")).collect::<Vec<_>>()
            ),
        };
        writeln!(
            s,
            "{}-{}: order {} ({:?}), R2_A {:.4}, R2_B {:.4}, stable {}, {passive}, A_inf {:.4e} ({})",
            c.i + 1,
            c.k + 1,
            r.order,
            r.selection,
            r.r2_a,
            r.r2_b,
            r.stable,
            r.a_inf,
            if r.a_inf_estimated { "estimated" } else { "given" }
        )
        .unwrap();
        let mut poles: Vec<&Complex64> = r.poles.iter().filter(|p| p.im >= 0.0).collect();
        poles.sort_by(|a, b| a.norm().total_cmp(&b.norm()));
        writeln!(s, "  poles: {}", poles.iter().map(|p| pole(p)).collect::<Vec<_>>().join(", "))
            .unwrap();
        for e in &r.order_scan {
            writeln!(
                s,
                "  n={:2}: R2_A {:.4} R2_B {:.4} stable {} passive {:?}",
                e.order, e.r2_a, e.r2_b, e.stable, e.passive
            )
            .unwrap();
        }
    }
    s
}

#[test]
fn heave_pitch_couplings_of_the_generated_vessel() {
    let data = demo();
    let m = identify_matrix(&data, &MatrixOptions::default()).unwrap();
    assert_eq!(m.couplings.len(), 4);
    insta::assert_snapshot!("heave_pitch_wa", summary(&m));
    let mut o = MatrixOptions::default();
    o.estimate_a_inf = true;
    let na = identify_matrix(&data, &o).unwrap();
    insta::assert_snapshot!("heave_pitch_na", summary(&na));
}
