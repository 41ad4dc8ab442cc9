//! A Monte Carlo campaign with a control law: a 30° rest-to-rest slew of the
//! bundled `satellite_three_wheels` under quaternion-feedback PD on its three
//! wheels (`T = −Kp sign(q_e,s) q_e,vec − Kd ω`, the law of
//! examples/control/src/slew.rs), with the bus inertia and the initial
//! attitude and rates dispersed by models/campaigns/satellite_slew.toml.
//! The law is plugged in through [`eomgen::campaign::run_with`]: one
//! interpreted system and one controller per run, all cores.
//!
//! `cargo run --release -p eomgen --example campaign_slew [CAMPAIGN] [OUT_DIR]`

use std::time::Instant;

use eomgen::campaign::{InterpretedCampaign, RunOptions, Table, load_campaign, run_with, write_outputs};
use eomgen_runtime::rotation::{AxisAngle, Quat, axis_angle_to_quat, quat_conjugate, quat_mul, quat_rotate};

const ANGLE_DEG: f64 = 30.0;
const AXIS: [f64; 3] = [1.0, 2.0, 3.0];
/// Closed-loop natural frequency (rad/s) and damping ratio.
const NATURAL_FREQUENCY: f64 = 0.2;
const DAMPING: f64 = 0.9;

/// `u = −A⁻¹ T` for orthonormal wheel axes `A` (columns): `A⁻¹ = Aᵀ`.
struct Pd {
    target: Quat,
    kp: f64,
    kd: f64,
    axes: [[f64; 3]; 3],
    /// Indices in `x = [q, v]` of the bus quaternion and angular velocity.
    quat: usize,
    omega: usize,
}

impl Pd {
    fn control(&self, x: &[f64], u: &mut [f64]) {
        let q = [x[self.quat], x[self.quat + 1], x[self.quat + 2], x[self.quat + 3]];
        let e = quat_mul(&quat_conjugate(&self.target), &q);
        let s = if e[3] < 0.0 { -1.0 } else { 1.0 };
        let t: [f64; 3] = std::array::from_fn(|i| -self.kp * s * e[i] - self.kd * x[self.omega + i]);
        u.fill(0.0);
        for (i, axis) in self.axes.iter().enumerate() {
            u[i] = -(axis[0] * t[0] + axis[1] * t[1] + axis[2] * t[2]);
        }
    }
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mut args = std::env::args().skip(1);
    let file = args.next().unwrap_or_else(|| "models/campaigns/satellite_slew.toml".into());
    let out = args.next().unwrap_or_else(|| "out/satellite_slew".into());
    let campaign = load_campaign(&file)?;
    let model = &campaign.model;
    let runner = InterpretedCampaign::new(&campaign);

    // Wheel axes in the bus frame, and gains sized on the nominal inertia.
    let wheels = ["wheel_x", "wheel_y", "wheel_z"].map(|w| model.joint_index(w).ok_or(format!("no joint {w}")));
    let mut axes = [[0.0; 3]; 3];
    for (axis, j) in axes.iter_mut().zip(wheels) {
        let joint = &model.joints[j?];
        *axis = quat_rotate(&joint.orientation, &joint.axis);
    }
    let (q0, _) = model.initial_state();
    let mut nominal = runner.system(model)?;
    let nv = model.nv();
    let mut m = vec![0.0; nv * nv];
    nominal.mass_matrix(&q0, &mut m)?;
    let inertia = (3..6).map(|i| m[i * nv + i]).sum::<f64>() / 3.0;
    let (kp, kd) = (2.0 * inertia * NATURAL_FREQUENCY.powi(2), 2.0 * DAMPING * NATURAL_FREQUENCY * inertia);
    let n = (AXIS[0].powi(2) + AXIS[1].powi(2) + AXIS[2].powi(2)).sqrt();
    let target = axis_angle_to_quat(&AxisAngle { axis: AXIS.map(|a| a / n), angle: ANGLE_DEG.to_radians() });
    let base = model.joint_slots()[model.joint_index("base").ok_or("no joint base")?];
    let pd = Pd { target, kp, kd, axes, quat: base.q + 3, omega: model.nq() + base.v + 3 };

    let started = Instant::now();
    let results = run_with(&campaign, 0..campaign.runs, &RunOptions::default(), &|_| {}, |_, model| {
        Ok((runner.system(model)?, |_t: f64, x: &[f64], u: &mut [f64]| pd.control(x, u)))
    })?;
    let wall = started.elapsed().as_secs_f64();
    let table = Table::new(&campaign, &results);
    write_outputs(std::path::Path::new(&out), &table, true)?;

    // Final pointing error of every run, from the final quaternion columns.
    let column = |name: &str| table.column(name).ok_or(format!("no column {name}"));
    let quat = [column("final.base.qx")?, column("final.base.qy")?, column("final.base.qz")?, column("final.base.qs")?];
    let errors: Vec<f64> = (0..table.rows.len())
        .filter_map(|r| {
            let q = [quat[0][r]?, quat[1][r]?, quat[2][r]?, quat[3][r]?];
            let e = quat_mul(&quat_conjugate(&target), &q);
            Some(2.0 * e[3].abs().min(1.0).acos().to_degrees())
        })
        .collect();
    let worst = eomgen_runtime::linalg::max_abs(errors.iter().copied());
    println!(
        "{} slews of {ANGLE_DEG}° ({} s each, Kp = {kp:.2} N m, Kd = {kd:.2} N m s) in {wall:.2} s wall time: {:.1} runs/s, {} failed",
        campaign.runs,
        campaign.options.t_end,
        campaign.runs as f64 / wall,
        table.failures.len()
    );
    println!("final pointing error: worst {worst:.2e}°, over {} runs; outputs in {out}/", errors.len());
    Ok(())
}
