//! iLQR swing-up of `planar_2dof_manipulator`: from hanging down to upright.
//!
//! The trajectory optimiser works on the discrete dynamics of one RK4 step
//! with the input held over the step. Its derivatives come from the generated
//! `linearize` (exact `A = ∂f/∂x`, `B = ∂f/∂u`, compiled) at the four RK4
//! stages, chained through the stages: no finite differences. The algorithm
//! is iLQR with Levenberg-Marquardt regularisation of `Q_uu` and a
//! backtracking line search (Li & Todorov 2004; Tassa, Erez & Todorov 2012,
//! "Synthesis and stabilization of complex behaviors through online trajectory
//! optimization", §II). For revolute joints the tangent state is `[q, v]`
//! itself, so `A`, `B` apply as they are.

use eomgen_models::planar_2dof_manipulator::Planar2dofManipulator;
use eomgen_runtime::Dynamics;
use eomgen_runtime::linalg::max_abs;
use nalgebra::{SMatrix, SVector};

type Model = Planar2dofManipulator;
const NQ: usize = Model::NQ;
const NV: usize = Model::NV;
/// State dimension `[q, v]`.
pub const NX: usize = NQ + NV;
/// Input dimension (the two joint torques).
pub const NU: usize = Model::NU;

/// A state `[q, v]`.
pub type State = SVector<f64, NX>;
/// An input (joint torques, N m).
pub type Input = SVector<f64, NU>;
type Mxx = SMatrix<f64, NX, NX>;
type Mxu = SMatrix<f64, NX, NU>;
type Muu = SMatrix<f64, NU, NU>;
type Mux = SMatrix<f64, NU, NX>;
/// Feedforward `k` and feedback `K` of one step.
type Gains = (Input, Mux);

/// Hanging down: gravity is `−y` and the links lie along x at zero angle.
pub const HANGING: [f64; NX] = [-core::f64::consts::FRAC_PI_2, 0.0, 0.0, 0.0];
/// Upright, at rest.
pub const UPRIGHT: [f64; NX] = [core::f64::consts::FRAC_PI_2, 0.0, 0.0, 0.0];

/// The problem: horizon, step and quadratic weights.
#[derive(Debug, Clone, Copy)]
pub struct Problem {
    /// Number of steps.
    pub steps: usize,
    /// Step (s).
    pub dt: f64,
    /// Running state weight (diagonal of `Q`).
    pub q_weights: [f64; NX],
    /// Running input weight (`R = r I`).
    pub r_weight: f64,
    /// Final state weight (diagonal of `Q_f`).
    pub final_weights: [f64; NX],
    /// Iteration limit.
    pub max_iterations: usize,
}

impl Default for Problem {
    fn default() -> Self {
        Problem {
            steps: 150,
            dt: 0.02,
            q_weights: [0.0; NX],
            r_weight: 1e-2,
            final_weights: [1e6, 1e6, 1e5, 1e5],
            max_iterations: 200,
        }
    }
}

/// `xdot = [v; vdot(q, v, u)]` of the generated model.
fn rhs(model: &Model, x: &State, u: &Input) -> State {
    let (q, v) = ([x[0], x[1]], [x[2], x[3]]);
    let vdot = model.forward_dynamics(&q, &v, &[u[0], u[1]]);
    State::new(v[0], v[1], vdot[0], vdot[1])
}

/// The generated `linearize` at `(x, u)`: `A` (NX × NX) and `B` (NX × NU).
fn jacobians(model: &Model, x: &State, u: &Input) -> (Mxx, Mxu) {
    let (a, b) = model.linearize(&[x[0], x[1]], &[x[2], x[3]], &[u[0], u[1]]);
    (Mxx::from_fn(|r, c| a[r][c]), Mxu::from_fn(|r, c| b[r][c]))
}

/// One RK4 step of length `h` with `u` held.
pub fn step(model: &Model, x: &State, u: &Input, h: f64) -> State {
    let k1 = rhs(model, x, u);
    let k2 = rhs(model, &(x + k1 * (h / 2.0)), u);
    let k3 = rhs(model, &(x + k2 * (h / 2.0)), u);
    let k4 = rhs(model, &(x + k3 * h), u);
    x + (k1 + k2 * 2.0 + k3 * 2.0 + k4) * (h / 6.0)
}

/// `∂step/∂x`, `∂step/∂u`: the stage Jacobians `A_i`, `B_i` chained through
/// the RK4 stages (`k_i = f(x_i, u)`, `x_i = x + c_i h k_{i-1}`).
pub fn step_jacobians(model: &Model, x: &State, u: &Input, h: f64) -> (Mxx, Mxu) {
    let mut stage_x = *x;
    let (mut jx, mut ju) = (Mxx::zeros(), Mxu::zeros());
    let (mut sum_x, mut sum_u) = (Mxx::zeros(), Mxu::zeros());
    for (i, (c, w)) in [(0.0, 1.0), (0.5, 2.0), (0.5, 2.0), (1.0, 1.0)]
        .into_iter()
        .enumerate()
    {
        if i > 0 {
            stage_x = x + rhs(model, &stage_x, u) * (c * h);
        }
        let (a, b) = jacobians(model, &stage_x, u);
        // d x_i = (I + c h J_{i-1,x}) dx + c h J_{i-1,u} du
        jx = a * (Mxx::identity() + jx * (c * h));
        ju = a * (ju * (c * h)) + b;
        sum_x += jx * w;
        sum_u += ju * w;
    }
    (Mxx::identity() + sum_x * (h / 6.0), sum_u * (h / 6.0))
}

/// What the optimiser found.
#[derive(Debug, Clone)]
pub struct IlqrFigures {
    /// The states `x_0 … x_N` of the optimised rollout.
    pub states: Vec<State>,
    /// The inputs `u_0 … u_{N-1}`.
    pub inputs: Vec<Input>,
    /// The feedback gains `K_k` of the last backward pass: the policy
    /// `u = u_k + K_k (x − x_k)` around the optimised trajectory.
    pub feedback: Vec<Mux>,
    /// Cost after each accepted iteration (the first entry: the initial guess).
    pub costs: Vec<f64>,
    /// Iterations run.
    pub iterations: usize,
    /// `max |x_N − x*|` (rad, rad/s).
    pub final_error: f64,
    /// Largest torque (N m).
    pub peak_torque: f64,
}

/// The total cost of a rollout.
fn cost(p: &Problem, xs: &[State], us: &[Input]) -> f64 {
    let target = State::from(UPRIGHT);
    let weighted = |w: &[f64; NX], x: &State| {
        (0..NX)
            .map(|i| w[i] * (x[i] - target[i]).powi(2))
            .sum::<f64>()
    };
    let running: f64 = xs
        .iter()
        .zip(us)
        .map(|(x, u)| weighted(&p.q_weights, x) + p.r_weight * u.norm_squared())
        .sum();
    0.5 * (running + weighted(&p.final_weights, &xs[xs.len() - 1]))
}

/// Feedforward `k` and feedback `K` of every step, and the expected cost
/// reduction `[Σ kᵀ Q_u, Σ ½ kᵀ Q_uu k]`; `None` if `Q_uu` is not positive
/// definite at regularisation `mu` (Tassa et al. 2012, eq. 5-6, 10-11).
fn backward_pass(
    p: &Problem,
    model: &Model,
    xs: &[State],
    us: &[Input],
    mu: f64,
) -> Option<(Vec<Gains>, [f64; 2])> {
    let target = State::from(UPRIGHT);
    let qf = Mxx::from_diagonal(&State::from(p.final_weights));
    let (lxx, luu) = (
        Mxx::from_diagonal(&State::from(p.q_weights)),
        Muu::identity() * p.r_weight,
    );
    let mut vx = qf * (xs[p.steps] - target);
    let mut vxx = qf;
    let mut gains = vec![(Input::zeros(), Mux::zeros()); p.steps];
    let mut expected = [0.0; 2];
    for k in (0..p.steps).rev() {
        let (fx, fu) = step_jacobians(model, &xs[k], &us[k], p.dt);
        let qx = lxx * (xs[k] - target) + fx.transpose() * vx;
        let qu = luu * us[k] + fu.transpose() * vx;
        let qxx = lxx + fx.transpose() * vxx * fx;
        let vreg = vxx + Mxx::identity() * mu;
        let quu = luu + fu.transpose() * vreg * fu;
        let qux = fu.transpose() * vreg * fx;
        let chol = quu.cholesky()?;
        let (kff, kfb) = (-chol.solve(&qu), -chol.solve(&qux));
        let quu = luu + fu.transpose() * vxx * fu;
        let qux = fu.transpose() * vxx * fx;
        vx = qx + kfb.transpose() * quu * kff + kfb.transpose() * qu + qux.transpose() * kff;
        vxx = qxx + kfb.transpose() * quu * kfb + kfb.transpose() * qux + qux.transpose() * kfb;
        vxx = (vxx + vxx.transpose()) * 0.5;
        expected[0] += kff.dot(&qu);
        expected[1] += 0.5 * kff.dot(&(quu * kff));
        gains[k] = (kff, kfb);
    }
    Some((gains, expected))
}

/// Rollout of `u_k = ū_k + α k_k + K_k (x_k − x̄_k)` from `x̄_0`.
fn forward_pass(
    p: &Problem,
    model: &Model,
    xs: &[State],
    us: &[Input],
    gains: &[Gains],
    alpha: f64,
) -> (Vec<State>, Vec<Input>) {
    let mut new_xs = vec![xs[0]];
    let mut new_us = Vec::with_capacity(p.steps);
    for k in 0..p.steps {
        let (kff, kfb) = &gains[k];
        let u = us[k] + kff * alpha + kfb * (new_xs[k] - xs[k]);
        new_xs.push(step(model, &new_xs[k], &u, p.dt));
        new_us.push(u);
    }
    (new_xs, new_us)
}

/// The rollout of `us` from `x0`.
pub fn rollout(model: &Model, x0: &State, us: &[Input], h: f64) -> Vec<State> {
    let mut xs = vec![*x0];
    for u in us {
        xs.push(step(model, &xs[xs.len() - 1], u, h));
    }
    xs
}

/// Swing-up from [`HANGING`] to [`UPRIGHT`], starting from zero torques.
pub fn run(p: &Problem) -> Result<IlqrFigures, String> {
    let model = Model::new();
    let mut us = vec![Input::zeros(); p.steps];
    let mut xs = rollout(&model, &State::from(HANGING), &us, p.dt);
    let mut costs = vec![cost(p, &xs, &us)];
    let (mut mu, mut iterations) = (1e-6, 0);
    while iterations < p.max_iterations {
        iterations += 1;
        let Some((gains, expected)) = backward_pass(p, &model, &xs, &us, mu) else {
            mu = (mu * 10.0).max(1e-6);
            if mu > 1e10 {
                return Err(format!(
                    "Q_uu not positive definite at regularisation {mu:e}"
                ));
            }
            continue;
        };
        let current = costs[costs.len() - 1];
        let accepted = [1.0, 0.5, 0.25, 0.125, 0.0625, 0.03125]
            .into_iter()
            .find_map(|alpha| {
                let (new_xs, new_us) = forward_pass(p, &model, &xs, &us, &gains, alpha);
                let new_cost = cost(p, &new_xs, &new_us);
                let predicted = -(alpha * expected[0] + alpha * alpha * expected[1]);
                // Armijo-type acceptance (Tassa et al. 2012, §II-D).
                (new_cost.is_finite()
                    && current - new_cost > 1e-4 * predicted.max(0.0)
                    && new_cost < current)
                    .then_some((new_xs, new_us, new_cost))
            });
        let Some((new_xs, new_us, new_cost)) = accepted else {
            mu = (mu * 10.0).max(1e-6);
            if mu > 1e10 {
                break; // no descent left: converged as far as the line search sees
            }
            continue;
        };
        let improvement = current - new_cost;
        (xs, us) = (new_xs, new_us);
        costs.push(new_cost);
        mu = (mu / 10.0).max(1e-9);
        if improvement < 1e-9 * current {
            break;
        }
    }
    let final_error = max_abs((0..NX).map(|i| xs[p.steps][i] - UPRIGHT[i]));
    let peak_torque = max_abs(us.iter().flat_map(|u| u.iter().copied()));
    let feedback = backward_pass(p, &model, &xs, &us, 1e-9)
        .ok_or("Q_uu not positive definite on the optimised trajectory")?
        .0
        .into_iter()
        .map(|(_, k)| k)
        .collect();
    Ok(IlqrFigures {
        states: xs,
        inputs: us,
        feedback,
        costs,
        iterations,
        final_error,
        peak_torque,
    })
}

/// The final state when the policy `u = u_k + K_k (x − x_k)` of `f` drives
/// the arm from `x0`: the input is sampled at the optimiser's steps and held
/// over each (as a controller running at `1 / dt` would), the arm integrated
/// with `substeps` RK4 steps per step.
pub fn track(p: &Problem, f: &IlqrFigures, x0: &State, substeps: usize) -> State {
    let model = Model::new();
    let h = p.dt / substeps as f64;
    let mut x = *x0;
    for k in 0..p.steps {
        let u = f.inputs[k] + f.feedback[k] * (x - f.states[k]);
        for _ in 0..substeps {
            x = step(&model, &x, &u, h);
        }
    }
    x
}
