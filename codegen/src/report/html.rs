//! The self-contained HTML report of `eomgen report`: topology drawn as an
//! inline SVG tree, parameter tables, state layout, operation counts and the
//! equations in MathML. No scripts, fonts or links outside the file; the
//! markup is well-formed XML (XHTML-style, every element closed).

use std::fmt::Write as _;

use crate::derive::{Derived, ModelStats};
use crate::model::{Inertia, LoadKind, Model, Parent, Shape};
use crate::number_format::{human, human_list};

use super::equations::{self, Form, Part};
use super::names::{Symbols, escape};

const STYLE: &str = "body{font-family:sans-serif;max-width:70em;margin:2em auto;padding:0 1em;color:#222}\
table{border-collapse:collapse;margin:0.5em 0 1.5em}td,th{border:1px solid #bbb;padding:0.2em 0.6em;text-align:left}\
th{background:#eee}td.n{text-align:right;font-variant-numeric:tabular-nums}\
.eq{overflow-x:auto;overflow-y:hidden;padding:0.3em 0}.note{color:#555;font-size:0.9em}svg text{font-family:sans-serif}";

fn vec3(v: &[f64; 3]) -> String {
    human_list(v)
}

fn inertia_text(i: &Inertia) -> String {
    if i.principal {
        format!("principal {}", human_list(&[i.xx, i.yy, i.zz]))
    } else {
        let [xx, yy, zz, xy, xz, yz] = [i.xx, i.yy, i.zz, i.xy, i.xz, i.yz].map(human);
        format!("xx {xx}, yy {yy}, zz {zz}, xy {xy}, xz {xz}, yz {yz}")
    }
}

fn shape_text(s: &Option<Shape>) -> String {
    match s {
        None => "none".into(),
        Some(Shape::Box { size }) => format!("box {}", vec3(size)),
        Some(Shape::Cylinder { radius, length, axis }) => {
            format!("cylinder r {}, length {}, axis {}", human(*radius), human(*length), ["x", "y", "z"][axis.index()])
        }
        Some(Shape::Sphere { radius }) => format!("sphere r {}", human(*radius)),
    }
}

fn parent_name(m: &Model, p: Parent) -> &str {
    match p {
        Parent::World => "world",
        Parent::Body(b) => &m.bodies[b].name,
    }
}

/// A table from a header and rows of already escaped cells (`(text, numeric)`).
fn table(out: &mut String, header: &[&str], rows: &[Vec<(String, bool)>]) {
    out.push_str("<table><tr>");
    for h in header {
        let _ = write!(out, "<th>{}</th>", escape(h));
    }
    out.push_str("</tr>\n");
    for r in rows {
        out.push_str("<tr>");
        for (cell, numeric) in r {
            let class = if *numeric { " class=\"n\"" } else { "" };
            let _ = write!(out, "<td{class}>{cell}</td>");
        }
        out.push_str("</tr>\n");
    }
    out.push_str("</table>\n");
}

fn cell(s: impl AsRef<str>) -> (String, bool) {
    (escape(s.as_ref()), false)
}

fn num_cell(s: impl AsRef<str>) -> (String, bool) {
    (escape(s.as_ref()), true)
}

/// Node of the topology drawing: world (index 0) or body `b` (index `b + 1`).
struct TreeNode {
    label: String,
    children: Vec<(usize, String)>, // (node, edge label)
    depth: usize,
    x: f64,
}

const BOX_W: f64 = 150.0;
const BOX_H: f64 = 34.0;
const COL: f64 = 180.0;
const ROW: f64 = 100.0;

/// The bodies and `world` (node 0) as a tree with depths and x positions in
/// columns, and the number of leaf columns.
fn tree_layout(m: &Model) -> (Vec<TreeNode>, f64) {
    let mut nodes: Vec<TreeNode> = std::iter::once("world".to_string())
        .chain(m.bodies.iter().map(|b| b.name.clone()))
        .map(|label| TreeNode { label, children: vec![], depth: 0, x: 0.0 })
        .collect();
    for j in &m.joints {
        let parent = match j.parent {
            Parent::World => 0,
            Parent::Body(b) => b + 1,
        };
        nodes[parent].children.push((j.child + 1, format!("{} ({})", j.name, j.kind.as_str())));
    }
    // Edge labels sit just above the child box, where sibling edges are a column apart.
    // Depths top-down (joints list parents first), x by post-order leaf slots.
    for j in &m.joints {
        let parent = match j.parent {
            Parent::World => 0,
            Parent::Body(b) => b + 1,
        };
        nodes[j.child + 1].depth = nodes[parent].depth + 1;
    }
    let mut next_leaf = 0.0;
    let mut stack = vec![(0usize, false)];
    while let Some((n, expanded)) = stack.pop() {
        if nodes[n].children.is_empty() {
            nodes[n].x = next_leaf;
            next_leaf += 1.0;
        } else if expanded {
            let xs: Vec<f64> = nodes[n].children.iter().map(|(c, _)| nodes[*c].x).collect();
            nodes[n].x = (xs[0] + xs[xs.len() - 1]) / 2.0;
        } else {
            stack.push((n, true));
            for (c, _) in nodes[n].children.iter().rev() {
                stack.push((*c, false));
            }
        }
    }
    (nodes, next_leaf)
}

/// The topology as an SVG tree: one box per body and one for `world` at the
/// top, edges labelled `joint (kind)`; a layered layout with leaves side by
/// side and every parent centred over its children.
pub fn topology_svg(m: &Model) -> String {
    let (nodes, leaves) = tree_layout(m);
    let depth = nodes.iter().map(|n| n.depth).max().unwrap_or(0);
    let width = (leaves.max(1.0)) * COL + 20.0;
    let height = depth as f64 * ROW + BOX_H + 20.0;
    let centre = |n: &TreeNode| (10.0 + n.x * COL + COL / 2.0, 10.0 + n.depth as f64 * ROW);
    let mut s = format!(
        "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{width}\" height=\"{height}\" viewBox=\"0 0 {width} {height}\" role=\"img\">\n<title>Topology of {}</title>\n",
        escape(&m.name)
    );
    for n in &nodes {
        let (x0, y0) = centre(n);
        for (c, label) in &n.children {
            let (x1, y1) = centre(&nodes[*c]);
            let (ya, yb) = (y0 + BOX_H, y1);
            let _ = writeln!(
                s,
                "<g class=\"joint\"><line x1=\"{x0}\" y1=\"{ya}\" x2=\"{x1}\" y2=\"{yb}\" stroke=\"#666\" stroke-width=\"1.5\"/>\
<text x=\"{}\" y=\"{}\" font-size=\"11\" text-anchor=\"middle\" fill=\"#333\" stroke=\"#fff\" stroke-width=\"3\" paint-order=\"stroke\">{}</text></g>",
                x1,
                yb - 7.0,
                escape(label)
            );
        }
    }
    for (i, n) in nodes.iter().enumerate() {
        let (x, y) = centre(n);
        let (fill, class) = if i == 0 { ("#dde6f0", "world") } else { ("#fdf6e3", "body") };
        let _ = writeln!(
            s,
            "<g class=\"{class}\"><rect x=\"{}\" y=\"{y}\" width=\"{BOX_W}\" height=\"{BOX_H}\" rx=\"5\" fill=\"{fill}\" stroke=\"#555\"/>\
<text x=\"{x}\" y=\"{}\" font-size=\"13\" text-anchor=\"middle\">{}</text></g>",
            x - BOX_W / 2.0,
            y + BOX_H / 2.0 + 4.5,
            escape(&n.label)
        );
    }
    s.push_str("</svg>\n");
    s
}

fn stats_table(out: &mut String, s: &ModelStats) {
    let rows: Vec<Vec<(String, bool)>> = crate::cli::show::stats_rows(s)
        .iter()
        .map(|(name, c)| {
            let mut r = vec![cell(name)];
            r.extend([c.add, c.mul, c.div, c.trig, c.sqrt, c.pow, c.total()].map(|x| num_cell(x.to_string())));
            r
        })
        .collect();
    table(out, &["function", "add", "mul", "div", "trig", "sqrt", "pow", "total"], &rows);
    let _ = writeln!(
        out,
        "<p>Cheaper forward dynamics: <strong>{}</strong> ({} vs {} operations, direct vs recursive).</p>",
        crate::cli::show::cheaper_route(s),
        s.forward_direct.total(),
        s.forward_recursive.total()
    );
}

/// The report page of a derived model.
pub fn report(d: &mut Derived) -> String {
    let symbols = Symbols::new(&d.model, &d.params);
    let m = d.model.clone();
    let mut o = String::new();
    page_head(&mut o, &m);
    o.push_str("<h2>Topology</h2>\n");
    o.push_str(&topology_svg(&m));
    bodies_section(&mut o, &m);
    joints_section(&mut o, &m);
    loads_and_gravity_section(&mut o, &m);
    symbols_section(&mut o, &m, &symbols);
    o.push_str("<h2>Operation counts</h2>\n<p class=\"note\">After common-subexpression elimination.</p>\n");
    stats_table(&mut o, &d.stats());
    equations_section(&mut o, d, &symbols);
    o.push_str("</body>\n</html>\n");
    o
}

/// The document head, the title and the model's dimensions.
fn page_head(o: &mut String, m: &Model) {
    let _ = write!(
        o,
        "<!DOCTYPE html>\n<html xmlns=\"http://www.w3.org/1999/xhtml\" lang=\"en\">\n<head>\n<meta charset=\"utf-8\"/>\n\
<title>{name}: equations of motion</title>\n<style>{STYLE}</style>\n</head>\n<body>\n<h1>{name}</h1>\n<p>{desc}</p>\n\
<p>nq = {nq}, nv = {nv}, nu = {nu}. Equations of motion <code>M(q) vdot + h(q, v) = Q(q, v, u)</code>; \
conventions as in <code>docs/model-format.md</code>.</p>\n",
        name = escape(&m.name),
        desc = escape(&m.description),
        nq = m.nq(),
        nv = m.nv(),
        nu = m.nu()
    );
}

/// Mass properties and shapes.
fn bodies_section(o: &mut String, m: &Model) {
    o.push_str("<h2>Bodies</h2>\n");
    let rows: Vec<_> = m
        .bodies
        .iter()
        .map(|b| {
            vec![cell(&b.name), num_cell(human(b.mass)), cell(vec3(&b.com)), cell(inertia_text(&b.inertia)), cell(shape_text(&b.shape))]
        })
        .collect();
    table(o, &["body", "mass [kg]", "CoM [m]", "inertia about CoM [kg m²]", "shape [m]"], &rows);
}

/// Kinds, frames, axes, inputs and springs.
fn joints_section(o: &mut String, m: &Model) {
    o.push_str("<h2>Joints</h2>\n");
    let rows: Vec<_> = m
        .joints
        .iter()
        .map(|j| {
            let axis = if j.kind.model().takes_axis() { vec3(&j.axis) } else { "-".into() };
            let q = j.orientation;
            let spring = j.spring.map_or("-".to_string(), |s| {
                format!("stiffness {}, damping {}, rest {}", human(s.stiffness), human(s.damping), human(s.rest))
            });
            vec![
                cell(&j.name),
                cell(j.kind.as_str()),
                cell(parent_name(m, j.parent)),
                cell(&m.bodies[j.child].name),
                cell(vec3(&j.parent_point)),
                cell(vec3(&j.child_point)),
                cell(axis),
                cell(human_list(&q)),
                cell(if j.is_actuated() { "yes" } else { "no" }),
                cell(spring),
            ]
        })
        .collect();
    table(
        o,
        &["joint", "kind", "parent", "child", "parent point [m]", "child point [m]", "axis", "orientation [qx, qy, qz, qs]", "actuated", "spring"],
        &rows,
    );
}

/// Applied loads and the gravity model.
fn loads_and_gravity_section(o: &mut String, m: &Model) {
    o.push_str("<h2>Loads</h2>\n");
    if m.loads.is_empty() {
        o.push_str("<p>None.</p>\n");
    } else {
        let rows: Vec<_> = m
            .loads
            .iter()
            .map(|l| match l.kind {
                LoadKind::Force { point, direction } => {
                    vec![cell(&l.name), cell(&m.bodies[l.body].name), cell("force"), cell(vec3(&point)), cell(vec3(&direction))]
                }
                LoadKind::Torque => vec![cell(&l.name), cell(&m.bodies[l.body].name), cell("torque"), cell("-"), cell("body axes")],
            })
            .collect();
        table(o, &["load", "body", "kind", "point [m]", "direction"], &rows);
    }
    let _ = writeln!(
        o,
        "<h2>Gravity</h2>\n<p>{}</p>",
        if let Some(c) = m.central_gravity {
            let j2 = c.j2.map_or(String::new(), |j| format!(", J2 = {} at R = {} m", j.coefficient, j.radius));
            format!("Central field at the origin: μ = {} m³/s²{j2}{}.", c.mu, if c.gradient { ", with the gravity-gradient torque" } else { "" })
        } else if m.gravity == [0.0; 3] { "None (free space).".to_string() } else { format!("{} m/s² (inertial frame)", escape(&vec3(&m.gravity))) }
    );

}

/// The symbol legend and the state and input layout.
fn symbols_section(o: &mut String, m: &Model, symbols: &Symbols) {
    o.push_str("<h2>Symbols</h2>\n<p class=\"note\">Coordinates, rates and inputs in state order; symbolic parameters \
(<code>[parameters] symbolic</code>) with their values in the model file.</p>\n");
    let rows: Vec<_> = symbols
        .legend
        .iter()
        .map(|r| {
            let v = r.value.map(human).unwrap_or_default();
            vec![(format!("<math>{}</math>", r.name.mathml), false), cell(&r.name.text), cell(&r.meaning), cell(r.unit), num_cell(v)]
        })
        .collect();
    table(o, &["symbol", "text name", "meaning", "unit", "value"], &rows);

    o.push_str("<h2>State and input layout</h2>\n");
    let unit_of = |name: &str| symbols.legend.iter().find(|r| r.meaning == name).map_or("", |r| r.unit);
    for (title, names) in [("q (positions)", m.q_names()), ("v (velocities)", m.v_names()), ("u (inputs)", m.u_names())] {
        let _ = writeln!(o, "<h3>{}</h3>", escape(title));
        if names.is_empty() {
            o.push_str("<p>Empty.</p>\n");
            continue;
        }
        let rows: Vec<_> = names
            .iter()
            .enumerate()
            .map(|(i, n)| vec![num_cell(i.to_string()), cell(n), cell(unit_of(n))])
            .collect();
        table(o, &["index", "name", "unit"], &rows);
    }
}

/// Every equation, in MathML, and the definitions they use.
fn equations_section(o: &mut String, d: &mut Derived, symbols: &Symbols) {
    o.push_str("<h2>Equations</h2>\n");
    let sections = equations::sections(d, &Part::ALL, symbols);
    let printed = equations::render(d, &sections, symbols, Form::MathMl);
    for (s, entries) in sections.iter().zip(&printed.sections) {
        let _ = writeln!(o, "<h3>{}</h3>\n<p class=\"note\">{}</p>", escape(&s.title), escape(&s.note));
        if entries.is_empty() {
            o.push_str("<p>All zero.</p>\n");
        }
        for (label, rhs) in entries {
            let _ = writeln!(
                o,
                "<div class=\"eq\"><math xmlns=\"http://www.w3.org/1998/Math/MathML\" display=\"block\"><mrow>{}<mo>=</mo>{rhs}</mrow></math></div>",
                label.mathml
            );
        }
    }
    if !printed.definitions.is_empty() {
        o.push_str("<h3>where</h3>\n");
        for (name, rhs) in &printed.definitions {
            let _ = writeln!(
                o,
                "<div class=\"eq\"><math xmlns=\"http://www.w3.org/1998/Math/MathML\" display=\"block\"><mrow>{}<mo>=</mo>{rhs}</mrow></math></div>",
                name.mathml
            );
        }
    }
}
