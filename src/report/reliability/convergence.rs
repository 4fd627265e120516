//! Section 2, convergence: each limit state's running estimate against the samples done, with
//! its 95% Wilson band, from the run's per-block history.

use super::ReportInput;
use super::doc::{Block, Figure, Section, sci};
use crate::report::svg::{Axis, Color, Dash, LegendPlace, Plot, Stroke, Swatch};
use crate::stats::{SUMMARY_CONFIDENCE, wilson};

pub fn section(input: &ReportInput) -> Section {
    let mut blocks = Vec::new();
    if input.history.len() < 2 {
        blocks.push(Block::Para(format!(
            "The run has {} block(s): there is no running estimate to show.",
            input.history.len()
        )));
    }
    let figures: Vec<Figure> = input
        .summary
        .limit_states
        .iter()
        .enumerate()
        .filter(|_| input.history.len() >= 2)
        .filter_map(|(i, ls)| {
            let svg = plot(input, i, &ls.limit_state)?;
            let last = input.history.last()?;
            Some(Figure {
                name: format!("convergence_{}", ls.id),
                svg,
                alt: format!(
                    "The running estimate of P({}) after each of {} blocks, from {} to {} \
                     samples, inside its 95% Wilson band; it ends at {} ({} failures in {} valid \
                     samples).",
                    ls.limit_state,
                    input.history.len(),
                    input.history[0].samples,
                    last.samples,
                    sci(ls.p_hat, 4),
                    ls.failures,
                    ls.n
                ),
                caption: format!("Convergence of P({})", ls.limit_state),
            })
        })
        .collect();
    if !figures.is_empty() {
        blocks.push(Block::Figures(figures));
    }
    Section {
        id: "convergence",
        title: "Convergence".into(),
        blocks,
    }
}

/// The running estimate of limit state `i`: (samples, p_hat, band low, band high) after each
/// block with a valid sample.
fn running(input: &ReportInput, i: usize) -> Vec<(f64, f64, f64, f64)> {
    input
        .history
        .iter()
        .filter(|h| h.valid > 0)
        .map(|h| {
            let k = h.failures[i];
            let band = wilson(k, h.valid, SUMMARY_CONFIDENCE);
            (
                h.samples as f64,
                k as f64 / h.valid as f64,
                band.lo,
                band.hi,
            )
        })
        .collect()
}

fn plot(input: &ReportInput, i: usize, name: &str) -> Option<String> {
    let pts = running(input, i);
    let (first, last) = (pts.first()?.0, pts.last()?.0);
    let x = if last / first >= 100.0 {
        Axis::log10("samples done", first, last)
    } else {
        Axis::linear("samples done", 0.0, last)
    }
    .ok()?;
    let hi = pts.iter().map(|p| p.3).fold(0.0, f64::max);
    let lo = pts.iter().map(|p| p.2).fold(f64::INFINITY, f64::min);
    let lo_pos = pts
        .iter()
        .map(|p| p.2)
        .filter(|&v| v > 0.0)
        .fold(f64::INFINITY, f64::min);
    // Log-scaled where the band spans decades; else the band's range, padded.
    let log_y = lo_pos.is_finite() && hi / lo_pos >= 100.0;
    let label = "estimate of the probability";
    let y = if log_y {
        Axis::log10(label, lo_pos, hi)
    } else {
        let pad = 0.08 * (hi - lo).max(hi * 1e-3).max(1e-12);
        Axis::linear(label, (lo - pad).max(0.0), (hi + pad).min(1.0))
    }
    .ok()?;
    let mut p = Plot::new(&format!("Convergence: P({name})"), x, y);
    p.set_legend_place(LegendPlace::TopRight);
    let band_color = Color::rgb(120, 160, 220);
    let mut band: Vec<(f64, f64)> = pts.iter().map(|q| (q.0, q.3)).collect();
    band.extend(pts.iter().rev().map(|q| (q.0, q.2.max(lo_pos.min(q.1)))));
    p.polygon(&band, band_color, 0.45);
    let estimate = Stroke {
        color: Color::rgb(20, 50, 120),
        width: 2.0,
        dash: Dash::Solid,
    };
    let line: Vec<(f64, f64)> = pts
        .iter()
        .map(|q| (q.0, if q.1 > 0.0 || !log_y { q.1 } else { f64::NAN }))
        .collect();
    p.polyline(&line, estimate);
    let final_p = pts.last()?.1;
    let end = Stroke {
        color: Color::rgb(180, 40, 40),
        width: 1.2,
        dash: Dash::Dashed,
    };
    p.polyline(&[(first, final_p), (last, final_p)], end);
    p.legend_entry("running estimate p\u{302}", Swatch::Line(estimate));
    p.legend_entry("95% Wilson band", Swatch::Fill(band_color));
    p.legend_entry(
        &format!("final p\u{302} = {}", sci(final_p, 4)),
        Swatch::Line(end),
    );
    Some(p.render())
}
