//! fdi-fit (under construction).
