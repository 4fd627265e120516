//! [`Plot`]: layers in data coordinates rendered, with axes, grid lines and a legend, into one
//! SVG document of fixed size.

use super::axis::Axis;
use super::clip::{Rect, clip_polygon, clip_polyline};
use super::markup::{escape, marker_svg, num, points_attr, stroke_attrs, text_svg};
use super::style::{Anchor, Color, LegendPlace, Marker, Stroke, Swatch, TextStyle};
use super::text::{text_width, title_place};
use std::fmt::Write as _;

/// Canvas width, px.
pub const WIDTH: f64 = 900.0;
/// Canvas height, px.
pub const HEIGHT: f64 = 600.0;

const FONT: &str = "DejaVu Sans, Helvetica, Arial, sans-serif";
const TITLE_SIZE: f64 = 16.0;
const LABEL_SIZE: f64 = 14.0;
const TICK_SIZE: f64 = 12.0;
const MARGIN_TOP: f64 = 45.0;
const MARGIN_BOTTOM: f64 = 60.0;
const MARGIN_RIGHT: f64 = 25.0;
/// Geometry is cut this far outside the plot area; the clipPath does the rest.
const CLIP_PAD: f64 = 10.0;

#[derive(Clone, Debug)]
enum Layer {
    Polygon {
        points: Vec<(f64, f64)>,
        color: Color,
        opacity: f64,
    },
    Polyline {
        points: Vec<(f64, f64)>,
        stroke: Stroke,
    },
    Markers {
        points: Vec<(f64, f64)>,
        marker: Marker,
        color: Color,
        size: f64,
    },
    Text {
        at: (f64, f64),
        text: String,
        style: TextStyle,
    },
}

/// A 2-D plot with fixed canvas size, built layer by layer and rendered with [`Plot::render`].
/// Layers are drawn in the order they were added.
#[derive(Clone, Debug)]
pub struct Plot {
    title: String,
    x: Axis,
    y: Axis,
    layers: Vec<Layer>,
    pub(super) legend: Vec<(String, Swatch)>,
    pub(super) legend_place: LegendPlace,
    grid_above: bool,
}

impl Plot {
    /// An empty plot; the legend defaults to the top right, the grid to below the layers.
    pub fn new(title: &str, x: Axis, y: Axis) -> Self {
        Plot {
            title: title.to_owned(),
            x,
            y,
            layers: Vec::new(),
            legend: Vec::new(),
            legend_place: LegendPlace::TopRight,
            grid_above: false,
        }
    }

    pub fn set_legend_place(&mut self, place: LegendPlace) {
        self.legend_place = place;
    }

    /// Draws the grid over the layers instead of under them, for plots whose opaque fills would
    /// hide it.
    pub fn set_grid_above(&mut self, above: bool) {
        self.grid_above = above;
    }

    /// A filled polygon in data coordinates (closed implicitly); `opacity` in [0, 1].
    pub fn polygon(&mut self, points: &[(f64, f64)], color: Color, opacity: f64) {
        self.layers.push(Layer::Polygon {
            points: points.to_vec(),
            color,
            opacity: opacity.clamp(0.0, 1.0),
        });
    }

    /// A line through `points` in data coordinates; a non-finite point breaks the line.
    pub fn polyline(&mut self, points: &[(f64, f64)], stroke: Stroke) {
        self.layers.push(Layer::Polyline {
            points: points.to_vec(),
            stroke,
        });
    }

    /// One marker of `size` px per point.
    pub fn markers(&mut self, points: &[(f64, f64)], marker: Marker, color: Color, size: f64) {
        self.layers.push(Layer::Markers {
            points: points.to_vec(),
            marker,
            color,
            size,
        });
    }

    /// Text anchored at data point `(x, y)`; dropped when that point is outside the plot area.
    pub fn text(&mut self, x: f64, y: f64, text: &str, style: TextStyle) {
        self.layers.push(Layer::Text {
            at: (x, y),
            text: text.to_owned(),
            style,
        });
    }

    /// Adds a legend row; legend rows are independent of the layers.
    pub fn legend_entry(&mut self, label: &str, swatch: Swatch) {
        self.legend.push((label.to_owned(), swatch));
    }

    /// Width and height of the plot area, px, for the current ticks and legend. Callers that
    /// place things by pixel distance (e.g. labels that must fit) need the aspect ratio.
    pub fn plot_size(&self) -> (f64, f64) {
        let r = self.layout().area;
        (r.x1 - r.x0, r.y1 - r.y0)
    }

    fn layout(&self) -> Layout {
        let x_ticks = self.x.ticks();
        let y_ticks = self.y.ticks();
        let widest_y = y_ticks
            .iter()
            .map(|(_, l)| text_width(l, TICK_SIZE))
            .fold(0.0, f64::max);
        let left = (40.0 + widest_y).max(70.0).ceil();
        let legend = self.legend_size();
        let mut right = WIDTH - MARGIN_RIGHT;
        if let (Some((w, _)), LegendPlace::Outside) = (legend, self.legend_place) {
            right -= w + 15.0;
        }
        Layout {
            area: Rect {
                x0: left,
                y0: MARGIN_TOP,
                x1: right.floor(),
                y1: HEIGHT - MARGIN_BOTTOM,
            },
            x_ticks,
            y_ticks,
            legend,
        }
    }

    fn to_px(&self, area: Rect, (x, y): (f64, f64)) -> (f64, f64) {
        (
            area.x0 + self.x.frac(x) * (area.x1 - area.x0),
            area.y1 - self.y.frac(y) * (area.y1 - area.y0),
        )
    }

    /// Renders the SVG document.
    pub fn render(&self) -> String {
        let lay = self.layout();
        let a = lay.area;
        let clip_id = format!("plot-clip-{}-{}-{}-{}", a.x0, a.y0, a.x1, a.y1);
        let mut s = String::new();
        let _ = writeln!(
            s,
            r#"<?xml version="1.0" encoding="UTF-8"?>
<svg xmlns="http://www.w3.org/2000/svg" width="{W}" height="{H}" viewBox="0 0 {W} {H}" font-family="{FONT}">
<title>{title}</title>
<defs><clipPath id="{clip_id}"><rect x="{x}" y="{y}" width="{w}" height="{h}"/></clipPath></defs>
<rect width="{W}" height="{H}" fill="{bg}"/>"#,
            W = WIDTH,
            H = HEIGHT,
            title = escape(&self.title),
            x = num(a.x0),
            y = num(a.y0),
            w = num(a.x1 - a.x0),
            h = num(a.y1 - a.y0),
            bg = Color::WHITE,
        );
        if !self.grid_above {
            self.render_grid(&mut s, &lay);
        }
        self.render_layers(&mut s, a, &clip_id);
        if self.grid_above {
            self.render_grid(&mut s, &lay);
        }
        let _ = writeln!(
            s,
            r#"<rect x="{}" y="{}" width="{}" height="{}" fill="none" stroke="{}" stroke-width="1"/>"#,
            num(a.x0),
            num(a.y0),
            num(a.x1 - a.x0),
            num(a.y1 - a.y0),
            Color::BLACK
        );
        self.render_axes(&mut s, &lay);
        self.render_legend(&mut s, &lay);
        s.push_str("</svg>\n");
        s
    }

    fn render_grid(&self, s: &mut String, lay: &Layout) {
        let a = lay.area;
        let _ = writeln!(
            s,
            r#"<g stroke="{}" stroke-opacity="0.15" stroke-width="1">"#,
            Color::BLACK
        );
        for (v, _) in &lay.x_ticks {
            let (px, _) = self.to_px(a, (*v, self.y.lo));
            let _ = writeln!(
                s,
                r#"<line x1="{x}" y1="{}" x2="{x}" y2="{}"/>"#,
                num(a.y0),
                num(a.y1),
                x = num(px)
            );
        }
        for (v, _) in &lay.y_ticks {
            let (_, py) = self.to_px(a, (self.x.lo, *v));
            let _ = writeln!(
                s,
                r#"<line x1="{}" y1="{y}" x2="{}" y2="{y}"/>"#,
                num(a.x0),
                num(a.x1),
                y = num(py)
            );
        }
        s.push_str("</g>\n");
    }

    fn render_layers(&self, s: &mut String, a: Rect, clip_id: &str) {
        let cut = a.grow(CLIP_PAD);
        let mut clipped = false;
        for layer in &self.layers {
            let wants_clip = !matches!(layer, Layer::Text { .. });
            if wants_clip != clipped {
                if clipped {
                    s.push_str("</g>\n");
                } else {
                    let _ = writeln!(s, r#"<g clip-path="url(#{clip_id})">"#);
                }
                clipped = wants_clip;
            }
            let px = |pts: &[(f64, f64)]| -> Vec<(f64, f64)> {
                pts.iter().map(|&p| self.to_px(a, p)).collect()
            };
            match layer {
                Layer::Polygon {
                    points,
                    color,
                    opacity,
                } => {
                    let pts = px(points);
                    if pts.iter().any(|p| !(p.0.is_finite() && p.1.is_finite())) {
                        continue;
                    }
                    let poly = clip_polygon(&pts, cut);
                    if poly.len() < 3 {
                        continue;
                    }
                    // An opaque fill gets a hairline outline in its own colour, which hides the
                    // anti-aliasing seams between polygons that share an edge.
                    let outline = if *opacity >= 1.0 {
                        format!(r#" stroke="{color}" stroke-width="0.5" stroke-linejoin="round""#)
                    } else {
                        format!(r#" fill-opacity="{}""#, num(*opacity))
                    };
                    let _ = writeln!(
                        s,
                        r#"<polygon points="{}" fill="{color}"{outline}/>"#,
                        points_attr(&poly)
                    );
                }
                Layer::Polyline { points, stroke } => {
                    for run in clip_polyline(&px(points), cut) {
                        let _ = writeln!(
                            s,
                            r#"<polyline points="{}" fill="none" {}/>"#,
                            points_attr(&run),
                            stroke_attrs(stroke)
                        );
                    }
                }
                Layer::Markers {
                    points,
                    marker,
                    color,
                    size,
                } => {
                    for p in px(points) {
                        if cut.contains(p) {
                            marker_svg(s, *marker, *color, *size, p);
                        }
                    }
                }
                Layer::Text { at, text, style } => {
                    let p = self.to_px(a, *at);
                    if a.contains(p) {
                        text_svg(s, p, text, style, None);
                    }
                }
            }
        }
        if clipped {
            s.push_str("</g>\n");
        }
    }

    fn render_axes(&self, s: &mut String, lay: &Layout) {
        let a = lay.area;
        let tick = TextStyle {
            size: TICK_SIZE,
            anchor: Anchor::Middle,
            ..TextStyle::default()
        };
        let _ = writeln!(s, r#"<g stroke="{}" stroke-width="1">"#, Color::BLACK);
        for (v, _) in &lay.x_ticks {
            let (px, _) = self.to_px(a, (*v, self.y.lo));
            let _ = writeln!(
                s,
                r#"<line x1="{x}" y1="{}" x2="{x}" y2="{}"/>"#,
                num(a.y1),
                num(a.y1 + 5.0),
                x = num(px)
            );
        }
        for (v, _) in &lay.y_ticks {
            let (_, py) = self.to_px(a, (self.x.lo, *v));
            let _ = writeln!(
                s,
                r#"<line x1="{}" y1="{y}" x2="{}" y2="{y}"/>"#,
                num(a.x0 - 5.0),
                num(a.x0),
                y = num(py)
            );
        }
        s.push_str("</g>\n");
        for (v, label) in &lay.x_ticks {
            let (px, _) = self.to_px(a, (*v, self.y.lo));
            text_svg(s, (px, a.y1 + 18.0), label, &tick, None);
        }
        let y_tick = TextStyle {
            anchor: Anchor::End,
            ..tick
        };
        for (v, label) in &lay.y_ticks {
            let (_, py) = self.to_px(a, (self.x.lo, *v));
            text_svg(s, (a.x0 - 8.0, py), label, &y_tick, None);
        }
        let axis_label = TextStyle {
            size: LABEL_SIZE,
            anchor: Anchor::Middle,
            ..TextStyle::default()
        };
        let mid_x = 0.5 * (a.x0 + a.x1);
        let mid_y = 0.5 * (a.y0 + a.y1);
        text_svg(s, (mid_x, HEIGHT - 18.0), &self.x.label, &axis_label, None);
        text_svg(s, (20.0, mid_y), &self.y.label, &axis_label, Some(-90.0));
        let (x, size) = title_place(&self.title, mid_x, WIDTH, TITLE_SIZE);
        let title = TextStyle {
            size,
            anchor: Anchor::Middle,
            bold: true,
            ..TextStyle::default()
        };
        text_svg(s, (x, 24.0), &self.title, &title, None);
    }
}

/// What [`Plot::render`] derives before drawing.
pub(super) struct Layout {
    pub(super) area: Rect,
    x_ticks: Vec<(f64, String)>,
    y_ticks: Vec<(f64, String)>,
    pub(super) legend: Option<(f64, f64)>,
}

#[cfg(test)]
mod tests {
    use super::super::markup::escape;
    use super::super::style::Dash;
    use super::*;

    /// Checks that every element is closed in order; returns the element names seen.
    fn balanced(svg: &str) -> Result<Vec<String>, String> {
        let mut stack: Vec<String> = Vec::new();
        let mut seen = Vec::new();
        let mut rest = svg;
        while let Some(open) = rest.find('<') {
            let text = &rest[..open];
            if text.contains('>') {
                return Err(format!("stray '>' in text {text:?}"));
            }
            let close = rest[open..]
                .find('>')
                .ok_or_else(|| "unterminated tag".to_owned())?
                + open;
            let tag = &rest[open + 1..close];
            rest = &rest[close + 1..];
            if tag.starts_with('?') {
                continue;
            }
            if let Some(name) = tag.strip_prefix('/') {
                match stack.pop() {
                    Some(top) if top == name => {}
                    other => return Err(format!("</{name}> closes {other:?}")),
                }
                continue;
            }
            let name: String = tag
                .chars()
                .take_while(|c| !c.is_whitespace() && *c != '/')
                .collect();
            if !tag.matches('"').count().is_multiple_of(2) {
                return Err(format!("unbalanced quotes in <{tag}>"));
            }
            seen.push(name.clone());
            if !tag.ends_with('/') {
                stack.push(name);
            }
        }
        if stack.is_empty() {
            Ok(seen)
        } else {
            Err(format!("unclosed {stack:?}"))
        }
    }

    fn sample_plot() -> Plot {
        let x = Axis::linear("τ", 0.0, 100.0).expect("valid x");
        let y = Axis::linear("ln|ω| <fit> & \"data\"", -6.0, -3.0).expect("valid y");
        let mut p = Plot::new("Time history: T = 9.54 & P = 9.95", x, y);
        let data: Vec<(f64, f64)> = (0..=100)
            .map(|k| {
                let t = f64::from(k);
                (t, -4.6 - t / 30.0 + 0.1 * (t * 0.6).sin())
            })
            .collect();
        let red = Color::rgb(200, 30, 30);
        p.polygon(&[(10.0, -5.0), (20.0, -5.0), (20.0, -4.0)], red, 0.3);
        p.polyline(
            &data,
            Stroke {
                color: Color::BLACK,
                width: 1.0,
                dash: Dash::Solid,
            },
        );
        p.polyline(
            &[(0.0, -4.6), (100.0, -4.6 - 100.0 / 30.0)],
            Stroke {
                color: red,
                width: 1.5,
                dash: Dash::Dashed,
            },
        );
        p.markers(&data[..5], Marker::Circle, red, 5.0);
        p.text(50.0, -3.5, "slope = -1/T", TextStyle::default());
        p.legend_entry(
            "ln|ω|",
            Swatch::Line(Stroke {
                color: Color::BLACK,
                width: 1.0,
                dash: Dash::Solid,
            }),
        );
        p.legend_entry("samples", Swatch::Marker(Marker::Circle, red));
        p
    }

    #[test]
    fn output_is_balanced_xml() {
        let svg = sample_plot().render();
        let names = balanced(&svg).expect("balanced tags");
        for want in [
            "svg", "clipPath", "polygon", "polyline", "circle", "text", "line",
        ] {
            assert!(names.iter().any(|n| n == want), "no <{want}> in output");
        }
        assert!(svg.starts_with("<?xml"), "XML declaration first");
        assert!(svg.trim_end().ends_with("</svg>"), "ends with </svg>");
    }

    #[test]
    fn output_is_deterministic() {
        let a = sample_plot().render();
        let b = sample_plot().render();
        assert_eq!(a, b, "same plot, same bytes");
        let mut other = sample_plot();
        other.set_legend_place(LegendPlace::Outside);
        assert_ne!(a, other.render(), "legend place changes the output");
    }

    #[test]
    fn text_is_escaped() {
        assert_eq!(
            escape("a<b & \"c\" 'd' >\u{7}"),
            "a&lt;b &amp; &quot;c&quot; &apos;d&apos; &gt;",
            "all five XML specials, control characters dropped"
        );
        let svg = sample_plot().render();
        assert!(
            svg.contains("ln|ω| &lt;fit&gt; &amp; &quot;data&quot;"),
            "axis label escaped"
        );
        assert!(!svg.contains("<fit>"), "no raw markup from labels");
        assert!(svg.contains("T = 9.54 &amp; P"), "title escaped");
    }

    #[test]
    fn geometry_is_clipped_near_the_plot_area() {
        let x = Axis::linear("x", 0.0, 1.0).expect("valid x");
        let y = Axis::log10("y", 1.0, 100.0).expect("valid y");
        let mut p = Plot::new("clip", x, y);
        let stroke = Stroke {
            color: Color::BLACK,
            width: 1.0,
            dash: Dash::Dotted,
        };
        p.polyline(
            &[
                (0.5, 10.0),
                (1e300, 1e300),
                (0.2, 5.0),
                (0.3, -1.0),
                (0.4, 20.0),
                (0.6, 30.0),
            ],
            stroke,
        );
        p.polygon(
            &[(-1e200, 1e-100), (0.5, 1e200), (2.0, 50.0)],
            Color::BLACK,
            1.0,
        );
        let svg = p.render();
        balanced(&svg).expect("balanced tags");
        let coords: Vec<f64> = svg
            .split("points=\"")
            .skip(1)
            .flat_map(|rest| rest.split('"').next().unwrap_or("").split([' ', ',']))
            .map(|t| t.parse::<f64>().expect("a number"))
            .collect();
        assert!(coords.len() > 10, "points parsed");
        assert!(
            coords.iter().all(|v| (0.0..=WIDTH).contains(v)),
            "no coordinate outside the canvas: {coords:?}"
        );
        // The log axis cannot show y = -1, so the line breaks there: two visible runs in all
        // (0.4 -> 0.6 and the clipped start), none through the non-positive point.
        assert!(
            svg.matches("<polyline").count() >= 2,
            "broken at the invalid point"
        );
    }
}
