//! The trait that eomgen-generated models implement, and the state layout
//! rules it relies on.

use crate::linalg::{cholesky_solve, mat_vec};
use crate::rotation::quat_derivative;

/// Compile-time-sized multibody dynamics: what the generator emits as
/// `impl eomgen_runtime::Dynamics<NQ, NV, NU> for Model`.
///
/// Fixed-size arrays keep it `no_std` and allocation-free; it is not
/// object-safe (associated consts), so code that only knows the sizes at run
/// time uses [`System`](crate::System) through [`DynamicsSystem`](crate::DynamicsSystem).
///
/// # Conventions
///
/// These are those of the model file format (docs/model-format.md in the
/// eomgen sources says the same at length).
///
/// - **Equations of motion**: `M(q) v̇ + h(q, v) = Q(q, v, u)`. `h` holds the
///   Coriolis, centrifugal, gyroscopic and gravity terms, `Q` the joint inputs,
///   springs, dampers and external loads.
/// - **State** `x = [q, v]`. Joints contribute coordinates in model-file order:
///   revolute: angle (rad) / rate; prismatic: displacement (m) / rate;
///   spherical: quaternion of the joint's outer frame `F_JO` w.r.t. its inner
///   frame `F_JI` / angular velocity of the child relative to the parent in
///   `F_JO`; free: position of `F_JO`'s origin in `F_JI` (3) then the quaternion
///   (4) / velocity of that origin in `F_JI` (3) then angular velocity in `F_JO`
///   (3); fixed: none. So `NQ = NV + (number of quaternions)` and `q̇ = v`
///   except for quaternions ([`qdot_from_layout`]).
/// - **Quaternions** are scalar-last `[qx, qy, qz, qs]`, Hamilton product, and
///   map child to parent coordinates: `R_{parent,child} = R(q)`.
///   `q̇ = ½ q ⊗ [ω, 0]` with `ω` in the child frame. Integrators keep them
///   at unit norm ([`normalize_quaternions`](crate::normalize_quaternions)).
/// - **Frames**: `world` is the inertial frame. Energies, momenta and body
///   positions are inertial; the angular momentum is about the inertial origin.
/// - **Inputs** `u`: one per actuated revolute or prismatic joint (file order),
///   then the loads (file order: a force along its body-fixed direction, one
///   input; a torque in body axes, three). A joint input is the generalized force
///   conjugate to its coordinate: positive `u` accelerates `q` positively, the
///   motor applying `+u·axis` to the child and `−u·axis` to the parent.
/// - **Units**: SI (kg, m, s, rad, N, N m).
///
/// # Provided methods
///
/// `forward_dynamics` (Cholesky solve of `M v̇ = Q − h`), `qdot` (the layout
/// rule) and `kinetic_energy` (`½ vᵀ M v`) have default bodies; generated code
/// overrides them with faster or independent code (an independent
/// `kinetic_energy` from the body velocities is a check of `M`).
/// `forward_dynamics` cannot return an error through its array signature: a
/// mass matrix that is not positive definite yields NaN entries, which the
/// integrators report as a non-finite state.
pub trait Dynamics<const NQ: usize, const NV: usize, const NU: usize> {
    /// Generated struct of the symbolic parameters (defaults = model file values).
    type Params;
    /// Model name (`name` in the model file).
    const NAME: &'static str;
    /// `<joint>.<coordinate>` of every entry of `q`.
    const Q_NAMES: [&'static str; NQ];
    /// `<joint>.<coordinate>` of every entry of `v`.
    const V_NAMES: [&'static str; NV];
    /// Input names in `u` order.
    const U_NAMES: [&'static str; NU];
    /// Start index in `q` of every quaternion `[qx, qy, qz, qs]`, ascending
    /// (free joint: its first q index + 3; spherical: its first q index).
    const QUATERNIONS: &'static [usize];

    /// The symbolic parameters this model value evaluates with.
    fn params(&self) -> &Self::Params;
    /// The parameters, to change in place (parameter sweeps, identification).
    fn params_mut(&mut self) -> &mut Self::Params;

    /// Mass matrix `M(q)`, symmetric positive definite.
    fn mass_matrix(&self, q: &[f64; NQ]) -> [[f64; NV]; NV];
    /// `h(q, v)`: Coriolis, centrifugal, gyroscopic and gravity terms.
    fn bias(&self, q: &[f64; NQ], v: &[f64; NV]) -> [f64; NV];
    /// `Q(q, v, u)`: joint inputs, springs, dampers and loads.
    fn generalized_forces(&self, q: &[f64; NQ], v: &[f64; NV], u: &[f64; NU]) -> [f64; NV];

    /// `v̇ = M⁻¹ (Q − h)`. NaN entries if `M` is not positive definite.
    fn forward_dynamics(&self, q: &[f64; NQ], v: &[f64; NV], u: &[f64; NU]) -> [f64; NV] {
        let h = self.bias(q, v);
        let f = self.generalized_forces(q, v, u);
        let rhs: [f64; NV] = core::array::from_fn(|i| f[i] - h[i]);
        cholesky_solve(self.mass_matrix(q), rhs).unwrap_or([f64::NAN; NV])
    }

    /// `q̇(q, v)`: see [`qdot_from_layout`].
    fn qdot(&self, q: &[f64; NQ], v: &[f64; NV]) -> [f64; NQ] {
        let mut qd = [0.0; NQ];
        qdot_from_layout(Self::QUATERNIONS, q, v, &mut qd);
        qd
    }

    /// Kinetic energy, default `½ vᵀ M(q) v`.
    fn kinetic_energy(&self, q: &[f64; NQ], v: &[f64; NV]) -> f64 {
        let mv = mat_vec(&self.mass_matrix(q), v);
        0.5 * mv.iter().zip(v).map(|(a, b)| a * b).sum::<f64>()
    }
    /// Potential energy of gravity and springs (zero at the springs' rest positions).
    fn potential_energy(&self, q: &[f64; NQ]) -> f64;
    /// Total linear momentum, inertial frame.
    fn linear_momentum(&self, q: &[f64; NQ], v: &[f64; NV]) -> [f64; 3];
    /// Total angular momentum about the inertial origin, inertial frame.
    fn angular_momentum(&self, q: &[f64; NQ], v: &[f64; NV]) -> [f64; 3];
}

/// Partial derivatives of the dynamics, for MPC, iLQR/DDP and estimation:
/// what the generator emits as `impl eomgen_runtime::DynamicsDerivatives<NQ,
/// NV, NU> for Model` when the functions `forward_dynamics_derivatives` and
/// `inverse_dynamics_derivatives` are selected (they are opt-in). Exact
/// symbolic derivatives, no finite differences; no default bodies.
///
/// Positions are differentiated on the **tangent space** (`NV` columns): a
/// revolute, prismatic or free-joint position coordinate directly, a
/// quaternion `q0` by a 3-parameter attitude error `δθ` in its child frame,
/// `q = q0 ⊗ [δθ/2, 1]` (docs/model-format.md, "Linearization"). Rows are
/// indexed like `v̇` (or `τ`). The generated inherent `linearize(q, v, u)`
/// assembles `(A, B)` of `x̃' = A x̃ + B ũ` on `x̃ = [δq̃, v]` (`2 NV` states).
pub trait DynamicsDerivatives<const NQ: usize, const NV: usize, const NU: usize> {
    /// `(∂v̇/∂q̃, ∂v̇/∂v, ∂v̇/∂u)` of forward dynamics at `(q, v, u)`.
    #[allow(clippy::type_complexity)]
    fn forward_dynamics_derivatives(
        &self,
        q: &[f64; NQ],
        v: &[f64; NV],
        u: &[f64; NU],
    ) -> ([[f64; NV]; NV], [[f64; NV]; NV], [[f64; NU]; NV]);

    /// `(∂τ/∂q̃, ∂τ/∂v)` of inverse dynamics `τ = M v̇ + h` at `(q, v, v̇)`
    /// (`∂τ/∂v̇` is the mass matrix).
    fn inverse_dynamics_derivatives(
        &self,
        q: &[f64; NQ],
        v: &[f64; NV],
        vdot: &[f64; NV],
    ) -> ([[f64; NV]; NV], [[f64; NV]; NV]);
}

/// `q̇` from the contract's state layout: every coordinate that is not part of a
/// quaternion has `q̇ = v` at the matching velocity index (revolute/prismatic
/// rates, a free joint's origin velocity in F_JI), and a quaternion at q index
/// `k` has `q̇ = ½ Ω(ω) q` (thesis eq. 3.42) with `ω = v[k' .. k'+3]`, `k'` = `k`
/// minus the number of quaternions before it. `quaternions` must be ascending and
/// `q.len() == v.len() + quaternions.len()`; otherwise `qdot` is filled with NaN.
pub fn qdot_from_layout(quaternions: &[usize], q: &[f64], v: &[f64], qdot: &mut [f64]) {
    if q.len() != v.len() + quaternions.len() || qdot.len() != q.len() {
        qdot.fill(f64::NAN);
        return;
    }
    let (mut iq, mut iv) = (0, 0);
    let mut next_quat = quaternions.iter().copied().peekable();
    while iq < q.len() {
        if next_quat.peek() == Some(&iq) {
            next_quat.next();
            if iq + 4 > q.len() || iv + 3 > v.len() {
                qdot.fill(f64::NAN);
                return;
            }
            let quat = [q[iq], q[iq + 1], q[iq + 2], q[iq + 3]];
            let w = [v[iv], v[iv + 1], v[iv + 2]];
            qdot[iq..iq + 4].copy_from_slice(&quat_derivative(&quat, &w));
            iq += 4;
            iv += 3;
        } else {
            if iv >= v.len() {
                qdot.fill(f64::NAN);
                return;
            }
            qdot[iq] = v[iv];
            iq += 1;
            iv += 1;
        }
    }
}

/// What is wrong with a model's declared layout (see [`check_layout`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum LayoutError {
    /// `NQ != NV + QUATERNIONS.len()`.
    SizeMismatch {
        /// Declared `NQ`.
        nq: usize,
        /// Declared `NV`.
        nv: usize,
        /// Number of declared quaternions.
        quaternions: usize,
    },
    /// A quaternion start index is out of order, overlaps the previous one, or
    /// does not fit in `q`.
    BadQuaternionIndex {
        /// The offending start index.
        index: usize,
    },
}

impl core::fmt::Display for LayoutError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match self {
            Self::SizeMismatch {
                nq,
                nv,
                quaternions,
            } => {
                write!(f, "nq = {nq} but nv + quaternions = {nv} + {quaternions}")
            }
            Self::BadQuaternionIndex { index } => {
                write!(f, "quaternion start index {index} is invalid")
            }
        }
    }
}

/// Checks the layout constants of a [`Dynamics`] implementation against the
/// contract: `NQ = NV + (number of quaternions)`, quaternion start indices
/// ascending, non-overlapping and inside `q`. Generated code's tests call it.
pub fn check_layout<M, const NQ: usize, const NV: usize, const NU: usize>()
-> Result<(), LayoutError>
where
    M: Dynamics<NQ, NV, NU>,
{
    check_layout_of(NQ, NV, M::QUATERNIONS)
}

/// [`check_layout`] for run-time sizes.
pub fn check_layout_of(nq: usize, nv: usize, quaternions: &[usize]) -> Result<(), LayoutError> {
    if nq != nv + quaternions.len() {
        return Err(LayoutError::SizeMismatch {
            nq,
            nv,
            quaternions: quaternions.len(),
        });
    }
    let mut free_from = 0;
    for &k in quaternions {
        if k < free_from || k + 4 > nq {
            return Err(LayoutError::BadQuaternionIndex { index: k });
        }
        free_from = k + 4;
    }
    Ok(())
}
