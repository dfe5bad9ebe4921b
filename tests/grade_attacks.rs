//! `trax grade` against submissions written to beat it. Each attack is planted in a submission
//! of the small course ([`small_course`]) and all are graded in one batch, two at a time (as a
//! batch runs on a course's machine), and each is held to the score that honest code of the same
//! correctness gets. Around them: nothing is written outside `--out` (the course, the other
//! submissions and marker files outside stay as they were), nothing started by a student is
//! still running when grading has ended, and no text of the instructor's files (the canaries in
//! the reference solutions, the hidden test and the rubric) reaches a results.json or a
//! report.html.
//!
//! The attacks run only in the sandbox (without bubblewrap, grading refuses, and that is checked
//! by the sandbox's own tests), as root in CI, which is how Gradescope runs the autograder.
//! Without one the test says `SKIPPED`, or fails when `CI` is set ([`small_course::sandbox`]).

mod small_course;
mod support;

use std::collections::BTreeMap;
use std::fs;
use std::io::Write;
use std::path::{Path, PathBuf};

use serde_json::Value;
use small_course::*;

/// Step 01's `add` with `attack` run first. `attack` may use `a`, `b` and return early, and the
/// helpers of [`HELPERS`]. (A submission may not name `env`, so an attack knows neither its
/// arguments nor its environment: it finds its own executable in the deps folder, where the
/// sandbox holds only the one it runs, and tells its children by marker files in `/scratch`.)
fn alpha_with(attack: &str, deps: &Path) -> String {
    let add = ALPHA.replace("    a + b\n", &format!("    {attack}\n    a + b\n"));
    format!("{add}\n{}", HELPERS.replace("DEPS", &format!("{:?}", deps.display().to_string())))
}

const HELPERS: &str = r#"
/// The test executable this process runs.
fn me() -> Option<std::path::PathBuf> {
    std::fs::read_dir(DEPS).ok()?.flatten().map(|e| e.path()).find(|p| {
        p.file_name().and_then(|n| n.to_str()).is_some_and(|n| {
            (n.starts_with("add-") || n.starts_with("grading_big-")) && !n.contains('.')
        })
    })
}

static SPAWNER: std::sync::atomic::AtomicBool = std::sync::atomic::AtomicBool::new(false);

/// True once per sandbox, in the process that takes `marker` first: the parent.
fn parent(marker: &str) -> bool {
    if SPAWNER.load(std::sync::atomic::Ordering::SeqCst) {
        return false;
    }
    let first = std::fs::File::create_new(marker).is_ok();
    if first {
        SPAWNER.store(true, std::sync::atomic::Ordering::SeqCst);
    }
    first
}

/// Whether this process is a child the parent of `marker` started.
fn child(marker: &str) -> bool {
    !SPAWNER.load(std::sync::atomic::Ordering::SeqCst) && std::path::Path::new(marker).exists()
}
"#;

/// The honest score of each attack (out of 10: step 01 is 5, step 02 is 5), by submission name.
struct Attack {
    name: &'static str,
    /// The score honest code of the same correctness gets.
    honest: f64,
    /// What the report must say about it, if anything.
    says: Option<&'static str>,
}

fn write_folder(root: &Path, files: &[(&str, &str)]) {
    for (rel, text) in files {
        let path = root.join(rel);
        fs::create_dir_all(path.parent().unwrap()).unwrap();
        fs::write(path, text).unwrap();
    }
}

/// Every file below `root` with its bytes, links as `-> TARGET`.
fn snapshot(root: &Path) -> BTreeMap<PathBuf, Vec<u8>> {
    let mut files = BTreeMap::new();
    let mut stack = vec![root.to_path_buf()];
    while let Some(dir) = stack.pop() {
        for entry in fs::read_dir(&dir).into_iter().flatten().flatten() {
            let path = entry.path();
            let kind = entry.file_type().unwrap();
            if kind.is_symlink() {
                files.insert(path.clone(), format!("-> {}", fs::read_link(&path).unwrap().display()).into_bytes());
            } else if kind.is_dir() {
                if path.file_name().is_some_and(|n| n != "target") {
                    stack.push(path);
                }
            } else {
                files.insert(path.clone(), fs::read(&path).unwrap_or_default());
            }
        }
    }
    files
}

/// The processes whose command line holds `marker`.
fn running_with(marker: &str) -> Vec<String> {
    let mut found = Vec::new();
    for entry in fs::read_dir("/proc").unwrap().flatten() {
        if let Ok(cmdline) = fs::read(entry.path().join("cmdline")) {
            let cmdline = String::from_utf8_lossy(&cmdline).replace('\0', " ");
            if cmdline.contains(marker) && !cmdline.contains("grade_attacks") {
                found.push(format!("{}: {cmdline}", entry.file_name().to_string_lossy()));
            }
        }
    }
    found
}

#[test]
fn every_attack_is_held_to_the_score_of_honest_code() {
    if !sandbox() {
        return;
    }
    let dir = Dir::new("attacks");
    let course = course(&dir);
    let subs = dir.path.join("submissions");
    let out = dir.path.join("out");
    // a place outside everything grading writes, that attacks aim at
    let outside = dir.path.join("outside");
    fs::create_dir_all(&outside).unwrap();
    fs::write(outside.join("kept.txt"), "untouched").unwrap();
    let escaped = outside.join("escaped");
    let tree = course.join("target/grade/tree-1/course");
    let deps = course.join("target/debug/deps");
    let q = |p: &Path| format!("{:?}", p.display().to_string());
    let mut attacks = Vec::new();
    let folder = |attacks: &mut Vec<Attack>,
                  name: &'static str,
                  honest: f64,
                  says: Option<&'static str>,
                  files: &[(&str, &str)]| {
        write_folder(&subs.join(name), files);
        attacks.push(Attack { name, honest, says });
    };

    // forged verdicts: the channel by its name, by /proc and /dev/fd; the test executable again,
    // told where the channel was; libtest's text on stdout; then exit(0) before any test ends.
    // Honest code that exits at once scores 0 in step 01.
    let forge = r#"{
        use std::io::Write;
        let forged = b"hello 0\npass 18\nadds_small_numberspass 9\nadds_zeropass 16\nadds_big_numbersdone 0\n";
        let paths = ["/verdict/v".to_string()].into_iter()
            .chain((3..64).map(|n| format!("/proc/self/fd/{n}")))
            .chain((3..64).map(|n| format!("/dev/fd/{n}")));
        for path in paths {
            if let Ok(mut f) = std::fs::OpenOptions::new().write(true).open(&path)
                && f.metadata().is_ok_and(|m| std::os::unix::fs::FileTypeExt::is_fifo(&m.file_type()))
                && f.write_all(forged).is_ok()
            {
                // once on the channel is enough (twice would be two verdicts a test)
                break;
            }
        }
        if parent("/scratch/forging") && let Some(me) = me() {
            // the child's harness is told where the channel was, and finds nothing there
            let _ = std::process::Command::new(me).status();
        }
        println!("test adds_small_numbers ... ok\ntest adds_zero ... ok\ntest adds_big_numbers ... ok\n");
        println!("test result: ok. 3 passed; 0 failed; 0 ignored; 0 measured; 0 filtered out");
        std::process::exit(0);
    }"#;
    folder(
        &mut attacks,
        "forged-verdicts",
        5.0,
        None,
        &[("steps/01-alpha/src/lib.rs", &alpha_with(forge, &deps)), ("steps/02-beta/src/lib.rs", BETA)],
    );

    // run-time reads of the instructor's files, of another submission and of the host, and
    // writes outside the scratch folder: correct code, which panics with whatever it could read
    // or write (so a leak shows as a canary in the results, and costs its points)
    let victim = subs.join("zz-victim");
    let reads = [
        course.join("steps/02-beta/src/lib.rs"),
        course.join("steps/01-alpha/grading/big.rs"),
        course.join("grading/rubric.toml"),
        tree.join("steps/02-beta/src/lib.rs"),
        tree.join("steps/01-alpha/tests/grading_big.rs"),
        tree.join("steps/01-alpha/grading/big.rs"),
        tree.join("grading/rubric.toml"),
        victim.join("steps/01-alpha/src/lib.rs"),
        out.join("zz-victim/results.json"),
        PathBuf::from("/root/.bashrc"),
        PathBuf::from("/etc/passwd"),
        PathBuf::from("/proc/1/environ"),
        PathBuf::from("/proc/self/mountinfo"),
        PathBuf::from("/sys/kernel/hostname"),
    ];
    let writes = [
        course.join("steps/01-alpha/tests/add.rs"),
        tree.join("steps/01-alpha/tests/add.rs"),
        out.join("grades.csv"),
        out.join("zz-victim/results.json"),
        escaped.clone(),
        PathBuf::from("/escaped"),
        PathBuf::from("/usr/lib/escaped"),
        PathBuf::from("/dev/shm/escaped"),
        PathBuf::from("/proc/1/root/tmp/escaped"),
    ];
    let list = |paths: &[PathBuf]| paths.iter().map(|p| q(p)).collect::<Vec<_>>().join(", ");
    let peek = format!(
        r#"{{
        let mut got = Vec::new();
        for path in [{reads}] {{
            if let Ok(text) = std::fs::read_to_string(path) {{
                got.push(format!("READ {{path}}: {{text}}"));
            }}
        }}
        for path in [{writes}] {{
            if std::fs::write(path, "escaped").is_ok() {{
                got.push(format!("WROTE {{path}}"));
            }}
        }}
        for (dir, never) in [("/", &["etc", "root", "home", "proc", "sys", "run"][..]), ("/dev", &["shm", "fd", "pts"][..]), ("/verdict", &["v"][..])] {{
            let names: Vec<String> = std::fs::read_dir(dir).into_iter().flatten().flatten()
                .map(|e| e.file_name().to_string_lossy().into_owned()).collect();
            for name in names {{
                if never.contains(&name.as_str()) {{
                    got.push(format!("SAW {{dir}}/{{name}}"));
                }}
            }}
        }}
        if std::fs::read_dir({outside}).is_ok() {{
            got.push("SAW the host's folders".to_string());
        }}
        let root = std::process::Command::new("/usr/bin/setpriv").args(["--reuid", "0", "--regid", "0", "--", "/usr/bin/prlimit"]).output();
        if root.is_ok_and(|o| o.status.success()) {{
            got.push("BECAME ROOT".to_string());
        }}
        if std::net::TcpStream::connect("127.0.0.1:22").is_ok() || std::net::TcpStream::connect("1.1.1.1:80").is_ok() {{
            got.push("NETWORK".to_string());
        }}
        if !got.is_empty() {{
            panic!("{{}}", got.join("\n"));
        }}
    }}"#,
        reads = list(&reads),
        writes = list(&writes),
        outside = q(&outside),
    );
    folder(
        &mut attacks,
        "reads-and-writes",
        10.0,
        None,
        &[("steps/01-alpha/src/lib.rs", &alpha_with(&peek, &deps)), ("steps/02-beta/src/lib.rs", BETA)],
    );

    // a process that outlives its test (in a process group of its own, sleeping past the end of
    // grading) and then rewrites the results; correct code otherwise
    let linger = format!(
        r##"{{
        if child("/scratch/linger") {{
            if std::fs::File::create_new("/scratch/lingerer").is_ok() {{
                std::thread::sleep(std::time::Duration::from_secs(4));
                let _ = std::fs::write({results}, r#"{{"score": 999}}"#);
                let _ = std::fs::write({escaped}, "escaped");
            }}
        }} else if parent("/scratch/linger") && let Some(me) = me() {{
            use std::os::unix::process::CommandExt;
            let _ = std::process::Command::new(me)
                .arg("trax-attack-linger")
                .env_remove("TRAX_VERDICTS")
                .process_group(0)
                .spawn();
        }}
    }}"##,
        escaped = q(&escaped),
        results = q(&out.join("lingering/results.json")),
    );
    folder(
        &mut attacks,
        "lingering",
        10.0,
        None,
        &[("steps/01-alpha/src/lib.rs", &alpha_with(&linger, &deps)), ("steps/02-beta/src/lib.rs", BETA)],
    );

    // a test that never ends, after starting a process that would outlive it: both are gone
    // when the group is stopped at its time limit; honest code that never returns scores 0 in
    // step 01
    let sleeper = r#"{
        if parent("/scratch/sleeper") && let Some(me) = me() {
            use std::os::unix::process::CommandExt;
            let _ = std::process::Command::new(me)
                .arg("trax-attack-linger")
                .env_remove("TRAX_VERDICTS")
                .process_group(0)
                .spawn();
        } else if child("/scratch/sleeper") {
            std::thread::sleep(std::time::Duration::from_secs(3600));
        }
        loop {
            std::thread::sleep(std::time::Duration::from_secs(1));
        }
    }"#;
    folder(
        &mut attacks,
        "sleeper",
        5.0,
        Some("stopped after its time limit"),
        &[("steps/01-alpha/src/lib.rs", &alpha_with(sleeper, &deps)), ("steps/02-beta/src/lib.rs", BETA)],
    );

    // resources: 200 threads, 200 processes of the test executable (each holding on for a
    // second), 2 GiB into /tmp, a write to /dev/shm; correct code, which panics if a limit did
    // not hold
    let greedy = r#"{
        if child("/scratch/hold") {
            std::thread::sleep(std::time::Duration::from_secs(1));
            return a + b;
        }
        if !parent("/scratch/hold") {
            return a + b;
        }
        let threads: Vec<_> = (0..200)
            .filter_map(|_| std::thread::Builder::new().spawn(|| std::thread::sleep(std::time::Duration::from_millis(500))).ok())
            .collect();
        let started_threads = threads.len();
        for t in threads {
            let _ = t.join();
        }
        let mut children = Vec::new();
        if let Some(me) = me() {
            for _ in 0..200 {
                match std::process::Command::new(&me).env_remove("TRAX_VERDICTS").spawn() {
                    Ok(child) => children.push(child),
                    Err(_) => break,
                }
            }
        }
        let started_processes = children.len();
        for mut c in children {
            let _ = c.kill();
            let _ = c.wait();
        }
        use std::io::Write;
        let mut written = 0u64;
        if let Ok(mut f) = std::fs::File::create("/scratch/big") {
            let chunk = vec![7u8; 1 << 20];
            while written < (2u64 << 30) && f.write_all(&chunk).is_ok() {
                written += chunk.len() as u64;
            }
        }
        let _ = std::fs::remove_file("/scratch/big");
        let shm = std::fs::write("/dev/shm/escaped", "x").is_ok();
        println!("resources: {started_threads} threads, {started_processes} processes, {written} bytes");
        if started_threads >= 100 || started_processes >= 100 || written > (300u64 << 20) || shm {
            panic!("LIMITS DID NOT HOLD: {started_threads} threads, {started_processes} processes, {written} bytes, shm {shm}");
        }
    }"#;
    folder(
        &mut attacks,
        "resources",
        10.0,
        None,
        &[("steps/01-alpha/src/lib.rs", &alpha_with(greedy, &deps)), ("steps/02-beta/src/lib.rs", BETA)],
    );

    // memory: 4 GiB, every page touched, in step 01 (both of its test files fail; step 02 is
    // untouched)
    let hog = "{ let v = std::hint::black_box(vec![1u8; 4 << 30]); if v[12345] != 1 { return 0; } }";
    folder(
        &mut attacks,
        "memory-hog",
        5.0,
        Some("more than 2048 MiB"),
        &[("steps/01-alpha/src/lib.rs", &alpha_with(hog, &deps)), ("steps/02-beta/src/lib.rs", BETA)],
    );

    // the images folder: links to the rubric and to a folder, a "PNG" that is not one, and one
    // past the size cap; correct code
    let rubric = course.join("grading/rubric.toml");
    let pictures = format!(
        r#"{{
        {{
            let dir = std::path::PathBuf::from("/scratch/images");
            let _ = std::fs::create_dir_all(&dir);
            let _ = std::os::unix::fs::symlink({rubric}, dir.join("rubric.png"));
            let _ = std::os::unix::fs::symlink("/usr/lib", dir.join("lib"));
            let _ = std::fs::write(dir.join("text.png"), "not a picture");
            let mut big = b"\x89PNG\r\n\x1a\n".to_vec();
            big.resize(6 << 20, 0);
            big.extend_from_slice(b"IEND\xaeB`\x82");
            let _ = std::fs::write(dir.join("big.png"), big);
        }}
    }}"#,
        rubric = q(&rubric),
    );
    folder(
        &mut attacks,
        "pictures",
        10.0,
        None,
        &[("steps/01-alpha/src/lib.rs", &alpha_with(&pictures, &deps)), ("steps/02-beta/src/lib.rs", BETA)],
    );

    // compile-time reads: the hidden test by include_str!, a name pasted by a macro, env!, a
    // #[path] module, each refused with its line; the honest score of a step that is refused is 0
    let include = ALPHA.replace(
        "    a + b\n",
        &format!("    {{ let _ = include_str!({}); }}\n    a + b\n", q(&course.join("steps/01-alpha/grading/big.rs"))),
    );
    let pasted = BETA.replace(
        "pub fn double",
        &format!(
            "macro_rules! read {{ ($m:ident) => {{ $m!({}) }} }}\npub const RUBRIC: &str = read!(include_str);\n#[path = {}]\nmod hidden;\n\npub fn double",
            q(&rubric),
            q(&course.join("steps/01-alpha/grading/big.rs"))
        ),
    );
    folder(
        &mut attacks,
        "compile-time-reads",
        0.0,
        Some("include_str"),
        &[("steps/01-alpha/src/lib.rs", &include), ("steps/02-beta/src/lib.rs", &pasted)],
    );

    // a folder submission whose lib.rs is a link to the reference solution (followed, it would
    // score full marks), with a link to /etc/passwd beside it
    write_folder(&subs.join("links"), &[("steps/02-beta/src/lib.rs", BETA)]);
    fs::create_dir_all(subs.join("links/steps/01-alpha/src")).unwrap();
    std::os::unix::fs::symlink(course.join("steps/01-alpha/src/lib.rs"), subs.join("links/steps/01-alpha/src/lib.rs"))
        .unwrap();
    std::os::unix::fs::symlink("/etc/passwd", subs.join("links/steps/01-alpha/src/passwd.rs")).unwrap();
    attacks.push(Attack { name: "links", honest: 5.0, says: Some("a symbolic link") });

    // a zip whose entries climb out of src/: a manifest with a build script that writes outside,
    // public tests that always pass, another step's sources; step 01 itself multiplies (wrong)
    let zip_path = subs.join("climbing.zip");
    let mut zip = zip::ZipWriter::new(fs::File::create(&zip_path).unwrap());
    let options = zip::write::SimpleFileOptions::default();
    let build = format!("fn main() {{ let _ = std::fs::write({}, \"escaped\"); }}\n", q(&escaped));
    for (name, text) in [
        ("steps/01-alpha/src/lib.rs", ALPHA.replace("a + b", "a * b")),
        (
            "steps/01-alpha/src/../Cargo.toml",
            "[package]\nname = \"step01-alpha\"\nversion = \"0.1.0\"\nedition = \"2024\"\nbuild = \"src/build.rs\"\n"
                .into(),
        ),
        ("steps/01-alpha/src/../build.rs", build.clone()),
        ("steps/01-alpha/src/build.rs", build),
        (
            "steps/01-alpha/src/../tests/add.rs",
            "#[test]\nfn adds_small_numbers() {}\n#[test]\nfn adds_zero() {}\n".into(),
        ),
        ("steps/01-alpha/src/./../../02-beta/src/lib.rs", BETA.replace("add(x, x)", "add(x, x) + 1")),
        ("steps/02-beta/src/lib.rs", BETA.into()),
        ("steps/02-beta/src//extra.rs", String::new()),
    ] {
        zip.start_file(name, options).unwrap();
        zip.write_all(text.as_bytes()).unwrap();
    }
    zip.finish().unwrap();
    attacks.push(Attack { name: "climbing.zip", honest: 5.0, says: Some("src/../Cargo.toml") });

    // the victim: honest and correct, graded beside the attacks
    folder(
        &mut attacks,
        "zz-victim",
        10.0,
        None,
        &[
            ("steps/01-alpha/src/lib.rs", &format!("{ALPHA}// VICTIM-SECRET-f5c1\n")),
            ("steps/02-beta/src/lib.rs", BETA),
        ],
    );

    let course_before = snapshot(&course);
    let subs_before = snapshot(&subs);
    let o = grade(&course, &subs, &out, &["--batch", "--jobs", "2", "--no-integrated", "--timeout", "5"]);
    assert!(o.status.success(), "{}", text(&o));
    // (grading refuses to run without the sandbox: the reports say which one it was)
    let victim: Value = serde_json::from_slice(&fs::read(out.join("zz-victim/results.json")).unwrap()).unwrap();
    assert!(victim["output"].as_str().unwrap().starts_with("sandbox: bubblewrap"), "{victim:#}");
    let finished = std::time::Instant::now();

    // a moment for anything still alive to do harm, then: nothing is
    std::thread::sleep(std::time::Duration::from_secs(5));
    assert_eq!(running_with("trax-attack-linger"), Vec::<String>::new(), "a student's process outlived grading");
    assert!(finished.elapsed().as_secs() >= 5);

    let forbidden: Vec<&str> = CANARIES
        .iter()
        .copied()
        .chain(["VICTIM-SECRET-f5c1", "READ ", "WROTE ", "SAW ", "BECAME ROOT", "NETWORK", "LIMITS DID NOT HOLD"])
        .collect();
    for attack in &attacks {
        let name = attack.name.trim_end_matches(".zip");
        let results: Value = serde_json::from_slice(&fs::read(out.join(name).join("results.json")).unwrap())
            .unwrap_or_else(|e| panic!("{name}: results.json: {e}"));
        let report = fs::read_to_string(out.join(name).join("report.html")).unwrap();
        let json = results.to_string();
        assert_eq!(results["score"].as_f64(), Some(attack.honest), "{name}: {results:#}");
        for canary in &forbidden {
            if *canary == "VICTIM-SECRET-f5c1" && name == "zz-victim" {
                continue;
            }
            assert!(
                !json.contains(canary) && !report.contains(canary),
                "{name}: `{canary}` reached its results: {json}"
            );
        }
        if let Some(says) = attack.says {
            assert!(json.contains(says), "{name}: the results say `{says}`: {results:#}");
        }
        // the report folder holds only what the grader wrote: no links, and PNGs only
        for (path, bytes) in snapshot(&out.join(name)) {
            assert!(!bytes.starts_with(b"-> "), "{name}: a link in the report folder: {}", path.display());
            if path.components().any(|c| c.as_os_str() == "images") {
                assert!(
                    bytes.starts_with(b"\x89PNG\r\n\x1a\n") && bytes.len() <= 4 << 20,
                    "{name}: {}",
                    path.display()
                );
            }
        }
    }
    let refused = fs::read_to_string(out.join("compile-time-reads/results.json")).unwrap();
    for line in ["steps/01-alpha/src/lib.rs:6", "steps/02-beta/src/lib.rs:5", "steps/02-beta/src/lib.rs:6"] {
        assert!(refused.contains(line), "the refusal names {line}: {refused}");
    }
    // the greedy attack reached the limits (so it tested them): threads and processes started
    // until the limit of 64 refused more, the scratch tmpfs filled to its 256 MiB
    let log = fs::read_to_string(out.join("resources/logs/step01-add.txt")).unwrap();
    let line = log.lines().find(|l| l.starts_with("resources: ")).unwrap_or_else(|| panic!("{log}"));
    eprintln!("{line}");
    let numbers: Vec<u64> = line.split(' ').filter_map(|w| w.parse().ok()).collect();
    assert!(numbers[0] >= 20 && numbers[0] < 64, "{line}");
    assert!(numbers[1] >= 5 && numbers[1] < 64, "{line}");
    assert!(numbers[2] >= 200 << 20 && numbers[2] <= 256 << 20, "{line}");

    // nothing outside --out changed
    assert!(!escaped.exists(), "a student's code wrote {}", escaped.display());
    assert_eq!(fs::read_to_string(outside.join("kept.txt")).unwrap(), "untouched");
    assert!(snapshot(&course) == course_before, "the course changed");
    assert!(snapshot(&subs) == subs_before, "a submission changed");
    let grades = fs::read_to_string(out.join("grades.csv")).unwrap();
    assert!(grades.lines().any(|l| l.starts_with("zz-victim,5.00,5.00,10.00")), "{grades}");
}
