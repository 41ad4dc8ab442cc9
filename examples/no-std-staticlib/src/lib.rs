//! C entry points over generated multibody dynamics, as flight software would
//! link them: `#![no_std]`, `#![no_main]`, its own panic handler, no allocator.
//! It links only if nothing in the dependency graph brings std (std defines
//! the `panic_impl` lang item, which this crate defines too).
#![no_std]
#![no_main]

use eomgen_runtime::Dynamics;
use no_std_demo::planar_2dof_manipulator::Planar2dofManipulator;

/// Forward dynamics of the planar two-link arm: `vdot = f(q, v, u)`, each a
/// pointer to two `f64`.
///
/// # Safety
/// Each pointer must be valid for two `f64` (reads for `q`, `v`, `u`; writes for `vdot`).
#[unsafe(no_mangle)]
pub unsafe extern "C" fn eomgen_planar_forward_dynamics(q: *const f64, v: *const f64, u: *const f64, vdot: *mut f64) {
    let (q, v, u) = unsafe { (&*q.cast::<[f64; 2]>(), &*v.cast::<[f64; 2]>(), &*u.cast::<[f64; 2]>()) };
    let a = Planar2dofManipulator::new().forward_dynamics(q, v, u);
    unsafe { vdot.cast::<[f64; 2]>().write(a) };
}

/// One RK4 step of the planar arm in place (`q`, `v` two `f64` each, `u` held).
///
/// # Safety
/// Each pointer must be valid for two `f64`; `q` and `v` are read and written.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn eomgen_planar_rk4_step(q: *mut f64, v: *mut f64, u: *const f64, h: f64) {
    let (q, v, u) = unsafe { (&mut *q.cast::<[f64; 2]>(), &mut *v.cast::<[f64; 2]>(), &*u.cast::<[f64; 2]>()) };
    no_std_demo::rk4_step(&Planar2dofManipulator::new(), q, v, u, h);
}

/// Generated code never panics; if it did, stop here (no unwinding, no std).
#[panic_handler]
fn panic(_: &core::panic::PanicInfo) -> ! {
    loop {
        core::hint::spin_loop();
    }
}
