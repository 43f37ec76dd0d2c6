//! Workspace integration tests: repository tidiness and snapshots of real couplings.

mod couplings;
mod dirty;
mod tidy;
