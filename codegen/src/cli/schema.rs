//! `eomgen schema [model|campaign]`: print the JSON Schema of model files or
//! campaign files (the same text as `docs/model.schema.json` and
//! `docs/campaign.schema.json`).

use std::io::Write;
use std::process::ExitCode;

use clap::{Args, ValueEnum};

use crate::schema::{SchemaKind, schema_text};

/// Arguments of `eomgen schema`.
#[derive(Debug, Args)]
pub struct SchemaArgs {
    /// Which file format.
    #[arg(value_enum, default_value = "model")]
    pub kind: Kind,
}

/// The file formats that have a schema.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum Kind {
    /// Model files.
    Model,
    /// Campaign files (Monte Carlo).
    Campaign,
}

/// Prints the schema to stdout.
pub fn run(args: &SchemaArgs) -> ExitCode {
    let kind = match args.kind {
        Kind::Model => SchemaKind::Model,
        Kind::Campaign => SchemaKind::Campaign,
    };
    match std::io::stdout().lock().write_all(schema_text(kind).as_bytes()) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: cannot write the schema: {e}");
            ExitCode::FAILURE
        }
    }
}
