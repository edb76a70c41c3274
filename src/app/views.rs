//! The seam between the app and a system's views and panels: each system implements
//! [`SystemViews`] in its folder (`src/systems/<name>/panel.rs`) and [`REGISTRY`] lists them,
//! one line each. The app's shell (scenario menu, playback, screenshot and CSV buttons, the
//! status bar, the help window's frame) calls them; it names no system.

use crate::app::ui::{UiAction, UiModel};
use crate::render::draw::{DrawList, RectPx};
use crate::render::scene::{Layout, SceneOptions, palette};
use crate::seam::{Scenario, Snapshot};
use crate::systems;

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

/// A system's panels and the overlays of its views.
pub trait SystemViews: Sync {
    /// The registry's name of the system ([`crate::registry::system_of`]).
    fn id(&self) -> &'static str;
    /// Settings above the playback controls (the walker's slope); none by default.
    fn settings(
        &self,
        _ui: &mut egui::Ui,
        _model: &mut UiModel,
        _snap: Option<&Snapshot>,
        _actions: &mut Vec<UiAction>,
    ) {
    }
    /// The system's controls below the playback controls (perturbation, kick, controller).
    fn controls(
        &self,
        ui: &mut egui::Ui,
        model: &mut UiModel,
        snap: Option<&Snapshot>,
        actions: &mut Vec<UiAction>,
    );
    /// The system's own layer switches, after the common ones; none by default.
    fn layer_switches(
        &self,
        _ui: &mut egui::Ui,
        _model: &mut UiModel,
        _snap: Option<&Snapshot>,
        _actions: &mut Vec<UiAction>,
    ) {
    }
    /// The state's names for the 3-D view's axes and where the model keeps the choice; `None`:
    /// the system has no layers or 3-D view.
    fn axes<'a>(
        &self,
        model: &'a mut UiModel,
        snap: Option<&Snapshot>,
    ) -> Option<(&'static [&'static str], &'a mut [usize; 3])>;
    /// The Numbers panel.
    fn numbers(&self, ui: &mut egui::Ui, model: &UiModel, snap: Option<&Snapshot>);
    /// The views' titles and their own interactions (a click in a diagram, the 3-D camera).
    #[allow(clippy::too_many_arguments)]
    fn overlays(
        &self,
        ui: &mut egui::Ui,
        model: &mut UiModel,
        snap: Option<&Snapshot>,
        layout: &Layout,
        ppp: f32,
        actions: &mut Vec<UiAction>,
        title: &TitleFn,
    );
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
    fn panel_values(&self, _configs: &crate::seam::SystemConfigs) -> crate::app::ui::PanelValues {
        crate::app::ui::PanelValues::default()
    }
    /// The views themselves: the snapshot drawn into the layout's viewports (with no frame of
    /// this system yet, nothing).
    fn scene(&self, snap: &Snapshot, opts: &SceneOptions, layout: &Layout, out: &mut DrawList);
}

/// Builds the whole scene: the views of the snapshot's system; with no snapshot yet, the
/// views' empty backgrounds.
pub fn build_scene(
    snap: Option<&Snapshot>,
    opts: &SceneOptions,
    layout: &Layout,
    out: &mut DrawList,
) {
    out.viewports.clear();
    out.clear = palette::CLEAR;
    match snap {
        Some(s) => {
            views_of(s.scenario).scene(s, opts, layout, out);
            apply_zoom(opts, layout, out);
        }
        None => {
            for r in layout.views() {
                out.viewports.push(crate::render::draw::ViewportDraw::new(
                    r,
                    glam::Mat4::IDENTITY,
                    Some(palette::VIEW_BG),
                ));
            }
        }
    }
}

/// Every system's views, one line each.
pub static REGISTRY: &[&dyn SystemViews] = &[
    &systems::compass::panel::CompassViews,
    &systems::planned::panel::PlannedViews,
    &systems::devil_stick::panel::StickViews,
    &systems::toy::panel::ToyViews,
    &systems::linkage::panel::LinkageViews,
    &systems::kneed::panel::KneedViews,
];

/// The views of the system serving `scenario`.
pub fn views_of(scenario: Scenario) -> &'static dyn SystemViews {
    let id = crate::registry::system_of(scenario);
    REGISTRY
        .iter()
        .copied()
        .find(|v| v.id() == id)
        .unwrap_or(REGISTRY[0])
}

/// The boxes set with the mouse, on the 2-D views that still show the axes they were set on.
fn apply_zoom(opts: &SceneOptions, layout: &Layout, out: &mut DrawList) {
    use crate::render::axes::{axes_key, set_box};
    for (r, z) in layout.views().iter().zip(opts.zoom) {
        let Some(z) = z else {
            continue;
        };
        if let Some(v) = out.viewports.iter_mut().find(|v| {
            v.frame == Some(*r) && v.axes.as_deref().is_some_and(|a| axes_key(a) == z.key)
        }) {
            set_box(v, z.b, layout.ppp);
        }
    }
}
