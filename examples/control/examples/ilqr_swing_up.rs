//! `cargo run --release -p eomgen-control-examples --example ilqr_swing_up`
use eomgen_control_examples::ilqr::{HANGING, Problem, UPRIGHT, run};

fn main() {
    let p = Problem::default();
    let f = match run(&p) {
        Ok(f) => f,
        Err(e) => {
            eprintln!("iLQR failed: {e}");
            std::process::exit(1);
        }
    };
    println!(
        "planar_2dof_manipulator: iLQR swing-up from q = {:?} to {:?} in {} s ({} RK4 steps of {} s)",
        &HANGING[..2],
        &UPRIGHT[..2],
        p.steps as f64 * p.dt,
        p.steps,
        p.dt
    );
    println!(
        "  {} iterations, cost {:.4e} -> {:.4e}",
        f.iterations,
        f.costs[0],
        f.costs[f.costs.len() - 1]
    );
    println!(
        "  final state error {:.2e} (rad, rad/s), peak torque {:.1} N m",
        f.final_error, f.peak_torque
    );
    println!("  t (s)   shoulder (deg)   elbow (deg)   torques (N m)");
    for k in (0..=p.steps).step_by(p.steps / 10) {
        let x = f.states[k];
        let u = f
            .inputs
            .get(k)
            .map_or(String::from("-"), |u| format!("{:7.2} {:7.2}", u[0], u[1]));
        println!(
            "  {:5.2}   {:14.1}   {:11.1}   {u}",
            k as f64 * p.dt,
            x[0].to_degrees(),
            x[1].to_degrees()
        );
    }
}
