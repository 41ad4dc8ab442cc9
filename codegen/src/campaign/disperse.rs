//! One run's dispersed model: random draws that depend only on (seed, run),
//! applied to the model and checked by the model's own validation.
//!
//! Random numbers: run `k` gets the seed `run_seed(seed, k)`, the first output
//! of ChaCha8 keyed by `seed` on stream `k`; dispersion `i` of that run draws
//! from ChaCha8 keyed by the run seed on stream `i`. So a run reproduces from
//! its `seed` column alone, in any shard, and adding a dispersion does not
//! change the draws of the others.

use eomgen_runtime::rotation::{AxisAngle, axis_angle_to_quat, quat_mul};
use rand::{RngCore, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution as _, Normal, StandardNormal, Uniform};

use super::file::{Campaign, Dispersion, Distribution, Target};
use crate::model::{InitialState, Model};

/// The seed of run `run` of a campaign seeded with `seed`.
pub fn run_seed(seed: u64, run: u64) -> u64 {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    rng.set_stream(run);
    rng.next_u64()
}

/// The random source of dispersion `index` of the run seeded `run_seed`.
fn dispersion_rng(run_seed: u64, index: usize) -> ChaCha8Rng {
    let mut rng = ChaCha8Rng::seed_from_u64(run_seed);
    rng.set_stream(index as u64);
    rng
}

/// One draw: a scalar, or a small rotation (its angle in degrees and its quaternion).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Draw {
    /// A value of a parameter or an initial coordinate.
    Scalar(f64),
    /// A rotation in the joint's outer frame, applied as `q = q0 ⊗ quat`.
    Rotation {
        /// Its angle (degrees).
        angle_deg: f64,
        /// Its unit quaternion `[qx, qy, qz, qs]`.
        quat: [f64; 4],
    },
}

impl Draw {
    /// The `runs.csv` value: the scalar, or the rotation angle in degrees.
    pub fn column_value(&self) -> f64 {
        match *self {
            Draw::Scalar(x) => x,
            Draw::Rotation { angle_deg, .. } => angle_deg,
        }
    }
}

/// A draw from `distribution` (its parameters were checked when the file was read).
pub fn draw(distribution: &Distribution, rng: &mut ChaCha8Rng) -> Draw {
    match *distribution {
        Distribution::Normal { mean, std } => Draw::Scalar(Normal::new(mean, std).map_or(mean, |n| n.sample(rng))),
        Distribution::Uniform { low, high } => Draw::Scalar(Uniform::new(low, high).map_or(low, |u| u.sample(rng))),
        Distribution::Attitude { std_deg } => {
            let sigma = std_deg.to_radians();
            let r: [f64; 3] = std::array::from_fn(|_| {
                let z: f64 = StandardNormal.sample(rng);
                sigma * z
            });
            let angle = (r[0] * r[0] + r[1] * r[1] + r[2] * r[2]).sqrt();
            let quat = if angle > 0.0 {
                axis_angle_to_quat(&AxisAngle { axis: r.map(|x| x / angle), angle })
            } else {
                [0.0, 0.0, 0.0, 1.0]
            };
            Draw::Rotation { angle_deg: angle.to_degrees(), quat }
        }
    }
}

/// What a run starts from.
#[derive(Debug, Clone)]
pub struct RunInput {
    /// The run index.
    pub run: u64,
    /// Its seed, [`run_seed`] of the campaign seed and `run`.
    pub seed: u64,
    /// The `runs.csv` value of every dispersion, in file order.
    pub values: Vec<f64>,
    /// The dispersed model, or why validation refused it.
    pub model: Result<Model, String>,
}

/// Draws run `run`'s dispersions and builds its model.
pub fn prepare(campaign: &Campaign, run: u64) -> RunInput {
    let seed = run_seed(campaign.seed, run);
    let draws: Vec<Draw> = campaign
        .dispersions
        .iter()
        .enumerate()
        .map(|(i, d)| draw(&d.distribution, &mut dispersion_rng(seed, i)))
        .collect();
    let values = draws.iter().map(Draw::column_value).collect();
    let model = dispersed_model(&campaign.model, &campaign.dispersions, &draws);
    RunInput { run, seed, values, model }
}

/// The model with the draws applied, validated like a model file.
pub fn dispersed_model(model: &Model, dispersions: &[Dispersion], draws: &[Draw]) -> Result<Model, String> {
    let mut m = model.clone();
    for (d, x) in dispersions.iter().zip(draws) {
        apply(&mut m, &d.target, *x);
    }
    m.revalidated().map_err(|errors| {
        let set: Vec<String> =
            dispersions.iter().zip(draws).map(|(d, x)| format!("{} = {}", d.path, x.column_value())).collect();
        let why: Vec<String> = errors.iter().map(|e| e.message.clone()).collect();
        format!("dispersed model is invalid ({}): {}", set.join(", "), why.join("; "))
    })
}

fn apply(m: &mut Model, target: &Target, x: Draw) {
    match (*target, x) {
        (Target::Param(p), Draw::Scalar(x)) => m.set_param(p, x),
        (Target::Initial { joint, in_q, at }, Draw::Scalar(x)) => {
            let state = initial_of(m, joint);
            if in_q { state.q[at] = x } else { state.v[at] = x }
        }
        (Target::Attitude { joint, at }, Draw::Rotation { quat, .. }) => {
            let state = initial_of(m, joint);
            let q0 = [state.q[at], state.q[at + 1], state.q[at + 2], state.q[at + 3]];
            // Rotation in the outer (child) frame: q = q0 ⊗ δq.
            state.q[at..at + 4].copy_from_slice(&quat_mul(&q0, &quat));
        }
        _ => {} // draws match their targets by construction (file.rs)
    }
}

/// The `[initial]` entry of `joint`, created at zero / identity when absent.
fn initial_of(m: &mut Model, joint: usize) -> &mut InitialState {
    if let Some(i) = m.initial.iter().position(|s| s.joint == joint) {
        return &mut m.initial[i];
    }
    let kind = m.joints[joint].kind;
    let q = kind.model().neutral_q().to_vec();
    m.initial.push(InitialState { joint, q, v: vec![0.0; kind.nv()] });
    m.initial.sort_by_key(|s| s.joint);
    let i = m.initial.iter().position(|s| s.joint == joint).expect("just inserted");
    &mut m.initial[i]
}
