//! Generates every model file of `EOMGEN_BENCH_MODELS` (a directory of
//! `*.toml`; default: the bundled `models/`) with `eomgen::Builder`, writes
//! for each the same model as a Pinocchio description (`<name>.pin`, read by
//! `bench.cpp`) and a registry (`registry.rs`) that `src/lib.rs` includes.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use eomgen::model::{JointKind, Model, Parent, quat_to_matrix};

type M3 = [[f64; 3]; 3];
const I3: M3 = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];

fn main() {
    let manifest = PathBuf::from(
        std::env::var_os("CARGO_MANIFEST_DIR").expect("cargo sets CARGO_MANIFEST_DIR"),
    );
    let out_dir = PathBuf::from(std::env::var_os("OUT_DIR").expect("cargo sets OUT_DIR"));
    println!("cargo:rerun-if-env-changed=EOMGEN_BENCH_MODELS");
    let dir = std::env::var_os("EOMGEN_BENCH_MODELS")
        .map(PathBuf::from)
        .unwrap_or_else(|| manifest.join("../../../models"));
    println!("cargo:rerun-if-changed={}", dir.display());
    if let Err(e) = run(&dir, &out_dir) {
        eprintln!("{e}");
        std::process::exit(1);
    }
}

/// A model that does not load or generate is left out with a
/// `generation failed` warning (run.sh lists it), so that the others are
/// still measured; one that Pinocchio cannot describe (a central gravity
/// field) with a `left out` warning.
fn run(dir: &Path, out_dir: &Path) -> Result<(), String> {
    let mut files: Vec<PathBuf> = std::fs::read_dir(dir)
        .map_err(|e| format!("cannot list {}: {e}", dir.display()))?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|x| x == "toml") && !p.ends_with("Cargo.toml") && !p.to_string_lossy().ends_with(".visuals.toml"))
        .collect();
    files.sort();
    let mut registry = String::new();
    let mut entries = Vec::new();
    for file in &files {
        match generate(file, out_dir) {
            Ok(None) => {}
            Ok(Some(model)) => {
                let i = entries.len();
                writeln!(
                    registry,
                    "model_entry!(m{i}, {ty}, \"{name}\", {nq}, {nv}, {nu});",
                    ty = eomgen::emit::camel_ident(&model.name),
                    name = model.name,
                    nq = model.nq(),
                    nv = model.nv(),
                    nu = model.nu(),
                )
                .expect("writing to a String");
                entries.push(format!("&m{i}::ENTRY"));
            }
            Err(e) => {
                let stem = file.file_stem().unwrap_or_default().to_string_lossy();
                let first = e
                    .lines()
                    .find(|l| !l.trim().is_empty())
                    .unwrap_or("")
                    .trim();
                println!("cargo:warning=generation failed\t{stem}\t{first}");
            }
        }
    }
    writeln!(
        registry,
        "pub static MODELS: &[&Entry] = &[{}];",
        entries.join(", ")
    )
    .expect("writing to a String");
    std::fs::write(out_dir.join("registry.rs"), registry)
        .map_err(|e| format!("cannot write registry.rs: {e}"))
}

/// Generates one model file into `out_dir` (module and Pinocchio
/// description); `None` when the model has no Pinocchio counterpart.
fn generate(file: &Path, out_dir: &Path) -> Result<Option<Model>, String> {
    let model = eomgen::model::load_file(file).map_err(|e| e.to_string())?;
    if model.central_gravity.is_some() {
        // Pinocchio's gravity is uniform: the central field, J2 and the
        // gravity-gradient torques have no counterpart there.
        println!("cargo:warning=left out\t{}\tcentral gravity field (Pinocchio's gravity is uniform)", model.name);
        return Ok(None);
    }
    let started = std::time::Instant::now();
    // The default functions and the forward-dynamics derivatives (issue 16).
    eomgen::Builder::new()
        .model(file)
        .functions(["default", "forward_dynamics_derivatives"])
        .generate()
        .map_err(|e| e.to_string())?;
    println!(
        "cargo:warning=generated {} in {:.2} s",
        model.name,
        started.elapsed().as_secs_f64()
    );
    std::fs::write(
        out_dir.join(format!("{}.pin", model.name)),
        pinocchio_description(&model)?,
    )
    .map_err(|e| {
        format!(
            "cannot write the Pinocchio description of {}: {e}",
            model.name
        )
    })?;
    Ok(Some(model))
}

/// The model as Pinocchio joints and bodies, one per line:
/// `gravity gx gy gz`;
/// `joint KIND PARENT ax ay az r00 .. r22 px py pz`: a Pinocchio joint (ids
/// from 1 in line order; parent 0 = universe) placed at `(R, p)` in its parent
/// joint's frame, `axis` in its own frame;
/// `body JOINT m cx cy cz i00 .. i22`: a body attached to Pinocchio joint
/// `JOINT`, its centre of mass and inertia about it in that joint's frame.
///
/// A Pinocchio joint frame is the eomgen joint's inner frame `F_JI`
/// (docs/model-format.md, "Frames"), which moves to `F_JO` with the joint; a
/// fixed joint adds no Pinocchio joint, its child is welded to the parent's.
fn pinocchio_description(model: &Model) -> Result<String, String> {
    let g = model.gravity;
    let mut out = format!("gravity {} {} {}\n", g[0], g[1], g[2]);
    // Per body: (Pinocchio joint, rotation, origin) of its mechanical frame in that joint's frame.
    let mut frame: Vec<Option<(usize, M3, [f64; 3])>> = vec![None; model.bodies.len()];
    let mut next_joint = 1;
    for joint in &model.joints {
        let (parent_id, rp, pp) = match joint.parent {
            Parent::World => (0, I3, [0.0; 3]),
            Parent::Body(b) => {
                frame[b].ok_or_else(|| format!("joint {} precedes its parent", joint.name))?
            }
        };
        // F_JI in the parent's Pinocchio joint frame.
        let r_ji = mul(&rp, &quat_to_matrix(joint.orientation));
        let p_ji = add(mat_vec(&rp, joint.parent_point), pp);
        let minus_cp = joint.child_point.map(|x| -x);
        frame[joint.child] = Some(match joint.kind {
            JointKind::Fixed => (parent_id, r_ji, add(p_ji, mat_vec(&r_ji, minus_cp))),
            kind => {
                let a = joint.axis;
                let mut line = format!(
                    "joint {} {parent_id} {} {} {}",
                    kind.as_str(),
                    a[0],
                    a[1],
                    a[2]
                );
                for x in r_ji.iter().flatten().chain(&p_ji) {
                    write!(line, " {x}").expect("writing to a String");
                }
                out.push_str(&line);
                out.push('\n');
                next_joint += 1;
                (next_joint - 1, I3, minus_cp)
            }
        });
        let body = &model.bodies[joint.child];
        let (id, r, p) = frame[joint.child].expect("set above");
        let com = add(mat_vec(&r, body.com), p);
        let inertia = mul(&mul(&r, &body.inertia.matrix()), &transpose(&r));
        let mut line = format!("body {id} {} {} {} {}", body.mass, com[0], com[1], com[2]);
        for x in inertia.iter().flatten() {
            write!(line, " {x}").expect("writing to a String");
        }
        out.push_str(&line);
        out.push('\n');
    }
    Ok(out)
}

fn mul(a: &M3, b: &M3) -> M3 {
    [0, 1, 2].map(|i| [0, 1, 2].map(|j| (0..3).map(|k| a[i][k] * b[k][j]).sum()))
}

fn transpose(a: &M3) -> M3 {
    [0, 1, 2].map(|i| [0, 1, 2].map(|j| a[j][i]))
}

fn mat_vec(a: &M3, v: [f64; 3]) -> [f64; 3] {
    [0, 1, 2].map(|i| (0..3).map(|k| a[i][k] * v[k]).sum())
}

fn add(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[0] + b[0], a[1] + b[1], a[2] + b[2]]
}
