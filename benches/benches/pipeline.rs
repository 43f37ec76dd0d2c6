//! Benchmark of the whole pipeline with `fdi fit`'s defaults (cleaning, admissible poles,
//! passivity enforcement, verdicts) on the dirty two-body wave-energy fixture: 12 DOFs,
//! 123 frequencies, no A∞ (estimated for every coupling), negative damping in ten diagonals.
//! The order search's stall rule is what keeps this bounded.

use std::hint::black_box;
use std::path::Path;

use criterion::{Criterion, criterion_group, criterion_main};
use fdi_io::config::FitConfig;
use fdi_radiation::pipeline;

fn bench_two_body(c: &mut Criterion) {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../tests/data/dirty/two_body_wec.nc");
    let db = fdi_io::capytaine::read(&path).expect("the fixture reads");
    let data = db.to_matrix_data().expect("radiation data");
    let mut plan = FitConfig::default().to_plan(db.n_dofs()).expect("the default plan");
    let mut group = c.benchmark_group("pipeline/run/two-body-wec/12-dofs/n_freqs=123");
    group.sample_size(10);
    plan.parallel = false;
    group.bench_function("single-thread", |bch| {
        bch.iter(|| pipeline::run(black_box(&data), Some(&db.has_data), black_box(&plan)))
    });
    plan.parallel = true;
    group.bench_function("rayon", |bch| {
        bch.iter(|| pipeline::run(black_box(&data), Some(&db.has_data), black_box(&plan)))
    });
    group.finish();
}

criterion_group!(benches, bench_two_body);
criterion_main!(benches);
