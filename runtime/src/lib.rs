//! Runtime for eomgen-generated multibody dynamics.
//!
//! - [`Dynamics`]: the compile-time-sized trait generated models implement
//!   (`no_std`, no allocation).
//! - [`System`]: the same model seen with run-time sizes (state `x = [q, v]`),
//!   with the [`DynamicsSystem`] adapter.
//! - [`rotation`]: DCM, 3-2-1 Euler angles, quaternions, axis-angle (thesis ch. 3).
//! - `integrate` (feature `std`): RK4, DOPRI5, DOP853.
//! - `simulate` (feature `std`): simulation driver, trajectories, CSV output.
//!
//! Conventions: docs/model-format.md (scalar-last Hamilton quaternions,
//! `R_{A,B}` maps B coordinates to A, 3-2-1 Euler angles).
//!
//! # Example: a hand-written pendulum
//!
//! What the generator emits looks like this (point mass `m` on a massless rod
//! of length `l`, revolute joint about z at the inertial origin, gravity −y):
//!
//! ```
//! use eomgen_runtime::{Dynamics, DynamicsSystem};
//! # #[cfg(feature = "std")] {
//! use eomgen_runtime::simulate::{simulate, Integrator, SimulationOptions};
//!
//! pub struct Params { pub m: f64, pub l: f64, pub g: f64 }
//! pub struct Pendulum { pub params: Params }
//!
//! impl Dynamics<1, 1, 1> for Pendulum {
//!     type Params = Params;
//!     const NAME: &'static str = "pendulum";
//!     const Q_NAMES: [&'static str; 1] = ["hinge.angle"];
//!     const V_NAMES: [&'static str; 1] = ["hinge.rate"];
//!     const U_NAMES: [&'static str; 1] = ["hinge.torque"];
//!     const QUATERNIONS: &'static [usize] = &[];
//!     fn params(&self) -> &Params { &self.params }
//!     fn params_mut(&mut self) -> &mut Params { &mut self.params }
//!     fn mass_matrix(&self, _q: &[f64; 1]) -> [[f64; 1]; 1] {
//!         let p = &self.params;
//!         [[p.m * p.l * p.l]]
//!     }
//!     fn bias(&self, q: &[f64; 1], _v: &[f64; 1]) -> [f64; 1] {
//!         let p = &self.params;
//!         [p.m * p.g * p.l * q[0].sin()]
//!     }
//!     fn generalized_forces(&self, _q: &[f64; 1], _v: &[f64; 1], u: &[f64; 1]) -> [f64; 1] { *u }
//!     fn potential_energy(&self, q: &[f64; 1]) -> f64 {
//!         let p = &self.params;
//!         -p.m * p.g * p.l * q[0].cos()
//!     }
//!     fn linear_momentum(&self, q: &[f64; 1], v: &[f64; 1]) -> [f64; 3] {
//!         let p = &self.params;
//!         [p.m * p.l * v[0] * q[0].cos(), p.m * p.l * v[0] * q[0].sin(), 0.0]
//!     }
//!     fn angular_momentum(&self, _q: &[f64; 1], v: &[f64; 1]) -> [f64; 3] {
//!         let p = &self.params;
//!         [0.0, 0.0, p.m * p.l * p.l * v[0]]
//!     }
//! }
//!
//! let mut sys = DynamicsSystem::new(Pendulum { params: Params { m: 2.0, l: 0.5, g: 9.81 } });
//! let options = SimulationOptions::new(10.0, Integrator::adaptive(1e-10)).with_output_interval(0.1);
//! let trajectory = simulate(&mut sys, &[1.0, 0.0], |_t, _x, u| u[0] = 0.0, &options).unwrap();
//! let summary = trajectory.summary();
//! assert_eq!(summary.samples, 101);
//! assert!(summary.energy.max_rel < 1e-8);
//! // trajectory.write_csv("pendulum.csv") writes t, hinge.angle, hinge.rate, hinge.torque, energies, momenta.
//! # }
//! ```
#![cfg_attr(not(feature = "std"), no_std)]

pub mod dynamics;
pub mod linalg;
pub mod rotation;
pub mod system;
pub mod version;

#[cfg(feature = "std")]
pub mod integrate;
#[cfg(feature = "std")]
pub mod simulate;

/// The math library of `no_std` generated code (`EmitOptions::no_std`):
/// it calls `eomgen_runtime::libm::{sin, cos, sqrt, pow}`, so the crate
/// including it needs no `libm` dependency of its own.
pub use libm;

pub use dynamics::{Dynamics, LayoutError, check_layout, check_layout_of, qdot_from_layout};
pub use system::{DynamicsSystem, System, normalize_quaternions, quaternion_norm_error};
