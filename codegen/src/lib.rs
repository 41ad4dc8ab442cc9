//! eomgen derives the exact equations of motion of multibody systems
//! (spacecraft with wheels, arms and hinged panels; robot arms) symbolically,
//! by the Newton-Euler approach, and emits them as specialised Rust that
//! depends only on [`eomgen_runtime`].
//!
//! # Example
//!
//! Generate a model file's dynamics at build time (`eomgen` as a
//! build-dependency with `default-features = false`, `eomgen-runtime` as a
//! dependency):
//!
//! ```no_run
//! // build.rs
//! fn main() -> Result<(), eomgen::Error> {
//!     eomgen::Builder::new()
//!         .model("planar_2dof_manipulator.toml")
//!         .generate()?; // writes $OUT_DIR/planar_2dof_manipulator.rs
//!     Ok(())
//! }
//! ```
//!
//! then include the module and use the model through [`eomgen_runtime::Dynamics`]:
//!
//! ```
//! // src/lib.rs
//! // pub mod planar_2dof_manipulator {
//! //     include!(concat!(env!("OUT_DIR"), "/planar_2dof_manipulator.rs"));
//! // }
//! # use eomgen_models::planar_2dof_manipulator; // the same module, from this workspace's models crate
//! use eomgen_runtime::Dynamics;
//! use planar_2dof_manipulator::Planar2dofManipulator;
//!
//! let arm = Planar2dofManipulator::new();
//! let (q, v) = ([0.3, -0.2], [0.0, 1.0]);
//! let m = arm.mass_matrix(&q);
//! assert!(m[0][0] > m[1][1] && m[1][1] > 0.0); // the shoulder carries both links
//! // Inverse dynamics of the generated recursive model undo the forward dynamics.
//! let u = [0.5, 0.0];
//! let vdot = arm.forward_dynamics(&q, &v, &u);
//! let tau = arm.inverse_dynamics(&q, &v, &vdot);
//! assert!((tau[0] - u[0]).abs() < 1e-9 && tau[1].abs() < 1e-9);
//! ```
//!
//! The same model can be built in Rust ([`model::Model::builder`]), checked,
//! shown and simulated from the command line (feature `cli`, the `eomgen`
//! binary), or evaluated without compiling ([`interp::Interpreted`]).
//!
//! # Layers
//!
//! Bottom up: [`model`] (the validated model), [`symbolic`] (the expression
//! DAG), [`derive`](mod@derive) (joint models in [`joint`], CRBA, RNEA, ABA, the
//! thesis's direct model), [`outputs`] (the table of generated functions),
//! [`emit`] (Rust, text, LaTeX), [`Builder`] (build scripts). With feature `cli`:
//! `cli`, `report`, `viz`, `import` and `schema` (JSON Schemas of the file
//! formats). [`ident`] holds the identifier rules every layer shares.

#![warn(missing_docs)]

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
#[cfg(feature = "cli")]
pub mod schema;
pub mod symbolic;
pub mod derive;
pub mod outputs;
pub mod emit;
pub mod builder;
pub mod interp;
pub mod number_format;
pub mod runtime_version;
#[cfg(feature = "campaign")]
pub mod campaign;

pub use builder::{Builder, Error, generate_rust};
