//! Evaluating generated dynamics allocates nothing: a counting global
//! allocator around many calls of every generated function of several models,
//! in both emitter modes (no_std modules of this crate, std modules of
//! `eomgen-models`). Also: the two modes agree, and the no_std text calls libm.

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;
use std::hint::black_box;

use eomgen_runtime::Dynamics;
use eomgen_tests::compare::assert_close;

/// Counts allocations of the current thread (tests run on parallel threads).
struct Counting;

thread_local! {
    static ALLOCATIONS: Cell<u64> = const { Cell::new(0) };
}

fn count() {
    // `try_with`: the slot may be gone while the thread shuts down.
    let _ = ALLOCATIONS.try_with(|c| c.set(c.get() + 1));
}

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        count();
        unsafe { System.alloc(layout) }
    }
    unsafe fn alloc_zeroed(&self, layout: Layout) -> *mut u8 {
        count();
        unsafe { System.alloc_zeroed(layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        count();
        unsafe { System.realloc(ptr, layout, new_size) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

fn allocations() -> u64 {
    ALLOCATIONS.with(Cell::get)
}

/// A deterministic state: coordinates in [-1, 1], quaternions normalised.
fn state<const NQ: usize, const NV: usize, const NU: usize>(
    quaternions: &[usize],
    seed: u64,
) -> ([f64; NQ], [f64; NV], [f64; NU]) {
    let mut s = seed
        .wrapping_mul(6364136223846793005)
        .wrapping_add(1442695040888963407);
    let mut next = || {
        s = s
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        ((s >> 11) as f64 / (1u64 << 53) as f64) * 2.0 - 1.0
    };
    let mut q: [f64; NQ] = std::array::from_fn(|_| next());
    let v: [f64; NV] = std::array::from_fn(|_| next());
    let u: [f64; NU] = std::array::from_fn(|_| next());
    eomgen_runtime::normalize_quaternions(&mut q, quaternions);
    (q, v, u)
}

/// Every generated method, `calls` times each; returns the allocations made.
fn allocations_of<M, const NQ: usize, const NV: usize, const NU: usize>(
    model: &M,
    calls: usize,
) -> u64
where
    M: Dynamics<NQ, NV, NU>,
{
    let (q0, v0, u0) = state::<NQ, NV, NU>(M::QUATERNIONS, 7);
    let before = allocations();
    let mut acc = 0.0;
    for k in 0..calls {
        let mut q = q0;
        q[0] += 1e-3 * k as f64;
        let (q, v, u) = (black_box(q), black_box(v0), black_box(u0));
        acc += model.mass_matrix(&q)[0][0];
        acc += model.bias(&q, &v)[0];
        acc += model.generalized_forces(&q, &v, &u)[0];
        acc += model.forward_dynamics(&q, &v, &u)[0];
        acc += model.qdot(&q, &v)[0];
        acc += model.kinetic_energy(&q, &v) + model.potential_energy(&q);
        acc += model.linear_momentum(&q, &v)[0] + model.angular_momentum(&q, &v)[2];
        let (mut qs, mut vs) = (q, v);
        no_std_demo::rk4_step(model, &mut qs, &mut vs, &u, 1e-3);
        acc += qs[0] + vs[0];
    }
    let made = allocations() - before;
    assert!(black_box(acc).is_finite());
    made
}

const CALLS: usize = 2000;

#[test]
fn counting_allocator_sees_allocations() {
    let before = allocations();
    let v: Vec<f64> = black_box(vec![1.0; 16]);
    assert!(allocations() > before, "the counter must notice a Vec");
    drop(v);
}

#[test]
fn no_std_generated_dynamics_do_not_allocate() {
    use no_std_demo::*;
    assert_eq!(
        allocations_of(&satellite_three_wheels::SatelliteThreeWheels::new(), CALLS),
        0
    );
    assert_eq!(
        allocations_of(
            &satellite_three_link_arm::SatelliteThreeLinkArm::new(),
            CALLS
        ),
        0
    );
    assert_eq!(
        allocations_of(
            &planar_2dof_manipulator::Planar2dofManipulator::new(),
            CALLS
        ),
        0
    );
    assert_eq!(
        allocations_of(&two_body_spherical::TwoBodySpherical::new(), CALLS),
        0
    );
    let arm = satellite_three_link_arm::SatelliteThreeLinkArm::new();
    let before = allocations();
    let mut com = 0.0;
    for k in 0..CALLS {
        let (q, _, _) = state::<10, 9, 3>(&[3], k as u64);
        com += arm.center_of_mass(&black_box(q))[0];
    }
    assert_eq!(allocations() - before, 0);
    assert!(com.is_finite());
}

#[test]
fn std_generated_dynamics_do_not_allocate() {
    use eomgen_models::*;
    assert_eq!(
        allocations_of(&satellite_three_wheels::SatelliteThreeWheels::new(), CALLS),
        0
    );
    assert_eq!(
        allocations_of(
            &satellite_three_link_arm::SatelliteThreeLinkArm::new(),
            CALLS
        ),
        0
    );
    assert_eq!(
        allocations_of(&satellite_arm_wheel::SatelliteArmWheel::new(), CALLS),
        0
    );
    assert_eq!(allocations_of(&four_body::FourBody::new(), CALLS), 0);
    assert_eq!(
        allocations_of(&solar_array_deployment::SolarArrayDeployment::new(), CALLS),
        0
    );
    assert_eq!(
        allocations_of(
            &planar_2dof_manipulator::Planar2dofManipulator::new(),
            CALLS
        ),
        0
    );
    assert_eq!(
        allocations_of(&two_body_spherical::TwoBodySpherical::new(), CALLS),
        0
    );
}

/// Every output of `a` against `b` at 50 states, by the shared comparison
/// of the test suite (a non-finite entry on either side fails).
fn compare<A, B, const NQ: usize, const NV: usize, const NU: usize>(label: &str, a: &A, b: &B)
where
    A: Dynamics<NQ, NV, NU>,
    B: Dynamics<NQ, NV, NU>,
{
    assert_eq!(A::QUATERNIONS, B::QUATERNIONS);
    assert_eq!(A::Q_NAMES, B::Q_NAMES);
    // sqrt and powi: libm and the platform's libm differ by an ulp or so per call.
    let close = |what: &str, x: &[f64], y: &[f64]| assert_close(&format!("{label} {what}"), x, y, 1e-12);
    for seed in 0..50 {
        let (q, v, u) = state::<NQ, NV, NU>(A::QUATERNIONS, seed);
        close("M", a.mass_matrix(&q).as_flattened(), b.mass_matrix(&q).as_flattened());
        close("h", &a.bias(&q, &v), &b.bias(&q, &v));
        close("Q", &a.generalized_forces(&q, &v, &u), &b.generalized_forces(&q, &v, &u));
        close("vdot", &a.forward_dynamics(&q, &v, &u), &b.forward_dynamics(&q, &v, &u));
        close("L", &a.angular_momentum(&q, &v), &b.angular_momentum(&q, &v));
        close("p", &a.linear_momentum(&q, &v), &b.linear_momentum(&q, &v));
        close(
            "T, V",
            &[a.kinetic_energy(&q, &v), a.potential_energy(&q)],
            &[b.kinetic_energy(&q, &v), b.potential_energy(&q)],
        );
    }
}

#[test]
fn no_std_and_std_modules_agree() {
    compare(
        "satellite_three_wheels",
        &no_std_demo::satellite_three_wheels::SatelliteThreeWheels::new(),
        &eomgen_models::satellite_three_wheels::SatelliteThreeWheels::new(),
    );
    compare(
        "satellite_three_link_arm",
        &no_std_demo::satellite_three_link_arm::SatelliteThreeLinkArm::new(),
        &eomgen_models::satellite_three_link_arm::SatelliteThreeLinkArm::new(),
    );
    compare(
        "planar_2dof_manipulator",
        &no_std_demo::planar_2dof_manipulator::Planar2dofManipulator::new(),
        &eomgen_models::planar_2dof_manipulator::Planar2dofManipulator::new(),
    );
    compare(
        "two_body_spherical",
        &no_std_demo::two_body_spherical::TwoBodySpherical::new(),
        &eomgen_models::two_body_spherical::TwoBodySpherical::new(),
    );
}

#[test]
fn no_std_text_calls_runtime_math_not_f64_methods() {
    let text = include_str!(concat!(env!("OUT_DIR"), "/satellite_three_link_arm.rs"));
    assert!(
        text.contains("eomgen_runtime::math::sin("),
        "no math::sin call"
    );
    assert!(
        text.contains("eomgen_runtime::math::cos("),
        "no math::cos call"
    );
    for method in [".sin()", ".cos()", ".sqrt()", ".powi("] {
        assert!(
            !text.contains(method),
            "std-only `{method}` in no_std output"
        );
    }
}
