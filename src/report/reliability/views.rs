//! Section 7, model views: the kept samples on the model's own pictures. Dual-spin: the
//! (alpha, rho) cloud coloured by Eq. 6 stability over the Eq. 6 chart at the mean beta1 (the
//! paper's Figs. 2-4); simulated studies: the agreement of the three classifiers and T against
//! T*; penetration: q_t/D against V with the nominal compressible and incompressible curves and
//! the limit depths.

use super::ReportInput;
use super::doc::{Block, Cell, Figure, Section, Table, grouped, sci};
use crate::kernels::penetration::layout::INPUT_NAMES;
use crate::model::dualspin::charts::{ChartGrid, DEFAULT_RHO_RANGE, default_alpha_range};
use crate::model::penetration::inputs::model_inputs;
use crate::model::penetration::{LockingMode, Options, evaluate};
use crate::report::chart::chart_plot;
use crate::report::svg::{Axis, Color, Dash, LegendPlace, Marker, Plot, Stroke, Swatch};
use crate::study::ModelKind;

/// Points of a cloud drawn: the first of the kept samples, and as many failing ones again.
const CLOUD: usize = 3000;

pub fn section(input: &ReportInput) -> Section {
    let blocks = match input.study.model() {
        ModelKind::Penetration => penetration(input),
        ModelKind::DualSpinSim => {
            let mut b = dualspin(input);
            b.extend(simulated(input));
            b
        }
        ModelKind::DualSpin | ModelKind::DualSpinLinear => dualspin(input),
    };
    Section {
        id: "model",
        title: "Model views".into(),
        blocks,
    }
}

/// The kept samples drawn: the first [`CLOUD`], then failing ones up to as many again.
fn cloud(n: usize, failed: &[bool]) -> Vec<usize> {
    let mut at: Vec<usize> = (0..n.min(CLOUD)).collect();
    at.extend((CLOUD..n).filter(|&j| failed[j]).take(CLOUD));
    at
}

fn failed_of(input: &ReportInput, id: &str) -> Option<Vec<bool>> {
    let s = input.summary;
    let i = s.limit_states.iter().position(|l| l.id == id)?;
    Some(input.kept.limits.get(i)?.failed.clone())
}

fn markers(p: &mut Plot, pts: &[(f64, f64)], color: Color, label: &str) {
    if !pts.is_empty() {
        // The failing few drawn larger, over the rest.
        let size = if color == UNSTABLE { 4.0 } else { 2.5 };
        p.markers(pts, Marker::Circle, color, size);
        p.legend_entry(label, Swatch::Marker(Marker::Circle, color));
    }
}

const STABLE: Color = Color::rgb(20, 60, 140);
const UNSTABLE: Color = Color::rgb(200, 30, 30);

fn dualspin(input: &ReportInput) -> Vec<Block> {
    let kept = input.kept;
    let (Some(alpha), Some(rho), Some(beta1), Some(failed)) = (
        kept.column("alpha"),
        kept.column("rho"),
        kept.column("beta1"),
        failed_of(input, "eq6_unstable"),
    ) else {
        return vec![Block::Para(
            "The records hold no (alpha, rho, beta1).".into(),
        )];
    };
    let n = alpha.len();
    if n == 0 {
        return vec![Block::Para("No sample kept.".into())];
    }
    // Rounded as the chart's title prints it.
    let mean = beta1.iter().map(|&x| f64::from(x)).sum::<f64>() / n as f64;
    let mean_beta1: f64 = sci(mean, 4).parse().unwrap_or(mean);
    let picked = cloud(n, &failed);
    let point = |j: usize| (f64::from(alpha[j]), f64::from(rho[j]));
    let bounds = |v: &[f32]| {
        v.iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &x| {
                (a.min(f64::from(x)), b.max(f64::from(x)))
            })
    };
    let ((a0, a1), (r0, r1)) = (bounds(alpha), bounds(rho));
    let pad = |(lo, hi): (f64, f64), floor: f64| {
        let w = ((hi - lo) * 0.15).max(floor);
        (lo - w, hi + w)
    };
    let paper = default_alpha_range(mean_beta1);
    let views = [
        (
            "paper",
            "the paper's chart range",
            (paper.0.min(a0), paper.1.max(a1)),
            (DEFAULT_RHO_RANGE.0.min(r0), DEFAULT_RHO_RANGE.1.max(r1)),
        ),
        (
            "zoom",
            "zoomed on the samples",
            pad((a0, a1), 1e-3),
            pad((r0, r1), 1e-3),
        ),
    ];
    let unstable = failed.iter().filter(|&&f| f).count();
    let mut figures = Vec::new();
    for (name, what, ar, rr) in views {
        let Ok(grid) = ChartGrid::new(mean_beta1, ar, rr, 200, 200) else {
            continue;
        };
        let Ok(mut p) = chart_plot(&grid) else {
            continue;
        };
        let (s, u): (Vec<usize>, Vec<usize>) = picked.iter().partition(|&&j| !failed[j]);
        markers(
            &mut p,
            &s.into_iter().map(point).collect::<Vec<_>>(),
            STABLE,
            "sample, stable by Eq. 6",
        );
        markers(
            &mut p,
            &u.into_iter().map(point).collect::<Vec<_>>(),
            UNSTABLE,
            "sample, unstable by Eq. 6",
        );
        figures.push(Figure {
            name: format!("eq6_chart_{name}"),
            svg: p.render(),
            alt: format!(
                "Eq. 6 stability chart at the mean beta1 = {} over alpha [{}, {}] and rho [{}, \
                 {}] ({what}), with {} of the kept samples as dots: {} of {} kept samples are \
                 unstable by Eq. 6.",
                sci(mean_beta1, 4),
                sci(ar.0, 4),
                sci(ar.1, 4),
                sci(rr.0, 4),
                sci(rr.1, 4),
                picked.len(),
                unstable,
                n
            ),
            caption: format!("Samples on the Eq. 6 chart, {what}"),
        });
    }
    vec![
        Block::Para(format!(
            "The kept samples in the (alpha, rho) plane over the Eq. 6 regions for a \
             platform-mounted (r = 0) and a rotor-mounted (r = 1) dissipator at the samples' mean \
             beta1 = {} (the paper's Figs. 2-4); each sample's own beta1 and r decide its \
             colour, which in region III (stable for r = 0 only) follows its r. Drawn: the first {} kept samples and up to {} more that are unstable; {} of \
             the {} kept samples are unstable by Eq. 6.",
            sci(mean_beta1, 4),
            CLOUD.min(n),
            CLOUD,
            grouped(unstable as u64),
            grouped(n as u64)
        )),
        Block::Figures(figures),
    ]
}

fn simulated(input: &ReportInput) -> Vec<Block> {
    let s = input.summary;
    let p = |id: &str| s.limit_states.iter().find(|l| l.id == id);
    let count = |name: &str| s.counts.iter().find(|c| c.0 == name).map(|c| c.1);
    let mut rows = Vec::new();
    for (id, what) in [
        ("eq6_unstable", "Eq. 6 (energy sink)"),
        ("cubic_unstable", "linear cubic"),
        ("sim_grows", "simulation"),
    ] {
        if let Some(l) = p(id) {
            rows.push(vec![
                Cell::text(format!("unstable by {what}")),
                Cell::count(l.failures),
                Cell::num(l.p_hat, 4),
            ]);
        }
    }
    for (name, what) in [
        ("disagree: Eq. 6 vs cubic", "Eq. 6 and cubic disagree"),
        (
            "disagree: Eq. 6 vs simulation",
            "Eq. 6 and simulation disagree",
        ),
        (
            "disagree: cubic vs simulation",
            "cubic and simulation disagree",
        ),
    ] {
        if let Some(c) = count(name) {
            rows.push(vec![
                Cell::text(what),
                Cell::count(c),
                Cell::num(c as f64 / s.valid.max(1) as f64, 4),
            ]);
        }
    }
    let mut blocks = vec![
        Block::Para(format!(
            "Agreement of the three stability classifiers over the {} valid samples (the \
             summary's counts).",
            grouped(s.valid)
        )),
        Block::Table(Table {
            head: ["classifier", "samples", "fraction of valid"]
                .map(String::from)
                .to_vec(),
            rows,
        }),
    ];
    if let Some(fig) = t_scatter(input) {
        blocks.push(Block::Figures(vec![fig]));
    }
    blocks
}

/// T (Eq. 5) against the measured T* of the kept samples where both are positive.
fn t_scatter(input: &ReportInput) -> Option<Figure> {
    let (t, tf) = (input.kept.column("T")?, input.kept.column("T_fit")?);
    let pts: Vec<(f64, f64)> = t
        .iter()
        .zip(tf)
        .map(|(&a, &b)| (f64::from(a), f64::from(b)))
        .filter(|&(a, b)| a > 0.0 && b > 0.0 && a.is_finite() && b.is_finite())
        .take(2 * CLOUD)
        .collect();
    if pts.len() < 2 {
        return None;
    }
    let (lo, hi) = pts.iter().fold((f64::INFINITY, 0.0f64), |(l, h), &(a, b)| {
        (l.min(a).min(b), h.max(a).max(b))
    });
    let (lo, hi) = (lo / 1.3, hi * 1.3);
    let unit = &input.summary.t_unit;
    let x = Axis::log10(&format!("T, Eq. 5 ({unit})"), lo, hi).ok()?;
    let y = Axis::log10(&format!("T*, simulated ({unit})"), lo, hi).ok()?;
    let mut p = Plot::new("Energy-sink T against simulated T*", x, y);
    let diag = Stroke {
        color: Color::BLACK,
        width: 1.2,
        dash: Dash::Dashed,
    };
    p.polyline(&[(lo, lo), (hi, hi)], diag);
    p.legend_entry("T* = T", Swatch::Line(diag));
    markers(&mut p, &pts, STABLE, "sample (both positive)");
    Some(Figure {
        name: "t_vs_t_star".into(),
        svg: p.render(),
        alt: format!(
            "Log-log scatter of T (Eq. 5) against the simulated T* for {} kept samples where \
             both are positive, with the line T* = T.",
            pts.len()
        ),
        caption: "T against T*".into(),
    })
}

fn penetration(input: &ReportInput) -> Vec<Block> {
    let kept = input.kept;
    let (Some(v), Some(q), Some(setup)) = (
        kept.column("V"),
        kept.column("q_t_over_D"),
        input.study.penetration(),
    ) else {
        return vec![Block::Para("The records hold no (V, q_t/D).".into())];
    };
    let inputs = input.study.inputs();
    let mean_of = |name: &str| {
        inputs
            .iter()
            .find(|i| i.name == name)
            .map(|i| i.dist.mean())
    };
    // The model's slots in order, up to the optional G.
    let nominal: Vec<f64> = INPUT_NAMES.iter().map_while(|n| mean_of(n)).collect();
    if nominal.len() < 11 {
        return vec![Block::Para(
            "The study's inputs are not the model's.".into(),
        )];
    }
    let d = nominal[0];
    let failed: Vec<bool> = (0..v.len())
        .map(|j| kept.limits.iter().any(|l| l.failed[j]))
        .collect();
    let picked = cloud(v.len(), &failed);
    let pts: Vec<(f64, f64)> = picked
        .iter()
        .map(|&j| (f64::from(v[j]), f64::from(q[j])))
        .collect();
    let (v0, v1) = pts.iter().fold((f64::INFINITY, 0.0f64), |(a, b), p| {
        (a.min(p.0), b.max(p.0))
    });
    let (v0, v1) = (v0 - 0.05 * (v1 - v0), v1 + 0.05 * (v1 - v0));
    let speeds: Vec<f64> = (0..=120)
        .map(|i| v0 + (v1 - v0) * f64::from(i) / 120.0)
        .collect();
    let curve = |options: Options| -> Vec<(f64, f64)> {
        speeds
            .iter()
            .filter_map(|&s| {
                let mut x = nominal.clone();
                x[10] = s;
                evaluate(&model_inputs(&x), &options)
                    .ok()
                    .map(|o| (s, o.q_t_over_d))
            })
            .collect()
    };
    let compressible = curve(setup.options);
    let incompressible = curve(Options {
        locking: LockingMode::Incompressible,
        ..setup.options
    });
    let limits: Vec<(String, f64)> = input
        .boundaries
        .iter()
        .filter(|b| b.1 == "q_t")
        .map(|(id, _, at)| (id.clone(), at / d))
        .collect();
    let top = pts
        .iter()
        .map(|p| p.1)
        .chain(compressible.iter().chain(&incompressible).map(|p| p.1))
        .chain(limits.iter().map(|l| l.1))
        .filter(|y| y.is_finite())
        .fold(0.0, f64::max)
        * 1.1;
    let mut blocks = vec![Block::Para(format!(
        "Terminal depth q_t/D of the kept samples against the impact speed V, over the model's \
         curves at the study's mean inputs (D = {} m): with the study's locking and the \
         incompressible theory; the dashed lines are the limit depths over the mean D. Drawn: \
         the first {} kept samples and up to {} more that fail a limit state.",
        sci(d, 4),
        CLOUD.min(v.len()),
        CLOUD
    ))];
    let (Ok(x), Ok(y)) = (
        Axis::linear("V (m/s)", v0, v1),
        Axis::linear("q_t / D", 0.0, top.max(1e-9)),
    ) else {
        return blocks;
    };
    let mut p = Plot::new("Penetration depth against impact speed", x, y);
    p.set_legend_place(LegendPlace::Outside);
    markers(&mut p, &pts, Color::rgb(120, 150, 200), "sample");
    for (pts, color, label) in [
        (
            &compressible,
            Color::rgb(20, 60, 140),
            "model, the study's locking, mean inputs",
        ),
        (
            &incompressible,
            Color::rgb(30, 140, 60),
            "incompressible theory, mean inputs",
        ),
    ] {
        let stroke = Stroke {
            color,
            width: 2.2,
            dash: Dash::Solid,
        };
        p.polyline(pts, stroke);
        p.legend_entry(label, Swatch::Line(stroke));
    }
    for (id, at) in &limits {
        let stroke = Stroke {
            color: UNSTABLE,
            width: 1.6,
            dash: Dash::Dashed,
        };
        p.polyline(&[(v0, *at), (v1, *at)], stroke);
        p.legend_entry(
            &format!("limit {id}: q_t/D = {}", sci(*at, 4)),
            Swatch::Line(stroke),
        );
    }
    blocks.push(Block::Figures(vec![Figure {
        name: "depth_vs_speed".into(),
        svg: p.render(),
        alt: format!(
            "Scatter of q_t/D against V for {} kept samples with the model's curves at the mean \
             inputs and {} limit depths.",
            pts.len(),
            limits.len()
        ),
        caption: "q_t/D against V".into(),
    }]));
    blocks
}
