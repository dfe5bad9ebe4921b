//! `trax`: render, check and benchmark the course's kernels on the TRaX simulator.

use std::process::ExitCode;
use std::sync::atomic::{AtomicBool, Ordering};

use clap::{Parser, Subcommand};
use trax_course::error::{EXIT_INTERRUPTED, EXIT_STATUS_HELP, EXIT_SUCCESS, Result};
use trax_course::{bench, course, kernels, merge, render, tonemap_cmd};

/// The TRaX path-tracing course: run a step's kernel on the simulated TRaX machine.
///
/// With no command, `trax` renders the Cornell box with Kajiya path tracing (step 05) at
/// 512x512 and 16 samples a pixel, and writes out.png and out.exr in the current directory.
#[derive(Parser)]
#[command(name = "trax", version, after_help = top_level_help())]
struct Cli {
    #[command(subcommand)]
    command: Option<Command>,
}

fn top_level_help() -> String {
    format!("Run `trax <COMMAND> --help` for a command's flags.\n\n{EXIT_STATUS_HELP}")
}

#[derive(Subcommand)]
enum Command {
    /// Render a scene with a kernel; write PREFIX.png, PREFIX.exr and a statistics report
    #[command(after_help = EXIT_STATUS_HELP)]
    Render(Box<render::RenderArgs>),
    /// Combine the accumulation files of `trax render --sample-range A..B` (ranges of the same
    /// render's samples, rendered apart) into the render of them all: PREFIX.accum, PREFIX.exr,
    /// PREFIX.se.exr and PREFIX.png, the bytes one render of those samples gives
    #[command(after_help = MERGE_HELP)]
    Merge(merge::MergeArgs),
    /// Time a fixed workload (Cornell box, 512x512, 64 samples a pixel, steps 05 and 06) and
    /// print camera samples/s and rays/s
    Bench(bench::BenchArgs),
    /// Tone map a linear EXR into a PNG (and, with --before, the same data clamped)
    Tonemap(tonemap_cmd::ToneMapArgs),
    /// List the kernels `--step` accepts
    Steps,
    #[cfg(feature = "instructor")]
    /// Write the student workspace: every step's solutions replaced by todo!() (those of steps
    /// 1 to N kept with --through N), the instructor's files left out
    #[command(after_help = EXIT_STATUS_HELP)]
    Release(course::release::ReleaseArgs),
    /// Run each step's tests and say where it stands: done (or done with its extra credit
    /// left), in progress, not started (the first function still todo!()), blocked by an
    /// earlier step, failing (the lowest-level failing test first), timed out or not compiling;
    /// with what to reread. Exit status 0 only when every step checked is done
    #[command(after_help = CHECK_HELP)]
    Check(course::check::CheckArgs),
    #[cfg(feature = "instructor")]
    /// Grade a submission step by step (each step with the reference solutions of the others),
    /// with the public and the hidden tests, each test file in a sandboxed process with limits;
    /// write results.json in Gradescope's format
    #[command(after_help = EXIT_STATUS_HELP)]
    Grade(Box<course::grade::GradeArgs>),
    #[cfg(feature = "instructor")]
    /// Make the lecture's figures (slides/figures.toml) as PNGs for slides/src/figures: every
    /// render seeded, every number printed on a figure measured by the run that draws it
    #[command(after_help = FIGURES_HELP)]
    Figures(course::figures::FiguresArgs),
}

#[cfg(feature = "instructor")]
const FIGURES_HELP: &str = "The same manifest, workspace and flags give the same bytes on every run, at any \
thread count. Errors on a figure are measured against the steps' reference images. Then `mdbook serve \
slides` shows the lecture with them.

Exit status: 0 every figure written, 1 a figure could not be made (the manifest's file and line named), \
2 a bad command line.";

const CHECK_HELP: &str = "Each step's tests run in a process of their own (cargo test -p STEP --locked), built \
first, then given --timeout seconds. A failing image check names the blocks that differ and the \
PNGs it wrote (the z-map: red where your render is brighter than the reference, blue where darker).

Statuses: done; done (extra credit left), every failing test hits a todo!() of extra credit; in \
progress, some of the step's functions written and passing, others still todo!(); not started; \
blocked by step NN, an earlier step's function still todo!() (or that step does not compile); \
failing, the lowest-level failing test first (the order of course.toml's test files), the others \
listed under it; timed out; does not compile. --watch checks the steps asked for again when a \
file of theirs is written, created, removed or renamed (reading one is no change).

Exit status: 0 every step checked is done (with or without its extra credit), 1 a step is not done \
(or the check could not run), 2 a bad command line.";

const MERGE_HELP: &str = "The files must come from the same render (scene files, kernel and its options, size, \
depth, epsilon, background, seed, --pass-samples, trax version: an error names the setting that differs), \
hold whole passes, and neither overlap nor leave a gap. The sums are integers (fixed point, 2^-64), so the \
order of the files and the --threads of each render change no bit. scripts/slurm-reference.sh renders the \
ranges as a Slurm job array and merges them.

Exit status: 0 merged, 1 a file cannot be read, is damaged, or does not fit the others, 2 a bad command line.";

/// Raised by the first Ctrl-C: the render stops after the current block and writes what its
/// finished passes hold. A second Ctrl-C ends the process at once.
static INTERRUPTED: AtomicBool = AtomicBool::new(false);

fn main() -> ExitCode {
    let cli = Cli::parse();
    let command = cli.command.unwrap_or_else(|| Command::Render(Box::new(render::RenderArgs::first_look())));
    match run(command) {
        // a render stopped by Ctrl-C writes what it has and says so, but did not finish
        Ok(()) if INTERRUPTED.load(Ordering::SeqCst) => ExitCode::from(EXIT_INTERRUPTED),
        Ok(()) => ExitCode::from(EXIT_SUCCESS),
        Err(e) => {
            eprintln!("error: {e}");
            // whatever failed after a Ctrl-C, the command was interrupted
            ExitCode::from(if INTERRUPTED.load(Ordering::SeqCst) { EXIT_INTERRUPTED } else { e.exit_status() })
        }
    }
}

fn run(command: Command) -> Result<()> {
    match command {
        Command::Render(args) if args.write_mem_file => print!("{}", render::write_mem_file(&args)?),
        Command::Render(args) => {
            let _ = ctrlc::set_handler(|| {
                if INTERRUPTED.swap(true, Ordering::SeqCst) {
                    std::process::exit(EXIT_INTERRUPTED as i32);
                }
                eprintln!("\ninterrupted: finishing the current block of pixels (Ctrl-C again to quit now)");
            });
            let r = render::render_with(&args, &INTERRUPTED)?;
            print!("{}", render::summary(&r));
        }
        Command::Merge(args) => print!("{}", merge::summary(&merge::run(&args)?, args.files.len())),
        Command::Bench(args) => print!("{}", bench::report_all(&args, &bench::bench(&args)?)),
        Command::Tonemap(args) => {
            let op = tonemap_cmd::tonemap_exr(&args)?;
            if let Some(before) = &args.before {
                println!("Wrote {} (clamped)", before.display());
            }
            println!("Wrote {} ({})", args.output.display(), tonemap_cmd::describe(&op));
        }
        #[cfg(feature = "instructor")]
        Command::Release(args) => print!("{}", course::release::run(&args)?),
        #[cfg(feature = "instructor")]
        Command::Grade(args) => print!("{}", course::grade::run(&args)?),
        #[cfg(feature = "instructor")]
        Command::Figures(args) => print!("{}", course::figures::run(&args)?),
        Command::Check(args) => {
            if !course::check::run(&args)? {
                std::process::exit(trax_course::error::EXIT_FAILURE as i32);
            }
        }
        Command::Steps => {
            for e in kernels::all() {
                let key = e.number.map_or(e.name.to_string(), |n| format!("{n:>2}  {}", e.name));
                println!("{key:<28} {}", e.summary);
            }
        }
    }
    Ok(())
}
