//! Every integration test, in one binary: one module per area (37 binaries each linking egui
//! and wgpu cost minutes of link time per build). Run one area with
//! `cargo test --release --test it -- cli::` (a module path filters the tests).

mod common;

mod axes;
mod basin;
mod basin_app;
mod bouncing_ball;
mod cli;
mod cli_fuzz;
mod cli_reference;
mod compass;
mod compass_pictures;
mod continuation;
mod devil_stick;
mod diagram_app;
mod docs_outputs;
mod events;
mod gait_lqr;
mod kneed_walker;
mod layering;
mod linkage_app;
mod linkage_basin;
mod linkage_motors;
mod lqr;
mod methods;
mod param_sweep;
mod planned_app;
mod planner;
mod project_files;
mod record;
mod reliability;
mod render;
mod returns_basin;
mod scenario;
mod scrubber;
mod shaders;
mod shard;
mod simplest_walker;
mod stick_app;
mod svg;
mod switching;
mod torso_biped;
mod tour;
mod toy_app;
mod traced_returns;
mod transverse;
mod trust;
mod ui;
mod window;
mod worker;
