//! obsblock facade (being written).
