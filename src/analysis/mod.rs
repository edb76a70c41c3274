//! Planning of hybrid cycles on parametric virtual holonomic constraints q = φ(θ, P) by
//! Levenberg–Marquardt (the compass biped's one- and two-jump cycles, the toy's cycles).

pub mod planner;
