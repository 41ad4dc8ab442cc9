//! The output functions of a model, in one table: their names, docs,
//! arguments, output shapes, expressions and whether they belong to the
//! `eomgen_runtime::Dynamics` impl. The Rust emitter writes them, the
//! interpreter evaluates them, and the trait's `forward_dynamics` is the
//! cheaper of the two forward-dynamics routes, chosen here.
//!
//! A [`Selection`] names the functions a generated module holds (default:
//! all of them); selecting a function also selects the ones it calls.

use std::cell::{OnceCell, RefCell};
use std::collections::{BTreeMap, BTreeSet};
use std::rc::Rc;

use crate::derive::{Derived, Route};
use crate::model::Model;
use crate::symbolic::{CseOptions, Ctx, Expr, OpCounts, Program, Sym};

/// A state array a generated function takes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum Arg {
    /// Positions `q` (nq).
    Q,
    /// Velocities `v` (nv).
    V,
    /// Inputs `u` (nu).
    U,
    /// Accelerations `vdot` (nv): inverse dynamics, joint reactions.
    A,
}

impl Arg {
    /// The argument's name in generated code.
    pub fn name(self) -> &'static str {
        match self {
            Arg::Q => "q",
            Arg::V => "v",
            Arg::U => "u",
            Arg::A => "vdot",
        }
    }

    /// Entries of the array for `model`.
    pub fn len(self, model: &Model) -> usize {
        match self {
            Arg::Q => model.nq(),
            Arg::V | Arg::A => model.nv(),
            Arg::U => model.nu(),
        }
    }

    /// The symbol of entry `i`.
    pub fn sym(self, i: usize) -> Sym {
        let i = u32::try_from(i).unwrap_or(u32::MAX);
        match self {
            Arg::Q => Sym::Q(i),
            Arg::V => Sym::V(i),
            Arg::U => Sym::U(i),
            Arg::A => Sym::A(i),
        }
    }

    /// The array a symbol belongs to (parameters: none).
    pub fn of(s: Sym) -> Option<Arg> {
        match s {
            Sym::Q(_) => Some(Arg::Q),
            Sym::V(_) => Some(Arg::V),
            Sym::U(_) => Some(Arg::U),
            Sym::A(_) => Some(Arg::A),
            Sym::P(_) => None,
        }
    }
}

/// What a function returns.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Shape {
    /// One `f64`.
    Scalar,
    /// An array of this length.
    Vector(usize),
    /// rows x cols, row-major in the expression list.
    Matrix(usize, usize),
    /// A tuple of (rows, cols) matrices, each row-major, one after the other
    /// in the expression list.
    Matrices(Vec<(usize, usize)>),
}

/// Every output function a generated module can hold, in emission order.
/// Each variant's generated name and doc are [`Function::name`] and [`Function::doc`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum Function {
    /// `mass_matrix(q)`: `M(q)`.
    MassMatrix,
    /// `bias(q, v)`: `h(q, v)`.
    Bias,
    /// `generalized_forces(q, v, u)`: `Q(q, v, u)`.
    GeneralizedForces,
    /// `forward_dynamics_direct(q, v, u)`: `vdot` by the direct model.
    ForwardDynamicsDirect,
    /// `forward_dynamics_recursive(q, v, u)`: `vdot` by the articulated-body algorithm.
    ForwardDynamicsRecursive,
    /// `inverse_dynamics(q, v, vdot)`: `M vdot + h` by recursive Newton-Euler.
    InverseDynamics,
    /// `joint_reactions_at(q, v, u, vdot)`: joint reactions at given accelerations.
    JointReactionsAt,
    /// `body_positions(q)`: mechanical-frame origins, inertial frame.
    BodyPositions,
    /// `body_rotations(q)`: `R_{I,B}` of every body.
    BodyRotations,
    /// `body_jacobians(q)`: geometric Jacobians, inertial axes.
    BodyJacobians,
    /// `qdot(q, v)`.
    Qdot,
    /// `kinetic_energy(q, v)`.
    KineticEnergy,
    /// `potential_energy(q)`: gravity and springs.
    PotentialEnergy,
    /// `linear_momentum(q, v)`, inertial frame.
    LinearMomentum,
    /// `angular_momentum(q, v)` about the inertial origin, inertial frame.
    AngularMomentum,
    /// `center_of_mass(q)`, inertial frame.
    CenterOfMass,
    /// The trait's forward dynamics: calls the cheaper route.
    ForwardDynamics,
    /// Joint reactions after forward dynamics.
    JointReactions,
    /// `(d vdot / d q~, d vdot / d v, d vdot / d u)` on the tangent state (opt-in).
    ForwardDynamicsDerivatives,
    /// `(d ID / d q~, d ID / d v)` on the tangent state (opt-in).
    InverseDynamicsDerivatives,
    /// `(A, B)` of the tangent-state linearization (opt-in).
    Linearize,
}

impl Function {
    /// All functions, in emission order.
    pub const ALL: [Function; 21] = [
        Function::MassMatrix,
        Function::Bias,
        Function::GeneralizedForces,
        Function::ForwardDynamicsDirect,
        Function::ForwardDynamicsRecursive,
        Function::InverseDynamics,
        Function::JointReactionsAt,
        Function::BodyPositions,
        Function::BodyRotations,
        Function::BodyJacobians,
        Function::Qdot,
        Function::KineticEnergy,
        Function::PotentialEnergy,
        Function::LinearMomentum,
        Function::AngularMomentum,
        Function::CenterOfMass,
        Function::ForwardDynamics,
        Function::JointReactions,
        Function::ForwardDynamicsDerivatives,
        Function::InverseDynamicsDerivatives,
        Function::Linearize,
    ];

    /// The function's name in generated code (and in selections).
    pub fn name(self) -> &'static str {
        match self {
            Function::MassMatrix => "mass_matrix",
            Function::Bias => "bias",
            Function::GeneralizedForces => "generalized_forces",
            Function::ForwardDynamicsDirect => "forward_dynamics_direct",
            Function::ForwardDynamicsRecursive => "forward_dynamics_recursive",
            Function::InverseDynamics => "inverse_dynamics",
            Function::JointReactionsAt => "joint_reactions_at",
            Function::BodyPositions => "body_positions",
            Function::BodyRotations => "body_rotations",
            Function::BodyJacobians => "body_jacobians",
            Function::Qdot => "qdot",
            Function::KineticEnergy => "kinetic_energy",
            Function::PotentialEnergy => "potential_energy",
            Function::LinearMomentum => "linear_momentum",
            Function::AngularMomentum => "angular_momentum",
            Function::CenterOfMass => "center_of_mass",
            Function::ForwardDynamics => "forward_dynamics",
            Function::JointReactions => "joint_reactions",
            Function::ForwardDynamicsDerivatives => "forward_dynamics_derivatives",
            Function::InverseDynamicsDerivatives => "inverse_dynamics_derivatives",
            Function::Linearize => "linearize",
        }
    }

    /// The function of a generated name ([`Function::name`]), if any.
    pub fn from_name(name: &str) -> Option<Function> {
        Function::ALL.into_iter().find(|f| f.name() == name)
    }

    /// Emitted only when selected by name: the derivatives cost generation
    /// time and code (O(n^2)) that a user who does not need them should not pay.
    pub fn is_opt_in(self) -> bool {
        self.is_derivative()
    }

    /// Needs [`crate::derive::Derived::derivatives`].
    pub fn is_derivative(self) -> bool {
        matches!(
            self,
            Function::ForwardDynamicsDerivatives | Function::InverseDynamicsDerivatives | Function::Linearize
        )
    }

    /// A method of the `eomgen_runtime::DynamicsDerivatives` trait.
    pub fn in_derivatives_trait(self) -> bool {
        matches!(self, Function::ForwardDynamicsDerivatives | Function::InverseDynamicsDerivatives)
    }

    /// A method of the `Dynamics` trait (else an inherent method).
    pub fn in_trait(self) -> bool {
        matches!(
            self,
            Function::MassMatrix
                | Function::Bias
                | Function::GeneralizedForces
                | Function::Qdot
                | Function::KineticEnergy
                | Function::PotentialEnergy
                | Function::LinearMomentum
                | Function::AngularMomentum
                | Function::ForwardDynamics
        )
    }

    /// The arrays the function takes, in order.
    pub fn args(self) -> &'static [Arg] {
        match self {
            Function::MassMatrix
            | Function::PotentialEnergy
            | Function::CenterOfMass
            | Function::BodyPositions
            | Function::BodyRotations
            | Function::BodyJacobians => &[Arg::Q],
            Function::Bias
            | Function::Qdot
            | Function::KineticEnergy
            | Function::LinearMomentum
            | Function::AngularMomentum => &[Arg::Q, Arg::V],
            Function::GeneralizedForces
            | Function::ForwardDynamicsDirect
            | Function::ForwardDynamicsRecursive
            | Function::ForwardDynamics
            | Function::JointReactions
            | Function::ForwardDynamicsDerivatives
            | Function::Linearize => &[Arg::Q, Arg::V, Arg::U],
            Function::InverseDynamics | Function::InverseDynamicsDerivatives => &[Arg::Q, Arg::V, Arg::A],
            Function::JointReactionsAt => &[Arg::Q, Arg::V, Arg::U, Arg::A],
        }
    }

    /// Its doc comment (lines separated by `\n`).
    pub fn doc(self, route: Route) -> &'static str {
        match self {
            Function::MassMatrix => "Mass matrix `M(q)`.",
            Function::Bias => "`h(q, v)`: Coriolis, centrifugal, gyroscopic and gravity terms.",
            Function::GeneralizedForces => "`Q(q, v, u)`: joint inputs, springs, dampers and loads.",
            Function::ForwardDynamicsDirect => {
                "`vdot = M^-1 (Q - h)` by the direct model: the unrolled sparse `L^T D L` of `M` (thesis ch. 4)."
            }
            Function::ForwardDynamicsRecursive => {
                "`vdot` by the articulated-body algorithm unrolled on the topology (thesis ch. 5; Featherstone RBDA table 7.1)."
            }
            Function::InverseDynamics => {
                "`M vdot + h` by recursive Newton-Euler (Featherstone RBDA table 5.1): the generalized forces `Q` that produce `vdot`."
            }
            Function::JointReactionsAt => {
                "Per joint `[fx, fy, fz, tx, ty, tz]`: force and torque the parent transmits to the child (constraint plus actuation) at the origin of `F_JO`, in `F_JO` axes, for given accelerations `vdot` (see `joint_reactions`)."
            }
            Function::BodyPositions => {
                "Origin of every body's mechanical frame, inertial frame (bodies in model order)."
            }
            Function::BodyRotations => "`R_{I,B}` of every body, row-major (`[r00, r01, r02, r10, ...]`).",
            Function::BodyJacobians => {
                "Geometric Jacobians: rows `6 b .. 6 b + 6` are body `b`'s `[omega; v_origin] = J v` in inertial axes; for a body point `p` use `J_v - [R p]x J_w`."
            }
            Function::Qdot => "`qdot(q, v)`: rates, and quaternion kinematics (thesis eq. 3.42).",
            Function::KineticEnergy => "Kinetic energy `T(q, v)`.",
            Function::PotentialEnergy => "Potential energy `V(q)` of gravity and springs.",
            Function::LinearMomentum => "Total linear momentum, inertial frame.",
            Function::AngularMomentum => "Total angular momentum about the inertial origin, inertial frame.",
            Function::CenterOfMass => "System centre of mass, inertial frame.",
            Function::ForwardDynamics => match route {
                Route::Recursive => "`vdot(q, v, u)`: the articulated-body route, the cheaper one for this model.",
                Route::Direct => "`vdot(q, v, u)`: the direct route, the cheaper one for this model.",
            },
            Function::JointReactions => {
                "Per joint `[fx, fy, fz, tx, ty, tz]`: the force and torque the parent\ntransmits to the child through the joint (constraint plus actuation),\nat the origin of `F_JO`, in `F_JO` axes, after the accelerations are known."
            }
            Function::ForwardDynamicsDerivatives => {
                "`(d vdot / d q~, d vdot / d v, d vdot / d u)` of forward dynamics, row `i` for `vdot[i]`.\n`q~` is the tangent position of docs/model-format.md, \"Linearization\" (nv columns:\na quaternion is perturbed by a 3-parameter attitude error in its child frame).\nRNEA differentiated along its recursion, then `M^-1 (dQ - dID)` at `vdot`."
            }
            Function::InverseDynamicsDerivatives => {
                "`(d ID / d q~, d ID / d v)` of `inverse_dynamics` on the tangent position `q~`\n(`d ID / d vdot` is `mass_matrix(q)`)."
            }
            Function::Linearize => {
                "`(A, B)` of `x~' = A x~ + B u~` on the tangent state `x~ = [q~, v]` (2 nv):\nthe matrices of docs/model-format.md, \"Linearization\", for LQR and MPC."
            }
        }
    }

    /// The functions a generated body of this one calls.
    fn calls(self, route: Route) -> &'static [Function] {
        match (self, route) {
            (Function::ForwardDynamics, Route::Direct) => &[Function::ForwardDynamicsDirect],
            (Function::ForwardDynamics, Route::Recursive) => &[Function::ForwardDynamicsRecursive],
            (Function::JointReactions, _) => &[Function::ForwardDynamics, Function::JointReactionsAt],
            _ => &[],
        }
    }
}

/// How a function computes its result.
#[derive(Debug, Clone, PartialEq)]
pub enum Body {
    /// A straight-line program of these expressions (row-major for a matrix).
    Exprs(Vec<Expr>),
    /// Returns `function(..)` called with the same arguments.
    Delegate(Function),
    /// `joint_reactions_at(q, v, u, forward_dynamics(q, v, u))`.
    ReactionsAfterForward,
}

/// One output function of a model.
#[derive(Debug, Clone, PartialEq)]
pub struct OutputFn {
    /// Which function.
    pub function: Function,
    /// Its name in generated code ([`Function::name`]).
    pub name: &'static str,
    /// Its doc comment, lines separated by `\n` ([`Function::doc`]).
    pub doc: &'static str,
    /// The arrays it takes, in order ([`Function::args`]).
    pub args: &'static [Arg],
    /// What it returns.
    pub shape: Shape,
    /// How it computes its result.
    pub body: Body,
    /// A method of the `Dynamics` trait (else an inherent method).
    pub in_trait: bool,
}

/// The CSE program of one function's expressions and its operations.
#[derive(Debug)]
pub struct Compiled {
    /// The straight-line program of [`Outputs::exprs`].
    pub program: Program,
    /// Its operations ([`Program::op_counts`]).
    pub ops: OpCounts,
}

/// The output functions of one derived model.
pub struct Outputs<'d> {
    derived: &'d Derived,
    route: OnceCell<Route>,
    /// Options of every CSE run here (the names of temporaries depend on
    /// them, which nodes get a name and the op counts do not), by the
    /// kind of function (see [`Outputs::compiled`]): made once, not cloned per function.
    cse: [CseOptions; 3],
    /// CSE of each function computed so far: the route choice and the
    /// emitter share one run per function.
    compiled: RefCell<BTreeMap<Function, Rc<Compiled>>>,
    /// The table of the arena's size every CSE run here reuses
    /// (`Program::with_scratch`).
    scratch: RefCell<Vec<u32>>,
}

impl<'d> Outputs<'d> {
    /// The table of `derived`'s functions (the route is computed on first use).
    pub fn new(derived: &'d Derived) -> Outputs<'d> {
        Outputs::with_cse(derived, CseOptions::default())
    }

    /// The table, with CSE programs made with `cse` ([`Outputs::compiled`]).
    pub fn with_cse(derived: &'d Derived, cse: CseOptions) -> Outputs<'d> {
        // Each kind's options (see `Outputs::compiled`).
        let with = |depth_first: bool, last_output_first: bool| CseOptions {
            depth_first: cse.depth_first && depth_first,
            last_output_first,
            ..cse.clone()
        };
        let cse = [with(true, false), with(true, true), with(false, false)];
        Outputs { derived, route: OnceCell::new(), cse, compiled: RefCell::new(BTreeMap::new()), scratch: RefCell::default() }
    }

    /// The CSE program of `f`'s expressions ([`Outputs::exprs`]) and its
    /// operations, computed on first use and then shared.
    pub fn compiled(&self, f: Function) -> Rc<Compiled> {
        if let Some(c) = self.compiled.borrow().get(&f) {
            return Rc::clone(c);
        }
        let ctx = &self.derived.ctx;
        // A square matrix (the mass matrix) has its rows and columns parents
        // first: walked last entry first, a depth-first schedule follows the
        // tree leaves to root (CRBA's order) and uses each composite where it
        // is made. The derivatives keep the ascending order: split into dozens
        // of parts that stay calls, they measured 4-8 % more instructions depth first.
        let cse = match self.shape_and_body(f).0 {
            Shape::Matrix(r, c) if r == c && r > 1 => &self.cse[1],
            Shape::Matrices(_) => &self.cse[2],
            _ => &self.cse[0],
        };
        let program = Program::with_scratch(ctx, &self.exprs(f), cse, &mut self.scratch.borrow_mut());
        let ops = program.op_counts(ctx);
        let c = Rc::new(Compiled { program, ops });
        self.compiled.borrow_mut().insert(f, Rc::clone(&c));
        c
    }

    /// Forget the CSE program of `f` (its memory), once its last user is done.
    pub fn release(&self, f: Function) {
        self.compiled.borrow_mut().remove(&f);
    }

    /// The derived model the table reads.
    pub fn derived(&self) -> &'d Derived {
        self.derived
    }

    /// The route of the trait's `forward_dynamics`: the one with fewer
    /// operations after CSE ([`cheaper_route`]), computed once.
    pub fn route(&self) -> Route {
        *self.route.get_or_init(|| {
            let ops = |f: Function| self.compiled(f).ops;
            cheaper_route(ops(Function::ForwardDynamicsDirect), ops(Function::ForwardDynamicsRecursive))
        })
    }

    /// The table entry of `f`.
    pub fn get(&self, f: Function) -> OutputFn {
        let (shape, body) = self.shape_and_body(f);
        OutputFn {
            function: f,
            name: f.name(),
            doc: f.doc(self.route_if_needed(f)),
            args: f.args(),
            shape,
            body,
            in_trait: f.in_trait(),
        }
    }

    /// The route where `f` depends on it (Direct otherwise, without computing it).
    fn route_if_needed(&self, f: Function) -> Route {
        if f == Function::ForwardDynamics { self.route() } else { Route::Direct }
    }

    /// The entries of `selection` and of the functions they call, in emission order.
    pub fn selected(&self, selection: &Selection) -> Vec<OutputFn> {
        self.closure(selection).into_iter().map(|f| self.get(f)).collect()
    }

    /// `selection` and everything its functions call.
    pub fn closure(&self, selection: &Selection) -> BTreeSet<Function> {
        let mut set = BTreeSet::new();
        let mut todo: Vec<Function> = selection.functions.iter().copied().collect();
        while let Some(f) = todo.pop() {
            if set.insert(f) {
                let route = if f == Function::ForwardDynamics { self.route() } else { Route::Direct };
                todo.extend_from_slice(f.calls(route));
            }
        }
        set
    }

    /// The expressions whose values `f` returns (row-major for a matrix);
    /// a delegating function's are those of the function it calls.
    pub fn exprs(&self, f: Function) -> Vec<Expr> {
        match self.shape_and_body(f).1 {
            Body::Exprs(e) => e,
            Body::Delegate(g) => self.exprs(g),
            Body::ReactionsAfterForward => self.exprs(Function::JointReactionsAt),
        }
    }

    fn shape_and_body(&self, f: Function) -> (Shape, Body) {
        let d = self.derived;
        let (nq, nv) = (d.model.nq(), d.model.nv());
        let nb = d.bodies.len();
        let vector = |e: &[Expr]| (Shape::Vector(e.len()), Body::Exprs(e.to_vec()));
        match f {
            Function::MassMatrix => {
                (Shape::Matrix(nv, nv), Body::Exprs(d.mass_matrix.iter().flatten().copied().collect()))
            }
            Function::Bias => vector(&d.bias),
            Function::GeneralizedForces => vector(&d.generalized_forces),
            Function::ForwardDynamicsDirect => vector(&d.forward_dynamics),
            Function::ForwardDynamicsRecursive => vector(&d.forward_dynamics_recursive),
            Function::InverseDynamics => vector(&d.inverse_dynamics),
            Function::JointReactionsAt => self.reactions_shape_and_body(),
            Function::BodyPositions => {
                (Shape::Matrix(nb, 3), Body::Exprs(d.bodies.iter().flat_map(|b| b.position).collect()))
            }
            Function::BodyRotations => (
                Shape::Matrix(nb, 9),
                Body::Exprs(d.bodies.iter().flat_map(|b| b.rotation.into_iter().flatten()).collect()),
            ),
            Function::BodyJacobians => (
                Shape::Matrix(6 * nb, nv),
                Body::Exprs(d.bodies.iter().flat_map(|b| b.jacobian.iter().flatten().copied()).collect()),
            ),
            Function::Qdot => (Shape::Vector(nq), Body::Exprs(d.qdot.clone())),
            Function::KineticEnergy => (Shape::Scalar, Body::Exprs(vec![d.kinetic_energy])),
            Function::PotentialEnergy => (Shape::Scalar, Body::Exprs(vec![d.potential_energy])),
            Function::LinearMomentum => vector(&d.linear_momentum),
            Function::AngularMomentum => vector(&d.angular_momentum),
            Function::CenterOfMass => vector(&d.com),
            Function::ForwardDynamics => {
                let route = match self.route() {
                    Route::Direct => Function::ForwardDynamicsDirect,
                    Route::Recursive => Function::ForwardDynamicsRecursive,
                };
                (Shape::Vector(nv), Body::Delegate(route))
            }
            Function::JointReactions => (self.reactions_shape_and_body().0, Body::ReactionsAfterForward),
            Function::ForwardDynamicsDerivatives | Function::InverseDynamicsDerivatives | Function::Linearize => {
                self.derivatives_shape_and_body(f)
            }
        }
    }

    /// Blocks of a derivative function; no expressions when they were not derived.
    fn derivatives_shape_and_body(&self, f: Function) -> (Shape, Body) {
        let m = &self.derived.model;
        let (nv, nu) = (m.nv(), m.nu());
        let blocks: Vec<(usize, usize)> = match f {
            Function::ForwardDynamicsDerivatives => vec![(nv, nv), (nv, nv), (nv, nu)],
            Function::InverseDynamicsDerivatives => vec![(nv, nv), (nv, nv)],
            _ => vec![(2 * nv, 2 * nv), (2 * nv, nu)],
        };
        let exprs = match &self.derived.derivatives {
            None => Vec::new(),
            Some(d) => {
                let mats: Vec<&Vec<Vec<Expr>>> = match f {
                    Function::ForwardDynamicsDerivatives => vec![&d.dvdot_dq, &d.dvdot_dv, &d.dvdot_du],
                    Function::InverseDynamicsDerivatives => vec![&d.did_dq, &d.did_dv],
                    _ => vec![&d.a, &d.b],
                };
                mats.into_iter().flatten().flatten().copied().collect()
            }
        };
        (Shape::Matrices(blocks), Body::Exprs(exprs))
    }

    fn reactions_shape_and_body(&self) -> (Shape, Body) {
        let d = self.derived;
        (Shape::Matrix(d.model.joints.len(), 6), Body::Exprs(d.joint_reactions.iter().flatten().copied().collect()))
    }
}

/// Operations of `exprs` after CSE.
pub fn op_counts(ctx: &Ctx, exprs: &[Expr]) -> OpCounts {
    Program::new(ctx, exprs).op_counts(ctx)
}

/// The forward-dynamics route with fewer operations in total (direct on ties).
pub fn cheaper_route(direct: OpCounts, recursive: OpCounts) -> Route {
    if recursive.total() < direct.total() { Route::Recursive } else { Route::Direct }
}

/// Which functions a generated module holds.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Selection {
    functions: BTreeSet<Function>,
}

impl Default for Selection {
    /// Every function but the opt-in ones ([`Function::is_opt_in`]).
    fn default() -> Self {
        Selection { functions: Function::ALL.into_iter().filter(|f| !f.is_opt_in()).collect() }
    }
}

/// In a selection, the name of the default set (to add opt-in functions to it).
pub const DEFAULT_NAME: &str = "default";

/// A selection named functions that do not exist (or none at all).
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("{}; the functions are {}", describe(.unknown), valid_names())]
pub struct SelectionError {
    /// The names that are not functions (empty: the selection was empty).
    pub unknown: Vec<String>,
}

fn describe(unknown: &[String]) -> String {
    match unknown {
        [] => "no function selected".to_string(),
        [one] => format!("unknown function `{one}`"),
        many => format!("unknown functions {}", many.iter().map(|n| format!("`{n}`")).collect::<Vec<_>>().join(", ")),
    }
}

/// Every selectable name, comma separated.
pub fn valid_names() -> String {
    format!("{} (`{DEFAULT_NAME}`: all but the opt-in derivatives)", Function::ALL.map(Function::name).join(", "))
}

impl Selection {
    /// Every function but the opt-in derivatives (the default).
    pub fn all() -> Selection {
        Selection::default()
    }

    /// The functions named in `names` (surrounding whitespace and empty names
    /// ignored; `default` stands for [`Selection::default`]); every unknown
    /// name is reported at once, and so is a selection of nothing.
    pub fn from_names<S: AsRef<str>>(names: impl IntoIterator<Item = S>) -> Result<Selection, SelectionError> {
        let mut functions = BTreeSet::new();
        let mut unknown = Vec::new();
        for name in names {
            let name = name.as_ref().trim();
            if name.is_empty() {
                continue;
            }
            match Function::from_name(name) {
                Some(f) => {
                    functions.insert(f);
                }
                None if name == DEFAULT_NAME => functions.extend(Selection::default().functions),
                None => unknown.push(name.to_string()),
            }
        }
        if unknown.is_empty() && !functions.is_empty() {
            Ok(Selection { functions })
        } else {
            Err(SelectionError { unknown })
        }
    }

    /// The selected functions, in table order.
    pub fn iter(&self) -> impl Iterator<Item = Function> + '_ {
        self.functions.iter().copied()
    }

    /// Is `f` selected?
    pub fn contains(&self, f: Function) -> bool {
        self.functions.contains(&f)
    }

    /// Is this the default selection?
    pub fn is_all(&self) -> bool {
        *self == Selection::default()
    }

    /// Does a selected function need [`crate::derive::Derived::derivatives`]?
    pub fn needs_derivatives(&self) -> bool {
        self.functions.iter().any(|f| f.is_derivative())
    }
}

/// Whether a set of emitted functions holds every method of the `Dynamics`
/// trait: only then does the module implement it.
pub fn completes_trait(functions: &BTreeSet<Function>) -> bool {
    Function::ALL.into_iter().filter(|f| f.in_trait()).all(|f| functions.contains(&f))
}

/// Whether a set of emitted functions holds every method of the
/// `DynamicsDerivatives` trait: only then does the module implement it.
pub fn completes_derivatives_trait(functions: &BTreeSet<Function>) -> bool {
    Function::ALL.into_iter().filter(|f| f.in_derivatives_trait()).all(|f| functions.contains(&f))
}

/// Start index in `q` of every quaternion, ascending.
pub fn quaternion_offsets(model: &Model) -> Vec<usize> {
    model.quaternion_offsets()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_are_unique_and_round_trip() {
        let names: BTreeSet<&str> = Function::ALL.iter().map(|f| f.name()).collect();
        assert_eq!(names.len(), Function::ALL.len());
        for f in Function::ALL {
            assert_eq!(Function::from_name(f.name()), Some(f));
            assert!(crate::ident::is_identifier(f.name()), "{}", f.name());
        }
        assert_eq!(Function::from_name("forward"), None);
    }

    /// The route choice and the emitter share one CSE run per function: the
    /// cached program counts what a fresh CSE of the expressions counts, the
    /// second request is the same run, and `release` forgets it.
    #[test]
    fn compiled_programs_are_shared_and_count_what_cse_counts() {
        let src = include_str!("../../models/satellite_three_link_arm.toml");
        let derived = crate::derive::derive(&crate::model::parse_str(src, "arm.toml").expect("model"));
        let outputs = Outputs::new(&derived);
        let route = outputs.route();
        for f in [Function::ForwardDynamicsDirect, Function::ForwardDynamicsRecursive, Function::MassMatrix] {
            let first = outputs.compiled(f);
            assert_eq!(first.ops, op_counts(&derived.ctx, &outputs.exprs(f)), "{}", f.name());
            assert_eq!(first.ops, first.program.op_counts_by_infix(&derived.ctx), "{}", f.name());
            assert!(first.ops.total() > 0, "{}", f.name());
            assert!(Rc::ptr_eq(&first, &outputs.compiled(f)), "{} computed twice", f.name());
            outputs.release(f);
            assert!(!Rc::ptr_eq(&first, &outputs.compiled(f)), "{} not released", f.name());
        }
        let ops = |f: Function| op_counts(&derived.ctx, &outputs.exprs(f));
        assert_eq!(route, cheaper_route(ops(Function::ForwardDynamicsDirect), ops(Function::ForwardDynamicsRecursive)));
    }

    #[test]
    fn the_trait_needs_all_nine_methods() {
        let all: BTreeSet<Function> = Function::ALL.into_iter().collect();
        assert!(completes_trait(&all));
        assert_eq!(Function::ALL.iter().filter(|f| f.in_trait()).count(), 9);
        let mut without_qdot = all.clone();
        without_qdot.remove(&Function::Qdot);
        assert!(!completes_trait(&without_qdot));
        assert!(Selection::all().is_all() && !Selection::from_names(["bias"]).unwrap().is_all());
    }
}
