//! The derived equations evaluated without compiling: one [`Tape`] per
//! function of [`crate::outputs`], the same expressions the Rust emitter
//! prints (`eomgen eval`, `eomgen simulate` on models that are not compiled in).
//!
//! All buffers are allocated at construction; evaluating allocates nothing,
//! except [`Interpreted::joint_reactions`] (a `vdot` buffer) and
//! [`Interpreted::evaluate`] (its result).

use eomgen_runtime::System;

use crate::derive::Derived;
use crate::model::{Model, Parameter};
use crate::outputs::{Function, Outputs, quaternion_offsets};
use crate::symbolic::{Env, Tape};

/// Bad arguments to an [`Interpreted`] model.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum InterpError {
    /// A state, input or output slice has the wrong length.
    #[error("{what} has {got} entries, the model `{model}` needs {expected}")]
    Length {
        /// The model's name.
        model: String,
        /// Which slice (`q`, `v`, `u`, `bias output`, ...).
        what: &'static str,
        /// The length the model needs.
        expected: usize,
        /// The length passed.
        got: usize,
    },
    /// No symbolic parameter has this path or field name.
    #[error("unknown symbolic parameter `{0}`")]
    UnknownParameter(String),
    /// A parameter value that is NaN or infinite.
    #[error("parameter `{name}` = {value} is not finite")]
    NonFiniteParameter {
        /// The name as passed to [`Interpreted::set_param`].
        name: String,
        /// The rejected value.
        value: f64,
    },
}

/// Every quantity `eomgen eval` prints, at one state.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Evaluation {
    /// `M(q)`, nv rows of nv.
    pub mass_matrix: Vec<Vec<f64>>,
    /// `h(q, v)`: Coriolis, centrifugal, gyroscopic and gravity terms (nv).
    pub bias: Vec<f64>,
    /// `Q(q, v, u)`: joint inputs, springs, dampers and loads (nv).
    pub generalized_forces: Vec<f64>,
    /// Forward dynamics `M^-1 (Q - h)`.
    pub vdot: Vec<f64>,
    /// `q̇(q, v)` (nq).
    pub qdot: Vec<f64>,
    /// Kinetic energy (J).
    pub kinetic_energy: f64,
    /// Potential energy of gravity and springs (J, zero at the springs' rest positions).
    pub potential_energy: f64,
    /// Total linear momentum, inertial frame (kg m/s).
    pub linear_momentum: [f64; 3],
    /// Total angular momentum about the inertial origin, inertial frame (kg m²/s).
    pub angular_momentum: [f64; 3],
    /// System centre of mass, inertial frame.
    pub com: [f64; 3],
    /// Per joint `[fx, fy, fz, tx, ty, tz]`: what the parent transmits to the
    /// child, at the origin of `F_JO`, in `F_JO` axes (docs/model-format.md).
    pub joint_reactions: Vec<[f64; 6]>,
}

/// A derived model evaluated by tapes.
#[derive(Debug, Clone)]
pub struct Interpreted {
    name: String,
    nq: usize,
    nv: usize,
    nu: usize,
    quaternions: Vec<usize>,
    q_names: Vec<String>,
    v_names: Vec<String>,
    u_names: Vec<String>,
    parameters: Vec<Parameter>,
    /// Current values of the symbolic parameters (`Sym::P` order).
    values: Vec<f64>,
    mass_matrix: Tape,
    bias: Tape,
    generalized_forces: Tape,
    vdot: Tape,
    qdot: Tape,
    kinetic_energy: Tape,
    potential_energy: Tape,
    linear_momentum: Tape,
    angular_momentum: Tape,
    com: Tape,
    joint_reactions: Tape,
    scratch: Vec<f64>,
}

impl Interpreted {
    /// Derive `model` and build its tapes.
    pub fn new(model: &Model) -> Interpreted {
        Interpreted::from_derived(&crate::derive::derive(model))
    }

    /// Build the tapes of an already derived model; parameter values start at
    /// the model file's values.
    pub fn from_derived(d: &Derived) -> Interpreted {
        let m: &Model = &d.model;
        let outputs = Outputs::new(d);
        // `ForwardDynamics`: the same route as the generated `Dynamics::forward_dynamics`.
        let tapes = [
            Function::MassMatrix,
            Function::Bias,
            Function::GeneralizedForces,
            Function::ForwardDynamics,
            Function::Qdot,
            Function::KineticEnergy,
            Function::PotentialEnergy,
            Function::LinearMomentum,
            Function::AngularMomentum,
            Function::CenterOfMass,
            Function::JointReactionsAt,
        ]
        .map(|f| Tape::new(&d.ctx, &outputs.exprs(f)));
        let scratch_len = tapes.iter().map(Tape::scratch_len).max().unwrap_or(0);
        let [
            mass_matrix,
            bias,
            generalized_forces,
            vdot,
            qdot,
            kinetic_energy,
            potential_energy,
            linear_momentum,
            angular_momentum,
            com,
            joint_reactions,
        ] = tapes;
        Interpreted {
            name: m.name.clone(),
            nq: m.nq(),
            nv: m.nv(),
            nu: m.nu(),
            quaternions: quaternion_offsets(m),
            q_names: m.q_names(),
            v_names: m.v_names(),
            u_names: m.u_names(),
            values: d.params.iter().map(|p| p.value).collect(),
            parameters: d.params.clone(),
            mass_matrix,
            bias,
            generalized_forces,
            vdot,
            qdot,
            kinetic_energy,
            potential_energy,
            linear_momentum,
            angular_momentum,
            com,
            joint_reactions,
            scratch: Vec::with_capacity(scratch_len),
        }
    }

    /// The model's name (`name` in the model file).
    pub fn name(&self) -> &str {
        &self.name
    }
    /// Number of position coordinates (length of `q`).
    pub fn nq(&self) -> usize {
        self.nq
    }
    /// Number of velocity coordinates (length of `v`).
    pub fn nv(&self) -> usize {
        self.nv
    }
    /// Number of inputs (length of `u`).
    pub fn nu(&self) -> usize {
        self.nu
    }
    /// Start index in `q` of every quaternion `[qx, qy, qz, qs]`, ascending.
    pub fn quaternions(&self) -> &[usize] {
        &self.quaternions
    }

    /// The symbolic parameters, in the order of [`Interpreted::param_values`].
    pub fn parameters(&self) -> &[Parameter] {
        &self.parameters
    }

    /// Current values of the symbolic parameters, in [`Interpreted::parameters`] order.
    pub fn param_values(&self) -> &[f64] {
        &self.values
    }

    /// Set a symbolic parameter by its path (`bus.mass`) or field name (`bus_mass`).
    pub fn set_param(&mut self, name: &str, value: f64) -> Result<(), InterpError> {
        if !value.is_finite() {
            return Err(InterpError::NonFiniteParameter { name: name.to_string(), value });
        }
        let i = self
            .parameters
            .iter()
            .position(|p| p.path == name || p.ident == name)
            .ok_or_else(|| InterpError::UnknownParameter(name.to_string()))?;
        self.values[i] = value;
        Ok(())
    }

    fn check(&self, what: &'static str, got: usize, expected: usize) -> Result<(), InterpError> {
        if got == expected {
            Ok(())
        } else {
            Err(InterpError::Length { model: self.name.clone(), what, expected, got })
        }
    }

    fn check_state(&self, q: &[f64], v: Option<&[f64]>, u: Option<&[f64]>) -> Result<(), InterpError> {
        self.check("q", q.len(), self.nq)?;
        if let Some(v) = v {
            self.check("v", v.len(), self.nv)?;
        }
        if let Some(u) = u {
            self.check("u", u.len(), self.nu)?;
        }
        Ok(())
    }

    /// Evaluate `tape` (no allocation once `scratch` has grown to its size).
    fn run(tape: &Tape, scratch: &mut Vec<f64>, env: &Env, out: &mut [f64]) {
        tape.eval_with(env, scratch, out);
    }

    /// `M(q)` row-major into `out` (nv * nv entries).
    pub fn mass_matrix(&mut self, q: &[f64], out: &mut [f64]) -> Result<(), InterpError> {
        self.check_state(q, None, None)?;
        self.check("mass matrix output", out.len(), self.nv * self.nv)?;
        let env = Env { q, p: &self.values, ..Env::default() };
        Self::run(&self.mass_matrix, &mut self.scratch, &env, out);
        Ok(())
    }

    /// `h(q, v)` into `out` (nv).
    pub fn bias(&mut self, q: &[f64], v: &[f64], out: &mut [f64]) -> Result<(), InterpError> {
        self.check_state(q, Some(v), None)?;
        self.check("bias output", out.len(), self.nv)?;
        let env = Env { q, v, p: &self.values, ..Env::default() };
        Self::run(&self.bias, &mut self.scratch, &env, out);
        Ok(())
    }

    /// `Q(q, v, u)` into `out` (nv).
    pub fn generalized_forces(&mut self, q: &[f64], v: &[f64], u: &[f64], out: &mut [f64]) -> Result<(), InterpError> {
        self.check_state(q, Some(v), Some(u))?;
        self.check("generalized forces output", out.len(), self.nv)?;
        let env = Env { q, v, u, p: &self.values, ..Env::default() };
        Self::run(&self.generalized_forces, &mut self.scratch, &env, out);
        Ok(())
    }

    /// `vdot = M^-1 (Q - h)` into `out` (nv).
    pub fn vdot(&mut self, q: &[f64], v: &[f64], u: &[f64], out: &mut [f64]) -> Result<(), InterpError> {
        self.check_state(q, Some(v), Some(u))?;
        self.check("vdot output", out.len(), self.nv)?;
        let env = Env { q, v, u, p: &self.values, ..Env::default() };
        Self::run(&self.vdot, &mut self.scratch, &env, out);
        Ok(())
    }

    /// `qdot(q, v)` into `out` (nq).
    pub fn qdot(&mut self, q: &[f64], v: &[f64], out: &mut [f64]) -> Result<(), InterpError> {
        self.check_state(q, Some(v), None)?;
        self.check("qdot output", out.len(), self.nq)?;
        let env = Env { q, v, p: &self.values, ..Env::default() };
        Self::run(&self.qdot, &mut self.scratch, &env, out);
        Ok(())
    }

    /// Kinetic energy (J).
    pub fn kinetic_energy(&mut self, q: &[f64], v: &[f64]) -> Result<f64, InterpError> {
        self.check_state(q, Some(v), None)?;
        let env = Env { q, v, p: &self.values, ..Env::default() };
        let mut out = [0.0];
        Self::run(&self.kinetic_energy, &mut self.scratch, &env, &mut out);
        Ok(out[0])
    }

    /// Potential energy of gravity and springs (J, zero at the springs' rest positions).
    pub fn potential_energy(&mut self, q: &[f64]) -> Result<f64, InterpError> {
        self.check_state(q, None, None)?;
        let env = Env { q, p: &self.values, ..Env::default() };
        let mut out = [0.0];
        Self::run(&self.potential_energy, &mut self.scratch, &env, &mut out);
        Ok(out[0])
    }

    /// Total linear momentum, inertial frame.
    pub fn linear_momentum(&mut self, q: &[f64], v: &[f64]) -> Result<[f64; 3], InterpError> {
        self.check_state(q, Some(v), None)?;
        let env = Env { q, v, p: &self.values, ..Env::default() };
        let mut out = [0.0; 3];
        Self::run(&self.linear_momentum, &mut self.scratch, &env, &mut out);
        Ok(out)
    }

    /// Total angular momentum about the inertial origin, inertial frame.
    pub fn angular_momentum(&mut self, q: &[f64], v: &[f64]) -> Result<[f64; 3], InterpError> {
        self.check_state(q, Some(v), None)?;
        let env = Env { q, v, p: &self.values, ..Env::default() };
        let mut out = [0.0; 3];
        Self::run(&self.angular_momentum, &mut self.scratch, &env, &mut out);
        Ok(out)
    }

    /// System centre of mass, inertial frame.
    pub fn com(&mut self, q: &[f64]) -> Result<[f64; 3], InterpError> {
        self.check_state(q, None, None)?;
        let env = Env { q, p: &self.values, ..Env::default() };
        let mut out = [0.0; 3];
        Self::run(&self.com, &mut self.scratch, &env, &mut out);
        Ok(out)
    }

    /// Joint reactions into `out`, 6 per joint (`[fx, fy, fz, tx, ty, tz]` as in
    /// [`Evaluation::joint_reactions`]), at the accelerations of [`Interpreted::vdot`]
    /// (computed here, in an allocated buffer).
    pub fn joint_reactions(&mut self, q: &[f64], v: &[f64], u: &[f64], out: &mut [f64]) -> Result<(), InterpError> {
        self.check_state(q, Some(v), Some(u))?;
        self.check("joint reactions output", out.len(), self.joint_reactions.num_outputs())?;
        let mut vdot = vec![0.0; self.nv];
        self.vdot(q, v, u, &mut vdot)?;
        let env = Env { q, v, u, p: &self.values, a: &vdot };
        Self::run(&self.joint_reactions, &mut self.scratch, &env, out);
        Ok(())
    }

    /// Everything at once (allocates the result; for reports, not inner loops).
    pub fn evaluate(&mut self, q: &[f64], v: &[f64], u: &[f64]) -> Result<Evaluation, InterpError> {
        self.check_state(q, Some(v), Some(u))?;
        let (nq, nv) = (self.nq, self.nv);
        let mut m = vec![0.0; nv * nv];
        self.mass_matrix(q, &mut m)?;
        let mut bias = vec![0.0; nv];
        self.bias(q, v, &mut bias)?;
        let mut forces = vec![0.0; nv];
        self.generalized_forces(q, v, u, &mut forces)?;
        let mut vdot = vec![0.0; nv];
        self.vdot(q, v, u, &mut vdot)?;
        let mut qdot = vec![0.0; nq];
        self.qdot(q, v, &mut qdot)?;
        Ok(Evaluation {
            mass_matrix: if nv == 0 { Vec::new() } else { m.chunks(nv).map(<[f64]>::to_vec).collect() },
            bias,
            generalized_forces: forces,
            vdot,
            qdot,
            kinetic_energy: self.kinetic_energy(q, v)?,
            potential_energy: self.potential_energy(q)?,
            linear_momentum: self.linear_momentum(q, v)?,
            angular_momentum: self.angular_momentum(q, v)?,
            com: self.com(q)?,
            joint_reactions: {
                let mut flat = vec![0.0; self.joint_reactions.num_outputs()];
                self.joint_reactions(q, v, u, &mut flat)?;
                flat.chunks(6).map(|c| [c[0], c[1], c[2], c[3], c[4], c[5]]).collect()
            },
        })
    }
}

/// Run-time-sized view for the integrators: `x = [q, v]`, `dx = [q̇, v̇]`.
/// Wrong slice lengths give NaN, as the trait asks.
impl System for Interpreted {
    fn name(&self) -> &str {
        &self.name
    }
    fn nq(&self) -> usize {
        self.nq
    }
    fn nv(&self) -> usize {
        self.nv
    }
    fn nu(&self) -> usize {
        self.nu
    }
    fn quaternions(&self) -> &[usize] {
        &self.quaternions
    }
    fn q_name(&self, i: usize) -> Option<&str> {
        self.q_names.get(i).map(String::as_str)
    }
    fn v_name(&self, i: usize) -> Option<&str> {
        self.v_names.get(i).map(String::as_str)
    }
    fn u_name(&self, i: usize) -> Option<&str> {
        self.u_names.get(i).map(String::as_str)
    }
    fn derivative(&mut self, x: &[f64], u: &[f64], dx: &mut [f64]) {
        let (nq, nv) = (self.nq, self.nv);
        if x.len() != nq + nv || dx.len() != nq + nv || u.len() != self.nu {
            dx.fill(f64::NAN);
            return;
        }
        let (q, v) = x.split_at(nq);
        let (dq, dv) = dx.split_at_mut(nq);
        let env = Env { q, v, u, p: &self.values, ..Env::default() };
        Self::run(&self.qdot, &mut self.scratch, &env, dq);
        Self::run(&self.vdot, &mut self.scratch, &env, dv);
    }
    fn kinetic_energy(&mut self, x: &[f64]) -> f64 {
        match x.split_at_checked(self.nq) {
            Some((q, v)) => Interpreted::kinetic_energy(self, q, v).unwrap_or(f64::NAN),
            None => f64::NAN,
        }
    }
    fn potential_energy(&mut self, x: &[f64]) -> f64 {
        match x.split_at_checked(self.nq) {
            Some((q, v)) if v.len() == self.nv => Interpreted::potential_energy(self, q).unwrap_or(f64::NAN),
            _ => f64::NAN,
        }
    }
    fn linear_momentum(&mut self, x: &[f64]) -> [f64; 3] {
        match x.split_at_checked(self.nq) {
            Some((q, v)) => Interpreted::linear_momentum(self, q, v).unwrap_or([f64::NAN; 3]),
            None => [f64::NAN; 3],
        }
    }
    fn angular_momentum(&mut self, x: &[f64]) -> [f64; 3] {
        match x.split_at_checked(self.nq) {
            Some((q, v)) => Interpreted::angular_momentum(self, q, v).unwrap_or([f64::NAN; 3]),
            None => [f64::NAN; 3],
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn planar() -> Interpreted {
        let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../models/planar_2dof_manipulator.toml");
        Interpreted::new(&crate::model::load_file(path).expect("bundled model"))
    }

    #[test]
    fn wrong_lengths_are_errors_and_nan_through_system() {
        let mut m = planar();
        let mut out = [0.0; 2];
        let err = m.bias(&[0.0; 3], &[0.0; 2], &mut out).unwrap_err();
        assert_eq!(err, InterpError::Length { model: m.name().to_string(), what: "q", expected: 2, got: 3 });
        assert!(m.mass_matrix(&[0.0; 2], &mut out).is_err(), "M needs nv*nv outputs");
        let mut dx = [0.0; 4];
        System::derivative(&mut m, &[0.0; 3], &[0.0; 2], &mut dx);
        assert!(dx.iter().all(|x| x.is_nan()));
        assert!(System::kinetic_energy(&mut m, &[0.0; 1]).is_nan());
    }

    #[test]
    fn system_derivative_is_qdot_then_vdot() {
        let mut m = planar();
        let (q, v, u) = ([0.3, -0.2], [0.5, 1.5], [0.1, -0.2]);
        let mut dx = [0.0; 4];
        System::derivative(&mut m, &[q[0], q[1], v[0], v[1]], &u, &mut dx);
        let mut vdot = [0.0; 2];
        m.vdot(&q, &v, &u, &mut vdot).unwrap();
        assert_eq!(&dx[..2], &v, "revolute joints: qdot = v");
        assert_eq!(&dx[2..], &vdot);
        // Energy through System equals the direct call.
        let t = m.kinetic_energy(&q, &v).unwrap();
        assert_eq!(System::kinetic_energy(&mut m, &[q[0], q[1], v[0], v[1]]), t);
        assert!(t > 0.0);
    }

    #[test]
    fn parameters_by_path_or_field_name() {
        let mut m = planar();
        let i = m.parameters().iter().position(|p| p.path == "link2.mass").expect("symbolic in the file");
        let (q, v) = ([0.3, -0.2], [0.0, 0.0]);
        let mut before = [0.0; 4];
        m.mass_matrix(&q, &mut before).unwrap();
        m.set_param("link2_mass", 2.0 * m.param_values()[i]).unwrap();
        let mut after = [0.0; 4];
        m.mass_matrix(&q, &mut after).unwrap();
        assert!(after[3] > before[3]);
        assert!(matches!(m.set_param("link2.mass", f64::NAN), Err(InterpError::NonFiniteParameter { .. })));
        assert!(matches!(m.set_param("link7.mass", 1.0), Err(InterpError::UnknownParameter(_))));
        assert_eq!(m.potential_energy(&q).unwrap(), m.evaluate(&q, &v, &[0.0, 0.0]).unwrap().potential_energy);
    }
}
