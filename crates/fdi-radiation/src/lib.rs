//! fdi-radiation (under construction).
