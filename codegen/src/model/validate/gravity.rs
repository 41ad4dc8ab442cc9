//! The orbit environment (docs/model-format.md, "Orbit environment"): the
//! central field of `[gravity]`, and the orbit keys of a free joint's
//! `[initial]` entry resolved into its position, velocity and attitude.

use eomgen_runtime::orbit::{Elements, elements_to_rv, lvlh_angular_velocity, lvlh_frame};
use eomgen_runtime::rotation::{cross, dcm_to_quat, mat3_mul, mat3_transpose, mat3_vec, norm3, quat_to_dcm};

use super::{ErrorKind, Field, Joint, ModelError, ModelSpec, Parent, Span, Validator, fmt_num};
use crate::model::spec::InitialKey;
use crate::model::types::{CentralGravity, InitialState};

/// The central field of `[gravity]`, if given; every problem reported.
pub(super) fn central(v: &mut Validator, spec: &ModelSpec) -> Option<CentralGravity> {
    let c = &spec.central;
    let mu = match &c.mu {
        Field::Absent => {
            for (f, key) in [(c.j2.span(), "gravity.j2"), (c.gradient.span(), "gravity.gradient")] {
                if f.is_some() {
                    v.err(
                        ModelError::new(ErrorKind::Gravity, format!("`{key}` needs a central field"))
                            .key(key)
                            .span(&f)
                            .hint("add `central = { mu = 3.986004418e14 }` (m^3/s^2) to `[gravity]`, or remove this key"),
                    );
                }
            }
            return None;
        }
        Field::Bad => return None,
        Field::Given(mu, at) => {
            positive(v, *mu, "gravity.central.mu", at, "the gravitational parameter G M of the central body, e.g. 3.986004418e14 m^3/s^2 for the Earth");
            if let Field::Given(_, uniform_at) = &spec.gravity {
                v.err(
                    ModelError::new(ErrorKind::Gravity, "`[gravity]` has both `uniform` and `central`")
                        .key("gravity.central")
                        .span(at)
                        .also(uniform_at, "uniform gravity given here")
                        .hint("a model has one field: keep `uniform` (near a surface) or `central` (in orbit)"),
                );
            }
            *mu
        }
    };
    let j2 = match &c.j2 {
        Field::Given(j2, at) => {
            positive(v, j2.radius, "gravity.j2.radius", at, "the reference radius of the J2 term, e.g. 6378137.0 m for the Earth");
            Some(*j2)
        }
        _ => None,
    };
    let gradient = c.gradient.value().copied().unwrap_or(true);
    Some(CentralGravity { mu, j2, gradient })
}

fn positive(v: &mut Validator, x: f64, key: &str, at: &Span, what: &str) {
    if x <= 0.0 || x > super::LARGEST {
        v.err(
            ModelError::new(ErrorKind::Gravity, format!("`{key}` must be > 0 (and at most 1e150), got {}", fmt_num(x)))
                .key(key)
                .span(at)
                .hint(format!("`{}` is {what}", key.rsplit('.').next().unwrap_or(key))),
        );
    }
}

/// An orbit key of one `[initial]` entry, as validated (finite, right length).
pub(super) struct OrbitValue {
    pub key: InitialKey,
    pub values: Vec<f64>,
    pub span: Span,
}

/// Resolves the orbit keys of free joint `joint`'s initial state into its
/// position and velocity (classical elements about the central body, of
/// `F_JO`'s origin, inertial frame), its orientation and its angular velocity
/// (relative to the LVLH frame of that orbit). `given` are the coordinate keys
/// also given. Reports every problem; false if any.
pub(super) fn resolve_orbit(
    v: &mut Validator,
    (central, joint, path): (Option<&CentralGravity>, &Joint, &str),
    orbit: &[OrbitValue],
    given: &[InitialKey],
    state: &mut InitialState,
) -> bool {
    let errors = v.errors.len();
    if joint.parent != Parent::World {
        let msg = format!("orbit keys need a free joint to `world`; joint `{}` has another parent", joint.name);
        orbit_error(v, path, &orbit[0], msg, "give the orbit on the root free joint");
        return false;
    }
    let Some((r, vel)) = orbit_position_velocity(v, (central, joint, path), orbit, given, state) else {
        return false;
    };
    let get = |k: InitialKey| orbit.iter().find(|o| o.key == k);
    let lvlh_given = [InitialKey::OrientationLvlh, InitialKey::AngularVelocityLvlh].map(get);
    if lvlh_given.iter().all(Option::is_none) {
        return v.errors.len() == errors;
    }
    if norm3(&cross(&r, &vel)) == 0.0 {
        let o = lvlh_given.iter().flatten().next().expect("one is given");
        let msg = format!("`{path}`: the LVLH frame needs a position and a velocity that are not parallel");
        orbit_error(v, path, o, msg, "give orbit elements, or a nonzero `position` and a `velocity` across it");
        return false;
    }
    lvlh_attitude(v, (joint, path), lvlh_given, (&r, &vel), given, state);
    v.errors.len() == errors
}

/// One error on the orbit key `o` of `path`.
fn orbit_error(v: &mut Validator, path: &str, o: &OrbitValue, msg: String, hint: &str) {
    v.err(ModelError::new(ErrorKind::Initial, msg).key(format!("{path}.{}", o.key.as_str())).span(&o.span).hint(hint));
}

/// Position and velocity of `F_JO`'s origin, inertial frame: from the orbit
/// elements (written into the joint's `q[..3]`, `v[..3]`) or from the given
/// `position`/`velocity`. None if the elements are invalid (reported).
fn orbit_position_velocity(
    v: &mut Validator,
    (central, joint, path): (Option<&CentralGravity>, &Joint, &str),
    orbit: &[OrbitValue],
    given: &[InitialKey],
    state: &mut InitialState,
) -> Option<([f64; 3], [f64; 3])> {
    use InitialKey::*;
    let elements: Vec<&OrbitValue> = orbit.iter().filter(|o| !matches!(o.key, OrientationLvlh | AngularVelocityLvlh)).collect();
    let r_o = crate::model::quat_to_matrix(joint.orientation);
    let r = mat3_vec(&r_o, &[state.q[0], state.q[1], state.q[2]]);
    let r = [0, 1, 2].map(|k| r[k] + joint.parent_point[k]);
    let vel = mat3_vec(&r_o, &[state.v[0], state.v[1], state.v[2]]);
    let Some(first) = elements.first() else {
        return Some((r, vel));
    };
    let (mu, el) = elements_of(v, central, orbit, path)?;
    for k in [Position, Velocity] {
        if given.contains(&k) {
            let msg = format!("`{path}` gives both orbit elements and `{}`", k.as_str());
            orbit_error(v, path, first, msg, "give the orbit either as elements or as `position` and `velocity`");
        }
    }
    let (r, vel) = elements_to_rv(mu, &el);
    let r_local = mat3_vec(&mat3_transpose(&r_o), &[0, 1, 2].map(|k| r[k] - joint.parent_point[k]));
    let v_local = mat3_vec(&mat3_transpose(&r_o), &vel);
    state.q[..3].copy_from_slice(&r_local);
    state.v[..3].copy_from_slice(&v_local);
    Some((r, vel))
}

/// The joint's orientation and angular velocity from `orientation_lvlh` and
/// `angular_velocity_lvlh` (`lvlh_given`), relative to the LVLH frame of the
/// orbit through `r`, `vel`: `R_{I,B} = R_{I,LVLH} R(q_lvlh)` (or `R_o R(q)`
/// as given), `omega_B = omega_rel + R_{B,LVLH} omega_LVLH`.
fn lvlh_attitude(
    v: &mut Validator,
    (joint, path): (&Joint, &str),
    lvlh_given: [Option<&OrbitValue>; 2],
    (r, vel): (&[f64; 3], &[f64; 3]),
    given: &[InitialKey],
    state: &mut InitialState,
) {
    use InitialKey::*;
    let lvlh = lvlh_frame(r, vel);
    let r_o = crate::model::quat_to_matrix(joint.orientation);
    let r_ib = match lvlh_given[0] {
        Some(o) => {
            if given.contains(&Orientation) {
                orbit_error(v, path, o, format!("`{path}` gives both `orientation` and `orientation_lvlh`"), "give one attitude");
            }
            let r_ib = mat3_mul(&lvlh, &quat_to_dcm(&[o.values[0], o.values[1], o.values[2], o.values[3]]));
            let q = dcm_to_quat(&mat3_mul(&mat3_transpose(&r_o), &r_ib));
            state.q[3..7].copy_from_slice(&q);
            r_ib
        }
        None => mat3_mul(&r_o, &quat_to_dcm(&[state.q[3], state.q[4], state.q[5], state.q[6]])),
    };
    if let Some(o) = lvlh_given[1] {
        if given.contains(&AngularVelocity) {
            let msg = format!("`{path}` gives both `angular_velocity` and `angular_velocity_lvlh`");
            orbit_error(v, path, o, msg, "give one angular velocity");
        }
        let w_lvlh_i = mat3_vec(&lvlh, &lvlh_angular_velocity(r, vel));
        let carried = mat3_vec(&mat3_transpose(&r_ib), &w_lvlh_i);
        for ((w, rel), c) in state.v[3..6].iter_mut().zip(&o.values).zip(carried) {
            *w = rel + c;
        }
    }
}

/// `mu` and the classical elements of the orbit keys, checked: an ellipse
/// (`0 <= e < 1`) whose perigee is above the central body's radius.
fn elements_of(v: &mut Validator, central: Option<&CentralGravity>, orbit: &[OrbitValue], path: &str) -> Option<(f64, Elements)> {
    use InitialKey::*;
    let scalar = |k: InitialKey| orbit.iter().find(|o| o.key == k).map(|o| (o.values[0], o.span.clone()));
    let first = &orbit[0];
    let err = |v: &mut Validator, key: InitialKey, at: &Span, msg: String, hint: String| {
        v.err(ModelError::new(ErrorKind::Initial, msg).key(format!("{path}.{}", key.as_str())).span(at).hint(hint));
    };
    let Some(c) = central else {
        err(v, first.key, &first.span, format!("`{path}.{}` needs a central field", first.key.as_str()), "orbit elements are about `[gravity] central = { mu = .. }`".into());
        return None;
    };
    let radius = c.j2.map(|j| j.radius);
    let a = match (scalar(SemiMajorAxis), scalar(Altitude)) {
        (Some(_), Some((_, at))) => {
            err(v, Altitude, &at, format!("`{path}` gives both `semi_major_axis` and `altitude`"), "give one of them".into());
            return None;
        }
        (Some((a, _)), None) => a,
        (None, Some((h, at))) => match radius {
            Some(r) => r + h,
            None => {
                err(v, Altitude, &at, format!("`{path}.altitude` needs `gravity.j2.radius` as the reference radius"), "give `semi_major_axis` (m, from the centre) instead, or add `j2 = { coefficient, radius }`".into());
                return None;
            }
        },
        (None, None) => {
            err(v, first.key, &first.span, format!("`{path}` gives orbit elements without `semi_major_axis` or `altitude`"), "add `semi_major_axis = 6.9e6` (m, from the centre) or `altitude = 5.0e5` (m, above `gravity.j2.radius`)".into());
            return None;
        }
    };
    let (e, e_at) = scalar(Eccentricity).unwrap_or((0.0, first.span.clone()));
    if !(0.0..1.0).contains(&e) {
        err(v, Eccentricity, &e_at, format!("`{path}.eccentricity` must be in [0, 1), got {}", fmt_num(e)), "an orbit that closes is an ellipse: 0 (circular) <= e < 1".into());
        return None;
    }
    let a_at = scalar(SemiMajorAxis).or(scalar(Altitude)).map(|s| s.1).unwrap_or_default();
    let perigee = a * (1.0 - e);
    let floor = radius.unwrap_or(0.0);
    if perigee <= floor || a > super::LARGEST {
        let (key, why) = match radius {
            Some(r) => (if scalar(Altitude).is_some() { Altitude } else { SemiMajorAxis }, format!("below the central body's radius {} m (`gravity.j2.radius`)", fmt_num(r))),
            None => (SemiMajorAxis, "not above the centre".into()),
        };
        err(v, key, &a_at, format!("`{path}`: the perigee a (1 - e) = {} m is {why}", fmt_num(perigee)), "semi_major_axis is measured from the centre (altitude from the surface); lower the eccentricity or raise the orbit".into());
        return None;
    }
    let angle = |k: InitialKey| scalar(k).map_or(0.0, |s| s.0);
    let el = Elements { a, e, i: angle(Inclination), raan: angle(Raan), argp: angle(ArgumentOfPerigee), nu: angle(TrueAnomaly) };
    Some((c.mu, el))
}

#[cfg(test)]
mod tests {
    use crate::model::parse_str as load_str;

    const HEAD: &str = r#"
name = "sat"
[gravity]
central = { mu = 3.986004418e14 }
j2 = { coefficient = 1.08262668e-3, radius = 6378137.0 }
[[bodies]]
name = "bus"
mass = 100.0
inertia = [10.0, 20.0, 30.0]
[[joints]]
name = "base"
kind = "free"
parent = "world"
child = "bus"
"#;

    fn errors(src: &str) -> String {
        match load_str(src, "sat.toml") {
            Ok(_) => String::new(),
            Err(e) => e.to_string(),
        }
    }

    #[test]
    fn bad_fields_are_located_errors() {
        let both = HEAD.replace("[gravity]\n", "[gravity]\nuniform = [0.0, 0.0, -9.81]\n");
        assert!(errors(&both).contains("both `uniform` and `central`"), "{}", errors(&both));
        let neg = HEAD.replace("mu = 3.986004418e14", "mu = -1.0");
        assert!(errors(&neg).contains("gravity.central.mu"), "{}", errors(&neg));
        let no_c = HEAD.replace("central = { mu = 3.986004418e14 }\n", "");
        assert!(errors(&no_c).contains("`gravity.j2` needs a central field"), "{}", errors(&no_c));
        assert_eq!(errors(HEAD), "");
    }

    #[test]
    fn bad_orbits_are_refused_with_their_key() {
        let with = |init: &str| errors(&format!("{HEAD}[initial]\nbase = {{ {init} }}\n"));
        assert_eq!(with("altitude = 5.0e5, eccentricity = 0.01, orientation_lvlh = [0.0, 0.0, 0.0, 1.0]"), "");
        let e = with("semi_major_axis = 7.0e6, eccentricity = 1.0");
        assert!(e.contains("initial.base.eccentricity") && e.contains("[0, 1)"), "{e}");
        let e = with("semi_major_axis = 6.0e6");
        assert!(e.contains("initial.base.semi_major_axis") && e.contains("perigee"), "{e}");
        let e = with("semi_major_axis = 7.0e6, eccentricity = 0.2");
        assert!(e.contains("perigee"), "{e}");
        let e = with("eccentricity = 0.1");
        assert!(e.contains("without `semi_major_axis`"), "{e}");
        let e = with("altitude = 5.0e5, position = [1.0, 0.0, 0.0]");
        assert!(e.contains("both orbit elements and `position`"), "{e}");
        // Located: file, line and column of the value (the entry is on line 16).
        let e = with("semi_major_axis = 7.0e6, eccentricity = 1.5");
        assert!(e.contains("sat.toml:16:"), "{e}");
    }

    #[test]
    fn orbit_keys_give_the_orbit_and_an_earth_pointing_attitude() {
        let src = format!("{HEAD}[initial]\nbase = {{ altitude = 621863.0, inclination = 0.5, true_anomaly = 0.3, orientation_lvlh = [0.0, 0.0, 0.0, 1.0], angular_velocity_lvlh = [0.0, 0.0, 0.0] }}\n");
        let m = load_str(&src, "sat.toml").expect("valid");
        let s = &m.initial[0];
        let r = [s.q[0], s.q[1], s.q[2]];
        let rn = eomgen_runtime::rotation::norm3(&r);
        assert!((rn - 7.0e6).abs() < 1e-6, "{rn}");
        // Earth-pointing: body z along -r, the body turns once per orbit about -y.
        let rot = eomgen_runtime::rotation::quat_to_dcm(&[s.q[3], s.q[4], s.q[5], s.q[6]]);
        let z_b = [rot[0][2], rot[1][2], rot[2][2]];
        assert!((0..3).all(|k| (z_b[k] + r[k] / rn).abs() < 1e-12), "{z_b:?}");
        let n = (3.986004418e14_f64 / 7.0e6_f64.powi(3)).sqrt();
        assert!(s.v[3].abs() < 1e-15 && (s.v[4] + n).abs() < 1e-12 && s.v[5].abs() < 1e-15, "{:?}", s.v);
    }
}
