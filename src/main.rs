//! `trax`: render, check and benchmark the course's kernels on the TRaX simulator.

use std::process::ExitCode;
use std::sync::atomic::{AtomicBool, Ordering};

use clap::{Parser, Subcommand};
use trax_course::{bench, kernels, render, tonemap_cmd};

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
    Render(Box<render::RenderArgs>),
    /// Time a fixed workload (Cornell box, 512x512, 64 samples a pixel, steps 05 and 06) and
    /// print camera samples/s and rays/s
    Bench(bench::BenchArgs),
    /// Tone map a linear EXR into a PNG (and, with --before, the same data clamped)
    Tonemap(tonemap_cmd::ToneMapArgs),
    /// List the kernels `--step` accepts
    Steps,
}

/// Raised by the first Ctrl-C: the render stops after the current block and writes what its
/// finished passes hold. A second Ctrl-C ends the process at once.
static INTERRUPTED: AtomicBool = AtomicBool::new(false);

/// The exit status of a render stopped by Ctrl-C (128 + SIGINT, as a shell reports it).
const EXIT_INTERRUPTED: u8 = 130;

fn main() -> ExitCode {
    let cli = Cli::parse();
    let outcome = match cli.command.unwrap_or_else(|| Command::Render(Box::default())) {
        Command::Render(args) => {
            let _ = ctrlc::set_handler(|| {
                if INTERRUPTED.swap(true, Ordering::SeqCst) {
                    std::process::exit(EXIT_INTERRUPTED as i32);
                }
                eprintln!("\ninterrupted: finishing the current block of pixels (Ctrl-C again to quit now)");
            });
            match render::render_with(&args, &INTERRUPTED) {
                Ok(r) => {
                    print!("{}", render::summary(&r));
                    if INTERRUPTED.load(Ordering::SeqCst) {
                        return ExitCode::from(EXIT_INTERRUPTED);
                    }
                    Ok(())
                }
                Err(message) if INTERRUPTED.load(Ordering::SeqCst) => {
                    eprintln!("error: {message}");
                    return ExitCode::from(EXIT_INTERRUPTED);
                }
                Err(message) => Err(message),
            }
        }
        Command::Bench(args) => bench::bench(&args).map(|r| print!("{}", bench::report_all(&args, &r))),
        Command::Tonemap(args) => tonemap_cmd::tonemap_exr(&args).map(|op| {
            if let Some(before) = &args.before {
                println!("Wrote {} (clamped)", before.display());
            }
            println!("Wrote {} ({})", args.output.display(), tonemap_cmd::describe(&op));
        }),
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
