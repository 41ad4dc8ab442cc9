//! Writes a [`Model`] back as model-file TOML (docs/model-format.md), with
//! optional comment lines per body and joint. Numbers are printed with the
//! shortest text that parses back to the same `f64`, so parsing the output
//! reproduces the model exactly.

use std::fmt::Write as _;

use crate::model::{Axis, Body, Inertia, InitialState, Joint, JointKind, LoadKind, Model, Parent, Shape};

/// Comment lines (without `# `) placed above one `[[bodies]]` / `[[joints]]` entry.
pub type Comments = Vec<String>;

/// A float as TOML: shortest round-trip text, always with a `.` or an exponent
/// (TOML floats), `-0` as `0.0`.
pub fn num(x: f64) -> String {
    let x = if x == 0.0 { 0.0 } else { x };
    let s = format!("{x:?}");
    if s.contains(['.', 'e', 'E']) { s } else { format!("{s}.0") }
}

/// A TOML array of [`num`]s.
pub fn vec_text(v: &[f64]) -> String {
    let parts: Vec<String> = v.iter().map(|&x| num(x)).collect();
    format!("[{}]", parts.join(", "))
}

/// A TOML basic string (quotes and escapes).
pub fn string(s: &str) -> String {
    let mut out = String::with_capacity(s.len() + 2);
    out.push('"');
    for c in s.chars() {
        match c {
            '"' => out.push_str("\\\""),
            '\\' => out.push_str("\\\\"),
            '\n' => out.push_str("\\n"),
            '\t' => out.push_str("\\t"),
            c if c.is_control() => {
                let _ = write!(out, "\\u{:04X}", c as u32);
            }
            c => out.push(c),
        }
    }
    out.push('"');
    out
}

/// Writes comment lines, each prefixed by `# ` (multi-line strings are split).
pub fn comment_lines(out: &mut String, lines: &[String]) {
    for line in lines {
        for l in line.lines() {
            if l.is_empty() {
                out.push_str("#\n");
            } else {
                let _ = writeln!(out, "# {l}");
            }
        }
    }
}

fn inertia_text(i: &Inertia) -> String {
    if i.principal {
        vec_text(&[i.xx, i.yy, i.zz])
    } else {
        format!(
            "{{ xx = {}, yy = {}, zz = {}, xy = {}, xz = {}, yz = {} }}",
            num(i.xx),
            num(i.yy),
            num(i.zz),
            num(i.xy),
            num(i.xz),
            num(i.yz)
        )
    }
}

fn shape_text(s: &Shape) -> String {
    match s {
        Shape::Box { size } => format!("{{ box = {} }}", vec_text(size)),
        Shape::Cylinder { radius, length, axis } => {
            let a = match axis {
                Axis::X => "x",
                Axis::Y => "y",
                Axis::Z => "z",
            };
            format!("{{ cylinder = {{ radius = {}, length = {}, axis = \"{a}\" }} }}", num(*radius), num(*length))
        }
        Shape::Sphere { radius } => format!("{{ sphere = {{ radius = {} }} }}", num(*radius)),
    }
}

/// One `[[bodies]]` entry.
pub fn write_body(out: &mut String, body: &Body, comments: &[String]) {
    out.push_str("\n[[bodies]]\n");
    comment_lines(out, comments);
    let _ = writeln!(out, "name = {}", string(&body.name));
    let _ = writeln!(out, "mass = {}", num(body.mass));
    if body.com != [0.0; 3] {
        let _ = writeln!(out, "com = {}", vec_text(&body.com));
    }
    let _ = writeln!(out, "inertia = {}", inertia_text(&body.inertia));
    if let Some(shape) = &body.shape {
        let _ = writeln!(out, "shape = {}", shape_text(shape));
    }
}

/// One `[[joints]]` entry; `parent_name` / `child_name` are the body names.
pub fn write_joint(out: &mut String, joint: &Joint, parent_name: &str, child_name: &str, comments: &[String]) {
    out.push_str("\n[[joints]]\n");
    comment_lines(out, comments);
    let _ = writeln!(out, "name = {}", string(&joint.name));
    let _ = writeln!(out, "kind = \"{}\"", joint.kind.as_str());
    let _ = writeln!(out, "parent = {}", string(parent_name));
    let _ = writeln!(out, "child = {}", string(child_name));
    if joint.parent_point != [0.0; 3] {
        let _ = writeln!(out, "parent_point = {}", vec_text(&joint.parent_point));
    }
    if joint.child_point != [0.0; 3] {
        let _ = writeln!(out, "child_point = {}", vec_text(&joint.child_point));
    }
    let has_axis = matches!(joint.kind, JointKind::Revolute | JointKind::Prismatic);
    if has_axis {
        let _ = writeln!(out, "axis = {}", vec_text(&joint.axis));
    }
    if joint.orientation != [0.0, 0.0, 0.0, 1.0] {
        let _ = writeln!(out, "orientation = {}", vec_text(&joint.orientation));
    }
    if has_axis && !joint.actuated {
        out.push_str("actuated = false\n");
    }
    if let Some(sp) = &joint.spring {
        let _ = writeln!(
            out,
            "spring = {{ stiffness = {}, damping = {}, rest = {} }}",
            num(sp.stiffness),
            num(sp.damping),
            num(sp.rest)
        );
    }
}

/// Name of a joint's parent: `world` or a body name.
pub fn parent_name(model: &Model, parent: Parent) -> &str {
    match parent {
        Parent::World => "world",
        Parent::Body(b) => &model.bodies[b].name,
    }
}

/// The header: comment lines, `name`, `description`, `[gravity]`.
pub fn write_header(out: &mut String, model: &Model, comments: &[String]) {
    comment_lines(out, comments);
    let _ = writeln!(out, "name = {}", string(&model.name));
    if !model.description.is_empty() {
        let _ = writeln!(out, "description = {}", string(&model.description));
    }
    if model.gravity != [0.0; 3] {
        let _ = writeln!(out, "\n[gravity]\nuniform = {}", vec_text(&model.gravity));
    }
    if let Some(c) = model.central_gravity {
        let _ = writeln!(out, "\n[gravity]\ncentral = {{ mu = {} }}\ngradient = {}", num(c.mu), c.gradient);
        if let Some(j) = c.j2 {
            let _ = writeln!(out, "j2 = {{ coefficient = {}, radius = {} }}", num(j.coefficient), num(j.radius));
        }
    }
}

/// `[[loads]]`, `[parameters]` and `[initial]`, in that order.
pub fn write_trailer(out: &mut String, model: &Model) {
    for load in &model.loads {
        out.push_str("\n[[loads]]\n");
        let _ = writeln!(out, "name = {}", string(&load.name));
        let _ = writeln!(out, "body = {}", string(&model.bodies[load.body].name));
        match &load.kind {
            LoadKind::Force { point, direction } => {
                out.push_str("kind = \"force\"\n");
                let _ = writeln!(out, "point = {}", vec_text(point));
                let _ = writeln!(out, "direction = {}", vec_text(direction));
            }
            LoadKind::Torque => out.push_str("kind = \"torque\"\n"),
        }
    }
    if !model.symbolic.is_empty() {
        let names: Vec<String> = model.symbolic.iter().map(|s| string(s)).collect();
        let _ = writeln!(out, "\n[parameters]\nsymbolic = [{}]", names.join(", "));
    }
    if !model.initial.is_empty() {
        out.push_str("\n[initial]\n");
        for state in &model.initial {
            write_initial(out, model, state);
        }
    }
}

fn write_initial(out: &mut String, model: &Model, state: &InitialState) {
    let joint = &model.joints[state.joint];
    let (q, v) = (&state.q, &state.v);
    let fields: Vec<(&str, String)> = match joint.kind {
        JointKind::Free => vec![
            ("position", vec_text(&q[0..3])),
            ("orientation", vec_text(&q[3..7])),
            ("velocity", vec_text(&v[0..3])),
            ("angular_velocity", vec_text(&v[3..6])),
        ],
        JointKind::Spherical => vec![("orientation", vec_text(&q[0..4])), ("angular_velocity", vec_text(&v[0..3]))],
        JointKind::Revolute => vec![("angle", num(q[0])), ("rate", num(v[0]))],
        JointKind::Prismatic => vec![("displacement", num(q[0])), ("rate", num(v[0]))],
        JointKind::Fixed => return,
    };
    let body: Vec<String> = fields.into_iter().map(|(k, x)| format!("{k} = {x}")).collect();
    let _ = writeln!(out, "{} = {{ {} }}", joint.name, body.join(", "));
}

/// The whole model as a model file; `body_comments[i]` / `joint_comments[i]`
/// go above body / joint `i` (missing entries: none).
pub fn model_to_toml(model: &Model, header: &[String], body_comments: &[Comments], joint_comments: &[Comments]) -> String {
    let mut out = String::new();
    write_header(&mut out, model, header);
    for (i, body) in model.bodies.iter().enumerate() {
        write_body(&mut out, body, body_comments.get(i).map_or(&[], |c| c.as_slice()));
    }
    for (i, joint) in model.joints.iter().enumerate() {
        let comments = joint_comments.get(i).map_or(&[][..], |c| c.as_slice());
        write_joint(&mut out, joint, parent_name(model, joint.parent), &model.bodies[joint.child].name, comments);
    }
    write_trailer(&mut out, model);
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numbers_round_trip_and_are_toml_floats() {
        for x in [0.0, -0.0, 1.0, -2.5, 0.1 + 0.2, 1e-7, 6.02e23, 123456789.0, f64::MIN_POSITIVE] {
            let s = num(x);
            assert!(s.contains(['.', 'e']), "{s}");
            let back: f64 = s.parse().unwrap();
            assert_eq!(back, if x == 0.0 { 0.0 } else { x });
            let doc: toml::Table = toml::from_str(&format!("x = {s}")).unwrap();
            assert_eq!(doc["x"].as_float(), Some(back), "{s}");
        }
    }

    #[test]
    fn strings_escape() {
        let doc: toml::Table = toml::from_str(&format!("x = {}", string("a \"b\" \\ c\n"))).unwrap();
        assert_eq!(doc["x"].as_str(), Some("a \"b\" \\ c\n"));
    }

    #[test]
    fn bundled_model_round_trips() {
        let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../models/satellite_three_wheels.toml");
        let model = crate::model::load_file(path).expect("bundled model is valid");
        let text = model_to_toml(&model, &["round trip".into()], &[], &[]);
        let back = crate::model::parse_str(&text, "round-trip.toml").unwrap_or_else(|e| panic!("{e:?}\n{text}"));
        assert_eq!(back, model, "{text}");
    }
}
