//! A tour's plain data: its steps as a file writes them ([`StepSpec`]), checked
//! ([`TourStep`], [`Tour`]), and where the app is in one ([`TourState`]). Reading a tour file
//! and showing a step is the app's (`crate::app::tour`).

use std::sync::Arc;

use serde::Deserialize;

use crate::render::scene::{OrbitCamera, SectionKind};
use crate::seam::{Command, SessionConfig};

fn yes() -> bool {
    true
}

/// One step as the file writes it.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct StepSpec {
    /// The heading.
    pub title: String,
    /// What to say about it.
    #[serde(default)]
    pub caption: String,
    /// The key formula.
    #[serde(default)]
    pub formula: String,
    /// A built-in scenario's name or a scenario file (relative to the tour file).
    pub scenario: String,
    /// The start's perturbation in the system's words.
    pub perturb: Option<String>,
    /// The walker's slope, degrees.
    pub slope_deg: Option<f64>,
    /// The bottom-right view's picture.
    pub picture: Option<String>,
    /// The view shown large ([`crate::render::scene::VIEW_NAMES`]).
    pub maximize: Option<String>,
    /// The moving section drawn in 3-D: `orthogonal` or `theta`.
    pub section_family: Option<String>,
    /// The 3-D view on one scale.
    #[serde(default)]
    pub equal_scales: bool,
    /// The walker's constraint surface Z with γ± in the 3-D view.
    #[serde(default)]
    pub z_surface: bool,
    /// Open the walker's linearization window.
    #[serde(default)]
    pub linearization: bool,
    /// Simulated time before the step's exported picture, s.
    #[serde(default)]
    pub time_s: f64,
    /// Run (the default) or hold still.
    #[serde(default = "yes")]
    pub playing: bool,
    /// The simulation's speed factor.
    pub speed: Option<f64>,
    /// Draw the sections in 3-D (the tangent planes of Γ±, the moving section, m+ and
    /// f*(0)); false leaves the surfaces and curves alone.
    #[serde(default = "yes")]
    pub sections: bool,
    /// The 3-D view's camera: [yaw, pitch] in degrees (the default camera when absent).
    pub camera: Option<[f64; 2]>,
    /// The 3-D view's axes: three of the system's state names (as the "3-D view axes" menus
    /// write them, e.g. ["q1", "q̇1", "q̇2"]).
    pub axes: Option<Vec<String>>,
}

/// A checked step: what the app does to show it.
#[derive(Clone, Debug, PartialEq)]
pub struct TourStep {
    /// As written.
    pub spec: StepSpec,
    /// Where it is written (`file:line`).
    pub at: String,
    /// The session it starts.
    pub config: SessionConfig,
    /// Commands after the start (the slope, the picture's and the linearization's requests).
    pub commands: Vec<Command>,
    /// The bottom-right view's picture.
    pub picture: Option<&'static str>,
    /// The view shown large.
    pub maximize: Option<usize>,
    /// The moving section's family.
    pub section_family: SectionKind,
    /// The 3-D view's camera.
    pub camera: OrbitCamera,
    /// The 3-D view's axes (indices into the state), if the step sets them.
    pub axes: Option<[usize; 3]>,
}

/// A checked tour.
#[derive(Clone, Debug, PartialEq)]
pub struct Tour {
    /// Where it came from.
    pub source: String,
    /// Its steps, in order.
    pub steps: Vec<TourStep>,
}

/// Where the app is in a tour.
#[derive(Clone, Debug, PartialEq)]
pub struct TourState {
    /// The tour.
    pub tour: Arc<Tour>,
    /// The step shown.
    pub index: usize,
}

impl TourState {
    /// The step shown.
    pub fn step(&self) -> &TourStep {
        &self.tour.steps[self.index.min(self.tour.steps.len() - 1)]
    }
}
