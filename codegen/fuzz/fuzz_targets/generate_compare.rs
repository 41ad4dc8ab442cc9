//! Generate and compare: the input picks a random multibody tree (every joint
//! kind, offsets, orientations, full inertias, springs, actuators, loads; the
//! generator of the cross-check tests) and a state. The tree must derive and
//! emit Rust without error, and the derived model, evaluated by the tape
//! interpreter with the forward dynamics of both routes, `M` and `h`, must
//! agree with the independent reference implementation of `tests/src`.
//! Run: `cd codegen/fuzz && cargo +nightly fuzz run generate_compare corpus/generate_compare`.
#![no_main]

use eomgen::emit::EmitOptions;
use eomgen::interp::Interpreted;
use eomgen_tests::compare::check_close;
use eomgen_tests::random::{random_floating_model, random_inputs, random_model, random_state, rng};
use eomgen_tests::{bias, forward_dynamics, mass_matrix};
use libfuzzer_sys::fuzz_target;

const MAX_NV: usize = 7;

fuzz_target!(|data: &[u8]| {
    let Some((head, rest)) = data.split_first_chunk::<16>() else { return };
    let model_seed = u64::from_le_bytes(head[..8].try_into().unwrap());
    let state_seed = u64::from_le_bytes(head[8..].try_into().unwrap());
    let model = if rest.first().is_some_and(|b| b & 1 == 1) { random_floating_model(model_seed) } else { random_model(model_seed) };
    // Small trees only: a derivation of six bodies takes seconds, and the
    // fuzzer's time is better spent on many shapes of a few bodies.
    if model.nv() > MAX_NV {
        return;
    }
    let d = eomgen::derive::derive(&model);
    if let Err(e) = eomgen::emit::rust::emit(&d, &EmitOptions::default()) {
        panic!("model seed {model_seed}: the emitter failed: {e}");
    }
    let mut interp = Interpreted::from_derived(&d);
    let mut r = rng(state_seed);
    let (q, v) = random_state(&model, &mut r);
    let u = random_inputs(&model, &mut r);
    let (q, v, u) = (q.as_slice(), v.as_slice(), u.as_slice());
    let nv = model.nv();
    let (mut m, mut h, mut vdot) = (vec![0.0; nv * nv], vec![0.0; nv], vec![0.0; nv]);
    interp.mass_matrix(q, &mut m).unwrap();
    interp.bias(q, v, &mut h).unwrap();
    interp.vdot(q, v, u, &mut vdot).unwrap();
    let at = format!("model seed {model_seed}, state seed {state_seed}");
    let m_ref = mass_matrix(&model, q).transpose();
    check_close(&m, m_ref.as_slice(), 1e-9).unwrap_or_else(|e| panic!("M: {e} ({at})"));
    check_close(&h, bias(&model, q, v).as_slice(), 1e-9).unwrap_or_else(|e| panic!("h: {e} ({at})"));
    let vdot_ref = forward_dynamics(&model, q, v, u);
    check_close(&vdot, vdot_ref.as_slice(), 1e-8).unwrap_or_else(|e| panic!("vdot: {e} ({at})"));
});
