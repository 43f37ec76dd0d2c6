//! Benchmarks of the fitter: SK fits of orders 4, 8 and 12 on 100 frequencies, against one
//! least-squares solve of the same size by fdi's own QR (`fdi_fit::lstsq`) and by faer's.
//!
//! Before the criterion runs, each fit's least-squares solves are counted by size
//! (`lstsq::take_solve_counts`) and the ratio "fit time / Σ solves × one fdi solve of that size"
//! is printed to standard error: 1 would mean the fit costs nothing but its solves.

use std::hint::black_box;
use std::time::{Duration, Instant};

use criterion::{Criterion, criterion_group, criterion_main};
use faer::Mat;
use faer::linalg::solvers::SolveLstsq;
use fdi_fit::{FitOptions, FrequencyResponse, Polynomial, lstsq};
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

/// A well-conditioned `rows × cols` system (pseudo-random entries), column-major.
fn system(rows: usize, cols: usize) -> (Vec<f64>, Vec<f64>) {
    let mut state = 0x2545_f491_4f6c_dd1d_u64;
    let mut next = move || {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        (state >> 11) as f64 / (1u64 << 53) as f64 - 0.5
    };
    let a = (0..rows * cols).map(|_| next()).collect();
    let b = (0..rows).map(|_| next()).collect();
    (a, b)
}

/// One solve by fdi's QR in a reused workspace, as the fitter does it (copying the system in).
fn fdi_solve(ws: &mut lstsq::Workspace, a: &[f64], b: &[f64]) -> f64 {
    let (m, r) = ws.system(b.len(), a.len() / b.len());
    m.copy_from_slice(a);
    r.copy_from_slice(b);
    ws.solve().expect("solve");
    ws.x()[0]
}

/// Seconds per call of `f`: the least mean over 7 batches of about 20 ms each (robust to load).
fn seconds_per_call(mut f: impl FnMut()) -> f64 {
    let start = Instant::now();
    let mut calls = 0u32;
    while start.elapsed() < Duration::from_millis(20) {
        f();
        calls += 1;
    }
    let calls = calls.max(1);
    (0..7)
        .map(|_| {
            let t = Instant::now();
            for _ in 0..calls {
                f();
            }
            t.elapsed().as_secs_f64() / f64::from(calls)
        })
        .fold(f64::INFINITY, f64::min)
}

/// Prints, per order, the solves of one fit and the ratio of the fit's time to theirs.
// The ratio is the benchmark's report, beside criterion's own output on standard error.
#[allow(clippy::print_stderr)]
fn solve_ratio() {
    for n in [4usize, 8, 12] {
        let d = data(n);
        let options = FitOptions::new(n - 1, n);
        lstsq::take_solve_counts();
        fdi_fit::fit(&d, &options).expect("fit");
        let counts = lstsq::take_solve_counts();
        let fit = seconds_per_call(|| {
            black_box(fdi_fit::fit(black_box(&d), black_box(&options)).expect("fit"));
        });
        lstsq::take_solve_counts();
        let mut ws = lstsq::Workspace::new();
        let mut solves = 0.0;
        let mut sizes = Vec::new();
        for &(rows, cols, count) in &counts {
            let (a, b) = system(rows, cols);
            let one = seconds_per_call(|| {
                black_box(fdi_solve(&mut ws, black_box(&a), black_box(&b)));
            });
            solves += count as f64 * one;
            sizes.push(format!("{count} × {rows}×{cols} ({:.2} µs)", one * 1e6));
        }
        eprintln!(
            "fit/sk/deg={}-{n}/n=100: {:.1} µs; solves {}: {:.1} µs; fit / solves = {:.2}",
            n - 1,
            fit * 1e6,
            sizes.join(", "),
            solves * 1e6,
            fit / solves
        );
    }
}

fn bench_fit(c: &mut Criterion) {
    solve_ratio();
    for n in [4usize, 8, 12] {
        let d = data(n);
        let options = FitOptions::new(n - 1, n);
        c.bench_function(&format!("fit/sk/deg={}-{n}/n=100", n - 1), |b| {
            b.iter(|| fdi_fit::fit(black_box(&d), black_box(&options)).expect("fit"))
        });
        // The size of one relaxed SK iteration: 201 real rows, 2n + 1 columns.
        let (rows, cols) = (201, 2 * n + 1);
        let (a, rhs) = system(rows, cols);
        let mut ws = lstsq::Workspace::new();
        c.bench_function(&format!("fit/fdi-qr-lstsq/rows={rows}/cols={cols}"), |b| {
            b.iter(|| fdi_solve(&mut ws, black_box(&a), black_box(&rhs)))
        });
        let a = Mat::<f64>::from_fn(rows, cols, |i, j| a[j * rows + i]);
        let rhs = Mat::<f64>::from_fn(rows, 1, |i, _| rhs[i]);
        c.bench_function(&format!("fit/faer-qr-lstsq/rows={rows}/cols={cols}"), |b| {
            b.iter(|| black_box(&a).qr().solve_lstsq(black_box(&rhs)))
        });
    }
}

criterion_group!(benches, bench_fit);
criterion_main!(benches);
