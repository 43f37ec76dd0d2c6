//! Benchmarks live in `benches/*.rs` (criterion, `harness = false`); this library is empty on purpose.
