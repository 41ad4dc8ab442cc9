//! The equations `eomgen show` and `eomgen report` print: the nonzero
//! entries of `M` (upper triangle), `h`, `Q`, and the kinematics (`qdot`,
//! body angular velocities), each in canonical simplified form
//! ([`Poly::render`]) or, when too large, over shared named intermediates.

use std::collections::HashSet;

use crate::derive::Derived;
use crate::symbolic::print::{Flavor, Printer};
use crate::symbolic::{CanonOptions, CseOptions, Expr, Poly, Program, Sym};

use super::mathml;
use super::names::{Name, Symbols};

/// Which equations to show.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Part {
    /// The mass matrix `M(q)` (upper triangle).
    MassMatrix,
    /// The bias forces `h(q, v)`.
    Bias,
    /// The generalized forces `Q(q, v, u)`.
    Forces,
    /// `qdot` and the bodies' angular velocities.
    Kinematics,
}

impl Part {
    /// Every part, in printing order.
    pub const ALL: [Part; 4] = [Part::MassMatrix, Part::Bias, Part::Forces, Part::Kinematics];
}

/// One equation `label = expr`.
#[derive(Clone, Debug)]
pub struct Entry {
    /// Left-hand side, e.g. `M12`.
    pub label: Name,
    /// Right-hand side.
    pub expr: Expr,
}

/// A group of equations with a heading.
#[derive(Clone, Debug)]
pub struct Section {
    /// Which part of the equations.
    pub part: Part,
    /// Heading.
    pub title: String,
    /// What the entries are and what is left out (e.g. zero entries).
    pub note: String,
    /// The nonzero entries.
    pub entries: Vec<Entry>,
}

/// Output form of [`render`].
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Form {
    /// Plain text.
    Text,
    /// LaTeX (amsmath).
    Latex,
    /// Presentation MathML.
    MathMl,
}

/// Printed right-hand sides, per section and entry, and the shared `where`
/// definitions of the entries too large to print whole.
#[derive(Clone, Debug, Default)]
pub struct Printed {
    /// Per section, each entry's label and printed right-hand side.
    pub sections: Vec<Vec<(Name, String)>>,
    /// The named intermediates the entries use, in order of definition.
    pub definitions: Vec<(Name, String)>,
}

/// An entry with more canonical terms than this is printed over named intermediates.
pub const MAX_TERMS: usize = 12;

/// First coordinate of each unit quaternion in `q`.
pub fn quaternion_starts(d: &Derived) -> Vec<usize> {
    d.model.quaternion_offsets()
}

fn label(base: &str, latex_base: &str, mathml_base: &str, indices: &[usize], n: usize) -> Name {
    let sub = if n < 10 {
        indices.iter().map(|i| (i + 1).to_string()).collect::<String>()
    } else {
        indices.iter().map(|i| (i + 1).to_string()).collect::<Vec<_>>().join(",")
    };
    Name::subscripted(base, latex_base, mathml_base, &sub)
}

/// The sections of `parts`, in the order of [`Part::ALL`]; entries that are
/// zero (structurally or in canonical form) are left out.
pub fn sections(d: &mut Derived, parts: &[Part], symbols: &Symbols) -> Vec<Section> {
    let nv = d.mass_matrix.len();
    let mut out = Vec::new();
    for part in Part::ALL.into_iter().filter(|p| parts.contains(p)) {
        let section = match part {
            Part::MassMatrix => {
                let mut entries = Vec::new();
                for i in 0..nv {
                    for j in i..nv {
                        entries.push(Entry { label: label("M", "M", "<mi>M</mi>", &[i, j], nv), expr: d.mass_matrix[i][j] });
                    }
                }
                Section {
                    part,
                    title: "Mass matrix M(q)".into(),
                    note: "M is symmetric: the upper triangle is shown (M_ji = M_ij); entries not listed are zero.".into(),
                    entries,
                }
            }
            Part::Bias => Section {
                part,
                title: "Bias h(q, v): Coriolis, centrifugal, gyroscopic and gravity terms".into(),
                note: "M(q) vdot + h(q, v) = Q(q, v, u); entries not listed are zero.".into(),
                entries: (0..nv)
                    .map(|i| Entry { label: label("h", "h", "<mi>h</mi>", &[i], nv), expr: d.bias[i] })
                    .collect(),
            },
            Part::Forces => Section {
                part,
                title: "Generalized forces Q(q, v, u): inputs, springs, dampers, loads".into(),
                note: "Entries not listed are zero.".into(),
                entries: (0..nv)
                    .map(|i| Entry { label: label("Q", "Q", "<mi>Q</mi>", &[i], nv), expr: d.generalized_forces[i] })
                    .collect(),
            },
            Part::Kinematics => kinematics(d, symbols),
        };
        out.push(section);
    }
    let quats = quaternion_starts(d);
    let opts = CanonOptions { unit_quaternions: &quats, max_terms: 2_000 };
    for s in &mut out {
        let exprs: Vec<Expr> = s.entries.iter().map(|e| e.expr).collect();
        let polys = Poly::from_exprs(&d.ctx, &exprs, &opts);
        let keep: Vec<bool> =
            exprs.iter().zip(&polys).map(|(e, p)| !d.ctx.is_zero(*e) && !matches!(p, Ok(p) if p.is_zero())).collect();
        let mut k = keep.iter();
        s.entries.retain(|_| *k.next().unwrap_or(&true));
    }
    out
}

/// `qdot` where it is not a rate by definition, and every body's angular
/// velocity in its own axes, `omega_B = R_{I,B}^T J_w v` (thesis eq. 2.14).
fn kinematics(d: &mut Derived, symbols: &Symbols) -> Section {
    let nq = d.qdot.len();
    let mut entries = Vec::new();
    for (j, &e) in d.qdot.iter().enumerate() {
        let trivial = matches!(d.ctx.node(e), crate::symbolic::Node::Sym(Sym::V(k))
            if symbols.v_is_rate_of.get(*k as usize) == Some(&Some(j)));
        if !trivial {
            let q = label("q", "q", "<mi>q</mi>", &[j], nq);
            let name = Name {
                text: format!("qdot{}", j + 1),
                latex: format!("\\dot{{q}}_{{{}}}", j + 1),
                mathml: q.mathml.replacen("<mi>q</mi>", "<mover><mi>q</mi><mo>&#x2D9;</mo></mover>", 1),
            };
            entries.push(Entry { label: name, expr: e });
        }
    }
    let nv = d.mass_matrix.len();
    for (b, body) in d.model.bodies.clone().iter().enumerate() {
        let out = &d.bodies[b];
        let jac: Vec<Vec<Expr>> = out.jacobian[..3].to_vec();
        let rotation = out.rotation;
        let ctx = &mut d.ctx;
        let omega_inertial: [Expr; 3] = std::array::from_fn(|k| {
            let terms: Vec<Expr> = (0..nv)
                .map(|c| {
                    let v = ctx.sym(Sym::V(c as u32));
                    ctx.mul(jac[k][c], v)
                })
                .collect();
            ctx.sum(&terms)
        });
        let omega_body = ctx.mat_t_vec(&rotation, omega_inertial);
        for (k, axis) in ["x", "y", "z"].iter().enumerate() {
            let name = Name {
                text: format!("omega_{}.{axis}", body.name),
                latex: format!("\\omega_{{\\mathrm{{{}}},{axis}}}", body.name.replace('_', "\\_")),
                mathml: format!(
                    "<msub><mi>&#x3C9;</mi><mrow><mtext>{}</mtext><mo>,</mo><mi>{axis}</mi></mrow></msub>",
                    super::names::escape(&body.name)
                ),
            };
            entries.push(Entry { label: name, expr: omega_body[k] });
        }
    }
    Section {
        part: Part::Kinematics,
        title: "Kinematics: qdot(q, v) and body angular velocities".into(),
        note: "qdot rows that are a rate by definition (qdot_j = v_k) are left out; omega_<body> is the \
               absolute angular velocity of the body in its own axes; zero components are left out."
            .into(),
        entries,
    }
}

/// Print the sections: small entries in grouped canonical form, the others
/// as expressions over named intermediates `w0, w1, ...` shared by all sections.
pub fn render(d: &Derived, sections: &[Section], symbols: &Symbols, form: Form) -> Printed {
    let quats = quaternion_starts(d);
    let opts = CanonOptions { unit_quaternions: &quats, max_terms: 2_000 };
    let exprs: Vec<Expr> = sections.iter().flat_map(|s| s.entries.iter().map(|e| e.expr)).collect();
    let polys = Poly::from_exprs(&d.ctx, &exprs, &opts);
    let names = |s: Sym| symbols.text_latex(s);
    let mut printed: Vec<Option<String>> = polys
        .iter()
        .map(|p| match p {
            Ok(p) if p.len() <= MAX_TERMS => Some(match form {
                Form::Text => p.render(Flavor::Text, &names),
                Form::Latex => p.render(Flavor::Latex, &names),
                Form::MathMl => mathml::poly(p, symbols),
            }),
            _ => None,
        })
        .collect();
    let large: Vec<Expr> = exprs.iter().zip(&printed).filter(|(_, s)| s.is_none()).map(|(e, _)| *e).collect();
    let mut definitions = Vec::new();
    if !large.is_empty() {
        let (defs, rhs) = render_large(d, &large, symbols, form);
        definitions = defs;
        let mut rhs = rhs.into_iter();
        for slot in printed.iter_mut().filter(|s| s.is_none()) {
            *slot = rhs.next();
        }
    }
    let mut printed = printed.into_iter().map(Option::unwrap_or_default);
    let sections = sections
        .iter()
        .map(|s| s.entries.iter().map(|e| (e.label.clone(), printed.next().unwrap_or_default())).collect())
        .collect();
    Printed { sections, definitions }
}

/// The entries too large for the canonical form, over named intermediates:
/// (the intermediates' definitions, the entries' right-hand sides).
fn render_large(d: &Derived, large: &[Expr], symbols: &Symbols, form: Form) -> (Vec<(Name, String)>, Vec<String>) {
    // As `symbolic::print::render_entries`, without naming every sin/cos of a coordinate.
    let cse = CseOptions {
        temp_prefix: "w".into(),
        max_inline_ops: 24,
        max_inline_depth: 6,
        name_trig_of_coordinates: false,
        ..CseOptions::default()
    };
    let program = Program::with_options(&d.ctx, large, &cse);
    // An entry that is itself a temporary (a node the derivation named,
    // e.g. `h_0`) is printed by its own structure, and its definition is
    // left out unless another definition or entry uses it.
    let mut used: HashSet<usize> = HashSet::new();
    for e in program.temps.iter().map(|t| t.expr).chain(large.iter().copied()) {
        program.named_children(&d.ctx, e, &mut |j| {
            used.insert(j);
        });
    }
    let hidden: HashSet<Expr> =
        large.iter().copied().filter(|&e| program.temp_of(e).is_some_and(|j| !used.contains(&j))).collect();
    let temp_name = |e: Expr| if hidden.contains(&e) { None } else { program.name_of(e).map(Name::ident) };
    let shown = || program.temps.iter().filter(|t| !hidden.contains(&t.expr));
    match form {
        Form::Text | Form::Latex => {
            let flavor = if form == Form::Text { Flavor::Text } else { Flavor::Latex };
            let pick = move |n: Name| if flavor == Flavor::Text { n.text } else { n.latex };
            let leaf = |s: Sym| pick(symbols.name(s));
            let named = |e: Expr| temp_name(e).map(pick);
            let printer = Printer { ctx: &d.ctx, flavor, leaf: &leaf, named: &named };
            let definitions = shown().map(|t| (Name::ident(&t.name), printer.node(t.expr))).collect();
            (definitions, large.iter().map(|&e| printer.node(e)).collect())
        }
        Form::MathMl => {
            let named = |e: Expr| temp_name(e).map(|n| n.mathml);
            let printer = mathml::Printer { ctx: &d.ctx, symbols, named: &named };
            let definitions = shown().map(|t| (Name::ident(&t.name), printer.node(t.expr))).collect();
            (definitions, large.iter().map(|&e| printer.node(e)).collect())
        }
    }
}
