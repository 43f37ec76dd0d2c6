//! Readers of hydrodynamic-code output and writers of radiation models.
//!
//! Builds on fdi-radiation for the model types it writes; every reader produces one
//! [`HydroDatabase`] (dimensional SI, ascending frequencies, `(force, motion)` index order).
//! Errors are [`ReadError`]s that name the file and the line.

mod atomic;
pub mod capytaine;
pub mod convention;
pub mod csv;
pub mod database;
pub mod error;
pub mod hydrodyn;
pub mod mat;
pub mod model;
pub mod nemoh;
pub mod neutral;
mod read;
pub mod recon;
mod table;
#[cfg(test)]
mod testutil;
mod text;
pub mod veres;
pub mod wamit;

pub use atomic::write_atomic;
pub use database::{Coefficients, Format, HydroDatabase, Matrix, Source, Warning};
pub use error::{ReadError, ReadErrorKind};
pub use read::{ReadOptions, detect, read};
