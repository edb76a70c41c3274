//! The seam between the app and a system's views and panels: each system implements
//! [`SystemViews`] in its folder (`src/systems/<name>/panel.rs`) and the registry holds it with
//! the system. The app's shell (scenario menu, playback, screenshot and CSV buttons, the status
//! bar, the help window's frame) calls them and names no system; what a panel draws with — the
//! UI model ([`model`]), the shared widgets ([`widgets`]) and the tour's plain data ([`tour`])
//! — is here, below the systems, so that no system imports the app.

pub mod model;
pub mod tour;
pub mod widgets;

pub use model::{PanelValues, UiAction, UiModel};
pub use widgets::{
    BASIN_LABEL, WARN_COLOR, axis_grid, basin_picture, basin_ready, basin_title, help_entries,
    orbit_camera, picture_switches, to_px, to_rect, weight_sliders,
};

use crate::render::draw::{DrawList, RectPx};
use crate::render::scene::{Layout, SceneOptions};
use crate::seam::Snapshot;

/// A picture the bottom-right view can show instead of its default one: its name (the value of
/// [`crate::render::scene::SceneOptions::picture`]), its layer switch and, if it must be
/// computed first (on a thread of its own), the command that computes it.
#[derive(Clone, Debug, PartialEq)]
pub struct Picture {
    /// The name.
    pub name: &'static str,
    /// The switch's label (the window tests find it by this).
    pub label: &'static str,
    /// The switch's tooltip.
    pub hover: &'static str,
    /// What computes it, if it is computed.
    pub request: Option<crate::seam::Command>,
}

/// Paints a view's title in its rectangle.
pub type TitleFn<'a> = dyn Fn(&RectPx, String) + 'a;

/// What a system's panel draws with: the UI, the app's model, the latest snapshot (none before
/// the first) and the actions it may ask the app for.
pub struct Panel<'a> {
    /// Where it draws.
    pub ui: &'a mut egui::Ui,
    /// The app's model (what the controls change).
    pub model: &'a mut UiModel,
    /// The latest snapshot.
    pub snap: Option<&'a Snapshot>,
    /// What the panel asks the app to do.
    pub actions: &'a mut Vec<UiAction>,
}

/// The Numbers panel of the system whose frame `F` the snapshot carries (`numbers` with the
/// snapshot's time), or "no data yet".
pub fn numbers_of<F: crate::seam::SystemFrame>(
    ui: &mut egui::Ui,
    snap: Option<&Snapshot>,
    numbers: impl FnOnce(&mut egui::Ui, f64, &F),
) {
    match snap.and_then(|s| s.frame::<F>().map(|f| (s.t_s, f))) {
        Some((t_s, f)) => numbers(ui, t_s, f),
        None => {
            ui.label("no data yet");
        }
    }
}

/// Paints each view's title in its rectangle.
pub fn paint_titles(title: &TitleFn, titles: Vec<(RectPx, String)>) {
    for (rect, text) in titles {
        title(&rect, text);
    }
}

/// A system's panels and the overlays of its views.
pub trait SystemViews: Sync {
    /// The registry's name of the system ([`crate::registry::system_of`]).
    fn id(&self) -> &'static str;
    /// Settings above the playback controls (the walker's slope); none by default.
    fn settings(&self, _p: Panel<'_>) {}
    /// The system's controls below the playback controls (perturbation, kick, controller).
    fn controls(&self, p: Panel<'_>);
    /// The system's own layer switches, after the common ones; none by default.
    fn layer_switches(&self, _p: Panel<'_>) {}
    /// The state's names for the 3-D view's axes and where the model keeps the choice; `None`
    /// (the default): the system has no layers or 3-D view.
    fn axes<'a>(
        &self,
        model: &'a mut UiModel,
        snap: Option<&Snapshot>,
    ) -> Option<(&'static [&'static str], &'a mut [usize; 3])> {
        let _ = (model, snap);
        None
    }
    /// The Numbers panel.
    fn numbers(&self, ui: &mut egui::Ui, model: &UiModel, snap: Option<&Snapshot>);
    /// The views' titles and their own interactions (a click in a diagram, the 3-D camera).
    fn overlays(&self, p: Panel<'_>, layout: &Layout, ppp: f32, title: &TitleFn);
    /// What "step" does (its hover text).
    fn step_help(&self) -> &'static str {
        "advance to the next reset, stop just before it; again: apply it"
    }
    /// What "R" resets to.
    fn reset_help(&self) -> &'static str;
    /// The pictures the bottom-right view can show instead of its default one, each with its
    /// layer switch; none by default.
    fn pictures(&self) -> &'static [Picture] {
        &[]
    }
    /// The command that computes `picture` (a name of
    /// [`crate::render::scene::SceneOptions::picture`]), if it is one of this system's and
    /// needs computing.
    fn picture_request(&self, picture: &str) -> Option<crate::seam::Command> {
        self.picture(picture).and_then(|p| p.request.clone())
    }
    /// This system's picture named `name`, if it has one.
    fn picture(&self, name: &str) -> Option<&'static Picture> {
        self.pictures().iter().find(|p| p.name == name)
    }
    /// The help window's text about the views.
    fn help(&self, ui: &mut egui::Ui);
    /// What the descriptor-drawn controls show for a configuration; none by default.
    fn panel_values(&self, _configs: &crate::seam::SystemConfigs) -> PanelValues {
        PanelValues::default()
    }
    /// The views themselves: the snapshot drawn into the layout's viewports (with no frame of
    /// this system yet, nothing).
    fn scene(&self, snap: &Snapshot, opts: &SceneOptions, layout: &Layout, out: &mut DrawList);
}
