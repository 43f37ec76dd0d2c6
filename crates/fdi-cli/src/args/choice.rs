//! Value parsers of enum-valued flags, built from the libraries' [`Choice`] lists: the words
//! and their help come from one place, and `--help` lists them as clap's own enums would.

use clap::builder::{PossibleValue, PossibleValuesParser, TypedValueParser};
use fdi_io::Format;
use fdi_io::config::Choice;

/// The parser of a flag whose values are the words of `T`.
pub(crate) fn parser<T: Choice>() -> impl TypedValueParser<Value = T> {
    PossibleValuesParser::new(T::ALL.iter().map(|v| PossibleValue::new(v.word()).help(v.help())))
        .map(|word| T::from_word(&word).expect("clap accepts only the possible values"))
}

/// `--format`: a reader's name, or `auto` for detection.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) struct InputFormat(pub(crate) Option<Format>);

/// The parser of `--format`.
pub(crate) fn input_format() -> impl TypedValueParser<Value = InputFormat> {
    let auto = PossibleValue::new("auto").help("Detect from content and extension");
    let named = Format::ALL.iter().map(|f| PossibleValue::new(f.word()).help(f.help()));
    PossibleValuesParser::new(std::iter::once(auto).chain(named))
        .map(|word| InputFormat(Format::from_word(&word)))
}
