//! A reaction-wheel spin-up of the CubeSat in `sat.toml`, whose dynamics
//! `build.rs` generated into `$OUT_DIR/sat.rs`.
//!
//! The motor applies `+tau` to the wheel and `-tau` to the bus about the
//! common z axis (docs/model-format.md, "Signs"); the wheel sits on the
//! bus's z axis, so the motion stays a rotation about z:
//! `J_bus,zz * wz' = -tau` and `I_spin * (wz' + theta'') = tau`.

/// The generated model: `Sat` implements `eomgen_runtime::Dynamics<8, 7, 1>`.
pub mod sat {
    include!(concat!(env!("OUT_DIR"), "/sat.rs"));
}

use eomgen_runtime::simulate::{Integrator, SimulationOptions, simulate};
use eomgen_runtime::{Dynamics, DynamicsSystem};
use sat::Sat;

/// Motor torque (N m) and how long it is applied (s).
const TORQUE: f64 = 1e-3;
const DURATION: f64 = 10.0;

/// Index of the bus rate about z in `v` (`base.wz`) and of the wheel rate.
const BUS_WZ: usize = 5;
const WHEEL_RATE: usize = 6;

/// What the spin-up ends with.
#[derive(Debug, Clone, Copy)]
struct SpinUp {
    bus_rate: f64,
    wheel_rate: f64,
    /// max |H(t)| over the run, N m s (starts at rest: H = 0).
    max_angular_momentum: f64,
}

fn spin_up() -> Result<SpinUp, String> {
    let mut sys = DynamicsSystem::new(Sat::new());
    let mut x0 = [0.0; Sat::NQ + Sat::NV];
    x0[6] = 1.0; // base quaternion scalar part: identity attitude
    let options =
        SimulationOptions::new(DURATION, Integrator::adaptive(1e-12)).with_output_interval(0.5);
    let traj =
        simulate(&mut sys, &x0, |_t, _x, u| u[0] = TORQUE, &options).map_err(|e| e.to_string())?;
    let v = traj.v(traj.len() - 1);
    let max_angular_momentum = eomgen_runtime::linalg::max_abs(
        traj.angular_momentum
            .iter()
            .map(|h| h.iter().map(|c| c * c).sum::<f64>().sqrt()),
    );
    Ok(SpinUp {
        bus_rate: v[BUS_WZ],
        wheel_rate: v[WHEEL_RATE],
        max_angular_momentum,
    })
}

fn main() {
    println!("model `{}`: q = {:?}", Sat::NAME, Sat::Q_NAMES);
    println!("          u = {:?}", Sat::U_NAMES);
    let m = Sat::new().mass_matrix(&[0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0]);
    println!(
        "M[5][5] (bus + wheel about z) = {:.6} kg m^2, M[6][6] (wheel spin) = {:.3e} kg m^2",
        m[5][5], m[6][6]
    );
    match spin_up() {
        Ok(s) => {
            println!(
                "after {DURATION} s of {TORQUE} N m: bus rate {:.6} rad/s, wheel rate {:.3} rad/s (relative to the bus)",
                s.bus_rate, s.wheel_rate
            );
            println!(
                "max |H| = {:.2e} N m s (started at rest)",
                s.max_angular_momentum
            );
        }
        Err(e) => {
            eprintln!("simulation failed: {e}");
            std::process::exit(1);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Bus zz inertia of the 0.226 x 0.1 x 0.34 m, 12 kg box; wheel spin inertia.
    const J_BUS: f64 = 12.0 * (0.226 * 0.226 + 0.1 * 0.1) / 12.0;
    const I_SPIN: f64 = 0.5 * 0.15 * 0.03 * 0.03;

    #[test]
    fn mass_matrix_holds_the_file_inertias() {
        let m = Sat::new().mass_matrix(&[0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0]);
        assert!((m[6][6] - I_SPIN).abs() < 1e-15, "{}", m[6][6]);
        assert!((m[5][6] - I_SPIN).abs() < 1e-15, "{}", m[5][6]);
        assert!((m[5][5] - (J_BUS + I_SPIN)).abs() < 1e-12, "{}", m[5][5]);
    }

    #[test]
    fn spin_up_matches_the_closed_form() {
        let s = spin_up().expect("simulation runs");
        let impulse = TORQUE * DURATION;
        let bus_rate = -impulse / J_BUS;
        let wheel_rate = impulse / I_SPIN - bus_rate;
        assert!(
            (s.bus_rate - bus_rate).abs() < 1e-9 * bus_rate.abs(),
            "{} vs {bus_rate}",
            s.bus_rate
        );
        assert!(
            (s.wheel_rate - wheel_rate).abs() < 1e-9 * wheel_rate,
            "{} vs {wheel_rate}",
            s.wheel_rate
        );
        // The internal torque leaves the total angular momentum at zero.
        assert!(s.max_angular_momentum < 1e-12, "{}", s.max_angular_momentum);
    }
}
