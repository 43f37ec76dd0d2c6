//! Configuration files: parsing, the plan they give, and the errors they raise.

// Exact equality is meant: values pass through unchanged.
#![allow(clippy::float_cmp)]

use fdi_radiation::pipeline::{AInf, Selection};
use fdi_radiation::{Method, OrderRule, PassivityMode};

use super::{ConfigError, FitConfig, parse_coupling};

fn toml(text: &str) -> FitConfig {
    toml::from_str(text).unwrap()
}

#[test]
fn a_toml_file_becomes_a_typed_plan() {
    let c = toml(
        "ainf = \"estimate\"\ncouplings = \"3-3, 5-3\"\nmax_order = 8\nr2 = 0.995\n\
         order_rule = \"either\"\nmethod = \"levy\"\npassivity = \"enforce\"\nwmax = 2.5\n\
         drop = [\"*@1.0\", \"3-3@0.5\"]\n[orders]\n\"3-3\" = 5\n[coupling.\"5-3\"]\nwmin = 0.2\ndrop = [0.7]\n",
    );
    let plan = c.to_plan(6).unwrap();
    assert_eq!(plan.selection, Selection::List(vec![(2, 2), (4, 2)]));
    assert_eq!(plan.a_inf, AInf::Estimate);
    assert_eq!(plan.options.max_order, 8);
    assert_eq!(plan.options.r2_threshold, 0.995);
    assert_eq!(plan.options.order_rule, OrderRule::Either);
    assert_eq!(plan.options.method, Method::Levy);
    assert_eq!(plan.passivity, PassivityMode::Enforce);
    assert_eq!((plan.wmin, plan.wmax), (None, Some(2.5)));
    assert_eq!(plan.orders.len(), 1);
    assert_eq!((plan.orders[0].coupling, plan.orders[0].order), ((2, 2), 5));
    assert_eq!(plan.orders[0].label, "--order 3-3=5");
    assert_eq!(plan.couplings[0].coupling, (4, 2));
    assert_eq!(plan.couplings[0].label, "[coupling.\"5-3\"]");
    assert_eq!(plan.couplings[0].drops, [0.7]);
    let drops: Vec<_> = plan.drops.iter().map(|d| (d.coupling, d.omega)).collect();
    assert_eq!(drops, [(None, 1.0), (Some((2, 2)), 0.5)]);
    // Written back, the same configuration.
    let again: FitConfig = serde_json::from_value(serde_json::to_value(&c).unwrap()).unwrap();
    assert_eq!(again, c);
    assert_eq!(serde_json::to_value(&c).unwrap()["passivity"], "enforce");
    // Defaults: everything the toolbox's way but the stricter order rule.
    let plan = FitConfig::default().to_plan(6).unwrap();
    assert_eq!(plan.selection, Selection::All);
    assert_eq!(plan.options.order_rule, OrderRule::Both);
    assert_eq!(plan.passivity, PassivityMode::Diagonal);
    // Every key is written, `null` where unset.
    let written = serde_json::to_value(FitConfig::default()).unwrap();
    assert_eq!(written.as_object().unwrap().len(), known_keys("zzz = 1\n").len());
    assert_eq!(written["wmin"], serde_json::Value::Null);
    assert_eq!(written["orders"], serde_json::json!({}));
}

#[test]
fn the_filled_in_configuration_gives_the_same_plan() {
    let sparse = [
        FitConfig::default(),
        toml("couplings = \"3-3\"\n[coupling.\"3-3\"]\nwmax = 2.0\n"),
        toml("ainf = \"given\"\nauto_clean = false\ncompact = true\nwmin = 0.1\n"),
        toml("axes = \"z-down\"\n"),
    ];
    for c in sparse {
        let full = c.effective();
        assert_eq!(full.to_plan(6).unwrap(), c.to_plan(6).unwrap(), "{c:?}");
        assert_eq!(full.read_options(), c.read_options());
        assert_eq!(full.effective(), full, "filling in twice changes nothing");
        // Written and read back (the model file's round trip), the same configuration.
        let json = serde_json::to_value(&full).unwrap();
        assert_eq!(serde_json::from_value::<FitConfig>(json).unwrap(), full);
    }
    let full = FitConfig::default().effective();
    let plan = fdi_radiation::pipeline::Plan::default();
    assert_eq!(full.ainf, Some(AInf::Auto));
    assert_eq!(full.max_order, Some(plan.options.max_order));
    assert_eq!(full.r2, Some(plan.options.r2_threshold));
    assert_eq!(full.method, Some(plan.options.method));
    assert_eq!(full.passivity, Some(PassivityMode::Diagonal));
    assert_eq!(full.auto_clean, Some(true));
    assert_eq!(full.compact, Some(false));
    assert_eq!(full.couplings.as_deref(), Some("all"));
    assert_eq!(
        (full.format, full.ulen, full.speed, full.wmin, full.wmax),
        (None, None, None, None, None)
    );
    assert_eq!(serde_json::to_value(&full).unwrap()["ainf"], "auto");
    assert_eq!(full.axes, Some(crate::convention::AxesRequest::Input));
    assert_eq!(serde_json::to_value(&full).unwrap()["axes"], "input");
}

#[test]
fn axes_are_named_by_their_words() {
    use crate::convention::AxesRequest;
    assert_eq!(toml("axes = \"z-up\"\n").axes, Some(AxesRequest::ZUp));
    let e = toml::from_str::<FitConfig>("axes = \"fossen\"\n").unwrap_err().to_string();
    assert!(
        e.contains("unknown variant `fossen`, expected one of `input`, `z-down`, `z-up`"),
        "{e}"
    );
}

/// The keys serde knows at the place `toml` puts an unknown one, from its error message
/// (``unknown field `x`, expected one of `a`, `b`, `c` ``, or `` expected `a` or `b` ``).
fn known_keys(toml_text: &str) -> Vec<String> {
    let e = toml::from_str::<FitConfig>(toml_text).unwrap_err().to_string();
    let list = e.split("expected ").nth(1).unwrap_or_else(|| panic!("no key list: {e}"));
    let list = list.trim().strip_prefix("one of ").unwrap_or(list.trim());
    list.split(", ")
        .flat_map(|k| k.split(" or "))
        .map(|k| k.trim().trim_matches('`').to_string())
        .collect()
}

/// The keys of the table under the heading `heading` of docs/config.md: the first cell of every
/// row, `` `key` ``.
fn documented_keys(doc: &str, heading: &str) -> Vec<String> {
    let section = doc.split(heading).nth(1).unwrap_or_else(|| panic!("no section {heading}"));
    let section = section.split("\n#").next().unwrap_or_default();
    section
        .lines()
        .filter_map(|l| l.strip_prefix("| `"))
        .filter_map(|l| l.split_once('`').map(|(k, _)| k.to_string()))
        .collect()
}

#[test]
fn docs_config_md_lists_every_key_and_unknown_keys_are_refused_at_every_level() {
    let doc = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/../../docs/config.md"))
        .unwrap();
    let cases = [
        ("zzz = 1\n", "## Keys"),
        ("[coupling.\"3-3\"]\nzzz = 1\n", "## Per-coupling keys"),
        ("[[cleaned]]\nat = \"3-3@1\"\nreason = \"r\"\nzzz = 1\n", "## Cleaned samples"),
    ];
    for (text, heading) in cases {
        let mut known = known_keys(text);
        let mut documented = documented_keys(&doc, heading);
        known.sort();
        documented.sort();
        assert_eq!(documented, known, "docs/config.md {heading} against FitConfig");
    }
    let e = toml::from_str::<FitConfig>("[coupling.\"3-3\"]\nodrer = 4\n").unwrap_err().to_string();
    assert!(
        e.contains("unknown field `odrer`, expected one of `wmin`, `wmax`, `order`, `drop`"),
        "{e}"
    );
    // The model file's options (JSON) are refused the same way.
    let e = serde_json::from_str::<FitConfig>(r#"{"coupling": {"3-3": {"odrer": 4}}}"#)
        .unwrap_err()
        .to_string();
    assert!(e.contains("unknown field `odrer`, expected one of `wmin`"), "{e}");
}

#[test]
fn bad_values_are_refused_with_the_value_named() {
    let err = |c: FitConfig| c.to_plan(6).unwrap_err().to_string();
    let with = |f: &dyn Fn(&mut FitConfig)| {
        let mut c = FitConfig::default();
        f(&mut c);
        c
    };
    assert_eq!(
        err(with(&|c| c.couplings = Some("3-x".into()))),
        "invalid coupling `3-x`: expected `i-k` with 1-based DOF numbers, e.g. 3-5"
    );
    assert_eq!(
        err(with(&|c| c.couplings = Some("7-7".into()))),
        "coupling 7-7 is out of range: the file has DOFs 1..6"
    );
    assert_eq!(
        err(with(&|c| {
            c.orders.insert("3-3".into(), 1);
        })),
        "invalid order `3-3=1`: expected `i-k=N` with N >= 2"
    );
    assert_eq!(
        err(with(&|c| c.drop = vec!["3-3".into()])),
        "invalid --drop `3-3`: expected `i-k@omega` or `*@omega`"
    );
    assert_eq!(
        err(with(&|c| c.drop = vec!["3-3@x".into()])),
        "invalid --drop `3-3@x`: `x` is not a frequency (expected a finite number > 0 rad/s)"
    );
    assert_eq!(
        err(with(&|c| c.max_order = Some(1))),
        "--max-order 1: the smallest radiation model has order 2"
    );
    assert_eq!(err(with(&|c| c.r2 = Some(1.5))), "--r2 1.5: expected a threshold in (0, 1]");
    assert_eq!(err(with(&|c| c.r2 = Some(f64::NAN))), "--r2 NaN: expected a threshold in (0, 1]");
    assert!(matches!(parse_coupling("0-1", 6), Err(ConfigError::CouplingOutOfRange { i: 0, .. })));
    let e = toml::from_str::<FitConfig>("passivity = \"always\"\n").unwrap_err().to_string();
    assert!(
        e.contains(
            "unknown variant `always`, expected one of `check`, `select`, `diagonal`, `enforce`"
        ),
        "{e}"
    );
    let e = toml::from_str::<FitConfig>("max_ordr = 3\n").unwrap_err().to_string();
    assert!(e.contains("unknown field `max_ordr`"), "{e}");
}

#[test]
fn loading_names_the_file() {
    let dir = tempfile::tempdir().unwrap();
    let missing = dir.path().join("none.toml");
    assert_eq!(FitConfig::load(&missing).unwrap_err(), ConfigError::Missing(missing.clone()));
    let bad = dir.path().join("bad.toml");
    std::fs::write(&bad, "r2 = \"high\"\n").unwrap();
    let err = FitConfig::load(&bad).unwrap_err().to_string();
    assert!(err.starts_with(&format!("{}: ", bad.display())), "{err}");
    let good = dir.path().join("good.TOML");
    std::fs::write(&good, "r2 = 0.98\n").unwrap();
    assert_eq!(FitConfig::load(&good).unwrap().r2, Some(0.98));
}

#[test]
fn numbers_outside_their_domain_are_refused_before_any_data() {
    let err = |text: &str| toml(text).check().unwrap_err().to_string();
    let cases = [
        ("rho = nan", "--rho NaN: expected a finite positive number"),
        ("rho = -5.0", "--rho -5: expected a finite positive number"),
        ("rho = 0.0", "--rho 0: expected a finite positive number"),
        ("ulen = inf", "--ulen inf: expected a finite positive number"),
        ("speed = nan", "--speed NaN: expected a finite number"),
        ("wmin = -1.0", "--wmin -1: expected a finite frequency >= 0 rad/s"),
        ("wmax = inf", "--wmax inf: expected a finite frequency >= 0 rad/s"),
        ("wmin = 2.0\nwmax = 1.0", "--wmax 1: expected a frequency above the lower bound"),
        ("max_order = 41", "--max-order 41: the largest order fdi fits is 40"),
        ("[orders]\n\"3-3\" = 99", "--order 3-3=99: the largest order fdi fits is 40"),
        (
            "drop = [\"*@inf\"]",
            "invalid --drop `*@inf`: `inf` is not a frequency (expected a finite number > 0 rad/s)",
        ),
        (
            "drop = [\"3-3@nan\"]",
            "invalid --drop `3-3@nan`: `nan` is not a frequency (expected a finite number > 0 rad/s)",
        ),
        (
            "drop = [\"3-3@0\"]",
            "invalid --drop `3-3@0`: `0` is not a frequency (expected a finite number > 0 rad/s)",
        ),
        (
            "[coupling.\"3-3\"]\ndrop = [nan]",
            "[coupling.\"3-3\"] drop NaN: expected a finite frequency > 0 rad/s",
        ),
        (
            "[coupling.\"3-3\"]\nwmin = nan",
            "[coupling.\"3-3\"] wmin NaN: expected a finite frequency >= 0 rad/s",
        ),
        (
            "[coupling.\"3-3\"]\norder = 50",
            "[coupling.\"3-3\"] order = 50: the largest order fdi fits is 40",
        ),
        (
            "[[cleaned]]\nat = \"3-3@inf\"\nreason = \"x\"",
            "invalid --drop `3-3@inf`: `inf` is not a frequency (expected a finite number > 0 rad/s)",
        ),
    ];
    for (text, want) in cases {
        assert_eq!(err(text), want, "{text}");
        // The plan refuses the same configuration with the same message.
        assert_eq!(toml(text).to_plan(6).unwrap_err().to_string(), want, "{text}");
    }
    // The limits themselves are accepted.
    toml("max_order = 40\nwmin = 0.0\nwmax = 3.0\nrho = 1000.0\nspeed = -2.0").check().unwrap();
}

#[test]
fn recorded_cleaning_replays_with_its_reasons() {
    let c = toml(
        "auto_clean = false\n[[cleaned]]\nat = \"3-3@0.5\"\nreason = \"auto-clean: spike in B\"\n",
    );
    let plan = c.to_plan(6).unwrap();
    assert!(!plan.auto_clean);
    let d = &plan.drops[0];
    assert_eq!(
        (d.coupling, d.omega, d.reason.as_deref()),
        (Some((2, 2)), 0.5, Some("auto-clean: spike in B"))
    );
    // A wildcard cannot be a recorded cleaning: those name their coupling.
    let e = toml("[[cleaned]]\nat = \"*@0.5\"\nreason = \"x\"\n").to_plan(6).unwrap_err();
    assert_eq!(
        e.to_string(),
        "invalid coupling `*`: expected `i-k` with 1-based DOF numbers, e.g. 3-5"
    );
}

#[test]
fn a_directory_is_not_a_configuration() {
    let dir = tempfile::tempdir().unwrap();
    assert_eq!(
        FitConfig::load(dir.path()).unwrap_err(),
        ConfigError::Directory(dir.path().to_path_buf())
    );
}

/// `--config M.JSON` and `m.MSGPACK` are model files whatever the case of the extension.
/// See: "Hostile and degenerate input", byte-order mark and extension case.
#[test]
fn model_file_extensions_are_case_insensitive() {
    let dir = tempfile::tempdir().unwrap();
    for name in ["M.JSON", "m.MSGPACK", "m.Mpk"] {
        let path = dir.path().join(name);
        // Not a model file: the error says which reader was tried.
        std::fs::write(&path, b"r2 = 0.98\n").unwrap();
        let err = FitConfig::load(&path).unwrap_err();
        assert!(matches!(err, ConfigError::Read(_)), "{name}: {err}");
    }
}
