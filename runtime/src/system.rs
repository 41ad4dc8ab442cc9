//! Run-time-sized view of a model, for integrators, the simulation driver and
//! models that are interpreted rather than compiled (the CLI's `simulate`).

use crate::dynamics::Dynamics;

/// A mechanical system with state `x = [q, v]` (`nq + nv` entries) and inputs
/// `u` (`nu` entries); `derivative` gives `dx = [q̇, v̇]`.
///
/// Methods take `&mut self` so that an implementation may keep scratch buffers
/// (an interpreter evaluating a tape, say) without interior mutability. They
/// cannot fail: an implementation that cannot evaluate (wrong slice lengths,
/// singular mass matrix) writes NaN, which the integrators report as a
/// non-finite state. Callers pass slices of exactly `nx()`, `nu()` entries.
pub trait System {
    /// Model name, for reports.
    fn name(&self) -> &str {
        "system"
    }
    /// Number of position coordinates.
    fn nq(&self) -> usize;
    /// Number of velocity coordinates.
    fn nv(&self) -> usize;
    /// Number of inputs.
    fn nu(&self) -> usize;
    /// Length of the state `x = [q, v]`.
    fn nx(&self) -> usize {
        self.nq() + self.nv()
    }
    /// Start index in `q` (= in `x`) of every quaternion `[qx, qy, qz, qs]`.
    fn quaternions(&self) -> &[usize];
    /// `<joint>.<coordinate>` of `q[i]`, if known.
    fn q_name(&self, _i: usize) -> Option<&str> {
        None
    }
    /// `<joint>.<coordinate>` of `v[i]`, if known.
    fn v_name(&self, _i: usize) -> Option<&str> {
        None
    }
    /// Name of `u[i]`, if known.
    fn u_name(&self, _i: usize) -> Option<&str> {
        None
    }
    /// `dx = [q̇(q, v), v̇(q, v, u)]` for `x = [q, v]`.
    fn derivative(&mut self, x: &[f64], u: &[f64], dx: &mut [f64]);
    /// Kinetic energy at `x`.
    fn kinetic_energy(&mut self, x: &[f64]) -> f64;
    /// Potential energy at `x` (gravity and springs).
    fn potential_energy(&mut self, x: &[f64]) -> f64;
    /// Total mechanical energy, kinetic + potential.
    fn energy(&mut self, x: &[f64]) -> f64 {
        self.kinetic_energy(x) + self.potential_energy(x)
    }
    /// Total linear momentum, inertial frame.
    fn linear_momentum(&mut self, x: &[f64]) -> [f64; 3];
    /// Total angular momentum about the inertial origin, inertial frame.
    fn angular_momentum(&mut self, x: &[f64]) -> [f64; 3];
}

impl<S: System + ?Sized> System for &mut S {
    fn name(&self) -> &str {
        (**self).name()
    }
    fn nq(&self) -> usize {
        (**self).nq()
    }
    fn nv(&self) -> usize {
        (**self).nv()
    }
    fn nu(&self) -> usize {
        (**self).nu()
    }
    fn nx(&self) -> usize {
        (**self).nx()
    }
    fn quaternions(&self) -> &[usize] {
        (**self).quaternions()
    }
    fn q_name(&self, i: usize) -> Option<&str> {
        (**self).q_name(i)
    }
    fn v_name(&self, i: usize) -> Option<&str> {
        (**self).v_name(i)
    }
    fn u_name(&self, i: usize) -> Option<&str> {
        (**self).u_name(i)
    }
    fn derivative(&mut self, x: &[f64], u: &[f64], dx: &mut [f64]) {
        (**self).derivative(x, u, dx)
    }
    fn kinetic_energy(&mut self, x: &[f64]) -> f64 {
        (**self).kinetic_energy(x)
    }
    fn potential_energy(&mut self, x: &[f64]) -> f64 {
        (**self).potential_energy(x)
    }
    fn energy(&mut self, x: &[f64]) -> f64 {
        (**self).energy(x)
    }
    fn linear_momentum(&mut self, x: &[f64]) -> [f64; 3] {
        (**self).linear_momentum(x)
    }
    fn angular_momentum(&mut self, x: &[f64]) -> [f64; 3] {
        (**self).angular_momentum(x)
    }
}

/// Adapter from a compiled [`Dynamics`] model to [`System`] (state `x = [q, v]`,
/// `dx = [q̇, v̇]`). A blanket `impl System for M` is impossible because the
/// const parameters would be unconstrained, hence this wrapper:
/// `DynamicsSystem::new(model)` (the sizes are inferred from the model's impl).
#[derive(Debug, Clone)]
pub struct DynamicsSystem<M, const NQ: usize, const NV: usize, const NU: usize> {
    /// The wrapped model.
    pub model: M,
}

impl<M, const NQ: usize, const NV: usize, const NU: usize> DynamicsSystem<M, NQ, NV, NU>
where
    M: Dynamics<NQ, NV, NU>,
{
    /// Wraps `model`; its sizes are inferred from its `Dynamics` impl.
    pub fn new(model: M) -> Self {
        Self { model }
    }

    /// The wrapped model.
    pub fn into_inner(self) -> M {
        self.model
    }

    /// Splits `x = [q, v]` into fixed arrays; `None` if `x` has the wrong length.
    pub fn split_state(x: &[f64]) -> Option<([f64; NQ], [f64; NV])> {
        if x.len() != NQ + NV {
            return None;
        }
        let q: [f64; NQ] = x[..NQ].try_into().ok()?;
        let v: [f64; NV] = x[NQ..].try_into().ok()?;
        Some((q, v))
    }
}

impl<M, const NQ: usize, const NV: usize, const NU: usize> System for DynamicsSystem<M, NQ, NV, NU>
where
    M: Dynamics<NQ, NV, NU>,
{
    fn name(&self) -> &str {
        M::NAME
    }
    fn nq(&self) -> usize {
        NQ
    }
    fn nv(&self) -> usize {
        NV
    }
    fn nu(&self) -> usize {
        NU
    }
    fn quaternions(&self) -> &[usize] {
        M::QUATERNIONS
    }
    fn q_name(&self, i: usize) -> Option<&str> {
        M::Q_NAMES.get(i).copied()
    }
    fn v_name(&self, i: usize) -> Option<&str> {
        M::V_NAMES.get(i).copied()
    }
    fn u_name(&self, i: usize) -> Option<&str> {
        M::U_NAMES.get(i).copied()
    }
    fn derivative(&mut self, x: &[f64], u: &[f64], dx: &mut [f64]) {
        let (Some((q, v)), Ok(u), true) = (
            Self::split_state(x),
            <[f64; NU]>::try_from(u),
            dx.len() == NQ + NV,
        ) else {
            dx.fill(f64::NAN);
            return;
        };
        dx[..NQ].copy_from_slice(&self.model.qdot(&q, &v));
        dx[NQ..].copy_from_slice(&self.model.forward_dynamics(&q, &v, &u));
    }
    fn kinetic_energy(&mut self, x: &[f64]) -> f64 {
        Self::split_state(x).map_or(f64::NAN, |(q, v)| self.model.kinetic_energy(&q, &v))
    }
    fn potential_energy(&mut self, x: &[f64]) -> f64 {
        Self::split_state(x).map_or(f64::NAN, |(q, _)| self.model.potential_energy(&q))
    }
    fn linear_momentum(&mut self, x: &[f64]) -> [f64; 3] {
        Self::split_state(x).map_or([f64::NAN; 3], |(q, v)| self.model.linear_momentum(&q, &v))
    }
    fn angular_momentum(&mut self, x: &[f64]) -> [f64; 3] {
        Self::split_state(x).map_or([f64::NAN; 3], |(q, v)| self.model.angular_momentum(&q, &v))
    }
}

/// Rescales every quaternion of `x` to unit norm; returns the largest
/// `| |q| − 1 |` found before rescaling. A zero quaternion becomes the identity.
pub fn normalize_quaternions(x: &mut [f64], quaternions: &[usize]) -> f64 {
    let mut worst: f64 = 0.0;
    for &k in quaternions {
        let Some(slot) = x.get_mut(k..k + 4) else {
            continue;
        };
        let q = [slot[0], slot[1], slot[2], slot[3]];
        let n = crate::rotation::quat_norm(&q);
        worst = worst.max((n - 1.0).abs());
        slot.copy_from_slice(&crate::rotation::quat_normalize(&q));
    }
    worst
}

/// Largest `| |q| − 1 |` over the quaternions of `x` (NaN-propagating).
pub fn quaternion_norm_error(x: &[f64], quaternions: &[usize]) -> f64 {
    let mut worst: f64 = 0.0;
    for &k in quaternions {
        if let Some(s) = x.get(k..k + 4) {
            let e = (crate::rotation::quat_norm(&[s[0], s[1], s[2], s[3]]) - 1.0).abs();
            worst = if e.is_nan() { f64::NAN } else { worst.max(e) };
        }
    }
    worst
}
