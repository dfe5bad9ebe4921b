//! mdBook's anchors in the steps' sources.

use super::*;

/// Whether `line` is one of mdBook's anchor lines: a line comment alone on its line (blanks
/// aside), `// ANCHOR: name` or `// ANCHOR_END: name`, with which the slides cut a part out of
/// a step's source (`{{#include ../../../steps/NN-name/src/lib.rs:name}}`). The release keeps
/// them, those inside a replaced solution block too ([`released_block`]), so that the released
/// book's includes cut the same parts out of the student's code.
pub fn is_anchor_line(line: &str) -> bool {
    let Some(comment) = line.trim().strip_prefix("//") else { return false };
    let comment = comment.trim_start();
    let Some(name) = comment.strip_prefix("ANCHOR_END:").or_else(|| comment.strip_prefix("ANCHOR:")) else {
        return false;
    };
    let name = name.trim();
    !name.is_empty() && name.chars().all(|c| c.is_alphanumeric() || c == '_' || c == '-')
}

/// Whether mdBook would take `line` for an anchor: it looks for `ANCHOR: name` or
/// `ANCHOR_END: name` anywhere in a line, and leaves such a line out of what it includes.
pub(super) fn mdbook_reads_an_anchor(line: &str) -> bool {
    ["ANCHOR:", "ANCHOR_END:"].iter().any(|key| {
        line.match_indices(key).any(|(at, _)| {
            line[at + key.len()..]
                .trim_start()
                .chars()
                .next()
                .is_some_and(|c| c.is_alphanumeric() || c == '_' || c == '-')
        })
    })
}

/// Whether an anchor line ([`is_anchor_line`]) opens its anchor (`// ANCHOR: name`) rather
/// than closes it (`// ANCHOR_END: name`).
pub(super) fn opens_anchor(line: &str) -> bool {
    line.trim().trim_start_matches('/').trim_start().starts_with("ANCHOR:")
}

/// What replaces block `b` of `source` in a release, line by line, each with its line in the
/// workspace (0 for a line the release writes): the block's [`Block::replacement`] between the
/// anchor lines the block holds, those that open an anchor before it and those that close one
/// after it, each as it is in the workspace. An anchor the slides put inside a solution (the
/// loop of a kernel, say) stays where mdBook finds it, and the released book shows the
/// student's `todo!()` there.
pub fn released_block(source: &str, b: &Block, step: u32) -> Vec<(String, usize)> {
    let lines: Vec<&str> = source.split_inclusive('\n').collect();
    let marker = lines.get(b.begin - 1).copied().unwrap_or("");
    let newline = if marker.ends_with("\r\n") { "\r\n" } else { "\n" };
    let anchors: Vec<(usize, &str)> =
        (b.begin + 1..b.end).map(|n| (n, lines[n - 1])).filter(|(_, l)| is_anchor_line(l)).collect();
    let mut out: Vec<(String, usize)> =
        anchors.iter().filter(|(_, l)| opens_anchor(l)).map(|(n, l)| (l.to_string(), *n)).collect();
    out.extend(b.replacement(step, newline).split_inclusive('\n').map(|l| (l.to_string(), 0)));
    out.extend(anchors.iter().filter(|(_, l)| !opens_anchor(l)).map(|(n, l)| (l.to_string(), *n)));
    out
}

/// An error for each line of a step's file that mdBook would read as an anchor but that is not
/// an anchor line of its own (`let x = 1; // ANCHOR: x`, `/// ANCHOR: x`): mdBook leaves the
/// whole line out of what it includes, code or doc with it, and inside a solution block the
/// release could not keep the anchor without keeping the solution's line.
pub(super) fn misplaced_anchors(path: &Path, text: &str) -> Vec<String> {
    text.lines()
        .enumerate()
        .filter(|(_, line)| mdbook_reads_an_anchor(line) && !is_anchor_line(line))
        .map(|(k, line)| {
            format!(
                "{}:{}: an mdBook anchor must be a line comment alone on its line, `// ANCHOR: name` or `// ANCHOR_END: name` (mdBook leaves an anchor's whole line out of what it includes): `{}`",
                slash(path),
                k + 1,
                line.trim()
            )
        })
        .collect()
}
