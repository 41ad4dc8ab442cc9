//! eomgen: exact multibody equations of motion, derived symbolically by the
//! Newton-Euler approach (thesis ch. 2, 4, 5) and emitted as specialised Rust.
//!
//! Layers, bottom up: [`model`] (the validated model), [`symbolic`] (our own
//! expression DAG), [`derive`] (kinematics, direct and recursive dynamics),
//! [`emit`] (Rust, text, LaTeX).

pub mod model;
#[cfg(feature = "cli")]
pub mod cli;
#[cfg(feature = "cli")]
pub mod viz;
#[cfg(feature = "cli")]
pub mod import;
#[cfg(feature = "cli")]
pub mod report;
pub mod symbolic;
pub mod derive;
pub mod emit;
pub mod builder;
pub mod interp;
#[cfg(feature = "campaign")]
pub mod campaign;

pub use builder::{Builder, Error, generate_rust};
