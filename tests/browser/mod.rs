//! Headless Chromium for the tests that open a page the course writes (`tests/grade_report.rs`:
//! `trax grade`'s report.html; `tests/slides.rs`: the lecture's book): each page opened in a
//! browser process of its own, with a fresh profile, its DOM dumped once it has loaded and its
//! console messages read from Chromium's log.
//!
//! The browser is Debian's `chromium` (`apt-get install chromium`; CI installs it), or the one
//! `TRAX_CHROMIUM` names. Without one a test that needs it says `SKIPPED` and passes, or fails
//! when `CI` is set ([`trax_testkit::needs`]).
//! Included by path (`mod browser;`), so that each test crate has its own copy.

use std::fs;
use std::os::unix::process::CommandExt as _;
use std::path::{Path, PathBuf};
use std::process::Command;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::{Duration, Instant};

/// What headless Chromium made of a page.
pub struct Opened {
    /// The DOM once the page had loaded, serialised (`--dump-dom`).
    pub dom: String,
    /// The page's console messages (Chromium's `CONSOLE` log lines): every level is logged the
    /// same way, `console.log` as `console.error` and an uncaught exception.
    pub console: Vec<String>,
}

/// The browser: the one `TRAX_CHROMIUM` names, else `chromium` or `chromium-browser` on the
/// `PATH`. Without one, `None` after a `SKIPPED` line naming `page`, what the calling test
/// would have opened; under CI, a failure ([`trax_testkit::needs::require`]).
#[track_caller]
pub fn chromium(page: &str) -> Option<PathBuf> {
    let found = match std::env::var_os("TRAX_CHROMIUM").filter(|p| !p.is_empty()) {
        Some(path) if Path::new(&path).is_file() => Ok(PathBuf::from(path)),
        Some(path) => Err(format!("TRAX_CHROMIUM={} is not a file", Path::new(&path).display())),
        None => std::env::var_os("PATH")
            .into_iter()
            .flat_map(|p| std::env::split_paths(&p).collect::<Vec<_>>())
            .flat_map(|dir| ["chromium", "chromium-browser"].map(|name| dir.join(name)))
            .find(|path| path.is_file())
            .ok_or_else(|| "no chromium or chromium-browser on the PATH".to_string()),
    };
    trax_testkit::needs::require(trax_testkit::needs::CHROMIUM, found.map_err(|why| format!("{why}, to open {page}")))
}

/// How long a browser may take on a page before it is taken to be stuck.
pub const BROWSER_STUCK: Duration = Duration::from_secs(60);

/// Opens `page` in headless Chromium with a window of `window` (width, height) pixels and a
/// fresh profile, and waits until it has loaded (its load handlers run before the DOM is
/// dumped); with `screenshot`, also saves the window as a PNG there. `flags` are given to the
/// browser besides its own.
pub fn open(browser: &Path, page: &Path, window: (u32, u32), screenshot: Option<&Path>, flags: &[&str]) -> Opened {
    static OPENED: AtomicUsize = AtomicUsize::new(0);
    let profile = std::env::temp_dir().join(format!(
        "trax-browser-profile-{}-{}",
        std::process::id(),
        OPENED.fetch_add(1, Ordering::Relaxed)
    ));
    let _ = fs::remove_dir_all(&profile);
    fs::create_dir_all(&profile).unwrap();
    let mut cmd = Command::new(browser);
    cmd.args([
        "--headless",
        "--no-sandbox",
        "--disable-gpu",
        "--disable-quic",
        "--no-first-run",
        "--disable-background-networking",
        "--disable-component-update",
        "--disable-sync",
        "--hide-scrollbars",
        "--enable-logging=stderr",
        "--v=0",
    ])
    .args(flags)
    .arg(format!("--window-size={},{}", window.0, window.1))
    .arg(format!("--user-data-dir={}", profile.display()));
    if let Some(shot) = screenshot {
        fs::create_dir_all(shot.parent().unwrap()).unwrap();
        let _ = fs::remove_file(shot);
        cmd.arg(format!("--screenshot={}", shot.display()));
    }
    let page = fs::canonicalize(page).unwrap_or_else(|e| panic!("{}: {e}", page.display()));
    let (stdout, stderr) = (profile.with_extension("out"), profile.with_extension("err"));
    cmd.arg("--dump-dom")
        .arg(format!("file://{}", page.display()))
        .stdout(fs::File::create(&stdout).unwrap())
        .stderr(fs::File::create(&stderr).unwrap())
        .process_group(0);
    let mut child = cmd.spawn().unwrap_or_else(|e| panic!("{}: {e}", browser.display()));
    // A page that opens a dialog (an injected `alert(1)`) never finishes loading: the watchdog
    // turns that into a failure instead of a test that never ends. It is no time limit on the
    // page (which loads in about a second), only on a browser that is stuck.
    let deadline = Instant::now() + BROWSER_STUCK;
    let status = loop {
        if let Some(status) = child.try_wait().unwrap() {
            break Some(status);
        }
        if Instant::now() > deadline {
            break None;
        }
        std::thread::sleep(Duration::from_millis(20));
    };
    if status.is_none() {
        // the browser's whole process group: its renderer and GPU processes too
        let _ = Command::new("kill").args(["-KILL", "--", &format!("-{}", child.id())]).status();
        let _ = child.wait();
    }
    let dom = fs::read_to_string(&stdout).unwrap_or_default();
    let log = fs::read_to_string(&stderr).unwrap_or_default();
    for path in [&profile, &stdout, &stderr] {
        let _ = fs::remove_dir_all(path);
        let _ = fs::remove_file(path);
    }
    let Some(status) = status else {
        panic!(
            "{} was still loading {} after {} s and was stopped: a page that opens a dialog (did an \
             injected alert() run?) never finishes loading in a headless browser\n{log}",
            browser.display(),
            page.display(),
            BROWSER_STUCK.as_secs()
        );
    };
    assert!(status.success(), "{} failed on {} ({status}):\n{log}", browser.display(), page.display());
    Opened { dom, console: log.lines().filter(|l| l.contains(":CONSOLE")).map(str::to_string).collect() }
}

/// The value of `<body>`'s attribute `name` in the dumped DOM.
pub fn body_attribute(dom: &str, name: &str) -> Option<String> {
    let start = dom.find("<body")?;
    let tag = &dom[start..start + dom[start..].find('>')?];
    let key = format!(" {name}=\"");
    let at = tag.find(&key)? + key.len();
    Some(tag[at..at + tag[at..].find('"')?].to_string())
}

/// Whether `bytes` are a PNG `width` pixels wide (its IHDR chunk says so) and more than
/// `min_bytes` long (a window of anything but a blank page).
pub fn is_png(bytes: &[u8], width: u32, min_bytes: usize) -> bool {
    bytes.starts_with(b"\x89PNG\r\n\x1a\n")
        && bytes.len() > min_bytes
        && bytes.get(16..20).is_some_and(|w| u32::from_be_bytes(w.try_into().unwrap()) == width)
}
