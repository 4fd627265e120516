//! The report as Markdown, for pasting into review documents: the same sections and tables as
//! the page, each figure an SVG file beside report.md.

use super::doc::{Block, Section, Table};
use std::fmt::Write as _;

/// report.md.
pub fn markdown(title: &str, banner: Option<&str>, sections: &[Section]) -> String {
    let mut s = format!("# {title}\n\n");
    if let Some(b) = banner {
        let _ = writeln!(s, "> **{b}**\n");
    }
    let mut figure_no = 0;
    for sec in sections {
        let _ = writeln!(s, "## {}\n", sec.title);
        for b in &sec.blocks {
            match b {
                Block::Para(t) => {
                    let _ = writeln!(s, "{t}\n");
                }
                Block::Callout(t) => {
                    let _ = writeln!(s, "> {t}\n");
                }
                Block::Table(t) => table(&mut s, t),
                Block::Tables(ts) => {
                    for (head, t) in ts {
                        let _ = writeln!(s, "{head}\n");
                        table(&mut s, t);
                    }
                }
                Block::Figures(figs) => {
                    for f in figs {
                        figure_no += 1;
                        let _ = writeln!(
                            s,
                            "![{}](report_figures/{}.svg)\n\n*Figure {figure_no}. {}.*\n",
                            f.alt, f.name, f.caption
                        );
                    }
                }
                Block::Verbatim(lang, t) => {
                    let _ = writeln!(s, "```{lang}\n{}\n```\n", t.trim_end());
                }
            }
        }
    }
    s
}

/// The figures' files: (`NAME.svg`, document).
pub fn figure_files(sections: &[Section]) -> Vec<(String, String)> {
    sections
        .iter()
        .flat_map(|sec| &sec.blocks)
        .filter_map(|b| match b {
            Block::Figures(figs) => Some(figs),
            _ => None,
        })
        .flatten()
        .map(|f| (format!("{}.svg", f.name), f.svg.clone()))
        .collect()
}

fn table(s: &mut String, t: &Table) {
    let cell = |text: &str| text.replace('|', "\\|").replace('\n', " ");
    let head: Vec<String> = t.head.iter().map(|h| cell(h)).collect();
    let _ = writeln!(s, "| {} |", head.join(" | "));
    let _ = writeln!(s, "|{}", "---|".repeat(t.head.len()));
    for row in &t.rows {
        let cells: Vec<String> = row.iter().map(|c| cell(&c.text)).collect();
        let _ = writeln!(s, "| {} |", cells.join(" | "));
    }
    s.push('\n');
}
