//! `eomgen import robot.urdf -o model.toml [--floating | --mount BODY --mount-file bus.toml] [--at x,y,z] [--rpy r,p,y]`:
//! convert a URDF robot into a model file (see `crate::import::urdf` for the frame mapping).

use std::io::Write;
use std::path::PathBuf;
use std::process::ExitCode;

use clap::Args;

use crate::import::{ImportError, MimicMode, Mount, UrdfOptions, import_urdf_file};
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
    /// URDF <mimic> joints: `independent` (a coordinate of their own), `fixed` (locked at zero) or `refuse`.
    #[arg(long, value_enum, default_value_t = Mimic::Independent)]
    pub mimic: Mimic,
    /// Keep each link on a fixed joint with its own mass instead of lumping it into its moving parent.
    #[arg(long)]
    pub keep_fixed_links: bool,
    /// Folder holding ROS packages for `package://NAME/...` mesh paths (repeatable; tried before the URDF's folders).
    #[arg(long = "package-dir", value_name = "DIR")]
    pub package_dirs: Vec<PathBuf>,
}

/// `--mimic`: see [`MimicMode`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum Mimic {
    /// Keep mimic joints as independent joints (Pinocchio's default).
    Independent,
    /// Make mimic joints fixed at zero.
    Fixed,
    /// Refuse a URDF with mimic joints.
    Refuse,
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
    match import(args) {
        Ok(code) => code,
        Err(message) => {
            let _ = write!(std::io::stderr().lock(), "{message}");
            ExitCode::FAILURE
        }
    }
}

/// The import; `Err` holds what to print (ending in a newline).
fn import(args: &ImportArgs) -> Result<ExitCode, String> {
    if let Some(name) = &args.name
        && !is_snake_case(name)
    {
        return Err(format!("error: --name `{name}` is not snake_case (lowercase words joined by single underscores)\n"));
    }
    let options = urdf_options(args)?;
    let imported = match import_urdf_file(&args.urdf, &options) {
        Ok(imported) => imported,
        Err(ImportError::Invalid { file, toml, errors }) => {
            return Err(format!(
                "error: {file}: the imported model does not validate:\n{}(generated text: {} lines; fix the URDF values named above)\n",
                super::render_diagnostic(&errors.report()),
                toml.lines().count()
            ));
        }
        Err(e) => return Err(format!("error: {e}\n")),
    };
    let mut stderr = std::io::stderr().lock();
    for note in &imported.notes {
        let _ = writeln!(stderr, "note: {note}");
    }
    let Some(path) = &args.output else {
        if !imported.visuals.items.is_empty() {
            let _ = writeln!(stderr, "note: the robot's meshes go to MODEL.visuals.toml only with -o MODEL");
        }
        return Ok(super::output::stdout(&imported.toml));
    };
    std::fs::write(path, &imported.toml).map_err(|e| format!("error: cannot write {}: {e}\n", path.display()))?;
    if !imported.visuals.items.is_empty() {
        write_visuals(path, &imported, &args.urdf).map_err(|message| format!("error: {message}\n"))?;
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
    Ok(ExitCode::SUCCESS)
}

/// The importer's options from the command line (loading the `--mount-file` model).
fn urdf_options(args: &ImportArgs) -> Result<UrdfOptions, String> {
    let mount = match &args.mount {
        None => None,
        Some(body) => {
            let base = match &args.mount_file {
                None => None,
                Some(path) => match load_file(path) {
                    Ok(model) => Some((model, path.display().to_string())),
                    Err(errors) => return Err(super::render_diagnostic(&errors.report())),
                },
            };
            Some(Mount { body: body.clone(), base })
        }
    };
    Ok(UrdfOptions {
        floating: args.floating,
        mount,
        at: args.at.unwrap_or([0.0; 3]),
        rpy: args.rpy.unwrap_or([0.0; 3]),
        name: args.name.clone(),
        gravity: args.gravity,
        mimic: match args.mimic {
            Mimic::Independent => MimicMode::Independent,
            Mimic::Fixed => MimicMode::Fixed,
            Mimic::Refuse => MimicMode::Refuse,
        },
        keep_fixed_links: args.keep_fixed_links,
        package_dirs: args.package_dirs.clone(),
    })
}

/// Writes `NAME.visuals.toml` beside the model file `path` (read by `animate` and `simulate --animate`).
fn write_visuals(path: &std::path::Path, imported: &crate::import::Imported, urdf: &std::path::Path) -> Result<(), String> {
    let side = crate::viz::visuals_path(path);
    let header = format!(
        "Visual elements of {} (from {} by `eomgen import`): meshes and primitives in each body's\n\
         mechanical frame; read by `eomgen animate` and `simulate --animate` next to the model file.",
        path.display(),
        urdf.display()
    );
    let text = imported.visuals.to_toml(&header).map_err(|e| e.to_string())?;
    std::fs::write(&side, text).map_err(|e| format!("cannot write {}: {e}", side.display()))?;
    let meshes = imported.visuals.items.iter().filter(|v| matches!(v.geometry, crate::viz::Geometry::Mesh { .. })).count();
    eprintln!("wrote {}: {} visual elements ({meshes} meshes)", side.display(), imported.visuals.items.len());
    Ok(())
}
