//! Benchmarks of the radiation layer: a whole 6-DOF vessel (the 18 nonzero couplings of a
//! ship-shaped body, 58 frequencies from 0.04 to 6 rad/s, automatic order search up to 20,
//! Sanathanan–Koerner with 20 iterations), single-threaded and across couplings with rayon;
//! one coupling's search and the verdict's impulse-response check of its model.
//!
//! The data come from known kernels of orders 2 to 6 with 0.5 % seeded noise, so the order
//! search has to work as on real data.

use std::hint::black_box;

use criterion::{Criterion, criterion_group, criterion_main};
use fdi_radiation::time::{Tail, compare_impulse, default_time_grid};
use fdi_radiation::{MatrixData, MatrixOptions, identify, identify_matrix};
use fdi_testkit::{PoleSpec, Rng, kernel, log_grid};

/// The 18 couplings that carry data for a port–starboard symmetric ship (zero-based DOFs).
const COUPLINGS: [(usize, usize); 18] = [
    (0, 0),
    (1, 1),
    (2, 2),
    (3, 3),
    (4, 4),
    (5, 5),
    (0, 2),
    (2, 0),
    (0, 4),
    (4, 0),
    (2, 4),
    (4, 2),
    (1, 3),
    (3, 1),
    (1, 5),
    (5, 1),
    (3, 5),
    (5, 3),
];

fn vessel() -> MatrixData {
    let omega = log_grid(0.04, 6.0, 58);
    let (n, nf) = (6, omega.len());
    let mut a = vec![0.0; n * n * nf];
    let mut b = vec![0.0; n * n * nf];
    let mut a_inf = vec![0.0; n * n];
    let mut rng = Rng::new(2009);
    for (idx, &(i, k)) in COUPLINGS.iter().enumerate() {
        // Orders 2..=6 and resonances between 0.3 and 1.5 rad/s, varying by coupling.
        let order = 2 + idx % 5;
        let mut specs = Vec::new();
        let mut poles = 0;
        let mut w = 0.3 + 0.05 * idx as f64;
        while poles < order {
            if order - poles >= 2 {
                specs.push(PoleSpec { omega_n: w, zeta: 0.3 + 0.02 * idx as f64 });
                poles += 2;
            } else {
                specs.push(PoleSpec { omega_n: 0.8 * w, zeta: 1.0 });
                poles += 1;
            }
            w *= 1.9;
        }
        let zeros: Vec<f64> = (0..order - 2).map(|z| 0.25 + 0.6 * z as f64).collect();
        let gain = if i == k { 1.0e7 } else { -2.0e6 };
        let kern = kernel(gain, &zeros, &specs);
        let ainf = if i == k { 5.0e7 } else { -1.0e7 };
        a_inf[i * n + k] = ainf;
        for (l, &wl) in omega.iter().enumerate() {
            let v = kern.eval_jw(wl);
            let noise = |rng: &mut Rng| 1.0 + 0.005 * rng.normal();
            a[(i * n + k) * nf + l] = ainf + v.im / wl * noise(&mut rng);
            b[(i * n + k) * nf + l] = v.re * noise(&mut rng);
        }
    }
    MatrixData::new(n, omega, a, b, Some(a_inf)).expect("valid synthetic data")
}

fn bench_vessel(c: &mut Criterion) {
    let data = vessel();
    let mut sequential = MatrixOptions::default();
    sequential.parallel = false;
    let parallel = MatrixOptions::default();
    let mut group = c.benchmark_group("radiation/identify_matrix/vessel-18-couplings/n_freqs=58");
    group.sample_size(20);
    group.bench_function("single-thread", |bch| {
        bch.iter(|| identify_matrix(black_box(&data), black_box(&sequential)).expect("identify"))
    });
    group.bench_function("rayon", |bch| {
        bch.iter(|| identify_matrix(black_box(&data), black_box(&parallel)).expect("identify"))
    });
    group.finish();

    // One coupling at a time, to see the cost of a single automatic search.
    let heave = data.coupling(2, 2);
    let options = fdi_radiation::RadiationOptions::default();
    let a_inf = data.a_inf(2, 2).expect("given");
    c.bench_function("radiation/identify/heave-heave/auto", |bch| {
        bch.iter(|| identify(black_box(&heave), a_inf, black_box(&options)).expect("identify"))
    });

    // The verdict's impulse-response check of that model: the cosine transform of the damping
    // continued by the model, against the model's impulse response, on 128 times.
    let model = identify(&heave, a_inf, &options).expect("identify");
    let t: Vec<f64> = default_time_grid(&model).into_iter().step_by(4).collect();
    c.bench_function("radiation/compare_impulse/heave-heave/n_t=128", |bch| {
        bch.iter(|| {
            compare_impulse(black_box(&heave), black_box(&model), &t, Tail::Model(&model.kernel))
        })
    });
}

criterion_group!(benches, bench_vessel);
criterion_main!(benches);
