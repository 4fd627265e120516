//! `dispersion chart`: stability chart of Eq. 6 (Figs. 2-4) as SVG and CSV.

use crate::cli::ChartArgs;
use crate::error::{InputError, InputProblem};
use crate::model::dualspin::charts;
use crate::report::chart;

/// Parse `lo..hi`.
pub fn parse_range(field: &str, s: &str) -> Result<(f64, f64), InputProblem> {
    let bad = || {
        InputProblem::new(
            field,
            s,
            "must be a range lo..hi of two numbers, e.g. -4..4",
        )
    };
    let (a, b) = s.split_once("..").ok_or_else(bad)?;
    Ok((
        a.trim().parse().map_err(|_| bad())?,
        b.trim().parse().map_err(|_| bad())?,
    ))
}

/// Parse `N` or `NxM`.
pub fn parse_grid(s: &str) -> Result<(usize, usize), InputProblem> {
    let bad = || {
        InputProblem::new(
            "--grid",
            s,
            "must be N or NxM with whole numbers, e.g. 200 or 300x400",
        )
    };
    match s.split_once('x') {
        Some((a, b)) => Ok((
            a.trim().parse().map_err(|_| bad())?,
            b.trim().parse().map_err(|_| bad())?,
        )),
        None => {
            let n = s.trim().parse().map_err(|_| bad())?;
            Ok((n, n))
        }
    }
}

/// Run the chart command.
pub fn chart_command(a: &ChartArgs) -> anyhow::Result<()> {
    let cl = |p: InputProblem| InputError::one("command line", p);
    let alpha = match &a.alpha_range {
        Some(s) => {
            let r = parse_range("--alpha-range", s).map_err(cl)?;
            // The geometry extends below beta1, but the model does not (alpha > beta1).
            if r.0 < a.beta1 {
                return Err(cl(InputProblem::new(
                    "--alpha-range",
                    s,
                    format!("must start at beta1 = {} or above (alpha > beta1)", a.beta1),
                ))
                .into());
            }
            r
        }
        None => charts::default_alpha_range(a.beta1),
    };
    let rho = match &a.rho_range {
        Some(s) => parse_range("--rho-range", s).map_err(cl)?,
        None => charts::DEFAULT_RHO_RANGE,
    };
    let (na, nr) = parse_grid(&a.grid).map_err(cl)?;
    // Each chart error names the flag that carries the bad value.
    let as_input = |e: charts::ChartError| {
        use charts::ChartError as E;
        let flag = match &e {
            E::Beta1(_) => "--beta1",
            E::Range { field, .. } if *field == "rho_range" => "--rho-range",
            E::Range { .. } => "--alpha-range",
            E::GridSize { .. } => "--grid",
        };
        cl(InputProblem::new(flag, "", e.to_string()))
    };
    let grid = charts::grid(a.beta1, alpha, rho, na, nr).map_err(as_input)?;
    if a.svg.is_none() && a.csv.is_none() {
        return Err(cl(InputProblem::new(
            "--svg/--csv",
            "(none)",
            "give at least one output file",
        ))
        .into());
    }
    if let Some(p) = &a.svg {
        let g = charts::ChartGrid::new(a.beta1, alpha, rho, na, nr).map_err(as_input)?;
        let svg = chart::chart_svg(&g)
            .map_err(|e| cl(InputProblem::new("chart", "", format!("chart plot: {e}"))))?;
        crate::store::output::write_atomic(p, svg.as_bytes())?;
    }
    if let Some(p) = &a.csv {
        crate::store::output::write_atomic(p, chart::chart_csv(&grid).as_bytes())?;
    }
    let count = |t: charts::RegionType| grid.iter().filter(|g| g.2 == t).count();
    println!(
        "beta1 = {}: {} grid points; type I {}, II {}, III {}, IV {}, on a boundary {}",
        a.beta1,
        grid.len(),
        count(charts::RegionType::I),
        count(charts::RegionType::II),
        count(charts::RegionType::III),
        count(charts::RegionType::IV),
        count(charts::RegionType::Boundary)
    );
    Ok(())
}
