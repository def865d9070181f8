//! The headless-browser harness (tests/common/browser.rs) can fail: fixture
//! pages with one fault each are judged by `problems`, and a good page passes.
//! Needs Chromium (scripts/test.sh installs it as root; CABLESPACE_CHROMIUM).

mod common;

use base64::Engine;
use common::browser::{assert_page_ok, check_page, check_page_with, problems, screenshot_stats};
use std::path::{Path, PathBuf};

/// A 96×64 colour gradient as a data: URL (the way a page embeds a figure).
fn png_data_url(white: bool) -> String {
    let img = image::RgbImage::from_fn(96, 64, |x, y| if white { image::Rgb([255, 255, 255]) } else { image::Rgb([(x * 255 / 95) as u8, (y * 255 / 63) as u8, 128]) });
    let mut bytes = Vec::new();
    img.write_to(&mut std::io::Cursor::new(&mut bytes), image::ImageFormat::Png).unwrap();
    format!("data:image/png;base64,{}", base64::engine::general_purpose::STANDARD.encode(bytes))
}

/// A page like the reports: a heading, text, a table and an embedded
/// figure, with `extra` added at the end of the body.
fn page(extra: &str) -> String {
    format!(
        "<!doctype html><html><head><meta charset=utf-8><title>fixture</title>\
         <style>body{{font-family:sans-serif;margin:2em}} td,th{{border:1px solid #888;padding:4px}}</style></head><body>\
         <h1>Dynamic workspace</h1><p>Static 242478 nodes, dynamic 197309 nodes: 81.37 % (paper: 81.4 %).</p>\
         <table><tr><th>case</th><th>nodes</th></tr><tr><td>+x</td><td>237346</td></tr><tr><td>-z</td><td>249019</td></tr></table>\
         <p><img alt=figure width=384 height=256 src=\"{}\"></p>{extra}</body></html>",
        png_data_url(false)
    )
}

/// Writes `html` as `<dir>/page.html` and returns it with a screenshot path.
fn fixture(dir: &Path, html: &str) -> (PathBuf, PathBuf) {
    let p = dir.join("page.html");
    std::fs::write(&p, html).unwrap();
    (p, dir.join("shot.png"))
}

fn problems_of(html: &str) -> Vec<String> {
    let dir = tempfile::tempdir().unwrap();
    let (p, shot) = fixture(dir.path(), html);
    let found = problems(&check_page(&p, &shot), &shot);
    println!("problems: {found:#?}");
    found
}

fn has(found: &[String], prefix: &str, text: &str) -> bool {
    found.iter().any(|p| p.starts_with(prefix) && p.contains(text))
}

#[test]
fn a_good_page_passes() {
    let dir = tempfile::tempdir().unwrap();
    let (p, shot) = fixture(dir.path(), &page(""));
    let r = assert_page_ok(&p, &shot);
    assert_eq!(r.title, "fixture");
    assert_eq!(r.settle, "quiet");
    assert_eq!(r.images.len(), 1);
    assert_eq!((r.images[0].natural_width, r.images[0].natural_height), (96, 64));
    assert!(r.images[0].src.starts_with("data:image/png;base64,"), "{:?}", r.images[0]);
    assert_eq!(r.screenshot.width, 1280);
    // The page was opened alone, away from its directory.
    assert!(r.url.starts_with("file:///") && !r.url.contains(&dir.path().display().to_string()), "{}", r.url);
}

#[test]
fn console_error_fails() {
    let found = problems_of(&page("<script>console.error('x')</script>"));
    assert_eq!(found, ["console error (console.error): x"]);
}

#[test]
fn console_assert_fails() {
    let found = problems_of(&page("<script>console.assert(1 === 2, 'one is not two')</script>"));
    assert_eq!(found.len(), 1, "{found:?}");
    assert!(has(&found, "console error (console.assert)", "one is not two"), "{found:?}");
}

#[test]
fn an_exception_fails() {
    let found = problems_of(&page("<script>throw new Error('kaput')</script>"));
    assert_eq!(found.len(), 1, "{found:?}");
    assert!(has(&found, "exception:", "Error: kaput"), "{found:?}");
}

#[test]
fn a_late_exception_fails() {
    // Thrown from a timer after the load event, inside the quiet period.
    let found = problems_of(&page("<script>setTimeout(() => { throw new Error('later') }, 200)</script>"));
    assert!(has(&found, "exception:", "later"), "{found:?}");
}

#[test]
fn a_broken_image_fails() {
    let found = problems_of(&page("<img src=\"missing.png\">"));
    assert!(has(&found, "image not decoded (img)", "missing.png"), "{found:?}");
    assert!(has(&found, "failed load:", "missing.png (net::ERR_FILE_NOT_FOUND)"), "{found:?}");
}

#[test]
fn a_broken_svg_image_fails() {
    let found = problems_of(&page("<svg width=50 height=50><image href=\"missing.png\" width=50 height=50 /></svg>"));
    assert!(has(&found, "image not decoded (svg image)", "missing.png"), "{found:?}");
}

#[test]
fn a_sibling_file_is_not_there() {
    // The page is opened alone: a figure beside it is a broken image,
    // although the same page passes where it lies.
    let dir = tempfile::tempdir().unwrap();
    image::RgbImage::from_fn(64, 64, |x, y| image::Rgb([x as u8 * 4, y as u8 * 4, 0])).save(dir.path().join("sibling.png")).unwrap();
    let (p, shot) = fixture(dir.path(), &page("<img src=\"sibling.png\">"));
    let found = problems(&check_page(&p, &shot), &shot);
    assert!(has(&found, "image not decoded (img)", "sibling.png"), "{found:?}");
    let in_place = check_page_with(&p, &shot, &["--in-place"]);
    assert_eq!(problems(&in_place, &shot), Vec::<String>::new());
    assert!(in_place.images.iter().all(|i| i.natural_width > 0), "{:?}", in_place.images);
}

#[test]
fn an_outside_image_fails() {
    let found = problems_of(&page("<img src=\"https://example.com/a.png\">"));
    assert!(has(&found, "outside request:", "https://example.com/a.png"), "{found:?}");
    assert!(has(&found, "image not decoded (img)", "https://example.com/a.png"), "{found:?}");
    // No network: the name does not resolve.
    assert!(has(&found, "failed load:", "net::ERR_NAME_NOT_RESOLVED"), "{found:?}");
}

#[test]
fn an_outside_script_fails() {
    let found = problems_of(&page("<script src=\"http://example.com/x.js\"></script>"));
    assert!(has(&found, "outside request:", "http://example.com/x.js"), "{found:?}");
}

#[test]
fn a_fetch_fails() {
    let found = problems_of(&page("<script>fetch('https://example.org/data.json').catch(() => {})</script>"));
    assert!(has(&found, "outside request:", "https://example.org/data.json"), "{found:?}");
}

#[test]
fn a_blank_page_fails_the_screenshot_check() {
    // Everything else is fine: its one image decodes, white on white.
    let html = format!("<!doctype html><html><head><title>blank</title></head><body style=\"background:#fff\"><img src=\"{}\"></body></html>", png_data_url(true));
    let found = problems_of(&html);
    assert_eq!(found.len(), 1, "{found:?}");
    assert!(found[0].starts_with("blank screenshot:"), "{found:?}");
}

#[test]
fn a_page_without_images_fails() {
    let found = problems_of("<!doctype html><html><head><title>t</title></head><body><h1>Only text</h1><p>and more text</p></body></html>");
    assert!(found.iter().any(|p| p.starts_with("no images")), "{found:?}");
}

#[test]
fn cablespace_ready_is_waited_for() {
    // The figure and text appear 1.5 s after load, well past the quiet
    // period: only waiting for cablespaceReady sees them.
    let late = format!(
        "<script>window.cablespaceReady = false; setTimeout(() => {{ \
           const img = new Image(); img.src = '{}'; img.width = 300; \
           img.onload = () => {{ document.body.append(img); window.cablespaceReady = true; }}; \
           document.body.insertAdjacentHTML('beforeend', '<h2>late</h2><p>drawn after load</p>'); }}, 1500)</script>",
        png_data_url(false)
    );
    let dir = tempfile::tempdir().unwrap();
    let (p, shot) = fixture(dir.path(), &format!("<!doctype html><html><head><title>late</title></head><body>{late}</body></html>"));
    let r = assert_page_ok(&p, &shot);
    assert_eq!(r.settle, "cablespaceReady");
    assert_eq!(r.images.len(), 1);
}

#[test]
fn a_lazy_image_below_the_fold_is_checked_and_shot() {
    // Far below the 800 px viewport: the full-page screenshot reaches it.
    let dir = tempfile::tempdir().unwrap();
    let (p, shot) = fixture(dir.path(), &page(&format!("<div style=\"height:3000px\"></div><img loading=lazy src=\"{}\">", png_data_url(false))));
    let r = assert_page_ok(&p, &shot);
    assert_eq!(r.images.len(), 2);
    assert!(r.screenshot.height > 3000, "{:?}", r.screenshot);
    assert_eq!(image::image_dimensions(&shot).unwrap(), (r.screenshot.width, r.screenshot.height));
}

#[test]
fn a_page_that_never_gets_ready_fails() {
    let dir = tempfile::tempdir().unwrap();
    let (p, shot) = fixture(dir.path(), &page("<script>window.cablespaceReady = false</script>"));
    let r = check_page_with(&p, &shot, &["--ready-timeout", "2"]);
    assert_eq!(r.settle, "timeout");
    let found = problems(&r, &shot);
    assert_eq!(found.len(), 1, "{found:?}");
    assert!(found[0].starts_with("the page did not settle"), "{found:?}");
}

#[test]
fn webgl_renders_headless() {
    // A WebGL canvas cleared to orange must be orange in the screenshot.
    let gl = "<canvas id=c width=200 height=100></canvas><script>\
              const gl = document.getElementById('c').getContext('webgl');\
              gl.clearColor(1.0, 0.5, 0.0, 1.0); gl.clear(gl.COLOR_BUFFER_BIT);</script>";
    let dir = tempfile::tempdir().unwrap();
    let (p, shot) = fixture(dir.path(), &page(gl));
    let r = assert_page_ok(&p, &shot);
    assert!(r.webgl.available, "no WebGL context headless: {:?}", r.webgl);
    let img = image::open(&shot).unwrap().to_rgb8();
    let orange = img.pixels().filter(|px| px.0[0] > 240 && (120..=136).contains(&px.0[1]) && px.0[2] < 16).count();
    assert!(orange >= 190 * 90, "{orange} orange pixels of the 200×100 canvas ({:?})", screenshot_stats(&shot));
}
