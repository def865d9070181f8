//! Robot files from other tools, as cablespace configurations:
//!
//! - **CASPR** (`*_cables.xml`, with the platform mass from the matching
//!   `*_bodies.xml`): the cable set's `cable_ideal` (or other cable model)
//!   elements, their `force_min`/`force_max`, and the base (link 0)
//!   attachment locations as pulleys.
//! - **WireX** (`.wcrfx`, as WireCenter and cdpyr write it): the geometry
//!   chains' `base` points as pulleys and the platform's `mass`. A `.wcrfx`
//!   carries no force limits (WireX keeps them in its algorithm
//!   configuration), so they are given on the command line.
//!
//! cablespace models a point-mass platform on 3 to 16 cables, each with its
//! own tension range (one number when they are all equal); anything else
//! (platform attachment points that do not coincide, i.e. a rigid body, or
//! several moving links, or another cable count) is refused with what the
//! file has.
//!
//! The files are read as untrusted text. A DOCTYPE is accepted (every CASPR
//! model file names its DTD; roxmltree never reads one), but entity
//! declarations are refused, and so is nesting deeper than [`MAX_DEPTH`]:
//! roxmltree parses an element's content by recursion, and tens of thousands
//! of levels overflow the stack (an abort, not an error). Both are checked
//! by one pass over the text before roxmltree sees it.

use std::path::{Path, PathBuf};

use glam::DVec3;

use crate::config::{Config, GridSection, MotionSection, RobotSection};
use crate::error::{Error, Result};

/// What the user gives that a file may lack.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct ImportOptions {
    /// CASPR bodies file (default: `<name>_bodies.xml` beside `<name>_cables.xml`).
    pub bodies: Option<PathBuf>,
    pub tension_min: Option<f64>,
    pub tension_max: Option<f64>,
    pub mass: Option<f64>,
    /// m/s² (default 2, the paper's).
    pub acceleration: Option<f64>,
}

/// An imported robot and what was assumed on the way.
#[derive(Debug, Clone, PartialEq)]
pub struct Imported {
    pub config: Config,
    pub notes: Vec<String>,
}

impl Imported {
    /// The configuration as a commented TOML file.
    pub fn to_toml(&self, source: &Path) -> String {
        let mut t = format!("# Imported by cablespace {} from {}\n", env!("CARGO_PKG_VERSION"), source.display());
        for n in &self.notes {
            t.push_str(&format!("# - {n}\n"));
        }
        t.push('\n');
        t.push_str(&self.config.to_toml());
        t
    }
}

/// Tolerance for "the same platform point", m.
const SAME_POINT_M: f64 = 1e-6;

/// The deepest element nesting a model file may have. CASPR's and WireX's
/// files are about 6 deep; roxmltree's recursive descent takes under 1 KiB
/// of stack a level, so 256 levels fit any thread's stack.
pub const MAX_DEPTH: usize = 256;

/// The most XML nodes (elements, text, comments) a model file may have, a
/// bound on memory for an oversized file; real ones have a few hundred.
const MAX_NODES: u32 = 1_000_000;

/// What a model file lacks and the user can give instead (the mass, the
/// tension range).
fn incomplete(path: &Path, message: impl std::fmt::Display) -> Error {
    Error::ModelIncomplete { path: path.to_path_buf(), message: message.to_string() }
}

fn bad(path: &Path, message: impl std::fmt::Display) -> Error {
    Error::Import { path: path.to_path_buf(), message: message.to_string() }
}

fn read(path: &Path) -> Result<String> {
    std::fs::read_to_string(path).map_err(|e| bad(path, format!("cannot read it: {e}")))
}

fn parse_xml<'a>(path: &Path, text: &'a str) -> Result<roxmltree::Document<'a>> {
    prescan(text).map_err(|message| bad(path, message))?;
    let options = roxmltree::ParsingOptions { allow_dtd: true, nodes_limit: MAX_NODES };
    roxmltree::Document::parse_with_options(text, options).map_err(|e| match e {
        roxmltree::Error::NodesLimitReached => bad(path, format!("more than {MAX_NODES} XML nodes: not a model file")),
        e => bad(path, format!("not XML: {e}")),
    })
}

/// Refuse, without recursion, what roxmltree would recurse on or expand:
/// elements nested deeper than [`MAX_DEPTH`], and entity declarations (a
/// "billion laughs" file expands a few nested entities into gigabytes;
/// external ones name files; model files have none).
///
/// It follows roxmltree's grammar for where markup starts and ends:
/// comments, processing instructions and CDATA end at the first `-->`,
/// `?>`, `]]>`; a start tag at the first `>` outside a quoted attribute
/// value; a DOCTYPE after its external identifier's quoted literals and
/// internal subset, whose ELEMENT/ATTLIST/NOTATION declarations end at the
/// first `>`. Where the text strays from that grammar it is not well-formed,
/// roxmltree refuses it at that point, and the scan stops there.
fn prescan(text: &str) -> std::result::Result<(), String> {
    let b = text.as_bytes();
    let find = |from: usize, pat: &[u8]| b.get(from..)?.windows(pat.len()).position(|w| w == pat).map(|p| from + p + pat.len());
    let mut depth = 0usize;
    let mut i = 0;
    while let Some(p) = b.get(i..).and_then(|r| r.iter().position(|&c| c == b'<')).map(|p| i + p) {
        let rest = &b[p..];
        let next = if rest.starts_with(b"<!--") {
            find(p + 4, b"-->")
        } else if rest.starts_with(b"<?") {
            find(p + 2, b"?>")
        } else if rest.starts_with(b"<![CDATA[") {
            find(p + 9, b"]]>")
        } else if rest.starts_with(b"<!DOCTYPE") {
            doctype_end(b, p + 9)?
        } else if rest.starts_with(b"<!") {
            None
        } else if rest.starts_with(b"</") {
            depth = depth.saturating_sub(1);
            Some(p + 2)
        } else {
            match start_tag_end(b, p + 1) {
                Some((end, empty)) => {
                    if !empty {
                        depth += 1;
                        if depth > MAX_DEPTH {
                            return Err(format!(
                                "its XML is nested more than {MAX_DEPTH} elements deep (the limit; model files are about 6 deep)"
                            ));
                        }
                    }
                    Some(end)
                }
                None => None,
            }
        };
        match next {
            Some(n) => i = n,
            None => return Ok(()), // not well-formed from p on: roxmltree says why
        }
    }
    Ok(())
}

/// After the `<` of a start tag: the index after its `>` and whether it is
/// empty (`/>`); `None` where roxmltree would refuse it (a `<` inside it,
/// or no end).
fn start_tag_end(b: &[u8], from: usize) -> Option<(usize, bool)> {
    let mut quote = None;
    for (j, &c) in b.iter().enumerate().skip(from) {
        match (quote, c) {
            (_, b'<') => return None,
            (Some(q), _) if c == q => quote = None,
            (Some(_), _) => {}
            (None, b'"' | b'\'') => quote = Some(c),
            (None, b'>') => return Some((j + 1, b[j - 1] == b'/')),
            (None, _) => {}
        }
    }
    None
}

/// After `<!DOCTYPE`: the index after its closing `>`, `None` where roxmltree
/// would refuse it, or the reason an entity declaration is refused.
fn doctype_end(b: &[u8], from: usize) -> std::result::Result<Option<usize>, String> {
    let find = |from: usize, pat: &[u8]| b.get(from..)?.windows(pat.len()).position(|w| w == pat).map(|p| from + p + pat.len());
    // Name and external identifier, up to `>` or the internal subset's `[`.
    let mut j = from;
    loop {
        match b.get(j) {
            None | Some(b'<') => return Ok(None),
            Some(b'>') => return Ok(Some(j + 1)),
            Some(b'[') => break,
            Some(&q @ (b'"' | b'\'')) => match b[j + 1..].iter().position(|&c| c == q) {
                Some(k) => j += k + 2,
                None => return Ok(None),
            },
            Some(_) => j += 1,
        }
    }
    j += 1;
    loop {
        while b.get(j).is_some_and(u8::is_ascii_whitespace) {
            j += 1;
        }
        let rest = &b[j.min(b.len())..];
        let next = if rest.starts_with(b"<!ENTITY") {
            return Err("it declares an XML entity (<!ENTITY ...> in its DOCTYPE): model files have none, and cablespace \
                        expands none (entities can name other files or expand to gigabytes)"
                .into());
        } else if rest.starts_with(b"<!--") {
            find(j + 4, b"-->")
        } else if rest.starts_with(b"<?") {
            find(j + 2, b"?>")
        } else if rest.starts_with(b"<!ELEMENT") || rest.starts_with(b"<!ATTLIST") || rest.starts_with(b"<!NOTATION") {
            find(j, b">")
        } else if rest.starts_with(b"]") {
            let mut k = j + 1;
            while b.get(k).is_some_and(u8::is_ascii_whitespace) {
                k += 1;
            }
            return Ok((b.get(k) == Some(&b'>')).then_some(k + 1));
        } else {
            None
        };
        match next {
            Some(n) => j = n,
            None => return Ok(None),
        }
    }
}

fn number(path: &Path, what: &str, s: &str) -> Result<f64> {
    s.trim().parse::<f64>().ok().filter(|v| v.is_finite()).ok_or_else(|| bad(path, format!("{what} `{}` is not a number", s.trim())))
}

fn vector(path: &Path, what: &str, s: &str) -> Result<DVec3> {
    let v: Vec<f64> = s.split_whitespace().map(|p| number(path, what, p)).collect::<Result<_>>()?;
    match v[..] {
        [x, y, z] => Ok(DVec3::new(x, y, z)),
        _ => Err(bad(path, format!("{what} `{}` is not three numbers", s.trim()))),
    }
}

/// Import a CASPR cables file or a WireX `.wcrfx`, by content.
pub fn import(path: &Path, options: &ImportOptions) -> Result<Imported> {
    let text = read(path)?;
    let doc = parse_xml(path, &text)?;
    match doc.root_element().tag_name().name() {
        "cables" => caspr(path, &doc, options),
        "models" => wirex(path, &doc, options),
        other => Err(bad(
            path,
            format!("root element <{other}> is neither a CASPR cables file (<cables>) nor a WireX .wcrfx (<models>)"),
        )),
    }
}

struct Cable {
    name: String,
    pulley: DVec3,
    platform: DVec3,
    limits: Option<(f64, f64)>,
}

fn caspr(path: &Path, doc: &roxmltree::Document, options: &ImportOptions) -> Result<Imported> {
    let root = doc.root_element();
    let set_id = root.attribute("default_cable_set");
    let sets: Vec<_> = root.children().filter(|n| n.has_tag_name("cable_set")).collect();
    let set = sets
        .iter()
        .find(|s| set_id.is_none() || s.attribute("id") == set_id)
        .ok_or_else(|| bad(path, format!("no cable_set `{}`", set_id.unwrap_or("?"))))?;
    let mut notes = vec![format!("CASPR cable set `{}`", set.attribute("id").unwrap_or("?"))];
    let mut cables = Vec::new();
    for c in set.children().filter(|n| n.is_element()) {
        let name = c.attribute("name").unwrap_or("?").to_string();
        if c.tag_name().name() != "cable_ideal" {
            notes.push(format!("{name} is a {}; cablespace uses its attachment points as an ideal cable", c.tag_name().name()));
        }
        let prop = |tag: &str| -> Option<String> {
            c.descendants().find(|n| n.has_tag_name(tag)).and_then(|n| n.text()).map(str::to_string)
        };
        let limits = match (prop("force_min"), prop("force_max")) {
            (Some(lo), Some(hi)) => Some((number(path, "force_min", &lo)?, number(path, "force_max", &hi)?)),
            _ => None,
        };
        let (mut pulley, mut platform) = (None, None);
        for a in c.descendants().filter(|n| n.has_tag_name("attachment")) {
            let link = a.children().find(|n| n.has_tag_name("link")).and_then(|n| n.text()).unwrap_or("").trim().to_string();
            let location = a.children().find(|n| n.has_tag_name("location")).and_then(|n| n.text()).unwrap_or("");
            let p = vector(path, &format!("{name} attachment location"), location)?;
            match link.as_str() {
                "0" => pulley = Some(p),
                "1" => platform = Some(p),
                other => return Err(bad(path, format!("{name} attaches to link {other}: cablespace models one moving body (link 1)"))),
            }
        }
        let (Some(pulley), Some(platform)) = (pulley, platform) else {
            return Err(bad(path, format!("{name} needs one attachment on link 0 (the base) and one on link 1 (the platform)")));
        };
        cables.push(Cable { name, pulley, platform, limits });
    }
    let bodies = options.bodies.clone().or_else(|| {
        let name = path.file_name()?.to_string_lossy().to_string();
        let stem = name.strip_suffix("_cables.xml")?;
        Some(path.with_file_name(format!("{stem}_bodies.xml")))
    });
    let mass = match (options.mass, bodies) {
        (Some(m), _) => {
            notes.push(format!("mass {m} kg from the command line"));
            m
        }
        (None, Some(b)) if !b.exists() && options.bodies.is_none() => {
            return Err(incomplete(
                path,
                format!("no platform mass: {} (the CASPR bodies file beside it) does not exist; give the bodies file or the platform mass", b.display()),
            ));
        }
        (None, Some(b)) => {
            let text = read(&b)?;
            let doc = parse_xml(&b, &text)?;
            let links: Vec<_> = doc.descendants().filter(|n| n.tag_name().name().starts_with("link_")).collect();
            if links.len() != 1 {
                return Err(bad(&b, format!("{} moving links: cablespace models one platform", links.len())));
            }
            let m = links[0].descendants().find(|n| n.has_tag_name("mass")).and_then(|n| n.text()).ok_or_else(|| bad(&b, "no <mass>"))?;
            notes.push(format!("mass from {}", b.display()));
            number(&b, "mass", m)?
        }
        (None, None) => return Err(incomplete(path, "no platform mass: give the CASPR bodies file or the platform mass")),
    };
    finish(path, cables, mass, options, notes)
}

fn wirex(path: &Path, doc: &roxmltree::Document, options: &ImportOptions) -> Result<Imported> {
    let robots: Vec<_> = doc.descendants().filter(|n| n.has_tag_name("robot")).collect();
    let robot = match robots[..] {
        [] => return Err(bad(path, "no <robot> in the .wcrfx")),
        [r] => r,
        _ => return Err(bad(path, format!("{} <robot> elements: a .wcrfx for cablespace holds one robot (split the file, one robot each)", robots.len()))),
    };
    // A point-mass platform has three translational degrees of freedom.
    match robot.attribute("motionpattern") {
        None | Some("3T") => {}
        Some(other) => {
            return Err(bad(
                path,
                format!(
                    "motionpattern=\"{other}\": cablespace models a point-mass platform that translates in 3-D (motionpattern=\"3T\"); \
                     a pattern with rotations (R) or fewer translations is another robot, whose workspace this model does not describe"
                ),
            ));
        }
    }
    for tag in ["geometry", "platform"] {
        let n = robot.children().filter(|c| c.has_tag_name(tag)).count();
        if n > 1 {
            return Err(bad(path, format!("the robot has {n} <{tag}> elements: a point-mass robot has one (which one is meant cannot be guessed)")));
        }
    }
    let attr_point = |n: roxmltree::Node, what: &str| -> Result<DVec3> {
        let c = |a: &str| n.attribute(a).ok_or_else(|| bad(path, format!("{what} lacks `{a}`"))).and_then(|v| number(path, what, v));
        Ok(DVec3::new(c("x")?, c("y")?, c("z")?))
    };
    let mut cables = Vec::new();
    for chain in robot.descendants().filter(|n| n.has_tag_name("chain")) {
        let id = chain.attribute("id").unwrap_or("?");
        let base = chain.children().find(|n| n.has_tag_name("base")).ok_or_else(|| bad(path, format!("chain {id} has no <base>")))?;
        let platform =
            chain.children().find(|n| n.has_tag_name("platform")).ok_or_else(|| bad(path, format!("chain {id} has no <platform>")))?;
        cables.push(Cable {
            name: format!("chain {id}"),
            pulley: attr_point(base, &format!("chain {id} base"))?,
            platform: attr_point(platform, &format!("chain {id} platform"))?,
            limits: None,
        });
    }
    let mut notes = vec![format!("WireX robot `{}`", robot.attribute("name").unwrap_or("?"))];
    let file_mass = robot.children().find(|n| n.has_tag_name("platform")).and_then(|p| p.attribute("mass"));
    let mass = match (options.mass, file_mass) {
        (Some(m), _) => m,
        (None, Some(m)) => number(path, "platform mass", m)?,
        (None, None) => return Err(incomplete(path, "no platform mass in the .wcrfx: give the platform mass")),
    };
    notes.push("a .wcrfx has no force limits (WireX keeps them in the algorithm configuration): they come from the command line".into());
    finish(path, cables, mass, options, notes)
}

fn finish(path: &Path, cables: Vec<Cable>, mass: f64, options: &ImportOptions, mut notes: Vec<String>) -> Result<Imported> {
    let (fewest, most) = (crate::physics::many_cables::MIN_CABLES, crate::physics::many_cables::MAX_CABLES);
    if !(fewest..=most).contains(&cables.len()) {
        return Err(bad(path, format!("{} cables: cablespace models rigs of {fewest} to {most} cables", cables.len())));
    }
    let p0 = cables[0].platform;
    if let Some(c) = cables.iter().find(|c| c.platform.distance(p0) > SAME_POINT_M) {
        return Err(bad(
            path,
            format!(
                "the cables meet the platform at different points ({} at {:?}, {} at {:?}): this is a rigid-body platform, whose orientation \
                 and moments the cables also hold; cablespace models a point-mass platform (every cable at one point), so it cannot represent it",
                cables[0].name,
                p0.to_array(),
                c.name,
                c.platform.to_array()
            ),
        ));
    }
    if p0.length() > SAME_POINT_M {
        notes.push(format!("platform attachment point {:?} taken as the platform's position", p0.to_array()));
    }
    // Each cable's range: the command line's where given (for every cable),
    // else the file's.
    let mut limits = Vec::with_capacity(cables.len());
    for c in &cables {
        let (lo, hi) = match (options.tension_min, options.tension_max, c.limits) {
            (Some(lo), Some(hi), _) => (lo, hi),
            (lo, hi, Some((a, b))) => (lo.unwrap_or(a), hi.unwrap_or(b)),
            (_, _, None) if cables.iter().all(|c| c.limits.is_none()) => {
                return Err(incomplete(path, "no cable force limits in the file: give the tension range"));
            }
            (_, _, None) => return Err(incomplete(path, format!("{} has no force limits in the file: give the tension range", c.name))),
        };
        limits.push((lo, hi));
    }
    if let (Some(lo), Some(hi)) = (options.tension_min, options.tension_max) {
        notes.push(format!("tension limits [{lo}, {hi}] N from the command line"));
    }
    let limit = |pick: fn(&(f64, f64)) -> f64| -> crate::config::TensionLimit {
        let v: Vec<f64> = limits.iter().map(pick).collect();
        if v.iter().all(|x| *x == v[0]) { v[0].into() } else { crate::config::TensionLimit::PerCable(v) }
    };
    let (tension_min, tension_max) = (limit(|l| l.0), limit(|l| l.1));
    if matches!(tension_min, crate::config::TensionLimit::PerCable(_)) || matches!(tension_max, crate::config::TensionLimit::PerCable(_)) {
        notes.push("the cables' force limits differ: each keeps its own (robot.tension_min / tension_max as arrays, in pulley order)".into());
    }
    if cables.iter().all(|c| c.pulley.z <= SAME_POINT_M) {
        notes.push("all pulleys are at z ≤ 0: cablespace's grid starts at the ground z = 0 by default; set grid.z for this rig".into());
    }
    let acceleration = options.acceleration.unwrap_or(2.0);
    if options.acceleration.is_none() {
        notes.push("motion.acceleration = 2 m/s² (the paper's; not in the file)".into());
    }
    notes.push("gravity 9.8 m/s² along −z".into());
    // A grid of about 100 nodes across the rig, at a round spacing.
    let (lo, hi) = cables.iter().fold((DVec3::INFINITY, DVec3::NEG_INFINITY), |(a, b), c| (a.min(c.pulley), b.max(c.pulley)));
    let raw = ((hi - lo).max_element() / 100.0).max(1e-6);
    let magnitude = 10f64.powf(raw.log10().floor());
    let spacing = [1.0, 2.0, 5.0, 10.0].iter().map(|m| m * magnitude).find(|s| *s >= raw).unwrap_or(raw);
    notes.push(format!("grid.spacing = {spacing} m (about 100 nodes across the rig)"));
    let config = Config {
        robot: RobotSection {
            mast_height: None,
            mast_spacing: None,
            centre: None,
            pulleys: Some(cables.iter().map(|c| c.pulley.to_array()).collect()),
            mass,
            gravity: 9.8,
            tension_min,
            tension_max,
            safety_factor: None,
            external_force: [0.0; 3],
        },
        motion: MotionSection { acceleration, acceleration_box: None, acceleration_list: Vec::new() },
        grid: GridSection { spacing, ..GridSection::default() },
        site: Default::default(),
        wind: None,
        cables: None,
    };
    config.validate().map_err(|message| bad(path, message))?;
    Ok(Imported { config, notes })
}

#[cfg(test)]
mod tests {
    use super::{MAX_DEPTH, prescan};

    fn deep(n: usize, open: &str, close: &str) -> String {
        format!("<r>{}{}</r>", open.repeat(n - 1), close.repeat(n - 1))
    }

    #[test]
    fn prescan_counts_element_depth_as_roxmltree_nests() {
        assert!(prescan(&deep(MAX_DEPTH, "<a>", "</a>")).is_ok());
        assert!(prescan(&deep(MAX_DEPTH + 1, "<a>", "</a>")).unwrap_err().contains("nested more than 256"));
        // Siblings, empty elements and closed ones do not add up.
        assert!(prescan(&format!("<r>{}</r>", "<a><b/></a><c x='1' />".repeat(10 * MAX_DEPTH))).is_ok());
        // Attribute values with `>`, `/>` and quotes of the other kind; a
        // value ending in `/` is not an empty-element tag.
        let tricky = "<a x=\"/>\" y='\"/>'>";
        assert!(prescan(&deep(MAX_DEPTH + 1, tricky, "</a>")).is_err());
        assert!(prescan(&deep(MAX_DEPTH + 1, "<a x=\"/\">", "</a>")).is_err());
        // Markup inside comments, CDATA, PIs and the DOCTYPE is not elements...
        for wrap in ["<!--{}-->", "<![CDATA[{}]]>", "<?pi {}?>"] {
            let inner = "<a>".repeat(2 * MAX_DEPTH);
            assert!(prescan(&format!("<r>{}</r>", wrap.replace("{}", &inner))).is_ok(), "{wrap}");
        }
        let doctype = format!(
            "<!DOCTYPE r PUBLIC \"<a>\" \"]>{}\" [\n <!-- ]> <!ENTITY --> <?pi ]> ?>\n <!ATTLIST r x CDATA \"v\">\n]>\n",
            "<a>".repeat(2 * MAX_DEPTH)
        );
        assert!(prescan(&format!("{doctype}<r/>")).is_ok());
        assert!(super::parse_xml(std::path::Path::new("x.xml"), &format!("{doctype}<r/>")).is_ok(), "roxmltree reads it as the scan does");
        // ... but what follows them is.
        assert!(prescan(&format!("{doctype}{}", deep(MAX_DEPTH + 1, "<!-- <a> --><a><![CDATA[</a>]]>", "</a>"))).is_err());
        // Text with `>` is text.
        assert!(prescan(&deep(MAX_DEPTH + 1, "<a>1 > 0", "</a>")).is_err());
    }

    #[test]
    fn prescan_refuses_entity_declarations_only_in_the_doctype() {
        for subset in ["<!ENTITY a \"b\">", "<!ENTITY % p SYSTEM \"x\">", "<!-- c --> <!ATTLIST r x CDATA #IMPLIED> <!ENTITY a \"b\">"] {
            let e = prescan(&format!("<!DOCTYPE r [ {subset} ]><r/>")).unwrap_err();
            assert!(e.contains("declares an XML entity"), "{subset}: {e}");
        }
        let quoted = "<!DOCTYPE r SYSTEM \"<!ENTITY\"><r/>";
        for ok in [quoted, "<!DOCTYPE r [ <!-- <!ENTITY a 'b'> --> ]><r/>", "<r><!-- <!ENTITY a 'b'> --></r>"] {
            assert!(prescan(ok).is_ok(), "{ok}");
        }
    }

    #[test]
    fn an_oversized_file_is_refused_by_its_node_count() {
        let text = format!("<r>{}</r>", "<a/>".repeat(super::MAX_NODES as usize));
        let e = super::parse_xml(std::path::Path::new("x.xml"), &text).unwrap_err().to_string();
        assert!(e.contains("more than 1000000 XML nodes"), "{e}");
    }

    #[test]
    fn prescan_stops_where_the_text_is_not_xml() {
        // roxmltree refuses these; the scan must not panic or loop.
        let cut = ["", "<", "<a", "<a x='", "<a/", "</", "<?", "<!--", "<![CDATA[", "plain text"];
        let doctypes = ["<!DOCTYPE", "<!DOCTYPE r [", "<!DOCTYPE r [ ]", "<!DOCTYPE r \"", "<!DOCTYPE r [ %p; ]>"];
        for text in cut.into_iter().chain(doctypes) {
            assert!(prescan(text).is_ok(), "{text}");
            assert!(super::parse_xml(std::path::Path::new("x.xml"), text).is_err(), "{text}");
        }
    }
}
