//! obsblock-graph (being written).
