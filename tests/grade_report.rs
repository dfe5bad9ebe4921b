//! `DIR/report.html`, the page `trax grade` writes beside `results.json`, opened in headless
//! Chromium: it must print nothing to the console, every picture must decode, and a message
//! from the student's code holding `<script>` must show as text and never run.
//!
//! Most of it runs on a [`Graded`] built here (cheap, and it can hold failed image checks);
//! one test grades a small course with `trax grade` and opens what it wrote.
//!
//! The browser is Debian's `chromium` (`apt-get install chromium`; CI installs it), or the one
//! `TRAX_CHROMIUM` names. Without one, the checks of the page's text still run and those in the
//! browser say `SKIPPED` (a failure when `CI` is set: [`trax_testkit::needs`]); so does the test
//! that grades, without the bubblewrap sandbox. The screenshot of the page is kept in
//! `target/artefacts/grade-report.png`, with the page as `target/artefacts/grade-report.html`.

use std::fs;
use std::path::{Path, PathBuf};

mod small_course;
mod support;

use glam::Vec3;
use small_course::{ALPHA, Dir, text};
use trax_course::course::grade::report;
use trax_course::course::grade::rubric::{self, CourseTests, Group, Rubric, StepTests};
use trax_course::course::grade::{Graded, GroupResult, StepResult, TestResult};

// ---- The browser ---------------------------------------------------------------------------------

mod browser;

use browser::{Opened, body_attribute, is_png};

/// The browser, or `None` (after a `SKIPPED` line) when there is none and `CI` is not set.
#[track_caller]
fn chromium() -> Option<PathBuf> {
    browser::chromium("report.html")
}

/// Opens `page` in headless Chromium (a window of 1280 x 2000) and waits until it has loaded.
fn open(browser: &Path, page: &Path, screenshot: Option<&Path>) -> Opened {
    browser::open(browser, page, (1280, 2000), screenshot, &[])
}

/// What is wrong with an opened page: a console message, a picture that did not decode, a
/// script other than the page's own, or one that an injected attribute says ran.
fn faults(opened: &Opened) -> Vec<String> {
    let mut faults: Vec<String> = opened.console.iter().map(|l| format!("console: {l}")).collect();
    match body_attribute(&opened.dom, "data-ready") {
        Some(ready) if ready == "1" => {}
        _ => faults.push("the page's own script did not run to the end of the load event".into()),
    }
    if let Some(decoded) = body_attribute(&opened.dom, "data-images-decoded") {
        let (k, n) = decoded.split_once('/').expect("K/N");
        if k != n {
            faults.push(format!("only {decoded} pictures decoded"));
        }
    }
    if let Some(injected) = body_attribute(&opened.dom, "data-injected") {
        faults.push(format!("an injected script ran: data-injected=\"{injected}\""));
    }
    let scripts = opened.dom.matches("<script").count();
    if scripts != 1 {
        faults.push(format!("{scripts} <script> elements, where the page has one"));
    }
    faults
}

// ---- A graded submission -------------------------------------------------------------------------

/// Messages a student's code can print, each of which would run if the page did not escape it.
const INJECTED: [&str; 3] = [
    "<script>alert(1)</script>",
    "<script>document.body.setAttribute('data-injected', 'script')</script>",
    "<img src=x onerror=\"document.body.setAttribute('data-injected', 'img')\">",
];

/// The rubric of [`graded`]'s course, read as `trax grade` reads one.
fn rubric() -> Rubric {
    let step = |number: u32, dir_name: &str, public: &[&str], grading: &[&str]| StepTests {
        number,
        dir_name: dir_name.into(),
        public: public.iter().map(|f| f.to_string()).collect(),
        grading: grading.iter().map(|f| f.to_string()).collect(),
    };
    let course = CourseTests {
        steps: vec![
            step(1, "01-alpha", &["add"], &["big"]),
            step(2, "02-beta", &["provided", "render"], &["render_extra"]),
            step(3, "03-gamma", &["shade"], &[]),
        ],
    };
    let text = "integrated = \"report\"\n\
        [[group]]\nstep = 1\nfile = \"add\"\npoints = 4\n\
        [[group]]\nstep = 1\nfile = \"big\"\npoints = 1\nvisibility = \"after_due_date\"\n\
        [[group]]\nstep = 2\nfile = \"render\"\npoints = 6\n\
        [[group]]\nstep = 2\nfile = \"render_extra\"\npoints = 2\nvisibility = \"hidden\"\n\
        [[group]]\nstep = 3\nfile = \"shade\"\npoints = 3\n";
    rubric::parse(text, Path::new("rubric.toml"), &course).unwrap()
}

/// The rubric's group for `file`.
fn group(rubric: &Rubric, file: &str) -> Group {
    rubric.groups.iter().find(|g| g.file == file).unwrap().clone()
}

fn test(name: &str, passed: bool, score: f64, max_score: f64, output: &str) -> TestResult {
    TestResult { name: name.into(), passed, score, max_score, output: output.into() }
}

/// Writes a `size x size` PNG: a gradient for a render, or a z-map's red and blue blocks.
fn png(path: &Path, size: u32, kind: &str) {
    fs::create_dir_all(path.parent().unwrap()).unwrap();
    let pixels: Vec<Vec3> = (0..size * size)
        .map(|k| {
            let (x, y) = ((k % size) as f32 / size as f32, (k / size) as f32 / size as f32);
            match kind {
                "z-map" if x > 0.5 && y > 0.5 => Vec3::new(1.0, 0.0, 0.0),
                "z-map" if x < 0.25 => Vec3::new(0.0, 0.0, 0.6),
                "z-map" => Vec3::ZERO,
                "student" => Vec3::new(x, 0.3 * y, 0.2) * 0.7,
                _ => Vec3::new(x, 0.3 * y, 0.2),
            }
        })
        .collect();
    trax_sim::output::write_png_pixels(size, size, &pixels, path).unwrap();
}

/// A submission graded in `dir`: step 01 loses a test to a message full of markup and its
/// hidden test file to a timeout; step 02 fails an image check (three PNGs under `dir/images/`,
/// and a fourth that is named but missing); step 03 does not compile. The integrated run is
/// reported beside; in it step 02 fails one more test and the image check with pictures of its
/// own, and a test file overflows its stack.
fn graded(dir: &Path) -> Graded {
    let rubric = rubric();
    let [add, big, render, render_extra, shade] =
        ["add", "big", "render", "render_extra", "shade"].map(|file| group(&rubric, file));
    let check = dir.join("images/step02-render/step02-cornell-render");
    for kind in ["student", "reference", "z-map"] {
        png(&check.join(format!("{kind}.png")), 96, kind);
    }
    let missing = dir.join("images/step02-render_extra/step02-glossy/student.png");
    let message =
        format!("assertion `left == right` failed: add(2, 3) & more\n  left: 6\n right: 5\n{}", INJECTED.join("\n"));
    let step01 = StepResult {
        number: 1,
        name: "alpha".into(),
        groups: vec![
            GroupResult {
                group: add.clone(),
                tests: vec![
                    test("step 01: add: adds small numbers", false, 0.0, 2.0, &message),
                    test("step 01: add: adds zero", true, 2.0, 2.0, ""),
                ],
                problem: None,
                images: Vec::new(),
                seconds: 0.25,
            },
            GroupResult {
                group: big.clone(),
                tests: vec![test(
                    "step 01: big: adds big numbers",
                    false,
                    0.0,
                    1.0,
                    "did not finish: the test file was stopped after its time limit of 3 s",
                )],
                problem: Some("stopped after its time limit of 3 s".into()),
                images: Vec::new(),
                seconds: 3.0,
            },
        ],
        problem: None,
        build_seconds: 1.5,
        test_seconds: 3.25,
    };
    let step02 = StepResult {
        number: 2,
        name: "render \"<b>\"".into(),
        groups: vec![
            GroupResult {
                group: render.clone(),
                tests: vec![
                    test(
                        "step 02: render: cornell box agrees with the reference",
                        false,
                        0.0,
                        3.0,
                        "image check step02-cornell-render: 5 of 64 blocks differ; worst (3, 4, red) z = 9.1",
                    ),
                    test("step 02: render: the image is not black", true, 3.0, 3.0, ""),
                ],
                problem: None,
                images: ["student", "reference", "z-map"].map(|k| check.join(format!("{k}.png"))).to_vec(),
                seconds: 2.0,
            },
            GroupResult {
                group: render_extra.clone(),
                tests: vec![test("step 02: render extra: glossy", false, 0.0, 2.0, "a picture went missing")],
                problem: None,
                images: vec![missing],
                seconds: 1.0,
            },
        ],
        problem: None,
        build_seconds: 2.0,
        test_seconds: 3.0,
    };
    let step03 = StepResult {
        number: 3,
        name: "gamma".into(),
        groups: vec![GroupResult {
            group: shade.clone(),
            tests: vec![test(
                "step 03: shade: (every test)",
                false,
                0.0,
                3.0,
                "does not compile:\nerror[E0277]: cannot add `&str` to `u32`\n --> steps/03-gamma/src/lib.rs:5:7\n  |\n5 |     a + \"b\" < c",
            )],
            problem: Some("does not compile:".into()),
            images: Vec::new(),
            seconds: 0.0,
        }],
        problem: Some("does not compile:\nerror[E0277]: cannot add `&str` to `u32`\n --> steps/03-gamma/src/lib.rs:5:7\n  |\n5 |     a + \"b\" < c".into()),
        build_seconds: 0.75,
        test_seconds: 0.0,
    };
    let mut integrated = vec![step01.clone(), step02.clone(), step03.clone()];
    // in the integrated run, step 02 uses the student's step 01 and loses the rest
    integrated[1].groups[0].tests[1] = test("step 02: render: the image is not black", false, 0.0, 3.0, "all black");
    // its pictures, in the folder of the integrated run (shown folded: they must decode all the same)
    let own = dir.join("images/integrated-step02-render/step02-cornell-render");
    for kind in ["student", "reference", "z-map"] {
        png(&own.join(format!("{kind}.png")), 64, kind);
    }
    integrated[1].groups[0].images = ["student", "reference", "z-map"].map(|k| own.join(format!("{k}.png"))).to_vec();
    integrated[1].groups[1].problem = Some("a stack overflow (endless recursion?): killed by signal 6".into());
    Graded {
        submission: PathBuf::from("submissions/ada <lovelace>.zip"),
        rubric,
        per_step: vec![step01, step02, step03],
        integrated: Some(integrated),
        ignored: vec!["steps/01-alpha/tests/add.rs".into(), "notes/<todo>.txt".into()],
        refused: vec![("steps/01-alpha/src/../<b>Cargo.toml".into(), "a `..` component".into())],
        sandbox: "sandbox: bubblewrap (no network, read-only but a scratch folder)".into(),
        seconds: 12.34,
    }
}

/// `<target>/artefacts/NAME`.
fn artefact(name: &str) -> PathBuf {
    Path::new(env!("CARGO_TARGET_TMPDIR")).parent().unwrap().join("artefacts").join(name)
}

// ---- The page's text -----------------------------------------------------------------------------

#[test]
fn base64_gives_rfc_4648s_test_vectors() {
    let vectors = [
        ("", ""),
        ("f", "Zg=="),
        ("fo", "Zm8="),
        ("foo", "Zm9v"),
        ("foob", "Zm9vYg=="),
        ("fooba", "Zm9vYmE="),
        ("foobar", "Zm9vYmFy"),
    ];
    for (input, expected) in vectors {
        assert_eq!(report::base64(input.as_bytes()), expected, "base64({input:?})");
    }
    // the alphabet's two last characters, and its first four
    assert_eq!(report::base64(&[0xfb, 0xff, 0xbf]), "+/+/");
    assert_eq!(report::base64(&[0x00, 0x10, 0x83]), "ABCD");
}

#[test]
fn escape_leaves_no_markup_and_no_way_out_of_a_quoted_attribute() {
    assert_eq!(
        report::escape("<script>alert('x')</script> & \"quoted\""),
        "&lt;script&gt;alert(&#39;x&#39;)&lt;/script&gt; &amp; &quot;quoted&quot;"
    );
    assert_eq!(report::escape("plain text, é"), "plain text, é");
}

#[test]
fn the_page_holds_every_step_test_and_picture_escaped_and_nothing_from_outside() {
    let dir = Dir::new("text");
    let graded = graded(&dir.path);
    let page = report::html(&graded, &dir.path);

    // the same graded submission, the same page
    assert_eq!(page, report::html(&graded, &dir.path), "the page is not deterministic");
    report::write(&graded, &dir.path).unwrap();
    assert_eq!(fs::read_to_string(dir.path.join("report.html")).unwrap(), page);

    // nothing from outside: the one source of pictures is data: URLs, links are to the page
    assert!(page.starts_with("<!DOCTYPE html>"));
    assert!(page.contains("Content-Security-Policy\" content=\"default-src 'none'; img-src data:;"));
    for outside in ["://", "http:", "https:", "file:", "url(", "@import", "<link", "<iframe", "<object", "<embed"] {
        assert!(!page.contains(outside), "the page refers to {outside}");
    }
    assert_eq!(page.matches(" src=\"").count(), page.matches(" src=\"data:image/png;base64,").count());
    assert_eq!(page.matches(" href=\"").count(), page.matches(" href=\"#step-").count());

    // the student's markup is text
    for injected in INJECTED {
        assert!(!page.contains(injected), "unescaped: {injected}");
        assert!(page.contains(&report::escape(injected)), "missing: {injected}");
    }
    assert_eq!(page.matches("<script").count(), 1, "one script, the page's own");
    assert!(page.contains("add(2, 3) &amp; more"));
    assert!(page.contains("ada &lt;lovelace&gt;.zip") && page.contains("render &quot;&lt;b&gt;&quot;"));

    // the summary: the grade, each step's scores in both runs, the problems
    assert!(page.contains("<strong>5 / 16</strong>"), "the grade: 2 + 3 of 16");
    assert!(page.contains("PARTIAL") && page.contains("PASS") && page.contains("FAIL"));
    assert!(page.contains("big: stopped after its time limit of 3 s"), "the timed-out file in the summary");
    assert!(page.contains("<td>does not compile:</td>"), "step 03's problem, said once for both runs");
    assert!(page.contains("<td>integrated: render_extra: a stack overflow (endless recursion?)"), "step 02's");
    assert!(page.contains("<td class=\"num\">3 / 8</td><td class=\"num\">0 / 8</td>"), "step 02 in both runs");
    assert!(page.contains("<strong>Sandbox:</strong> <span>bubblewrap (no network"));
    assert!(page.contains("steps/01-alpha/tests/add.rs") && page.contains("notes/&lt;todo&gt;.txt"));
    assert!(
        page.contains("Refused files")
            && page.contains("<code>steps/01-alpha/src/../&lt;b&gt;Cargo.toml</code>: a `..` component")
    );
    assert!(page.contains("steps/02-beta/tests/provided.rs"), "the files worth no points");
    assert!(page.contains("Graded in 12.3 s."));

    // each step: its test files, tests, and the compiler's errors
    for name in [
        "step 01: add: adds small numbers",
        "step 01: add: adds zero",
        "step 01: big: adds big numbers",
        "step 02: render: the image is not black",
    ] {
        assert!(page.contains(&format!("<td>{name}</td>")), "the test {name}");
    }
    assert!(page.contains("grading test, 0 / 1, visibility after the due date"));
    assert!(page.contains("cannot add `&amp;str` to `u32`"));
    assert!(page.contains("steps/03-gamma/src/lib.rs:5:7"));

    // the failed image check: student, reference, z-map in that order, embedded; the missing one named
    let student = page.find("alt=\"The student&#39;s render\"").expect("the student's render");
    let reference = page.find("alt=\"The reference\"").expect("the reference");
    let z_map = page.find("alt=\"The z-map\"").expect("the z-map");
    assert!(student < reference && reference < z_map);
    assert_eq!(page.matches("<img ").count(), 6, "the failed check's three pictures in each run, the missing one not");
    let folded = page.find("<details class=\"run\">\n<summary>Integrated run: 0 / 8</summary>").expect("step 02's");
    assert!(page[folded..].contains("images/integrated-step02-render/step02-cornell-render/student.png"));
    assert!(page.contains("images/step02-render/step02-cornell-render/z-map.png"), "paths relative to DIR");
    assert!(page.contains("missing: images/step02-render_extra/step02-glossy/student.png"));
    let png = fs::read(dir.path.join("images/step02-render/step02-cornell-render/reference.png")).unwrap();
    assert!(page.contains(&format!("base64,{}\"", report::base64(&png))));
}

// ---- In the browser ------------------------------------------------------------------------------

#[test]
fn the_page_opens_offline_in_chromium_with_every_picture_and_no_injected_script() {
    let Some(browser) = chromium() else { return };
    let dir = Dir::new("browser");
    let graded = graded(&dir.path);
    report::write(&graded, &dir.path).unwrap();
    let page = dir.path.join("report.html");
    let shot = artefact("grade-report.png");
    let opened = open(&browser, &page, Some(&shot));
    assert_eq!(faults(&opened), Vec::<String>::new(), "report.html in Chromium");
    assert_eq!(body_attribute(&opened.dom, "data-images-decoded").as_deref(), Some("6/6"));
    // the messages are in the page, as text
    assert!(opened.dom.contains("&lt;script&gt;alert(1)&lt;/script&gt;"), "{}", opened.dom);

    // the screenshot: a PNG of the window (its width in the IHDR chunk)
    let bytes = fs::read(&shot).unwrap_or_else(|e| panic!("{}: {e}", shot.display()));
    assert!(is_png(&bytes, 1280, 10_000), "{}", shot.display());
    fs::copy(&page, artefact("grade-report.html")).unwrap();
    eprintln!("report.html: {} bytes; screenshot: {}", fs::metadata(&page).unwrap().len(), shot.display());
}

/// The browser check itself: a copy of the page with a broken picture, a script that fails
/// and a script that sets `data-injected` is found out on all three counts.
#[test]
fn the_browser_check_finds_a_broken_picture_a_console_error_and_an_injected_script() {
    let Some(browser) = chromium() else { return };
    let dir = Dir::new("broken");
    let graded = graded(&dir.path);
    // a PNG's signature and nothing a decoder can use
    fs::write(dir.path.join("images/step02-render/step02-cornell-render/z-map.png"), b"\x89PNG\r\n\x1a\nnot a picture")
        .unwrap();
    let page = report::html(&graded, &dir.path).replace(
        "<footer>",
        "<script>document.body.setAttribute('data-injected', 'yes'); no_such_function();</script><footer>",
    );
    fs::write(dir.path.join("broken.html"), page).unwrap();
    let faults = faults(&open(&browser, &dir.path.join("broken.html"), None));
    let said = faults.join("\n");
    assert!(said.contains("only 5/6 pictures decoded"), "{said}");
    assert!(said.contains("no_such_function is not defined"), "{said}");
    assert!(said.contains("data-injected=\"yes\"") && said.contains("2 <script> elements"), "{said}");
}

// ---- `trax grade` writes it ----------------------------------------------------------------------

#[test]
fn trax_grade_writes_report_html_beside_results_json() {
    if !small_course::sandbox() {
        return;
    }
    let dir = Dir::new("report");
    let course = small_course::course(&dir);
    // add panics with markup when a is 2, and is right otherwise; step 02 is left out
    let lib =
        ALPHA.replace("a + b", "if a == 2 {\n        panic!(\"{}\", \"<script>alert(1)</script>\");\n    }\n    a + b");
    let sub = small_course::submission(&dir, "sub", &[("01-alpha", &lib)]);
    let out = dir.path.join("out");
    let o = small_course::grade(&course, &sub, &out, &[]);
    assert!(o.status.success(), "{}", text(&o));
    let page = fs::read_to_string(out.join("report.html")).expect("trax grade writes report.html");
    // add's 4 points halved, big's 1 point, step 02's 5 lost
    assert!(page.contains("<strong>3 / 10</strong>"), "the grade, as results.json has it:\n{}", text(&o));
    let failed = page.find("<td>step 01: add: adds small numbers</td>").expect("the failed test");
    let row = &page[page[..failed].rfind("<tr>").unwrap()..failed + page[failed..].find("</tr>").unwrap()];
    assert!(row.contains("FAIL") && row.contains("0 / 2"), "{row}");
    assert!(row.contains("&lt;script&gt;alert(1)&lt;/script&gt;"), "the message, escaped, in its row: {row}");
    assert!(page.contains("<td>step 01: add: adds zero</td>"));
    assert!(!page.contains("<script>alert(1)"));

    let Some(browser) = chromium() else { return };
    let opened = open(&browser, &out.join("report.html"), None);
    assert_eq!(faults(&opened), Vec::<String>::new(), "trax grade's report.html in Chromium");
    assert_eq!(body_attribute(&opened.dom, "data-images-decoded").as_deref(), Some("0/0"));
}
