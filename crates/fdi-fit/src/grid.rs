//! Frequency grids: logarithmically spaced points, the one helper behind every scan and check
//! over a frequency band in fdi (passivity scans, reproduction errors, impulse-response tails).

/// `n` points logarithmically spaced from `lo` to `hi`: `exp(ln lo + (ln hi − ln lo) k/(n − 1))`
/// for `k = 0 .. n`.
///
/// The points are computed exactly by that formula (not by repeated multiplication), so the
/// same arguments always give the same bits; the ends are `exp(ln lo)` and `exp(ln hi)`, equal
/// to `lo` and `hi` to within an ulp or so.
///
/// Edge cases, none of which panics:
/// - `n = 0` gives an empty vector;
/// - `n = 1` gives `[lo]` (as `exp(ln lo)`);
/// - `lo = hi` gives `n` copies of that value; `lo > hi` gives the same points as
///   `log_grid(hi, lo, n)` in descending order (up to rounding);
/// - `lo` and `hi` must be positive and finite for the points to be: `lo = 0` or a negative bound
///   gives zeros or NaN, an infinite bound infinities or NaN.
///
/// ```
/// let w = fdi_fit::log_grid(0.1, 10.0, 3);
/// assert_eq!(w.len(), 3);
/// assert!((w[0] - 0.1).abs() < 1e-15 && (w[1] - 1.0).abs() < 1e-15 && (w[2] - 10.0).abs() < 1e-14);
/// assert!(fdi_fit::log_grid(1.0, 2.0, 0).is_empty());
/// ```
pub fn log_grid(lo: f64, hi: f64, n: usize) -> Vec<f64> {
    let (a, b) = (lo.ln(), hi.ln());
    (0..n).map(|k| (a + (b - a) * k as f64 / (n.max(2) - 1) as f64).exp()).collect()
}

#[cfg(test)]
mod tests {
    // Bit-for-bit comparisons are the point here.
    #![allow(clippy::float_cmp)]

    use super::log_grid;

    /// The helper fdi-radiation had in `passivity.rs` (`log_points`), verbatim.
    fn old_log_points(lo: f64, hi: f64, n: usize) -> Vec<f64> {
        let (a, b) = (lo.ln(), hi.ln());
        (0..n).map(|k| (a + (b - a) * k as f64 / (n.max(2) - 1) as f64).exp()).collect()
    }

    /// The one of `fdi fit` (`commands/fit.rs`), verbatim: the same for `n >= 2`.
    fn old_cli_log_grid(lo: f64, hi: f64, n: usize) -> Vec<f64> {
        let (a, b) = (lo.ln(), hi.ln());
        (0..n).map(|k| (a + (b - a) * k as f64 / (n - 1) as f64).exp()).collect()
    }

    fn bits(v: &[f64]) -> Vec<u64> {
        v.iter().map(|x| x.to_bits()).collect()
    }

    #[test]
    fn identical_bits_to_the_helpers_it_replaces() {
        let bounds = [(1e-3, 1e3), (0.0123, 45.6), (2.9e-7, 3.1e5), (0.5, 0.5000001), (7.0, 0.2)];
        for (lo, hi) in bounds {
            for n in [0, 1, 2, 3, 200, 240, 257, 400] {
                let got = bits(&log_grid(lo, hi, n));
                assert_eq!(got, bits(&old_log_points(lo, hi, n)), "{lo} {hi} {n}");
                if n >= 2 {
                    assert_eq!(got, bits(&old_cli_log_grid(lo, hi, n)), "{lo} {hi} {n}");
                }
            }
        }
        // fdi-testkit's copy (kept as a test utility) agrees where it is defined.
        for (lo, hi) in [(1e-3, 1e3), (0.0123, 45.6)] {
            for n in [2, 40, 300] {
                assert_eq!(bits(&log_grid(lo, hi, n)), bits(&fdi_testkit::log_grid(lo, hi, n)));
            }
        }
    }

    #[test]
    fn edge_cases() {
        assert!(log_grid(1.0, 10.0, 0).is_empty());
        assert_eq!(log_grid(0.3, 10.0, 1), [0.3f64.ln().exp()]);
        let w = log_grid(0.3, 10.0, 2);
        assert!((w[0] - 0.3).abs() <= f64::EPSILON * 0.3 && (w[1] - 10.0).abs() <= 1e-14);
        assert!(log_grid(2.5, 2.5, 4).iter().all(|&x| x == 2.5f64.ln().exp()));
        let up = log_grid(0.1, 10.0, 5);
        let down = log_grid(10.0, 0.1, 5);
        for (u, d) in up.iter().zip(down.iter().rev()) {
            assert!((u - d).abs() <= 1e-14 * u, "{up:?} {down:?}");
        }
        assert!(down.windows(2).all(|p| p[1] < p[0]));
        // Geometric: constant ratio.
        let w = log_grid(1e-2, 1e2, 9);
        assert!(w.windows(2).all(|p| (p[1] / p[0] - 10f64.sqrt()).abs() < 1e-12), "{w:?}");
    }
}
