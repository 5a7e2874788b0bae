//! Sensitivity sweep of one design parameter (`ssto sweep`): the mission evaluated at evenly
//! spaced values `v_k = from + (to − from)·k/(points − 1)`, the other parameters at the
//! mission's values. The optimizer's ranges ([`super::param::DESIGN_PARAMS`]) come from such
//! sweeps.

use super::param::DesignParam;
use crate::mission::config::Mission;
use crate::mission::evaluate::{evaluate, Summary};
use rayon::prelude::*;

/// Sweeps `param` over `from..=to` (in its unit) in `points` steps; evaluations run in
/// parallel, results in sweep order as (value, summary).
pub fn sweep(
    mission: &Mission,
    param: &DesignParam,
    from: f64,
    to: f64,
    points: usize,
) -> Vec<(f64, Summary)> {
    let base = mission.design_parameters();
    let values: Vec<f64> = (0..points)
        .map(|k| {
            if points <= 1 {
                from
            } else {
                from + (to - from) * k as f64 / (points - 1) as f64
            }
        })
        .collect();
    values
        .par_iter()
        .map(|v| {
            let mut m = *mission;
            m.design = param.with(&base, *v);
            (*v, evaluate(&m, false).summary)
        })
        .collect()
}
