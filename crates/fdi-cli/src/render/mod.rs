//! Everything fdi shows, as text: the renderers take plain data filled by the commands and
//! return strings, which the commands hand to [`crate::output`] (the only place that prints).
//!
//! - [`inspect`]: the text summary of `fdi inspect` (and the serializable view behind its
//!   `--json`), from [`fdi_radiation::survey`]'s checks.
//! - [`html`]: the self-contained HTML report of `fdi fit` and `fdi demo`, drawn with
//!   [`svg`]'s plots.
//! - [`table`]: the summary table and notes of `fdi fit`.
//! - [`fmt`]: the one significant-digit formatter every renderer uses, in a terminal and an
//!   HTML style.
//! - [`units`]: the SI units of added mass, damping, K(jω) and K(t) by coupling type.

pub(crate) mod fmt;
pub(crate) mod html;
pub(crate) mod inspect;
mod svg;
pub(crate) mod table;
pub(crate) mod units;

/// Escapes text for HTML content and attribute values (the report and its SVG plots).
fn escape(text: &str) -> String {
    let mut out = String::with_capacity(text.len());
    for c in text.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            '\'' => out.push_str("&#39;"),
            c => out.push(c),
        }
    }
    out
}
