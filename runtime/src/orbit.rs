//! Two-body orbits about a central body at the inertial origin (Vallado,
//! *Fundamentals of Astrodynamics*, §2.5-2.6): classical elements to and from
//! position and velocity, and the local-vertical/local-horizontal (LVLH) frame.
//!
//! - [`elements_to_rv`] / [`rv_to_elements`]: semi-major axis `a`, eccentricity
//!   `e` (elliptic, `0 <= e < 1`), inclination `i`, right ascension of the
//!   ascending node `raan`, argument of perigee `argp`, true anomaly `nu`, all
//!   angles in radians, about the inertial z axis (the equator is the x-y plane).
//!   Where an angle is undefined, [`rv_to_elements`] sets it to zero and folds
//!   the motion into the angles that remain: circular orbits (`e` below
//!   [`SMALL`]) have `argp = 0` and `nu` measured from the ascending node (the
//!   argument of latitude); equatorial orbits have `raan = 0` and `argp`
//!   measured from the x axis (the longitude of perigee); circular equatorial
//!   orbits have `nu` measured from the x axis (the true longitude). So
//!   [`elements_to_rv`] of the result always gives back `r` and `v`.
//! - [`lvlh_frame`]: `R_{I,LVLH}` with `z` towards the centre (nadir), `y`
//!   against the orbit normal `r x v`, `x = y x z` (along the velocity on a
//!   circular orbit). An Earth-pointing body has identity attitude relative to
//!   it; [`lvlh_angular_velocity`] is its rate, `[0, -|r x v|/|r|^2, 0]` in LVLH axes.
//! - [`attitude_relative_to_lvlh`]: 3-2-1 angles of a body relative to LVLH.
//!
//! Plain arrays, `no_std` (trigonometry through `libm`).

use crate::rotation::{Euler321, Mat3, Vec3, cross, dcm_to_euler321, dot, mat3_mul, mat3_transpose, norm3};
use libm::{acos, atan2, cos, sin, sqrt};

/// Eccentricities and sines of the inclination below this count as zero
/// (circular, equatorial) in [`rv_to_elements`].
pub const SMALL: f64 = 1e-11;

/// Classical orbital elements (angles in radians).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Elements {
    /// Semi-major axis (m), `> 0` for an ellipse.
    pub a: f64,
    /// Eccentricity, `0 <= e < 1`.
    pub e: f64,
    /// Inclination of the orbit plane to the x-y plane, `[0, π]`.
    pub i: f64,
    /// Right ascension of the ascending node, from the x axis about z.
    pub raan: f64,
    /// Argument of perigee, from the ascending node in the orbit plane.
    pub argp: f64,
    /// True anomaly, from perigee in the orbit plane.
    pub nu: f64,
}

/// Position and velocity in the inertial frame for elements `el` about a
/// central body of gravitational parameter `mu` (m^3/s^2); Vallado alg. 10.
pub fn elements_to_rv(mu: f64, el: &Elements) -> (Vec3, Vec3) {
    let p = el.a * (1.0 - el.e * el.e);
    let (sn, cn) = (sin(el.nu), cos(el.nu));
    let r = p / (1.0 + el.e * cn);
    let k = sqrt(mu / p);
    // Perifocal frame: x towards perigee, z along the orbit normal.
    let r_pf = [r * cn, r * sn, 0.0];
    let v_pf = [-k * sn, k * (el.e + cn), 0.0];
    let q = perifocal_to_inertial(el.raan, el.i, el.argp);
    (crate::rotation::mat3_vec(&q, &r_pf), crate::rotation::mat3_vec(&q, &v_pf))
}

/// `R_{I,PQW} = Rz(raan) Rx(i) Rz(argp)`.
fn perifocal_to_inertial(raan: f64, i: f64, argp: f64) -> Mat3 {
    let rz = |a: f64| [[cos(a), -sin(a), 0.0], [sin(a), cos(a), 0.0], [0.0, 0.0, 1.0]];
    let rx = [[1.0, 0.0, 0.0], [0.0, cos(i), -sin(i)], [0.0, sin(i), cos(i)]];
    mat3_mul(&mat3_mul(&rz(raan), &rx), &rz(argp))
}

/// Classical elements of the orbit through `r`, `v` (inertial frame) about a
/// central body of gravitational parameter `mu`; Vallado alg. 9, with the
/// conventions of the module docs for undefined angles. Meaningful for
/// elliptic orbits (negative energy); angles in `[0, 2π)` except `i`.
pub fn rv_to_elements(mu: f64, r: &Vec3, v: &Vec3) -> Elements {
    let rn = norm3(r);
    let h = cross(r, v);
    let hn = norm3(&h);
    let energy = 0.5 * dot(v, v) - mu / rn;
    let a = -mu / (2.0 * energy);
    // e = ((v^2 - mu/r) r - (r.v) v) / mu
    let rv = dot(r, v);
    let c = dot(v, v) - mu / rn;
    let e_vec = [0, 1, 2].map(|k| (c * r[k] - rv * v[k]) / mu);
    let e = norm3(&e_vec);
    let i = acos((h[2] / hn).clamp(-1.0, 1.0));
    let node = [-h[1], h[0], 0.0]; // z x h
    let nn = norm3(&node);
    let equatorial = nn <= SMALL * hn;
    let circular = e <= SMALL;
    let raan = if equatorial { 0.0 } else { wrap(atan2(node[1], node[0])) };
    // Unit vectors in the orbit plane: towards the node (or x), and 90° ahead of it.
    let hh = h.map(|x| x / hn);
    let n_hat = if equatorial { [1.0, 0.0, 0.0] } else { node.map(|x| x / nn) };
    let m_hat = cross(&hh, &n_hat);
    let angle_from_node = |w: &Vec3| wrap(atan2(dot(w, &m_hat), dot(w, &n_hat)));
    let (argp, nu) = if circular {
        (0.0, angle_from_node(r))
    } else {
        let argp = angle_from_node(&e_vec);
        (argp, wrap(angle_from_node(r) - argp))
    };
    Elements { a, e, i, raan, argp, nu }
}

/// `x` in `[0, 2π)`.
fn wrap(x: f64) -> f64 {
    let two_pi = 2.0 * core::f64::consts::PI;
    let y = x % two_pi;
    if y < 0.0 { y + two_pi } else { y }
}

/// `R_{I,LVLH}` (columns: the LVLH axes in inertial coordinates): `z = -r/|r|`
/// (nadir), `y = -(r x v)/|r x v|`, `x = y x z`.
pub fn lvlh_frame(r: &Vec3, v: &Vec3) -> Mat3 {
    let rn = norm3(r);
    let h = cross(r, v);
    let hn = norm3(&h);
    let z = r.map(|x| -x / rn);
    let y = h.map(|x| -x / hn);
    let x = cross(&y, &z);
    [[x[0], y[0], z[0]], [x[1], y[1], z[1]], [x[2], y[2], z[2]]]
}

/// Angular velocity of the LVLH frame relative to the inertial frame, in
/// LVLH axes, for Keplerian motion: `[0, -|r x v|/|r|^2, 0]` (the orbit
/// plane is fixed; the perturbed plane's slow turn is not included).
pub fn lvlh_angular_velocity(r: &Vec3, v: &Vec3) -> Vec3 {
    let h = cross(r, v);
    [0.0, -norm3(&h) / dot(r, r), 0.0]
}

/// 3-2-1 angles (yaw, pitch, roll) of a body of attitude `R_{I,B}` relative to
/// the LVLH frame of `r`, `v`: those of `R_{LVLH,B} = R_{I,LVLH}^T R_{I,B}`.
pub fn attitude_relative_to_lvlh(r: &Vec3, v: &Vec3, r_ib: &Mat3) -> Euler321 {
    let r_lb = mat3_mul(&mat3_transpose(&lvlh_frame(r, v)), r_ib);
    dcm_to_euler321(&r_lb)
}

/// Orbital period `2π sqrt(a^3/mu)` (s).
pub fn period(mu: f64, a: f64) -> f64 {
    2.0 * core::f64::consts::PI * sqrt(a * a * a / mu)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rotation::{IDENTITY3, mat3_vec};

    const MU: f64 = 3.986004418e14;

    fn close(a: &[f64], b: &[f64], tol: f64) -> bool {
        a.iter().zip(b).all(|(x, y)| (x - y).abs() <= tol * (1.0 + y.abs()))
    }

    #[test]
    fn vallado_example_2_6_elements_to_rv() {
        // Vallado ex. 2-6: p = 11067.790 km, e = 0.83285, i = 87.87°, Ω = 227.89°,
        // ω = 53.38°, ν = 92.335° -> r = (6525.344, 6861.535, 6449.125) km,
        // v = (4.902276, 5.533124, -1.975709) km/s.
        let d = core::f64::consts::PI / 180.0;
        let e = 0.83285;
        let el = Elements { a: 11067.790e3 / (1.0 - e * e), e, i: 87.87 * d, raan: 227.89 * d, argp: 53.38 * d, nu: 92.335 * d };
        let (r, v) = elements_to_rv(3.986004418e14, &el);
        assert!(close(&r, &[6525.344e3, 6861.535e3, 6449.125e3], 1e-5), "{r:?}");
        assert!(close(&v, &[4902.276, 5533.124, -1975.709], 1e-5), "{v:?}");
    }

    #[test]
    fn round_trips_of_generic_orbits() {
        let cases = [
            Elements { a: 7.0e6, e: 0.01, i: 0.9, raan: 1.2, argp: 2.5, nu: 4.0 },
            Elements { a: 2.6e7, e: 0.7, i: 1.1, raan: 5.0, argp: 4.7, nu: 0.3 },
            Elements { a: 4.2e7, e: 0.2, i: 3.0, raan: 0.1, argp: 0.2, nu: 6.0 },
        ];
        for el in cases {
            let (r, v) = elements_to_rv(MU, &el);
            let back = rv_to_elements(MU, &r, &v);
            let got = [back.a / el.a, back.e, back.i, back.raan, back.argp, back.nu];
            let want = [1.0, el.e, el.i, el.raan, el.argp, el.nu];
            assert!(close(&got, &want, 1e-9), "{el:?} -> {back:?}");
        }
    }

    #[test]
    fn circular_and_equatorial_orbits_round_trip_through_r_and_v() {
        let cases = [
            Elements { a: 7.0e6, e: 0.0, i: 0.9, raan: 1.2, argp: 0.0, nu: 2.0 },
            Elements { a: 7.0e6, e: 0.1, i: 0.0, raan: 0.0, argp: 1.0, nu: 2.0 },
            Elements { a: 7.0e6, e: 0.0, i: 0.0, raan: 0.0, argp: 0.0, nu: 2.0 },
            Elements { a: 7.0e6, e: 0.0, i: core::f64::consts::PI, raan: 0.0, argp: 0.0, nu: 2.0 },
        ];
        for el in cases {
            let (r, v) = elements_to_rv(MU, &el);
            let back = rv_to_elements(MU, &r, &v);
            assert!(back.e < 1e-9 || (back.e - el.e).abs() < 1e-12, "{back:?}");
            let (r2, v2) = elements_to_rv(MU, &back);
            assert!(close(&r2, &r, 1e-12) && close(&v2, &v, 1e-12), "{el:?} -> {back:?}");
        }
        // A circular inclined orbit: nu is the argument of latitude, from the node.
        let el = Elements { a: 7.0e6, e: 0.0, i: 0.5, raan: 0.3, argp: 1.0, nu: 0.5 };
        let (r, v) = elements_to_rv(MU, &el);
        let back = rv_to_elements(MU, &r, &v);
        assert!(back.argp == 0.0 && (back.nu - 1.5).abs() < 1e-12 && (back.raan - 0.3).abs() < 1e-12, "{back:?}");
    }

    #[test]
    fn circular_speed_and_period() {
        let el = Elements { a: 7.0e6, ..Elements::default() };
        let (r, v) = elements_to_rv(MU, &el);
        assert_eq!(r, [7.0e6, 0.0, 0.0]);
        assert!((norm3(&v) - sqrt(MU / 7.0e6)).abs() < 1e-9);
        let t = period(MU, 7.0e6);
        assert!((t - 5828.5).abs() < 1.0, "{t}");
    }

    #[test]
    fn lvlh_of_a_circular_equatorial_orbit() {
        let r = [7.0e6, 0.0, 0.0];
        let v = [0.0, 7546.0, 0.0];
        let f = lvlh_frame(&r, &v);
        // x along v, y = -z_I (against the orbit normal), z towards the centre.
        let want = [[0.0, 0.0, -1.0], [1.0, 0.0, 0.0], [0.0, -1.0, 0.0]];
        assert!(close(&f.concat(), &want.concat(), 1e-15), "{f:?}");
        // A proper rotation.
        let ft = mat3_mul(&mat3_transpose(&f), &f);
        assert!(close(&ft.concat(), &IDENTITY3.concat(), 1e-15));
        let w = lvlh_angular_velocity(&r, &v);
        assert!((w[1] + 7546.0 / 7.0e6).abs() < 1e-15 && w[0] == 0.0 && w[2] == 0.0);
        // The LVLH rate turns z (nadir) as -r/|r| turns: d/dt(-r/|r|) = -v/|r| here.
        let w_i = mat3_vec(&f, &w);
        let z = [f[0][2], f[1][2], f[2][2]];
        let zdot = cross(&w_i, &z);
        assert!(close(&zdot, &v.map(|x| -x / 7.0e6), 1e-15), "{zdot:?}");
    }

    #[test]
    fn attitude_relative_to_lvlh_is_zero_when_earth_pointing() {
        let el = Elements { a: 7.0e6, e: 0.05, i: 0.7, raan: 0.4, argp: 0.3, nu: 1.9 };
        let (r, v) = elements_to_rv(MU, &el);
        let f = lvlh_frame(&r, &v);
        let e = attitude_relative_to_lvlh(&r, &v, &f);
        assert!(e.yaw.abs() < 1e-12 && e.pitch.abs() < 1e-12 && e.roll.abs() < 1e-12, "{e:?}");
        // Pitched by 0.2 rad about LVLH y.
        let ry = crate::rotation::rot_y(0.2);
        let e = attitude_relative_to_lvlh(&r, &v, &mat3_mul(&f, &ry));
        assert!((e.pitch - 0.2).abs() < 1e-12 && e.yaw.abs() < 1e-12 && e.roll.abs() < 1e-12, "{e:?}");
    }
}
