//! The HTML pages in a real headless browser: tests/browser/check_page.py
//! loads a page in Chromium (no network, the page alone in an empty
//! directory) and reports its console, exceptions, requests, images and a
//! screenshot; `problems` judges that report. scripts/test.sh installs
//! Debian's chromium and sets CABLESPACE_CHROMIUM and CABLESPACE_PYTHON;
//! without them these checks fail, never skip.

use serde::Deserialize;
use std::collections::HashSet;
use std::io::Read;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

/// The script's own limit is 90 s; this one catches a script that hangs.
const SCRIPT_TIMEOUT: Duration = Duration::from_secs(150);
/// A screenshot with less spread of luminance than this (0–255) is blank.
const MIN_LUMA_STD: f64 = 4.0;
/// …or with fewer distinct colours (antialiased text alone gives dozens).
const MIN_COLOURS: usize = 32;

#[derive(Debug, Deserialize)]
pub struct PageReport {
    pub url: String,
    pub title: String,
    /// "cablespaceReady", "quiet" or "timeout".
    pub settle: String,
    pub console: Vec<ConsoleEntry>,
    pub warnings: Vec<String>,
    pub exceptions: Vec<String>,
    pub requests: Requests,
    pub images: Vec<ImageInfo>,
    pub webgl: WebGl,
    pub screenshot: ShotInfo,
    pub timings: serde_json::Map<String, serde_json::Value>,
}

#[derive(Debug, Deserialize)]
pub struct ConsoleEntry {
    pub source: String,
    pub text: String,
    #[serde(default)]
    pub url: String,
}

#[derive(Debug, Deserialize)]
pub struct Requests {
    /// Every URL asked for that is not file:, data:, blob: or about:.
    pub outside: Vec<String>,
    pub failed: Vec<FailedLoad>,
}

#[derive(Debug, Deserialize)]
pub struct FailedLoad {
    pub url: String,
    pub error: String,
    pub blocked: String,
}

#[derive(Debug, Deserialize)]
pub struct ImageInfo {
    pub kind: String,
    pub src: String,
    pub complete: bool,
    #[serde(rename = "naturalWidth")]
    pub natural_width: u32,
    #[serde(rename = "naturalHeight")]
    pub natural_height: u32,
}

#[derive(Debug, Deserialize)]
pub struct WebGl {
    pub available: bool,
    #[serde(default)]
    pub renderer: Option<String>,
}

#[derive(Debug, Deserialize)]
pub struct ShotInfo {
    pub width: u32,
    pub height: u32,
}

/// What the screenshot holds, measured.
#[derive(Debug)]
pub struct ShotStats {
    pub width: u32,
    pub height: u32,
    pub luma_mean: f64,
    pub luma_std: f64,
    pub colours: usize,
}

fn python() -> String {
    std::env::var("CABLESPACE_PYTHON").unwrap_or_else(|_| {
        panic!("the page checks run tests/browser/check_page.py with $CABLESPACE_PYTHON: run scripts/test.sh, or set CABLESPACE_PYTHON to a python 3")
    })
}

fn chromium() -> PathBuf {
    let path = PathBuf::from(std::env::var("CABLESPACE_CHROMIUM").unwrap_or_else(|_| "/usr/lib/chromium/chromium".into()));
    assert!(
        path.is_file(),
        "the page checks need Chromium and found none at {} (scripts/test.sh installs Debian's chromium when run as root: \
         apt-get install chromium; or set CABLESPACE_CHROMIUM)",
        path.display()
    );
    path
}

/// Loads `page` headless and writes its full-page screenshot to `screenshot`.
pub fn check_page(page: &Path, screenshot: &Path) -> PageReport {
    check_page_with(page, screenshot, &[])
}

/// `check_page` with extra arguments for check_page.py (`--in-place`,
/// `--ready-timeout S`).
pub fn check_page_with(page: &Path, screenshot: &Path, extra: &[&str]) -> PageReport {
    let script = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/browser/check_page.py");
    let started = Instant::now();
    let mut child = Command::new(python())
        .arg(&script)
        .arg(page)
        .arg("--screenshot")
        .arg(screenshot)
        .arg("--chromium")
        .arg(chromium())
        .args(extra)
        .stdin(Stdio::null())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap_or_else(|e| panic!("cannot run {} ({e}): is CABLESPACE_PYTHON a python?", python()));
    // Drained on threads so a chatty script cannot fill a pipe and stall.
    let drain = |mut r: Box<dyn Read + Send>| {
        std::thread::spawn(move || {
            let mut s = String::new();
            r.read_to_string(&mut s).ok();
            s
        })
    };
    let out = drain(Box::new(child.stdout.take().unwrap()));
    let err = drain(Box::new(child.stderr.take().unwrap()));
    let status = loop {
        if let Some(s) = child.try_wait().unwrap() {
            break s;
        }
        if started.elapsed() > SCRIPT_TIMEOUT {
            // SIGTERM first: the script then kills its browser.
            unsafe { libc::kill(child.id() as i32, libc::SIGTERM) };
            std::thread::sleep(Duration::from_secs(5));
            child.kill().ok();
            child.wait().ok();
            panic!("check_page.py on {} did not finish within {:?}: {}", page.display(), SCRIPT_TIMEOUT, err.join().unwrap());
        }
        std::thread::sleep(Duration::from_millis(50));
    };
    let (out, err) = (out.join().unwrap(), err.join().unwrap());
    assert!(status.success(), "check_page.py could not check {} ({status}):\n{err}", page.display());
    let report: PageReport = serde_json::from_str(&out).unwrap_or_else(|e| panic!("check_page.py's report does not parse ({e}):\n{out}"));
    println!(
        "{}: checked in {:.2} s ({:?}); settled by {}; webgl {}",
        page.display(),
        started.elapsed().as_secs_f64(),
        report.timings,
        report.settle,
        report.webgl.renderer.as_deref().unwrap_or("unavailable")
    );
    report
}

/// Luminance spread and distinct colours of a PNG screenshot.
pub fn screenshot_stats(screenshot: &Path) -> ShotStats {
    let img = image::open(screenshot).unwrap_or_else(|e| panic!("screenshot {} does not decode: {e}", screenshot.display())).to_rgb8();
    let (mut sum, mut sum2) = (0.0f64, 0.0f64);
    let mut colours = HashSet::new();
    for p in img.pixels() {
        let [r, g, b] = p.0;
        let y = 0.2126 * r as f64 + 0.7152 * g as f64 + 0.0722 * b as f64;
        sum += y;
        sum2 += y * y;
        colours.insert(p.0);
    }
    let n = (img.width() as f64 * img.height() as f64).max(1.0);
    let mean = sum / n;
    ShotStats { width: img.width(), height: img.height(), luma_mean: mean, luma_std: (sum2 / n - mean * mean).max(0.0).sqrt(), colours: colours.len() }
}

/// Everything wrong with a checked page, one line each; empty when it is fine.
pub fn problems(report: &PageReport, screenshot: &Path) -> Vec<String> {
    let mut p = Vec::new();
    if report.settle == "timeout" {
        p.push("the page did not settle: window.cablespaceReady never became true, or events never stopped".to_string());
    }
    for c in &report.console {
        p.push(format!("console error ({}): {}{}", c.source, c.text, if c.url.is_empty() { String::new() } else { format!(" [{}]", c.url) }));
    }
    for e in &report.exceptions {
        p.push(format!("exception: {e}"));
    }
    for u in &report.requests.outside {
        p.push(format!("outside request: {u}"));
    }
    for f in &report.requests.failed {
        p.push(format!("failed load: {} ({}{})", f.url, f.error, if f.blocked.is_empty() { String::new() } else { format!(", blocked: {}", f.blocked) }));
    }
    if report.images.is_empty() {
        p.push("no images: a page of results shows at least one figure".to_string());
    }
    for i in &report.images {
        if !i.complete || i.natural_width == 0 || i.natural_height == 0 {
            p.push(format!("image not decoded ({}): {} (complete {}, {}×{})", i.kind, i.src, i.complete, i.natural_width, i.natural_height));
        }
    }
    let s = screenshot_stats(screenshot);
    println!(
        "screenshot {}: {}×{} px, luminance mean {:.1} std {:.2} (blank below {MIN_LUMA_STD}), {} colours (blank below {MIN_COLOURS})",
        screenshot.display(),
        s.width,
        s.height,
        s.luma_mean,
        s.luma_std,
        s.colours
    );
    if s.luma_std < MIN_LUMA_STD || s.colours < MIN_COLOURS {
        p.push(format!("blank screenshot: luminance std {:.2} (needs {MIN_LUMA_STD}), {} colours (needs {MIN_COLOURS})", s.luma_std, s.colours));
    }
    p
}

/// Checks `page` and asserts that a reader would see it whole: no console
/// errors or exceptions, nothing from outside, every image decoded and a
/// screenshot that is not blank.
pub fn assert_page_ok(page: &Path, screenshot: &Path) -> PageReport {
    let report = check_page(page, screenshot);
    let p = problems(&report, screenshot);
    assert!(p.is_empty(), "{} has problems in a headless browser:\n  {}", page.display(), p.join("\n  "));
    report
}
