//! orbitscope: orbital stability and stabilization of hybrid cycles of mechanical systems.
//!
//! The numerical core lives in [`dynamics`] (integration, hybrid simulation, variational
//! equations), [`models`] (the mechanical systems) and [`analysis`] (periodic orbits, Poincaré
//! maps, multipliers). None of these modules uses a GPU or UI crate; the app consumes their
//! results as plain data.
#![deny(missing_docs)]

pub mod analysis;
pub mod app;
pub mod dynamics;
pub mod live;
pub mod methods;
pub mod models;
pub mod render;
pub mod scenario;
pub mod systems;
