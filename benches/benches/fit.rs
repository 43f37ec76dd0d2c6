//! Benchmarks of the fitter: SK fits of orders 4, 8 and 12 on 100 frequencies, against one raw
//! faer QR least-squares solve of the same size (the fitter's overhead shows as the ratio).

use std::hint::black_box;

use criterion::{Criterion, criterion_group, criterion_main};
use faer::Mat;
use faer::linalg::solvers::SolveLstsq;
use fdi_fit::{FitOptions, FrequencyResponse, Polynomial};
use fdi_testkit::{PoleSpec, log_grid, rational, sample};

/// A stable order-`n` response with resonances spread over the band.
fn data(n: usize) -> FrequencyResponse {
    let specs: Vec<PoleSpec> = (0..n / 2)
        .map(|k| PoleSpec { omega_n: 0.2 * 3f64.powf(k as f64 * 0.8), zeta: 0.15 })
        .collect();
    let h = rational(Polynomial::new(vec![0.0, 1.0]), &specs);
    let omega = log_grid(0.05, 50.0, 100);
    FrequencyResponse::new(omega.clone(), sample(&h, &omega)).expect("valid grid")
}

fn bench_fit(c: &mut Criterion) {
    for n in [4usize, 8, 12] {
        let d = data(n);
        let options = FitOptions::new(n - 1, n);
        c.bench_function(&format!("fit/sk/deg={}-{n}/n=100", n - 1), |b| {
            b.iter(|| fdi_fit::fit(black_box(&d), black_box(&options)).expect("fit"))
        });
        // The same least-squares size as one SK iteration: 200 real rows, 2n columns.
        let a =
            Mat::<f64>::from_fn(200, 2 * n, |i, j| ((i * 7 + j * 13) % 17) as f64 + 0.1 * j as f64);
        let rhs = Mat::<f64>::from_fn(200, 1, |i, _| i as f64);
        c.bench_function(&format!("fit/faer-qr-lstsq/rows=200/cols={}", 2 * n), |b| {
            b.iter(|| black_box(&a).qr().solve_lstsq(black_box(&rhs)))
        });
    }
}

criterion_group!(benches, bench_fit);
criterion_main!(benches);
