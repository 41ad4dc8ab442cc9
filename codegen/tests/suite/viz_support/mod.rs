//! Shared by the `viz_*` tests: a small satellite model and an analytic
//! trajectory of it, written as the runtime's CSV.
#![allow(dead_code)]

use std::path::PathBuf;

use eomgen::model::{Model, parse_str};

/// A box bus on a free joint, a wheel (cylinder about x) on a revolute joint,
/// and a shapeless tip mass on a fixed joint.
pub const MODEL: &str = r#"
name = "viz_sat"
[[bodies]]
name = "bus"
mass = 100.0
shape = { box = [1.0, 0.8, 0.6] }
[[bodies]]
name = "wheel"
mass = 5.0
shape = { cylinder = { radius = 0.25, length = 0.08, axis = "x" } }
[[bodies]]
name = "tip"
mass = 1.0
inertia = [0.01, 0.01, 0.01]
[[joints]]
name = "base"
kind = "free"
parent = "world"
child = "bus"
[[joints]]
name = "wheel_x"
kind = "revolute"
parent = "bus"
child = "wheel"
parent_point = [0.6, 0.0, 0.0]
axis = [1.0, 0.0, 0.0]
[[joints]]
name = "boom"
kind = "fixed"
parent = "bus"
child = "tip"
parent_point = [0.0, 1.5, 0.0]
"#;

pub fn model() -> Model {
    parse_str(MODEL, "viz_sat.toml").unwrap_or_else(|e| panic!("test model invalid: {e:?}"))
}

/// Bus yaw rate (rad/s), bus drift velocity along x (m/s), wheel rate (rad/s).
pub const YAW_RATE: f64 = 0.3;
pub const DRIFT: f64 = 0.1;
pub const WHEEL_RATE: f64 = 5.0;

/// Analytic motion: the bus turns about z at `YAW_RATE` and drifts along x;
/// the wheel spins at `WHEEL_RATE`. Returns `q` at `t`.
pub fn q_at(t: f64) -> Vec<f64> {
    let half = 0.5 * YAW_RATE * t;
    vec![DRIFT * t, 0.0, 0.0, 0.0, 0.0, half.sin(), half.cos(), WHEEL_RATE * t]
}

pub fn v_at(_t: f64) -> Vec<f64> {
    vec![DRIFT, 0.0, 0.0, 0.0, 0.0, YAW_RATE, WHEEL_RATE]
}

/// The runtime's CSV layout (t, q, v, u, energies, momenta), with a small
/// energy drift so the conservation plot has something to show.
pub fn csv(samples: usize, t_end: f64) -> String {
    let m = model();
    let mut header = vec!["t".to_string()];
    header.extend(m.q_names());
    header.extend(m.v_names());
    header.extend(m.u_names());
    header.extend(["kinetic_energy", "potential_energy", "energy"].map(String::from));
    header.extend(["x", "y", "z"].map(|c| format!("linear_momentum.{c}")));
    header.extend(["x", "y", "z"].map(|c| format!("angular_momentum.{c}")));
    let mut out = header.join(",") + "\n";
    for i in 0..samples {
        let t = t_end * i as f64 / (samples - 1) as f64;
        let mut row: Vec<f64> = vec![t];
        row.extend(q_at(t));
        row.extend(v_at(t));
        row.extend(vec![0.0; m.nu()]);
        let e = 10.0 * (1.0 + 1e-9 * t);
        row.extend([e, 0.0, e]);
        row.extend([10.6, 0.0, 0.0]);
        row.extend([0.0, 1e-10 * t, 20.0]);
        out += &row.iter().map(|x| x.to_string()).collect::<Vec<_>>().join(",");
        out += "\n";
    }
    out
}

/// A fresh, empty directory for one test.
pub fn temp_dir(name: &str) -> PathBuf {
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join(format!("viz-{name}"));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("create test dir");
    dir
}

/// Hamilton product of scalar-last quaternions.
pub fn quat_mul(p: [f64; 4], q: [f64; 4]) -> [f64; 4] {
    let [px, py, pz, ps] = p;
    let [qx, qy, qz, qs] = q;
    [
        ps * qx + px * qs + py * qz - pz * qy,
        ps * qy - px * qz + py * qs + pz * qx,
        ps * qz + px * qy - py * qx + pz * qs,
        ps * qs - px * qx - py * qy - pz * qz,
    ]
}
