//! Integration tests of fdi-radiation through its public API. The development checks against
//! real hydrodynamic data run only where the shared data directory exists.

mod fpso;
