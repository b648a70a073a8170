//! `msmcts schema instance|plan`: prints the JSON Schema (draft 2020-12) of an instance file or
//! of a plan file (docs/MODEL.md, *File formats*). The schemas are the files under `docs/schema/`,
//! embedded at build time.

use std::process::ExitCode;

use clap::{Args, ValueEnum};

use crate::error::{self, CliError};

/// The instance schema, `docs/schema/instance.json`.
pub const INSTANCE: &str = include_str!("../docs/schema/instance.json");

/// The plan schema, `docs/schema/plan.json`.
pub const PLAN: &str = include_str!("../docs/schema/plan.json");

/// Which schema to print.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum Which {
    /// The instance file: the shelf, the robot and the objects' starts and goals.
    Instance,
    /// The plan file: `solved`, the actions, and the metrics or the reason.
    Plan,
}

/// Options of `msmcts schema`.
#[derive(Debug, Args)]
pub struct SchemaArgs {
    /// The file format whose schema to print.
    #[arg(value_enum, value_name = "FORMAT")]
    pub which: Which,
}

/// The text of a schema.
pub fn text(which: Which) -> &'static str {
    match which {
        Which::Instance => INSTANCE,
        Which::Plan => PLAN,
    }
}

/// Runs `msmcts schema`.
pub fn run(args: &SchemaArgs) -> Result<ExitCode, CliError> {
    error::print(text(args.which));
    Ok(ExitCode::SUCCESS)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn both_schemas_are_json_objects_of_draft_2020_12() {
        for which in [Which::Instance, Which::Plan] {
            let v: serde_json::Value = serde_json::from_str(text(which)).expect("schema is JSON");
            assert_eq!(
                v["$schema"], "https://json-schema.org/draft/2020-12/schema",
                "{which:?}"
            );
        }
    }
}
