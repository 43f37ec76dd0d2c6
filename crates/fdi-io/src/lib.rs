//! fdi-io (under construction).
