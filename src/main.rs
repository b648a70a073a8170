//! `msmcts`: the command line of the Multi-Stage MCTS rearrangement planner (docs/MODEL.md,
//! *Command line*).
//!
//! Exit statuses (docs/MODEL.md, *Exit statuses*): 0 success, 1 no plan / invalid plan, 2 bad input
//! or usage.

mod bench;
mod demo;
mod error;
mod generate;
mod import;
mod plan;
mod render;
mod schema;
mod validate;

use std::process::ExitCode;

use clap::{Parser, Subcommand};

/// Multi-Stage MCTS rearrangement planning for cylinders in a front-open shelf.
///
/// Without a command, runs the demo.
#[derive(Debug, Parser)]
#[command(
    name = "msmcts",
    version,
    about,
    long_about = None,
    after_help = "Without a command, runs the demo. Exit status: 0 success, 1 no plan or an invalid plan, 2 bad input or usage."
)]
struct Cli {
    #[command(subcommand)]
    command: Option<Command>,
}

#[derive(Debug, Subcommand)]
enum Command {
    /// Plan an embedded hard instance of the paper's suite and print the plan beside its bounds.
    Demo(demo::DemoArgs),
    /// Plan one instance; the plan goes to --output, else stdout.
    Plan(plan::PlanArgs),
    /// Check a plan against the rules and print its metrics.
    Validate(validate::ValidateArgs),
    /// Instances of the paper's suite, or of the scaled suite (--scaled).
    Generate(generate::GenerateArgs),
    /// Draw a scene, or a plan step by step, as SVG.
    Render(render::RenderArgs),
    /// The paper's Table I (or a scaling sweep) over every planner, with validated plans; exit 1
    /// if any planner returned an invalid plan.
    Bench(bench::BenchArgs),
    /// Print the JSON Schema (draft 2020-12) of an instance file or a plan file.
    Schema(schema::SchemaArgs),
    /// Convert the MS-MCTS authors' test cases (RAW_DIR/test_N.txt) into instance files
    /// OUT_DIR/test_N.json.
    ImportAuthors(import::ImportArgs),
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let result = match &cli.command {
        None => demo::run(&demo::DemoArgs {
            svg: None,
            seed: 0,
            time_limit: 60.0,
        }),
        Some(Command::Demo(a)) => demo::run(a),
        Some(Command::Plan(a)) => plan::run(a),
        Some(Command::Validate(a)) => validate::run(a),
        Some(Command::Generate(a)) => generate::run(a),
        Some(Command::Render(a)) => render::run(a),
        Some(Command::Bench(a)) => bench::run(a),
        Some(Command::Schema(a)) => schema::run(a),
        Some(Command::ImportAuthors(a)) => import::run(a),
    };
    match result {
        Ok(code) => code,
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::from(2)
        }
    }
}
