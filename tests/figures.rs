//! Every figure as SVG beside its PNG: the figures `run` and `check-path`
//! write, each `NAME.svg` parsed as XML and held against `NAME.png`: the
//! same size, the same title (drawn as text, and as the document's
//! `<title>`), nothing fetched from outside, and each map's raster embedded
//! as PNG data that decodes to the pixels the PNG shows at that place.

use std::collections::BTreeSet;
use std::path::{Path, PathBuf};
use std::process::Command;

use base64::Engine as _;

const BIN: &str = env!("CARGO_BIN_EXE_cablespace");

/// The figures of `run` and `check-path` drawn around rasters (maps, the
/// 3-D view, small multiples); the others are line plots.
const RASTER_FIGURES: [&str; 12] = [
    "capability",
    "coverage",
    "footprints",
    "isotropic_difference",
    "isotropic_difference_top",
    "limits",
    "path_plan",
    "top_surface_difference",
    "top_surface_dynamic",
    "top_surface_static",
    "view3d",
    "winch",
];

/// The 3-D view's guides (axes, labels) are drawn over its raster after it.
const OVERDRAWN: [&str; 1] = ["view3d"];

struct Png {
    width: u32,
    height: u32,
    rgb: Vec<u8>,
    title: String,
}

fn decode_png(bytes: &[u8]) -> Png {
    let decoder = png::Decoder::new(std::io::Cursor::new(bytes));
    let mut reader = decoder.read_info().unwrap();
    let mut buf = vec![0; reader.output_buffer_size().unwrap()];
    let info = reader.next_frame(&mut buf).unwrap();
    assert_eq!((info.color_type, info.bit_depth), (png::ColorType::Rgb, png::BitDepth::Eight));
    buf.truncate(info.buffer_size());
    let title = reader.info().utf8_text.iter().find(|c| c.keyword == "Title").map(|c| c.get_text().unwrap()).unwrap_or_default();
    Png { width: info.width, height: info.height, rgb: buf, title }
}

/// The output directories of `run` (Table 1, every map) and of a
/// `check-path` (its line plot and plan view).
fn outputs(tmp: &Path) -> Vec<PathBuf> {
    let runs: [(&str, &[&str], i32); 2] = [("run", &["run", "--backend", "cpu"], 0), ("path", &["check-path", "assets/paths/crane_up.csv"], 1)];
    runs.iter()
        .map(|(name, args, code)| {
            let out = tmp.join(name);
            let o = Command::new(BIN)
                .current_dir(env!("CARGO_MANIFEST_DIR"))
                .args(*args)
                .arg("-q")
                .arg("--out")
                .arg(&out)
                .env("NODEVICE_SELECT", "1")
                .output()
                .unwrap();
            assert_eq!(o.status.code(), Some(*code), "{name}: {}", String::from_utf8_lossy(&o.stderr));
            out
        })
        .collect()
}

fn stems(dir: &Path, ext: &str) -> BTreeSet<String> {
    std::fs::read_dir(dir)
        .unwrap()
        .filter_map(|e| {
            let p = e.unwrap().path();
            (p.extension().and_then(|e| e.to_str()) == Some(ext)).then(|| p.file_stem().unwrap().to_string_lossy().into_owned())
        })
        .collect()
}

/// An embedded image's place in the whole figure: its own x, y plus those of
/// the nested `<svg>` elements it sits in (stacked figures).
fn placement(node: roxmltree::Node) -> (i64, i64) {
    let num = |n: roxmltree::Node, a: &str| n.attribute(a).map_or(0, |v| v.parse::<i64>().unwrap_or_else(|_| panic!("{a}=\"{v}\" is not whole pixels")));
    let (mut x, mut y) = (num(node, "x"), num(node, "y"));
    for a in node.ancestors().skip(1).filter(|a| a.has_tag_name("svg") && a.parent_element().is_some()) {
        x += num(a, "x");
        y += num(a, "y");
    }
    (x, y)
}

#[test]
fn every_figure_has_an_svg_of_the_same_drawing() {
    let tmp = tempfile::tempdir().unwrap();
    let mut with_rasters = BTreeSet::new();
    let mut figures = 0;
    for dir in outputs(tmp.path()) {
        let (pngs, svgs) = (stems(&dir, "png"), stems(&dir, "svg"));
        assert_eq!(pngs, svgs, "{}: every PNG has its SVG and no SVG is without one", dir.display());
        for name in &pngs {
            figures += 1;
            let png = decode_png(&std::fs::read(dir.join(format!("{name}.png"))).unwrap());
            let text = std::fs::read_to_string(dir.join(format!("{name}.svg"))).unwrap();
            let doc = roxmltree::Document::parse(&text).unwrap_or_else(|e| panic!("{name}.svg is not XML: {e}"));
            let root = doc.root_element();
            assert!(root.has_tag_name(("http://www.w3.org/2000/svg", "svg")), "{name}.svg: root {:?}", root.tag_name());
            let size = (root.attribute("width").unwrap().parse::<u32>().unwrap(), root.attribute("height").unwrap().parse::<u32>().unwrap());
            assert_eq!(size, (png.width, png.height), "{name}: SVG size against the PNG's");
            assert_eq!(root.attribute("viewBox"), Some(format!("0 0 {} {}", png.width, png.height).as_str()), "{name}");

            // Self-contained: no attribute names anything outside the file.
            for n in doc.descendants().filter(|n| n.is_element()) {
                for a in n.attributes() {
                    let v = a.value();
                    assert!(!(v.contains("://") || v.contains("url(")) || v.starts_with("data:"), "{name}.svg: <{} {}=\"{v}\">", n.tag_name().name(), a.name());
                }
                assert!(!n.has_tag_name("script") && !n.has_tag_name("use"), "{name}.svg has a <{}>", n.tag_name().name());
            }

            // The title: the document's, the PNG's, and drawn.
            assert!(!png.title.is_empty(), "{name}.png has no title");
            let title = doc.descendants().find(|n| n.has_tag_name("title")).and_then(|n| n.text()).unwrap_or_default();
            assert_eq!(title, png.title, "{name}: SVG title against the PNG's");
            let drawn: Vec<&str> = doc.descendants().filter(|n| n.has_tag_name("text")).filter_map(|n| n.text()).collect();
            assert!(drawn.contains(&png.title.as_str()), "{name}.svg does not draw its title {:?}", png.title);

            // Rasters: PNG data of the pixels the PNG shows where they lie.
            for image in doc.descendants().filter(|n| n.has_tag_name("image")) {
                with_rasters.insert(name.clone());
                let href = image.attribute("href").unwrap_or_else(|| panic!("{name}.svg: an image without href"));
                let data = href.strip_prefix("data:image/png;base64,").unwrap_or_else(|| panic!("{name}.svg: image href {}…", &href[..href.len().min(40)]));
                let raster = decode_png(&base64::engine::general_purpose::STANDARD.decode(data).unwrap());
                let attr = |a: &str| image.attribute(a).unwrap().parse::<u32>().unwrap();
                assert_eq!((attr("width"), attr("height")), (raster.width, raster.height), "{name}: image size against its data");
                let (x0, y0) = placement(image);
                assert!(x0 >= 0 && y0 >= 0 && x0 as u32 + raster.width <= png.width && y0 as u32 + raster.height <= png.height, "{name}: image at ({x0}, {y0}) outside the figure");
                let mut same = 0usize;
                for y in 0..raster.height {
                    for x in 0..raster.width {
                        let r = ((y * raster.width + x) * 3) as usize;
                        let f = (((y0 as u32 + y) * png.width + x0 as u32 + x) * 3) as usize;
                        same += usize::from(raster.rgb[r..r + 3] == png.rgb[f..f + 3]);
                    }
                }
                let total = (raster.width * raster.height) as usize;
                let share = same as f64 / total as f64;
                if OVERDRAWN.contains(&name.as_str()) {
                    assert!(share > 0.9, "{name}: {same} of {total} raster pixels as in the PNG");
                } else {
                    assert_eq!(same, total, "{name}: the embedded raster differs from the PNG's pixels at ({x0}, {y0})");
                }
            }
        }
    }
    assert_eq!(with_rasters, RASTER_FIGURES.iter().map(|s| s.to_string()).collect(), "the figures with embedded rasters");
    assert!(figures >= 17, "only {figures} figures");
}

/// What the axes say is text in the SVG: the transversal's axis names and
/// a map's, and a colour bar's label with its leading space kept.
#[test]
fn axes_and_labels_are_text() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("run");
    let o = Command::new(BIN)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .args(["sections", "--backend", "cpu", "-q", "--set", "grid.spacing=1", "--out"])
        .arg(&dir)
        .env("NODEVICE_SELECT", "1")
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let texts = |name: &str| -> Vec<String> {
        let text = std::fs::read_to_string(dir.join(format!("{name}.svg"))).unwrap();
        let doc = roxmltree::Document::parse(&text).unwrap();
        doc.descendants().filter(|n| n.has_tag_name("text")).filter_map(|n| n.text().map(String::from)).collect()
    };
    let transversal = texts("transversal_median");
    for label in ["distance along the median transversal (m)", "top height z (m)", "cable length (m)", "cable 1", "cable 4"] {
        assert!(transversal.iter().any(|t| t == label), "transversal_median.svg lacks {label:?}: {transversal:?}");
    }
    let map = texts("top_surface_dynamic");
    for label in ["x (m)", "y (m)", "top height z (m)", "0", "-20", "20"] {
        assert!(map.iter().any(|t| t == label), "top_surface_dynamic.svg lacks {label:?}: {map:?}");
    }
    assert!(map.iter().any(|t| t.starts_with(' ') && t.trim().parse::<f64>().is_ok()), "no colour bar tick label: {map:?}");
}
