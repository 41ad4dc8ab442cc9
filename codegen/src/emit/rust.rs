//! The Rust emitter: one module per model, implementing
//! [`eomgen_runtime::Dynamics`].
//!
//! Every method is a straight-line program of [`Program`] (CSE of the DAG):
//! a `let` per named temporary, the outputs written into a fixed array. The
//! tokens are built with `quote`, parsed by `syn` (so a bug in the emitter is
//! an [`EmitError`], not a compile error in the user's crate) and formatted by
//! `prettyplease`. Output is deterministic: the same model gives the same bytes.

use std::collections::{BTreeSet, HashMap};
use std::str::FromStr;

use proc_macro2::{Ident, Literal, Span, TokenStream};
use quote::quote;

use super::{EmitError, EmitOptions, Namer, camel_ident, fnv1a64};
use crate::derive::Derived;
use crate::model::{JointKind, Model, ParamRef, Parameter};
use crate::symbolic::{CseOptions, Ctx, Expr, Factor, Func, Infix, Node, OpCounts, Operand, Program, Sign, Sym, Term};

/// Lints allowed on the generated items, each for a reason that is not a defect:
/// - `approx_constant`: model data may equal pi, 1/sqrt(2), ... to the digits given;
/// - `excessive_precision`, `unreadable_literal`: literals are shortest round-trip digits;
/// - `too_many_lines`, `similar_names`, `many_single_char_names`: straight-line
///   programs are long and name coordinates alike (`base_wx`, `base_wy`);
/// - `suboptimal_flops`, `imprecise_flops`: the code follows the derived
///   expressions term by term (the interpreter evaluates the same order).
fn allowed_lints() -> TokenStream {
    quote! {
        #[allow(
            clippy::approx_constant,
            clippy::excessive_precision,
            clippy::unreadable_literal,
            clippy::too_many_lines,
            clippy::similar_names,
            clippy::many_single_char_names,
            clippy::suboptimal_flops,
            clippy::imprecise_flops
        )]
    }
}

/// Which state arrays a generated function takes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
enum Arg {
    Q,
    V,
    U,
    /// Accelerations `vdot` (inverse dynamics, joint reactions).
    A,
}

#[derive(Debug, Clone, Copy)]
enum Output {
    Scalar,
    Vector(usize),
    /// rows x cols, row-major in the expression list.
    Matrix(usize, usize),
}

/// One generated function.
struct FnSpec {
    name: &'static str,
    doc: &'static str,
    args: &'static [Arg],
    output: Output,
    exprs: Vec<Expr>,
    /// A method of the `Dynamics` impl (else inherent).
    in_trait: bool,
}

/// Names of the functions of the generated code with their op counts, in
/// emission order (the header comment lists the same).
#[derive(Debug, Clone, PartialEq)]
pub struct FunctionStats {
    pub name: &'static str,
    pub ops: OpCounts,
    /// `let` statements of its straight-line program.
    pub temporaries: usize,
}

fn specs(d: &Derived) -> Vec<FnSpec> {
    let nv = d.model.nv();
    let nq = d.model.nq();
    let mass: Vec<Expr> = d.mass_matrix.iter().flatten().copied().collect();
    vec![
        FnSpec {
            name: "mass_matrix",
            doc: "Mass matrix `M(q)`.",
            args: &[Arg::Q],
            output: Output::Matrix(nv, nv),
            exprs: mass,
            in_trait: true,
        },
        FnSpec {
            name: "bias",
            doc: "`h(q, v)`: Coriolis, centrifugal, gyroscopic and gravity terms.",
            args: &[Arg::Q, Arg::V],
            output: Output::Vector(nv),
            exprs: d.bias.clone(),
            in_trait: true,
        },
        FnSpec {
            name: "generalized_forces",
            doc: "`Q(q, v, u)`: joint inputs, springs, dampers and loads.",
            args: &[Arg::Q, Arg::V, Arg::U],
            output: Output::Vector(nv),
            exprs: d.generalized_forces.clone(),
            in_trait: true,
        },
        FnSpec {
            name: "forward_dynamics_direct",
            doc: "`vdot = M^-1 (Q - h)` by the direct model: the unrolled sparse `L^T D L` of `M` (thesis ch. 4).",
            args: &[Arg::Q, Arg::V, Arg::U],
            output: Output::Vector(nv),
            exprs: d.forward_dynamics.clone(),
            in_trait: false,
        },
        FnSpec {
            name: "forward_dynamics_recursive",
            doc: "`vdot` by the articulated-body algorithm unrolled on the topology (thesis ch. 5; Featherstone RBDA table 7.1).",
            args: &[Arg::Q, Arg::V, Arg::U],
            output: Output::Vector(nv),
            exprs: d.forward_dynamics_recursive.clone(),
            in_trait: false,
        },
        FnSpec {
            name: "inverse_dynamics",
            doc: "`M vdot + h` by recursive Newton-Euler (Featherstone RBDA table 5.1): the generalized forces `Q` that produce `vdot`.",
            args: &[Arg::Q, Arg::V, Arg::A],
            output: Output::Vector(nv),
            exprs: d.inverse_dynamics.clone(),
            in_trait: false,
        },
        FnSpec {
            name: "joint_reactions_at",
            doc: "Per joint `[fx, fy, fz, tx, ty, tz]`: force and torque the parent transmits to the child (constraint plus actuation) at the origin of `F_JO`, in `F_JO` axes, for given accelerations `vdot` (see `joint_reactions`).",
            args: &[Arg::Q, Arg::V, Arg::U, Arg::A],
            output: Output::Matrix(d.model.joints.len(), 6),
            exprs: d.joint_reactions.iter().flatten().copied().collect(),
            in_trait: false,
        },
        FnSpec {
            name: "body_positions",
            doc: "Origin of every body's mechanical frame, inertial frame (bodies in model order).",
            args: &[Arg::Q],
            output: Output::Matrix(d.bodies.len(), 3),
            exprs: d.bodies.iter().flat_map(|b| b.position).collect(),
            in_trait: false,
        },
        FnSpec {
            name: "body_rotations",
            doc: "`R_{I,B}` of every body, row-major (`[r00, r01, r02, r10, ...]`).",
            args: &[Arg::Q],
            output: Output::Matrix(d.bodies.len(), 9),
            exprs: d.bodies.iter().flat_map(|b| b.rotation.into_iter().flatten()).collect(),
            in_trait: false,
        },
        FnSpec {
            name: "body_jacobians",
            doc: "Geometric Jacobians: rows `6 b .. 6 b + 6` are body `b`'s `[omega; v_origin] = J v` in inertial axes; for a body point `p` use `J_v - [R p]x J_w`.",
            args: &[Arg::Q],
            output: Output::Matrix(6 * d.bodies.len(), nv),
            exprs: d.bodies.iter().flat_map(|b| b.jacobian.iter().flatten().copied()).collect(),
            in_trait: false,
        },
        FnSpec {
            name: "qdot",
            doc: "`qdot(q, v)`: rates, and quaternion kinematics (thesis eq. 3.42).",
            args: &[Arg::Q, Arg::V],
            output: Output::Vector(nq),
            exprs: d.qdot.clone(),
            in_trait: true,
        },
        FnSpec {
            name: "kinetic_energy",
            doc: "Kinetic energy `T(q, v)`.",
            args: &[Arg::Q, Arg::V],
            output: Output::Scalar,
            exprs: vec![d.kinetic_energy],
            in_trait: true,
        },
        FnSpec {
            name: "potential_energy",
            doc: "Potential energy `V(q)` of gravity and springs.",
            args: &[Arg::Q],
            output: Output::Scalar,
            exprs: vec![d.potential_energy],
            in_trait: true,
        },
        FnSpec {
            name: "linear_momentum",
            doc: "Total linear momentum, inertial frame.",
            args: &[Arg::Q, Arg::V],
            output: Output::Vector(3),
            exprs: d.linear_momentum.to_vec(),
            in_trait: true,
        },
        FnSpec {
            name: "angular_momentum",
            doc: "Total angular momentum about the inertial origin, inertial frame.",
            args: &[Arg::Q, Arg::V],
            output: Output::Vector(3),
            exprs: d.angular_momentum.to_vec(),
            in_trait: true,
        },
        FnSpec {
            name: "center_of_mass",
            doc: "System centre of mass, inertial frame.",
            args: &[Arg::Q],
            output: Output::Vector(3),
            exprs: d.com.to_vec(),
            in_trait: false,
        },
    ]
}

fn ident(name: &str) -> Ident {
    Ident::new(name, Span::call_site())
}

/// A float literal: shortest round-trip digits, exponent form far from 1.
/// Non-finite values are an error (`quote` would panic, rustc would reject).
fn float_lit(x: f64, function: &str) -> Result<Literal, EmitError> {
    if !x.is_finite() {
        return Err(EmitError::NonFinite { function: function.to_string(), value: x });
    }
    let a = x.abs();
    let mut s = if a == 0.0 || (1e-5..1e15).contains(&a) { format!("{a}") } else { format!("{a:e}") };
    if !s.contains(['.', 'e']) {
        s.push_str(".0");
    }
    Literal::from_str(&s).map_err(|e| EmitError::Syntax(format!("float literal {s}: {e}")))
}

/// A possibly negative float as tokens (`-` followed by the literal).
fn float_tokens(x: f64, function: &str) -> Result<TokenStream, EmitError> {
    let lit = float_lit(x, function)?;
    Ok(if x < 0.0 { quote!(-#lit) } else { quote!(#lit) })
}

/// Where an operand stands, deciding parentheses (as in `symbolic::print`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Pos {
    /// Whole right-hand side, or a term of a sum.
    Top,
    /// A factor of a product.
    Factor,
    /// Receiver of a method call (`x.powi(3)`, `x.sin()`) or a lone
    /// denominator: anything compound is wrapped.
    Base,
}

/// Prints the [`Infix`] descriptions of one program as tokens.
struct Printer<'a> {
    ctx: &'a Ctx,
    program: &'a Program,
    /// Final identifiers of the program's temporaries.
    temp_names: &'a HashMap<Expr, Ident>,
    /// Tokens of each free symbol the function may read.
    leaves: &'a HashMap<Sym, TokenStream>,
    function: &'a str,
    /// Math through `eomgen_runtime::libm` functions instead of `f64` methods (std-only).
    no_std: bool,
}

impl Printer<'_> {
    fn leaf(&self, s: Sym) -> Result<TokenStream, EmitError> {
        self.leaves.get(&s).cloned().ok_or_else(|| EmitError::UnexpectedSymbol {
            function: self.function.to_string(),
            symbol: format!("{s:?}"),
        })
    }

    fn num(&self, x: f64, pos: Pos) -> Result<TokenStream, EmitError> {
        let t = float_tokens(x, self.function)?;
        Ok(if x < 0.0 && pos != Pos::Top { quote!((#t)) } else { t })
    }

    fn operand(&self, e: Expr, pos: Pos) -> Result<TokenStream, EmitError> {
        match self.program.operand(self.ctx, e) {
            Operand::Num(x) => self.num(x, pos),
            Operand::Sym(s) => self.leaf(s),
            Operand::Named(e) => {
                let name = self.temp_names.get(&e).ok_or_else(|| {
                    EmitError::Syntax(format!("temporary {e:?} of `{}` has no name", self.function))
                })?;
                Ok(quote!(#name))
            }
            Operand::Inline(d) => self.infix(&d, pos),
        }
    }

    fn infix(&self, d: &Infix, pos: Pos) -> Result<TokenStream, EmitError> {
        Ok(match d {
            Infix::Num(x) => self.num(*x, pos)?,
            Infix::Sym(s) => self.leaf(*s)?,
            Infix::Sum(terms) => {
                let mut ts = TokenStream::new();
                for (i, (sign, t)) in terms.iter().enumerate() {
                    let term = self.term(t)?;
                    ts.extend(match (i, sign) {
                        (0, Sign::Plus) => term,
                        (0, Sign::Minus) => quote!(-#term),
                        (_, Sign::Plus) => quote!(+ #term),
                        (_, Sign::Minus) => quote!(- #term),
                    });
                }
                if pos == Pos::Top { ts } else { quote!((#ts)) }
            }
            Infix::Product(sign, t) => {
                let term = self.term(t)?;
                let ts = if sign.is_minus() { quote!(-#term) } else { term };
                let wrap = match pos {
                    Pos::Top => false,
                    Pos::Factor => sign.is_minus() || !t.den.is_empty(),
                    Pos::Base => true,
                };
                if wrap { quote!((#ts)) } else { ts }
            }
            Infix::Call(f, x) if self.no_std => {
                let arg = self.operand(*x, Pos::Top)?;
                let func = ident(match f {
                    Func::Sin => "sin",
                    Func::Cos => "cos",
                    Func::Sqrt => "sqrt",
                });
                quote!(eomgen_runtime::libm::#func(#arg))
            }
            Infix::Call(f, x) => {
                let recv = self.operand(*x, Pos::Base)?;
                match f {
                    Func::Sin => quote!(#recv.sin()),
                    Func::Cos => quote!(#recv.cos()),
                    Func::Sqrt => quote!(#recv.sqrt()),
                }
            }
        })
    }

    /// `b`, `b * b`, `b.powi(k)` (no_std: `libm::pow(b, k)`).
    fn factor(&self, f: &Factor, pos: Pos) -> Result<TokenStream, EmitError> {
        Ok(match f.exp {
            1 => self.operand(f.base, pos)?,
            2 => {
                let b = self.operand(f.base, Pos::Base)?;
                quote!(#b * #b)
            }
            k if self.no_std => {
                let b = self.operand(f.base, Pos::Top)?;
                let k = float_lit(f64::from(k), self.function)?;
                quote!(eomgen_runtime::libm::pow(#b, #k))
            }
            k => {
                let b = self.operand(f.base, Pos::Base)?;
                let k = Literal::i32_unsuffixed(i32::try_from(k).unwrap_or(i32::MAX));
                quote!(#b.powi(#k))
            }
        })
    }

    fn factors(&self, coeff: Option<f64>, fs: &[Factor]) -> Result<TokenStream, EmitError> {
        let mut ts = TokenStream::new();
        let mut first = true;
        if let Some(c) = coeff {
            ts.extend(float_tokens(c, self.function)?);
            first = false;
        }
        for f in fs {
            if !first {
                ts.extend(quote!(*));
            }
            first = false;
            ts.extend(self.factor(f, Pos::Factor)?);
        }
        Ok(ts)
    }

    /// `c * a * b / (d * e)` with `c > 0` (the sign is the caller's).
    fn term(&self, t: &Term) -> Result<TokenStream, EmitError> {
        let coeff = t.shows_coeff().then_some(t.coeff);
        let mut ts = self.factors(coeff, &t.num)?;
        match t.den.as_slice() {
            [] => {}
            [single] if single.exp == 1 => {
                let d = self.operand(single.base, Pos::Base)?;
                ts.extend(quote!(/ #d));
            }
            [single] if single.exp > 2 => {
                let d = self.factor(single, Pos::Base)?;
                ts.extend(quote!(/ #d));
            }
            many => {
                let d = self.factors(None, many)?;
                ts.extend(quote!(/ (#d)));
            }
        }
        Ok(ts)
    }
}

/// Everything one model's functions share.
struct ModuleCx<'a> {
    d: &'a Derived,
    /// Field identifier of every symbolic parameter, in `Sym::P` order.
    param_fields: Vec<Ident>,
    /// Identifiers of q, v and u entries in their functions (`base_qx`, `wheel_x_rate`).
    q_idents: Vec<String>,
    v_idents: Vec<String>,
    u_idents: Vec<String>,
    /// Names of the accelerations `vdot[i]`.
    a_idents: Vec<String>,
    /// See [`EmitOptions::no_std`].
    no_std: bool,
    /// See [`EmitOptions::max_statements_per_fn`].
    max_statements: usize,
}

/// Reserved in every function: arguments, outputs, the parameter binding.
const RESERVED: &[&str] = &["q", "v", "u", "vdot", "p", "out", "params", "self"];

impl ModuleCx<'_> {
    fn new<'a>(d: &'a Derived, opts: &EmitOptions) -> ModuleCx<'a> {
        let mut fields = Namer::new();
        let param_fields = d.params.iter().map(|p| ident(&fields.fresh(&p.ident))).collect();
        // Coordinates get their own namespace per function; names are unique
        // among themselves and never clash with the reserved ones.
        let mut state = Namer::new();
        for r in RESERVED {
            state.reserve(r);
        }
        let m = &d.model;
        let q_idents = m.q_names().iter().map(|n| state.fresh(n)).collect();
        let v_idents = m.v_names().iter().map(|n| state.fresh(n)).collect();
        let u_idents = m.u_names().iter().map(|n| state.fresh(n)).collect();
        let a_idents = m.v_names().iter().map(|n| state.fresh(&format!("{n}_dot"))).collect();
        ModuleCx { d, param_fields, q_idents, v_idents, u_idents, a_idents, no_std: opts.no_std, max_statements: opts.max_statements_per_fn.max(1) }
    }

    /// Program, op counts and body of one function.
    /// The function, its helper parts (inherent methods) and its statistics.
    fn function(&self, spec: &FnSpec) -> Result<(TokenStream, TokenStream, FunctionStats), EmitError> {
        let ctx = &self.d.ctx;

        // Symbols this function reads.
        let used: BTreeSet<Sym> = ctx
            .reachable(&spec.exprs)
            .into_iter()
            .filter_map(|e| match ctx.node(e) {
                Node::Sym(s) => Some(*s),
                _ => None,
            })
            .collect();

        // Leaves: coordinates by name, parameters through `p`.
        let mut reserved: Vec<String> = RESERVED.iter().map(|s| s.to_string()).collect();
        reserved.extend(self.q_idents.iter().cloned());
        reserved.extend(self.v_idents.iter().cloned());
        reserved.extend(self.u_idents.iter().cloned());
        reserved.extend(self.a_idents.iter().cloned());
        let mut leaves: HashMap<Sym, TokenStream> = HashMap::new();
        let allows = |a: Arg| spec.args.contains(&a);
        for &s in &used {
            let tokens = match s {
                Sym::Q(i) if allows(Arg::Q) => self.q_idents.get(i as usize).map(|n| {
                    let n = ident(n);
                    quote!(#n)
                }),
                Sym::V(i) if allows(Arg::V) => self.v_idents.get(i as usize).map(|n| {
                    let n = ident(n);
                    quote!(#n)
                }),
                Sym::U(i) if allows(Arg::U) => self.u_idents.get(i as usize).map(|n| {
                    let n = ident(n);
                    quote!(#n)
                }),
                Sym::A(i) if allows(Arg::A) => self.a_idents.get(i as usize).map(|n| {
                    let n = ident(n);
                    quote!(#n)
                }),
                Sym::P(i) => self.param_fields.get(i as usize).map(|f| quote!(p.#f)),
                _ => None,
            };
            match tokens {
                Some(t) => {
                    leaves.insert(s, t);
                }
                None => {
                    return Err(EmitError::UnexpectedSymbol {
                        function: spec.name.to_string(),
                        symbol: format!("{s:?}"),
                    });
                }
            }
        }

        let opts = CseOptions { reserved: reserved.clone(), ..CseOptions::default() };
        let program = Program::with_options(ctx, &spec.exprs, &opts);
        let ops = program.op_counts(ctx);

        // Final temporary names: snake_case, unique against the coordinates.
        let mut namer = Namer::new();
        for r in &reserved {
            namer.reserve(r);
        }
        let temp_names: HashMap<Expr, Ident> =
            program.temps.iter().map(|t| (t.expr, ident(&namer.fresh(&t.name)))).collect();

        let printer =
            Printer { ctx, program: &program, temp_names: &temp_names, leaves: &leaves, function: spec.name, no_std: self.no_std };

        // Symbols printed directly by a set of expressions (not through a temporary).
        let direct_leaves = |roots: &mut Vec<Expr>| {
            let mut found = BTreeSet::new();
            while let Some(x) = roots.pop() {
                match ctx.node(x) {
                    Node::Sym(s) => {
                        found.insert(*s);
                    }
                    Node::Num(_) => {}
                    _ if program.is_named(x) => {}
                    _ => roots.extend_from_slice(ctx.children(x)),
                }
            }
            found
        };
        let temp_leaves =
            |range: std::ops::Range<usize>| direct_leaves(&mut range.flat_map(|i| ctx.children(program.temps[i].expr).to_vec()).collect());

        // Long programs go into helper functions of at most
        // `max_statements` lets each: rustc's debug info nests one lexical
        // scope per `let`, and thousands of them overflow its stack.
        let chunks = if program.temps.len() > self.max_statements { program.chunks(ctx, self.max_statements) } else { Vec::new() };

        // A scalar result held by the last temporary is the tail expression
        // itself (`let t = ..; t` is clippy's `let_and_return`).
        let tail_temp = match spec.output {
            Output::Scalar if chunks.is_empty() => {
                program.temps.last().filter(|t| t.expr == spec.exprs[0]).map(|_| program.temps.len() - 1)
            }
            _ => None,
        };

        let mut body = TokenStream::new();
        let mut helpers = TokenStream::new();
        let arg_tokens;
        if chunks.is_empty() {
            let used_here = temp_leaves(0..program.temps.len())
                .into_iter()
                .chain(direct_leaves(&mut spec.exprs.clone()))
                .collect::<BTreeSet<Sym>>();
            let (args, prologue) = self.prologue(spec.args, &used_here, &used_here);
            arg_tokens = args;
            body.extend(prologue);
            for (i, t) in program.temps.iter().enumerate() {
                if Some(i) == tail_temp {
                    continue;
                }
                let name = &temp_names[&t.expr];
                let rhs = printer.infix(&program.rhs(ctx, i), Pos::Top)?;
                body.extend(quote!(let #name = #rhs;));
            }
        } else {
            // Temporaries read after their chunk: by a later chunk or an output.
            let mut needed_later: BTreeSet<usize> = chunks.iter().flat_map(|c| c.inputs.iter().copied()).collect();
            for &o in &spec.exprs {
                match program.temp_of(o) {
                    Some(j) => {
                        needed_later.insert(j);
                    }
                    None => program.named_children(ctx, o, &mut |j| {
                        needed_later.insert(j);
                    }),
                }
            }
            let out_leaves = direct_leaves(&mut spec.exprs.clone());
            let mut calls = TokenStream::new();
            for (k, chunk) in chunks.iter().enumerate() {
                let exports: Vec<usize> = chunk.temps.clone().filter(|j| needed_later.contains(j)).collect();
                if exports.is_empty() {
                    continue;
                }
                let leaves_k = temp_leaves(chunk.temps.clone());
                let args_k: Vec<Arg> = spec
                    .args
                    .iter()
                    .copied()
                    .filter(|a| leaves_k.iter().any(|s| arg_of(*s) == Some(*a)))
                    .collect();
                let (sig, prologue) = self.prologue(&args_k, &leaves_k, &leaves_k);
                let part = ident(&format!("{}_part{}", spec.name, k + 1));
                let name_of = |j: usize| &temp_names[&program.temps[j].expr];
                let input_names: Vec<&Ident> = chunk.inputs.iter().map(|&j| name_of(j)).collect();
                let export_names: Vec<&Ident> = exports.iter().map(|&j| name_of(j)).collect();
                let mut part_body = prologue;
                let mut part_sig = sig;
                if !input_names.is_empty() {
                    let n = Literal::usize_unsuffixed(input_names.len());
                    part_sig.push(quote!(inputs: &[f64; #n]));
                    part_body.extend(quote!(let [#(#input_names),*] = *inputs;));
                }
                for i in chunk.temps.clone() {
                    let name = name_of(i);
                    let rhs = printer.infix(&program.rhs(ctx, i), Pos::Top)?;
                    part_body.extend(quote!(let #name = #rhs;));
                }
                let ne = Literal::usize_unsuffixed(export_names.len());
                let doc = format!(" Part {} of `{}`: temporaries it computes that later parts use.", k + 1, spec.name);
                helpers.extend(quote! {
                    #[doc = #doc]
                    fn #part(&self, #(#part_sig),*) -> [f64; #ne] {
                        #part_body
                        [#(#export_names),*]
                    }
                });
                let mut call_args: Vec<TokenStream> = args_k
                    .iter()
                    .map(|a| {
                        let n = ident(arg_name(*a));
                        quote!(#n)
                    })
                    .collect();
                if !input_names.is_empty() {
                    call_args.push(quote!(&[#(#input_names),*]));
                }
                calls.extend(quote!(let [#(#export_names),*] = self.#part(#(#call_args),*);));
            }
            // The entry passes whole arrays on, destructures only what its outputs read.
            let all_used: BTreeSet<Sym> = used.clone();
            let (args, prologue) = self.prologue(spec.args, &all_used, &out_leaves);
            arg_tokens = args;
            body.extend(prologue);
            body.extend(calls);
        }

        let ret_ty;
        match spec.output {
            Output::Scalar => {
                ret_ty = quote!(f64);
                body.extend(match tail_temp {
                    Some(i) => printer.infix(&program.rhs(ctx, i), Pos::Top)?,
                    None => printer.operand(spec.exprs[0], Pos::Top)?,
                });
            }
            Output::Vector(n) => {
                let len = Literal::usize_unsuffixed(n);
                ret_ty = quote!([f64; #len]);
                let mut assigns = TokenStream::new();
                for (i, &e) in spec.exprs.iter().enumerate() {
                    if e != ctx.zero() {
                        let i = Literal::usize_unsuffixed(i);
                        let rhs = printer.operand(e, Pos::Top)?;
                        assigns.extend(quote!(out[#i] = #rhs;));
                    }
                }
                if assigns.is_empty() {
                    body.extend(quote!([0.0; #len]));
                } else {
                    body.extend(quote!(let mut out = [0.0; #len]; #assigns out));
                }
            }
            Output::Matrix(rows, cols) => {
                let (rows_l, cols_l) = (Literal::usize_unsuffixed(rows), Literal::usize_unsuffixed(cols));
                ret_ty = quote!([[f64; #cols_l]; #rows_l]);
                let mut assigns = TokenStream::new();
                for (k, &e) in spec.exprs.iter().enumerate() {
                    if e != ctx.zero() {
                        let (r, c) = (Literal::usize_unsuffixed(k / cols), Literal::usize_unsuffixed(k % cols));
                        let rhs = printer.operand(e, Pos::Top)?;
                        assigns.extend(quote!(out[#r][#c] = #rhs;));
                    }
                }
                if assigns.is_empty() {
                    body.extend(quote!([[0.0; #cols_l]; #rows_l]));
                } else {
                    body.extend(quote!(let mut out = [[0.0; #cols_l]; #rows_l]; #assigns out));
                }
            }
        }

        let name = ident(spec.name);
        let doc = format!(" {}", spec.doc);
        let ops_doc = format!(" Operations: {ops}.");
        let inline = if ops.total() <= 40 { quote!(#[inline]) } else { TokenStream::new() };
        let vis = if spec.in_trait { TokenStream::new() } else { quote!(pub) };
        let tokens = quote! {
            #[doc = #doc]
            #[doc = ""]
            #[doc = #ops_doc]
            #inline
            #vis fn #name(&self, #(#arg_tokens),*) -> #ret_ty {
                #body
            }
        };
        Ok((tokens, helpers, FunctionStats { name: spec.name, ops, temporaries: program.temps.len() }))
    }

    /// Arguments `q: &[f64; NQ]`, ... of a function (`_q` when no symbol of
    /// the array is in `arg_used`), and the prologue destructuring the
    /// coordinates in `destructured` and binding `p` when it reads parameters.
    fn prologue(&self, args: &[Arg], arg_used: &BTreeSet<Sym>, destructured: &BTreeSet<Sym>) -> (Vec<TokenStream>, TokenStream) {
        let m = &self.d.model;
        let mut body = TokenStream::new();
        let mut arg_tokens = Vec::new();
        for &a in args {
            let (n, idents) = match a {
                Arg::Q => (m.nq(), &self.q_idents),
                Arg::V => (m.nv(), &self.v_idents),
                Arg::U => (m.nu(), &self.u_idents),
                Arg::A => (m.nv(), &self.a_idents),
            };
            let name = arg_name(a);
            let sym = |i: usize| match a {
                Arg::Q => Sym::Q(i as u32),
                Arg::V => Sym::V(i as u32),
                Arg::U => Sym::U(i as u32),
                Arg::A => Sym::A(i as u32),
            };
            let passed = (0..n).any(|i| arg_used.contains(&sym(i)));
            let read = (0..n).any(|i| destructured.contains(&sym(i)));
            let arg = ident(&if passed || read { name.to_string() } else { format!("_{name}") });
            let len = Literal::usize_unsuffixed(n);
            arg_tokens.push(quote!(#arg: &[f64; #len]));
            if read {
                let pats = (0..n).map(|i| {
                    if destructured.contains(&sym(i)) {
                        let id = ident(&idents[i]);
                        quote!(#id)
                    } else {
                        quote!(_)
                    }
                });
                body.extend(quote!(let [#(#pats),*] = *#arg;));
            }
        }
        if destructured.iter().any(|s| matches!(s, Sym::P(_))) {
            body.extend(quote!(let p = &self.params;));
        }
        (arg_tokens, body)
    }
}

fn arg_name(a: Arg) -> &'static str {
    match a {
        Arg::Q => "q",
        Arg::V => "v",
        Arg::U => "u",
        Arg::A => "vdot",
    }
}

/// The state array a symbol belongs to (parameters: none).
fn arg_of(s: Sym) -> Option<Arg> {
    match s {
        Sym::Q(_) => Some(Arg::Q),
        Sym::V(_) => Some(Arg::V),
        Sym::U(_) => Some(Arg::U),
        Sym::A(_) => Some(Arg::A),
        Sym::P(_) => None,
    }
}

/// Unit of a parameter, for the doc comment of its field.
fn param_unit(model: &Model, p: &Parameter) -> &'static str {
    let prismatic = |j: usize| model.joints.get(j).is_some_and(|j| j.kind == JointKind::Prismatic);
    match p.target {
        ParamRef::Mass(_) => "kg",
        ParamRef::Com(..) | ParamRef::ParentPoint(..) | ParamRef::ChildPoint(..) => "m",
        ParamRef::Inertia(..) => "kg m^2",
        ParamRef::Stiffness(j) if prismatic(j) => "N/m",
        ParamRef::Stiffness(_) => "N m/rad",
        ParamRef::Damping(j) if prismatic(j) => "N s/m",
        ParamRef::Damping(_) => "N m s/rad",
        ParamRef::Rest(j) if prismatic(j) => "m",
        ParamRef::Rest(_) => "rad",
        ParamRef::Gravity(_) => "m/s^2",
    }
}

/// A string array literal.
fn str_array(names: &[String]) -> TokenStream {
    quote!([#(#names),*])
}

/// Start index in `q` of every quaternion, ascending.
pub fn quaternion_offsets(model: &Model) -> Vec<usize> {
    model
        .joints
        .iter()
        .zip(model.joint_slots())
        .filter_map(|(j, s)| match j.kind {
            JointKind::Free => Some(s.q + 3),
            JointKind::Spherical => Some(s.q),
            _ => None,
        })
        .collect()
}

/// The module text and per-function statistics.
pub fn emit_with_stats(d: &Derived, opts: &EmitOptions) -> Result<(String, Vec<FunctionStats>), EmitError> {
    let m = &d.model;
    let cx = ModuleCx::new(d, opts);
    let camel = camel_ident(&m.name);
    let ty = ident(&camel);
    let params_ty = ident(&format!("{camel}Params"));
    let (nq, nv, nu) = (m.nq(), m.nv(), m.nu());
    let (nq_l, nv_l, nu_l) =
        (Literal::usize_unsuffixed(nq), Literal::usize_unsuffixed(nv), Literal::usize_unsuffixed(nu));

    // ---- parameters ------------------------------------------------------------
    let mut fields = TokenStream::new();
    let mut defaults = TokenStream::new();
    for (p, f) in d.params.iter().zip(&cx.param_fields) {
        let doc = format!(" `{}` ({}); model file value {}.", p.path, param_unit(m, p), p.value);
        let v = float_tokens(p.value, "parameters")?;
        fields.extend(quote! { #[doc = #doc] pub #f: f64, });
        defaults.extend(quote! { #f: #v, });
    }
    let derivable = d.params.iter().all(|p| p.value == 0.0);
    let params_doc = format!(" Symbolic parameters of `{}`; `Default` holds the model file's values.", m.name);
    let params_item = if derivable {
        quote! {
            #[doc = #params_doc]
            #[derive(Debug, Clone, Copy, PartialEq, Default)]
            pub struct #params_ty { #fields }
        }
    } else {
        let allow = allowed_lints();
        quote! {
            #[doc = #params_doc]
            #[derive(Debug, Clone, Copy, PartialEq)]
            pub struct #params_ty { #fields }

            #allow
            impl Default for #params_ty {
                fn default() -> Self {
                    Self { #defaults }
                }
            }
        }
    };

    // ---- functions -------------------------------------------------------------
    let mut trait_fns = TokenStream::new();
    let mut inherent_fns = TokenStream::new();
    let mut stats = Vec::new();
    for spec in specs(d) {
        let (tokens, helpers, s) = cx.function(&spec)?;
        if spec.in_trait { trait_fns.extend(tokens) } else { inherent_fns.extend(tokens) }
        inherent_fns.extend(helpers);
        stats.push(s);
    }
    // The trait's forward dynamics is whichever route costs fewer operations.
    let ops_of = |name: &str| stats.iter().find(|s| s.name == name).map_or(usize::MAX, |s| s.ops.total());
    let (route, route_doc) = if ops_of("forward_dynamics_recursive") < ops_of("forward_dynamics_direct") {
        (ident("forward_dynamics_recursive"), " `vdot(q, v, u)`: the articulated-body route, the cheaper one for this model.")
    } else {
        (ident("forward_dynamics_direct"), " `vdot(q, v, u)`: the direct route, the cheaper one for this model.")
    };
    trait_fns.extend(quote! {
        #[doc = #route_doc]
        #[inline]
        fn forward_dynamics(&self, q: &[f64; #nq_l], v: &[f64; #nv_l], u: &[f64; #nu_l]) -> [f64; #nv_l] {
            self.#route(q, v, u)
        }
    });
    let nj_l = Literal::usize_unsuffixed(m.joints.len());
    inherent_fns.extend(quote! {
        /// Per joint `[fx, fy, fz, tx, ty, tz]`: the force and torque the parent
        /// transmits to the child through the joint (constraint plus actuation),
        /// at the origin of `F_JO`, in `F_JO` axes, after the accelerations are known.
        #[inline]
        pub fn joint_reactions(&self, q: &[f64; #nq_l], v: &[f64; #nv_l], u: &[f64; #nu_l]) -> [[f64; 6]; #nj_l] {
            let vdot = eomgen_runtime::Dynamics::forward_dynamics(self, q, v, u);
            self.joint_reactions_at(q, v, u, &vdot)
        }
    });

    let name = &m.name;
    let q_names = str_array(&m.q_names());
    let v_names = str_array(&m.v_names());
    let u_names = str_array(&m.u_names());
    let quats = quaternion_offsets(m).into_iter().map(Literal::usize_unsuffixed);
    let allow = allowed_lints();
    let type_doc = if m.description.is_empty() {
        format!(" Model `{name}`, generated by eomgen.")
    } else {
        format!(" {} (model `{name}`, generated by eomgen).", m.description.trim())
    };

    let runtime_check = crate::runtime_version::runtime_check();
    let file = quote! {
        #runtime_check

        #params_item

        #[doc = #type_doc]
        #[derive(Debug, Clone, Copy, PartialEq, Default)]
        pub struct #ty {
            pub params: #params_ty,
        }

        #allow
        impl #ty {
            /// Number of position coordinates.
            pub const NQ: usize = #nq_l;
            /// Number of velocity coordinates.
            pub const NV: usize = #nv_l;
            /// Number of inputs.
            pub const NU: usize = #nu_l;

            /// The model with the parameter values of the model file.
            pub fn new() -> Self {
                Self::default()
            }

            /// The model with other parameter values.
            pub fn with_params(params: #params_ty) -> Self {
                Self { params }
            }

            #inherent_fns
        }

        #allow
        impl eomgen_runtime::Dynamics<#nq_l, #nv_l, #nu_l> for #ty {
            type Params = #params_ty;
            const NAME: &'static str = #name;
            const Q_NAMES: [&'static str; #nq_l] = #q_names;
            const V_NAMES: [&'static str; #nv_l] = #v_names;
            const U_NAMES: [&'static str; #nu_l] = #u_names;
            const QUATERNIONS: &'static [usize] = &[#(#quats),*];

            fn params(&self) -> &Self::Params {
                &self.params
            }

            fn params_mut(&mut self) -> &mut Self::Params {
                &mut self.params
            }

            #trait_fns
        }
    };

    let parsed: syn::File = syn::parse2(file).map_err(|e| EmitError::Syntax(e.to_string()))?;
    let body = space_items(&prettyplease::unparse(&parsed));
    Ok((format!("{}{body}", header(d, opts, &stats)), stats))
}

/// A blank line between consecutive items (prettyplease packs them): after
/// a closing brace that ends an item, before the next item's docs,
/// attributes or keyword. Function bodies are straight-line, so a `}` alone on
/// a line always ends an item, a struct or an impl.
fn space_items(text: &str) -> String {
    let mut out = String::with_capacity(text.len() + text.len() / 20);
    let mut lines = text.lines().peekable();
    while let Some(line) = lines.next() {
        out.push_str(line);
        out.push('\n');
        let closes = line.trim() == "}";
        let next_starts_item = lines.peek().is_some_and(|n| {
            let n = n.trim_start();
            ["///", "#[", "pub ", "fn ", "impl", "const ", "type "].iter().any(|k| n.starts_with(k))
        });
        let field_ends = line.trim_end().ends_with(',') || line.trim_end().ends_with(';');
        if (closes || (field_ends && is_item_line(line))) && next_starts_item {
            out.push('\n');
        }
    }
    out
}

/// `const X: .. = ..;` / `type P = ..;` at item level (not a `let`).
fn is_item_line(line: &str) -> bool {
    let t = line.trim_start();
    t.starts_with("const ") || t.starts_with("pub const ") || t.starts_with("type ")
}

/// The module text of a derived model (see the module docs).
pub fn emit(d: &Derived, opts: &EmitOptions) -> Result<String, EmitError> {
    emit_with_stats(d, opts).map(|(text, _)| text)
}

/// `//` comment lines: provenance, sizes, op counts. (Inner attributes and
/// `//!` are avoided: the module is meant for `include!`.)
fn header(d: &Derived, opts: &EmitOptions, stats: &[FunctionStats]) -> String {
    let m = &d.model;
    let (hash, what) = match &opts.source_bytes {
        Some(bytes) => (fnv1a64(bytes), "model file"),
        None => (fnv1a64(format!("{m:?}").as_bytes()), "canonical model"),
    };
    let mut h = String::new();
    let from = opts.source_name.as_deref().map(|s| format!(" from {s}")).unwrap_or_default();
    h.push_str(&format!("// Generated by eomgen {}{from}. Do not edit.\n", env!("CARGO_PKG_VERSION")));
    h.push_str(&format!("// Model `{}`", m.name));
    let desc: Vec<&str> = m.description.lines().map(str::trim).filter(|l| !l.is_empty()).collect();
    if desc.is_empty() {
        h.push('\n');
    } else {
        h.push_str(&format!(": {}\n", desc[0]));
        for l in &desc[1..] {
            h.push_str(&format!("//   {l}\n"));
        }
    }
    h.push_str(&format!("// FNV-1a 64 of the {what}: {hash:016x}\n"));
    h.push_str(&format!(
        "// nq = {}, nv = {}, nu = {}, symbolic parameters: {}\n",
        m.nq(),
        m.nv(),
        m.nu(),
        d.params.len()
    ));
    h.push_str("// Operations per function (each shared subexpression once):\n");
    for s in stats {
        h.push_str(&format!("//   {:<20} {}; {} temporaries\n", s.name, s.ops, s.temporaries));
    }
    h.push('\n');
    h
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn literals_are_finite_floats() {
        let lit = |x: f64| float_tokens(x, "f").map(|t| t.to_string());
        assert_eq!(lit(3.0).as_deref(), Ok("3.0"));
        assert_eq!(lit(-0.5).as_deref(), Ok("- 0.5"));
        assert_eq!(lit(1e-20).as_deref(), Ok("1e-20"));
        assert_eq!(lit(2.5e300).as_deref(), Ok("2.5e300"));
        assert!(matches!(lit(f64::NAN), Err(EmitError::NonFinite { .. })));
        assert!(matches!(lit(f64::INFINITY), Err(EmitError::NonFinite { .. })));
    }
}
