//! [`ModelSpec`] to [`Model`]: every rule of docs/model-format.md, all
//! problems collected. Model files and the Rust builder both come through here.

use std::collections::HashMap;

use super::diagnostics::{ErrorKind, ModelError, Span, did_you_mean, list};
use super::spec::*;
use super::types::*;
use crate::ident::is_keyword;

mod gravity;
mod scale;
mod text_rules;

pub use scale::{LARGEST, SMALLEST, norm as scaled_norm};

/// Tolerance on `|q| - 1` for quaternions written in a model file.
pub const UNIT_TOLERANCE: f64 = 1e-6;

const IDENT_HINT: &str = "names are identifiers: [a-z_][a-z0-9_]* (lowercase letters, digits, \
     underscores; not starting with a digit), e.g. `solar_panel_1`";

pub use crate::ident::{is_identifier, is_snake_case};

fn norm(v: &[f64]) -> f64 {
    scale::norm(v)
}

/// A number for messages: as written when short, else rounded to 6 decimals.
fn fmt_num(x: f64) -> String {
    let plain = format!("{x}");
    if plain.len() <= 10 || !x.is_finite() {
        return plain;
    }
    if x.abs() >= 1e-3 && x.abs() < 1e9 {
        let r = format!("{x:.6}");
        let r = r.trim_end_matches('0').trim_end_matches('.');
        if r == "-0" { "0".to_string() } else { r.to_string() }
    } else {
        // 6 significant decimals, without trailing zeros: `1e155`, `1.5e-20`.
        let e = format!("{x:.6e}");
        match e.split_once('e') {
            Some((m, exp)) if m.contains('.') => format!("{}e{exp}", m.trim_end_matches('0').trim_end_matches('.')),
            _ => e,
        }
    }
}

fn fmt_vec(v: &[f64]) -> String {
    let parts: Vec<String> = v.iter().map(|x| fmt_num(*x)).collect();
    format!("[{}]", parts.join(", "))
}

/// Eigenvalues of a symmetric 3x3 matrix, ascending (cyclic Jacobi rotations,
/// Golub & Van Loan §8.5).
pub fn symmetric_eigenvalues(m: [[f64; 3]; 3]) -> [f64; 3] {
    // Scaled to entries of at most 1 first, so that squaring neither
    // overflows (1e200) nor underflows (1e-200).
    let s = m.iter().flatten().fold(0.0_f64, |a, x| a.max(x.abs()));
    if s == 0.0 || !s.is_finite() {
        let mut e = [m[0][0], m[1][1], m[2][2]];
        e.sort_by(|x, y| x.total_cmp(y));
        return e;
    }
    let mut a = m.map(|row| row.map(|x| x / s));
    for _sweep in 0..64 {
        let off = a[0][1].powi(2) + a[0][2].powi(2) + a[1][2].powi(2);
        let diag = a[0][0].powi(2) + a[1][1].powi(2) + a[2][2].powi(2);
        if off <= 1e-30 * diag || off == 0.0 {
            break;
        }
        for (p, q) in [(0, 1), (0, 2), (1, 2)] {
            if a[p][q] == 0.0 {
                continue;
            }
            // Rotation zeroing a[p][q]: tan(2θ) = 2 a_pq / (a_qq - a_pp).
            let theta = (a[q][q] - a[p][p]) / (2.0 * a[p][q]);
            let t = theta.signum() / (theta.abs() + (theta * theta + 1.0).sqrt());
            let t = if theta == 0.0 { 1.0 } else { t };
            let c = 1.0 / (t * t + 1.0).sqrt();
            let s = t * c;
            let mut b = a;
            for k in 0..3 {
                b[k][p] = c * a[k][p] - s * a[k][q];
                b[k][q] = s * a[k][p] + c * a[k][q];
            }
            let mut r = b;
            for k in 0..3 {
                r[p][k] = c * b[p][k] - s * b[q][k];
                r[q][k] = s * b[p][k] + c * b[q][k];
            }
            a = r;
        }
    }
    let mut e = [a[0][0] * s, a[1][1] * s, a[2][2] * s];
    e.sort_by(|x, y| x.total_cmp(y));
    e
}

/// `mass (w x² + y²)`, multiplied so that it underflows or overflows only
/// when the result does (`x` of 1e-160 with a mass of 1e200 is fine).
fn mass_times_squares(mass: f64, w: f64, x: f64, y: f64) -> f64 {
    let plain = mass * (w * x * x + y * y);
    if plain.is_normal() && (w * x * x + y * y).is_normal() {
        return plain;
    }
    let s = x.abs().max(y.abs());
    if s == 0.0 {
        return 0.0;
    }
    let (x, y) = (x / s, y / s);
    mass * s * s * (w * x * x + y * y)
}

/// `mass r²` as [`mass_times_squares`] (same rounding as `mass * r * r` when that is normal).
fn mass_times_square(mass: f64, r: f64) -> f64 {
    let plain = mass * r * r;
    if plain.is_normal() { plain } else { (mass * r.abs()) * r.abs() }
}

/// Inertia of a homogeneous solid about its CoM (axes of the shape).
pub fn shape_inertia(shape: &Shape, mass: f64) -> Inertia {
    match *shape {
        Shape::Box { size: [a, b, c] } => Inertia::principal(
            mass_times_squares(mass, 1.0, b, c) / 12.0,
            mass_times_squares(mass, 1.0, a, c) / 12.0,
            mass_times_squares(mass, 1.0, a, b) / 12.0,
        ),
        Shape::Cylinder { radius: r, length: l, axis } => {
            let about_axis = mass_times_square(mass, r) / 2.0;
            let across = mass_times_squares(mass, 3.0, r, l) / 12.0;
            let mut m = [across; 3];
            m[axis.index()] = about_axis;
            Inertia::principal(m[0], m[1], m[2])
        }
        Shape::Sphere { radius: r } => {
            let i = mass_times_square(0.4 * mass, r);
            Inertia::principal(i, i, i)
        }
    }
}

struct Validator {
    errors: Vec<ModelError>,
}

impl Validator {
    fn err(&mut self, e: ModelError) {
        self.errors.push(e);
    }

    fn missing(&mut self, what: &str, key: String, at: &Span, hint: &str) {
        let e = ModelError::new(ErrorKind::MissingKey, format!("{what} is missing `{}`", last(&key)))
            .key(key)
            .span(at)
            .hint(hint);
        self.err(e);
    }

    fn finite(&mut self, v: &[f64], key: &str, at: &Span) -> bool {
        if v.iter().all(|x| x.is_finite()) {
            return true;
        }
        self.err(
            ModelError::new(ErrorKind::NonFinite, format!("`{key}` must be finite, got {}", fmt_vec(v)))
                .key(key)
                .span(at),
        );
        false
    }

    /// A finite vector with a default when absent; `None` if bad.
    fn vec3(&mut self, f: &Field<[f64; 3]>, default: [f64; 3], key: &str) -> Option<[f64; 3]> {
        match f {
            Field::Absent => Some(default),
            Field::Bad => None,
            Field::Given(v, s) => self.finite(v, key, s).then_some(*v),
        }
    }

    fn name(&mut self, f: &Field<String>, what: &str, key: String, at: &Span) -> Option<String> {
        match f {
            Field::Absent => {
                self.missing(what, key, at, "every entry needs a unique `name`");
                None
            }
            Field::Bad => None,
            Field::Given(n, s) => {
                if is_identifier(n) {
                    Some(n.clone())
                } else {
                    let why = if is_keyword(n) {
                        "is reserved (a Rust keyword)"
                    } else {
                        "is not an identifier"
                    };
                    self.err(
                        ModelError::new(ErrorKind::BadName, format!("{what} name `{n}` {why}"))
                            .key(key)
                            .span(s)
                            .hint(IDENT_HINT),
                    );
                    // Keep it for references, so one bad name is one error.
                    Some(n.clone())
                }
            }
        }
    }
}

fn last(key: &str) -> &str {
    key.rsplit('.').next().unwrap_or(key)
}

/// Remembers names and reports duplicates.
#[derive(Default)]
struct Names {
    seen: HashMap<String, (usize, Span)>,
}

impl Names {
    fn add(&mut self, v: &mut Validator, name: &str, index: usize, what: &str, key: String, at: &Span) {
        if let Some((_, first)) = self.seen.get(name) {
            let e = ModelError::new(ErrorKind::DuplicateName, format!("duplicate {what} name `{name}`"))
                .key(key)
                .span(at)
                .also(first, "first defined here")
                .hint(format!("{what} names must be unique"));
            v.err(e);
        } else {
            self.seen.insert(name.to_string(), (index, at.clone()));
        }
    }
}

pub(crate) fn validate(spec: &ModelSpec, file_span: &Span) -> Result<Model, Vec<ModelError>> {
    let mut v = Validator { errors: Vec::new() };

    let name = model_name(&mut v, spec, file_span);
    let description = text_rules::checked_text(&mut v, &spec.description, "description");
    let gravity = v.vec3(&spec.gravity, [0.0; 3], "gravity.uniform").unwrap_or([0.0; 3]);
    let central_gravity = gravity::central(&mut v, spec);

    let bodies = validate_bodies(&mut v, spec, file_span);
    let body_index: HashMap<&str, usize> = spec
        .bodies
        .iter()
        .enumerate()
        .filter_map(|(i, b)| b.name.value().map(|n| (n.as_str(), i)))
        .rev() // the first of duplicates wins
        .collect();
    let all_body_names: Vec<&str> = bodies.iter().map(|b: &Body| b.name.as_str()).collect();

    let (joints, links) = validate_joints(&mut v, spec, &body_index, &all_body_names);
    check_topology(&mut v, spec, &links, &bodies);

    let loads = validate_loads(&mut v, spec, &body_index, &all_body_names);

    scale::check_magnitudes(&mut v, spec, &bodies, &joints, &loads, gravity);

    let mut model = Model {
        name,
        description,
        gravity,
        central_gravity,
        bodies,
        joints,
        loads,
        symbolic: Vec::new(),
        initial: Vec::new(),
    };

    symbolic_parameters(&mut v, spec, &mut model);
    model.initial = initial_states(&mut v, spec, &model);

    if v.errors.is_empty() {
        // Needs a valid tree: only once everything else holds.
        v.errors.extend(super::composite::check_composites(&model, spec));
    }
    if v.errors.is_empty() { Ok(model) } else { Err(v.errors) }
}

/// Every `[[bodies]]` entry (at least one must exist).
fn validate_bodies(v: &mut Validator, spec: &ModelSpec, file_span: &Span) -> Vec<Body> {
    if spec.bodies.is_empty() && !spec.bodies_bad {
        v.err(
            ModelError::new(ErrorKind::MissingKey, "the model has no bodies")
                .key("bodies")
                .span(file_span)
                .hint("add at least one `[[bodies]]` entry and a joint connecting it to `world`"),
        );
    }
    let mut body_names = Names::default();
    let mut bodies = Vec::new();
    for (i, b) in spec.bodies.iter().enumerate() {
        let body = validate_body(v, &mut body_names, b, i);
        bodies.push(body);
    }
    bodies
}

/// Every `[[joints]]` entry, and its (parent, child) as resolved for the
/// topology checks.
fn validate_joints(
    v: &mut Validator,
    spec: &ModelSpec,
    body_index: &HashMap<&str, usize>,
    all_body_names: &[&str],
) -> (Vec<Joint>, Vec<Link>) {
    let mut joint_names = Names::default();
    let mut joints = Vec::new();
    let mut links: Vec<Link> = Vec::new();
    for (i, j) in spec.joints.iter().enumerate() {
        let (joint, parent, child) =
            validate_joint(v, &mut joint_names, j, i, body_index, all_body_names);
        joints.push(joint);
        links.push((parent, child));
    }
    (joints, links)
}

/// Every `[[loads]]` entry that validates.
fn validate_loads(
    v: &mut Validator,
    spec: &ModelSpec,
    body_index: &HashMap<&str, usize>,
    all_body_names: &[&str],
) -> Vec<Load> {
    let mut load_names = Names::default();
    let mut loads = Vec::new();
    for (i, l) in spec.loads.iter().enumerate() {
        if let Some(load) = validate_load(v, &mut load_names, l, i, body_index, all_body_names) {
            loads.push(load);
        }
    }
    loads
}

/// The model's `name`: present, snake_case and not a Rust keyword.
fn model_name(v: &mut Validator, spec: &ModelSpec, file_span: &Span) -> String {
    match &spec.name {
        Field::Absent => {
            v.missing("the model", "name".into(), file_span, "add e.g. `name = \"my_satellite\"` (snake_case)");
            String::new()
        }
        Field::Bad => String::new(),
        Field::Given(n, s) => {
            if !is_snake_case(n) {
                let why = if is_keyword(n) { "is reserved (a Rust keyword)" } else { "is not snake_case" };
                v.err(
                    ModelError::new(ErrorKind::BadName, format!("model name `{n}` {why}"))
                        .key("name")
                        .span(s)
                        .hint("use lowercase words joined by single underscores, e.g. `satellite_three_wheels`; the generated type is its CamelCase"),
                );
            }
            n.clone()
        }
    }
}

/// `[parameters] symbolic`: each path names a parameter of `model`.
fn symbolic_parameters(v: &mut Validator, spec: &ModelSpec, model: &mut Model) {
    for (i, p) in spec.symbolic.iter().enumerate() {
        let Field::Given(path, span) = p else { continue };
        let key = format!("parameters.symbolic[{i}]");
        match model.expand_param_path(path) {
            Some(_) => model.symbolic.push(path.clone()),
            None => {
                let (message, hint) = explain_bad_path(model, path);
                v.err(ModelError::new(ErrorKind::Parameter, message).key(key).span(span).hint(hint));
            }
        }
    }
}

/// The `[initial]` entries that hold, in joint order.
fn initial_states(v: &mut Validator, spec: &ModelSpec, model: &Model) -> Vec<InitialState> {
    let mut seen: HashMap<usize, Span> = HashMap::new();
    let mut initial: Vec<InitialState> =
        spec.initial.iter().filter_map(|init| validate_initial(v, model, spec, init, &mut seen)).collect();
    initial.sort_by_key(|s| s.joint);
    initial
}

fn validate_body(v: &mut Validator, names: &mut Names, b: &BodySpec, i: usize) -> Body {
    let path = format!("bodies[{i}]");
    let key = |k: &str| format!("{path}.{k}");
    let name = v.name(&b.name, "body", key("name"), &b.span).unwrap_or_default();
    let label = if name.is_empty() { format!("body #{i}") } else { format!("body `{name}`") };
    if !name.is_empty() {
        if name == "world" {
            v.err(
                ModelError::new(ErrorKind::BadName, "`world` is the inertial frame, not a body name")
                    .key(key("name"))
                    .span(&b.name.span())
                    .hint("choose another name; joints refer to the inertial frame as `world`"),
            );
        }
        names.add(v, &name, i, "body", key("name"), &b.name.span());
    }
    let mass = body_mass(v, b, &label, &key("mass"));
    let com = v.vec3(&b.com, [0.0; 3], &key("com")).unwrap_or([0.0; 3]);
    let shape = match &b.shape {
        Field::Given(s, span) => validate_shape(v, s, &key("shape"), span, &label),
        _ => None,
    };
    let inertia = match &b.inertia {
        Field::Given(spec, span) => validate_inertia(v, spec, &key("inertia"), span, &label),
        Field::Bad => None,
        Field::Absent => match (&b.shape, shape, mass) {
            (Field::Absent, _, _) => {
                v.err(
                    ModelError::new(ErrorKind::Shape, format!("{label} has neither `inertia` nor `shape`"))
                        .key(key("inertia"))
                        .span(&b.span)
                        .hint("give `inertia = [Ixx, Iyy, Izz]` about the CoM, or a `shape` whose homogeneous inertia is used"),
                );
                None
            }
            (_, Some(s), Some(m)) => scale::shape_inertia_checked(v, &s, m, &key("shape"), &b.shape.span(), &label),
            _ => None, // the shape or the mass is bad and already reported
        },
    };
    Body {
        name,
        mass: mass.unwrap_or(1.0),
        com,
        inertia: inertia.unwrap_or(Inertia::principal(1.0, 1.0, 1.0)),
        shape,
    }
}

/// A body's `mass`: given, finite and >= 0.
fn body_mass(v: &mut Validator, b: &BodySpec, label: &str, key: &str) -> Option<f64> {
    match &b.mass {
        Field::Absent => {
            v.missing(label, key.to_string(), &b.span, "give the mass in kg, e.g. `mass = 10.0`");
            None
        }
        Field::Bad => None,
        Field::Given(m, s) => {
            if !v.finite(&[*m], key, s) {
                None
            } else if *m < 0.0 {
                v.err(
                    ModelError::new(ErrorKind::Mass, format!("{label} has mass {m}; it must be >= 0"))
                        .key(key)
                        .span(s)
                        .hint("masses are >= 0 kg; only a body on a fixed joint may be massless (see the composite rule)"),
                );
                None
            } else {
                Some(*m)
            }
        }
    }
}

fn validate_shape(v: &mut Validator, s: &Shape, key: &str, span: &Span, label: &str) -> Option<Shape> {
    let (sizes, names): (Vec<f64>, &[&str]) = match s {
        Shape::Box { size } => (size.to_vec(), &["box[0]", "box[1]", "box[2]"]),
        Shape::Cylinder { radius, length, .. } => (vec![*radius, *length], &["cylinder.radius", "cylinder.length"]),
        Shape::Sphere { radius } => (vec![*radius], &["sphere.radius"]),
    };
    if !v.finite(&sizes, key, span) {
        return None;
    }
    let mut ok = true;
    for (x, n) in sizes.iter().zip(names) {
        if *x <= 0.0 {
            ok = false;
            v.err(
                ModelError::new(ErrorKind::Shape, format!("{label}: shape size `{n}` is {x}; it must be > 0"))
                    .key(format!("{key}.{n}"))
                    .span(span)
                    .hint("sizes are full side lengths, radii and lengths in m"),
            );
        }
    }
    ok.then_some(*s)
}

fn validate_inertia(
    v: &mut Validator,
    spec: &InertiaSpec,
    key: &str,
    span: &Span,
    label: &str,
) -> Option<Inertia> {
    let inertia = match *spec {
        InertiaSpec::Principal([a, b, c]) => Inertia::principal(a, b, c),
        InertiaSpec::Full { xx, yy, zz, xy, xz, yz } => Inertia::full(xx, yy, zz, xy, xz, yz),
    };
    let m = inertia.matrix();
    let entries = [m[0][0], m[1][1], m[2][2], m[0][1], m[0][2], m[1][2]];
    if !v.finite(&entries, key, span) {
        return None;
    }
    let e = symmetric_eigenvalues(m);
    let what = if inertia.principal { "principal moments" } else { "eigenvalues" };
    if let Some(error) = super::composite::negative_moment(&e, &format!("{what} {}", fmt_vec(&e)), label) {
        v.err(error.key(key).span(span));
        return None;
    }
    // Triangle inequality of the principal moments: I1 + I2 >= I3 for a real mass distribution.
    if e[0] + e[1] < e[2] * (1.0 - 1e-9) {
        v.err(
            ModelError::new(
                ErrorKind::Inertia,
                format!(
                    "{label}: inertia violates the triangle inequality: {} + {} < {}",
                    fmt_num(e[0]),
                    fmt_num(e[1]),
                    fmt_num(e[2])
                ),
            )
            .key(key)
            .span(span)
            .hint("no mass distribution has one principal moment larger than the sum of the other two; check units and the axes of the moments"),
        );
        return None;
    }
    Some(inertia)
}

type Resolved = (Joint, Option<Parent>, Option<BodyId>);
/// A joint's (parent, child) as resolved; `None` where invalid.
type Link = (Option<Parent>, Option<BodyId>);

/// Where an entry's (a joint's, a load's) problems are reported: its label, key path and span.
struct EntryAt<'a> {
    label: String,
    path: String,
    span: &'a Span,
}

impl EntryAt<'_> {
    fn key(&self, k: &str) -> String {
        format!("{}.{k}", self.path)
    }
}

fn validate_joint(
    v: &mut Validator,
    names: &mut Names,
    j: &JointSpec,
    i: usize,
    body_index: &HashMap<&str, usize>,
    body_names: &[&str],
) -> Resolved {
    let path = format!("joints[{i}]");
    let name = v.name(&j.name, "joint", format!("{path}.name"), &j.span).unwrap_or_default();
    let label = if name.is_empty() { format!("joint #{i}") } else { format!("joint `{name}`") };
    let at = EntryAt { label, path, span: &j.span };
    if !name.is_empty() {
        names.add(v, &name, i, "joint", at.key("name"), &j.name.span());
    }
    let kind = match &j.kind {
        Field::Absent => {
            v.missing(&at.label, at.key("kind"), &j.span, "`kind` is one of free, revolute, prismatic, spherical, fixed");
            None
        }
        Field::Bad => None,
        Field::Given(k, _) => Some(*k),
    };
    let bodies = JointBodies { index: body_index, names: body_names };
    let parent = bodies.lookup(v, &at, &j.parent, "parent").map(|p| p.map_or(Parent::World, Parent::Body));
    let child = bodies.child(v, &at, &j.child);
    let joint = Joint {
        name,
        kind: kind.unwrap_or(JointKind::Fixed),
        parent: parent.unwrap_or(Parent::World),
        child: child.unwrap_or(0),
        parent_point: v.vec3(&j.parent_point, [0.0; 3], &at.key("parent_point")).unwrap_or([0.0; 3]),
        child_point: v.vec3(&j.child_point, [0.0; 3], &at.key("child_point")).unwrap_or([0.0; 3]),
        axis: joint_axis(v, &at, &j.axis, kind),
        orientation: joint_orientation(v, &at, &j.orientation),
        actuated: joint_actuated(v, &at, &j.actuated, kind),
        spring: joint_spring(v, &at, &j.spring, kind),
    };
    (joint, parent, child)
}

/// The bodies a joint's `parent` and `child` may name.
struct JointBodies<'a> {
    index: &'a HashMap<&'a str, usize>,
    names: &'a [&'a str],
}

impl JointBodies<'_> {
    /// The body `f` names (`Some(None)` for `world`), or `None` after an error.
    fn lookup(&self, v: &mut Validator, at: &EntryAt<'_>, f: &Field<String>, role: &str) -> Option<Option<BodyId>> {
        match f {
            Field::Absent => {
                v.missing(&at.label, at.key(role), at.span, "name a body, or `world` for the inertial frame");
                None
            }
            Field::Bad => None,
            Field::Given(n, _) if n == "world" => Some(None),
            Field::Given(n, s) => match self.index.get(n.as_str()) {
                Some(b) => Some(Some(*b)),
                None => {
                    let mut candidates = self.names.to_vec();
                    if role == "parent" {
                        candidates.push("world");
                    }
                    v.err(
                        ModelError::new(ErrorKind::UnknownName, format!("{}: {role} `{n}` is not a body", at.label))
                            .key(at.key(role))
                            .span(s)
                            .hint(did_you_mean(n, &candidates)),
                    );
                    None
                }
            },
        }
    }

    /// The child body (`world` cannot be one).
    fn child(&self, v: &mut Validator, at: &EntryAt<'_>, f: &Field<String>) -> Option<BodyId> {
        match self.lookup(v, at, f, "child")? {
            Some(b) => Some(b),
            None => {
                v.err(
                    ModelError::new(ErrorKind::Topology, format!("{}: `world` cannot be a child", at.label))
                        .key(at.key("child"))
                        .span(&f.span())
                        .hint("the inertial frame does not move: put `world` as the parent and the body as the child"),
                );
                None
            }
        }
    }
}

/// The unit axis of a revolute or prismatic joint (`+z` where there is none).
fn joint_axis(v: &mut Validator, at: &EntryAt<'_>, f: &Field<[f64; 3]>, kind: Option<JointKind>) -> [f64; 3] {
    let has_axis = kind.is_some_and(|k| k.model().takes_axis());
    let kind_name = kind.map_or("?", |k| k.as_str());
    let label = &at.label;
    match (f, kind) {
        (Field::Absent, Some(_)) if has_axis => v.missing(
            label,
            at.key("axis"),
            at.span,
            &format!("a {kind_name} joint needs `axis = [x, y, z]` in its inner frame"),
        ),
        (Field::Given(_, s), Some(_)) if !has_axis => v.err(
            ModelError::new(ErrorKind::KindMismatch, format!("{label}: a {kind_name} joint has no `axis`"))
                .key(at.key("axis"))
                .span(s)
                .hint("`axis` is only for revolute and prismatic joints; remove it"),
        ),
        (Field::Given(a, s), _) if v.finite(a, &at.key("axis"), s) => {
            let n = norm(a);
            if n > 0.0 {
                return a.map(|x| x / n);
            }
            v.err(
                ModelError::new(ErrorKind::Axis, format!("{label}: axis is zero"))
                    .key(at.key("axis"))
                    .span(s)
                    .hint("give a nonzero direction, e.g. `axis = [0.0, 0.0, 1.0]`; it is normalised"),
            );
        }
        _ => {}
    }
    [0.0, 0.0, 1.0]
}

/// The joint frame's orientation, a unit quaternion (identity if absent).
fn joint_orientation(v: &mut Validator, at: &EntryAt<'_>, f: &Field<[f64; 4]>) -> [f64; 4] {
    let identity = [0.0, 0.0, 0.0, 1.0];
    let Field::Given(q, s) = f else { return identity };
    if !v.finite(q, &at.key("orientation"), s) {
        return identity;
    }
    let n = norm(q);
    if (n - 1.0).abs() <= UNIT_TOLERANCE {
        return q.map(|x| x / n);
    }
    let hint = if n > 0.0 {
        format!("quaternions are [qx, qy, qz, qs], unit length; normalised this is {}", fmt_vec(&q.map(|x| x / n)))
    } else {
        "quaternions are [qx, qy, qz, qs], unit length; identity is [0.0, 0.0, 0.0, 1.0]".to_string()
    };
    v.err(
        ModelError::new(
            ErrorKind::Orientation,
            format!("{}: orientation is not a unit quaternion (norm {})", at.label, fmt_num(n)),
        )
        .key(at.key("orientation"))
        .span(s)
        .hint(hint),
    );
    identity
}

/// Whether the joint takes an input (default: if it has an axis).
fn joint_actuated(v: &mut Validator, at: &EntryAt<'_>, f: &Field<bool>, kind: Option<JointKind>) -> bool {
    let has_axis = kind.is_some_and(|k| k.model().takes_axis());
    match f {
        Field::Given(true, s) if kind.is_some() && !has_axis => {
            let kind_name = kind.map_or("?", |k| k.as_str());
            v.err(
                ModelError::new(ErrorKind::KindMismatch, format!("{}: a {kind_name} joint cannot be actuated", at.label))
                    .key(at.key("actuated"))
                    .span(s)
                    .hint("only revolute and prismatic joints take an input; use a `[[loads]]` torque or force for others"),
            );
            false
        }
        Field::Given(a, _) => *a,
        _ => has_axis,
    }
}

/// The joint's spring-damper, if any (only on joints with an axis).
fn joint_spring(v: &mut Validator, at: &EntryAt<'_>, f: &Field<Spring>, kind: Option<JointKind>) -> Option<Spring> {
    let has_axis = kind.is_some_and(|k| k.model().takes_axis());
    let label = &at.label;
    match f {
        Field::Given(_, s) if kind.is_some() && !has_axis => {
            let kind_name = kind.map_or("?", |k| k.as_str());
            v.err(
                ModelError::new(ErrorKind::KindMismatch, format!("{label}: a {kind_name} joint cannot have a spring"))
                    .key(at.key("spring"))
                    .span(s)
                    .hint("springs act on the single coordinate of revolute and prismatic joints"),
            );
            None
        }
        Field::Given(sp, s) => {
            let k = at.key("spring");
            if v.finite(&[sp.stiffness, sp.damping, sp.rest], &k, s) {
                for (x, n) in [(sp.stiffness, "stiffness"), (sp.damping, "damping")] {
                    if x < 0.0 {
                        v.err(
                            ModelError::new(ErrorKind::Spring, format!("{label}: spring {n} is {x}; it must be >= 0"))
                                .key(format!("{k}.{n}"))
                                .span(s)
                                .hint("a negative stiffness or damping feeds energy in; the generalized force is -k (q - rest) - c qdot"),
                        );
                    }
                }
            }
            Some(*sp)
        }
        _ => None,
    }
}

/// Every body is the child of exactly one joint, and each joint's parent is
/// `world` or the child of an earlier joint: the joints form a tree rooted at
/// `world`, listed parents first (thesis §4.1).
fn check_topology(
    v: &mut Validator,
    spec: &ModelSpec,
    links: &[Link],
    bodies: &[Body],
) {
    let t = Topology { spec, links, bodies };
    let joint_of = t.parent_joints(v);
    for i in 0..links.len() {
        t.check_parent(v, &joint_of, i);
    }
    // A joint whose child is unknown may be the one meant to attach a body:
    // only then is "not connected" certain.
    if links.iter().all(|(_, c)| c.is_some()) {
        t.check_connected(v, &joint_of);
    }
}

/// The resolved `(parent, child)` of every joint, with the spec for spans.
struct Topology<'a> {
    spec: &'a ModelSpec,
    links: &'a [Link],
    bodies: &'a [Body],
}

impl Topology<'_> {
    fn joint_name(&self, i: usize) -> String {
        self.spec.joints[i].name.value().cloned().unwrap_or_else(|| format!("#{i}"))
    }

    /// The joint whose child each body is (the first, with an error for a second).
    fn parent_joints(&self, v: &mut Validator) -> Vec<Option<usize>> {
        let mut joint_of: Vec<Option<usize>> = vec![None; self.bodies.len()];
        for (i, (_, child)) in self.links.iter().enumerate() {
            let Some(c) = *child else { continue };
            let Some(first) = joint_of[c] else {
                joint_of[c] = Some(i);
                continue;
            };
            let message = format!(
                "body `{}` is the child of two joints, `{}` and `{}`",
                self.bodies[c].name,
                self.joint_name(first),
                self.joint_name(i)
            );
            v.err(
                ModelError::new(ErrorKind::Topology, message)
                    .key(format!("joints[{i}].child"))
                    .span(&self.spec.joints[i].child.span())
                    .also(&self.spec.joints[first].child.span(), "first attached here")
                    .hint("each body has exactly one parent joint (a tree); closed loops are not supported"),
            );
        }
        joint_of
    }

    /// Joint `i`'s parent body is another body, attached by an earlier joint.
    fn check_parent(&self, v: &mut Validator, joint_of: &[Option<usize>], i: usize) {
        let (Some(Parent::Body(p)), Some(c)) = self.links[i] else { return };
        let at = self.spec.joints[i].parent.span();
        let key = format!("joints[{i}].parent");
        if p == c {
            let message = format!("joint `{}` connects body `{}` to itself", self.joint_name(i), self.bodies[c].name);
            v.err(
                ModelError::new(ErrorKind::Topology, message)
                    .key(key)
                    .span(&at)
                    .hint("parent and child must be different bodies"),
            );
            return;
        }
        let Some(k) = joint_of[p] else { return }; // reported as an unconnected body
        if k < i {
            return;
        }
        // The parent is attached later: a cycle if its ancestry reaches this child.
        let e = match self.cycle_through(joint_of, p, c) {
            Some(chain) => ModelError::new(ErrorKind::Topology, format!("joints form a cycle: {}", chain.join(" <- ")))
                .hint("joints must form a tree rooted at `world`; closed loops are not supported"),
            None => ModelError::new(
                ErrorKind::Topology,
                format!(
                    "joint `{}` has parent `{}`, which is attached only later by joint `{}`",
                    self.joint_name(i),
                    self.bodies[p].name,
                    self.joint_name(k)
                ),
            )
            .hint(format!(
                "list joints parents first: move joint `{}` before joint `{}`",
                self.joint_name(k),
                self.joint_name(i)
            )),
        };
        v.err(e.key(key).span(&at).also(&self.spec.joints[k].child.span(), "attached here"));
    }

    /// The names from `c` up through `p`'s ancestry back to `c`, if it gets there.
    fn cycle_through(&self, joint_of: &[Option<usize>], p: BodyId, c: BodyId) -> Option<Vec<String>> {
        let mut chain = vec![self.bodies[c].name.clone(), self.bodies[p].name.clone()];
        let mut at_body = p;
        for _ in 0..=self.links.len() {
            let Some(Parent::Body(up)) = self.links[joint_of[at_body]?].0 else { return None };
            chain.push(self.bodies[up].name.clone());
            if up == c {
                return Some(chain);
            }
            at_body = up;
        }
        None
    }

    /// Every named body is some joint's child.
    fn check_connected(&self, v: &mut Validator, joint_of: &[Option<usize>]) {
        for (b, j) in joint_of.iter().enumerate() {
            let name = &self.bodies[b].name;
            let duplicate = self.bodies[..b].iter().any(|o| &o.name == name);
            if j.is_some() || name.is_empty() || name == "world" || duplicate {
                continue;
            }
            let spec_body = &self.spec.bodies[b];
            let at = match spec_body.name.span() {
                Some(s) => Some(s),
                None => spec_body.span.clone(),
            };
            v.err(
                ModelError::new(ErrorKind::Topology, format!("body `{name}` is not connected: no joint has it as child"))
                    .key(format!("bodies[{b}]"))
                    .span(&at)
                    .hint(format!(
                        "add a joint with `child = \"{name}\"` (e.g. kind `free` from `world`, or `fixed` to another body)"
                    )),
            );
        }
    }
}

fn validate_load(
    v: &mut Validator,
    names: &mut Names,
    l: &LoadSpec,
    i: usize,
    body_index: &HashMap<&str, usize>,
    body_names: &[&str],
) -> Option<Load> {
    let path = format!("loads[{i}]");
    let name = v.name(&l.name, "load", format!("{path}.name"), &l.span);
    let label = match &name {
        Some(n) => format!("load `{n}`"),
        None => format!("load #{i}"),
    };
    let at = EntryAt { label, path, span: &l.span };
    if let Some(n) = &name {
        names.add(v, n, i, "load", at.key("name"), &l.name.span());
    }
    let body = load_body(v, &at, &l.body, body_index, body_names);
    let kind = match &l.kind {
        Field::Absent => {
            v.missing(&at.label, at.key("kind"), &l.span, "`kind` is `force` or `torque`");
            None
        }
        Field::Bad => None,
        Field::Given(k, _) => Some(*k),
    };
    let kind = match kind? {
        LoadKindSpec::Torque => torque_load(v, &at, l),
        LoadKindSpec::Force => force_load(v, &at, l)?,
    };
    Some(Load { name: name?, body: body?, kind })
}

/// The body a load acts on.
fn load_body(
    v: &mut Validator,
    at: &EntryAt<'_>,
    f: &Field<String>,
    body_index: &HashMap<&str, usize>,
    body_names: &[&str],
) -> Option<BodyId> {
    match f {
        Field::Absent => {
            v.missing(&at.label, at.key("body"), at.span, "name the body the load acts on");
            None
        }
        Field::Bad => None,
        Field::Given(n, s) => {
            if let Some(b) = body_index.get(n.as_str()) {
                return Some(*b);
            }
            let hint =
                if n == "world" { "loads act on bodies; `world` does not move".to_string() } else { did_you_mean(n, body_names) };
            v.err(
                ModelError::new(ErrorKind::UnknownName, format!("{}: body `{n}` does not exist", at.label))
                    .key(at.key("body"))
                    .span(s)
                    .hint(hint),
            );
            None
        }
    }
}

/// A torque load: three inputs in body axes, no point or direction.
fn torque_load(v: &mut Validator, at: &EntryAt<'_>, l: &LoadSpec) -> LoadKind {
    for (f, n) in [(&l.point, "point"), (&l.direction, "direction")] {
        if let Field::Given(_, s) = f {
            v.err(
                ModelError::new(ErrorKind::KindMismatch, format!("{}: a torque load has no `{n}`", at.label))
                    .key(at.key(n))
                    .span(s)
                    .hint("a torque load is three inputs in the body's mechanical axes; remove the key"),
            );
        }
    }
    LoadKind::Torque
}

/// A force load: a point and a nonzero direction (normalised), both in the body frame.
fn force_load(v: &mut Validator, at: &EntryAt<'_>, l: &LoadSpec) -> Option<LoadKind> {
    let point = v.vec3(&l.point, [0.0; 3], &at.key("point"));
    let direction = match &l.direction {
        Field::Absent => {
            let hint = "a force load acts along `direction` (body frame), e.g. `[0.0, 1.0, 0.0]`";
            v.missing(&at.label, at.key("direction"), &l.span, hint);
            None
        }
        Field::Bad => None,
        Field::Given(d, s) => {
            if !v.finite(d, &at.key("direction"), s) {
                None
            } else if norm(d) == 0.0 {
                v.err(
                    ModelError::new(ErrorKind::Axis, format!("{}: direction is zero", at.label))
                        .key(at.key("direction"))
                        .span(s)
                        .hint("give a nonzero direction; it is normalised so the input is in N"),
                );
                None
            } else {
                Some(d.map(|x| x / norm(d)))
            }
        }
    };
    Some(LoadKind::Force { point: point?, direction: direction? })
}

/// Message and hint for a `[parameters] symbolic` path that names nothing.
pub(super) fn explain_bad_path(model: &Model, path: &str) -> (String, String) {
    let message = format!("symbolic parameter `{path}` names nothing");
    let first = path.split('.').next().unwrap_or("");
    let body = model.body_index(first);
    let joint = model.joint_index(first);
    if first == "gravity" && model.central_gravity.is_some_and(|c| c.j2.is_some()) {
        return (message, "in a central field with J2: `gravity`, `gravity.mu`, `gravity.j2`, `gravity.j2.coefficient`, `gravity.j2.radius`".into());
    }
    if first == "gravity" && model.central_gravity.is_some() {
        return (message, "in a central field: `gravity` or `gravity.mu` (and `gravity.j2...` when `j2` is given)".into());
    }
    if first == "gravity" {
        return (message, "use `gravity` or `gravity.x`, `gravity.y`, `gravity.z`".into());
    }
    if body.is_none() && joint.is_none() {
        let mut names: Vec<&str> = model.bodies.iter().map(|b| b.name.as_str()).collect();
        names.extend(model.joints.iter().map(|j| j.name.as_str()));
        names.push("gravity");
        let hint = match super::diagnostics::closest(first, names.iter().copied()) {
            Some(c) => format!("`{first}` is not a body or joint; did you mean `{c}`?"),
            None => format!("`{first}` is not a body or joint; paths start with a body name, a joint name or `gravity`"),
        };
        return (message, hint);
    }
    let mut fields = Vec::new();
    if let Some(b) = body {
        fields.extend(["mass", "com", "com.x", "inertia", "inertia.xx", "inertia.yy", "inertia.zz"]);
        if model.bodies[b].inertia.principal {
            if path.contains(".inertia.x") || path.contains(".inertia.yz") {
                return (
                    message,
                    format!(
                        "body `{first}` has principal inertia: its products are structurally zero; give `inertia` as a full tensor {{ xx, yy, zz, xy, xz, yz }} to make them symbolic"
                    ),
                );
            }
        } else {
            fields.extend(["inertia.xy", "inertia.xz", "inertia.yz"]);
        }
    }
    if let Some(j) = joint {
        fields.extend(["parent_point", "parent_point.x", "child_point", "child_point.x"]);
        if model.joints[j].spring.is_some() {
            fields.extend(["spring", "spring.stiffness", "spring.damping", "spring.rest"]);
        } else if path.contains(".spring") {
            return (message, format!("joint `{first}` has no spring; add `spring = {{ stiffness = .., damping = .., rest = .. }}`"));
        }
    }
    let rest = path.split_once('.').map_or("", |(_, r)| r);
    let hint = match super::diagnostics::closest(rest, fields.iter().copied()) {
        Some(c) if !rest.is_empty() => format!("did you mean `{first}.{c}`?"),
        _ => format!("`{first}` has the parameters {} (and .y, .z)", list(&fields)),
    };
    (message, hint)
}

fn validate_initial(
    v: &mut Validator,
    model: &Model,
    spec: &ModelSpec,
    init: &InitialSpec,
    seen: &mut HashMap<usize, Span>,
) -> Option<InitialState> {
    let Field::Given(name, at) = &init.joint else { return None };
    let key = format!("initial.{name}");
    let j = initial_joint(v, model, name, at, &key)?;
    if let Some(first) = seen.get(&j) {
        v.err(
            ModelError::new(ErrorKind::Initial, format!("joint `{name}` has two initial states"))
                .key(key)
                .span(at)
                .also(first, "first given here"),
        );
        return None;
    }
    seen.insert(j, at.clone());
    // A joint whose kind is missing or bad is already reported.
    spec.joints[j].kind.value()?;
    let kind = model.joints[j].kind;
    let mut state = InitialState { joint: j, q: kind.model().neutral_q().to_vec(), v: vec![0.0; kind.nv()] };
    let mut ok = true;
    let mut given: Vec<InitialKey> = Vec::new();
    let mut orbit = Vec::new();
    for (k, f) in &init.values {
        let vkey = format!("{key}.{}", k.as_str());
        let Field::Given(values, s) = f else {
            ok = false;
            continue;
        };
        let orbit_key = kind == JointKind::Free && InitialKey::ORBIT.contains(k);
        let checked = InitialValue { name, kind, key: *k, vkey, span: s, orbit_key };
        let Some(values) = checked.values(v, values, &mut given) else {
            ok = false;
            continue;
        };
        if orbit_key {
            orbit.push(gravity::OrbitValue { key: *k, values, span: s.clone() });
            continue;
        }
        let Some((into_q, at)) = k.slot(kind) else {
            continue; // not reachable: orbit keys are taken above
        };
        let target = if into_q { &mut state.q } else { &mut state.v };
        target[at..at + values.len()].copy_from_slice(&values);
    }
    if ok && !orbit.is_empty() {
        ok = gravity::resolve_orbit(v, (model.central_gravity.as_ref(), &model.joints[j], &key), &orbit, &given, &mut state);
    }
    ok.then_some(state)
}

/// The joint `[initial]` names, or an error saying what it may have meant.
fn initial_joint(v: &mut Validator, model: &Model, name: &str, at: &Span, key: &str) -> Option<usize> {
    if let Some(j) = model.joint_index(name) {
        return Some(j);
    }
    let names: Vec<&str> = model.joints.iter().map(|j| j.name.as_str()).collect();
    let hint = match model.body_index(name) {
        Some(b) => {
            let moved_by = model.joints.iter().find(|j| j.child == b && !j.name.is_empty());
            match moved_by {
                Some(jt) => format!("`{name}` is a body; `[initial]` is keyed by joint name: did you mean joint `{}`?", jt.name),
                None => format!("`{name}` is a body; `[initial]` is keyed by joint name"),
            }
        }
        None => did_you_mean(name, &names),
    };
    v.err(
        ModelError::new(ErrorKind::Initial, format!("`[initial]` names joint `{name}`, which does not exist"))
            .key(key)
            .span(at)
            .hint(hint),
    );
    None
}

/// One key of a joint's `[initial]` entry, as given.
struct InitialValue<'a> {
    name: &'a str,
    kind: JointKind,
    key: InitialKey,
    /// `initial.<joint>.<key>`.
    vkey: String,
    span: &'a Span,
    /// An orbit key of a free joint (resolved later, not a coordinate).
    orbit_key: bool,
}

impl InitialValue<'_> {
    /// The values if the key belongs to the joint, is given once, has the
    /// right length and finite values (quaternions normalised); else `None`
    /// after reporting why. `given` collects the keys seen.
    fn values(&self, v: &mut Validator, values: &[f64], given: &mut Vec<InitialKey>) -> Option<Vec<f64>> {
        let (k, vkey, s) = (&self.key, &self.vkey, self.span);
        let allowed = InitialKey::for_kind(self.kind);
        if !allowed.contains(k) && !self.orbit_key {
            let allowed_names: Vec<&str> = allowed.iter().map(|k| k.as_str()).collect();
            let hint = if allowed.is_empty() {
                "a fixed joint has no coordinates; remove this entry".to_string()
            } else {
                format!("the initial state of a {} joint has {}", self.kind.as_str(), list(&allowed_names))
            };
            let message = format!("`{}` is not a coordinate of {} joint `{}`", k.as_str(), self.kind.as_str(), self.name);
            v.err(ModelError::new(ErrorKind::Initial, message).key(vkey).span(s).hint(hint));
            return None;
        }
        if given.contains(k) {
            v.err(ModelError::new(ErrorKind::Initial, format!("`{vkey}` is given twice")).key(vkey).span(s));
            return None;
        }
        given.push(*k);
        if values.len() != k.len() {
            let message = format!("`{vkey}` must have {} values, found {}", k.len(), values.len());
            v.err(ModelError::new(ErrorKind::WrongType, message).key(vkey).span(s));
            return None;
        }
        if !v.finite(values, vkey, s) {
            return None;
        }
        let mut values = values.to_vec();
        if matches!(k, InitialKey::Orientation | InitialKey::OrientationLvlh) {
            let n = norm(&values);
            if n == 0.0 {
                v.err(
                    ModelError::new(ErrorKind::Orientation, format!("`{vkey}` is a zero quaternion"))
                        .key(vkey)
                        .span(s)
                        .hint("quaternions are [qx, qy, qz, qs]; identity is [0.0, 0.0, 0.0, 1.0]; others are normalised"),
                );
                return None;
            }
            values.iter_mut().for_each(|x| *x /= n);
        }
        Some(values)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn eigenvalues_of_diagonal_and_rotated_tensors() {
        assert_eq!(symmetric_eigenvalues([[3.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 2.0]]), [1.0, 2.0, 3.0]);
        // diag(1, 2, 3) rotated by 30 degrees about z: same eigenvalues.
        let (s, c) = 30f64.to_radians().sin_cos();
        let m = [
            [c * c * 1.0 + s * s * 2.0, c * s * (2.0 - 1.0), 0.0],
            [c * s * (2.0 - 1.0), s * s * 1.0 + c * c * 2.0, 0.0],
            [0.0, 0.0, 3.0],
        ];
        let e = symmetric_eigenvalues(m);
        for (got, want) in e.iter().zip([1.0, 2.0, 3.0]) {
            assert!((got - want).abs() < 1e-12, "{e:?}");
        }
        // A dense matrix: trace and determinant are preserved.
        let m = [[4.0, 1.0, -2.0], [1.0, 2.0, 0.5], [-2.0, 0.5, 3.0]];
        let e = symmetric_eigenvalues(m);
        let det = 4.0 * (2.0 * 3.0 - 0.25) - 1.0 * (3.0 + 1.0) + (-2.0) * (0.5 + 4.0);
        assert!((e.iter().sum::<f64>() - 9.0).abs() < 1e-12);
        assert!((e.iter().product::<f64>() - det).abs() < 1e-10);
    }

    #[test]
    fn shape_inertias_are_the_textbook_ones() {
        let b = shape_inertia(&Shape::Box { size: [1.0, 2.0, 3.0] }, 12.0);
        assert_eq!((b.xx, b.yy, b.zz), (13.0, 10.0, 5.0));
        let c = shape_inertia(&Shape::Cylinder { radius: 0.5, length: 2.0, axis: Axis::X }, 4.0);
        assert_eq!((c.xx, c.yy, c.zz), (0.5, 4.0 * (0.75 + 4.0) / 12.0, 4.0 * (0.75 + 4.0) / 12.0));
        let s = shape_inertia(&Shape::Sphere { radius: 0.5 }, 10.0);
        assert!((s.xx - 1.0).abs() < 1e-15 && s.principal);
    }
}
