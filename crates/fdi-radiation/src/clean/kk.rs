//! Kramers–Kronig consistency of added mass and damping (see [`kramers_kronig`]).

use std::f64::consts::PI;

use super::Quantity;
use crate::RadiationData;
use crate::lstsq::{ColMajor, solve_cm};

/// A sample is flagged when its residual, in the units of `K(jω)`, exceeds this many times
/// the robust level of the residuals (1.4826 × their median absolute value) ... (10 missed a
/// two-sample B band of 0.3 × the range of B: the band's own smear through the transform
/// raises the median to 0.02 of `max |K|`.)
pub const KK_MAD_FACTOR: f64 = 5.0;

/// ... and this fraction of `max |K(jω)|` over the samples.
pub const KK_K_FRACTION: f64 = 0.1;

/// One sample where A and B disagree.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct KkFlag {
    /// Index of the sample.
    pub index: usize,
    /// The quantity that disagrees with what the other one implies (the larger residual in
    /// the units of `K`: `|ΔB|` against `ω |ΔA|`).
    pub quantity: Quantity,
    /// Its value.
    pub value: f64,
    /// What the other quantity implies there.
    pub expected: f64,
    /// The residual in the units of `K` as a fraction of `max |K(jω)|`.
    pub relative: f64,
}

/// The result of [`kramers_kronig`].
#[derive(Debug, Clone, PartialEq)]
pub struct KkCheck {
    /// Added mass implied by the damping (Hilbert transform plus the fitted constant and tail
    /// terms), per sample.
    pub added_mass: Vec<f64>,
    /// Damping implied by the added mass, per sample.
    pub damping: Vec<f64>,
    /// `A − added_mass` per sample.
    pub residual_a: Vec<f64>,
    /// `B − damping` per sample.
    pub residual_b: Vec<f64>,
    /// Root mean square of the residual in the units of `K` (`sqrt(ΔB² + ω² ΔA²)`) over the
    /// samples not flagged, as a fraction of `max |K(jω)|`.
    pub relative_rms: f64,
    /// The constant of the added-mass fit: an estimate of A∞ (biased by what the tail model
    /// beyond the last sample misses; a cross-check, not a value to use).
    pub a_inf: f64,
    /// The samples where A and B contradict each other, worst first.
    pub flagged: Vec<KkFlag>,
}

/// `PV ∫₀^∞ f(ν) / (ν² − w²) dν` for `f` linear between the `nodes` (ascending, the first may
/// be 0) and `f(ν) = f_last (ν_last / ν)^tail` beyond the last node (`tail` 0 or 2), in closed
/// form. On a segment where `f = α + β ν` the antiderivative is
/// `(α + β w)/(2w) ln|ν − w| + (β w − α)/(2w) ln(ν + w)`; the `ln|ν − w|` terms are collected
/// per node, and at a node equal to `w` their coefficients cancel (the principal value).
pub(crate) fn principal_value(nodes: &[f64], values: &[f64], tail: i32, w: f64) -> f64 {
    let n = nodes.len();
    let mut at_node = vec![0.0; n];
    let mut total = 0.0;
    for k in 0..n - 1 {
        let (x0, x1) = (nodes[k], nodes[k + 1]);
        let beta = (values[k + 1] - values[k]) / (x1 - x0);
        let alpha = values[k] - beta * x0;
        let c = (alpha + beta * w) / (2.0 * w);
        at_node[k + 1] += c;
        at_node[k] -= c;
        let d = (beta * w - alpha) / (2.0 * w);
        total += d * ((x1 + w).ln() - (x0 + w).ln());
    }
    let big = nodes[n - 1];
    let f = values[n - 1];
    let log_plus = (big + w).ln();
    if tail == 0 {
        // ∫_Ω^∞ f / (ν² − w²) = f/(2w) [ln(Ω + w) − ln|Ω − w|]
        at_node[n - 1] -= f / (2.0 * w);
        total += f / (2.0 * w) * log_plus;
    } else {
        // f Ω² / (ν² (ν² − w²)) = (f Ω²/w²) [1/(ν² − w²) − 1/ν²]
        let c = f * big * big / (w * w);
        at_node[n - 1] -= c / (2.0 * w);
        total += c * (log_plus / (2.0 * w) - 1.0 / big);
    }
    for k in 0..n {
        let gap = (nodes[k] - w).abs();
        if gap > 1e-12 * w {
            total += at_node[k] * gap.ln();
        }
    }
    total
}

/// `A(ω) − A∞` from `B` by `(2/π) PV ∫₀^∞ B(ν)/(ν² − ω²) dν` (B linear between the samples,
/// from `B(0) = 0`, and `B ∝ 1/ν²` beyond the last one), at each of `at`.
fn added_mass_from(omega: &[f64], b: &[f64], at: &[f64]) -> Vec<f64> {
    let nodes: Vec<f64> = std::iter::once(0.0).chain(omega.iter().copied()).collect();
    let values: Vec<f64> = std::iter::once(0.0).chain(b.iter().copied()).collect();
    at.iter().map(|&w| 2.0 / PI * principal_value(&nodes, &values, 2, w)).collect()
}

/// `B(ω)` from `A` by `−(2ω²/π) PV ∫₀^∞ A(ν)/(ν² − ω²) dν`, which is
/// `−(2/π) PV ∫₀^∞ ν² (A(ν) − A∞)/(ν² − ω²) dν` up to the constant `−(2/π) ∫₀^∞ (A − A∞) dν`
/// (A∞ itself integrates to zero; A linear between the samples, constant below the first and
/// above the last).
fn damping_from(omega: &[f64], a: &[f64], at: &[f64]) -> Vec<f64> {
    let nodes: Vec<f64> = std::iter::once(0.0).chain(omega.iter().copied()).collect();
    let values: Vec<f64> = std::iter::once(a[0]).chain(a.iter().copied()).collect();
    at.iter().map(|&w| -2.0 * w * w / PI * principal_value(&nodes, &values, 0, w)).collect()
}

/// Robust (Huber) least-squares fit of `y ≈ Σ c_k basis_k` on the samples with `use_[l]`,
/// returning the coefficients. Householder QR on the weighted rows, never normal equations.
fn huber_fit(basis: &[Vec<f64>], y: &[f64], use_: &[bool]) -> Option<Vec<f64>> {
    let rows: Vec<usize> = (0..y.len()).filter(|&l| use_[l]).collect();
    let cols = basis.len();
    if rows.len() < cols + 2 {
        return None;
    }
    let mut weight = vec![1.0_f64; rows.len()];
    let mut coef = vec![0.0; cols];
    for _ in 0..12 {
        let mut m = ColMajor::zeros(rows.len(), cols);
        let mut rhs = vec![0.0; rows.len()];
        for (r, &l) in rows.iter().enumerate() {
            let s = weight[r].sqrt();
            for (k, b) in basis.iter().enumerate() {
                m.set(r, k, s * b[l]);
            }
            rhs[r] = s * y[l];
        }
        coef = solve_cm(m, &rhs)?;
        let res: Vec<f64> = rows
            .iter()
            .map(|&l| y[l] - basis.iter().zip(&coef).map(|(b, c)| c * b[l]).sum::<f64>())
            .collect();
        let mut abs: Vec<f64> = res.iter().map(|r| r.abs()).collect();
        abs.sort_by(f64::total_cmp);
        let sigma = 1.4826 * abs[abs.len() / 2];
        if sigma.is_nan() || sigma <= 0.0 {
            break;
        }
        let k = 1.345 * sigma;
        for (w, r) in weight.iter_mut().zip(&res) {
            *w = if r.abs() <= k { 1.0 } else { k / r.abs() };
        }
    }
    Some(coef)
}

/// Checks that the added mass and the damping of one coupling are the real and imaginary parts
/// of one causal response, and flags the samples where they contradict each other.
///
/// `A(ω) − A∞ = (2/π) PV ∫₀^∞ B(ν)/(ν² − ω²) dν` and
/// `B(ω) = −(2/π) PV ∫₀^∞ ν² (A(ν) − A∞)/(ν² − ω²) dν`
/// (the Hilbert pair of `K(jω) = B + jω(A − A∞)`, causal and real; signs checked on exact
/// rational kernels in the tests). Both integrals are computed in closed form for data linear
/// between the samples, `B` rising linearly from `B(0) = 0` and falling as `1/ν²` beyond the
/// last sample, `A` constant below the first and above the last. What these models miss below
/// and above the band changes the transforms smoothly, so each is fitted to the data with a few
/// free terms by a Huber-weighted least squares: `A ≈ A_kk + c₀ + c₁ (ω/ω_N)² + c₂ (ω₁/ω)²`
/// (`c₀` estimates A∞) and `B ≈ B_kk + d₀ + d₁ (ω/ω_N)² + d₂ (ω₁/ω)²` (`d₀` holds the constant that needs A∞).
///
/// Each residual is put in the units of `K` (`ΔB` and `ω ΔA`): a corrupted B sample gives a
/// residual in B at that sample of about twice the one it induces in `ω A` at its neighbours
/// (for a tent of height `d`, `(2 ln 2 / π) d ≈ 0.44 d`), and likewise for A. The worst sample whose larger residual exceeds [`KK_MAD_FACTOR`] times
/// the robust level of the residuals and [`KK_K_FRACTION`] of `max |K|` is flagged, left out
/// of both transforms and fits, and the check repeats (at most a quarter of the samples; the
/// first two and last five samples, where the tail models act, are not flagged: on clean
/// kernels their residuals reached 0.26 of `max |K|`). Fewer than 8 samples
/// give no flags.
///
/// The linear interpolation resolves a resonance only with several samples across its
/// half-power bandwidth; on coarser grids the residual near the peak is large, which is why
/// [`super::detect_wild_points`] runs this check only when asked
/// ([`super::CleanOptions::kramers_kronig`]).
pub fn kramers_kronig(data: &RadiationData) -> KkCheck {
    let omega = data.omega();
    let (a, b) = (data.added_mass(), data.damping());
    let n = omega.len();
    let mut kept = vec![true; n];
    let mut flagged: Vec<KkFlag> = Vec::new();
    loop {
        let idx: Vec<usize> = (0..n).filter(|&l| kept[l]).collect();
        let (wk, ak, bk): (Vec<f64>, Vec<f64>, Vec<f64>) =
            (pick(omega, &idx), pick(a, &idx), pick(b, &idx));
        let a_kk = added_mass_from(&wk, &bk, omega);
        let b_kk = damping_from(&wk, &ak, omega);
        let (w1, wn) = (wk[0], wk[wk.len() - 1]);
        let ones = vec![1.0; n];
        let sq: Vec<f64> = omega.iter().map(|w| (w / wn).powi(2)).collect();
        let inv_sq: Vec<f64> = omega.iter().map(|w| (w1 / w).powi(2)).collect();
        let ya: Vec<f64> = (0..n).map(|l| a[l] - a_kk[l]).collect();
        let yb: Vec<f64> = (0..n).map(|l| b[l] - b_kk[l]).collect();
        let enough = idx.len() >= 8;
        let basis = [ones, sq, inv_sq];
        let ca = enough.then(|| huber_fit(&basis, &ya, &kept)).flatten();
        let cb = enough.then(|| huber_fit(&basis, &yb, &kept)).flatten();
        let (ca, cb) = match (ca, cb) {
            (Some(ca), Some(cb)) => (ca, cb),
            _ => (vec![0.0; 3], vec![0.0; 3]),
        };
        let a_fit: Vec<f64> =
            (0..n).map(|l| a_kk[l] + ca[0] + ca[1] * basis[1][l] + ca[2] * basis[2][l]).collect();
        let b_fit: Vec<f64> =
            (0..n).map(|l| b_kk[l] + cb[0] + cb[1] * basis[1][l] + cb[2] * basis[2][l]).collect();
        let residual_a: Vec<f64> = (0..n).map(|l| a[l] - a_fit[l]).collect();
        let residual_b: Vec<f64> = (0..n).map(|l| b[l] - b_fit[l]).collect();
        let k_max = (0..n)
            .map(|l| b[l].hypot(omega[l] * (a[l] - ca[0])))
            .fold(0.0, f64::max)
            .max(f64::MIN_POSITIVE);
        // The larger residual in the units of K, and which quantity it is in.
        let score = |l: usize| {
            let (ea, eb) = ((omega[l] * residual_a[l]).abs(), residual_b[l].abs());
            if eb >= ea { (eb, Quantity::Damping) } else { (ea, Quantity::AddedMass) }
        };
        let mut level: Vec<f64> = idx.iter().map(|&l| score(l).0).collect();
        level.sort_by(f64::total_cmp);
        let sigma = 1.4826 * level[level.len() / 2];
        let threshold = (KK_MAD_FACTOR * sigma).max(KK_K_FRACTION * k_max);
        let worst = (2..n.saturating_sub(5))
            .filter(|&l| kept[l])
            .map(|l| (l, score(l)))
            .max_by(|x, y| x.1.0.total_cmp(&y.1.0));
        let room = enough && flagged.len() < n / 4 && idx.len() > 8;
        match worst {
            Some((l, (s, quantity))) if room && s > threshold => {
                kept[l] = false;
                let (value, expected) = match quantity {
                    Quantity::AddedMass => (a[l], a_fit[l]),
                    Quantity::Damping => (b[l], b_fit[l]),
                };
                flagged.push(KkFlag { index: l, quantity, value, expected, relative: s / k_max });
            }
            _ => {
                let sum: f64 = idx
                    .iter()
                    .map(|&l| residual_b[l].powi(2) + (omega[l] * residual_a[l]).powi(2))
                    .sum();
                return KkCheck {
                    added_mass: a_fit,
                    damping: b_fit,
                    residual_a,
                    residual_b,
                    relative_rms: (sum / idx.len() as f64).sqrt() / k_max,
                    a_inf: ca[0],
                    flagged,
                };
            }
        }
    }
}

fn pick(v: &[f64], idx: &[usize]) -> Vec<f64> {
    idx.iter().map(|&l| v[l]).collect()
}

#[cfg(test)]
pub(super) fn added_mass_from_for_tests(omega: &[f64], b: &[f64], at: &[f64]) -> Vec<f64> {
    added_mass_from(omega, b, at)
}
