//! `trax`: render, check and benchmark the course's kernels on the TRaX simulator.

use std::process::ExitCode;

use clap::{Parser, Subcommand};
use trax_course::{bench, kernels, render};

/// The TRaX path-tracing course: run a step's kernel on the simulated TRaX machine.
///
/// With no command, `trax` renders the Cornell box with the most advanced step available
/// and writes out.png and out.exr in the current directory.
#[derive(Parser)]
#[command(name = "trax", version, after_help = "Run `trax <COMMAND> --help` for a command's flags.")]
struct Cli {
    #[command(subcommand)]
    command: Option<Command>,
}

#[derive(Subcommand)]
enum Command {
    /// Render a scene with a kernel; write PREFIX.png, PREFIX.exr and a statistics report
    Render(render::RenderArgs),
    /// Time a fixed workload (Cornell box, 512x512) and print camera samples/s and rays/s
    Bench(bench::BenchArgs),
    /// List the kernels `--step` accepts
    Steps,
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let outcome = match cli.command.unwrap_or(Command::Render(render::RenderArgs::default())) {
        Command::Render(args) => render::render(&args).map(|r| print!("{}", render::summary(&r))),
        Command::Bench(args) => bench::bench(&args).map(|r| print!("{}", bench::report(&args, &r))),
        Command::Steps => {
            for e in kernels::all() {
                let key = e.number.map_or(e.name.to_string(), |n| format!("{n:>2}  {}", e.name));
                println!("{key:<28} {}", e.summary);
            }
            Ok(())
        }
    };
    match outcome {
        Ok(()) => ExitCode::SUCCESS,
        Err(message) => {
            eprintln!("error: {message}");
            ExitCode::FAILURE
        }
    }
}
