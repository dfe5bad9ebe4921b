//! Makes the reference images the steps ship (`steps/NN-name/references/NAME.{mean,se}.exr`)
//! with the reference solutions' kernels, as `trax_testkit::references::REFERENCES` lists them:
//!
//! ```sh
//! cargo run --release -p trax-catalogue --bin make-references                 # all of them
//! cargo run --release -p trax-catalogue --bin make-references -- --only NAME  # one (repeatable)
//! ```
//!
//! Renders are deterministic, so running it again writes the same files. For each image it
//! prints the time it took, the files' size, and what the step's check can detect with it (at
//! the level 0.01 for the check alone; the catalogue's tests assert it at the step's level).

use std::process::ExitCode;
use std::time::Instant;

use trax_catalogue::references::kernel_of;
use trax_testkit::image_check::Estimate;
use trax_testkit::references::REFERENCES;

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let mut only = Vec::new();
    let mut k = 0;
    while k < args.len() {
        match args[k].as_str() {
            "--only" if k + 1 < args.len() => {
                only.push(args[k + 1].clone());
                k += 2;
            }
            "-h" | "--help" => {
                println!("make-references [--only NAME]...: the reference images of trax_testkit::references");
                return ExitCode::SUCCESS;
            }
            other => {
                eprintln!("error: unknown argument {other} (make-references [--only NAME]...)");
                return ExitCode::from(2);
            }
        }
    }
    if let Some(name) = only.iter().find(|n| !REFERENCES.iter().any(|r| r.name == n.as_str())) {
        let names: Vec<_> = REFERENCES.iter().map(|r| r.name).collect();
        eprintln!("error: no reference image {name} (there are {})", names.join(", "));
        return ExitCode::from(2);
    }
    for r in REFERENCES.iter().filter(|r| only.is_empty() || only.iter().any(|n| n == r.name)) {
        let start = Instant::now();
        let reference = r.render(&r.reference, kernel_of(r.name));
        let dir = r.dir();
        if let Err(e) = reference.save(&dir, r.name) {
            eprintln!("error: {e}");
            return ExitCode::from(1);
        }
        let bytes: u64 = [Estimate::mean_path(&dir, r.name), Estimate::se_path(&dir, r.name)]
            .iter()
            .map(|p| std::fs::metadata(p).map_or(0, |m| m.len()))
            .sum();
        let predicted = r.predicted(&reference, 0.01);
        let detectable = predicted.detectable().map_or("every block black".into(), |d| d.to_string());
        println!(
            "{}: {} samples a pixel in {:.1} s, {bytes} bytes in {}; the check {detectable}",
            r.name,
            r.reference.total(),
            start.elapsed().as_secs_f64(),
            dir.display()
        );
    }
    ExitCode::SUCCESS
}
