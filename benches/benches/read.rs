//! Benchmarks of the readers through [`fdi_io::read`], on the project's own fixtures: WAMIT
//! `twobody.1` with its `.out` beside it, and Capytaine NetCDF files (classic and NetCDF-4).
//!
//! `FDI_BENCH_READ=path[:path...]` adds inputs of your own (e.g. a large WAMIT run) to the set.

use std::hint::black_box;
use std::path::{Path, PathBuf};

use criterion::{Criterion, criterion_group, criterion_main};
use fdi_io::ReadOptions;

/// The fixtures read, relative to the workspace root.
const FIXTURES: &[&str] = &[
    "crates/fdi-io/tests/data/wamit/twobody.1",
    "crates/fdi-io/tests/data/capytaine/sphere_nc3.nc",
    "crates/fdi-io/tests/data/capytaine/sphere_nc4.nc",
    "crates/fdi-io/tests/data/capytaine/two_bodies.nc",
];

fn inputs() -> Vec<PathBuf> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
    let mut paths: Vec<PathBuf> = FIXTURES.iter().map(|f| root.join(f)).collect();
    if let Some(extra) = std::env::var_os("FDI_BENCH_READ") {
        paths.extend(std::env::split_paths(&extra));
    }
    paths
}

fn bench_read(c: &mut Criterion) {
    let options = ReadOptions::default();
    for path in inputs() {
        let name = path
            .file_name()
            .map_or_else(|| path.display().to_string(), |n| n.to_string_lossy().into_owned());
        // A fixture that does not read is a broken bench, not a number.
        fdi_io::read(&path, &options).expect("the fixture reads");
        c.bench_function(&format!("read/{name}"), |b| {
            b.iter(|| fdi_io::read(black_box(&path), black_box(&options)).expect("read"))
        });
    }
}

criterion_group!(benches, bench_read);
criterion_main!(benches);
