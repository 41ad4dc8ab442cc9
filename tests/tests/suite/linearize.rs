//! The symbolic linearization against central finite differences of the
//! independent numeric forward dynamics, in the documented tangent form.

use eomgen::derive::derive;
use eomgen::derive::linearize::{Jacobians, tangent_form};
use eomgen::model::{JointKind, Model};
use eomgen::symbolic::{Env, Tape};
use eomgen_tests::dynamics::forward_dynamics;
use eomgen_tests::joints::layout;
use eomgen_tests::random::{random_inputs, random_model, random_state, rng};
use nalgebra::{Quaternion, UnitQuaternion, Vector3};

/// The quaternion slots of `model` as (q offset, v offset of omega), from the
/// reference's own coordinate layout (not eomgen's `joint_slots`).
fn quaternion_slots(model: &Model) -> Vec<(usize, usize)> {
    let l = layout(model);
    let mut slots = Vec::new();
    for (j, joint) in model.joints.iter().enumerate() {
        match joint.kind {
            JointKind::Spherical => slots.push((l.q_offset[j], l.v_offset[j])),
            JointKind::Free => slots.push((l.q_offset[j] + 3, l.v_offset[j] + 3)),
            _ => {}
        }
    }
    slots
}

/// The chart of the documented tangent form, written independently of
/// eomgen's `retract`: plain coordinates move by `dq~`, a quaternion (stored
/// `[x, y, z, w]`) becomes `q0 * exp(dtheta / 2)` (body-frame rotation
/// vector `dtheta`), by nalgebra's `UnitQuaternion::from_scaled_axis`.
fn retract(model: &Model, q: &[f64], dq: &[f64]) -> Vec<f64> {
    let l = layout(model);
    let mut out = q.to_vec();
    let quats = quaternion_slots(model);
    for (j, joint) in model.joints.iter().enumerate() {
        let (q0, v0) = (l.q_offset[j], l.v_offset[j]);
        match joint.kind {
            JointKind::Revolute | JointKind::Prismatic => out[q0] += dq[v0],
            JointKind::Free => (0..3).for_each(|k| out[q0 + k] += dq[v0 + k]),
            JointKind::Spherical | JointKind::Fixed => {}
        }
    }
    for (qa, va) in quats {
        let p = UnitQuaternion::from_quaternion(Quaternion::new(q[qa + 3], q[qa], q[qa + 1], q[qa + 2]));
        let d = UnitQuaternion::from_scaled_axis(Vector3::new(dq[va], dq[va + 1], dq[va + 2]));
        let r = (p * d).into_inner();
        out[qa..qa + 4].copy_from_slice(&[r.i, r.j, r.k, r.w]);
    }
    out
}

/// `d dq~/dt` for the tangent chart at `dq~ = 0`, to first order in the
/// perturbation: `v` for plain coordinates, `omega + 1/2 dtheta x omega` for
/// quaternion errors (the second-order term cancels in central differences).
fn tangent_rate(model: &Model, dq: &[f64], v: &[f64]) -> Vec<f64> {
    let mut out = v.to_vec();
    for (_, at) in quaternion_slots(model) {
        let (t, w) = ([dq[at], dq[at + 1], dq[at + 2]], [v[at], v[at + 1], v[at + 2]]);
        let c = [t[1] * w[2] - t[2] * w[1], t[2] * w[0] - t[0] * w[2], t[0] * w[1] - t[1] * w[0]];
        for k in 0..3 {
            out[at + k] += 0.5 * c[k];
        }
    }
    out
}

#[test]
fn linearization_matches_finite_differences() {
    for seed in 0..25 {
        let model = random_model(seed);
        let (nq, nv, nu) = (model.nq(), model.nv(), model.nu());
        let mut d = derive(&model);
        let fd = d.forward_dynamics.clone();
        let jac = Jacobians::new(&mut d.ctx, &fd, nq, nv, nu);
        let tape = Tape::new(&d.ctx, &jac.flat());
        let mut r = rng(seed + 1000);
        for _ in 0..5 {
            let (q, v) = random_state(&model, &mut r);
            let u = random_inputs(&model, &mut r);
            let (q, v, u) = (q.as_slice().to_vec(), v.as_slice().to_vec(), u.as_slice().to_vec());
            let values = tape.eval(&Env { q: &q, v: &v, u: &u, ..Default::default() });
            let lin = tangent_form(&model, &q, &v, &values);
            let f = |x: &[f64], u: &[f64]| -> Vec<f64> {
                let qx = retract(&model, &q, &x[..nv]);
                let vx = &x[nv..];
                let mut out = tangent_rate(&model, &x[..nv], vx);
                out.extend(forward_dynamics(&model, &qx, vx, u).iter());
                out
            };
            let h = 1e-6;
            let x0 = vec![0.0; nv].into_iter().chain(v.iter().copied()).collect::<Vec<f64>>();
            for c in 0..2 * nv {
                let (mut xp, mut xm) = (x0.clone(), x0.clone());
                xp[c] += h;
                xm[c] -= h;
                let (fp, fm) = (f(&xp, &u), f(&xm, &u));
                for r in 0..2 * nv {
                    let numeric = (fp[r] - fm[r]) / (2.0 * h);
                    let sym = lin.a[r][c];
                    assert!(
                        (numeric - sym).abs() <= 1e-6 * (1.0 + numeric.abs().max(sym.abs())),
                        "seed {seed}: A[{r}][{c}] = {sym}, finite difference {numeric}"
                    );
                }
            }
            for c in 0..nu {
                let (mut up, mut um) = (u.clone(), u.clone());
                up[c] += h;
                um[c] -= h;
                let (fp, fm) = (f(&x0, &up), f(&x0, &um));
                for r in 0..2 * nv {
                    let numeric = (fp[r] - fm[r]) / (2.0 * h);
                    assert!(
                        (numeric - lin.b[r][c]).abs() <= 1e-6 * (1.0 + numeric.abs()),
                        "seed {seed}: B[{r}][{c}] = {}, finite difference {numeric}",
                        lin.b[r][c]
                    );
                }
            }
        }
    }
}

// ---- The generated derivatives (crate `eomgen-models`, derivatives opted in by models/build.rs) ----

mod generated {
    use super::{retract, tangent_rate};
    use eomgen::derive::linearize::{Jacobians, tangent_form};
    use eomgen::derive::{DeriveOptions, derive_with};
    use eomgen::model::{JointKind, Model, Parent};
    use eomgen::symbolic::{Env, Tape};
    use eomgen_runtime::{Dynamics, DynamicsDerivatives};
    use rand::rngs::StdRng;
    use rand::{Rng, SeedableRng};

    fn model_file(name: &str) -> Model {
        let path = format!("{}/../models/{name}.toml", env!("CARGO_MANIFEST_DIR"));
        eomgen::model::load_file(&path).unwrap_or_else(|e| panic!("{e}"))
    }

    /// Angles and positions in [-2, 2], unit quaternions, rates in [-3, 3], inputs in [-5, 5].
    fn random_state(rng: &mut StdRng, model: &Model, quats: &[usize]) -> (Vec<f64>, Vec<f64>, Vec<f64>) {
        let mut q: Vec<f64> = (0..model.nq()).map(|_| rng.random_range(-2.0..2.0)).collect();
        for &k in quats {
            let n = q[k..k + 4].iter().map(|x| x * x).sum::<f64>().sqrt();
            q[k..k + 4].iter_mut().for_each(|x| *x /= n);
        }
        let v = (0..model.nv()).map(|_| rng.random_range(-3.0..3.0)).collect();
        let u = (0..model.nu()).map(|_| rng.random_range(-5.0..5.0)).collect();
        (q, v, u)
    }

    /// A state in low Earth orbit: every free joint on the world at a random
    /// point 400 to 500 km above the Earth's radius, rates in [-1e-3, 1e-3]
    /// and inputs in [-1e-6, 1e-6], so that the central gravity's gradient,
    /// J2 and the gravity-gradient torques (about 1e-6 s^-2) are as large as
    /// the inertial terms in the derivatives, not hidden behind them.
    fn orbit_state(rng: &mut StdRng, model: &Model, quats: &[usize]) -> (Vec<f64>, Vec<f64>, Vec<f64>) {
        let (mut q, v, u) = random_state(rng, model, quats);
        let l = eomgen_tests::joints::layout(model);
        for (j, joint) in model.joints.iter().enumerate() {
            if joint.kind == JointKind::Free && joint.parent == Parent::World {
                let d: [f64; 3] = std::array::from_fn(|_| rng.random_range(-1.0..1.0));
                let r = 6378137.0 + rng.random_range(400e3..500e3);
                let n = d.iter().map(|x| x * x).sum::<f64>().sqrt();
                (0..3).for_each(|k| q[l.q_offset[j] + k] = r * d[k] / n);
            }
        }
        let v = v.iter().map(|x: &f64| x * 1e-3 / 3.0).collect();
        let u = u.iter().map(|x: &f64| x * 1e-6 / 5.0).collect();
        (q, v, u)
    }

    fn close(what: &str, got: f64, want: f64, tol: f64) {
        assert!((got - want).abs() <= tol * (1.0 + got.abs().max(want.abs())), "{what}: {got}, expected {want}");
    }

    /// Entries agree to `tol` relative to `1 + ` the larger magnitude.
    fn close_entries(what: &str, got: &[Vec<f64>], want: &[Vec<f64>], tol: f64) {
        for (r, (g, w)) in got.iter().zip(want).enumerate() {
            for (c, (g, w)) in g.iter().zip(w).enumerate() {
                close(&format!("{what}[{r}][{c}]"), *g, *w, tol);
            }
        }
    }

    /// Entries agree to `tol` relative to the smaller of their row's and
    /// their column's largest entry (both sides), plus 1e-13 absolute for
    /// rounding (1e-7 of a gravity-gradient term): a derivative is checked
    /// on the scale of its own output and direction, so that small ones,
    /// such as those of the gravity gradient in orbit (1e-6 s^-2), are not
    /// hidden behind a damper's in the same row or an inertial term's in
    /// the same column.
    fn close_scaled(what: &str, got: &[Vec<f64>], want: &[Vec<f64>], tol: f64) {
        use eomgen_tests::compare::max_abs;
        assert_eq!(got.len(), want.len(), "{what}: rows");
        let columns = got.first().map_or(0, Vec::len);
        let column = |m: &[Vec<f64>], c: usize| m.iter().map(|r| r[c]).collect::<Vec<f64>>();
        let col_scale: Vec<f64> =
            (0..columns).map(|c| max_abs(&column(got, c)).max(max_abs(&column(want, c)))).collect();
        for (r, (g, w)) in got.iter().zip(want).enumerate() {
            assert_eq!((g.len(), w.len()), (columns, columns), "{what}: columns of row {r}");
            let row_scale = max_abs(g).max(max_abs(w));
            for (c, (x, y)) in g.iter().zip(w).enumerate() {
                let scale = row_scale.min(col_scale[c]);
                assert!(
                    (x - y).abs() <= tol * scale + 1e-13,
                    "{what}[{r}][{c}]: {x}, expected {y} (scale {scale:e})"
                );
            }
        }
    }

    /// [`close_scaled`] for `d dq~' / d q~` and `d vdot / d q~` (columns
    /// `0..n`) and the same of `v` (the rest) apart, when `got` has `2n`
    /// columns for `n` rows or more (`A`), else the whole.
    fn close_blocks(what: &str, got: &[Vec<f64>], want: &[Vec<f64>], tol: f64) {
        let n = got.first().map_or(0, Vec::len) / 2;
        if n == 0 || got.len() != 2 * n {
            return close_scaled(what, got, want, tol);
        }
        let block = |m: &[Vec<f64>], k: usize| m.iter().map(|r| r[k * n..(k + 1) * n].to_vec()).collect::<Vec<_>>();
        close_scaled(&format!("{what} (q~ columns)"), &block(got, 0), &block(want, 0), tol);
        close_scaled(&format!("{what} (v columns)"), &block(got, 1), &block(want, 1), tol);
    }

    /// A state `(q, v, u)` of a model with quaternions at the given `q` offsets.
    type StateFn = fn(&mut StdRng, &Model, &[usize]) -> (Vec<f64>, Vec<f64>, Vec<f64>);

    /// A comparison of two matrices (rows) to a tolerance, panicking with the name.
    type CompareFn = fn(&str, &[Vec<f64>], &[Vec<f64>], f64);

    /// How a model is probed: its states, the central-difference step of each
    /// tangent coordinate, and the comparison of matrices.
    struct Probe {
        state: StateFn,
        /// Step of tangent position coordinate `c` at the state's `q`.
        step: fn(&Model, &[f64], usize) -> f64,
        /// Step of the rates and inputs.
        rate_step: f64,
        /// Size of the accelerations at which inverse dynamics is differentiated.
        acceleration: f64,
        compare: CompareFn,
        /// The comparison with the interpreter's Jacobians.
        compare_interpreter: CompareFn,
    }

    /// The whole matrices agree to `tol` relative to their largest entry (at least 1).
    fn close_matrices(what: &str, got: &[Vec<f64>], want: &[Vec<f64>], tol: f64) {
        let flat = |m: &[Vec<f64>]| m.iter().flatten().copied().collect::<Vec<f64>>();
        eomgen_tests::compare::assert_close(what, &flat(got), &flat(want), tol);
    }

    /// Random states, steps 1e-6, entries to 1e-6 relative to `1 + |x|`
    /// (the interpreter's Jacobians: matrices to 1e-10 of their largest entry).
    const GROUND: Probe = Probe {
        state: random_state,
        step: |_, _, _| 1e-6,
        rate_step: 1e-6,
        acceleration: 3.0,
        compare: close_entries,
        compare_interpreter: close_matrices,
    };

    /// Orbit states; steps 1e-6 relative for the free joints' positions
    /// (6.8e6 m), 1e-2 for the other coordinates, rates and inputs (a
    /// smaller step would lose derivatives of 1e-6 in the rounding of the
    /// base's 8.7 m/s^2; vdot is quadratic in v and linear in u); entries
    /// to 1e-6 of their row's and column's scale (the interpreter's
    /// Jacobians: to 1e-10).
    const ORBIT: Probe = Probe {
        state: orbit_state,
        step: |model, q, c| {
            let l = eomgen_tests::joints::layout(model);
            let position = model.joints.iter().enumerate().find_map(|(j, joint)| {
                (joint.kind == JointKind::Free && (l.v_offset[j]..l.v_offset[j] + 3).contains(&c))
                    .then(|| q[l.q_offset[j] + c - l.v_offset[j]])
            });
            position.map_or(1e-2, |x| 1e-6 * x.abs().max(1.0))
        },
        rate_step: 1e-2,
        acceleration: 1e-3,
        compare: close_blocks,
        compare_interpreter: close_blocks,
    };

    /// The fourth-order central difference
    /// `(8 (f(h) - f(-h)) - (f(2h) - f(-2h))) / 12h` of `f(c, h)` (`f` at
    /// `x + h e_c`) for each column `c`, returned as rows.
    fn central_differences(n: usize, steps: &[f64], f: &dyn Fn(usize, f64) -> Vec<f64>) -> Vec<Vec<f64>> {
        let cols: Vec<Vec<f64>> = (0..n)
            .map(|c| {
                let h = steps[c];
                let (f1, f_1, f2, f_2) = (f(c, h), f(c, -h), f(c, 2.0 * h), f(c, -2.0 * h));
                (0..f1.len()).map(|r| (8.0 * (f1[r] - f_1[r]) - (f2[r] - f_2[r])) / (12.0 * h)).collect()
            })
            .collect();
        let rows = cols.first().map_or(0, Vec::len);
        (0..rows).map(|r| cols.iter().map(|col| col[r]).collect()).collect()
    }

    /// `A`, `B` (row-major, as `Vec` rows) of the generated `linearize` and the
    /// generated derivatives, checked at the probe's states: against central
    /// differences of the generated `forward_dynamics` and `inverse_dynamics`
    /// on the manifold (quaternions by `q0 ⊗ exp(dθ/2)`), and against the
    /// interpreter's Jacobians of the whole unrolled `vdot` (`Jacobians`,
    /// `tangent_form`), a different derivation of the same quantities.
    #[allow(clippy::type_complexity)]
    fn check<M, const NQ: usize, const NV: usize, const NU: usize>(
        name: &str,
        probe: &Probe,
        compiled: &M,
        linearize: &dyn Fn(&[f64; NQ], &[f64; NV], &[f64; NU]) -> (Vec<Vec<f64>>, Vec<Vec<f64>>),
        inverse: &dyn Fn(&[f64; NQ], &[f64; NV], &[f64; NV]) -> [f64; NV],
    ) where
        M: Dynamics<NQ, NV, NU> + DynamicsDerivatives<NQ, NV, NU>,
    {
        let model = model_file(name);
        let mut d = derive_with(&model, &DeriveOptions::default());
        let fd = d.forward_dynamics.clone();
        let jac = Jacobians::new(&mut d.ctx, &fd, NQ, NV, NU);
        let tape = Tape::new(&d.ctx, &jac.flat());
        let p: Vec<f64> = d.params.iter().map(|p| p.value).collect();
        let mut rng = StdRng::seed_from_u64(0xd0d0 ^ name.len() as u64);
        for _ in 0..3 {
            let (q, v, u) = (probe.state)(&mut rng, &model, M::QUATERNIONS);
            let (qa, va, ua): ([f64; NQ], [f64; NV], [f64; NU]) =
                (q.clone().try_into().unwrap(), v.clone().try_into().unwrap(), u.clone().try_into().unwrap());
            let (a, b) = linearize(&qa, &va, &ua);
            let (dq, dv, du) = compiled.forward_dynamics_derivatives(&qa, &va, &ua);
            for r in 0..NV {
                for c in 0..NV {
                    assert_eq!(a[NV + r][c], dq[r][c], "{name}: A and d vdot / d q~ differ");
                    assert_eq!(a[NV + r][NV + c], dv[r][c], "{name}: A and d vdot / d v differ");
                }
                for c in 0..NU {
                    assert_eq!(b[NV + r][c], du[r][c], "{name}: B and d vdot / d u differ");
                }
            }
            // The interpreter's Jacobians of the unrolled forward dynamics.
            let values = tape.eval(&Env { q: &q, v: &v, u: &u, p: &p, ..Default::default() });
            let lin = tangent_form(&model, &q, &v, &values);
            (probe.compare_interpreter)(&format!("{name} A vs interpreter"), &a, &lin.a, 1e-10);
            (probe.compare_interpreter)(&format!("{name} B vs interpreter"), &b, &lin.b, 1e-10);
            // Central differences of the generated forward dynamics on the manifold.
            let steps: Vec<f64> =
                (0..NV).map(|c| (probe.step)(&model, &q, c)).chain((0..NV).map(|_| probe.rate_step)).collect();
            let f = |x: &[f64], u: &[f64; NU]| -> Vec<f64> {
                let qx: [f64; NQ] = retract(&model, &q, &x[..NV]).try_into().unwrap();
                let vx: [f64; NV] = x[NV..].try_into().unwrap();
                let mut out = tangent_rate(&model, &x[..NV], &vx);
                out.extend(compiled.forward_dynamics(&qx, &vx, u));
                out
            };
            let x0: Vec<f64> = vec![0.0; NV].into_iter().chain(v.iter().copied()).collect();
            let numeric_a = central_differences(2 * NV, &steps, &|c, h| {
                let mut x = x0.clone();
                x[c] += h;
                f(&x, &ua)
            });
            (probe.compare)(&format!("{name} A vs central differences"), &a, &numeric_a, 1e-6);
            if NU > 0 {
                let numeric_b = central_differences(NU, &vec![probe.rate_step; NU], &|c, h| {
                    let mut u = ua;
                    u[c] += h;
                    f(&x0, &u)
                });
                (probe.compare)(&format!("{name} B vs central differences"), &b, &numeric_b, 1e-6);
            }
            // Inverse dynamics at a random acceleration.
            let acc: [f64; NV] = std::array::from_fn(|_| rng.random_range(-1.0..1.0) * probe.acceleration);
            let (did_dq, did_dv) = compiled.inverse_dynamics_derivatives(&qa, &va, &acc);
            let numeric_dq = central_differences(NV, &steps[..NV], &|c, h| {
                let mut e = vec![0.0; NV];
                e[c] = h;
                inverse(&retract(&model, &q, &e).try_into().unwrap(), &va, &acc).to_vec()
            });
            let numeric_dv = central_differences(NV, &steps[NV..], &|c, h| {
                let mut vx = va;
                vx[c] += h;
                inverse(&qa, &vx, &acc).to_vec()
            });
            (probe.compare)(&format!("{name} dID/dq~"), &rows(did_dq), &numeric_dq, 1e-6);
            (probe.compare)(&format!("{name} dID/dv"), &rows(did_dv), &numeric_dv, 1e-6);
        }
    }

    fn rows<const R: usize, const C: usize>(m: [[f64; C]; R]) -> Vec<Vec<f64>> {
        m.iter().map(|r| r.to_vec()).collect()
    }

    macro_rules! derivatives_of_bundled_models {
        ($($module:ident :: $ty:ident in $probe:ident),* $(,)?) => {
            $(
                #[test]
                fn $module() {
                    use eomgen_models::$module::$ty;
                    let m = $ty::new();
                    check::<$ty, { $ty::NQ }, { $ty::NV }, { $ty::NU }>(
                        stringify!($module),
                        &$probe,
                        &m,
                        &|q, v, u| {
                            let (a, b) = m.linearize(q, v, u);
                            (rows(a), rows(b))
                        },
                        &|q, v, a| m.inverse_dynamics(q, v, a),
                    );
                }
            )*

            #[test]
            fn every_bundled_model_is_checked() {
                crate::common::assert_covers_bundled_models(&[$(stringify!($module)),*]);
            }
        };
    }

    derivatives_of_bundled_models! {
        axisymmetric_top::AxisymmetricTop in GROUND,
        bus_wheel::BusWheel in GROUND,
        four_body::FourBody in GROUND,
        gantry_telescope::GantryTelescope in GROUND,
        gravity_gradient_boom::GravityGradientBoom in ORBIT,
        planar_2dof_manipulator::Planar2dofManipulator in GROUND,
        satellite_arm_wheel::SatelliteArmWheel in GROUND,
        satellite_three_link_arm::SatelliteThreeLinkArm in GROUND,
        satellite_three_link_arm_leo::SatelliteThreeLinkArmLeo in ORBIT,
        satellite_three_wheels::SatelliteThreeWheels in GROUND,
        solar_array_deployment::SolarArrayDeployment in GROUND,
        two_body_spherical::TwoBodySpherical in GROUND,
    }

    /// Upright equilibrium of the planar arm (`q = [pi/2, 0]`, gravity `-y`):
    /// `A = [0 1; M^-1 K 0]`, `B = [0; M^-1]` with `K = -d^2 V / d q^2`, from
    /// the link data of models/planar_2dof_manipulator.toml by hand.
    #[test]
    fn planar_manipulator_upright_closed_form() {
        use eomgen_models::planar_2dof_manipulator::Planar2dofManipulator;
        let (m1, m2, c1, c2, l1, g) = (2.0, 1.5, 0.5, 0.4, 1.0, 9.81);
        // Cylinders of radius 0.03 along x: I_zz = m (3 r^2 + L^2) / 12.
        let (i1, i2) = (m1 * (3.0 * 0.0009 + 1.0) / 12.0, m2 * (3.0 * 0.0009 + 0.64) / 12.0);
        let m11 = i1 + m1 * c1 * c1 + i2 + m2 * (l1 * l1 + c2 * c2 + 2.0 * l1 * c2);
        let m12 = i2 + m2 * (c2 * c2 + l1 * c2);
        let m22 = i2 + m2 * c2 * c2;
        let det = m11 * m22 - m12 * m12;
        let inv = [[m22 / det, -m12 / det], [-m12 / det, m11 / det]];
        let k = [[m1 * g * c1 + m2 * g * (l1 + c2), m2 * g * c2], [m2 * g * c2, m2 * g * c2]];
        let (a, b) = Planar2dofManipulator::new().linearize(&[std::f64::consts::FRAC_PI_2, 0.0], &[0.0; 2], &[0.0; 2]);
        for r in 0..2 {
            for c in 0..2 {
                let minv_k: f64 = (0..2).map(|j| inv[r][j] * k[j][c]).sum();
                close(&format!("A[{}][{c}]", 2 + r), a[2 + r][c], minv_k, 1e-12);
                close(&format!("A[{}][{}]", 2 + r, 2 + c), a[2 + r][2 + c], 0.0, 1e-12);
                close(&format!("A[{r}][{}]", 2 + c), a[r][2 + c], if r == c { 1.0 } else { 0.0 }, 1e-15);
                close(&format!("A[{r}][{c}]"), a[r][c], 0.0, 1e-15);
                close(&format!("B[{}][{c}]", 2 + r), b[2 + r][c], inv[r][c], 1e-12);
                close(&format!("B[{r}][{c}]"), b[r][c], 0.0, 1e-15);
            }
        }
    }

    /// A single free rigid body in steady spin about its symmetry axis (a
    /// relative equilibrium, any orientation): Euler's equations give
    /// `d omega' / d omega = I^-1 ([I omega]x - [omega]x I)`; the attitude
    /// error rows are `-1/2 [omega]x` and `1`; nothing depends on the pose.
    #[test]
    fn single_rigid_body_steady_spin_closed_form() {
        use eomgen_models::axisymmetric_top::AxisymmetricTop;
        let spin = 2.0;
        let inertia = [3.0, 3.0, 5.0];
        let s = std::f64::consts::FRAC_1_SQRT_2;
        let q = [0.1, -0.2, 0.3, 0.0, 0.0, s, s];
        let v = [0.1, -0.05, 0.02, 0.0, 0.0, spin];
        let (a, b) = AxisymmetricTop::new().linearize(&q, &v, &[]);
        assert!(b.iter().all(|r| r.is_empty()));
        let mut want = [[0.0; 12]; 12];
        for k in 0..3 {
            want[k][6 + k] = 1.0;
            want[3 + k][9 + k] = 1.0;
        }
        // -1/2 [omega]x with omega = (0, 0, spin)
        want[3][4] = 0.5 * spin;
        want[4][3] = -0.5 * spin;
        // I^-1 ([I omega]x - [omega]x I): (Izz - Ixx) spin / Ixx in the xy block
        let c = (inertia[2] - inertia[0]) * spin / inertia[0];
        want[9][10] = -c;
        want[10][9] = c;
        for r in 0..12 {
            for k in 0..12 {
                close(&format!("A[{r}][{k}]"), a[r][k], want[r][k], 1e-12);
            }
        }
    }
}
