//! Tests of the band and Kramers–Kronig detectors, and the zero-false-positive loop over random
//! exact rational kernels shared by all the detectors.

// The tests print what they found (visible with --nocapture), for tuning and for reports.
#![allow(clippy::print_stderr)]

use fdi_testkit::{PoleSpec, Rng, kernel, log_grid};

use super::*;

/// One clean synthetic coupling: an exact rational kernel `K = s P'(s)/Q(s)` sampled on a grid.
#[derive(Debug)]
pub(super) struct Case {
    pub specs: Vec<PoleSpec>,
    pub log: bool,
    pub data: RadiationData,
    /// Whether `B > 0` on the grid (a passive-looking diagonal).
    pub positive: bool,
}

/// A random stable kernel of order 2..=8 sampled on 30..=100 log or linear points, with every
/// lightly damped pole pair inside the band resolved by at least three samples across its
/// half-power bandwidth `2ζωₙ` (one pair has ζ = 0.05 when the grid allows it).
pub(super) fn random_case(seed: u64) -> Case {
    let mut rng = Rng::new(seed);
    let order = 2 + (rng.uniform() * 7.0) as usize;
    let n = 30 + (rng.uniform() * 71.0) as usize;
    let log = rng.uniform() < 0.5;
    // The band: log-uniform low end, a span of 4x to 60x.
    let lo = rng.range(-1.5_f64, 0.0).exp();
    let hi = lo * rng.range(4.0_f64.ln(), 60.0_f64.ln()).exp();
    let omega = if log {
        log_grid(lo, hi, n)
    } else {
        (0..n).map(|j| lo + (hi - lo) * j as f64 / (n - 1) as f64).collect()
    };
    // Relative spacing at frequency w: h(w)/w.
    let rel_spacing = |w: f64| {
        if log { (hi / lo).ln() / (n - 1) as f64 } else { (hi - lo) / (n - 1) as f64 / w }
    };
    // Every pole is resolved where it acts: with the local spacing h at ωₙ clamped to the
    // band, a pair needs three samples across its half-power bandwidth 2 ζ ωₙ (ζ >= 1.5 h/ωₙ)
    // and a real pole ωₙ >= 1.5 h. Poles the grid cannot resolve are drawn again.
    let mut specs = Vec::new();
    let mut left = order;
    let mut first_pair = true;
    while left > 0 {
        let w = (lo.ln() - 0.5 + rng.uniform() * ((hi / lo).ln() + 1.0)).exp();
        let at = w.clamp(lo, hi);
        let zeta_min = (1.5 * rel_spacing(at) * at / w).max(0.05);
        if zeta_min > 1.0 {
            continue;
        }
        if left == 1 || zeta_min > 0.9 || rng.uniform() < 0.25 {
            specs.push(PoleSpec { omega_n: w, zeta: 1.0 });
            left -= 1;
            continue;
        }
        let inside = w > lo && w < hi;
        let zeta = if first_pair && inside && zeta_min <= 0.05 + 1e-12 {
            0.05
        } else {
            (zeta_min.ln() + rng.uniform() * (0.9 / zeta_min).ln()).exp()
        };
        first_pair = false;
        specs.push(PoleSpec { omega_n: w, zeta });
        left -= 2;
    }
    let zeros: Vec<f64> =
        (0..order - 2).map(|_| (lo.ln() + rng.uniform() * (hi / lo).ln()).exp()).collect();
    let k = kernel(1.0, &zeros, &specs);
    let h = k.freq_response(&omega);
    let scale = h.iter().map(|v| v.norm()).fold(0.0, f64::max);
    let gain = rng.range(0.5, 2.0) * 1e3 / scale;
    let a_inf = rng.range(-1.0, 3.0) * 1e3 / lo;
    let b: Vec<f64> = h.iter().map(|v| gain * v.re).collect();
    let a: Vec<f64> = h.iter().zip(&omega).map(|(v, w)| a_inf + gain * v.im / w).collect();
    let positive = b.iter().all(|&x| x > 0.0);
    let data = RadiationData::new(omega, a, b).unwrap();
    Case { specs, log, data, positive }
}

/// How many samples the grid puts across the narrowest half-power bandwidth of `c`'s pairs
/// inside the band (infinite without such pairs).
fn resolution(c: &Case) -> f64 {
    let w = c.data.omega();
    c.specs
        .iter()
        .filter(|p| p.zeta < 1.0 && p.omega_n > w[0] && p.omega_n < w[w.len() - 1])
        .map(|p| {
            let h = if c.log { p.omega_n * (w[1] / w[0]).ln() } else { w[1] - w[0] };
            2.0 * p.zeta * p.omega_n / h
        })
        .fold(f64::INFINITY, f64::min)
}

#[test]
fn clean_random_kernels_have_no_wild_points() {
    let (mut flagged, mut spiky, mut kk_cases, mut kk_flagged, mut light) =
        (Vec::new(), Vec::new(), 0, Vec::new(), 0);
    for seed in 0..2000 {
        let c = random_case(seed);
        if c.specs.iter().any(|p| (p.zeta - 0.05).abs() < 1e-12) {
            light += 1;
        }
        let found = detect_wild_points(&c.data, &CleanOptions::new(c.positive));
        if !found.is_empty() {
            eprintln!(
                "seed {seed}: {:?}",
                found.iter().map(|p| (p.index, p.reason.to_string())).collect::<Vec<_>>()
            );
            if found.iter().all(|p| matches!(p.reason, WildReason::Spike { .. })) {
                spiky.push(seed);
            } else {
                flagged.push(seed);
            }
        }
        // The Kramers–Kronig check on the cases with ten samples or more across every bandwidth.
        if resolution(&c) >= 10.0 {
            kk_cases += 1;
            let kk = kramers_kronig(&c.data);
            if !kk.flagged.is_empty() {
                eprintln!("kk seed {seed}: rms {:.2e} {:?}", kk.relative_rms, kk.flagged);
                kk_flagged.push(seed);
            }
        }
    }
    eprintln!(
        "2000 cases ({light} with a zeta = 0.05 pair): {} flagged by bands or negative damping, {} by spikes only; KK {kk_cases} cases, {} flagged",
        flagged.len(),
        spiky.len(),
        kk_flagged.len()
    );
    assert!(flagged.is_empty(), "{flagged:?}");
    // Known limitation: the spike test still flags a sample in about 1 % of these couplings,
    // mostly next to an end (see the module documentation); it was 6.7 % before its contrast
    // and end rules.
    assert!(spiky.len() <= 30, "{spiky:?}");
    assert!(kk_flagged.is_empty(), "{kk_flagged:?}");
}

/// A smooth order-4 diagonal: a ζ = 0.3 pair at 0.8 rad/s and a real pole, sampled on
/// `n` points from 0.1 to 3 rad/s.
fn smooth_coupling(n: usize) -> (Vec<f64>, Vec<f64>, Vec<f64>) {
    let omega: Vec<f64> = (0..n).map(|j| 0.1 + 2.9 * j as f64 / (n - 1) as f64).collect();
    let k = kernel(
        2e3,
        &[0.6, 1.5],
        &[
            PoleSpec { omega_n: 0.8, zeta: 0.3 },
            PoleSpec { omega_n: 1.4, zeta: 1.0 },
            PoleSpec { omega_n: 2.5, zeta: 1.0 },
        ],
    );
    let h = k.freq_response(&omega);
    let b: Vec<f64> = h.iter().map(|v| v.re).collect();
    let a: Vec<f64> = h.iter().zip(&omega).map(|(v, w)| 500.0 + v.im / w).collect();
    (omega, a, b)
}

fn range(v: &[f64]) -> f64 {
    v.iter().copied().fold(f64::NEG_INFINITY, f64::max)
        - v.iter().copied().fold(f64::INFINITY, f64::min)
}

#[test]
fn injected_bands_are_found_whole() {
    let (omega, a, b) = smooth_coupling(60);
    let d = RadiationData::new(omega.clone(), a.clone(), b.clone()).unwrap();
    assert_eq!(detect_wild_points(&d, &CleanOptions::new(false)), []);
    let (ra, rb) = (range(&a), range(&b));
    for (name, at, len) in [
        ("B x3", 30, 2),
        ("B x3", 30, 3),
        ("B x2", 45, 3),
        ("wiggle", 20, 2),
        ("wiggle", 40, 3),
        ("A up", 35, 2),
        ("B x3", 10, 4),
    ] {
        let (mut a2, mut b2) = (a.clone(), b.clone());
        for j in at..at + len {
            match name {
                "B x3" => b2[j] *= 3.0,
                "B x2" => b2[j] *= 2.0,
                "wiggle" => {
                    let s = if j % 2 == 0 { 1.0 } else { -1.0 };
                    a2[j] += s * 0.08 * ra;
                    b2[j] -= s * 0.08 * rb;
                }
                _ => a2[j] += 0.1 * ra,
            }
        }
        let d = RadiationData::new(omega.clone(), a2, b2).unwrap();
        let found = detect_wild_points(&d, &CleanOptions::new(false));
        let shown: Vec<_> = found.iter().map(|p| (p.index, p.reason.to_string())).collect();
        eprintln!("{name} at {at} len {len}: {shown:?}");
        let mut idx: Vec<usize> = found.iter().map(|p| p.index).collect();
        idx.sort_unstable();
        assert_eq!(idx, (at..at + len).collect::<Vec<_>>(), "{name}: {shown:?}");
        assert!(found.iter().all(|p| matches!(p.reason, WildReason::Band { .. })), "{shown:?}");
        assert!(shown[0].1.starts_with("irregular-frequency band"), "{shown:?}");
    }
}

#[test]
fn a_coarsely_sampled_light_resonance_is_not_flagged() {
    // ζ = 0.1 at 1 rad/s (half-power bandwidth 0.2 rad/s), 2.5 to 5 samples across it (at 2,
    // with the peak between samples, the spike test flags the top sample), the grid
    // shifted by fractions of a step so that the peak falls on and between samples.
    for across in [2.5, 3.0, 4.0, 5.0] {
        for offset in [0.0, 0.25, 0.5, 0.75] {
            let h = 0.2 / across;
            let omega: Vec<f64> = (0..60).map(|j| 0.3 + h * (j as f64 + offset)).collect();
            let k = kernel(
                1.0,
                &[0.5, 2.0],
                &[PoleSpec { omega_n: 1.0, zeta: 0.1 }, PoleSpec { omega_n: 0.7, zeta: 0.6 }],
            );
            let r = k.freq_response(&omega);
            let a: Vec<f64> = r.iter().zip(&omega).map(|(v, w)| 3.0 + v.im / w).collect();
            let b: Vec<f64> = r.iter().map(|v| v.re).collect();
            let d = RadiationData::new(omega.clone(), a, b).unwrap();
            let found = detect_wild_points(&d, &CleanOptions::new(false));
            let shown: Vec<_> = found.iter().map(|p| (p.index, p.reason.to_string())).collect();
            eprintln!("{across} across, offset {offset}: {shown:?}");
            assert!(found.is_empty(), "{across} across, offset {offset}: {shown:?}");
        }
    }
}

/// An exact kernel (A∞ = 5) on `n` log-spaced points from `lo` to `hi`.
fn exact(lo: f64, hi: f64, n: usize) -> (Vec<f64>, Vec<f64>, Vec<f64>) {
    let omega = log_grid(lo, hi, n);
    let k = kernel(
        1.0,
        &[0.7],
        &[PoleSpec { omega_n: 0.8, zeta: 0.3 }, PoleSpec { omega_n: 2.0, zeta: 1.0 }],
    );
    let h = k.freq_response(&omega);
    let b: Vec<f64> = h.iter().map(|v| v.re).collect();
    let a: Vec<f64> = h.iter().zip(&omega).map(|(v, w)| 5.0 + v.im / w).collect();
    (omega, a, b)
}

#[test]
fn kramers_kronig_holds_on_an_exact_kernel() {
    // The transform alone (sign and closed forms): A − A∞ from B on a fine grid.
    let (omega, a, b) = exact(0.02, 20.0, 400);
    let raw = kk::added_mass_from_for_tests(&omega, &b, &omega);
    let worst = (0..400)
        .filter(|&l| l > 0 && l < 399)
        .map(|l| (raw[l] - (a[l] - 5.0)).abs())
        .fold(0.0, f64::max);
    eprintln!("worst raw A_kk error {worst:.3e} of range {:.3e}", range(&a));
    assert!(worst < 2e-3 * range(&a));
    let kk = kramers_kronig(&RadiationData::new(omega, a, b).unwrap());
    eprintln!("fine: rms {:.3e} a_inf {}", kk.relative_rms, kk.a_inf);
    assert!(kk.relative_rms < 1e-3, "{}", kk.relative_rms);
    assert!((kk.a_inf - 5.0).abs() < 1e-3, "{}", kk.a_inf);
    assert_eq!(kk.flagged, []);
    for n in [30, 50, 100, 200] {
        let (omega, a, b) = exact(0.1, 10.0, n);
        let kk = kramers_kronig(&RadiationData::new(omega, a, b).unwrap());
        eprintln!("log 0.1-10 n {n}: rms {:.3e} a_inf {:.5}", kk.relative_rms, kk.a_inf);
        assert_eq!(kk.flagged, [], "n = {n}");
    }
}

#[test]
fn kramers_kronig_flags_a_band_corrupted_in_one_quantity() {
    let (omega, a, b) = exact(0.05, 10.0, 120);
    for (quantity, at) in [
        (Quantity::Damping, 60),
        (Quantity::AddedMass, 60),
        (Quantity::Damping, 40),
        (Quantity::AddedMass, 75),
    ] {
        let (mut a2, mut b2) = (a.clone(), b.clone());
        for j in at..at + 2 {
            match quantity {
                Quantity::Damping => b2[j] += 0.3 * range(&b),
                Quantity::AddedMass => a2[j] += 0.3 * range(&a),
            }
        }
        let d = RadiationData::new(omega.clone(), a2, b2).unwrap();
        let kk = kramers_kronig(&d);
        eprintln!("{quantity:?} at {at}: rms {:.2e} {:?}", kk.relative_rms, kk.flagged);
        let mut idx: Vec<usize> = kk.flagged.iter().map(|f| f.index).collect();
        idx.sort_unstable();
        assert_eq!(idx, [at, at + 1], "{quantity:?}: {:?}", kk.flagged);
        assert!(kk.flagged.iter().all(|f| f.quantity == quantity), "{:?}", kk.flagged);
        // Wired into detect_wild_points behind the option (the band detector finds it first).
        let mut o = CleanOptions::new(false);
        o.kramers_kronig = true;
        let found = detect_wild_points(&d, &o);
        eprintln!(
            "   detect: {:?}",
            found.iter().map(|p| (p.index, p.reason.to_string())).collect::<Vec<_>>()
        );
    }
}
