//! Property tests over mutated real-looking inputs: every text reader returns `Ok` or `Err` on
//! any input (a panic fails the test), and every `Ok` database is well formed (shapes agree,
//! frequencies positive and strictly ascending, all numbers finite).
//!
//! Seeds are the fixtures in `tests/data`; mutations truncate at a random byte, overwrite
//! bytes, insert hostile lines (NaN, huge numbers and counts, zone headers declaring 10⁹ rows),
//! delete, duplicate or replace lines. About 300 cases per reader keep the test well under
//! 10 s in a debug build.

use proptest::prelude::*;
use proptest::sample::Index;

use crate::database::HydroDatabase;
use crate::{csv, nemoh, neutral, veres, wamit};

const WAMIT_SEEDS: [&str; 3] = [
    include_str!("../tests/data/wamit/twobody.1"),
    include_str!("../tests/data/wamit/omega.1"),
    include_str!("../tests/data/wamit/descending.1"),
];
const NEMOH_SEEDS: [&str; 2] = [
    include_str!("../tests/data/nemoh/v2/Results/RadiationCoefficients.tec"),
    include_str!("../tests/data/nemoh/v3/results/RadiationCoefficients.tec"),
];
const NEMOH_IRF: &str = include_str!("../tests/data/nemoh/v2/Results/IRF.tec");
const VERES_SEEDS: [&str; 2] = [
    include_str!("../tests/data/veres/v2-two-speeds.re7"),
    include_str!("../tests/data/veres/v1-two-speeds.re7"),
];
const CSV_SEED: &str = include_str!("../tests/data/csv/heave-pitch.csv");

/// Lines a hostile or broken file might contain.
const GARBAGE: [&str; 16] = [
    "NaN NaN NaN NaN NaN",
    "1e999 1 1 1 1",
    "-1 0 0 1",
    "  0.1E+01  1000 1000  0.1E+01  0.1E+01",
    "1.0 18446744073709551616 1 1 1",
    "Zone t=\"Motion of body 1 in DoF 1\",I=1000000000,F=POINT",
    "VARIABLES=\"w (rad/s)\" \"A 1 1\"",
    "     999999999     999999999     999999999     6",
    "18446744073709551615 1 1 6",
    "inf,1,1,1,",
    "0,0,0,0,0",
    "\t\r",
    "\u{feff}?\u{0}",
    "# rho = -1",
    "{\"schema\": \"fdi-hydro-db\", \"schema_version\": 1}",
    "1.0D+400 1 1 1.0D+00 1.0D+00",
];

#[derive(Debug, Clone)]
enum Mutation {
    Truncate(Index),
    Overwrite(Index, u8),
    Insert(Index, usize),
    Delete(Index),
    Duplicate(Index),
    Replace(Index, usize),
}

fn mutation() -> impl Strategy<Value = Mutation> {
    prop_oneof![
        any::<Index>().prop_map(Mutation::Truncate),
        (any::<Index>(), any::<u8>()).prop_map(|(i, b)| Mutation::Overwrite(i, b)),
        (any::<Index>(), 0..GARBAGE.len()).prop_map(|(i, g)| Mutation::Insert(i, g)),
        any::<Index>().prop_map(Mutation::Delete),
        any::<Index>().prop_map(Mutation::Duplicate),
        (any::<Index>(), 0..GARBAGE.len()).prop_map(|(i, g)| Mutation::Replace(i, g)),
    ]
}

/// Applies the mutations to `seed` (bytes, so that invalid UTF-8 reaches the decoder).
fn mutate(seed: &str, mutations: &[Mutation]) -> String {
    let mut bytes = seed.as_bytes().to_vec();
    for m in mutations {
        let mut lines: Vec<Vec<u8>> = bytes.split(|&b| b == b'\n').map(<[u8]>::to_vec).collect();
        match m {
            Mutation::Truncate(i) if !bytes.is_empty() => bytes.truncate(i.index(bytes.len())),
            Mutation::Overwrite(i, b) if !bytes.is_empty() => {
                let at = i.index(bytes.len());
                bytes[at] = *b;
            }
            Mutation::Insert(i, g) => {
                lines.insert(i.index(lines.len() + 1), GARBAGE[*g].as_bytes().to_vec());
                bytes = lines.join(&b'\n');
            }
            Mutation::Delete(i) if lines.len() > 1 => {
                lines.remove(i.index(lines.len()));
                bytes = lines.join(&b'\n');
            }
            Mutation::Duplicate(i) => {
                let at = i.index(lines.len());
                let line = lines[at].clone();
                lines.insert(at, line);
                bytes = lines.join(&b'\n');
            }
            Mutation::Replace(i, g) => {
                let at = i.index(lines.len());
                lines[at] = GARBAGE[*g].as_bytes().to_vec();
                bytes = lines.join(&b'\n');
            }
            _ => {}
        }
    }
    String::from_utf8_lossy(&bytes).into_owned()
}

/// The invariants every reader promises for a database it returns.
fn well_formed(db: &HydroDatabase) -> Result<(), String> {
    let n = db.n_dofs();
    let nf = db.omega.len();
    let checks = [
        (db.damping.n_dofs == n, "damping n_dofs"),
        (db.added_mass.n_freqs == nf && db.damping.n_freqs == nf, "n_freqs"),
        (
            db.added_mass.values.len() == n * n * nf && db.damping.values.len() == n * n * nf,
            "value counts",
        ),
        (db.has_data.len() == n * n, "has_data length"),
        (db.dof_labels.len() == n, "dof_labels length"),
        (db.omega.iter().all(|w| w.is_finite() && *w > 0.0), "omega finite and positive"),
        (db.omega.windows(2).all(|w| w[0] < w[1]), "omega strictly ascending"),
        (
            db.added_mass.values.iter().chain(&db.damping.values).all(|v| v.is_finite()),
            "finite coefficients",
        ),
        (
            [&db.a_inf, &db.a_zero].into_iter().flatten().all(|m| {
                m.n == n && m.values.len() == n * n && m.values.iter().all(|v| v.is_finite())
            }),
            "limit matrices",
        ),
        (db.rho.is_finite() && db.rho > 0.0 && db.g.is_finite() && db.g > 0.0, "rho and g"),
    ];
    match checks.iter().find(|(ok, _)| !ok) {
        Some((_, what)) => Err(format!("malformed database: {what}")),
        None => Ok(()),
    }
}

/// 300 cases, or `PROPTEST_CASES` for a longer campaign.
fn config() -> ProptestConfig {
    let cases = std::env::var("PROPTEST_CASES").ok().and_then(|v| v.parse().ok()).unwrap_or(300);
    ProptestConfig { cases, ..ProptestConfig::default() }
}

proptest! {
    #![proptest_config(config())]

    #[test]
    fn wamit_never_panics(seed in 0..WAMIT_SEEDS.len(), muts in prop::collection::vec(mutation(), 1..5), iperout in 1u8..3) {
        let text = mutate(WAMIT_SEEDS[seed], &muts);
        let options = wamit::WamitOptions { iperout: Some(iperout), ..wamit::WamitOptions::default() };
        if let Ok(db) = wamit::parse(&text, &options) {
            prop_assert_eq!(well_formed(&db), Ok(()));
        }
    }

    #[test]
    fn nemoh_never_panics(seed in 0..NEMOH_SEEDS.len(), muts in prop::collection::vec(mutation(), 1..5), irf_muts in prop::collection::vec(mutation(), 0..3)) {
        let text = mutate(NEMOH_SEEDS[seed], &muts);
        let irf = mutate(NEMOH_IRF, &irf_muts);
        for irf in [None, Some(irf.as_str())] {
            if let Ok(db) = nemoh::parse(&text, irf, &nemoh::NemohOptions::default()) {
                prop_assert_eq!(well_formed(&db), Ok(()));
            }
        }
    }

    #[test]
    fn veres_never_panics(seed in 0..VERES_SEEDS.len(), muts in prop::collection::vec(mutation(), 1..4), speed in prop_oneof![Just(None), Just(Some(3.0)), Just(Some(5.0))]) {
        let text = mutate(VERES_SEEDS[seed], &muts);
        if let Ok(db) = veres::parse(&text, &veres::VeresOptions { speed }) {
            prop_assert_eq!(well_formed(&db), Ok(()));
        }
    }

    #[test]
    fn veres_header_counts_are_not_trusted(nvel in 0u64..u64::MAX, nhead in 0u64..u64::MAX, nfreq in 0u64..u64::MAX) {
        let mut lines: Vec<&str> = VERES_SEEDS[0].split("\r\n").collect();
        let counts = format!("  {nvel}  {nhead}  {nfreq}  6");
        lines[10] = &counts;
        let text = lines.join("\r\n");
        let result = veres::parse(&text, &veres::VeresOptions::default());
        prop_assert!(result.is_err() || (nvel, nhead, nfreq) == (2, 2, 3));
    }

    #[test]
    fn csv_never_panics(muts in prop::collection::vec(mutation(), 1..5)) {
        let text = mutate(CSV_SEED, &muts);
        if let Ok(db) = csv::parse(&text, &csv::CsvOptions::default()) {
            prop_assert_eq!(well_formed(&db), Ok(()));
        }
    }

    #[test]
    fn json_never_panics(muts in prop::collection::vec(mutation(), 1..4)) {
        let seed = neutral::to_json(&crate::testutil::sample(1, 0, 2)).unwrap();
        let text = mutate(&seed, &muts);
        if let Ok(db) = neutral::parse(&text) {
            prop_assert_eq!(well_formed(&db), Ok(()));
        }
    }

    #[test]
    fn detect_never_panics(bytes in prop::collection::vec(any::<u8>(), 0..64), ext in prop_oneof![Just(""), Just(".1"), Just(".tec"), Just(".dat"), Just(".3")]) {
        let path = std::path::PathBuf::from(format!("input{ext}"));
        let _ = crate::read::detect(&path, &bytes);
    }
}
