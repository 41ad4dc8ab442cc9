//! Structural guard against expression blow-up in the recursive model: the
//! operation count (after CSE) of the unrolled articulated-body algorithm of
//! an n-link arm on a free-floating bus must grow about linearly in n, as
//! Featherstone's O(n) ABA does (RBDA §7.3). Doubling the arm from 16 to 32
//! links may at most multiply it by 2.5 (exact linear growth gives < 2).
//! Counts, not timings. The full scaling study is
//! `cargo run --release -p eomgen --example scaling`.

use eomgen::derive::derive;
use eomgen::model::{BodySpec, JointSpec, Model};
use eomgen::symbolic::Program;

/// Same family as the scaling example's `arm`: bus on a free joint, n revolute
/// links with axes cycling z, y, y, x.
fn arm_on_free_bus(n: usize) -> Model {
    const AXES: [[f64; 3]; 4] = [[0.0, 0.0, 1.0], [0.0, 1.0, 0.0], [0.0, 1.0, 0.0], [1.0, 0.0, 0.0]];
    let mut b = Model::builder()
        .name(format!("arm_{n}"))
        .body(BodySpec::new("bus", 200.0).inertia_principal([40.0, 45.0, 50.0]))
        .joint(JointSpec::free("base", "world", "bus"));
    for i in 1..=n {
        let parent = if i == 1 { "bus".to_string() } else { format!("link{}", i - 1) };
        let at = if i == 1 { [1.0, 0.2, 0.0] } else { [0.6, 0.0, 0.0] };
        b = b
            .body(BodySpec::new(format!("link{i}"), 3.0).com([0.3, 0.0, 0.0]).inertia_principal([0.01, 0.1, 0.1]))
            .joint(
                JointSpec::revolute(format!("joint{i}"), parent, format!("link{i}"), AXES[(i - 1) % 4])
                    .parent_point(at)
                    .actuated(true),
            );
    }
    b.build().expect("the arm family is a valid model")
}

fn recursive_forward_ops(n: usize) -> usize {
    let model = arm_on_free_bus(n);
    let d = derive(&model);
    assert_eq!(d.forward_dynamics_recursive.len(), model.nv());
    Program::new(&d.ctx, &d.forward_dynamics_recursive).op_counts(&d.ctx).total()
}

#[test]
fn recursive_forward_dynamics_grows_about_linearly() {
    let (ops_16, ops_32) = (recursive_forward_ops(16), recursive_forward_ops(32));
    let ratio = ops_32 as f64 / ops_16 as f64;
    eprintln!("FD recursive ops of the arm on a free bus: n = 16: {ops_16}, n = 32: {ops_32}, ratio {ratio:.2}");
    assert!(ratio < 2.5, "FD recursive ops: {ops_16} at n = 16, {ops_32} at n = 32 (ratio {ratio:.2} >= 2.5)");
    // And it does grow: 16 more links are not free.
    assert!(ratio > 1.5, "FD recursive ops: {ops_16} at n = 16, {ops_32} at n = 32 (ratio {ratio:.2}: suspiciously flat)");
}
