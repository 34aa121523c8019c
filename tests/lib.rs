//! integration tests (being written).
