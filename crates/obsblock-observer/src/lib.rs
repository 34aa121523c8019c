//! obsblock-observer (being written).
