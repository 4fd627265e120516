//! The report as one HTML page: inline SVG and CSS, no script, no external resource; print CSS
//! puts each section on a new page and keeps figures whole.

use super::doc::{Block, Figure, Section, Table};
use crate::report::svg::escape;
use std::fmt::Write as _;

const CSS: &str = "
body { font-family: 'DejaVu Sans', Helvetica, Arial, sans-serif; color: #111; margin: 2em auto;
  max-width: 1200px; padding: 0 1.5em; line-height: 1.45; }
h1 { font-size: 1.6em; border-bottom: 2px solid #333; padding-bottom: .3em; }
h2 { font-size: 1.3em; margin-top: 2em; border-bottom: 1px solid #999; }
nav ol { columns: 2; }
.banner { background: #fff3cd; border: 2px solid #c58a00; padding: .8em 1em; font-weight: bold; }
.callout { background: #eef3fa; border-left: 4px solid #2a4f8f; padding: .6em 1em; }
table { border-collapse: collapse; margin: 1em 0; font-size: .9em; }
th, td { border: 1px solid #bbb; padding: .25em .5em; text-align: left; vertical-align: top; }
td.num { text-align: right; font-variant-numeric: tabular-nums; white-space: nowrap; }
th { background: #f0f0f0; }
.table { overflow-x: auto; }
.tables { display: grid; grid-template-columns: repeat(auto-fill, minmax(520px, 1fr)); gap: 0 1.5em; }
.tables table { font-size: .8em; }
.tables p { margin: .6em 0 0; font-weight: bold; font-size: .9em; }
.figures { display: grid; grid-template-columns: repeat(auto-fill, minmax(420px, 1fr)); gap: 1em; }
figure { margin: 0; break-inside: avoid; }
figure svg { width: 100%; height: auto; border: 1px solid #ddd; }
figcaption { font-size: .9em; color: #333; }
pre { background: #f7f7f7; border: 1px solid #ddd; padding: .8em; overflow-x: auto; font-size: .85em; }
@media print {
  body { margin: 0; max-width: none; }
  nav { display: none; }
  section { break-before: page; }
  section:first-of-type { break-before: auto; }
  .figures, .tables { display: block; }
  .table { overflow: visible; }
  figure { margin-bottom: 1em; }
  pre { white-space: pre-wrap; }
}
";

/// The page.
pub fn html(title: &str, banner: Option<&str>, sections: &[Section]) -> String {
    let mut s = String::new();
    let _ = write!(
        s,
        "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n<meta \
         name=\"viewport\" content=\"width=device-width, initial-scale=1\">\n<title>{}</title>\n\
         <style>{CSS}</style>\n</head>\n<body>\n<h1>{}</h1>\n",
        escape(title),
        escape(title)
    );
    if let Some(b) = banner {
        let _ = writeln!(s, "<p class=\"banner\" id=\"partial\">{}</p>", escape(b));
    }
    s.push_str("<nav><ol>\n");
    for sec in sections {
        let _ = writeln!(
            s,
            "<li><a href=\"#{}\">{}</a></li>",
            sec.id,
            escape(&sec.title)
        );
    }
    s.push_str("</ol></nav>\n");
    let mut figure_no = 0;
    for sec in sections {
        let _ = writeln!(
            s,
            "<section id=\"{}\">\n<h2>{}</h2>",
            sec.id,
            escape(&sec.title)
        );
        for b in &sec.blocks {
            match b {
                Block::Para(t) => {
                    let _ = writeln!(s, "<p>{}</p>", escape(t));
                }
                Block::Callout(t) => {
                    let _ = writeln!(s, "<p class=\"callout\">{}</p>", escape(t));
                }
                Block::Table(t) => table(&mut s, t),
                Block::Tables(ts) => {
                    s.push_str("<div class=\"tables\">\n");
                    for (head, t) in ts {
                        let _ = writeln!(s, "<div><p>{}</p>", escape(head));
                        table(&mut s, t);
                        s.push_str("</div>\n");
                    }
                    s.push_str("</div>\n");
                }
                Block::Figures(figs) => {
                    s.push_str("<div class=\"figures\">\n");
                    for f in figs {
                        figure_no += 1;
                        figure(&mut s, f, figure_no);
                    }
                    s.push_str("</div>\n");
                }
                Block::Verbatim(_, t) => {
                    let _ = writeln!(s, "<pre>{}</pre>", escape(t));
                }
            }
        }
        s.push_str("</section>\n");
    }
    s.push_str("</body>\n</html>\n");
    s
}

fn table(s: &mut String, t: &Table) {
    s.push_str("<div class=\"table\"><table>\n");
    if t.head.iter().any(|h| !h.is_empty()) {
        s.push_str("<thead><tr>");
        for h in &t.head {
            let _ = write!(s, "<th>{}</th>", escape(h));
        }
        s.push_str("</tr></thead>\n");
    }
    s.push_str("<tbody>\n");
    for row in &t.rows {
        s.push_str("<tr>");
        for c in row {
            match c.value {
                Some(v) => {
                    let _ = write!(
                        s,
                        "<td class=\"num\" data-value=\"{v:?}\">{}</td>",
                        escape(&c.text)
                    );
                }
                None => {
                    let _ = write!(s, "<td>{}</td>", escape(&c.text));
                }
            }
        }
        s.push_str("</tr>\n");
    }
    s.push_str("</tbody>\n</table></div>\n");
}

/// A figure with its SVG inline: the XML declaration dropped, the clip path's id made unique
/// in the page, the text alternative as the SVG's accessible name and in `<desc>`.
fn figure(s: &mut String, f: &Figure, n: usize) {
    let body = f
        .svg
        .split_once("?>\n")
        .map_or(f.svg.as_str(), |(_, rest)| rest)
        .replace("plot-clip-", &format!("fig{n}-clip-"))
        .replacen(
            "<svg ",
            &format!("<svg role=\"img\" aria-label=\"{}\" ", escape(&f.alt)),
            1,
        )
        .replacen(
            "</title>",
            &format!("</title>\n<desc>{}</desc>", escape(&f.alt)),
            1,
        );
    let _ = write!(
        s,
        "<figure id=\"{}\">\n{body}<figcaption>Figure {n}. {}. {}</figcaption>\n</figure>\n",
        f.name,
        escape(&f.caption),
        escape(&f.alt)
    );
}
