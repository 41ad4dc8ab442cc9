//! `eomgen check MODEL...`: validate model files; print a summary of each
//! valid one, every problem of each invalid one.

use std::fmt::Write as _;
use std::io::Write;
use std::path::PathBuf;
use std::process::ExitCode;

use clap::Args;

use crate::model::{Model, ModelErrors, Parent, load_file};
use crate::number_format::{human, human_list};

/// Arguments of `eomgen check`.
#[derive(Debug, Args)]
pub struct CheckArgs {
    /// Model files (TOML).
    #[arg(required = true, value_name = "MODEL")]
    pub models: Vec<PathBuf>,
}

/// Runs `eomgen check`; the exit status is failure on any error.
pub fn run(args: &CheckArgs) -> ExitCode {
    let mut stdout = std::io::stdout().lock();
    let all_ok = check_files(&args.models, &mut stdout, &mut |errors: &ModelErrors| {
        super::output::stderr(&super::render_diagnostic(&errors.report()));
    });
    // A failed write inside `check_files` is already reported (and makes `all_ok` false).
    match stdout.flush() {
        Err(e) if all_ok => super::output::error(format!("cannot write to standard output: {e}")),
        _ if all_ok => ExitCode::SUCCESS,
        _ => ExitCode::FAILURE,
    }
}

/// Checks every file: the summary of each valid model goes to `out`, the
/// errors of each invalid one to `on_error`. True if all are valid and
/// everything was written to `out`.
pub fn check_files(
    paths: &[PathBuf],
    out: &mut impl Write,
    on_error: &mut impl FnMut(&ModelErrors),
) -> bool {
    let mut all_ok = true;
    let mut checked = 0;
    let mut written = Ok(());
    for path in paths {
        // `models/*.toml` also matches the models crate's manifest.
        if path.file_name().is_some_and(|n| n == "Cargo.toml") {
            written = written.and(writeln!(out, "{}: skipped (a Cargo manifest, not a model file)\n", path.display()));
            continue;
        }
        checked += 1;
        match load_file(path) {
            Ok(model) => written = written.and(writeln!(out, "{}: ok\n{}", path.display(), summary(&model))),
            Err(errors) => {
                all_ok = false;
                on_error(&errors);
            }
        }
    }
    if checked == 0 {
        let _ = writeln!(out, "no model files given");
        return false;
    }
    if let Err(e) = &written {
        super::output::stderr(&format!("error: cannot write to standard output: {e}\n"));
    }
    all_ok && written.is_ok()
}

/// `[x, y, z]` to 6 decimals, in exponent form where that would print zero or hundreds of digits.
fn vec3(v: [f64; 3]) -> String {
    human_list(&v)
}

/// Human-readable summary of a valid model: structure, state layout, inputs,
/// and mass properties at q = 0.
pub fn summary(model: &Model) -> String {
    let mut s = String::new();
    let _ = writeln!(s, "model {}", model.name);
    if !model.description.is_empty() {
        for line in crate::text::lines(&model.description) {
            let _ = writeln!(s, "  {line}");
        }
    }
    if model.gravity != [0.0; 3] {
        let _ = writeln!(s, "gravity {} m/s^2", vec3(model.gravity));
    }
    if let Some(c) = model.central_gravity {
        let j2 = c.j2.map_or(String::new(), |j| format!(", J2 {} at radius {} m", human(j.coefficient), human(j.radius)));
        let gradient = if c.gradient { ", gravity-gradient torque" } else { "" };
        let _ = writeln!(s, "central gravity mu {} m^3/s^2{j2}{gradient}", human(c.mu));
    }
    let _ = writeln!(s, "bodies ({}):", model.bodies.len());
    for b in &model.bodies {
        let _ = writeln!(s, "  {:<16} {} kg", b.name, human(b.mass));
    }
    write_joints_and_loads(&mut s, model);
    let _ = writeln!(s, "nq = {}, nv = {}, nu = {}", model.nq(), model.nv(), model.nu());
    let _ = writeln!(s, "q: {}", model.q_names().join(", "));
    let _ = writeln!(s, "v: {}", model.v_names().join(", "));
    let u = model.u_names();
    let _ = writeln!(s, "u: {}", if u.is_empty() { "(none)".to_string() } else { u.join(", ") });
    let params = model.parameters();
    if !params.is_empty() {
        let names: Vec<&str> = params.iter().map(|p| p.path.as_str()).collect();
        let _ = writeln!(s, "symbolic: {}", names.join(", "));
    }
    write_mass_properties(&mut s, model);
    s
}

/// The `joints` and `loads` sections of the summary.
fn write_joints_and_loads(s: &mut String, model: &Model) {
    let _ = writeln!(s, "joints ({}):", model.joints.len());
    for j in &model.joints {
        let parent = match j.parent {
            Parent::World => "world",
            Parent::Body(p) => model.bodies[p].name.as_str(),
        };
        let mut extra = String::new();
        if j.spring.is_some() {
            extra.push_str(" spring");
        }
        if j.is_actuated() {
            extra.push_str(" actuated");
        }
        let _ = writeln!(
            s,
            "  {:<16} {:<9} {parent} -> {}{extra}",
            j.name,
            j.kind.as_str(),
            model.bodies[j.child].name
        );
    }
    if !model.loads.is_empty() {
        let _ = writeln!(s, "loads ({}):", model.loads.len());
        for l in &model.loads {
            let kind = match l.kind {
                crate::model::LoadKind::Force { .. } => "force",
                crate::model::LoadKind::Torque => "torque",
            };
            let _ = writeln!(s, "  {:<16} {kind:<9} on {}", l.name, model.bodies[l.body].name);
        }
    }
}

/// Total mass, centre of mass and inertia at `q = 0`.
fn write_mass_properties(s: &mut String, model: &Model) {
    let q0 = zero_configuration(model);
    let (mass, com, inertia) = model.mass_properties(&q0);
    let _ = writeln!(s, "total mass {} kg", human(mass));
    let _ = writeln!(s, "centre of mass at q = 0: {} m", vec3(com));
    let _ = writeln!(s, "inertia about the centre of mass at q = 0 (kg m^2, inertial axes):");
    for row in inertia {
        let _ = writeln!(s, "  {}", vec3(row));
    }
}

/// `q = 0` with identity quaternions (the configuration where every joint's frames coincide).
pub fn zero_configuration(model: &Model) -> Vec<f64> {
    model.neutral_q()
}
