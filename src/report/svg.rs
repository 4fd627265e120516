//! A small, dependency-free SVG plot builder for engineering charts.
//!
//! A [`Plot`] collects layers in data coordinates (filled polygons, polylines, markers and
//! text) and renders them, with axes, nice ticks, grid lines and a legend, into one SVG
//! document. The canvas size, fonts and number formats are fixed, so one plot always renders
//! to the same bytes and the output can be snapshot-tested. No I/O here: the caller writes the
//! returned string.
//!
//! Geometry is clipped twice. It is clipped exactly in pixel space (Liang-Barsky for
//! polylines, Sutherland-Hodgman for polygons) to the plot area widened by a few pixels, so that
//! far-away points never produce huge coordinates, and then by an SVG `clipPath` at the plot
//! area itself for a clean edge.

use std::fmt::{self, Write as _};

/// Canvas width, px.
pub const WIDTH: f64 = 900.0;
/// Canvas height, px.
pub const HEIGHT: f64 = 600.0;

const FONT: &str = "DejaVu Sans, Helvetica, Arial, sans-serif";
const TITLE_SIZE: f64 = 16.0;
const LABEL_SIZE: f64 = 14.0;
const TICK_SIZE: f64 = 12.0;
const LEGEND_SIZE: f64 = 12.0;
const MARGIN_TOP: f64 = 45.0;
const MARGIN_BOTTOM: f64 = 60.0;
const MARGIN_RIGHT: f64 = 25.0;
/// Geometry is cut this far outside the plot area; the clipPath does the rest.
const CLIP_PAD: f64 = 10.0;
/// Upper limit on the number of labelled ticks per axis.
const MAX_TICKS: i64 = 10;
const LEGEND_PAD: f64 = 8.0;
const LEGEND_ROW: f64 = 20.0;
const SWATCH_W: f64 = 28.0;

/// An sRGB colour, written as `#rrggbb`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Color {
    pub r: u8,
    pub g: u8,
    pub b: u8,
}

impl Color {
    pub const BLACK: Color = Color::rgb(0, 0, 0);
    pub const WHITE: Color = Color::rgb(255, 255, 255);

    pub const fn rgb(r: u8, g: u8, b: u8) -> Self {
        Color { r, g, b }
    }
}

impl fmt::Display for Color {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "#{:02x}{:02x}{:02x}", self.r, self.g, self.b)
    }
}

/// Dash pattern of a line.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Dash {
    Solid,
    Dashed,
    Dotted,
    DashDot,
}

impl Dash {
    fn array(self) -> Option<&'static str> {
        match self {
            Dash::Solid => None,
            Dash::Dashed => Some("8 4"),
            Dash::Dotted => Some("2 3"),
            Dash::DashDot => Some("8 3 2 3"),
        }
    }
}

/// How a line is drawn.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Stroke {
    pub color: Color,
    /// Line width, px.
    pub width: f64,
    pub dash: Dash,
}

/// Shape of a point marker.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Marker {
    Circle,
    Square,
    Diamond,
    Cross,
}

/// Horizontal alignment of text at its anchor point.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Anchor {
    Start,
    Middle,
    End,
}

impl Anchor {
    fn svg(self) -> &'static str {
        match self {
            Anchor::Start => "start",
            Anchor::Middle => "middle",
            Anchor::End => "end",
        }
    }
}

/// Style of a text label. The anchor point is the vertical centre of the text.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TextStyle {
    /// Font size, px.
    pub size: f64,
    pub color: Color,
    pub anchor: Anchor,
    pub bold: bool,
    /// A white outline behind the glyphs, which keeps a label readable on coloured fills.
    pub halo: bool,
}

impl Default for TextStyle {
    fn default() -> Self {
        TextStyle {
            size: 12.0,
            color: Color::BLACK,
            anchor: Anchor::Start,
            bold: false,
            halo: false,
        }
    }
}

/// Where the legend box goes.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum LegendPlace {
    TopLeft,
    TopRight,
    BottomLeft,
    BottomRight,
    /// Right of the plot area, which shrinks to make room; nothing in the data is covered.
    Outside,
}

/// The symbol drawn in front of a legend label.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Swatch {
    Fill(Color),
    Line(Stroke),
    Marker(Marker, Color),
}

/// A bad axis range.
#[derive(Clone, Debug, PartialEq)]
pub enum PlotError {
    /// A linear axis needs finite `lo < hi` (with a finite span).
    Range { label: String, lo: f64, hi: f64 },
    /// A log axis needs finite `0 < lo < hi`.
    LogRange { label: String, lo: f64, hi: f64 },
}

impl fmt::Display for PlotError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            PlotError::Range { label, lo, hi } => write!(
                f,
                "axis '{label}': range [{lo}, {hi}] is invalid: need finite lo < hi"
            ),
            PlotError::LogRange { label, lo, hi } => write!(
                f,
                "log axis '{label}': range [{lo}, {hi}] is invalid: need finite 0 < lo < hi"
            ),
        }
    }
}

impl std::error::Error for PlotError {}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Scale {
    Linear,
    Log10,
}

/// One plot axis: label, range and scale.
#[derive(Clone, Debug, PartialEq)]
pub struct Axis {
    label: String,
    lo: f64,
    hi: f64,
    scale: Scale,
}

impl Axis {
    /// A linear axis over `[lo, hi]`.
    ///
    /// # Errors
    /// [`PlotError::Range`] unless `lo < hi`, both finite and `hi - lo` finite.
    pub fn linear(label: &str, lo: f64, hi: f64) -> Result<Self, PlotError> {
        if !(lo.is_finite() && hi.is_finite() && lo < hi && (hi - lo).is_finite()) {
            return Err(PlotError::Range {
                label: label.to_owned(),
                lo,
                hi,
            });
        }
        Ok(Axis {
            label: label.to_owned(),
            lo,
            hi,
            scale: Scale::Linear,
        })
    }

    /// A base-10 logarithmic axis over `[lo, hi]`.
    ///
    /// # Errors
    /// [`PlotError::LogRange`] unless `0 < lo < hi`, both finite.
    pub fn log10(label: &str, lo: f64, hi: f64) -> Result<Self, PlotError> {
        if !(lo > 0.0 && hi.is_finite() && lo < hi) {
            return Err(PlotError::LogRange {
                label: label.to_owned(),
                lo,
                hi,
            });
        }
        Ok(Axis {
            label: label.to_owned(),
            lo,
            hi,
            scale: Scale::Log10,
        })
    }

    /// Position of `v` along the axis, 0 at `lo` and 1 at `hi`; not finite where `v` cannot be
    /// shown (NaN, or `v <= 0` on a log axis).
    fn frac(&self, v: f64) -> f64 {
        match self.scale {
            Scale::Linear => (v - self.lo) / (self.hi - self.lo),
            Scale::Log10 => (v.log10() - self.lo.log10()) / (self.hi.log10() - self.lo.log10()),
        }
    }

    fn ticks(&self) -> Vec<(f64, String)> {
        match self.scale {
            Scale::Linear => linear_ticks(self.lo, self.hi),
            Scale::Log10 => log_ticks(self.lo, self.hi),
        }
    }
}

/// Ticks at multiples of the smallest step `m * 10^e` (m in 1, 2, 2.5, 5) that gives at most
/// [`MAX_TICKS`] ticks. Each tick is `k * step` from an integer k, never a running sum, and its
/// label has exactly the decimals of the step.
fn linear_ticks(lo: f64, hi: f64) -> Vec<(f64, String)> {
    let span = hi - lo;
    let e0 = (span / MAX_TICKS as f64).log10().floor() as i32;
    let big = lo.abs().max(hi.abs()) >= 1e6;
    for e in (e0 - 1)..=(e0 + 2) {
        for (m, m_decimals) in [(1.0, 0), (2.0, 0), (2.5, 1), (5.0, 0)] {
            let step = m * 10f64.powi(e);
            let k0 = (lo / step - 1e-9).ceil() as i64;
            let k1 = (hi / step + 1e-9).floor() as i64;
            if k1.saturating_sub(k0) >= MAX_TICKS {
                continue;
            }
            let decimals = (m_decimals - e).max(0) as usize;
            let sci = big || e < -4;
            return (k0..=k1)
                .map(|k| {
                    let v = k as f64 * step;
                    let fixed = format!("{v:.decimals$}");
                    let label = if sci {
                        format!("{:e}", fixed.parse::<f64>().unwrap_or(v))
                    } else {
                        fixed
                    };
                    (v, label)
                })
                .collect();
        }
    }
    vec![(lo, format!("{lo}")), (hi, format!("{hi}"))]
}

/// Ticks at decades (thinned to at most [`MAX_TICKS`]); ranges of two decades or less also
/// get 2 and 5 times each decade, and ranges without two such ticks fall back to linear ticks.
fn log_ticks(lo: f64, hi: f64) -> Vec<(f64, String)> {
    let d0 = (lo.log10() - 1e-9).ceil() as i32;
    let d1 = (hi.log10() + 1e-9).floor() as i32;
    let decades = i64::from(d1) - i64::from(d0) + 1;
    let mantissas: &[u32] = if (hi / lo).log10() <= 2.0 + 1e-9 {
        &[1, 2, 5]
    } else {
        &[1]
    };
    let stride = ((decades + MAX_TICKS - 1) / MAX_TICKS).max(1);
    let mut ticks = Vec::new();
    for d in (d0 - 1)..=d1 {
        if i64::from(d - d0).rem_euclid(stride) != 0 {
            continue;
        }
        for &m in mantissas {
            let v = f64::from(m) * 10f64.powi(d);
            if v >= lo * (1.0 - 1e-12) && v <= hi * (1.0 + 1e-12) {
                ticks.push((v, pow10_label(m, d)));
            }
        }
    }
    if ticks.len() < 2 {
        return linear_ticks(lo, hi);
    }
    ticks
}

/// `m * 10^d` as exact decimal text, or `me d` far from 1.
fn pow10_label(m: u32, d: i32) -> String {
    match d {
        0..=4 => format!("{m}{}", "0".repeat(d.unsigned_abs() as usize)),
        -3..=-1 => format!("0.{}{m}", "0".repeat(d.unsigned_abs() as usize - 1)),
        _ => format!("{m}e{d}"),
    }
}

/// Escapes text for XML content and attribute values, and drops the control characters that
/// XML 1.0 does not allow at all.
fn escape(s: &str) -> String {
    let mut out = String::with_capacity(s.len());
    for c in s.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            '\'' => out.push_str("&apos;"),
            '\t' | '\n' | '\r' => out.push(c),
            c if c.is_control() => {}
            c => out.push(c),
        }
    }
    out
}

/// Estimated width of `s` at font size `size`, px, from rough DejaVu Sans advances. It only
/// sizes boxes and margins and never places glyphs, so another font changes the looks, not the
/// bytes.
pub fn text_width(s: &str, size: f64) -> f64 {
    let em: f64 = s
        .chars()
        .map(|c| match c {
            ' ' | 'i' | 'j' | 'l' | '.' | ',' | ':' | ';' | '|' | '!' | '\'' | 'I' => 0.32,
            'f' | 't' | 'r' | '(' | ')' | '[' | ']' | '-' => 0.4,
            'm' | 'w' | 'M' | 'W' => 0.9,
            _ => 0.62,
        })
        .sum();
    em * size
}

/// Bold glyphs are about this much wider than [`text_width`]'s (DejaVu Sans Bold, measured).
pub const BOLD_WIDTH: f64 = 1.2;
/// The title keeps this far from the canvas edges.
const TITLE_MARGIN: f64 = 10.0;

/// Centre and font size of a bold title: centred over the plot area at `TITLE_SIZE` when it
/// fits there, moved towards the canvas centre when it would cross an edge, and smaller when
/// it is wider than the canvas, so that no title is clipped.
fn title_place(title: &str, mid_x: f64) -> (f64, f64) {
    let room = WIDTH - 2.0 * TITLE_MARGIN;
    let size = TITLE_SIZE.min(room / (BOLD_WIDTH * text_width(title, 1.0)));
    let half = 0.5 * BOLD_WIDTH * text_width(title, size);
    (
        mid_x.clamp(TITLE_MARGIN + half, WIDTH - TITLE_MARGIN - half),
        size,
    )
}

/// A pixel coordinate with two decimals; `-0.00` is written as `0.00` so that output does not
/// depend on the sign of a rounded zero.
fn num(v: f64) -> String {
    let s = format!("{v:.2}");
    if s == "-0.00" { "0.00".to_owned() } else { s }
}

fn points_attr(pts: &[(f64, f64)]) -> String {
    let mut s = String::with_capacity(pts.len() * 16);
    for (k, &(x, y)) in pts.iter().enumerate() {
        if k > 0 {
            s.push(' ');
        }
        s.push_str(&num(x));
        s.push(',');
        s.push_str(&num(y));
    }
    s
}

fn stroke_attrs(s: &Stroke) -> String {
    let mut a = format!(
        r#"stroke="{}" stroke-width="{}" stroke-linejoin="round""#,
        s.color,
        num(s.width)
    );
    if let Some(d) = s.dash.array() {
        let _ = write!(a, r#" stroke-dasharray="{d}""#);
    }
    a
}

/// A pixel rectangle.
#[derive(Clone, Copy, Debug)]
struct Rect {
    x0: f64,
    y0: f64,
    x1: f64,
    y1: f64,
}

impl Rect {
    fn grow(self, d: f64) -> Rect {
        Rect {
            x0: self.x0 - d,
            y0: self.y0 - d,
            x1: self.x1 + d,
            y1: self.y1 + d,
        }
    }

    fn contains(self, (x, y): (f64, f64)) -> bool {
        x >= self.x0 && x <= self.x1 && y >= self.y0 && y <= self.y1
    }
}

/// Liang-Barsky: the part of segment a-b inside `r`, as parameters `0 <= t0 <= t1 <= 1`.
fn clip_segment(a: (f64, f64), b: (f64, f64), r: Rect) -> Option<(f64, f64)> {
    let (dx, dy) = (b.0 - a.0, b.1 - a.1);
    let mut t0: f64 = 0.0;
    let mut t1: f64 = 1.0;
    for (p, q) in [
        (-dx, a.0 - r.x0),
        (dx, r.x1 - a.0),
        (-dy, a.1 - r.y0),
        (dy, r.y1 - a.1),
    ] {
        if p == 0.0 {
            if q < 0.0 {
                return None;
            }
        } else {
            let t = q / p;
            if p < 0.0 {
                t0 = t0.max(t);
            } else {
                t1 = t1.min(t);
            }
        }
    }
    (t0 <= t1).then_some((t0, t1))
}

/// Cuts a pixel polyline to `r`; NaN or infinite points break it. Returns the visible runs.
fn clip_polyline(pts: &[(f64, f64)], r: Rect) -> Vec<Vec<(f64, f64)>> {
    let mut runs = Vec::new();
    let mut run: Vec<(f64, f64)> = Vec::new();
    let finite = |p: (f64, f64)| p.0.is_finite() && p.1.is_finite();
    let flush = |run: &mut Vec<(f64, f64)>, runs: &mut Vec<Vec<(f64, f64)>>| {
        if run.len() >= 2 {
            runs.push(std::mem::take(run));
        } else {
            run.clear();
        }
    };
    for w in pts.windows(2) {
        let (a, b) = (w[0], w[1]);
        if !(finite(a) && finite(b)) {
            flush(&mut run, &mut runs);
            continue;
        }
        let Some((t0, t1)) = clip_segment(a, b, r) else {
            flush(&mut run, &mut runs);
            continue;
        };
        // Interpolate from the nearer end: from a far-away end the result would cancel.
        let at = |t: f64| {
            let (from, s) = if t <= 0.5 { (a, t) } else { (b, t - 1.0) };
            (from.0 + s * (b.0 - a.0), from.1 + s * (b.1 - a.1))
        };
        let start = if t0 == 0.0 { a } else { at(t0) };
        if run.last() != Some(&start) {
            flush(&mut run, &mut runs);
            run.push(start);
        }
        run.push(if t1 == 1.0 { b } else { at(t1) });
        if t1 < 1.0 {
            flush(&mut run, &mut runs);
        }
    }
    flush(&mut run, &mut runs);
    runs
}

/// Sutherland-Hodgman: polygon `pts` cut to the (convex) rectangle `r`.
fn clip_polygon(pts: &[(f64, f64)], r: Rect) -> Vec<(f64, f64)> {
    // Each edge as (inside test, intersection with the edge line).
    type Inside = fn((f64, f64), Rect) -> bool;
    let edges: [(Inside, bool, f64); 4] = [
        (|p, r| p.0 >= r.x0, true, r.x0),
        (|p, r| p.0 <= r.x1, true, r.x1),
        (|p, r| p.1 >= r.y0, false, r.y0),
        (|p, r| p.1 <= r.y1, false, r.y1),
    ];
    let mut poly = pts.to_vec();
    for (inside, vertical, c) in edges {
        if poly.is_empty() {
            break;
        }
        // The crossing of edge a-b with the clip line, measured from the end nearer to it, so
        // that a far-away vertex does not cancel the result away.
        let cut = |a: (f64, f64), b: (f64, f64)| {
            let (u, v) = if vertical { (a.0, b.0) } else { (a.1, b.1) };
            let (from, to) = if (c - u).abs() <= (c - v).abs() {
                (a, b)
            } else {
                (b, a)
            };
            if vertical {
                let t = (c - from.0) / (to.0 - from.0);
                (c, from.1 + t * (to.1 - from.1))
            } else {
                let t = (c - from.1) / (to.1 - from.1);
                (from.0 + t * (to.0 - from.0), c)
            }
        };
        let mut out = Vec::with_capacity(poly.len() + 4);
        let mut prev = poly[poly.len() - 1];
        for &cur in &poly {
            match (inside(prev, r), inside(cur, r)) {
                (true, true) => out.push(cur),
                (true, false) => out.push(cut(prev, cur)),
                (false, true) => {
                    out.push(cut(prev, cur));
                    out.push(cur);
                }
                (false, false) => {}
            }
            prev = cur;
        }
        poly = out;
    }
    poly
}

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
    legend: Vec<(String, Swatch)>,
    legend_place: LegendPlace,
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

    fn legend_size(&self) -> Option<(f64, f64)> {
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
        let (x, size) = title_place(&self.title, mid_x);
        let title = TextStyle {
            size,
            anchor: Anchor::Middle,
            bold: true,
            ..TextStyle::default()
        };
        text_svg(s, (x, 24.0), &self.title, &title, None);
    }

    fn render_legend(&self, s: &mut String, lay: &Layout) {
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

/// What [`Plot::render`] derives before drawing.
struct Layout {
    area: Rect,
    x_ticks: Vec<(f64, String)>,
    y_ticks: Vec<(f64, String)>,
    legend: Option<(f64, f64)>,
}

fn marker_svg(s: &mut String, m: Marker, c: Color, size: f64, (x, y): (f64, f64)) {
    let h = 0.5 * size;
    let _ = match m {
        Marker::Circle => writeln!(
            s,
            r#"<circle cx="{}" cy="{}" r="{}" fill="{c}"/>"#,
            num(x),
            num(y),
            num(h)
        ),
        Marker::Square => writeln!(
            s,
            r#"<rect x="{}" y="{}" width="{w}" height="{w}" fill="{c}"/>"#,
            num(x - h),
            num(y - h),
            w = num(size)
        ),
        Marker::Diamond => writeln!(
            s,
            r#"<polygon points="{}" fill="{c}"/>"#,
            points_attr(&[(x, y - h), (x + h, y), (x, y + h), (x - h, y)])
        ),
        Marker::Cross => writeln!(
            s,
            r#"<path d="M{} {}L{} {}M{} {}L{} {}" stroke="{c}" stroke-width="1.5" fill="none"/>"#,
            num(x - h),
            num(y - h),
            num(x + h),
            num(y + h),
            num(x - h),
            num(y + h),
            num(x + h),
            num(y - h)
        ),
    };
}

/// One `<text>` with its vertical centre at `(x, y)`, optionally rotated about that point.
fn text_svg(s: &mut String, (x, y): (f64, f64), text: &str, st: &TextStyle, rotate: Option<f64>) {
    // 0.35 em below the centre is the baseline of mixed-case text; renderers differ in their
    // support of dominant-baseline, so the offset is explicit.
    let base = y + 0.35 * st.size;
    let _ = write!(
        s,
        r#"<text x="{}" y="{}" font-size="{}" fill="{}" text-anchor="{}""#,
        num(x),
        num(base),
        num(st.size),
        st.color,
        st.anchor.svg()
    );
    if st.bold {
        s.push_str(r#" font-weight="bold""#);
    }
    if st.halo {
        let _ = write!(
            s,
            r#" stroke="{}" stroke-width="3" stroke-linejoin="round" paint-order="stroke""#,
            Color::WHITE
        );
    }
    if let Some(deg) = rotate {
        let _ = write!(
            s,
            r#" transform="rotate({} {} {})""#,
            num(deg),
            num(x),
            num(y)
        );
    }
    let _ = writeln!(s, ">{}</text>", escape(text));
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn titles_fit_the_canvas() {
        let short = "Time history";
        assert_eq!(
            title_place(short, 470.0),
            (470.0, TITLE_SIZE),
            "short: unchanged"
        );
        for title in [
            "α = 1.2345678, β1 = 1.1234567, β2 = 0.81234567, γ = 0.0512345678, \
             ρ = -0.0123456789, r = 0.3333333, σ = 1.5123456789, η = 1.3612345678",
            "a title a little too wide to sit centred over a plot area that is shifted right",
        ] {
            let (x, size) = title_place(title, 470.0);
            let half = 0.5 * BOLD_WIDTH * text_width(title, size);
            assert!(
                x - half >= TITLE_MARGIN - 1e-9 && x + half <= WIDTH - TITLE_MARGIN + 1e-9,
                "{title}: [{}, {}] at {size} px",
                x - half,
                x + half
            );
        }
    }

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
    fn linear_ticks_are_nice() {
        let labels =
            |lo, hi| -> Vec<String> { linear_ticks(lo, hi).into_iter().map(|(_, l)| l).collect() };
        assert_eq!(
            labels(0.75, 2.0),
            ["0.8", "1.0", "1.2", "1.4", "1.6", "1.8", "2.0"],
            "alpha axis"
        );
        assert_eq!(
            labels(-4.0, 4.0),
            ["-4", "-3", "-2", "-1", "0", "1", "2", "3", "4"],
            "rho axis"
        );
        assert_eq!(
            labels(0.0, 1.0),
            ["0.0", "0.2", "0.4", "0.6", "0.8", "1.0"],
            "unit"
        );
        assert_eq!(
            labels(0.0, 20000.0),
            [
                "0", "2500", "5000", "7500", "10000", "12500", "15000", "17500", "20000"
            ],
            "tau axis"
        );
        assert_eq!(
            labels(0.0, 0.25),
            ["0.00", "0.05", "0.10", "0.15", "0.20", "0.25"],
            "decimals follow the step"
        );
        assert_eq!(
            labels(-3e-6, 3e-6)[0],
            "-3e-6",
            "tiny values in exponent form"
        );
        for (lo, hi) in [
            (0.75, 2.0),
            (-4.0, 4.0),
            (-7.3, 1e5),
            (1e-9, 3e-9),
            (3.0, 3.0 + 1e-6),
        ] {
            let t = linear_ticks(lo, hi);
            assert!(
                t.len() >= 2 && t.len() <= MAX_TICKS as usize,
                "{lo}..{hi}: {t:?}"
            );
            assert!(
                t.iter()
                    .all(|(v, _)| *v >= lo - 1e-9 * (hi - lo) && *v <= hi + 1e-9 * (hi - lo)),
                "{lo}..{hi}: ticks inside the range"
            );
        }
    }

    #[test]
    fn log_ticks_are_decades() {
        let labels =
            |lo, hi| -> Vec<String> { log_ticks(lo, hi).into_iter().map(|(_, l)| l).collect() };
        assert_eq!(labels(1.0, 1000.0), ["1", "10", "100", "1000"], "decades");
        assert_eq!(
            labels(0.01, 1.0),
            ["0.01", "0.02", "0.05", "0.1", "0.2", "0.5", "1"],
            "two decades"
        );
        assert_eq!(labels(1e-12, 1e12).len(), 9, "thinned to at most MAX_TICKS");
        assert_eq!(
            labels(3.0, 8.0),
            ["3", "4", "5", "6", "7", "8"],
            "falls back to linear"
        );
    }

    #[test]
    fn bad_ranges_are_errors() {
        let e = Axis::linear("ρ", 1.0, 1.0).expect_err("empty range");
        assert_eq!(
            e.to_string(),
            "axis 'ρ': range [1, 1] is invalid: need finite lo < hi",
            "message"
        );
        assert!(Axis::linear("x", 0.0, f64::NAN).is_err(), "NaN");
        assert!(
            Axis::linear("x", -f64::MAX, f64::MAX).is_err(),
            "span overflows"
        );
        assert!(Axis::log10("y", 0.0, 1.0).is_err(), "log needs lo > 0");
        assert!(Axis::log10("y", 1e-3, 1.0).is_ok(), "valid log axis");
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
