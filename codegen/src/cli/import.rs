//! `eomgen import robot.urdf -o model.toml [--floating | --mount BODY --mount-file bus.toml] [--at x,y,z] [--rpy r,p,y]`:
//! convert a URDF robot into a model file (see `crate::import::urdf` for the frame mapping).

use std::io::Write;
use std::path::PathBuf;
use std::process::ExitCode;

use clap::Args;

use crate::import::{ImportError, Mount, UrdfOptions, import_urdf_file};
use crate::model::{is_snake_case, load_file};

/// Arguments of `eomgen import`.
#[derive(Debug, Args)]
pub struct ImportArgs {
    /// The URDF file (plain URDF; expand xacro first).
    #[arg(value_name = "URDF")]
    pub urdf: PathBuf,
    /// Output model file (TOML); standard output if absent.
    #[arg(short = 'o', long = "output", value_name = "MODEL")]
    pub output: Option<PathBuf>,
    /// Attach the URDF root link to world with a free joint (free-flying base) instead of a fixed one.
    #[arg(long, conflicts_with_all = ["mount", "at", "rpy"])]
    pub floating: bool,
    /// Mount the URDF root on this body (of --mount-file; without it the output is a fragment to append).
    #[arg(long, value_name = "BODY")]
    pub mount: Option<String>,
    /// Model file holding the --mount body: its bodies, joints, loads, parameters and initial state come first.
    #[arg(long, value_name = "FILE", requires = "mount")]
    pub mount_file: Option<PathBuf>,
    /// Position of the URDF root frame in world (or in the mount body's mechanical frame), m.
    #[arg(long, value_name = "X,Y,Z", value_parser = parse_vec3, allow_hyphen_values = true)]
    pub at: Option<[f64; 3]>,
    /// Roll, pitch, yaw (rad, URDF convention) of the URDF root frame w.r.t. world or the mount body.
    #[arg(long, value_name = "R,P,Y", value_parser = parse_vec3, allow_hyphen_values = true)]
    pub rpy: Option<[f64; 3]>,
    /// Model name (snake_case); default: the robot name, or `<base>_with_<robot>` when mounted.
    #[arg(long)]
    pub name: Option<String>,
    /// Uniform gravity in the inertial frame, m/s^2 (default: none, or the mount file's).
    #[arg(long, value_name = "X,Y,Z", value_parser = parse_vec3, allow_hyphen_values = true)]
    pub gravity: Option<[f64; 3]>,
}

/// `x,y,z` as three finite numbers.
pub fn parse_vec3(s: &str) -> Result<[f64; 3], String> {
    let parts: Vec<&str> = s.split(',').map(str::trim).collect();
    if parts.len() != 3 {
        return Err(format!("expected three comma-separated numbers like 0.5,0,-0.1, got `{s}`"));
    }
    let mut v = [0.0; 3];
    for (slot, p) in v.iter_mut().zip(&parts) {
        let x: f64 = p.parse().map_err(|_| format!("`{p}` is not a number"))?;
        if !x.is_finite() {
            return Err(format!("`{p}` is not finite"));
        }
        *slot = x;
    }
    Ok(v)
}

/// Runs `eomgen import`; the exit status is failure on any error.
pub fn run(args: &ImportArgs) -> ExitCode {
    let mut stderr = std::io::stderr().lock();
    if let Some(name) = &args.name
        && !is_snake_case(name)
    {
        let _ = writeln!(stderr, "error: --name `{name}` is not snake_case (lowercase words joined by single underscores)");
        return ExitCode::FAILURE;
    }
    let mount = match &args.mount {
        None => None,
        Some(body) => {
            let base = match &args.mount_file {
                None => None,
                Some(path) => match load_file(path) {
                    Ok(model) => Some((model, path.display().to_string())),
                    Err(errors) => {
                        let _ = write!(stderr, "{}", super::render_diagnostic(&errors.report()));
                        return ExitCode::FAILURE;
                    }
                },
            };
            Some(Mount { body: body.clone(), base })
        }
    };
    let options = UrdfOptions {
        floating: args.floating,
        mount,
        at: args.at.unwrap_or([0.0; 3]),
        rpy: args.rpy.unwrap_or([0.0; 3]),
        name: args.name.clone(),
        gravity: args.gravity,
    };
    let imported = match import_urdf_file(&args.urdf, &options) {
        Ok(imported) => imported,
        Err(ImportError::Invalid { file, toml, errors }) => {
            let _ = writeln!(stderr, "error: {file}: the imported model does not validate:");
            let _ = write!(stderr, "{}", super::render_diagnostic(&errors.report()));
            let _ = writeln!(stderr, "(generated text: {} lines; fix the URDF values named above)", toml.lines().count());
            return ExitCode::FAILURE;
        }
        Err(e) => {
            let _ = writeln!(stderr, "error: {e}");
            return ExitCode::FAILURE;
        }
    };
    for note in &imported.notes {
        let _ = writeln!(stderr, "note: {note}");
    }
    match &args.output {
        Some(path) => {
            if let Err(e) = std::fs::write(path, &imported.toml) {
                let _ = writeln!(stderr, "error: cannot write {}: {e}", path.display());
                return ExitCode::FAILURE;
            }
            let m = &imported.model;
            let fragment = options.mount.as_ref().is_some_and(|m| m.base.is_none());
            let _ = writeln!(
                stderr,
                "wrote {}{}: {} bodies, {} joints, nq = {}, nv = {}, nu = {}",
                path.display(),
                if fragment { " (fragment; counts include the placeholder mount body)" } else { "" },
                m.bodies.len(),
                m.joints.len(),
                m.nq(),
                m.nv(),
                m.nu()
            );
        }
        None => {
            let _ = std::io::stdout().lock().write_all(imported.toml.as_bytes());
        }
    }
    ExitCode::SUCCESS
}
