//! Analysis of hybrid cycles: return maps, Newton shooting, multipliers.

pub mod compass_gait;
pub mod compass_report;
