//! Analysis of hybrid cycles: return maps, Newton shooting, multipliers.

pub mod basin;
pub mod chebyshev;
pub mod compass_gait;
pub mod compass_lqr;
pub mod compass_report;
pub mod continuation;
pub mod lqr;
pub mod planner;
pub mod propeller;
pub mod propeller_control;
pub mod propeller_report;
pub mod sweep;
pub mod transverse;
pub mod transverse_report;
