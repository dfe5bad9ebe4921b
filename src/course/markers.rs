//! Solution markers: where a reference solution sits in a step's source, and what a student
//! gets in its place.
//!
//! A solution is the rest of a function's body, between two line comments of their own:
//!
//! ```text
//! pub fn sample_disc_rejection(rng: &mut impl Uniform) -> (f32, f32) {
//!     // BEGIN SOLUTION: sample the disc by rejection from the square
//!     ...
//!     // END SOLUTION
//! }
//! ```
//!
//! The rules, each broken one an error naming the file and line ([`MarkerError`]):
//!
//! - A marker is a plain line comment alone on its line: `// BEGIN SOLUTION`, `// BEGIN SOLUTION:
//!   what to write` (the text becomes the student's `todo!`), or `// END SOLUTION`. Anything else
//!   that starts like one (`// Begin Solution`, `//BEGIN SOLUTIONS`, a doc or block comment) is
//!   malformed, so that a misspelt marker cannot let a solution through.
//! - `BEGIN` sits at the outermost level of a function's body (a free function, a method, a
//!   function nested in another): not outside every function, not inside an `if`, a loop or a
//!   closure of the body. Code before it stays in the release, given to the student.
//! - `END` closes the block at the same level and is followed by nothing but comments up to the
//!   function's closing brace: the block is the whole rest of the body. Then `todo!()` in its
//!   place has the type the function returns, whatever it is, and the body still compiles.
//! - Blocks do not nest, a function holds one, every `BEGIN` has its `END` and every `END` its
//!   `BEGIN`.
//! - The function does not return an `impl Trait`: `todo!()` has the never type, which
//!   implements no trait, so such a body would not compile. (A `const fn` gets a `panic!` with
//!   `todo!`'s message instead, since `todo!` cannot be called in one.)
//!
//! Finding the functions takes a small lexer: strings (raw ones too), character literals,
//! lifetimes and comments, so that a brace or a marker inside a string is not taken for one.

use std::fmt;
use std::path::{Path, PathBuf};

/// What opens a block.
pub const BEGIN: &str = "BEGIN SOLUTION";
/// What closes a block.
pub const END: &str = "END SOLUTION";

/// A broken marker rule, at a line of a file.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct MarkerError {
    pub file: PathBuf,
    /// 1-based.
    pub line: usize,
    pub message: String,
}

impl fmt::Display for MarkerError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}:{}: {}", self.file.display(), self.line, self.message)
    }
}

impl std::error::Error for MarkerError {}

/// A name the student's version mentions once before its `todo!`, so that the compiler does
/// not report it unused before the body is written: a parameter the given code (if any) does
/// not use, or a variable the given code binds and does not use.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Param {
    pub name: String,
    /// Bound with `mut`: mentioned as `&mut name`, so that `mut` is not reported as needless.
    pub mutable: bool,
}

/// One solution block.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Block {
    /// The line of `// BEGIN SOLUTION` (1-based).
    pub begin: usize,
    /// The line of `// END SOLUTION`.
    pub end: usize,
    /// The function whose body the block ends: `sample_disc_rejection`, or `Onb::from_normal`
    /// for a method of an `impl Onb` block.
    pub function: String,
    /// The line of the function's `fn`.
    pub fn_line: usize,
    /// The text after `BEGIN SOLUTION:`, if the marker has one.
    pub task: Option<String>,
    /// No code precedes the block in the body: the block is the whole body.
    pub whole_body: bool,
    /// The marker line's indentation, which the replacement keeps.
    pub indent: String,
    /// What the replacement mentions ([`Param`]).
    pub params: Vec<Param>,
    /// A `const fn`: `todo!` cannot be called there, a `panic!` with the message `todo!` would
    /// print stands in.
    pub is_const: bool,
}

impl Block {
    /// What the student is asked, without the step: the marker's text, or "write the body of
    /// `f`" ("write the rest of `f`" when the body starts with given code).
    pub fn task(&self) -> String {
        match &self.task {
            Some(task) => task.clone(),
            None if self.whole_body => format!("write the body of `{}`", self.function),
            None => format!("write the rest of `{}`", self.function),
        }
    }

    /// The lines that replace the block (`BEGIN` to `END`, both included) in a student's
    /// version, each ending with `newline`: a line that mentions the parameters (borrowing
    /// them, so that it does no harm if the student keeps it) and `todo!("step NN: task")`.
    pub fn replacement(&self, step: u32, newline: &str) -> String {
        let indent = &self.indent;
        let mut out = String::new();
        let mentions: Vec<String> =
            self.params.iter().map(|p| format!("&{}{}", if p.mutable { "mut " } else { "" }, p.name)).collect();
        let mentioned = match mentions.len() {
            0 => None,
            1 => Some(mentions[0].clone()),
            _ => Some(format!("({})", mentions.join(", "))),
        };
        if let Some(m) = mentioned {
            out += &format!("{indent}let _ = {m}; // unused until you write the body{newline}");
        }
        let literal = todo_literal(&format!("step {step:02}: {}", self.task()));
        if self.is_const {
            // what todo!(...) prints, "not yet implemented: " and the text
            let literal = format!("\"not yet implemented: {}", &literal[1..]);
            out += &format!("{indent}panic!({literal}){newline}");
        } else {
            out += &format!("{indent}todo!({literal}){newline}");
        }
        out
    }
}

/// A string literal that `todo!` prints as `text`: quotes and backslashes escaped as in any
/// literal, braces doubled since `todo!`'s argument is a format string.
pub fn todo_literal(text: &str) -> String {
    format!("{text:?}").replace('{', "{{").replace('}', "}}")
}

/// `source` with the given blocks (a subset of what [`find_blocks`] found in it, in any order)
/// replaced by their [`Block::replacement`], each with its step's number. Other lines are kept
/// byte for byte, line endings included.
pub fn replace_blocks(source: &str, blocks: &[(&Block, u32)]) -> String {
    splice_blocks(
        source,
        blocks.iter().map(|(block, step)| {
            let marker = source.split_inclusive('\n').nth(block.begin - 1).unwrap_or("");
            let newline = if marker.ends_with("\r\n") { "\r\n" } else { "\n" };
            (*block, block.replacement(*step, newline))
        }),
    )
}

/// `source` with each block's lines, its markers included, replaced by the text given with it;
/// every other line kept byte for byte, line endings included. What [`replace_blocks`] and the
/// release (which keeps the slides' anchor lines of a block around its replacement) share.
pub fn splice_blocks<'a>(source: &str, replacements: impl IntoIterator<Item = (&'a Block, String)>) -> String {
    let replacements: Vec<(&Block, String)> = replacements.into_iter().collect();
    let mut out = String::with_capacity(source.len());
    let mut skip_to = 0;
    for (i, line) in source.split_inclusive('\n').enumerate() {
        let number = i + 1;
        if number <= skip_to {
            continue;
        }
        match replacements.iter().find(|(b, _)| b.begin == number) {
            Some((block, text)) => {
                out += text;
                skip_to = block.end;
            }
            None => out += line,
        }
    }
    out
}

/// The first sentence of the doc comment of the function whose `fn` is on line `fn_line`
/// (attributes between them skipped), on one line, as plain Markdown: rustdoc's link brackets
/// (`` [`name`] ``, `[text](target)`) left out, and a first paragraph that stops short of a full
/// stop (at a code block, say) ended with a pointer to the rest; empty if it has none.
pub fn doc_summary(source: &str, fn_line: usize) -> String {
    let summary = first_sentence(source, fn_line);
    let plain = without_doc_links(&summary);
    let trimmed = plain.trim_end();
    if trimmed.is_empty() || trimmed.ends_with(['.', '!', '?']) {
        return trimmed.to_string();
    }
    format!("{} (the rest in its doc comment).", trimmed.trim_end_matches([',', ':', ';']))
}

/// `text` without rustdoc's link syntax: `` [`a`] `` is `` `a` ``, `[text](target)` and
/// `[text][target]` are `text`.
pub fn without_doc_links(text: &str) -> String {
    let mut out = String::with_capacity(text.len());
    let mut rest = text;
    while let Some(open) = rest.find('[') {
        out.push_str(&rest[..open]);
        let after = &rest[open + 1..];
        let Some(close) = after.find(']') else {
            out.push_str(&rest[open..]);
            return out;
        };
        let inner = &after[..close];
        let mut tail = &after[close + 1..];
        // `[text](target)` or `[text][target]`: the target goes too
        for (start, end) in [('(', ')'), ('[', ']')] {
            if let Some(t) = tail.strip_prefix(start)
                && let Some(e) = t.find(end)
            {
                tail = &t[e + 1..];
                break;
            }
        }
        out.push_str(inner);
        rest = tail;
    }
    out.push_str(rest);
    out
}

fn first_sentence(source: &str, fn_line: usize) -> String {
    let lines: Vec<&str> = source.lines().take(fn_line.saturating_sub(1)).collect();
    let mut doc = Vec::new();
    for line in lines.iter().rev().map(|l| l.trim()) {
        if let Some(text) = line.strip_prefix("///") {
            doc.push(text.trim());
        } else if !(line.starts_with("#[") || line.is_empty() && doc.is_empty()) {
            break;
        }
    }
    doc.reverse();
    let paragraph: Vec<&str> = doc.into_iter().take_while(|l| !l.is_empty()).collect();
    let text = paragraph.join(" ");
    match text.find(". ") {
        Some(k) => text[..=k].to_string(),
        None => text,
    }
}

/// The lines of each block, `BEGIN` and `END` left out, as they are in `source`.
pub fn block_lines<'a>(source: &'a str, block: &Block) -> Vec<&'a str> {
    source.lines().skip(block.begin).take(block.end - block.begin - 1).collect()
}

/// The solution blocks of one Rust source file, in order, or the first rule it breaks.
/// `file` only names the file in the error.
pub fn find_blocks(file: &Path, source: &str) -> Result<Vec<Block>, MarkerError> {
    let mut scan = Scanner::new(file, source);
    lex(source.as_bytes(), &mut |tok, line| scan.token(tok, line))?;
    scan.finish()
}

/// The lines of the `use` declarations in `released` (a student's version of a file) that
/// import a name its code no longer mentions but the removed `solutions` did: `use
/// step04_hemisphere_sampling::sample_cosine_hemisphere;` once the body that called it is a
/// `todo!`. The student needs them, and keeps them, but until then the compiler reports them
/// unused; the release puts `#[allow(unused_imports)]` above each. Comments do not count as
/// mentions, as the compiler does not count them.
pub fn imports_for_solutions(released: &str, solutions: &str) -> Vec<usize> {
    let code = |text: &str| {
        let mut toks = Vec::new();
        let _ = lex::<()>(text.as_bytes(), &mut |tok, line| {
            if !matches!(tok, Tok::LineComment { .. } | Tok::BlockComment(_)) {
                toks.push((tok, line));
            }
            Ok(())
        });
        toks
    };
    let toks = code(released);
    let solution_names: std::collections::HashSet<String> = code(solutions)
        .into_iter()
        .filter_map(|(t, _)| match t {
            Tok::Ident(w) => Some(w),
            _ => None,
        })
        .collect();
    // the use declarations: their first line and the names they bind
    let mut uses: Vec<(usize, Vec<String>)> = Vec::new();
    let mut mentioned = std::collections::HashSet::new();
    let mut k = 0;
    while k < toks.len() {
        if toks[k].0 != Tok::Ident("use".into()) {
            if let Tok::Ident(w) = &toks[k].0 {
                mentioned.insert(w.clone());
            }
            k += 1;
            continue;
        }
        let line = toks[k].1;
        // `pub use` re-exports, which the compiler never reports unused
        let public = k > 0 && toks[k - 1].0 == Tok::Ident("pub".into());
        let mut names = Vec::new();
        k += 1;
        while k < toks.len() && toks[k].0 != Tok::Punct(b';') {
            if let Tok::Ident(w) = &toks[k].0
                && matches!(toks.get(k + 1).map(|t| &t.0), Some(Tok::Punct(b',' | b'}' | b';')))
                && w != "self"
                && w != "_"
            {
                names.push(w.clone());
            }
            k += 1;
        }
        if !public {
            uses.push((line, names));
        }
    }
    uses.into_iter()
        .filter(|(_, names)| names.iter().any(|n| !mentioned.contains(n) && solution_names.contains(n)))
        .map(|(line, _)| line)
        .collect()
}

// ---------------------------------------------------------------------------------------------
// The lexer: turns the source into the few tokens the scanner needs.

#[derive(Clone, Debug, PartialEq, Eq)]
pub(crate) enum Tok {
    Ident(String),
    /// One punctuation character; `::` and `->` come as `Path` and `Arrow`.
    Punct(u8),
    Path,
    Arrow,
    /// A string, character or number literal.
    Literal,
    /// A line comment's text after `//`, and whether nothing but blanks precede it on its line.
    LineComment {
        text: String,
        alone: bool,
    },
    BlockComment(String),
}

fn is_ident_start(b: u8) -> bool {
    b == b'_' || b.is_ascii_alphabetic() || b >= 0x80
}

fn is_ident_char(b: u8) -> bool {
    b == b'_' || b.is_ascii_alphanumeric() || b >= 0x80
}

/// The length of the UTF-8 character starting with byte `b`.
fn utf8_len(b: u8) -> usize {
    match b {
        0xF0..=0xFF => 4,
        0xE0..=0xEF => 3,
        0xC0..=0xDF => 2,
        _ => 1,
    }
}

pub(crate) fn lex<E>(s: &[u8], emit: &mut impl FnMut(Tok, usize) -> Result<(), E>) -> Result<(), E> {
    let mut i = 0;
    let mut line = 1;
    let mut line_has_code = false;
    // Advances over s[from..to], counting the newlines.
    let count = |from: usize, to: usize| s[from..to.min(s.len())].iter().filter(|&&b| b == b'\n').count();
    while i < s.len() {
        let b = s[i];
        if b == b'\n' {
            line += 1;
            line_has_code = false;
            i += 1;
            continue;
        }
        if b.is_ascii_whitespace() {
            i += 1;
            continue;
        }
        let start = i;
        let start_line = line;
        let tok = if s[i..].starts_with(b"//") {
            let end = s[i..].iter().position(|&c| c == b'\n').map_or(s.len(), |p| i + p);
            let text = String::from_utf8_lossy(&s[i + 2..end]).trim_end_matches('\r').to_string();
            i = end;
            Tok::LineComment { text, alone: !line_has_code }
        } else if s[i..].starts_with(b"/*") {
            let mut depth = 0;
            while i < s.len() {
                if s[i..].starts_with(b"/*") {
                    depth += 1;
                    i += 2;
                } else if s[i..].starts_with(b"*/") {
                    depth -= 1;
                    i += 2;
                    if depth == 0 {
                        break;
                    }
                } else {
                    i += 1;
                }
            }
            let text = String::from_utf8_lossy(&s[start + 2..i.saturating_sub(2).max(start + 2)]).to_string();
            Tok::BlockComment(text)
        } else if b == b'"' {
            i = skip_string(s, i + 1);
            Tok::Literal
        } else if b == b'\'' {
            // a character literal ('a', '\n', '\u{1F600}', 'é') or a lifetime ('a, 'static)
            if s.get(i + 1) == Some(&b'\\') {
                i += 1;
                while i < s.len() && s[i] != b'\'' && s[i] != b'\n' {
                    i += 1 + usize::from(s[i] == b'\\');
                }
                i += 1;
                Tok::Literal
            } else {
                let len = s.get(i + 1).map_or(1, |&c| utf8_len(c));
                if s.get(i + 1 + len) == Some(&b'\'') {
                    i += 2 + len;
                    Tok::Literal
                } else {
                    i += 1;
                    while i < s.len() && is_ident_char(s[i]) {
                        i += 1;
                    }
                    Tok::Literal
                }
            }
        } else if is_ident_start(b) {
            while i < s.len() && is_ident_char(s[i]) {
                i += 1;
            }
            let word = &s[start..i];
            let next = s.get(i).copied();
            match (word, next) {
                // raw identifier r#name
                (b"r", Some(b'#')) if s.get(i + 1).is_some_and(|&c| is_ident_start(c)) => {
                    i += 1;
                    while i < s.len() && is_ident_char(s[i]) {
                        i += 1;
                    }
                    Tok::Ident(String::from_utf8_lossy(&s[start + 2..i]).to_string())
                }
                (b"r" | b"br" | b"cr", Some(b'#' | b'"')) => {
                    i = skip_raw_string(s, i);
                    Tok::Literal
                }
                (b"b" | b"c", Some(b'"')) => {
                    i = skip_string(s, i + 1);
                    Tok::Literal
                }
                (b"b", Some(b'\'')) => {
                    i += 1;
                    while i < s.len() && s[i] != b'\'' && s[i] != b'\n' {
                        i += 1 + usize::from(s[i] == b'\\');
                    }
                    i += 1;
                    Tok::Literal
                }
                _ => Tok::Ident(String::from_utf8_lossy(word).to_string()),
            }
        } else if b.is_ascii_digit() {
            while i < s.len() && (is_ident_char(s[i]) || (s[i] == b'.' && s.get(i + 1).is_some_and(u8::is_ascii_digit)))
            {
                i += 1;
            }
            Tok::Literal
        } else if s[i..].starts_with(b"::") {
            i += 2;
            Tok::Path
        } else if s[i..].starts_with(b"->") {
            i += 2;
            Tok::Arrow
        } else {
            i += 1;
            Tok::Punct(b)
        };
        line += count(start, i);
        line_has_code = true;
        emit(tok, start_line)?;
    }
    Ok(())
}

/// The index after the closing quote of a string whose body starts at `i`.
fn skip_string(s: &[u8], mut i: usize) -> usize {
    while i < s.len() {
        match s[i] {
            b'\\' => i += 2,
            b'"' => return i + 1,
            _ => i += 1,
        }
    }
    s.len()
}

/// The index after a raw string whose hashes (or opening quote) start at `i`.
fn skip_raw_string(s: &[u8], mut i: usize) -> usize {
    let mut hashes = 0;
    while s.get(i) == Some(&b'#') {
        hashes += 1;
        i += 1;
    }
    if s.get(i) != Some(&b'"') {
        return i;
    }
    i += 1;
    while i < s.len() {
        if s[i] == b'"' && s[i + 1..].iter().take(hashes).filter(|&&c| c == b'#').count() == hashes {
            return i + 1 + hashes;
        }
        i += 1;
    }
    s.len()
}

// ---------------------------------------------------------------------------------------------
// The scanner: follows the functions' bodies and checks the markers against them.

/// What an open brace opened.
enum Open {
    /// A function's body.
    Fn {
        id: usize,
        name: String,
        line: usize,
        params: Vec<Param>,
        code_seen: bool,
        is_const: bool,
        returns_impl: bool,
        /// The identifiers of the body so far, in order (given code, before any block).
        idents: Vec<String>,
        /// The `let` statements at the body's outermost level so far: what each binds, and how
        /// many identifiers of `idents` came before it.
        lets: Vec<(Param, usize)>,
    },
    /// An `impl` block, with the type it is for.
    Impl(String),
    Other,
}

/// What the tokens since the last brace are heading for.
enum Pending {
    None,
    /// `fn` was read (after `const`, for a `const fn`); its name comes next.
    FnKeyword {
        is_const: bool,
    },
    /// A function's signature, up to its body's brace (or a `;` for a declaration).
    Fn {
        name: String,
        line: usize,
        toks: Vec<Tok>,
        depth: usize,
        is_const: bool,
    },
    /// An `impl` header, up to its brace.
    Impl {
        toks: Vec<Tok>,
    },
}

/// A block whose `BEGIN` was read.
struct OpenBlock {
    fn_id: usize,
    begin: usize,
    task: Option<String>,
    whole_body: bool,
    indent: String,
    /// The names the given code leaves unused, to be mentioned before the `todo!`.
    unused: Vec<Param>,
}

/// A block whose `END` was read, waiting for its function's closing brace.
struct ClosedBlock {
    fn_id: usize,
    end: usize,
    open: OpenBlock,
    function: String,
    fn_line: usize,
    is_const: bool,
    returns_impl: bool,
}

enum Marker {
    Begin(Option<String>),
    End,
}

struct Scanner<'a> {
    file: &'a Path,
    lines: Vec<&'a str>,
    stack: Vec<Open>,
    pending: Pending,
    next_id: usize,
    open: Option<OpenBlock>,
    closed: Option<ClosedBlock>,
    blocks: Vec<Block>,
    /// The last two code tokens, to see `const` before `fn`.
    previous: [Option<Tok>; 2],
    /// The pattern of a `let` statement at a function body's outermost level, being read.
    pattern: Option<Vec<Tok>>,
}

impl<'a> Scanner<'a> {
    fn new(file: &'a Path, source: &'a str) -> Self {
        Scanner {
            file,
            lines: source.lines().collect(),
            stack: Vec::new(),
            pending: Pending::None,
            next_id: 0,
            open: None,
            closed: None,
            blocks: Vec::new(),
            previous: [None, None],
            pattern: None,
        }
    }

    fn error(&self, line: usize, message: impl Into<String>) -> MarkerError {
        MarkerError { file: self.file.to_path_buf(), line, message: message.into() }
    }

    /// The function whose body is innermost, if any, and whether its body is the innermost
    /// open brace.
    fn enclosing_fn(&self) -> Option<(&str, usize, bool)> {
        self.stack.iter().enumerate().rev().find_map(|(k, open)| match open {
            Open::Fn { name, line, .. } => Some((name.as_str(), *line, k + 1 == self.stack.len())),
            _ => None,
        })
    }

    /// The name a function is known by: `Type::name` inside `impl Type`.
    fn qualified(&self, name: &str) -> String {
        match self.stack.last() {
            Some(Open::Impl(ty)) if !ty.is_empty() => format!("{ty}::{name}"),
            _ => name.to_string(),
        }
    }

    fn token(&mut self, tok: Tok, line: usize) -> Result<(), MarkerError> {
        match &tok {
            Tok::LineComment { text, alone } => return self.line_comment(text, *alone, line),
            Tok::BlockComment(text) => {
                if marker_like(text.trim_start_matches(['*', '!'])) {
                    return Err(self.error(
                        line,
                        "a solution marker must be a line comment, `// BEGIN SOLUTION` or `// END SOLUTION`",
                    ));
                }
                return Ok(());
            }
            _ => {}
        }
        // code: after an END, only the function's closing brace may come
        if let Some(closed) = &self.closed {
            let closes_it = tok == Tok::Punct(b'}')
                && matches!(self.stack.last(), Some(Open::Fn { id, .. }) if *id == closed.fn_id);
            if !closes_it {
                return Err(self.error(
                    closed.end,
                    format!(
                        "code follows END SOLUTION in `{}` (line {line}): a solution block must be the rest of the function's body",
                        closed.function
                    ),
                ));
            }
        }
        self.given_code(&tok);
        let previous = std::mem::take(&mut self.previous);
        self.previous = [previous[1].clone(), Some(tok.clone())];
        match tok {
            Tok::Punct(b'{') => self.open_brace(),
            Tok::Punct(b'}') => return self.close_brace(line),
            tok => self.advance_pending(tok, line, &previous),
        }
        Ok(())
    }

    /// Follows the given code of the innermost function: its identifiers, its `let`s.
    fn given_code(&mut self, tok: &Tok) {
        let statement_start = matches!(self.previous[1], None | Some(Tok::Punct(b';' | b'{' | b'}')));
        let at_body_level = matches!(self.stack.last(), Some(Open::Fn { .. }));
        if let Some(Open::Fn { code_seen, .. }) = self.stack.last_mut() {
            *code_seen = true;
        }
        let Some(Open::Fn { idents, lets, .. }) = self.stack.iter_mut().rev().find(|o| matches!(o, Open::Fn { .. }))
        else {
            return;
        };
        if let Tok::Ident(w) = tok {
            idents.push(w.clone());
        }
        if let Some(pattern) = &mut self.pattern {
            if matches!(tok, Tok::Punct(b'=' | b';' | b':')) {
                let pattern = self.pattern.take().unwrap_or_default();
                let refs: Vec<&Tok> = pattern.iter().collect();
                lets.extend(bindings(&refs).into_iter().map(|b| (b, idents.len())));
            } else {
                pattern.push(tok.clone());
            }
        } else if at_body_level && statement_start && *tok == Tok::Ident("let".into()) {
            self.pattern = Some(Vec::new());
        }
    }

    fn advance_pending(&mut self, tok: Tok, line: usize, previous: &[Option<Tok>; 2]) {
        // `const fn`, `const unsafe fn`
        let is_const = previous.iter().flatten().any(|t| *t == Tok::Ident("const".into()));
        self.pending = match std::mem::replace(&mut self.pending, Pending::None) {
            Pending::None => match &tok {
                Tok::Ident(w) if w == "fn" => Pending::FnKeyword { is_const },
                Tok::Ident(w) if w == "impl" => Pending::Impl { toks: Vec::new() },
                _ => Pending::None,
            },
            Pending::FnKeyword { is_const } => match tok {
                Tok::Ident(name) => Pending::Fn { name, line, toks: Vec::new(), depth: 0, is_const },
                _ => Pending::None,
            },
            Pending::Fn { name, line: fn_line, mut toks, mut depth, is_const } => {
                match tok {
                    Tok::Punct(b'(' | b'[') => depth += 1,
                    Tok::Punct(b')' | b']') => depth = depth.saturating_sub(1),
                    Tok::Punct(b';') if depth == 0 => return,
                    _ => {}
                }
                toks.push(tok);
                Pending::Fn { name, line: fn_line, toks, depth, is_const }
            }
            Pending::Impl { mut toks } => {
                if tok == Tok::Punct(b';') {
                    return;
                }
                toks.push(tok);
                Pending::Impl { toks }
            }
        };
    }

    fn open_brace(&mut self) {
        let open = match std::mem::replace(&mut self.pending, Pending::None) {
            Pending::Fn { name, line: fn_line, toks, depth: 0, is_const } => {
                let id = self.next_id;
                self.next_id += 1;
                Open::Fn {
                    id,
                    name: self.qualified(&name),
                    line: fn_line,
                    params: params(&toks),
                    code_seen: false,
                    is_const,
                    returns_impl: returns_impl(&toks),
                    idents: Vec::new(),
                    lets: Vec::new(),
                }
            }
            // a brace inside a signature's parentheses: not the body yet
            Pending::Fn { name, line: fn_line, mut toks, depth, is_const } => {
                toks.push(Tok::Punct(b'{'));
                self.pending = Pending::Fn { name, line: fn_line, toks, depth, is_const };
                Open::Other
            }
            Pending::Impl { toks } => Open::Impl(impl_type(&toks)),
            Pending::None | Pending::FnKeyword { .. } => Open::Other,
        };
        self.stack.push(open);
    }

    fn close_brace(&mut self, line: usize) -> Result<(), MarkerError> {
        if let Pending::Fn { toks, .. } = &mut self.pending {
            toks.push(Tok::Punct(b'}'));
        }
        let Some(open) = self.stack.pop() else { return Ok(()) };
        if let Open::Fn { id, name, .. } = open {
            if let Some(block) = &self.open
                && block.fn_id == id
            {
                return Err(self.error(
                    line,
                    format!(
                        "the body of `{name}` ends inside the solution block that begins at line {}: END SOLUTION is missing or misplaced",
                        block.begin
                    ),
                ));
            }
            if self.closed.as_ref().is_some_and(|c| c.fn_id == id) {
                let c = self.closed.take().expect("checked");
                if c.returns_impl {
                    return Err(self.error(
                        c.open.begin,
                        format!(
                            "`{}` returns an `impl` type, which `todo!()` does not have: the student's version would not compile (give the function a named return type)",
                            c.function
                        ),
                    ));
                }
                self.blocks.push(Block {
                    begin: c.open.begin,
                    end: c.end,
                    function: c.function,
                    fn_line: c.fn_line,
                    task: c.open.task,
                    whole_body: c.open.whole_body,
                    indent: c.open.indent,
                    params: c.open.unused,
                    is_const: c.is_const,
                });
            }
        }
        Ok(())
    }

    fn line_comment(&mut self, text: &str, alone: bool, line: usize) -> Result<(), MarkerError> {
        let Some(marker) = self.parse_marker(text, line)? else { return Ok(()) };
        if !alone {
            return Err(self.error(line, "a solution marker must be on a line of its own"));
        }
        if let Some(closed) = &self.closed {
            return Err(self.error(
                closed.end,
                format!(
                    "another solution marker follows END SOLUTION in `{}` (line {line}): a function holds one block, the rest of its body",
                    closed.function
                ),
            ));
        }
        match marker {
            Marker::Begin(task) => {
                if let Some(open) = &self.open {
                    return Err(self.error(
                        line,
                        format!(
                            "BEGIN SOLUTION inside the block that begins at line {} (blocks do not nest)",
                            open.begin
                        ),
                    ));
                }
                match self.enclosing_fn() {
                    Some((_, _, true)) => {}
                    Some((name, fn_line, false)) => {
                        return Err(self.error(
                            line,
                            format!(
                                "BEGIN SOLUTION inside a nested block of `{name}` (line {fn_line}): a solution block must be the rest of the function's body, at its outermost level"
                            ),
                        ));
                    }
                    None => return Err(self.error(line, "BEGIN SOLUTION outside a function body")),
                }
                let Some(Open::Fn { id, code_seen, params, idents, lets, .. }) = self.stack.last() else {
                    unreachable!("checked above")
                };
                // what the given code before the block leaves unused: the parameters it does not
                // mention, the variables it binds and does not mention after
                let mut unused: Vec<Param> = params.iter().filter(|p| !idents.contains(&p.name)).cloned().collect();
                unused.extend(lets.iter().filter(|(b, at)| !idents[*at..].contains(&b.name)).map(|(b, _)| b.clone()));
                let source_line = self.lines.get(line - 1).copied().unwrap_or("");
                let indent = source_line[..source_line.len() - source_line.trim_start().len()].to_string();
                self.open = Some(OpenBlock { fn_id: *id, begin: line, task, whole_body: !code_seen, indent, unused });
            }
            Marker::End => {
                let Some(open) = self.open.take() else {
                    return Err(self.error(line, "END SOLUTION without a BEGIN SOLUTION"));
                };
                let Some(Open::Fn { id, name, line: fn_line, is_const, returns_impl, .. }) = self.stack.last() else {
                    return Err(self.error(
                        line,
                        format!(
                            "END SOLUTION at another level than its BEGIN SOLUTION (line {}): the braces between them do not balance",
                            open.begin
                        ),
                    ));
                };
                if *id != open.fn_id {
                    return Err(self.error(
                        line,
                        format!(
                            "END SOLUTION at another level than its BEGIN SOLUTION (line {}): the braces between them do not balance",
                            open.begin
                        ),
                    ));
                }
                self.closed = Some(ClosedBlock {
                    fn_id: *id,
                    end: line,
                    function: name.clone(),
                    fn_line: *fn_line,
                    is_const: *is_const,
                    returns_impl: *returns_impl,
                    open,
                });
            }
        }
        Ok(())
    }

    /// The marker a line comment is, `None` for an ordinary comment, an error for one that
    /// starts like a marker but is not one.
    fn parse_marker(&self, text: &str, line: usize) -> Result<Option<Marker>, MarkerError> {
        let doc = text.starts_with('/') || text.starts_with('!');
        let body = text.trim_start_matches(['/', '!']).trim();
        if !marker_like(body) {
            return Ok(None);
        }
        let malformed = || {
            self.error(
                line,
                format!(
                    "malformed solution marker `//{text}`: write `// BEGIN SOLUTION`, `// BEGIN SOLUTION: what to write` or `// END SOLUTION`"
                ),
            )
        };
        if doc || !text.starts_with(' ') {
            return Err(malformed());
        }
        if body == END {
            return Ok(Some(Marker::End));
        }
        if body == BEGIN {
            return Ok(Some(Marker::Begin(None)));
        }
        if let Some(task) = body.strip_prefix(BEGIN).and_then(|rest| rest.strip_prefix(':')) {
            let task = task.trim();
            if task.is_empty() {
                return Err(self.error(
                    line,
                    "BEGIN SOLUTION: with nothing after the colon (leave the colon out for the default text)",
                ));
            }
            return Ok(Some(Marker::Begin(Some(task.to_string()))));
        }
        Err(malformed())
    }

    fn finish(self) -> Result<Vec<Block>, MarkerError> {
        if let Some(open) = &self.open {
            return Err(self.error(open.begin, "BEGIN SOLUTION has no END SOLUTION"));
        }
        if let Some(closed) = &self.closed {
            return Err(self.error(closed.end, format!("`{}` does not close after END SOLUTION", closed.function)));
        }
        Ok(self.blocks)
    }
}

/// Whether a comment's text starts like a marker, whatever its case and spacing.
fn marker_like(text: &str) -> bool {
    let words: Vec<String> = text.split_whitespace().take(2).map(str::to_uppercase).collect();
    let first_two = words.join(" ");
    ["BEGIN SOLUTION", "END SOLUTION"].iter().any(|m| first_two.starts_with(m))
        || first_two.starts_with("BEGINSOLUTION")
        || first_two.starts_with("ENDSOLUTION")
}

/// The type an `impl` header is for: `Onb` for `impl Onb`, `Kernel for PathTracer` gives
/// `PathTracer`, generics and paths dropped.
fn impl_type(toks: &[Tok]) -> String {
    // skip the impl's own generics
    let mut k = 0;
    if toks.first() == Some(&Tok::Punct(b'<')) {
        let mut depth = 0;
        while k < toks.len() {
            match toks[k] {
                Tok::Punct(b'<') => depth += 1,
                Tok::Punct(b'>') => depth -= 1,
                _ => {}
            }
            k += 1;
            if depth == 0 {
                break;
            }
        }
    }
    let rest = &toks[k..];
    let after_for = rest.iter().position(|t| *t == Tok::Ident("for".into())).map_or(rest, |p| &rest[p + 1..]);
    let mut name = String::new();
    for t in after_for {
        match t {
            Tok::Ident(w) if w == "dyn" || w == "mut" => {}
            Tok::Ident(w) if w == "where" => break,
            Tok::Ident(w) => name = w.clone(),
            Tok::Path | Tok::Punct(b'&') => {}
            _ => break,
        }
    }
    name
}

/// Whether a signature's return type is an `impl Trait`, from the tokens after the name.
fn returns_impl(toks: &[Tok]) -> bool {
    let (mut parens, mut angles) = (0i32, 0i32);
    for (k, t) in toks.iter().enumerate() {
        match t {
            Tok::Punct(b'(' | b'[') => parens += 1,
            Tok::Punct(b')' | b']') => parens -= 1,
            Tok::Punct(b'<') => angles += 1,
            Tok::Punct(b'>') => angles -= 1,
            Tok::Arrow if parens == 0 && angles == 0 => return toks.get(k + 1) == Some(&Tok::Ident("impl".into())),
            _ => {}
        }
    }
    false
}

/// The parameters a signature binds (`self` aside), from the tokens after the function's name.
fn params(toks: &[Tok]) -> Vec<Param> {
    // skip the generics, then take the parenthesised list
    let mut k = 0;
    let mut angle = 0;
    while k < toks.len() {
        match toks[k] {
            Tok::Punct(b'<') => angle += 1,
            Tok::Punct(b'>') => angle -= 1,
            Tok::Punct(b'(') if angle == 0 => break,
            _ => {}
        }
        k += 1;
    }
    let mut list = Vec::new();
    let mut depth = 0;
    for t in toks.iter().skip(k + 1) {
        match t {
            Tok::Punct(b'(' | b'[' | b'<' | b'{') => depth += 1,
            Tok::Punct(b')' | b']' | b'>' | b'}') if depth > 0 => depth -= 1,
            Tok::Punct(b')') => break,
            _ => {}
        }
        list.push(t);
    }
    let mut out = Vec::new();
    for param in list.split(|t| **t == Tok::Punct(b',')) {
        // the pattern is what comes before the first `:` at depth 0
        let mut depth = 0;
        let mut pattern = Vec::new();
        for t in param {
            match t {
                Tok::Punct(b'(' | b'[' | b'{') => depth += 1,
                Tok::Punct(b')' | b']' | b'}') => depth -= 1,
                Tok::Punct(b':') if depth == 0 => break,
                _ => {}
            }
            pattern.push(*t);
        }
        if pattern.iter().any(|t| **t == Tok::Ident("self".into())) {
            continue;
        }
        out.extend(bindings(&pattern));
    }
    out
}

/// The names a pattern binds: its lower-case identifiers, `_`-prefixed ones aside, that are not
/// a path, a tuple struct or enum variant, or a field name.
fn bindings(pattern: &[&Tok]) -> Vec<Param> {
    let mut out = Vec::new();
    {
        for (j, t) in pattern.iter().enumerate() {
            let Tok::Ident(w) = t else { continue };
            let next = pattern.get(j + 1);
            let binds = !["mut", "ref"].contains(&w.as_str())
                && !w.starts_with('_')
                && !w.starts_with(|c: char| c.is_uppercase())
                && !matches!(next, Some(Tok::Punct(b':' | b'(' | b'{')) | Some(Tok::Path));
            if !binds {
                continue;
            }
            // `mut x` binds x mutably; `&mut x` is a reference pattern, x is not mutable
            let mutable = j >= 1
                && *pattern[j - 1] == Tok::Ident("mut".into())
                && !(j >= 2 && *pattern[j - 2] == Tok::Punct(b'&'));
            out.push(Param { name: w.clone(), mutable });
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_summary_is_plain_markdown_and_a_whole_sentence() {
        let source = "/// The density of [`sample_disc`] in the frame [`Onb::from_normal`]`(n)`, see\n\
                      /// [the slides](https://example.org) and [`Filter`][crate::Filter]. More.\n\
                      pub fn pdf() {}\n\
                      /// The mean of the two reflectances,\n///\n/// ```text\n/// F = (r_s² + r_p²) / 2\n/// ```\n\
                      pub fn fresnel() {}\n";
        assert_eq!(
            doc_summary(source, 3),
            "The density of `sample_disc` in the frame `Onb::from_normal``(n)`, see the slides and `Filter`."
        );
        assert_eq!(doc_summary(source, 9), "The mean of the two reflectances (the rest in its doc comment).");
        assert_eq!(without_doc_links("a [b] c [d"), "a b c [d");
    }
}
