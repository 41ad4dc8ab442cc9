//! Scale-safe numeric checks: values whose products the equations of motion
//! form must fit in `f64`.
//!
//! The mass matrix, the bias and the factorisation multiply masses by squared
//! lever arms (`m r²`), inertia by rates, and square entries of `M` again. So
//! every physical magnitude, and every inertia-like product `m r²`, must lie
//! within [`SMALLEST`, `LARGEST`] = 1e∓150: its square then stays a normal
//! `f64` (1e±300), and nothing silently turns into 0 or infinity. Norms are
//! taken after scaling by the largest entry, so `[1e200, 0, 0]` is a direction.

use super::super::diagnostics::{ErrorKind, ModelError, Span};
use super::super::spec::{Field, ModelSpec};
use super::super::types::{Body, Inertia, Joint, Load, LoadKind, Shape};
use super::{Validator, fmt_num, fmt_vec, shape_inertia, symmetric_eigenvalues};

/// Largest magnitude (and inertia-like product) a model may hold.
pub const LARGEST: f64 = 1e150;
/// Smallest non-zero mass or principal moment of inertia a model may hold.
pub const SMALLEST: f64 = 1e-150;

const HINT: &str = "masses, lengths and inertias must stay within 1e-150 .. 1e150 (and m·r² below 1e150) so that the equations neither overflow nor underflow f64; choose other units";

/// Euclidean norm without overflow or underflow of the squares.
pub fn norm(v: &[f64]) -> f64 {
    let s = v.iter().fold(0.0_f64, |a, x| a.max(x.abs()));
    if s == 0.0 || !s.is_finite() {
        return s;
    }
    s * v.iter().map(|x| (x / s) * (x / s)).sum::<f64>().sqrt()
}

/// The inertia of a homogeneous shape, checked like an explicit inertia: a
/// moment that underflows to 0 or overflows is an error at the shape.
pub(super) fn shape_inertia_checked(v: &mut Validator, shape: &Shape, mass: f64, key: &str, span: &Span, label: &str) -> Option<Inertia> {
    let inertia = shape_inertia(shape, mass);
    let moments = [inertia.xx, inertia.yy, inertia.zz];
    // A massless shape has no inertia; otherwise a moment that underflows to 0 is an error.
    if moments.iter().all(|m| m.is_finite() && ((mass == 0.0 && *m == 0.0) || (*m >= SMALLEST && *m <= LARGEST))) {
        return Some(inertia);
    }
    v.err(
        ModelError::new(
            ErrorKind::Range,
            format!(
                "{label}: the inertia of its shape with mass {} kg is {} kg m², outside 1e-150 .. 1e150",
                fmt_num(mass),
                fmt_vec(&moments)
            ),
        )
        .key(key)
        .span(span)
        .hint(HINT),
    );
    None
}

/// One magnitude outside the window: an error at `span`.
fn out_of_range(v: &mut Validator, what: String, value: f64, key: String, span: &Span) {
    let side = if value > LARGEST { "above 1e150" } else { "below 1e-150" };
    v.err(
        ModelError::new(ErrorKind::Range, format!("{what} is {}, {side}", fmt_num(value)))
            .key(key)
            .span(span)
            .hint(HINT),
    );
}

/// Above [`LARGEST`], or NaN.
fn too_large(x: f64) -> bool {
    x.is_nan() || x > LARGEST
}

/// Every magnitude and inertia-like product of a model (bodies, joints and
/// loads as validated, their places from `spec`).
pub(super) fn check_magnitudes(v: &mut Validator, spec: &ModelSpec, bodies: &[Body], joints: &[Joint], loads: &[Load], gravity: [f64; 3]) {
    let lever_sum = check_lengths(v, spec, bodies, joints, loads);
    let g = norm(&gravity);
    if too_large(g) {
        out_of_range(v, "|gravity|".into(), g, "gravity.uniform".into(), &spec.gravity.span());
    }
    let total_mass = check_bodies(v, spec, bodies, lever_sum);
    let weight_moment = total_mass * g * lever_sum;
    if g > 0.0 && !too_large(g) && too_large(weight_moment) {
        out_of_range(v, "the moment of gravity m·g·r (N m)".into(), weight_moment, "gravity.uniform".into(), &spec.gravity.span());
    }
}

/// Every length (CoM offsets, joint and load points) and spring value; the
/// sum of the lengths, a bound on every lever arm of the tree.
fn check_lengths(v: &mut Validator, spec: &ModelSpec, bodies: &[Body], joints: &[Joint], loads: &[Load]) -> f64 {
    let mut lever_sum = 0.0;
    let mut lengths: Vec<(f64, String, Span)> = Vec::new();
    for (i, b) in bodies.iter().enumerate() {
        lengths.push((norm(&b.com), format!("bodies[{i}].com"), spec.bodies.get(i).and_then(|s| s.com.span())));
    }
    for (i, j) in joints.iter().enumerate() {
        let s = spec.joints.get(i);
        lengths.push((norm(&j.parent_point), format!("joints[{i}].parent_point"), s.and_then(|s| s.parent_point.span())));
        lengths.push((norm(&j.child_point), format!("joints[{i}].child_point"), s.and_then(|s| s.child_point.span())));
        if let Some(sp) = j.spring {
            let at = s.and_then(|s| s.spring.span());
            for (x, n) in [(sp.stiffness, "stiffness"), (sp.damping, "damping"), (sp.rest.abs(), "rest")] {
                if too_large(x) {
                    out_of_range(v, format!("joint `{}`: spring {n}", j.name), x, format!("joints[{i}].spring.{n}"), &at);
                }
            }
        }
    }
    for (i, l) in loads.iter().enumerate() {
        if let LoadKind::Force { point, .. } = l.kind {
            lengths.push((norm(&point), format!("loads[{i}].point"), spec.loads.get(i).and_then(|s| s.point.span())));
        }
    }
    for (len, key, span) in &lengths {
        if too_large(*len) {
            out_of_range(v, format!("the length of `{key}`"), *len, key.clone(), span);
        } else {
            lever_sum += len;
        }
    }
    lever_sum
}

/// Masses, principal moments and `m r²` of every body; the total mass.
fn check_bodies(v: &mut Validator, spec: &ModelSpec, bodies: &[Body], lever_sum: f64) -> f64 {
    let mut total_mass = 0.0;
    let mut composite = 0.0;
    for (i, b) in bodies.iter().enumerate() {
        let at = spec.bodies.get(i).and_then(|s| s.mass.span());
        let label = format!("body `{}`", b.name);
        // An exact 0 is a massless body (allowed on fixed joints), not an underflow.
        if too_large(b.mass) || (b.mass != 0.0 && b.mass < SMALLEST) {
            out_of_range(v, format!("{label}: mass"), b.mass, format!("bodies[{i}].mass"), &at);
            continue;
        }
        check_inertia_range(v, spec, b, i, &label);
        total_mass += b.mass;
        // Any lever arm in the tree is at most the sum of all lengths.
        let arm = b.mass * lever_sum * lever_sum;
        composite += arm + symmetric_eigenvalues(b.inertia.matrix())[2].abs();
        if too_large(arm) {
            v.err(
                ModelError::new(
                    ErrorKind::Range,
                    format!(
                        "{label}: mass {} kg with lever arms of up to {} m gives m·r² = {} kg m², above 1e150",
                        fmt_num(b.mass),
                        fmt_num(lever_sum),
                        fmt_num(arm)
                    ),
                )
                .key(format!("bodies[{i}].mass"))
                .span(&at)
                .hint(HINT),
            );
            return total_mass;
        }
    }
    if too_large(composite) {
        v.err(
            ModelError::new(ErrorKind::Range, format!("the inertia of all bodies about a joint reaches {} kg m², above 1e150", fmt_num(composite)))
                .key("bodies")
                .hint(HINT),
        );
    }
    total_mass
}

/// Principal moments of a positive-definite inertia inside the window (the
/// positive-definite rule itself is validate.rs's).
fn check_inertia_range(v: &mut Validator, spec: &ModelSpec, b: &Body, i: usize, label: &str) {
    let e = symmetric_eigenvalues(b.inertia.matrix());
    // Not positive definite (or NaN): the positive-definite rule reports it.
    if e[0].is_nan() || e[0] <= 0.0 {
        return;
    }
    let (key, at) = match spec.bodies.get(i).map(|s| &s.inertia) {
        Some(Field::Given(_, s)) => (format!("bodies[{i}].inertia"), s.clone()),
        _ => (format!("bodies[{i}].shape"), spec.bodies.get(i).and_then(|s| s.shape.span())),
    };
    if too_large(e[2]) {
        out_of_range(v, format!("{label}: the largest principal moment of inertia"), e[2], key, &at);
    } else if e[0] < SMALLEST {
        out_of_range(v, format!("{label}: the smallest principal moment of inertia"), e[0], key, &at);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn norms_do_not_overflow_or_underflow() {
        assert_eq!(norm(&[1e200, 0.0, 0.0]), 1e200);
        assert_eq!(norm(&[1e-200, 0.0, 0.0]), 1e-200);
        assert!((norm(&[3e300, 4e300]) / 5e300 - 1.0).abs() < 1e-15);
        assert_eq!(norm(&[0.0, 0.0]), 0.0);
    }
}
