//! The `feelgrasp` command line: a thin layer over the `feelgrasp` library.
//!
//! Each subcommand lives in `cmd/<name>.rs` with an `Args` struct (clap) and a
//! `run(args) -> anyhow::Result<()>`. The library never sees clap types.
//!
//! Exit codes: 0 success, 1 an internal failure, 2 bad input (a malformed
//! command line, file, field or value); see [`exit`].

mod cmd;
mod exit;
mod input;
mod output;
mod plots;

use std::process::ExitCode;

use clap::{Parser, Subcommand};

/// Plan, check and carry out grasps that feel an object.
#[derive(Parser)]
#[command(name = "feelgrasp", version, about, long_about = None)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Screw analysis, closure and quality of a grasp given as contacts (JSON).
    Quality(cmd::quality::QualityArgs),
    /// The hand: joints, taxels, FK/IK, workspace and collision space, URDF export.
    Hand(cmd::hand::HandArgs),
    /// Describe an object from its mesh: health, mass, class, topology, symmetry, necks, holes, patches, contact sites.
    Analyze(cmd::analyze::AnalyzeArgs),
    /// Plan grasps of an object for a goal (feel, hold, manipulate) and explain what eliminated the rest.
    Plan(Box<cmd::plan::PlanArgs>),
    /// Plan grasps to feel an object, carry them out against its mesh and report what the 63 taxels felt.
    Feel(Box<cmd::feel::FeelArgs>),
    /// Export a plan's grasps for other tools: MuJoCo scenes (mjcf).
    Export(cmd::export::ExportArgs),
    /// Plan every object of a manifest or folder, in parallel, resumable and shardable.
    Batch(Box<cmd::batch::BatchArgs>),
    /// Join the folders of batch shards into one.
    Merge(cmd::merge::MergeArgs),
    /// A long-running service: quality, analyze, plan, feel_update and hand_fk requests as JSON lines, on stdin/stdout or TCP.
    Serve(cmd::serve::ServeArgs),
    /// Write a plan as one self-contained 3-D HTML page: object, hand at each grasp, contacts, taxels, funnel.
    View(cmd::view::ViewArgs),
}

fn main() -> ExitCode {
    let cli = match Cli::try_parse() {
        Ok(cli) => cli,
        Err(err) => {
            // Help and version go to stdout with success; usage errors are bad input.
            let _ = err.print();
            return if err.use_stderr() {
                ExitCode::from(exit::BAD_INPUT)
            } else {
                ExitCode::SUCCESS
            };
        }
    };
    let result = match cli.command {
        Command::Quality(args) => cmd::quality::run(args),
        Command::Hand(args) => cmd::hand::run(args),
        Command::Analyze(args) => cmd::analyze::run(args),
        Command::Plan(args) => cmd::plan::run(*args),
        Command::Export(args) => cmd::export::run(args),
        Command::Feel(args) => cmd::feel::run(*args),
        Command::Batch(args) => cmd::batch::run(*args),
        Command::Merge(args) => cmd::merge::run(args),
        Command::Serve(args) => cmd::serve::run(args),
        Command::View(args) => cmd::view::run(args),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(err) => {
            eprintln!("feelgrasp: {err:#}");
            ExitCode::from(exit::code_for(&err))
        }
    }
}
