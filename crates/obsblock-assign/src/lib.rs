//! obsblock-assign (being written).
