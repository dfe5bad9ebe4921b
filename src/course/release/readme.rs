//! The student README.

use super::*;

/// The student README: [`README_TEMPLATE`] with the steps, what each asks, and the solutions
/// handed out.
pub fn student_readme(plan: &Plan) -> String {
    let mut steps = String::from("| Step | Crate | The lesson | The lecture | Its tests |\n|---|---|---|---|---|\n");
    for s in &plan.steps {
        let _ = writeln!(
            steps,
            "| {:02} | `{}` | {} | {} | `cargo test -p {}` |",
            s.number,
            slash(&s.path),
            lesson(&s.title),
            lecture_cell(s),
            s.package
        );
    }
    let mut tasks = String::new();
    for s in &plan.steps {
        let removed: Vec<&Solution> = plan.removed.iter().filter(|r| r.step == s.number).collect();
        let _ = writeln!(tasks, "### Step {:02}: {}\n", s.number, lesson(&s.title));
        if s.number <= plan.through {
            let _ = writeln!(tasks, "Handed out: this step's solutions are in the code.\n");
            continue;
        }
        if removed.is_empty() {
            let _ = writeln!(tasks, "Nothing to write: read the lesson and run its tests.\n");
            continue;
        }
        for r in removed {
            // the marker's text if it has one, else what the doc comment says the function does
            let what = match (&r.block.task, r.doc.is_empty()) {
                (None, false) => r.doc.clone(),
                _ => r.block.task(),
            };
            let _ = writeln!(
                tasks,
                "- `{}` ({}:{}): {}",
                r.block.function,
                slash(&r.file),
                r.todo_line.unwrap_or(r.block.begin),
                what
            );
        }
        tasks.push('\n');
    }
    let kept = match plan.through {
        0 => "Every step's functions are yours to write.".to_string(),
        1 => {
            "Step 01's solutions are handed out: they are in the code; the later steps are yours to write.".to_string()
        }
        n => format!(
            "The solutions of steps 01 to {n:02} are handed out: they are in the code; the later steps are yours to write."
        ),
    };
    let rust_version = plan
        .text("Cargo.toml")
        .and_then(|m| m.lines().find_map(|l| l.trim().strip_prefix("rust-version")?.trim_start().strip_prefix('=')))
        .map_or("1.88".to_string(), |v| v.trim().trim_matches('"').to_string());
    README_TEMPLATE
        .replace("{{RUST_VERSION}}", &rust_version)
        .replace("{{STEPS}}", steps.trim_end())
        .replace("{{TASKS}}", tasks.trim_end())
        .replace("{{KEPT}}", &kept)
}

/// The README's cell of a step's lecture: each chapter's directory, linked to its first page
/// (the lesson's cell names the slides).
pub(super) fn lecture_cell(step: &Step) -> String {
    let chapters: Vec<String> = step
        .lecture
        .iter()
        .map(|c| {
            let dir = slash(c);
            format!("[`{dir}/`]({dir}/index.md)")
        })
        .collect();
    chapters.join(", ")
}

/// A lesson's title without its "Step NN: " and its final full stop.
pub(super) fn lesson(title: &str) -> String {
    let t = title.split_once(": ").filter(|(head, _)| head.starts_with("Step")).map_or(title, |(_, rest)| rest);
    t.trim_end_matches('.').to_string()
}
