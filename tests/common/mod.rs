//! Helpers shared by the integration tests.

pub mod browser;
pub mod program;
pub mod rs274;
