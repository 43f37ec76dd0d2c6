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
    assert_eq!(plan.passivity, PassivityMode::Enforce);
    assert_eq!(serde_json::to_string(&FitConfig::default()).unwrap(), "{}");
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
        "invalid --drop `3-3@x`: `x` is not a frequency"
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
        e.contains("unknown variant `always`, expected one of `check`, `select`, `enforce`"),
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
