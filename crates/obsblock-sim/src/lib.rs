//! obsblock-sim (being written).
