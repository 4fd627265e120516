//! The legend box of a [`Plot`]: its size, which the layout reserves, and its rows.

use super::markup::{marker_svg, num, stroke_attrs, text_svg};
use super::plot::{Layout, Plot};
use super::style::{Color, LegendPlace, Swatch, TextStyle};
use super::text::text_width;
use std::fmt::Write as _;

const LEGEND_SIZE: f64 = 12.0;
const LEGEND_PAD: f64 = 8.0;
const LEGEND_ROW: f64 = 20.0;
const SWATCH_W: f64 = 28.0;

impl Plot {
    pub(super) fn legend_size(&self) -> Option<(f64, f64)> {
        if self.legend.is_empty() {
            return None;
        }
        let widest = self
            .legend
            .iter()
            .map(|(l, _)| text_width(l, LEGEND_SIZE))
            .fold(0.0, f64::max);
        Some((
            (2.0 * LEGEND_PAD + SWATCH_W + 6.0 + widest).ceil(),
            2.0 * LEGEND_PAD + LEGEND_ROW * self.legend.len() as f64,
        ))
    }

    pub(super) fn render_legend(&self, s: &mut String, lay: &Layout) {
        let Some((w, h)) = lay.legend else {
            return;
        };
        let a = lay.area;
        let inset = 10.0;
        let (x, y) = match self.legend_place {
            LegendPlace::TopLeft => (a.x0 + inset, a.y0 + inset),
            LegendPlace::TopRight => (a.x1 - inset - w, a.y0 + inset),
            LegendPlace::BottomLeft => (a.x0 + inset, a.y1 - inset - h),
            LegendPlace::BottomRight => (a.x1 - inset - w, a.y1 - inset - h),
            LegendPlace::Outside => (a.x1 + 15.0, a.y0),
        };
        let _ = writeln!(
            s,
            r##"<rect x="{}" y="{}" width="{}" height="{}" fill="{}" fill-opacity="0.9" stroke="#808080" stroke-width="1"/>"##,
            num(x),
            num(y),
            num(w),
            num(h),
            Color::WHITE
        );
        let label_style = TextStyle {
            size: LEGEND_SIZE,
            ..TextStyle::default()
        };
        for (k, (label, swatch)) in self.legend.iter().enumerate() {
            let cy = y + LEGEND_PAD + LEGEND_ROW * (k as f64 + 0.5);
            let sx = x + LEGEND_PAD;
            match swatch {
                Swatch::Fill(c) => {
                    let _ = writeln!(
                        s,
                        r##"<rect x="{}" y="{}" width="{}" height="12" fill="{c}" stroke="#606060" stroke-width="0.5"/>"##,
                        num(sx),
                        num(cy - 6.0),
                        num(SWATCH_W)
                    );
                }
                Swatch::Line(st) => {
                    let _ = writeln!(
                        s,
                        r#"<line x1="{}" y1="{y}" x2="{}" y2="{y}" {}/>"#,
                        num(sx),
                        num(sx + SWATCH_W),
                        stroke_attrs(st),
                        y = num(cy)
                    );
                }
                Swatch::Marker(m, c) => marker_svg(s, *m, *c, 8.0, (sx + 0.5 * SWATCH_W, cy)),
            }
            text_svg(s, (sx + SWATCH_W + 6.0, cy), label, &label_style, None);
        }
    }
}
