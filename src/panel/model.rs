//! The app's UI model as the panels see it: what the user asked for ([`UiAction`]), what
//! is not in the simulation ([`UiModel`]: layers, camera, maximized view, the panels' values)
//! and a system's descriptor-drawn values ([`PanelValues`]). The app constructs the model
//! (`crate::app::ui`, which knows every system's views); a system's panel reads and changes it.

use std::collections::BTreeMap;

use crate::render::RenderProfile;
use crate::render::scene::SceneOptions;
use crate::seam::{Command, Descriptor, Scenario, Status};

/// What the user asked for in a frame.
#[derive(Clone, Debug, PartialEq)]
pub enum UiAction {
    /// Send to the worker.
    Command(Command),
    /// Save a PNG of this frame.
    Screenshot,
    /// Save the frame's 2-D views as SVG files.
    SaveSvg,
    /// Start recording the window as a GIF (or stop the recording).
    Record,
    /// Save the current trajectory as CSV.
    ExportCsv,
    /// Start a fresh worker.
    RestartWorker,
    /// Load a scenario (built-in name or TOML file) and restart the session with it.
    OpenScenario(String),
    /// Full screen on or off (F11).
    ToggleFullscreen,
    /// Restart the session with this configuration (a tour step).
    Load(Box<crate::seam::SessionConfig>),
    /// Draw by this render profile from the next frame on (`None`: the adapter's).
    SetRenderProfile(Option<RenderProfile>),
}

/// State of the UI (what is not in the simulation).
#[derive(Clone, Debug, PartialEq)]
pub struct UiModel {
    /// Scenario chosen in the menu.
    pub scenario: Scenario,
    /// Speed factor.
    pub speed: f64,
    /// Scene options (layers, camera, 3-D axes).
    pub scene: SceneOptions,
    /// Help overlay shown.
    pub show_help: bool,
    /// The walker's linearization window is open.
    pub show_linearization: bool,
    /// The lecture tour, while it is on.
    pub tour: Option<super::tour::TourState>,
    /// A message of the UI itself (screenshot saved, worker gone), shown instead of the
    /// worker's status until the next worker message.
    pub notice: Option<Status>,
    /// The worker has stopped.
    pub worker_gone: bool,
    /// A live recording is running: its length so far, s (set by the window).
    pub recording_s: Option<f64>,
    /// Show wall-clock timings (off in offscreen captures, which are deterministic).
    pub show_timings: bool,
    /// Scenario file (or built-in name) typed in the "open" field.
    pub scenario_path: String,
    /// What each system's descriptor-drawn controls show, by registry name.
    pub values: BTreeMap<&'static str, PanelValues>,
    /// The view shown alone over the whole views area (an index of [`crate::render::scene::Layout::views`]), if
    /// one is maximized.
    pub maximized: Option<usize>,
    /// The presenter theme: light panels for a projector, lines 1.6 × as thick.
    pub presenter: bool,
    /// The profile the frames are drawn by (set by the window or the capture that draws
    /// them); the software profile's look is flat.
    pub render_profile: RenderProfile,
    /// The user's choice of profile (`None`: the adapter's), as the settings show it.
    pub render_profile_choice: Option<RenderProfile>,
    /// The adapter's own profile (what "automatic" picks).
    pub adapter_profile: RenderProfile,
}

/// What a system's descriptor-drawn controls show: its perturbation (applied at reset, and the
/// kick) and its LQR weights, one value per axis of its [`Descriptor`].
#[derive(Clone, Debug, Default, PartialEq)]
pub struct PanelValues {
    /// One per [`Descriptor::perturbation`] axis.
    pub perturbation: Vec<f64>,
    /// One per [`Descriptor::q`] axis.
    pub q: Vec<f64>,
    /// One per [`Descriptor::r`] axis.
    pub r: Vec<f64>,
    /// The system's own settings by name, in their units (the walker's `slope_deg`).
    pub settings: BTreeMap<&'static str, f64>,
}

impl UiModel {
    /// The panel values of the system with descriptor `d` (zeros where never seeded).
    pub fn values(&mut self, d: &'static Descriptor) -> &mut PanelValues {
        self.values.entry(d.id).or_insert_with(|| PanelValues {
            perturbation: vec![0.0; d.perturbation.len()],
            q: d.q
                .iter()
                .map(|a| a.min.max(1e-300).sqrt() * a.max.sqrt())
                .collect(),
            r: d.r
                .iter()
                .map(|a| a.min.max(1e-300).sqrt() * a.max.sqrt())
                .collect(),
            settings: BTreeMap::new(),
        })
    }

    /// The setting `name` of the system `id` as its panel shows it, if set.
    pub fn setting_value(&self, id: &str, name: &str) -> Option<f64> {
        self.values.get(id)?.settings.get(name).copied()
    }

    /// The setting `name` of the system with descriptor `d`, to show and change (`default`
    /// until set).
    pub fn setting(
        &mut self,
        d: &'static Descriptor,
        name: &'static str,
        default: f64,
    ) -> &mut f64 {
        self.values(d).settings.entry(name).or_insert(default)
    }
}
