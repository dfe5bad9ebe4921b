//! Solutions that would leak: no line of a removed solution in a released file.

use super::*;

/// Words that say nothing of a solution on their own.
pub(super) const KEYWORDS: &[&str] = &[
    "_", "as", "break", "const", "continue", "crate", "else", "enum", "Err", "false", "fn", "for", "if", "impl", "in",
    "let", "loop", "match", "mod", "move", "mut", "None", "Ok", "pub", "ref", "return", "self", "Self", "Some",
    "static", "struct", "super", "true", "type", "use", "where", "while",
];

/// Whether a line of a solution is too plain to give anything away: once keywords and
/// punctuation are set aside, at most one word or number is left (`}`, `} else {`, `loop {`,
/// `break;`, `result`, `return Vec3::ZERO;`, `for _ in 0..n {`, `Some(x)`).
pub fn is_trivial(line: &str) -> bool {
    line.split(|c: char| !(c.is_alphanumeric() || c == '_' || c == ':' || c == '.'))
        .map(|w| w.trim_matches([':', '.']))
        .filter(|w| !w.is_empty() && !KEYWORDS.contains(w))
        .count()
        <= 1
}

/// A line with its blanks at both ends dropped and each run of blanks inside made one space.
pub fn normalise_line(line: &str) -> String {
    line.split_whitespace().collect::<Vec<_>>().join(" ")
}

/// Lines a solution shares with the given code because that is how the course's API is used:
/// each gives nothing away (it names a value every kernel needs, the way the given kernels and
/// the tests get it), so it is as trivial as a lone `}` and may appear in the release. Every
/// other line of a removed solution, trivial ones aside ([`is_trivial`]), is a leak wherever it
/// appears. An entry is a line with its blanks normalised ([`normalise_line`]); the tests hold
/// every entry to be in a solution of the course, so the list cannot outgrow the solutions.
pub const SHARED_LINES: &[&str] = &[
    // the camera ray through an image-plane point, as every kernel makes it
    "let ray = ctx.camera().make_ray(x, y);",
    // the header's samples a pixel
    "let n = ctx.num_samples();",
    // a surface's material, and its diffuse colour
    "let material = ctx.material(hit.material);",
    "let kd = ctx.material_kd(hit.material);",
    // step 01's given shading (which step 05's direct light reuses)
    "let n = facing_normal(hit, ray);",
    "let p = offset_point(ctx, ray, hit.t, n);",
    "let d2 = to_light.length_squared();",
    // a random point of the pixel from step 01, as step 02's given splatting kernel takes it
    "let (x, y) = random_sample(ctx, px);",
    // a running sum
    "let mut sum = 0.0;",
    // a loop over a pixel's k x k strata (the tests draw every stratum too)
    "for index in 0..k * k {",
    // a match arm naming a filter's fields
    "Filter::Gaussian { radius, sigma } => {",
    // Snell's law past the critical angle (the tests' oracle has its own, in Fresnel's sine form)
    "if sin_t >= 1.0 {",
];

/// A released line matches a solution's line when they are equal, blanks aside, or, in a
/// comment or a file that is not Rust, when it holds the solution's line (a line of 16
/// characters or more) anywhere: a solution quoted in a doc comment or a README.
pub(super) const QUOTED_MIN: usize = 16;

/// Whether a normalised line of a solution may appear in the release: trivial
/// ([`is_trivial`]) or one of the [`SHARED_LINES`].
pub(super) fn may_appear(line: &str) -> bool {
    line.is_empty() || is_trivial(line) || SHARED_LINES.contains(&line)
}

/// An error for each line of a removed solution that a released file holds (trivial and
/// [`SHARED_LINES`] aside), naming the file's line (in the workspace, [`Plan::origin`]) and the
/// solution's. Lines of kept solutions
/// (with `--through`) are not searched: a step handed out may share lines with a later one.
pub(super) fn leaks(plan: &Plan) -> Vec<String> {
    // each removed solution's lines that must not appear, with their line in the source
    let mut by_line: HashMap<String, Vec<(&Solution, usize)>> = HashMap::new();
    for s in &plan.removed {
        for (k, l) in s.lines.iter().enumerate() {
            let line = normalise_line(l);
            // an anchor line is the slides', not the solution's: the release keeps it
            if !may_appear(&line) && !is_anchor_line(l) {
                by_line.entry(line).or_default().push((s, s.block.begin + 1 + k));
            }
        }
    }
    let long: Vec<(&str, &(&Solution, usize))> = by_line
        .iter()
        .filter(|(l, _)| l.chars().count() >= QUOTED_MIN)
        .flat_map(|(l, places)| places.iter().map(move |p| (l.as_str(), p)))
        .collect();

    let mut errors = Vec::new();
    for (path, file) in &plan.files {
        let Ok(text) = std::str::from_utf8(&file.contents) else { continue };
        let rust = path.extension().is_some_and(|e| e == "rs");
        let kept: Vec<(usize, usize)> =
            plan.kept.iter().filter(|s| &s.file == path).map(|s| (s.block.begin, s.block.end)).collect();
        for (k, raw) in text.lines().enumerate() {
            // the line in the workspace, where it would be mended (a line the release wrote, a
            // todo!, is named by its place in the release)
            let n = plan.origin(path, k + 1).unwrap_or(k + 1);
            let line = normalise_line(raw);
            if may_appear(&line) || kept.iter().any(|&(b, e)| (b..=e).contains(&n)) {
                continue;
            }
            let mut found: Vec<&(&Solution, usize)> = by_line.get(&line).into_iter().flatten().collect();
            if !rust || line.starts_with("//") {
                found.extend(long.iter().filter(|(s, _)| line.contains(s)).map(|(_, p)| *p));
            }
            if let Some((solution, at)) = found.first() {
                errors.push(format!(
                    "{}:{n}: a line of the solution of `{}` ({}:{at}): `{}`",
                    slash(path),
                    solution.block.function,
                    slash(&solution.file),
                    raw.trim()
                ));
            }
        }
    }
    errors
}
