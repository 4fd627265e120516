//! The time history of one coning run (`model::dualspin::history`) as `history.csv` and
//! `history.svg`.

use crate::model::dualspin::eom::Groups;
use crate::model::dualspin::history::History;
use crate::report::svg::{Axis, Color, Dash, LegendPlace, Plot, PlotError, Stroke, Swatch};
use std::fmt::Write as _;

/// `alpha = .., beta1 = .., ...` for the printed header and the CSV comment.
pub fn describe(g: &Groups) -> String {
    format!(
        "alpha = {}, beta1 = {}, beta2 = {}, gamma = {}, rho = {}, r = {}, sigma = {}, eta = {}",
        g.alpha, g.beta1, g.beta2, g.gamma, g.rho, g.r, g.sigma, g.eta
    )
}

/// `history.csv`: two comment lines, then `tau,omega2,omega3,omega_t,theta2,theta3`.
pub fn history_csv(h: &History, g: &Groups) -> String {
    let mut s = format!(
        "# f64 reference simulation (model::dualspin::sim protocol: grid, RK4 step, horizon, \
         step cap, stop on growth); the printed T*, P* come from the f32 twin\n# {}; tau = Omega t, \
         rates in units of Omega, angles in rad\ntau,omega2,omega3,omega_t,theta2,theta3\n",
        describe(g)
    );
    for p in &h.samples {
        let _ = writeln!(
            s,
            "{},{},{},{},{},{}",
            p.tau,
            p.omega[0],
            p.omega[1],
            p.omega_t(),
            p.theta[0],
            p.theta[1]
        );
    }
    s
}

/// The time unit of one case's printed results and plot: seconds with `--omega`, else units
/// of 1/Omega (tau itself).
pub struct TimeUnit {
    /// Time units per tau: 1/Omega.
    pub per_tau: f64,
    /// Whether that unit is the second.
    pub seconds: bool,
}

/// `history.svg`: ln|omega_t| against time, the least-squares line of slope -1/T*_fit through
/// the centroid of the fit window `[0.4 t_stop, t_stop]` (drawn over that window; the twin's
/// T*_fit is the least-squares slope, so this is the fitted line), and Eq. 5's `ln xi0 - t/T`.
/// Times and the legend's T*_fit and T (`t_fit`, `t_eq5`, in tau) are in `time`'s unit, as
/// printed on the console.
///
/// # Errors
/// [`PlotError`] if the samples give no valid axis range.
pub fn history_svg(
    h: &History,
    g: &Groups,
    t_fit: f64,
    t_eq5: f64,
    xi0: f64,
    time: &TimeUnit,
) -> Result<String, PlotError> {
    let data: Vec<(f64, f64)> = h
        .samples
        .iter()
        .map(|p| (p.tau * time.per_tau, p.omega_t().ln()))
        .collect();
    let t_stop = h.tau_stop() * time.per_tau;
    let (t_fit, t_eq5) = (t_fit * time.per_tau, t_eq5 * time.per_tau);
    let window = &data[h.fit_start()..];
    let n = window.len() as f64;
    let (t_bar, y_bar) = window
        .iter()
        .fold((0.0, 0.0), |(t, y), p| (t + p.0 / n, y + p.1 / n));
    let slope = -1.0 / t_fit;
    let fit: Vec<(f64, f64)> = [window.first(), window.last()]
        .into_iter()
        .flatten()
        .map(|p| (p.0, y_bar + slope * (p.0 - t_bar)))
        .filter(|p| p.1.is_finite())
        .collect();
    let eq5 = [(0.0, xi0.ln()), (t_stop, xi0.ln() - t_stop / t_eq5)];
    let (lo, hi) = data
        .iter()
        .chain(&fit)
        .filter(|p| p.1.is_finite())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), p| {
            (lo.min(p.1), hi.max(p.1))
        });
    let pad = (0.05 * (hi - lo)).max(0.1);
    let (t, x_label, unit) = if time.seconds {
        ("t", "t (s)", "s")
    } else {
        ("τ", "τ = Ω t (units of 1/Ω)", "(1/Ω)")
    };
    let x = Axis::linear(x_label, 0.0, t_stop.max(h.dtau * time.per_tau))?;
    let y = Axis::linear("ln |ω_t / Ω|", lo - pad, hi + pad)?;
    let title = format!(
        "α = {}, β1 = {}, β2 = {}, γ = {}, ρ = {}, r = {}, σ = {}, η = {}",
        g.alpha, g.beta1, g.beta2, g.gamma, g.rho, g.r, g.sigma, g.eta
    );
    let mut p = Plot::new(&title, x, y);
    p.set_legend_place(if t_fit < 0.0 {
        LegendPlace::BottomRight
    } else {
        LegendPlace::TopRight
    });
    let line = |color, width, dash| Stroke { color, width, dash };
    let data_stroke = line(Color::BLACK, 1.0, Dash::Solid);
    let fit_stroke = line(Color::rgb(200, 30, 30), 3.0, Dash::Solid);
    let eq5_stroke = line(Color::rgb(30, 90, 200), 1.5, Dash::Dashed);
    // The data last, so that the wider fit line under it does not hide it.
    p.polyline(&eq5, eq5_stroke);
    p.polyline(&fit, fit_stroke);
    p.polyline(&data, data_stroke);
    p.legend_entry(
        "ln|ω_t| (f64 reference simulation)",
        Swatch::Line(data_stroke),
    );
    p.legend_entry(
        &format!("fit over [0.4 {t}_stop, {t}_stop]: T*_fit = {t_fit:.4} {unit}"),
        Swatch::Line(fit_stroke),
    );
    p.legend_entry(
        &format!("Eq. 5: ln ξ0 − {t}/T, T = {t_eq5:.4} {unit}"),
        Swatch::Line(eq5_stroke),
    );
    Ok(p.render())
}
