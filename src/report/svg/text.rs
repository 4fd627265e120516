//! Text metrics: estimated label widths and the title's place and size, which size boxes and
//! margins without a font at hand.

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

/// Centre and font size of a bold title on a canvas `width` wide: centred at `mid_x` (over the
/// plot area) at `size` when it fits there, moved towards the canvas centre when it would cross
/// an edge, and smaller when it is wider than the canvas, so that no title is clipped.
pub(super) fn title_place(title: &str, mid_x: f64, width: f64, size: f64) -> (f64, f64) {
    let room = width - 2.0 * TITLE_MARGIN;
    let size = size.min(room / (BOLD_WIDTH * text_width(title, 1.0)));
    let half = 0.5 * BOLD_WIDTH * text_width(title, size);
    (
        mid_x.clamp(TITLE_MARGIN + half, width - TITLE_MARGIN - half),
        size,
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    const WIDTH: f64 = 900.0;
    const TITLE_SIZE: f64 = 16.0;

    #[test]
    fn titles_fit_the_canvas() {
        let short = "Time history";
        assert_eq!(
            title_place(short, 470.0, WIDTH, TITLE_SIZE),
            (470.0, TITLE_SIZE),
            "short: unchanged"
        );
        for title in [
            "α = 1.2345678, β1 = 1.1234567, β2 = 0.81234567, γ = 0.0512345678, \
             ρ = -0.0123456789, r = 0.3333333, σ = 1.5123456789, η = 1.3612345678",
            "a title a little too wide to sit centred over a plot area that is shifted right",
        ] {
            let (x, size) = title_place(title, 470.0, WIDTH, TITLE_SIZE);
            let half = 0.5 * BOLD_WIDTH * text_width(title, size);
            assert!(
                x - half >= TITLE_MARGIN - 1e-9 && x + half <= WIDTH - TITLE_MARGIN + 1e-9,
                "{title}: [{}, {}] at {size} px",
                x - half,
                x + half
            );
        }
    }
}
