//! `eomgen show MODEL [--format text|latex|markdown] [--only PART,..] [--symbolic PATHS|all] [--stats]`:
//! print the equations of motion with the symbolic parameters kept as
//! symbols, in canonical simplified form, as a person reads them.

use std::fmt::Write as _;
use std::path::PathBuf;
use std::process::ExitCode;

use clap::{Args, ValueEnum};

use crate::builder::override_symbolic;
use crate::derive::{DeriveOptions, Derived, ModelStats, derive_with};
use crate::model::{Model, load_file};
use crate::number_format::human;
use crate::report::equations::{self, Form, Part, Printed, Section};
use crate::report::names::Symbols;
use crate::symbolic::OpCounts;

/// Output format of `eomgen show`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum Format {
    /// Plain text: `2*m2*a2x*c2x*cos(q2)`.
    Text,
    /// LaTeX `align*` blocks (amsmath).
    Latex,
    /// Markdown with `$$` math blocks and tables.
    Markdown,
}

/// A part of the equations (`--only`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum Only {
    /// The mass matrix M(q).
    MassMatrix,
    /// The bias forces h(q, v).
    Bias,
    /// The generalized forces Q(q, v, u).
    Forces,
    /// qdot and the bodies' angular velocities.
    Kinematics,
}

impl From<Only> for Part {
    fn from(o: Only) -> Part {
        match o {
            Only::MassMatrix => Part::MassMatrix,
            Only::Bias => Part::Bias,
            Only::Forces => Part::Forces,
            Only::Kinematics => Part::Kinematics,
        }
    }
}

/// Arguments of `eomgen show`.
#[derive(Debug, Args)]
pub struct ShowArgs {
    /// Model file (TOML).
    #[arg(value_name = "MODEL")]
    pub model: PathBuf,
    /// Output format.
    #[arg(long, value_enum, default_value = "text")]
    pub format: Format,
    /// Show only these parts (comma separated); default: all of them.
    #[arg(long, value_enum, value_delimiter = ',')]
    pub only: Vec<Only>,
    /// Parameters that stay symbols, replacing the model's `[parameters] symbolic`:
    /// comma separated paths (`link1.mass,elbow.parent_point.x`), or `all` for every
    /// mass, CoM, inertia, joint point, spring and (when the model has gravity) gravity.
    #[arg(long, value_delimiter = ',', num_args = 0..)]
    pub symbolic: Option<Vec<String>>,
    /// Print the operation counts per function (direct vs recursive forward
    /// dynamics, M, h, inverse dynamics) and the cheaper route. Without
    /// `--only`, only the counts are printed.
    #[arg(long)]
    pub stats: bool,
    /// Print `M`, `h` and `Q` of the thesis's direct model (partial
    /// velocities, ch. 4) instead of CRBA's and RNEA's: the same equations
    /// (proved symbolically for the bundled models), derived the thesis's way.
    #[arg(long)]
    pub direct: bool,
}

/// Runs `eomgen show`; the exit status is failure on any error.
pub fn run(args: &ShowArgs) -> ExitCode {
    let mut model = match load_file(&args.model) {
        Ok(m) => m,
        Err(errors) => return super::output::model_errors(&errors),
    };
    if let Some(paths) = &args.symbolic {
        let paths = symbolic_paths(&model, paths);
        if let Err(errors) = override_symbolic(&mut model, &paths, &args.model.display().to_string()) {
            return super::output::model_errors(&errors);
        }
    }
    super::output::stdout(&show(&model, args))
}

/// The paths of a `--symbolic` list (`generate`, `show`, `report`): trimmed,
/// empty entries dropped, `all` for [`all_parameter_paths`].
pub fn symbolic_paths(model: &Model, paths: &[String]) -> Vec<String> {
    let paths: Vec<String> = paths.iter().map(|p| p.trim().to_owned()).filter(|p| !p.is_empty()).collect();
    if paths.iter().any(|p| p == "all") { all_parameter_paths(model) } else { paths }
}

/// Every mass, CoM, inertia, joint point and spring path of `model`, and
/// gravity when it is not zero (free space stays free of gravity terms).
pub fn all_parameter_paths(model: &Model) -> Vec<String> {
    let mut paths = Vec::new();
    for b in &model.bodies {
        paths.extend(["mass", "com", "inertia"].map(|f| format!("{}.{f}", b.name)));
    }
    for j in &model.joints {
        paths.extend(["parent_point", "child_point"].map(|f| format!("{}.{f}", j.name)));
        if j.spring.is_some() {
            paths.push(format!("{}.spring", j.name));
        }
    }
    if model.gravity.iter().any(|g| *g != 0.0) || model.central_gravity.is_some() {
        paths.push("gravity".into());
    }
    paths
}

/// The whole output of `eomgen show`.
pub fn show(model: &Model, args: &ShowArgs) -> String {
    let mut d = derive_with(model, &DeriveOptions { direct: args.direct, ..DeriveOptions::default() });
    d.use_direct_model();
    let symbols = Symbols::new(&d.model, &d.params);
    let mut out = String::new();
    let parts: Vec<Part> =
        if args.only.is_empty() { Part::ALL.to_vec() } else { args.only.iter().map(|&o| o.into()).collect() };
    let equations = !args.stats || !args.only.is_empty();
    header(&d, args.format, &mut out);
    if equations {
        legend(&symbols, args.format, &mut out);
        let sections = equations::sections(&mut d, &parts, &symbols);
        let form = if args.format == Format::Text { Form::Text } else { Form::Latex };
        let printed = equations::render(&d, &sections, &symbols, form);
        write_equations(&sections, &printed, args.format, &mut out);
    }
    if args.stats {
        write_stats(&d.stats(), args.format, &mut out);
    }
    out
}

fn header(d: &Derived, format: Format, out: &mut String) {
    let m = &d.model;
    let counts = format!("nq = {}, nv = {}, nu = {}, {} symbolic parameters", m.nq(), m.nv(), m.nu(), d.params.len());
    // The description is free text: one line, escaped for the format.
    let description = crate::text::lines(&m.description).join(" ");
    match format {
        Format::Text => {
            let _ = writeln!(out, "{}: {description}", m.name);
            let _ = writeln!(out, "{counts}\nM(q) vdot + h(q, v) = Q(q, v, u)\n");
        }
        Format::Latex => {
            let description = crate::text::latex_comment(&description);
            let _ = writeln!(out, "% {}: {description}\n% {counts}\n% M(q) \\dot v + h(q, v) = Q(q, v, u); needs amsmath\n", m.name);
        }
        Format::Markdown => {
            let description = crate::text::markdown(&description);
            let _ = writeln!(out, "# {}\n\n{description}\n\n{counts}. $M(q)\\,\\dot v + h(q, v) = Q(q, v, u)$.\n", m.name);
        }
    }
}

fn value(v: Option<f64>) -> String {
    v.map(human).unwrap_or_default()
}

fn legend(symbols: &Symbols, format: Format, out: &mut String) {
    match format {
        Format::Text => {
            out.push_str("Symbols:\n");
            let width = symbols.legend.iter().map(|r| r.name.text.len()).max().unwrap_or(0);
            for r in &symbols.legend {
                let v = r.value.map(|x| format!(" = {}", human(x))).unwrap_or_default();
                let _ = writeln!(out, "  {:width$}  {}{v} [{}]", r.name.text, r.meaning, r.unit);
            }
            out.push('\n');
        }
        Format::Latex => {
            out.push_str("% Symbols:\n");
            for r in &symbols.legend {
                let v = r.value.map(|x| format!(" = {}", human(x))).unwrap_or_default();
                let _ = writeln!(out, "%   {}  {}{v} [{}]", r.name.latex, r.meaning, r.unit);
            }
            out.push('\n');
        }
        Format::Markdown => {
            out.push_str("| symbol | meaning | value | unit |\n|---|---|---|---|\n");
            for r in &symbols.legend {
                let _ = writeln!(out, "| ${}$ | `{}` | {} | {} |", r.name.latex, r.meaning, value(r.value), r.unit);
            }
            out.push('\n');
        }
    }
}

fn write_equations(sections: &[Section], printed: &Printed, format: Format, out: &mut String) {
    for (s, entries) in sections.iter().zip(&printed.sections) {
        match format {
            Format::Text => {
                let _ = writeln!(out, "{}\n  {}", s.title, s.note);
                if entries.is_empty() {
                    out.push_str("  (all zero)\n");
                }
                for (label, rhs) in entries {
                    let _ = writeln!(out, "  {} = {rhs}", label.text);
                }
                out.push('\n');
            }
            Format::Latex | Format::Markdown => {
                let (open, close) =
                    if format == Format::Latex { ("\\begin{align*}", "\\end{align*}") } else { ("$$\n\\begin{aligned}", "\\end{aligned}\n$$") };
                if format == Format::Latex {
                    let _ = writeln!(out, "% {}\n% {}", s.title, s.note);
                } else {
                    let _ = writeln!(out, "## {}\n\n{}\n", s.title, s.note);
                }
                if entries.is_empty() {
                    out.push_str(if format == Format::Latex { "% (all zero)\n\n" } else { "All zero.\n\n" });
                    continue;
                }
                let _ = writeln!(out, "{open}");
                for (label, rhs) in entries {
                    let _ = writeln!(out, "{} &= {rhs} \\\\", label.latex);
                }
                let _ = writeln!(out, "{close}\n");
            }
        }
    }
    if printed.definitions.is_empty() {
        return;
    }
    match format {
        Format::Text => {
            out.push_str("where\n");
            for (name, rhs) in &printed.definitions {
                let _ = writeln!(out, "  {} = {rhs}", name.text);
            }
            out.push('\n');
        }
        Format::Latex | Format::Markdown => {
            let (open, close) =
                if format == Format::Latex { ("\\begin{align*}", "\\end{align*}") } else { ("$$\n\\begin{aligned}", "\\end{aligned}\n$$") };
            let _ = writeln!(out, "{}\n{open}", if format == Format::Latex { "% where" } else { "where" });
            for (name, rhs) in &printed.definitions {
                let _ = writeln!(out, "{} &= {rhs} \\\\", name.latex);
            }
            let _ = writeln!(out, "{close}\n");
        }
    }
}

/// Rows of the operation-count table: function, counts.
pub fn stats_rows(s: &ModelStats) -> [(&'static str, OpCounts); 5] {
    [
        ("M(q)", s.mass_matrix),
        ("h(q, v)", s.bias),
        ("forward dynamics, direct (M, h, Q, sparse LDL^T)", s.forward_direct),
        ("forward dynamics, recursive (articulated body)", s.forward_recursive),
        ("inverse dynamics (recursive Newton-Euler)", s.inverse_dynamics),
    ]
}

/// `direct` or `recursive`, by total operations (direct on ties, as [`Derived::cheaper_forward_route`]).
pub fn cheaper_route(s: &ModelStats) -> &'static str {
    if s.forward_recursive.total() < s.forward_direct.total() { "recursive" } else { "direct" }
}

fn write_stats(s: &ModelStats, format: Format, out: &mut String) {
    let rows = stats_rows(s);
    let route = format!(
        "cheaper forward dynamics: {} ({} vs {} operations, direct vs recursive)",
        cheaper_route(s),
        s.forward_direct.total(),
        s.forward_recursive.total()
    );
    match format {
        Format::Text => {
            out.push_str("Operation counts after common-subexpression elimination\n");
            let _ = writeln!(out, "  {:50} {:>7} {:>7} {:>5} {:>5} {:>5} {:>5} {:>8}", "function", "add", "mul", "div", "trig", "sqrt", "pow", "total");
            for (name, c) in rows {
                let _ = writeln!(
                    out,
                    "  {name:50} {:>7} {:>7} {:>5} {:>5} {:>5} {:>5} {:>8}",
                    c.add, c.mul, c.div, c.trig, c.sqrt, c.pow, c.total()
                );
            }
            let _ = writeln!(out, "  {route}");
        }
        Format::Latex => {
            out.push_str("% Operation counts after common-subexpression elimination\n\\begin{tabular}{lrrrrrrr}\n");
            out.push_str("function & add & mul & div & trig & sqrt & pow & total \\\\\n\\hline\n");
            for (name, c) in rows {
                let _ = writeln!(
                    out,
                    "{} & {} & {} & {} & {} & {} & {} & {} \\\\",
                    name.replace("^T", "$^T$"),
                    c.add, c.mul, c.div, c.trig, c.sqrt, c.pow, c.total()
                );
            }
            let _ = writeln!(out, "\\end{{tabular}}\n% {route}");
        }
        Format::Markdown => {
            out.push_str("## Operation counts\n\nAfter common-subexpression elimination.\n\n");
            out.push_str("| function | add | mul | div | trig | sqrt | pow | total |\n|---|--:|--:|--:|--:|--:|--:|--:|\n");
            for (name, c) in rows {
                let _ = writeln!(out, "| {name} | {} | {} | {} | {} | {} | {} | {} |", c.add, c.mul, c.div, c.trig, c.sqrt, c.pow, c.total());
            }
            let _ = writeln!(out, "\n{route}.");
        }
    }
}
