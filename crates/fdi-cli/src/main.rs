//! The `fdi` command-line tool.

fn main() {}
