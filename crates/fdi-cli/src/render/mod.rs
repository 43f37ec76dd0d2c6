//! Everything fdi shows a person: the fit table and notes.

pub(crate) mod table;
