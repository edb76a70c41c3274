//! Analysis of hybrid cycles: return maps, Newton shooting, multipliers.

pub mod chebyshev;
pub mod compass_gait;
pub mod compass_report;
pub mod planner;
pub mod transverse;
pub mod transverse_report;
