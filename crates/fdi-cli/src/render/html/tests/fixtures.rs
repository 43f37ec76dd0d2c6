//! Synthetic report data: couplings whose data and model come from the same known kernel, and
//! couplings with degenerate data (zeros, NaN, a single point, mismatched lengths, nothing).

use super::super::{CouplingReport, CouplingUnits, ReportData, StepLimitsReport};

/// A second-order kernel term K(s) = c s / (s² + 2ζω₀ s + ω₀²).
#[derive(Clone, Copy)]
struct Term {
    c: f64,
    zeta: f64,
    w0: f64,
}

impl Term {
    /// K(jω) as (re, im).
    fn k(&self, w: f64) -> (f64, f64) {
        // c jω / (ω₀² − ω² + j 2ζω₀ω)
        let (dr, di) = (self.w0 * self.w0 - w * w, 2.0 * self.zeta * self.w0 * w);
        let (nr, ni) = (0.0, self.c * w);
        let d2 = dr * dr + di * di;
        ((nr * dr + ni * di) / d2, (ni * dr - nr * di) / d2)
    }

    /// Impulse response c e^{−σt} (cos ω_d t − (σ/ω_d) sin ω_d t).
    fn impulse(&self, t: f64) -> f64 {
        let sigma = self.zeta * self.w0;
        let wd = self.w0 * (1.0 - self.zeta * self.zeta).sqrt();
        self.c * (-sigma * t).exp() * ((wd * t).cos() - sigma / wd * (wd * t).sin())
    }

    fn poles(&self) -> [(f64, f64); 2] {
        let sigma = self.zeta * self.w0;
        let wd = self.w0 * (1.0 - self.zeta * self.zeta).sqrt();
        [(-sigma, wd), (-sigma, -wd)]
    }
}

/// `n` frequencies from `lo` to `hi`, evenly spaced in log ω.
fn log_grid(lo: f64, hi: f64, n: usize) -> Vec<f64> {
    (0..n).map(|k| lo * (hi / lo).powf(k as f64 / (n - 1) as f64)).collect()
}

/// A coupling whose data and model come from the same kernel, with `n_drop` spikes removed.
pub(super) fn synthetic_coupling(i: usize, k: usize, scale: f64, n_drop: usize) -> CouplingReport {
    let terms =
        [Term { c: 2.0 * scale, zeta: 0.4, w0: 0.8 }, Term { c: 0.6 * scale, zeta: 0.25, w0: 1.9 }];
    let kernel =
        |w: f64| terms.iter().map(|t| t.k(w)).fold((0.0, 0.0), |a, b| (a.0 + b.0, a.1 + b.1));
    let a_inf = 3.5 * scale;
    let all_w: Vec<f64> = (0..60).map(|l| 0.2 + 0.05 * l as f64).collect();
    let drop_idx: Vec<usize> = (0..n_drop).map(|d| 50 + 3 * d).collect();
    let mut c = CouplingReport {
        i,
        k,
        order: 4,
        method: "sk".to_owned(),
        a_inf,
        a_inf_estimated: i != k,
        r2_a: 0.9987,
        r2_b: 0.9931,
        stable: true,
        passive: if i == k { Some(true) } else { None },
        units: CouplingUnits::of(i, k, 6),
        ..CouplingReport::default()
    };
    for (l, &w) in all_w.iter().enumerate() {
        let kk = kernel(w);
        let (a, b) = (a_inf + kk.1 / w, kk.0);
        if drop_idx.contains(&l) {
            c.dropped.push((
                w,
                a + 4.0 * scale,
                b * 3.0,
                "isolated spike against its neighbours".to_owned(),
            ));
        } else {
            c.omega.push(w);
            c.added_mass.push(a);
            c.damping.push(b);
            c.k_data.push(kk);
        }
    }
    c.model_omega = log_grid(0.02, 30.0, 200);
    for &w in &c.model_omega {
        let kk = kernel(w);
        c.k_hat.push(kk);
        c.a_hat.push(a_inf + kk.1 / w);
        c.b_hat.push(kk.0);
    }
    c.order_scan = vec![
        (2, 0.62, 0.71, true, Some(true)),
        (3, 0.93, 0.95, true, Some(false)),
        (4, 0.9987, 0.9931, true, Some(true)),
    ];
    c.time = (0..200).map(|l| 0.1 * l as f64).collect();
    // K(t) from the damping by (9), trapezoidal rule on the data grid.
    c.k_t_data = c
        .time
        .iter()
        .map(|&t| {
            let f: Vec<f64> =
                c.omega.iter().zip(&c.damping).map(|(w, b)| b * (w * t).cos()).collect();
            let integral: f64 = c
                .omega
                .windows(2)
                .zip(f.windows(2))
                .map(|(w, f)| 0.5 * (w[1] - w[0]) * (f[0] + f[1]))
                .sum();
            2.0 / std::f64::consts::PI * integral
        })
        .collect();
    c.k_t_model = c.time.iter().map(|&t| terms.iter().map(|term| term.impulse(t)).sum()).collect();
    let num: f64 = c.k_t_model.iter().zip(&c.k_t_data).map(|(m, d)| (m - d).powi(2)).sum();
    let den: f64 = c.k_t_data.iter().map(|d| d * d).sum();
    c.k_t_rel_diff = (num / den).sqrt();
    c.poles = terms.iter().flat_map(|t| t.poles()).collect();
    if i != k {
        c.negative_bands = vec![(1.2, 2.4), (15.0, f64::INFINITY)];
    }
    c
}

pub(super) fn synthetic_report() -> ReportData {
    ReportData {
        title: "fdi report: synthetic <vessel> & co".to_owned(),
        source: "demo.1 (wamit), sha256 0123abcd".to_owned(),
        options_summary: vec![
            ("method".to_owned(), "sk".to_owned()),
            ("order rule".to_owned(), "both, R\u{b2} \u{2265} 0.99".to_owned()),
        ],
        r2_threshold: 0.99,
        couplings: vec![
            synthetic_coupling(3, 3, 1e7, 2),
            synthetic_coupling(3, 5, -4e7, 0),
            synthetic_coupling(5, 5, 2e9, 1),
        ],
        mimo_min_eig: Some(
            log_grid(0.02, 30.0, 50).into_iter().map(|w| (w, 1e6 * (w - 0.05))).collect(),
        ),
        mimo_verdict: Some((
            false,
            "exact test: a negative eigenvalue over 0..0.05 rad/s".to_owned(),
        )),
        notes: vec!["A\u{221e} taken from the file".to_owned()],
        step_limits: Some(StepLimitsReport {
            n_states: 6,
            forward_euler: 0.0451,
            rk4: 0.267,
            abm4: 0.123,
            limiting_pole: (-0.1, 3.0),
            limiting_couplings: "3-3".to_owned(),
        }),
    }
}

/// Couplings with all-zero, NaN/infinite, single-point, mismatched and empty data.
pub(super) fn degenerate_report() -> ReportData {
    let mut zeros = CouplingReport { i: 1, k: 1, ..CouplingReport::default() };
    zeros.omega = vec![0.0, 0.0, 0.0];
    zeros.added_mass = vec![0.0; 3];
    zeros.damping = vec![0.0; 3];
    zeros.k_data = vec![(0.0, 0.0); 3];
    zeros.model_omega = vec![0.0; 3];
    zeros.a_hat = vec![0.0; 3];
    zeros.b_hat = vec![0.0; 3];
    zeros.k_hat = vec![(0.0, 0.0); 3];
    zeros.order_scan = vec![(2, f64::NAN, -1e30, false, None)];
    zeros.time = vec![0.0; 3];
    zeros.k_t_data = vec![0.0; 3];
    zeros.k_t_model = vec![0.0; 3];
    zeros.k_t_rel_diff = f64::NAN;

    let mut nan = synthetic_coupling(2, 2, 1.0, 1);
    nan.damping[3] = f64::NAN;
    nan.added_mass[4] = f64::INFINITY;
    nan.k_data[5] = (f64::NAN, 1.0);
    nan.a_hat[7] = f64::NAN;
    nan.k_hat[9] = (-1.0, f64::NEG_INFINITY);
    nan.b_hat.iter_mut().for_each(|b| *b = -*b); // negative damping: fine on a linear axis
    nan.a_inf = f64::NAN;
    nan.r2_a = f64::NAN;
    nan.poles = vec![(0.0, 0.0), (f64::NAN, 1.0)];

    let mut single = synthetic_coupling(4, 4, 1.0, 0);
    for v in
        [&mut single.omega, &mut single.added_mass, &mut single.damping, &mut single.model_omega]
    {
        v.truncate(1);
    }
    single.k_data.truncate(1);
    single.k_hat.truncate(1);
    single.a_hat.truncate(1);
    single.b_hat.truncate(1);
    single.time.truncate(1);
    single.k_t_data.truncate(1);
    single.k_t_model.truncate(1);
    single.order_scan.truncate(1);

    let mut mismatched = synthetic_coupling(6, 6, 1.0, 0);
    mismatched.added_mass.truncate(5);
    mismatched.k_hat.clear();

    let empty = CouplingReport::default();

    ReportData {
        couplings: vec![zeros, nan, single, mismatched, empty],
        mimo_min_eig: Some(vec![(f64::NAN, f64::NAN)]),
        mimo_verdict: None,
        r2_threshold: f64::NAN,
        ..ReportData::default()
    }
}
