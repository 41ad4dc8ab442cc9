//! Readable names of the symbols of a derived model, in text, LaTeX and
//! MathML, with the legend that maps them back to the model file.
//!
//! Coordinates, rates and inputs are numbered from 1 in state order: `q1`,
//! `v1`, `u1` (LaTeX `q_{1}`, `\dot{q}_{1}` where `v` is the time derivative
//! of a position coordinate, `u_{1}`). Parameters take a letter by kind and
//! the 1-based index of their body or joint in the file: `m1` (mass of body
//! 1), `c1x` (its CoM, x), `I1zz` (its inertia), `a2x` / `b2x` (parent /
//! child point of joint 2), `k2`, `d2`, `r2` (spring stiffness, damping,
//! rest of joint 2), `gy` (gravity).

use crate::model::{LoadKind, Model, ParamRef, Parameter};
use crate::symbolic::Sym;

/// One name in the three output forms.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Name {
    /// Plain text, e.g. `c1x`.
    pub text: String,
    /// LaTeX, e.g. `c_{1x}`.
    pub latex: String,
    /// A single MathML element (`<mi>`, `<msub>`, ...), without `<math>`.
    pub mathml: String,
}

/// `<mi>x</mi>` / `<mn>1</mn>` pieces of a subscript like `1zz` or `x`.
fn mathml_subscript(sub: &str) -> String {
    let split = sub.find(|c: char| !c.is_ascii_digit()).unwrap_or(sub.len());
    let (digits, rest) = sub.split_at(split);
    let mut parts = Vec::new();
    if !digits.is_empty() {
        parts.push(format!("<mn>{digits}</mn>"));
    }
    if !rest.is_empty() {
        parts.push(format!("<mi>{}</mi>", escape(rest)));
    }
    match parts.len() {
        1 => parts.remove(0),
        _ => format!("<mrow>{}</mrow>", parts.concat()),
    }
}

/// Escape for XML text and attributes (see [`crate::text::xml`]).
pub use crate::text::xml as escape;

impl Name {
    /// `base` with subscript `sub`: `m1`, `m_{1}`, `<msub><mi>m</mi><mn>1</mn></msub>`.
    /// `latex_base` / `mathml_base` replace `base` in those forms (e.g. `\dot{q}`).
    pub fn subscripted(base: &str, latex_base: &str, mathml_base: &str, sub: &str) -> Name {
        Name {
            text: format!("{base}{sub}"),
            latex: format!("{latex_base}_{{{sub}}}"),
            mathml: format!("<msub>{mathml_base}{}</msub>", mathml_subscript(sub)),
        }
    }

    /// A plain letter or word with a subscript: `M12`, `h1`.
    pub fn simple(base: &str, sub: &str) -> Name {
        Name::subscripted(base, base, &format!("<mi>{}</mi>", escape(base)), sub)
    }

    /// An identifier such as a temporary `w3` (`w_{3}`) or `omega_bus_x` (upright).
    pub fn ident(name: &str) -> Name {
        let split = name.find(|c: char| c.is_ascii_digit()).unwrap_or(name.len());
        let (head, digits) = name.split_at(split);
        if head.len() == 1 && !digits.is_empty() && digits.chars().all(|c| c.is_ascii_digit()) {
            return Name::simple(head, digits);
        }
        Name {
            text: name.to_owned(),
            latex: format!("\\mathit{{{}}}", name.replace('_', "\\_")),
            mathml: format!("<mi>{}</mi>", escape(name)),
        }
    }
}

/// One row of the legend: a symbol, what it is in the model, its unit, and
/// (for parameters) the value in the model file.
#[derive(Clone, Debug, PartialEq)]
pub struct LegendRow {
    /// The symbol.
    pub name: Name,
    /// `<joint>.<coordinate>`, `<joint>.torque`, a parameter path.
    pub meaning: String,
    /// SI unit.
    pub unit: &'static str,
    /// The model file's value (parameters only).
    pub value: Option<f64>,
}

/// Names of every symbol of a derived model.
#[derive(Clone, Debug)]
pub struct Symbols {
    q: Vec<Name>,
    v: Vec<Name>,
    u: Vec<Name>,
    p: Vec<Name>,
    /// Position coordinates, then velocity coordinates, inputs and symbolic parameters.
    pub legend: Vec<LegendRow>,
    /// `v_k = d q_j / dt` (revolute, prismatic and free-joint translation): `Some(j)`.
    pub v_is_rate_of: Vec<Option<usize>>,
}

const XYZ: [&str; 3] = ["x", "y", "z"];
const INERTIA: [[&str; 3]; 3] = [["xx", "xy", "xz"], ["xy", "yy", "yz"], ["xz", "yz", "zz"]];

impl Symbols {
    /// Names of the coordinates, rates and inputs of `model` and of its symbolic parameters `params`.
    pub fn new(model: &Model, params: &[Parameter]) -> Symbols {
        let mut legend = Vec::new();
        let (mut q, mut v, mut u) = (Vec::new(), Vec::new(), Vec::new());
        let mut v_is_rate_of = Vec::new();
        let mut q_rows = Vec::new();
        let slots = model.joint_slots();
        for (j, s) in model.joints.iter().zip(&slots) {
            for (k, coord) in j.kind.q_names().iter().enumerate() {
                let name = Name::simple("q", &(s.q + k + 1).to_string());
                let unit = j.kind.model().q_units()[k];
                q_rows.push(LegendRow { name: name.clone(), meaning: format!("{}.{coord}", j.name), unit, value: None });
                q.push(name);
            }
            for (k, coord) in j.kind.v_names().iter().enumerate() {
                let index = s.v + k + 1;
                // revolute, prismatic: the rate of the coordinate; free: the
                // first three are the rate of the position (model-format.md).
                let rate_of = j.kind.model().v_is_rate_of()[k].map(|jq| s.q + jq);
                let name = match rate_of {
                    Some(jq) => Name {
                        text: format!("v{index}"),
                        latex: format!("\\dot{{q}}_{{{}}}", jq + 1),
                        mathml: format!("<msub><mover><mi>q</mi><mo>&#x2D9;</mo></mover><mn>{}</mn></msub>", jq + 1),
                    },
                    None => Name::simple("v", &index.to_string()),
                };
                let unit = j.kind.model().v_units()[k];
                legend.push(LegendRow { name: name.clone(), meaning: format!("{}.{coord}", j.name), unit, value: None });
                v.push(name);
                v_is_rate_of.push(rate_of);
            }
        }
        // all positions first, then all velocities
        legend.splice(0..0, q_rows);
        let mut units: Vec<&'static str> = model
            .joints
            .iter()
            .filter(|j| j.is_actuated())
            .map(|j| j.kind.model().input_unit())
            .collect();
        for l in &model.loads {
            match l.kind {
                LoadKind::Force { .. } => units.push("N"),
                LoadKind::Torque => units.extend(["N m"; 3]),
            }
        }
        for (k, (meaning, unit)) in model.u_names().into_iter().zip(units).enumerate() {
            let name = Name::simple("u", &(k + 1).to_string());
            legend.push(LegendRow { name: name.clone(), meaning, unit, value: None });
            u.push(name);
        }
        let mut p = Vec::new();
        for param in params {
            let (name, unit) = parameter_name(model, param.target);
            legend.push(LegendRow { name: name.clone(), meaning: param.path.clone(), unit, value: Some(param.value) });
            p.push(name);
        }
        Symbols { q, v, u, p, legend, v_is_rate_of }
    }

    /// The name of `s` (`vdot` and out-of-range symbols get generic names).
    pub fn name(&self, s: Sym) -> Name {
        let pick = |names: &[Name], i: u32| names.get(i as usize).cloned();
        let found = match s {
            Sym::Q(i) => pick(&self.q, i),
            Sym::V(i) => pick(&self.v, i),
            Sym::U(i) => pick(&self.u, i),
            Sym::P(i) => pick(&self.p, i),
            Sym::A(i) => Some(Name {
                text: format!("vdot{}", i + 1),
                latex: format!("\\dot{{v}}_{{{}}}", i + 1),
                mathml: format!("<msub><mover><mi>v</mi><mo>&#x2D9;</mo></mover><mn>{}</mn></msub>", i + 1),
            }),
        };
        found.unwrap_or_else(|| {
            let (base, i) = match s {
                Sym::Q(i) => ("q", i),
                Sym::V(i) => ("v", i),
                Sym::U(i) => ("u", i),
                Sym::P(i) => ("p", i),
                Sym::A(i) => ("a", i),
            };
            Name::simple(base, &(i + 1).to_string())
        })
    }

    /// `(text, latex)` names, the form [`crate::symbolic::print::SymNames`] takes.
    pub fn text_latex(&self, s: Sym) -> (String, String) {
        let n = self.name(s);
        (n.text, n.latex)
    }
}

/// Name and unit of one parameter (see the module docs).
fn parameter_name(model: &Model, p: ParamRef) -> (Name, &'static str) {
    let spring = |j: usize, k: usize| model.joints[j].kind.model().spring_units()[k];
    let indexed = |base: &str, index: usize, suffix: &str| Name::simple(base, &format!("{}{suffix}", index + 1));
    match p {
        ParamRef::Mass(b) => (indexed("m", b, ""), "kg"),
        ParamRef::Com(b, k) => (indexed("c", b, XYZ[k]), "m"),
        ParamRef::Inertia(b, r, c) => (indexed("I", b, INERTIA[r][c]), "kg m²"),
        ParamRef::ParentPoint(j, k) => (indexed("a", j, XYZ[k]), "m"),
        ParamRef::ChildPoint(j, k) => (indexed("b", j, XYZ[k]), "m"),
        ParamRef::Stiffness(j) => (indexed("k", j, ""), spring(j, 0)),
        ParamRef::Damping(j) => (indexed("d", j, ""), spring(j, 1)),
        ParamRef::Rest(j) => (indexed("r", j, ""), spring(j, 2)),
        ParamRef::Gravity(k) => (Name::simple("g", XYZ[k]), "m/s²"),
        ParamRef::GravityMu => (Name { text: "mu".into(), latex: "\\mu".into(), mathml: "<mi>μ</mi>".into() }, "m³/s²"),
        ParamRef::J2Coefficient => (Name::simple("J", "2"), "1"),
        ParamRef::J2Radius => (Name::simple("R", "e"), "m"),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_in_three_forms() {
        let n = Name::simple("c", "1x");
        assert_eq!(n.text, "c1x");
        assert_eq!(n.latex, "c_{1x}");
        assert_eq!(n.mathml, "<msub><mi>c</mi><mrow><mn>1</mn><mi>x</mi></mrow></msub>");
        assert_eq!(Name::ident("w12").latex, "w_{12}");
        assert_eq!(Name::ident("omega_bus_x").latex, "\\mathit{omega\\_bus\\_x}");
        assert_eq!(Name::ident("a<b").mathml, "<mi>a&lt;b</mi>");
    }
}
