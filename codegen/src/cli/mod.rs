//! The `eomgen` command line: one file per subcommand, dispatched here.
#![warn(missing_docs)]
// Argument docs are also `--help` text, where `<model name>` is a placeholder, not HTML.
#![allow(rustdoc::invalid_html_tags)]

use std::process::ExitCode;

use clap::{Parser, Subcommand};

pub mod animate;
pub mod campaign;
pub mod check;
pub mod eval;
pub mod generate;
pub mod import;
pub mod nonfinite;
pub mod output;
pub mod params;
pub mod plot;
pub mod report;
pub mod schema;
pub mod show;
pub mod simulate;

/// Exact multibody spacecraft equations of motion, derived symbolically and emitted as Rust.
#[derive(Debug, Parser)]
#[command(name = "eomgen", version, about)]
pub struct Cli {
    /// The subcommand to run.
    #[command(subcommand)]
    pub command: Command,
}

/// The subcommands.
#[derive(Debug, Subcommand)]
pub enum Command {
    /// Validate model files and print a summary of each (bodies, joints, state, inputs, mass properties).
    Check(check::CheckArgs),
    /// Derive a model and print its Rust module (implements `eomgen_runtime::Dynamics`).
    Generate(generate::GenerateArgs),
    /// Evaluate M, h, Q, vdot, qdot, energies and momenta at one state (interpreted); print JSON.
    Eval(eval::EvalArgs),
    /// Convert a URDF robot into a model file, optionally mounted on a body of another model.
    Import(import::ImportArgs),
    /// Simulate a model file from its `[initial]` state (interpreted, no compiling); write trajectory.csv, print drifts.
    Simulate(simulate::SimulateArgs),
    /// Plot a trajectory CSV: attitude, rates, joint angles, energy and momentum drift (PNG and SVG).
    Plot(plot::PlotArgs),
    /// Animate a trajectory CSV: animated glTF (`animation.glb`) and a WebGL viewer (`viewer.html`).
    Animate(animate::AnimateArgs),
    /// Print the equations of motion (M, h, Q, kinematics) with symbolic parameters, as a person reads them.
    Show(show::ShowArgs),
    /// Write DIR/index.html: topology, parameters, state layout, op counts, equations in MathML.
    Report(report::ReportArgs),
    /// Print the JSON Schema of model files (or campaign files) for editors' completion and checks.
    Schema(schema::SchemaArgs),
    /// Monte Carlo campaign: dispersed runs on all cores, sharded or as a Slurm array job; `campaign merge DIR` combines shards.
    Campaign(campaign::CampaignArgs),
}

/// Parses the command line and runs the subcommand.
pub fn main() -> ExitCode {
    let cli = Cli::parse();
    match cli.command {
        Command::Check(args) => check::run(&args),
        Command::Plot(args) => plot::run(&args),
        Command::Animate(args) => animate::run(&args),
        Command::Generate(args) => generate::run(&args),
        Command::Eval(args) => eval::run(&args),
        Command::Import(args) => import::run(&args),
        Command::Simulate(args) => simulate::run(&args),
        Command::Show(args) => show::run(&args),
        Command::Report(args) => report::run(&args),
        Command::Schema(args) => schema::run(&args),
        Command::Campaign(args) => campaign::run(&args),
    }
}

/// Creates the output directory `dir` (`-o DIR`) if needed; an existing
/// file in its place is named as such, not as "File exists".
pub fn output_dir(dir: &std::path::Path) -> Result<(), String> {
    if dir.exists() && !dir.is_dir() {
        return Err(format!("{} exists and is not a directory; -o names the output directory", dir.display()));
    }
    std::fs::create_dir_all(dir).map_err(|e| format!("cannot create the directory {}: {e}", dir.display()))
}

/// Renders a diagnostic with miette's graphical handler (colour only on a terminal
/// and without `NO_COLOR`).
pub fn render_diagnostic(diagnostic: &dyn miette::Diagnostic) -> String {
    use std::io::IsTerminal;
    let color = std::io::stderr().is_terminal() && std::env::var_os("NO_COLOR").is_none();
    let theme = if color {
        miette::GraphicalTheme::unicode()
    } else {
        miette::GraphicalTheme::unicode_nocolor()
    };
    let handler = miette::GraphicalReportHandler::new_themed(theme);
    let mut out = String::new();
    match handler.render_report(&mut out, diagnostic) {
        Ok(()) => out,
        Err(_) => diagnostic.to_string(),
    }
}
