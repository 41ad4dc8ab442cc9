//! Model file (TOML) to [`ModelSpec`], with the place of every value.
//!
//! The file is read as a spanned TOML tree (`toml::de::DeTable`) and walked by
//! hand so that every problem is collected: unknown keys (with "did you
//! mean"), wrong types and lengths, non-finite numbers. Missing keys and all
//! physical rules are checked by validate.rs, which the builder shares.

use std::ops::Range;

use toml::Spanned;
use toml::de::{DeTable, DeValue};

use super::diagnostics::{ErrorKind, ModelError, Span, closest, did_you_mean, list};
use super::spec::*;
use super::types::{Axis, J2, JointKind, Shape, Spring};

type Value<'i> = Spanned<DeValue<'i>>;

pub(crate) const TOP_KEYS: &[&str] =
    &["name", "description", "gravity", "bodies", "joints", "loads", "parameters", "initial"];
pub(crate) const BODY_KEYS: &[&str] = &["name", "mass", "com", "inertia", "shape"];
pub(crate) const INERTIA_KEYS: &[&str] = &["xx", "yy", "zz", "xy", "xz", "yz"];
pub(crate) const SHAPE_KEYS: &[&str] = &["box", "cylinder", "sphere"];
pub(crate) const CYLINDER_KEYS: &[&str] = &["radius", "length", "axis"];
pub(crate) const SPHERE_KEYS: &[&str] = &["radius"];
pub(crate) const JOINT_KEYS: &[&str] = &[
    "name",
    "kind",
    "parent",
    "child",
    "parent_point",
    "child_point",
    "axis",
    "orientation",
    "actuated",
    "spring",
];
pub(crate) const SPRING_KEYS: &[&str] = &["stiffness", "damping", "rest"];
pub(crate) const LOAD_KEYS: &[&str] = &["name", "body", "kind", "point", "direction"];
pub(crate) const GRAVITY_KEYS: &[&str] = &["uniform", "central", "j2", "gradient"];
pub(crate) const CENTRAL_KEYS: &[&str] = &["mu"];
pub(crate) const J2_KEYS: &[&str] = &["coefficient", "radius"];
pub(crate) const PARAMETER_KEYS: &[&str] = &["symbolic"];
pub(crate) const JOINT_KINDS: &[&str] = &["free", "revolute", "prismatic", "spherical", "fixed"];
pub(crate) const LOAD_KINDS: &[&str] = &["force", "torque"];

/// Parses a model file into a spec; the errors are those of the file's form
/// (the spec holds `Field::Bad` where a value was unusable).
pub(crate) fn parse_spec(src: &str) -> (ModelSpec, Vec<ModelError>) {
    let (root, syntax_errors) = DeTable::parse_recoverable(src);
    if !syntax_errors.is_empty() {
        // A recovered tree would only add confusing follow-up errors.
        let errors = syntax_errors
            .into_iter()
            .map(|e| {
                let span = e.span().map(|s| clamp(s, src.len()));
                ModelError::new(ErrorKind::Syntax, format!("invalid TOML: {}", e.message().trim()))
                    .span(&span)
                    .hint("see https://toml.io for the syntax")
            })
            .collect();
        return (ModelSpec::default(), errors);
    }
    let mut p = Parser { src, errors: Vec::new() };
    let spec = p.model(root.get_ref());
    (spec, p.errors)
}

fn clamp(s: Range<usize>, len: usize) -> Range<usize> {
    s.start.min(len)..s.end.min(len).max(s.start.min(len))
}

fn type_name(v: &DeValue<'_>) -> &'static str {
    match v {
        DeValue::String(_) => "a string",
        DeValue::Integer(_) => "an integer",
        DeValue::Float(_) => "a float",
        DeValue::Boolean(_) => "a boolean",
        DeValue::Datetime(_) => "a date-time",
        DeValue::Array(_) => "an array",
        DeValue::Table(_) => "a table",
    }
}

struct Parser<'s> {
    src: &'s str,
    errors: Vec<ModelError>,
}

impl Parser<'_> {
    /// The first line of an entry: where "missing key" errors point.
    fn head(&self, span: Range<usize>) -> Span {
        let end = self.src.get(span.clone()).and_then(|t| t.find('\n')).map_or(span.end, |n| span.start + n);
        Some(span.start..end)
    }

    fn error(&mut self, e: ModelError) {
        self.errors.push(e);
    }

    fn wrong_type(&mut self, v: &Value<'_>, expected: &str, key: &str) {
        let e = ModelError::new(
            ErrorKind::WrongType,
            format!("`{key}` must be {expected}, found {}", type_name(v.get_ref())),
        )
        .key(key)
        .span(&Some(v.span()));
        self.error(e);
    }

    /// Reports keys not in `allowed`. Returns the allowed keys that are absent
    /// but were suggested for a misspelt key: they are "bad", not "missing".
    fn check_keys(&mut self, table: &DeTable<'_>, allowed: &[&str], path: &str) -> Vec<String> {
        let mut misspelt = Vec::new();
        for (k, _) in table.iter() {
            let name: &str = k.get_ref();
            if !allowed.contains(&name) {
                let full = join(path, name);
                let hint = did_you_mean(name, allowed);
                if let Some(c) = closest(name, allowed.iter().copied())
                    && table.get(c).is_none()
                {
                    misspelt.push(c.to_string());
                }
                let what = if path.is_empty() { "the model".to_string() } else { format!("`{path}`") };
                self.error(
                    ModelError::new(
                        ErrorKind::UnknownKey,
                        format!("unknown key `{name}` in {what}"),
                    )
                    .key(full)
                    .span(&Some(k.span()))
                    .hint(hint),
                );
            }
        }
        misspelt
    }

    fn table<'a, 'i>(&mut self, v: &'a Value<'i>, key: &str) -> Option<&'a DeTable<'i>> {
        match v.get_ref() {
            DeValue::Table(t) => Some(t),
            _ => {
                self.wrong_type(v, "a table", key);
                None
            }
        }
    }

    fn string(&mut self, v: Option<&Value<'_>>, key: &str) -> Field<String> {
        let Some(v) = v else { return Field::Absent };
        match v.get_ref() {
            DeValue::String(s) => Field::Given(s.to_string(), Some(v.span())),
            _ => {
                self.wrong_type(v, "a string", key);
                Field::Bad
            }
        }
    }

    fn boolean(&mut self, v: Option<&Value<'_>>, key: &str) -> Field<bool> {
        let Some(v) = v else { return Field::Absent };
        match v.get_ref() {
            DeValue::Boolean(b) => Field::Given(*b, Some(v.span())),
            _ => {
                self.wrong_type(v, "`true` or `false`", key);
                Field::Bad
            }
        }
    }

    /// A finite number (TOML integers are accepted as numbers).
    fn number_value(&mut self, v: &Value<'_>, key: &str) -> Option<f64> {
        let x = match v.get_ref() {
            DeValue::Float(f) => f.as_str().parse::<f64>().ok(),
            DeValue::Integer(i) => {
                let digits = i.as_str();
                match i64::from_str_radix(digits, i.radix()) {
                    Ok(n) => Some(n as f64),
                    // Too large for i64: still a number (and an absurd one).
                    Err(_) if i.radix() == 10 => digits.parse::<f64>().ok(),
                    Err(_) => None,
                }
            }
            _ => {
                self.wrong_type(v, "a number", key);
                return None;
            }
        };
        match x {
            Some(x) if x.is_finite() => Some(x),
            _ => {
                self.error(
                    ModelError::new(
                        ErrorKind::NonFinite,
                        format!("`{key}` must be a finite number"),
                    )
                    .key(key)
                    .span(&Some(v.span()))
                    .hint("nan, inf and numbers beyond f64's range are not allowed"),
                );
                None
            }
        }
    }

    fn number(&mut self, v: Option<&Value<'_>>, key: &str) -> Field<f64> {
        let Some(v) = v else { return Field::Absent };
        match self.number_value(v, key) {
            Some(x) => Field::Given(x, Some(v.span())),
            None => Field::Bad,
        }
    }

    /// An array of exactly `n` finite numbers; every bad element is reported.
    fn numbers(&mut self, v: Option<&Value<'_>>, n: usize, key: &str) -> Field<Vec<f64>> {
        let Some(v) = v else { return Field::Absent };
        let DeValue::Array(items) = v.get_ref() else {
            self.wrong_type(v, &format!("an array of {n} numbers"), key);
            return Field::Bad;
        };
        if items.len() != n {
            self.error(
                ModelError::new(
                    ErrorKind::WrongType,
                    format!("`{key}` must have {n} numbers, found {}", items.len()),
                )
                .key(key)
                .span(&Some(v.span())),
            );
            return Field::Bad;
        }
        let mut out = Vec::with_capacity(n);
        for (i, item) in items.iter().enumerate() {
            if let Some(x) = self.number_value(item, &format!("{key}[{i}]")) {
                out.push(x);
            }
        }
        if out.len() == n { Field::Given(out, Some(v.span())) } else { Field::Bad }
    }

    fn vec3(&mut self, v: Option<&Value<'_>>, key: &str) -> Field<[f64; 3]> {
        match self.numbers(v, 3, key) {
            Field::Given(x, s) => Field::Given([x[0], x[1], x[2]], s),
            Field::Bad => Field::Bad,
            Field::Absent => Field::Absent,
        }
    }

    fn vec4(&mut self, v: Option<&Value<'_>>, key: &str) -> Field<[f64; 4]> {
        match self.numbers(v, 4, key) {
            Field::Given(x, s) => Field::Given([x[0], x[1], x[2], x[3]], s),
            Field::Bad => Field::Bad,
            Field::Absent => Field::Absent,
        }
    }

    /// A string naming one of `options`; unknown values get "did you mean".
    fn choice(&mut self, v: Option<&Value<'_>>, options: &[&str], key: &str) -> Field<usize> {
        match self.string(v, key) {
            Field::Given(s, span) => match options.iter().position(|o| *o == s) {
                Some(i) => Field::Given(i, span),
                None => {
                    self.error(
                        ModelError::new(
                            ErrorKind::WrongType,
                            format!("`{key}` must be one of {}, found `{s}`", list(options)),
                        )
                        .key(key)
                        .span(&span)
                        .hint(did_you_mean(&s, options)),
                    );
                    Field::Bad
                }
            },
            Field::Bad => Field::Bad,
            Field::Absent => Field::Absent,
        }
    }

    /// An array of tables (`[[bodies]]`); each table with its span.
    fn tables<'a, 'i>(
        &mut self,
        v: Option<&'a Value<'i>>,
        key: &str,
    ) -> Vec<(&'a DeTable<'i>, Range<usize>)> {
        let Some(v) = v else { return Vec::new() };
        let DeValue::Array(items) = v.get_ref() else {
            self.wrong_type(v, "an array of tables", key);
            if let Some(e) = self.errors.last_mut() {
                e.hint = Some(format!("write each entry as `[[{key}]]` (two brackets)"));
            }
            return Vec::new();
        };
        let mut out = Vec::new();
        for (i, item) in items.iter().enumerate() {
            match item.get_ref() {
                DeValue::Table(t) => out.push((t, item.span())),
                _ => self.wrong_type(item, "a table", &format!("{key}[{i}]")),
            }
        }
        out
    }

    fn model(&mut self, root: &DeTable<'_>) -> ModelSpec {
        self.check_keys(root, TOP_KEYS, "");
        let mut spec = ModelSpec {
            name: self.string(root.get("name"), "name"),
            description: self.string(root.get("description"), "description"),
            ..ModelSpec::default()
        };
        if let Some(g) = root.get("gravity")
            && let Some(t) = self.table(g, "gravity")
        {
            self.check_keys(t, GRAVITY_KEYS, "gravity");
            spec.gravity = self.vec3(t.get("uniform"), "gravity.uniform");
            spec.central = self.central(t);
            if spec.gravity.is_absent() && t.get("central").is_none() {
                self.error(
                    ModelError::new(ErrorKind::MissingKey, "`[gravity]` needs `uniform` or `central`")
                        .key("gravity.uniform")
                        .span(&Some(g.span()))
                        .hint("write `uniform = [0.0, 0.0, -9.81]` (m/s^2, inertial frame), `central = { mu = 3.986004418e14 }` (m^3/s^2) or remove `[gravity]`"),
                );
                spec.gravity = Field::Bad;
            }
        }
        spec.bodies_bad = root.get("bodies").is_some_and(|b| !matches!(b.get_ref(), DeValue::Array(_)));
        for (i, (t, span)) in self.tables(root.get("bodies"), "bodies").into_iter().enumerate() {
            let body = self.body(t, span, &format!("bodies[{i}]"));
            spec.bodies.push(body);
        }
        for (i, (t, span)) in self.tables(root.get("joints"), "joints").into_iter().enumerate() {
            let joint = self.joint(t, span, &format!("joints[{i}]"));
            spec.joints.push(joint);
        }
        for (i, (t, span)) in self.tables(root.get("loads"), "loads").into_iter().enumerate() {
            let load = self.load(t, span, &format!("loads[{i}]"));
            spec.loads.push(load);
        }
        if let Some(p) = root.get("parameters")
            && let Some(t) = self.table(p, "parameters")
        {
            self.check_keys(t, PARAMETER_KEYS, "parameters");
            if let Some(s) = t.get("symbolic") {
                match s.get_ref() {
                    DeValue::Array(items) => {
                        for (i, item) in items.iter().enumerate() {
                            let path = self.string(Some(item), &format!("parameters.symbolic[{i}]"));
                            spec.symbolic.push(path);
                        }
                    }
                    _ => self.wrong_type(s, "an array of strings", "parameters.symbolic"),
                }
            }
        }
        if let Some(v) = root.get("initial")
            && let Some(t) = self.table(v, "initial")
        {
            for (k, entry) in t.iter() {
                let joint: &str = k.get_ref();
                let initial = self.initial(joint, k.span(), entry);
                spec.initial.push(initial);
            }
        }
        spec
    }

    /// `central = { mu }`, `j2 = { coefficient, radius }` and `gradient` of `[gravity]`.
    fn central(&mut self, t: &DeTable<'_>) -> CentralSpec {
        let mut out = CentralSpec { gradient: self.boolean(t.get("gradient"), "gravity.gradient"), ..CentralSpec::default() };
        if let Some(c) = t.get("central") {
            out.mu = match self.table(c, "gravity.central") {
                Some(ct) => {
                    let misspelt = self.check_keys(ct, CENTRAL_KEYS, "gravity.central");
                    match self.required_number(ct, "mu", "gravity.central", c.span(), &misspelt) {
                        Some(mu) => Field::Given(mu, Some(c.span())),
                        None => Field::Bad,
                    }
                }
                None => Field::Bad,
            };
        }
        if let Some(j) = t.get("j2") {
            out.j2 = match self.table(j, "gravity.j2") {
                Some(jt) => {
                    let misspelt = self.check_keys(jt, J2_KEYS, "gravity.j2");
                    let coefficient = self.required_number(jt, "coefficient", "gravity.j2", j.span(), &misspelt);
                    let radius = self.required_number(jt, "radius", "gravity.j2", j.span(), &misspelt);
                    match (coefficient, radius) {
                        (Some(coefficient), Some(radius)) => Field::Given(J2 { coefficient, radius }, Some(j.span())),
                        _ => Field::Bad,
                    }
                }
                None => Field::Bad,
            };
        }
        out
    }

    fn body(&mut self, t: &DeTable<'_>, span: Range<usize>, path: &str) -> BodySpec {
        let misspelt = self.check_keys(t, BODY_KEYS, path);
        let key = |k: &str| format!("{path}.{k}");
        let mut body = BodySpec {
            span: self.head(span),
            name: self.string(t.get("name"), &key("name")),
            mass: self.number(t.get("mass"), &key("mass")),
            com: self.vec3(t.get("com"), &key("com")),
            ..BodySpec::default()
        };
        if let Some(v) = t.get("inertia") {
            body.inertia = self.inertia(v, &key("inertia"));
        }
        if let Some(v) = t.get("shape") {
            body.shape = self.shape(v, &key("shape"));
        }
        for k in &misspelt {
            match k.as_str() {
                "name" => body.name = Field::Bad,
                "mass" => body.mass = Field::Bad,
                "com" => body.com = Field::Bad,
                "inertia" => body.inertia = Field::Bad,
                "shape" => body.shape = Field::Bad,
                _ => {}
            }
        }
        body
    }

    fn inertia(&mut self, v: &Value<'_>, key: &str) -> Field<InertiaSpec> {
        match v.get_ref() {
            DeValue::Array(_) => match self.vec3(Some(v), key) {
                Field::Given(m, s) => Field::Given(InertiaSpec::Principal(m), s),
                _ => Field::Bad,
            },
            DeValue::Table(t) => {
                let misspelt = self.check_keys(t, INERTIA_KEYS, key);
                let mut entries = [0.0; 6];
                let mut ok = true;
                for (i, name) in INERTIA_KEYS.iter().enumerate() {
                    let k = format!("{key}.{name}");
                    match self.number(t.get(*name), &k) {
                        Field::Given(x, _) => entries[i] = x,
                        Field::Bad => ok = false,
                        // Products of inertia default to zero; moments are required.
                        Field::Absent if i >= 3 => {}
                        Field::Absent if misspelt.iter().any(|m| m == name) => ok = false,
                        Field::Absent => {
                            ok = false;
                            self.error(
                                ModelError::new(
                                    ErrorKind::MissingKey,
                                    format!("full inertia tensor needs `{name}`"),
                                )
                                .key(k)
                                .span(&Some(v.span()))
                                .hint("give `xx`, `yy`, `zz` (products `xy`, `xz`, `yz` default to 0)"),
                            );
                        }
                    }
                }
                if !ok {
                    return Field::Bad;
                }
                let [xx, yy, zz, xy, xz, yz] = entries;
                Field::Given(InertiaSpec::Full { xx, yy, zz, xy, xz, yz }, Some(v.span()))
            }
            _ => {
                self.wrong_type(
                    v,
                    "principal moments `[a, b, c]` or a table `{ xx, yy, zz, xy, xz, yz }`",
                    key,
                );
                Field::Bad
            }
        }
    }

    fn shape(&mut self, v: &Value<'_>, key: &str) -> Field<Shape> {
        let Some(t) = self.table(v, key) else { return Field::Bad };
        self.check_keys(t, SHAPE_KEYS, key);
        let given: Vec<&str> =
            SHAPE_KEYS.iter().copied().filter(|k| t.get(*k).is_some()).collect();
        if given.len() != 1 {
            let found = if given.is_empty() { "none".to_string() } else { list(&given) };
            self.error(
                ModelError::new(
                    ErrorKind::WrongType,
                    format!("`{key}` must have exactly one of `box`, `cylinder`, `sphere`, found {found}"),
                )
                .key(key)
                .span(&Some(v.span()))
                .hint("e.g. `shape = { box = [1.0, 1.0, 1.0] }`"),
            );
            return Field::Bad;
        }
        let span = Some(v.span());
        let shape = match given[0] {
            "box" => match self.vec3(t.get("box"), &format!("{key}.box")) {
                Field::Given(size, _) => Some(Shape::Box { size }),
                _ => None,
            },
            "cylinder" => {
                let k = format!("{key}.cylinder");
                let c = t.get("cylinder").and_then(|c| self.table(c, &k));
                c.and_then(|c| {
                    let misspelt = self.check_keys(c, CYLINDER_KEYS, &k);
                    let radius = self.required_number(c, "radius", &k, v.span(), &misspelt);
                    let length = self.required_number(c, "length", &k, v.span(), &misspelt);
                    let axis = match self.choice(c.get("axis"), &["x", "y", "z"], &format!("{k}.axis")) {
                        Field::Given(i, _) => Some([Axis::X, Axis::Y, Axis::Z][i]),
                        Field::Absent => Some(Axis::Z),
                        Field::Bad => None,
                    };
                    Some(Shape::Cylinder { radius: radius?, length: length?, axis: axis? })
                })
            }
            _ => {
                let k = format!("{key}.sphere");
                let s = t.get("sphere").and_then(|s| self.table(s, &k));
                s.and_then(|s| {
                    let misspelt = self.check_keys(s, SPHERE_KEYS, &k);
                    let radius = self.required_number(s, "radius", &k, v.span(), &misspelt);
                    Some(Shape::Sphere { radius: radius? })
                })
            }
        };
        match shape {
            Some(s) => Field::Given(s, span),
            None => Field::Bad,
        }
    }

    fn required_number(
        &mut self,
        t: &DeTable<'_>,
        name: &str,
        path: &str,
        at: Range<usize>,
        misspelt: &[String],
    ) -> Option<f64> {
        let key = format!("{path}.{name}");
        match self.number(t.get(name), &key) {
            Field::Given(x, _) => Some(x),
            Field::Bad => None,
            Field::Absent if misspelt.iter().any(|m| m == name) => None,
            Field::Absent => {
                self.error(
                    ModelError::new(ErrorKind::MissingKey, format!("`{path}` needs `{name}`"))
                        .key(key)
                        .span(&Some(at)),
                );
                None
            }
        }
    }

    fn joint(&mut self, t: &DeTable<'_>, span: Range<usize>, path: &str) -> JointSpec {
        let misspelt = self.check_keys(t, JOINT_KEYS, path);
        let key = |k: &str| format!("{path}.{k}");
        const KINDS: [JointKind; 5] = [
            JointKind::Free,
            JointKind::Revolute,
            JointKind::Prismatic,
            JointKind::Spherical,
            JointKind::Fixed,
        ];
        let kind = match self.choice(t.get("kind"), JOINT_KINDS, &key("kind")) {
            Field::Given(i, s) => Field::Given(KINDS[i], s),
            Field::Bad => Field::Bad,
            Field::Absent => Field::Absent,
        };
        let mut joint = JointSpec {
            span: self.head(span),
            name: self.string(t.get("name"), &key("name")),
            kind,
            parent: self.string(t.get("parent"), &key("parent")),
            child: self.string(t.get("child"), &key("child")),
            parent_point: self.vec3(t.get("parent_point"), &key("parent_point")),
            child_point: self.vec3(t.get("child_point"), &key("child_point")),
            axis: self.vec3(t.get("axis"), &key("axis")),
            orientation: self.vec4(t.get("orientation"), &key("orientation")),
            actuated: self.boolean(t.get("actuated"), &key("actuated")),
            spring: Field::Absent,
        };
        if let Some(v) = t.get("spring") {
            let k = key("spring");
            joint.spring = match self.table(v, &k) {
                None => Field::Bad,
                Some(s) => {
                    self.check_keys(s, SPRING_KEYS, &k);
                    let stiffness = self.number(s.get("stiffness"), &format!("{k}.stiffness"));
                    let damping = self.number(s.get("damping"), &format!("{k}.damping"));
                    let rest = self.number(s.get("rest"), &format!("{k}.rest"));
                    let value = |f: &Field<f64>| match f {
                        Field::Given(x, _) => Some(*x),
                        Field::Absent => Some(0.0),
                        Field::Bad => None,
                    };
                    match (value(&stiffness), value(&damping), value(&rest)) {
                        (Some(stiffness), Some(damping), Some(rest)) => {
                            Field::Given(Spring { stiffness, damping, rest }, Some(v.span()))
                        }
                        _ => Field::Bad,
                    }
                }
            };
        }
        for k in &misspelt {
            match k.as_str() {
                "name" => joint.name = Field::Bad,
                "kind" => joint.kind = Field::Bad,
                "parent" => joint.parent = Field::Bad,
                "child" => joint.child = Field::Bad,
                "axis" => joint.axis = Field::Bad,
                _ => {}
            }
        }
        joint
    }

    fn load(&mut self, t: &DeTable<'_>, span: Range<usize>, path: &str) -> LoadSpec {
        let misspelt = self.check_keys(t, LOAD_KEYS, path);
        let key = |k: &str| format!("{path}.{k}");
        let kind = match self.choice(t.get("kind"), LOAD_KINDS, &key("kind")) {
            Field::Given(i, s) => Field::Given([LoadKindSpec::Force, LoadKindSpec::Torque][i], s),
            Field::Bad => Field::Bad,
            Field::Absent => Field::Absent,
        };
        let mut load = LoadSpec {
            span: self.head(span),
            name: self.string(t.get("name"), &key("name")),
            body: self.string(t.get("body"), &key("body")),
            kind,
            point: self.vec3(t.get("point"), &key("point")),
            direction: self.vec3(t.get("direction"), &key("direction")),
        };
        for k in &misspelt {
            match k.as_str() {
                "name" => load.name = Field::Bad,
                "body" => load.body = Field::Bad,
                "kind" => load.kind = Field::Bad,
                "direction" => load.direction = Field::Bad,
                _ => {}
            }
        }
        load
    }

    fn initial(&mut self, joint: &str, key_span: Range<usize>, v: &Value<'_>) -> InitialSpec {
        let path = format!("initial.{joint}");
        let mut spec = InitialSpec {
            span: Some(key_span.clone()),
            joint: Field::Given(joint.to_string(), Some(key_span)),
            values: Vec::new(),
        };
        let Some(t) = self.table(v, &path) else {
            if let Some(e) = self.errors.last_mut() {
                e.hint = Some("e.g. `hinge = { angle = 0.1, rate = 0.0 }`".to_string());
            }
            spec.joint = Field::Bad;
            return spec;
        };
        let names: Vec<&str> = InitialKey::ALL.iter().map(|k| k.as_str()).collect();
        for (k, value) in t.iter() {
            let name: &str = k.get_ref();
            let key = format!("{path}.{name}");
            let Some(ik) = InitialKey::from_str(name) else {
                self.error(
                    ModelError::new(
                        ErrorKind::UnknownKey,
                        format!("unknown key `{name}` in `{path}`"),
                    )
                    .key(key)
                    .span(&Some(k.span()))
                    .hint(did_you_mean(name, &names)),
                );
                continue;
            };
            let field = if ik.len() == 1 {
                match self.number(Some(value), &key) {
                    Field::Given(x, _) => Field::Given(vec![x], Some(k.span().start..value.span().end)),
                    _ => Field::Bad,
                }
            } else {
                match self.numbers(Some(value), ik.len(), &key) {
                    Field::Given(x, _) => Field::Given(x, Some(k.span().start..value.span().end)),
                    _ => Field::Bad,
                }
            };
            spec.values.push((ik, field));
        }
        spec
    }
}

fn join(path: &str, key: &str) -> String {
    if path.is_empty() { key.to_string() } else { format!("{path}.{key}") }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn spec_of(src: &str) -> (ModelSpec, Vec<ModelError>) {
        parse_spec(src)
    }

    #[test]
    fn numbers_in_every_toml_form_are_read() {
        let (spec, errors) = spec_of(
            "[[bodies]]\nname = \"b\"\nmass = 1_000\ncom = [0x10, 0o7, -2]\ninertia = [1e2, 1_0.5e1, +100]\n",
        );
        assert!(errors.is_empty(), "{errors:?}");
        let b = &spec.bodies[0];
        assert_eq!(b.mass.value(), Some(&1000.0));
        assert_eq!(b.com.value(), Some(&[16.0, 7.0, -2.0]));
        assert_eq!(b.inertia.value(), Some(&InertiaSpec::Principal([100.0, 105.0, 100.0])));
    }

    #[test]
    fn non_finite_numbers_are_bad_values() {
        for lit in ["nan", "-nan", "inf", "-inf", "1e999", "99999999999999999999e300"] {
            let (spec, errors) = spec_of(&format!("[[bodies]]\nname = \"b\"\nmass = {lit}\n"));
            assert_eq!(spec.bodies[0].mass, Field::Bad, "{lit}");
            assert_eq!(errors.len(), 1, "{lit}: {errors:?}");
            assert_eq!(errors[0].kind, ErrorKind::NonFinite);
            assert_eq!(errors[0].span, Some(29..29 + lit.len()));
        }
    }

    #[test]
    fn missing_key_errors_point_at_the_entry_header() {
        let src = "name = \"m\"\n\n[[joints]]\nname = \"j\"\n";
        let (spec, _) = spec_of(src);
        let span = spec.joints[0].span.clone().unwrap();
        assert_eq!(&src[span], "[[joints]]");
    }

    #[test]
    fn a_misspelt_required_key_is_not_also_missing() {
        let (spec, errors) = spec_of("[[bodies]]\nname = \"b\"\nmas = 1.0\n");
        assert_eq!(spec.bodies[0].mass, Field::Bad);
        assert_eq!(errors.len(), 1);
        assert_eq!(errors[0].hint.as_deref(), Some("did you mean `mass`?"));
    }
}
