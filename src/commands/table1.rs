//! `dispersion table1`: the paper's Table 1 ("Comparison of analytical predictions and numerical
//! integrations", first source paper) reproduced with the f32 twin on the CPU: for each row, T of
//! Eq. 5 against T*_fit of the simulation and P of Eq. 27 against P*, next to the paper's ratios.
//!
//! The ratio is taken with T*_fit, not T*_37 (the paper's "diminish by 37%" reading): T*_37 depends
//! on the initial conditions by up to ±40% at small sigma and can measure a transient
//! (`docs/dualspin.md` §6). T*_37 is printed for comparison.

use super::simulate::simulate_cases;
use crate::cli::Table1Args;
use crate::engine::BackendChoice;
use crate::model::dualspin::eom::Groups;
use crate::model::dualspin::sim::SimOptions;
use crate::model::dualspin::table1::{RHS_BUDGET, ROWS, Row};
use crate::report::table1::table1_markdown;

/// `table1`: print the table (and write it with `--markdown`).
pub fn table1_command(a: &Table1Args) -> anyhow::Result<()> {
    let opts = SimOptions {
        rhs_budget: RHS_BUDGET,
        ..SimOptions::default()
    };
    let groups: Vec<Groups> = ROWS.iter().map(Row::groups).collect();
    let outcomes = simulate_cases(&groups, &opts, BackendChoice::Cpu)?;
    let md = table1_markdown(&outcomes);
    print!("{md}");
    if let Some(p) = &a.markdown {
        crate::store::output::write_atomic(p, md.as_bytes())?;
    }
    Ok(())
}
