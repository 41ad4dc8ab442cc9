//! eomgen: exact multibody equations of motion, derived symbolically by the
//! Newton-Euler approach (thesis ch. 2, 4, 5) and emitted as specialised Rust.
//!
//! Layers, bottom up: [`model`] (the validated model), [`symbolic`] (our own
//! expression DAG), [`derive`] (kinematics, direct and recursive dynamics),
//! [`outputs`] (the table of generated functions), [`emit`] (Rust, text,
//! LaTeX); [`ident`] holds the identifier rules every layer shares.

pub mod joint;
pub mod model;
pub mod text;
pub mod files;
#[cfg(feature = "cli")]
pub mod cli;
#[cfg(feature = "cli")]
pub mod viz;
#[cfg(feature = "cli")]
pub mod import;
#[cfg(feature = "cli")]
pub mod report;
pub mod ident;
pub mod symbolic;
pub mod derive;
pub mod outputs;
pub mod emit;
pub mod builder;
pub mod interp;

pub use builder::{Builder, Error, generate_rust};
