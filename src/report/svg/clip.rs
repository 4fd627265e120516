//! Clipping in pixel space (Liang-Barsky for polylines, Sutherland-Hodgman for polygons), so
//! that far-away points never produce huge coordinates.

/// A pixel rectangle.
#[derive(Clone, Copy, Debug)]
pub(super) struct Rect {
    pub(super) x0: f64,
    pub(super) y0: f64,
    pub(super) x1: f64,
    pub(super) y1: f64,
}

impl Rect {
    pub(super) fn grow(self, d: f64) -> Rect {
        Rect {
            x0: self.x0 - d,
            y0: self.y0 - d,
            x1: self.x1 + d,
            y1: self.y1 + d,
        }
    }

    pub(super) fn contains(self, (x, y): (f64, f64)) -> bool {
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
pub(super) fn clip_polyline(pts: &[(f64, f64)], r: Rect) -> Vec<Vec<(f64, f64)>> {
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
pub(super) fn clip_polygon(pts: &[(f64, f64)], r: Rect) -> Vec<(f64, f64)> {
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
