//! Names of option enums: the error of their `FromStr` impls and the lookup they share.
//!
//! [`Method`](crate::Method) here, and the option enums of fdi-radiation and fdi-io (which
//! re-export [`UnknownName`]), each have `ALL`, `name()` (the command-line spelling),
//! `description()` (a one-line help) and `FromStr` (case-insensitive, through [`from_name`]),
//! so that a command line or a configuration file needs no mirror of them.

/// A name that is none of an enum's names.
///
/// ```
/// use fdi_fit::Method;
///
/// let err = "newton".parse::<Method>().unwrap_err();
/// assert_eq!(err.to_string(), "unknown method `newton`; expected one of: levy, sk, gn");
/// ```
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("unknown {what} `{given}`; expected one of: {}", expected.join(", "))]
pub struct UnknownName {
    /// What was being named (`method`, `format`, ...).
    pub what: &'static str,
    /// The text given.
    pub given: String,
    /// The valid names, in the enum's order.
    pub expected: Vec<&'static str>,
}

/// The value of `all` whose `name` is `given`, ignoring ASCII case (and surrounding spaces).
///
/// # Errors
///
/// [`UnknownName`] naming `what`, the text given and every valid name.
///
/// ```
/// use fdi_fit::{Method, from_name};
///
/// assert_eq!(from_name("method", " SK ", &Method::ALL, Method::name), Ok(Method::SanathananKoerner));
/// ```
pub fn from_name<T: Copy>(
    what: &'static str,
    given: &str,
    all: &[T],
    name: impl Fn(T) -> &'static str,
) -> Result<T, UnknownName> {
    let wanted = given.trim();
    all.iter().copied().find(|&v| name(v).eq_ignore_ascii_case(wanted)).ok_or_else(|| UnknownName {
        what,
        given: given.to_string(),
        expected: all.iter().map(|&v| name(v)).collect(),
    })
}
