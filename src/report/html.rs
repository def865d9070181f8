//! Self-contained HTML pages (the run's report, the comparison of two rigs,
//! a study's results): one file that opens with a double click, offline.
//!
//! Everything a page shows is inside it: figures as `data:` URIs, the style
//! sheet and scripts inline, no web fonts. The page's Content-Security-Policy
//! forbids every network fetch, so a page that would reach out fails loudly
//! in the browser instead of quietly depending on a connection. Text is
//! escaped here, once; callers pass plain strings.

use std::fmt::Write as _;

use base64::Engine as _;

/// The style sheet of every page: readable on screen and on paper, system
/// fonts only.
const STYLE: &str = r#"
:root { --ink: #1d2329; --muted: #5b6670; --rule: #d5dbe0; --band: #f3f5f7; --warn: #8a5a00; --warn-bg: #fff6e0; --accent: #1f5f99; }
* { box-sizing: border-box; }
body { margin: 0; color: var(--ink); background: #fff; font: 15px/1.45 system-ui, -apple-system, "Segoe UI", "DejaVu Sans", Arial, sans-serif; }
header.page { padding: 20px 32px 14px; border-bottom: 3px solid var(--accent); background: var(--band); }
header.page h1 { margin: 0 0 4px; font-size: 24px; }
header.page p { margin: 0; color: var(--muted); }
nav.toc { padding: 8px 32px; border-bottom: 1px solid var(--rule); font-size: 14px; }
nav.toc a { margin-right: 14px; color: var(--accent); text-decoration: none; }
main { padding: 8px 32px 32px; max-width: 1400px; }
h2 { margin: 28px 0 8px; padding-bottom: 4px; border-bottom: 1px solid var(--rule); font-size: 19px; }
h3 { margin: 18px 0 6px; font-size: 16px; }
p { margin: 6px 0; max-width: 70em; }
p.note { color: var(--muted); font-size: 13px; }
.table-wrap { max-width: 100%; overflow-x: auto; }
table { border-collapse: collapse; margin: 8px 0 14px; font-size: 14px; }
th, td { padding: 4px 10px; border-bottom: 1px solid var(--rule); text-align: left; vertical-align: top; }
th { background: var(--band); font-weight: 600; }
td.num, th.num { text-align: right; font-variant-numeric: tabular-nums; white-space: nowrap; }
table.kv th { background: none; font-weight: 500; color: var(--muted); }
ul.warnings { margin: 8px 0; padding: 8px 12px 8px 32px; background: var(--warn-bg); border-left: 4px solid var(--warn); max-width: 70em; }
ul.warnings li { margin: 2px 0; }
.figures { display: flex; flex-wrap: wrap; gap: 18px; align-items: flex-start; }
figure { margin: 8px 0; max-width: 100%; }
figure img { display: block; max-width: 100%; height: auto; border: 1px solid var(--rule); }
figcaption { margin-top: 4px; color: var(--muted); font-size: 13px; max-width: 60em; }
footer.page { padding: 12px 32px; border-top: 1px solid var(--rule); color: var(--muted); font-size: 12px; }
@media print { nav.toc { display: none; } h2 { break-after: avoid; } figure { break-inside: avoid; } }
"#;

/// Escape text for HTML element content and attribute values.
pub fn escape(text: &str) -> String {
    let mut out = String::with_capacity(text.len());
    for c in text.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            '\'' => out.push_str("&#39;"),
            c => out.push(c),
        }
    }
    out
}

/// A `data:` URI of `bytes` with `mime` type.
pub fn data_uri(mime: &str, bytes: &[u8]) -> String {
    format!("data:{mime};base64,{}", base64::engine::general_purpose::STANDARD.encode(bytes))
}

/// A table of text cells; columns marked numeric are right-aligned.
#[derive(Debug, Clone, Default)]
pub struct Table {
    pub header: Vec<String>,
    pub rows: Vec<Vec<String>>,
    /// Per column: right-align (numbers).
    pub numeric: Vec<bool>,
    pub caption: Option<String>,
}

impl Table {
    /// A table with `header`; columns after the first are numeric.
    pub fn new<S: Into<String>>(header: impl IntoIterator<Item = S>) -> Self {
        let header: Vec<String> = header.into_iter().map(Into::into).collect();
        let numeric = (0..header.len()).map(|i| i > 0).collect();
        Table { header, rows: Vec::new(), numeric, caption: None }
    }

    pub fn row<S: Into<String>>(&mut self, cells: impl IntoIterator<Item = S>) -> &mut Self {
        self.rows.push(cells.into_iter().map(Into::into).collect());
        self
    }

    pub fn with_caption(mut self, caption: impl Into<String>) -> Self {
        self.caption = Some(caption.into());
        self
    }

    fn html(&self, class: Option<&str>) -> String {
        let mut s = String::new();
        let key_value = class.is_some();
        let class = class.map(|c| format!(" class=\"{c}\"")).unwrap_or_default();
        // Wide tables scroll inside the page instead of widening it.
        let _ = write!(s, "<div class=\"table-wrap\"><table{class}>");
        if let Some(c) = &self.caption {
            let _ = write!(s, "<caption>{}</caption>", escape(c));
        }
        let cell_class = |i: usize| if self.numeric.get(i).copied().unwrap_or(false) { " class=\"num\"" } else { "" };
        if !self.header.is_empty() {
            s.push_str("<thead><tr>");
            for (i, h) in self.header.iter().enumerate() {
                let _ = write!(s, "<th{}>{}</th>", cell_class(i), escape(h));
            }
            s.push_str("</tr></thead>");
        }
        s.push_str("<tbody>");
        for row in &self.rows {
            s.push_str("<tr>");
            for (i, c) in row.iter().enumerate() {
                // A key-value table's first column is a header cell.
                let tag = if key_value && i == 0 { "th" } else { "td" };
                let _ = write!(s, "<{tag}{}>{}</{tag}>", cell_class(i), escape(c));
            }
            s.push_str("</tr>");
        }
        s.push_str("</tbody></table></div>\n");
        s
    }
}

/// A figure to embed: the image's bytes and what it shows.
#[derive(Debug, Clone, Copy)]
pub struct Image<'a> {
    /// PNG or SVG bytes.
    pub bytes: &'a [u8],
    pub mime: &'a str,
    /// What the figure shows (shown under it, and its alt text).
    pub caption: &'a str,
    /// The file beside the page it was read from, named in the caption.
    pub file: Option<&'a str>,
}

/// One self-contained page under construction.
#[derive(Debug, Clone)]
pub struct HtmlPage {
    title: String,
    subtitle: String,
    /// (anchor, heading) of each section, for the table of contents.
    sections: Vec<(String, String)>,
    body: String,
    scripts: Vec<String>,
}

impl HtmlPage {
    pub fn new(title: &str, subtitle: &str) -> Self {
        HtmlPage { title: title.to_string(), subtitle: subtitle.to_string(), sections: Vec::new(), body: String::new(), scripts: Vec::new() }
    }

    /// A new section, listed in the table of contents.
    pub fn section(&mut self, anchor: &str, heading: &str) -> &mut Self {
        let _ = writeln!(self.body, "<h2 id=\"{}\">{}</h2>", escape(anchor), escape(heading));
        self.sections.push((anchor.to_string(), heading.to_string()));
        self
    }

    pub fn paragraph(&mut self, text: &str) -> &mut Self {
        let _ = writeln!(self.body, "<p>{}</p>", escape(text));
        self
    }

    /// A paragraph in small muted type (sources, conventions).
    pub fn note(&mut self, text: &str) -> &mut Self {
        let _ = writeln!(self.body, "<p class=\"note\">{}</p>", escape(text));
        self
    }

    /// A highlighted list of things the reader must not miss; nothing when
    /// `items` is empty.
    pub fn warnings(&mut self, items: &[String]) -> &mut Self {
        if items.is_empty() {
            return self;
        }
        self.body.push_str("<ul class=\"warnings\">");
        for w in items {
            let _ = write!(self.body, "<li>{}</li>", escape(w));
        }
        self.body.push_str("</ul>\n");
        self
    }

    /// Two columns: a label and its value.
    pub fn key_values(&mut self, rows: &[(String, String)]) -> &mut Self {
        let mut t = Table { numeric: vec![false, false], ..Table::default() };
        for (k, v) in rows {
            t.row([k.clone(), v.clone()]);
        }
        self.body.push_str(&t.html(Some("kv")));
        self
    }

    pub fn table(&mut self, table: &Table) -> &mut Self {
        self.body.push_str(&table.html(None));
        self
    }

    /// Figures side by side (wrapping to the page's width).
    pub fn figures(&mut self, images: &[Image<'_>]) -> &mut Self {
        if images.is_empty() {
            return self;
        }
        self.body.push_str("<div class=\"figures\">\n");
        for im in images {
            let caption = match im.file {
                Some(f) => format!("{} ({f})", im.caption),
                None => im.caption.to_string(),
            };
            let _ = writeln!(
                self.body,
                "<figure><img src=\"{}\" alt=\"{}\"><figcaption>{}</figcaption></figure>",
                data_uri(im.mime, im.bytes),
                escape(im.caption),
                escape(&caption)
            );
        }
        self.body.push_str("</div>\n");
        self
    }

    /// Markup made by the caller (already escaped), e.g. a viewer's container.
    pub fn raw(&mut self, html: &str) -> &mut Self {
        self.body.push_str(html);
        self.body.push('\n');
        self
    }

    /// A script run after the page's content, in order.
    pub fn script(&mut self, js: &str) -> &mut Self {
        self.scripts.push(js.to_string());
        self
    }

    /// The whole document. `footer` says what wrote it (no date: the same
    /// inputs give the same page).
    pub fn finish(&self, footer: &str) -> String {
        let mut s = String::new();
        s.push_str("<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n");
        s.push_str("<meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\n");
        // Nothing may be fetched: images are data: URIs, styles and scripts inline.
        s.push_str("<meta http-equiv=\"Content-Security-Policy\" content=\"default-src 'none'; img-src data: blob:; style-src 'unsafe-inline'; script-src 'unsafe-inline'\">\n");
        let _ = writeln!(s, "<title>{}</title>", escape(&self.title));
        let _ = writeln!(s, "<style>{STYLE}</style>\n</head>\n<body>");
        let _ = writeln!(s, "<header class=\"page\"><h1>{}</h1><p>{}</p></header>", escape(&self.title), escape(&self.subtitle));
        if self.sections.len() > 1 {
            s.push_str("<nav class=\"toc\">");
            for (anchor, heading) in &self.sections {
                let _ = write!(s, "<a href=\"#{}\">{}</a>", escape(anchor), escape(heading));
            }
            s.push_str("</nav>\n");
        }
        s.push_str("<main>\n");
        s.push_str(&self.body);
        s.push_str("</main>\n");
        let _ = writeln!(s, "<footer class=\"page\">{}</footer>", escape(footer));
        for js in &self.scripts {
            let _ = writeln!(s, "<script>\n{js}\n</script>");
        }
        // The browser tests wait for this flag (set once every script ran).
        s.push_str("<script>window.cablespaceReady = true;</script>\n</body>\n</html>\n");
        s
    }
}

/// The footer of every page.
pub fn generator_footer() -> String {
    format!("Written by cablespace {} (static and dynamic workspaces after Yu, Qiu & Su 2013; the model is docs/model.md).", env!("CARGO_PKG_VERSION"))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn text_is_escaped_everywhere() {
        let mut p = HtmlPage::new("a <b> & \"c\"", "it's");
        p.section("s", "<h>").paragraph("x < y").warnings(&["<w>".into()]);
        let mut t = Table::new(["<k>", "v"]);
        t.row(["<script>", "1 & 2"]);
        p.table(&t);
        let html = p.finish("<f>");
        for raw in ["<b>", "<h>", "<w>", "<k>", "<script>alert", "<f>", "<script>\n<"] {
            assert!(!html.contains(raw), "{raw} not escaped");
        }
        assert!(html.contains("&lt;script&gt;") && html.contains("1 &amp; 2") && html.contains("it&#39;s"));
    }

    #[test]
    fn figures_are_embedded_not_linked() {
        let mut p = HtmlPage::new("t", "s");
        p.figures(&[Image { bytes: b"\x89PNG", mime: "image/png", caption: "c", file: Some("f.png") }]);
        let html = p.finish("");
        assert!(html.contains("src=\"data:image/png;base64,iVBORw==\""), "{html}");
        assert!(!html.contains("src=\"f.png\"") && html.contains("c (f.png)"));
        assert!(html.contains("default-src 'none'"));
    }

    #[test]
    fn a_single_section_has_no_table_of_contents() {
        let mut p = HtmlPage::new("t", "s");
        p.section("a", "A");
        assert!(!p.finish("").contains("<nav"));
        p.section("b", "B");
        assert!(p.finish("").contains("<nav class=\"toc\"><a href=\"#a\">A</a><a href=\"#b\">B</a></nav>"));
    }
}
