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
//!
//! One module per part: `style` (the vocabulary), `axis` (ranges and ticks), `plot` (layers
//! and layout), `legend`, `clip`, `markup` (single elements) and `text` (metrics).

mod axis;
mod clip;
mod legend;
mod markup;
mod plot;
mod style;
mod text;

pub use axis::{Axis, PlotError};
pub use markup::escape;
pub use plot::{HEIGHT, Plot, WIDTH};
pub use style::{Anchor, Color, Dash, LegendPlace, Marker, Stroke, Swatch, TextStyle};
pub use text::{BOLD_WIDTH, text_width};
