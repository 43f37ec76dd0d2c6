//! fdi-testkit (under construction).
