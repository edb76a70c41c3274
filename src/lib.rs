//! orbitscope: orbital stability and stabilization of hybrid cycles of mechanical systems.
//!
//! The numerical core lives in [`dynamics`] (integration, hybrid simulation, variational
//! equations) and [`methods`] (generic over any hybrid system: return maps and multipliers,
//! basins, the periodic Riccati equation, Levenberg–Marquardt, Chebyshev series); each system
//! is a folder of [`systems`] (its model, cycle, controller, live part, frame, views and
//! panels) that implements the [`seam`]'s traits on the [`live`] engine; [`registry`] lists
//! them, and the [`shell`] (sessions, the worker), the [`scenario`] loader, the [`cli`] and the
//! [`app`] ask the registry; [`models`] keeps analytic test models. None of
//! the numerical modules uses a GPU or UI crate; the renderer ([`render`]) and the app
//! ([`app`]) consume plain data.
#![deny(missing_docs)]

pub mod app;
pub mod cli;
pub mod dynamics;
pub mod figure;
pub mod input;
pub mod live;
pub mod methods;
pub mod models;
pub mod output;
pub mod panel;
pub mod param_sweep;
pub mod registry;
pub mod render;
pub mod scenario;
pub mod seam;
pub mod shard;
pub mod shell;
pub mod systems;
pub mod table;
pub mod verbs;
