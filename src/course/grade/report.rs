//! What grading shows a person: `DIR/report.html`, one page that opens offline in any browser
//! and reads well on a projector.
//!
//! - At the top, the grade and a table a step a row: the score of the run step by step (the
//!   student's step with the reference solutions of the others), the integrated run's (every
//!   step the student's own), and what went wrong with the step as a whole ("does not
//!   compile", "timed out"); then the sandbox line and the files the grader ignored.
//! - Then each step: its test files, each test with its status, score and message, and, for
//!   every image check that failed, the student's render, the reference and the z-map side by
//!   side. The run that counts comes first; the other one sits folded below it.
//! - The page is self-contained: the style and the one small script are inline, the pictures
//!   are embedded as `data:image/png;base64,...` URLs, and a Content Security Policy forbids
//!   anything else (no network, no other file), so the page is the same wherever it is opened.
//! - Every text that comes from the submission (test messages, compiler errors, file names) is
//!   escaped: a message holding `<script>` shows as text.
//! - Status is said in words (PASS, PARTIAL, FAIL) as well as in colour.
//! - The page depends only on the [`Graded`] value and the pictures' bytes: no clock, no host
//!   name, so the same grading gives the same page byte for byte.
//!
//! Once loaded, the page's script counts the pictures that decoded and records it on `<body>`
//! (`data-images-decoded="K/N"`, `data-ready="1"`), so that a headless browser's `--dump-dom`
//! tells a test whether every picture shows (`tests/grade_report.rs`).

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use super::rubric::{Integrated, Visibility};
use super::{Graded, GroupResult, StepResult, TestResult};
use crate::error::{Error, Result};

/// The file's name in the output folder.
pub const FILE_NAME: &str = "report.html";

/// Writes `DIR/report.html` (through a temporary file and a rename).
pub fn write(graded: &Graded, dir: &Path) -> Result<()> {
    let page = html(graded, dir);
    let path = dir.join(FILE_NAME);
    let tmp = dir.join(".report.html.tmp");
    std::fs::write(&tmp, page).map_err(|e| Error::failed(format!("{}: {e}", tmp.display())))?;
    std::fs::rename(&tmp, &path).map_err(|e| Error::failed(format!("{}: {e}", path.display())))?;
    Ok(())
}

/// The page for `graded`, whose output folder is `dir` (picture paths are shown relative to
/// it). A picture that cannot be read, or is not a PNG, is named in the page instead.
pub fn html(graded: &Graded, dir: &Path) -> String {
    let mut out = String::with_capacity(64 << 10);
    let title = format!("Grade of {}", graded.submission.display());
    let _ = write!(
        out,
        "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n\
         <meta http-equiv=\"Content-Security-Policy\" content=\"{CSP}\">\n\
         <meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\n\
         <title>{}</title>\n<style>{STYLE}</style>\n</head>\n<body>\n",
        escape(&title)
    );
    header(&mut out, graded);
    summary_table(&mut out, graded);
    notes(&mut out, graded);

    let integrated_counts = matches!(graded.rubric.integrated, Integrated::Score) && graded.integrated.is_some();
    for (k, step) in graded.per_step.iter().enumerate() {
        let other = graded.integrated.as_ref().and_then(|run| run.get(k));
        let _ = writeln!(out, "<section class=\"step\" id=\"step-{:02}\">", step.number);
        let _ = writeln!(
            out,
            "<h2>Step {:02}: {} <span class=\"points\">{}</span></h2>",
            step.number,
            escape(&step.name),
            points(step.score(), step.max_score())
        );
        let (first, first_name, second, second_name) = match other {
            Some(o) if integrated_counts => (o, "Integrated run (counts)", Some(step), "Step-by-step run"),
            Some(o) => (step, "Step-by-step run (counts)", Some(o), "Integrated run"),
            None => (step, "Step-by-step run (counts)", None, ""),
        };
        run_of_step(&mut out, first, first_name, dir);
        if let Some(second) = second {
            let _ = writeln!(
                out,
                "<details class=\"run\">\n<summary>{second_name}: {}</summary>",
                points(second.score(), second.max_score())
            );
            run_of_step(&mut out, second, second_name, dir);
            out.push_str("</details>\n");
        }
        out.push_str("</section>\n");
    }
    let _ = write!(
        out,
        "<footer>Graded in {:.1} s.</footer>\n<script>{SCRIPT}</script>\n</body>\n</html>\n",
        graded.seconds
    );
    out
}

/// No network and no file but the page itself: inline style and script, `data:` pictures.
const CSP: &str = "default-src 'none'; img-src data:; style-src 'unsafe-inline'; script-src 'unsafe-inline'";

/// Plain and large enough to read from the back of a lecture hall.
const STYLE: &str = "
:root { --pass: #0b6e2e; --pass-bg: #dcf5e3; --fail: #a3161a; --fail-bg: #fde2e1;
  --part: #7a4d00; --part-bg: #fff0c9; --line: #c9ccd1; --muted: #4a4f57; }
body { font: 18px/1.45 system-ui, -apple-system, 'Segoe UI', Roboto, 'DejaVu Sans', sans-serif;
  color: #16181c; background: #fff; margin: 0 auto; padding: 1.5rem 2rem 3rem; max-width: 78rem; }
h1 { font-size: 2rem; margin: 0 0 .25rem; }
h2 { font-size: 1.5rem; margin: 2.5rem 0 .75rem; padding-bottom: .25rem; border-bottom: 3px solid var(--line); }
h3 { font-size: 1.2rem; margin: 1.5rem 0 .5rem; }
h4 { font-size: 1.05rem; margin: 1rem 0 .5rem; }
.points { font-weight: normal; color: var(--muted); }
.grade { font-size: 1.35rem; margin: .25rem 0 1rem; }
.muted, footer { color: var(--muted); }
table { border-collapse: collapse; width: 100%; margin: .5rem 0 1rem; }
th, td { text-align: left; vertical-align: top; padding: .4rem .6rem; border-bottom: 1px solid var(--line); }
th { background: #f1f2f4; }
td.num, th.num { text-align: right; white-space: nowrap; font-variant-numeric: tabular-nums; }
tr.total td { font-weight: bold; border-top: 2px solid #16181c; }
.status { display: inline-block; min-width: 5.5em; text-align: center; font-weight: bold;
  border-radius: .3rem; padding: .05rem .4rem; border: 2px solid currentColor; white-space: nowrap; }
.pass { color: var(--pass); background: var(--pass-bg); }
.fail { color: var(--fail); background: var(--fail-bg); }
.partial { color: var(--part); background: var(--part-bg); }
.problem { color: var(--fail); font-weight: bold; }
pre { font: 15px/1.35 ui-monospace, 'DejaVu Sans Mono', Menlo, Consolas, monospace; white-space: pre-wrap;
  overflow-wrap: anywhere; margin: 0; }
pre.block { background: #f6f7f9; border-left: 4px solid var(--fail); padding: .5rem .75rem; margin: .5rem 0; }
details.run { margin: 1rem 0; padding: .25rem .75rem; border: 1px solid var(--line); border-radius: .4rem; }
details.run > summary { cursor: pointer; font-weight: bold; padding: .25rem 0; }
.check { margin: 1rem 0 1.5rem; }
.pictures { display: flex; flex-wrap: wrap; gap: 1rem; }
figure { margin: 0; flex: 1 1 16rem; max-width: 24rem; }
figure img { width: 100%; height: auto; image-rendering: pixelated; border: 1px solid var(--line); background: #000; }
figcaption { font-size: .95rem; color: var(--muted); overflow-wrap: anywhere; }
figcaption b { color: #16181c; }
ul.files { columns: 2; }
footer { margin-top: 3rem; border-top: 1px solid var(--line); padding-top: .5rem; }
";

/// Runs once the page and its pictures have loaded: records on `<body>` how many pictures
/// decoded, for a headless browser's `--dump-dom`.
const SCRIPT: &str = "
window.addEventListener('load', function () {
  var images = Array.prototype.slice.call(document.images);
  var decoded = images.filter(function (img) { return img.complete && img.naturalWidth > 0; }).length;
  document.body.setAttribute('data-images-decoded', decoded + '/' + images.length);
  document.body.setAttribute('data-ready', '1');
});
";

/// The title and the grade.
fn header(out: &mut String, graded: &Graded) {
    let _ = writeln!(out, "<h1>Grade of <code>{}</code></h1>", escape(&graded.submission.display().to_string()));
    let counted = match graded.rubric.integrated {
        Integrated::Score if graded.integrated.is_some() => "the integrated run (every step the student's own)",
        _ => "step by step (each step with the reference solutions of the others)",
    };
    let total = graded.rubric.total();
    let _ = writeln!(
        out,
        "<p class=\"grade\">{} <strong>{}</strong> <span class=\"muted\">&mdash; the score counts {counted}.</span></p>",
        badge(graded.score(), total),
        points(graded.score(), total)
    );
}

/// A row a step: the scores of both runs and what went wrong.
fn summary_table(out: &mut String, graded: &Graded) {
    let integrated = graded.integrated.as_ref();
    out.push_str(
        "<table class=\"summary\">\n<thead><tr><th>Step</th><th>Status</th><th class=\"num\">Step by step</th>",
    );
    if integrated.is_some() {
        out.push_str("<th class=\"num\">Integrated</th>");
    }
    out.push_str("<th>Problems</th><th class=\"num\">Build + tests</th></tr></thead>\n<tbody>\n");
    for (k, step) in graded.per_step.iter().enumerate() {
        let other = integrated.and_then(|run| run.get(k));
        let _ = write!(
            out,
            "<tr><td><a href=\"#step-{:02}\">{:02} {}</a></td><td>{}</td><td class=\"num\">{}</td>",
            step.number,
            step.number,
            escape(&step.name),
            badge(step.score(), step.max_score()),
            points(step.score(), step.max_score())
        );
        if integrated.is_some() {
            let cell = other.map_or_else(|| "&mdash;".to_string(), |o| points(o.score(), o.max_score()));
            let _ = write!(out, "<td class=\"num\">{cell}</td>");
        }
        let mut problems = problems_of(step);
        if let Some(o) = other {
            // the integrated run's own problems, not those the step-by-step run had already
            let own: Vec<String> = problems_of(o).into_iter().filter(|p| !problems.contains(p)).collect();
            problems.extend(own.into_iter().map(|p| format!("integrated: {p}")));
        }
        let problems = if problems.is_empty() {
            "<span class=\"muted\">none</span>".to_string()
        } else {
            problems.iter().map(|p| escape(p)).collect::<Vec<_>>().join("<br>")
        };
        let _ = writeln!(
            out,
            "<td>{problems}</td><td class=\"num\">{:.1} s + {:.1} s</td></tr>",
            step.build_seconds, step.test_seconds
        );
    }
    let per_step: f64 = graded.per_step.iter().map(StepResult::score).sum();
    let total = graded.rubric.total();
    let _ = write!(
        out,
        "<tr class=\"total\"><td>Total</td><td>{}</td><td class=\"num\">{}</td>",
        badge(per_step, total),
        points(per_step, total)
    );
    if let Some(run) = integrated {
        let _ = write!(out, "<td class=\"num\">{}</td>", points(run.iter().map(StepResult::score).sum(), total));
    }
    out.push_str("<td></td><td></td></tr>\n</tbody>\n</table>\n");
}

/// The first line of what went wrong with a step, or with each of its test files.
fn problems_of(step: &StepResult) -> Vec<String> {
    if let Some(p) = &step.problem {
        return vec![p.lines().next().unwrap_or("").to_string()];
    }
    step.groups
        .iter()
        .filter_map(|g| g.problem.as_ref().map(|p| format!("{}: {}", g.group.file, p.lines().next().unwrap_or(""))))
        .collect()
}

/// The sandbox line, the test files the rubric gives no points, and the ignored files.
fn notes(out: &mut String, graded: &Graded) {
    let note = graded.sandbox.trim();
    let note = note.strip_prefix("sandbox: ").unwrap_or(note);
    // "none: ..." or "none (--unsandboxed): ...": the student's code ran with the grader's rights
    let class = if note.starts_with("none") { " class=\"problem\"" } else { "" };
    let _ = writeln!(out, "<p><strong>Sandbox:</strong> <span{class}>{}</span></p>", escape(note));
    if !graded.rubric.unlisted.is_empty() {
        let _ = writeln!(
            out,
            "<p><strong>Test files worth no points in the rubric:</strong> {}</p>",
            escape(&graded.rubric.unlisted.join(", "))
        );
    }
    if graded.ignored.is_empty() {
        out.push_str("<p><strong>Ignored files:</strong> none (only <code>steps/*/src/**</code> is graded).</p>\n");
    } else {
        let _ = writeln!(
            out,
            "<p><strong>Ignored files</strong> ({}; only <code>steps/*/src/**</code> is graded):</p>\n<ul class=\"files\">",
            graded.ignored.len()
        );
        for file in &graded.ignored {
            let _ = writeln!(out, "<li><code>{}</code></li>", escape(file));
        }
        out.push_str("</ul>\n");
    }
    if !graded.refused.is_empty() {
        let _ = writeln!(
            out,
            "<p><strong class=\"problem\">Refused files</strong> ({}; not taken for their name or kind):</p>\n<ul class=\"files\">",
            graded.refused.len()
        );
        for (file, why) in &graded.refused {
            let _ = writeln!(out, "<li><code>{}</code>: {}</li>", escape(file), escape(why));
        }
        out.push_str("</ul>\n");
    }
}

/// One run of one step: its problem, then each test file.
fn run_of_step(out: &mut String, step: &StepResult, run_name: &str, dir: &Path) {
    let _ = writeln!(
        out,
        "<p class=\"muted\">{run_name}: built in {:.1} s, tests ran {:.1} s.</p>",
        step.build_seconds, step.test_seconds
    );
    if let Some(problem) = &step.problem {
        let _ = writeln!(out, "<pre class=\"block\">{}</pre>", escape(problem));
        // every group holds the same message: list their points only
        let files: Vec<String> = step
            .groups
            .iter()
            .map(|g| format!("{}.rs ({})", g.group.file, points(g.score(), g.group.points)))
            .collect();
        if !files.is_empty() {
            let _ = writeln!(out, "<p>Not run: {}.</p>", escape(&files.join(", ")));
        }
        return;
    }
    for group in &step.groups {
        group_section(out, group, dir);
    }
}

/// A test file: its tests in a table, then the pictures of its failed image checks.
fn group_section(out: &mut String, group: &GroupResult, dir: &Path) {
    let kind = if group.group.hidden_test { "grading test" } else { "public test" };
    let _ = writeln!(
        out,
        "<h3>{}.rs <span class=\"points\">{kind}, {}, visibility {}, {:.1} s</span></h3>",
        escape(&group.group.file),
        points(group.score(), group.group.points),
        visibility(group.group.visibility),
        group.seconds
    );
    if let Some(problem) = &group.problem {
        let _ = writeln!(out, "<p class=\"problem\">The test file {}</p>", escape(problem));
    }
    out.push_str("<table class=\"tests\">\n<thead><tr><th>Status</th><th>Test</th><th class=\"num\">Score</th><th>Message</th></tr></thead>\n<tbody>\n");
    for test in &group.tests {
        test_row(out, test);
    }
    out.push_str("</tbody>\n</table>\n");
    pictures(out, &group.images, dir);
}

fn test_row(out: &mut String, test: &TestResult) {
    let status = if test.passed {
        "<span class=\"status pass\">&#10004; PASS</span>"
    } else {
        "<span class=\"status fail\">&#10008; FAIL</span>"
    };
    let message = if test.output.trim().is_empty() {
        String::new()
    } else {
        format!("<pre>{}</pre>", escape(test.output.trim_end()))
    };
    let _ = writeln!(
        out,
        "<tr><td>{status}</td><td>{}</td><td class=\"num\">{}</td><td>{message}</td></tr>",
        escape(&test.name),
        points(test.score, test.max_score)
    );
}

/// The pictures of a test file's failed image checks, a row per check (the pictures of one
/// check share a folder): the student's render, the reference, the z-map, then anything else.
fn pictures(out: &mut String, images: &[PathBuf], dir: &Path) {
    let mut checks: Vec<(PathBuf, Vec<&PathBuf>)> = Vec::new();
    for image in images {
        let folder = image.parent().map(Path::to_path_buf).unwrap_or_default();
        match checks.iter_mut().find(|(f, _)| *f == folder) {
            Some((_, list)) => list.push(image),
            None => checks.push((folder, vec![image])),
        }
    }
    for (folder, mut list) in checks {
        list.sort_by_key(|p| (picture_rank(p), (*p).clone()));
        let check = folder.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
        let _ = writeln!(
            out,
            "<div class=\"check\">\n<h4>Image check <code>{}</code> failed</h4>\n<p class=\"muted\">The z-map colours each block by its z-score: \
             red where the student's render is brighter than the reference, blue where it is darker, black where they agree \
             (full colour at the check's threshold), white where the render is not a number.</p>\n<div class=\"pictures\">",
            escape(&check)
        );
        for image in list {
            let shown = image.strip_prefix(dir).unwrap_or(image).display().to_string();
            let label = picture_label(image);
            match std::fs::read(image) {
                Ok(bytes) if bytes.starts_with(b"\x89PNG\r\n\x1a\n") => {
                    let _ = writeln!(
                        out,
                        "<figure><img alt=\"{}\" src=\"data:image/png;base64,{}\"><figcaption><b>{}</b> {}</figcaption></figure>",
                        escape(label),
                        base64(&bytes),
                        escape(label),
                        escape(&shown)
                    );
                }
                read => {
                    let why = match read {
                        Ok(_) => "not a PNG".to_string(),
                        Err(e) => e.to_string(),
                    };
                    let _ = writeln!(
                        out,
                        "<figure><p class=\"problem\">{} missing: {} ({})</p></figure>",
                        escape(label),
                        escape(&shown),
                        escape(&why)
                    );
                }
            }
        }
        out.push_str("</div>\n</div>\n");
    }
}

/// The order of a check's pictures: the student's, the reference, the z-map, the rest.
fn picture_rank(path: &Path) -> usize {
    match path.file_name().and_then(|n| n.to_str()) {
        Some("student.png") => 0,
        Some("reference.png") => 1,
        Some("z-map.png") => 2,
        _ => 3,
    }
}

fn picture_label(path: &Path) -> &'static str {
    match picture_rank(path) {
        0 => "The student's render",
        1 => "The reference",
        2 => "The z-map",
        _ => "Picture",
    }
}

fn visibility(v: Visibility) -> &'static str {
    match v {
        Visibility::Visible => "visible",
        Visibility::Hidden => "hidden",
        Visibility::AfterDueDate => "after the due date",
        Visibility::AfterPublished => "after publishing",
    }
}

/// `2.5 / 4` (scores to two decimals, trailing zeros dropped).
fn points(score: f64, max: f64) -> String {
    format!("{} / {}", number(score), number(max))
}

fn number(x: f64) -> String {
    let s = format!("{:.2}", (x * 100.0).round() / 100.0);
    let s = s.trim_end_matches('0').trim_end_matches('.');
    if s == "-0" { "0".to_string() } else { s.to_string() }
}

/// PASS for full marks, FAIL for none, PARTIAL between; in words and in colour.
fn badge(score: f64, max: f64) -> &'static str {
    if score >= max - 1e-9 {
        "<span class=\"status pass\">&#10004; PASS</span>"
    } else if score <= 1e-9 {
        "<span class=\"status fail\">&#10008; FAIL</span>"
    } else {
        "<span class=\"status partial\">&#9680; PARTIAL</span>"
    }
}

/// `text` safe inside an element or a quoted attribute.
pub fn escape(text: &str) -> String {
    let mut out = String::with_capacity(text.len());
    for c in text.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            '\'' => out.push_str("&#39;"),
            c => out.push(c),
        }
    }
    out
}

/// Standard base64 (RFC 4648, section 4: `A-Z a-z 0-9 + /`, padded with `=`).
pub fn base64(bytes: &[u8]) -> String {
    const ALPHABET: &[u8; 64] = b"ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    let mut out = String::with_capacity(bytes.len().div_ceil(3) * 4);
    for chunk in bytes.chunks(3) {
        let b = [chunk[0], chunk.get(1).copied().unwrap_or(0), chunk.get(2).copied().unwrap_or(0)];
        let n = (u32::from(b[0]) << 16) | (u32::from(b[1]) << 8) | u32::from(b[2]);
        for k in 0..4 {
            if k <= chunk.len() {
                out.push(ALPHABET[((n >> (18 - 6 * k)) & 63) as usize] as char);
            } else {
                out.push('=');
            }
        }
    }
    out
}
