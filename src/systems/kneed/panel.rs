//! The kneed walker's views and panels: the linkage's (its frame is a
//! [`crate::systems::linkage::LinkageFrame`]), with its own step and reset help.

/// The kneed walker's views: the linkage's (its frame is a
/// [`crate::systems::linkage::LinkageFrame`]).
pub struct KneedViews;

use crate::panel::{Panel, TitleFn};
use crate::render::scene::Layout;

macro_rules! delegate {
    ($($name:ident ( $($arg:ident : $ty:ty),* ) $(-> $ret:ty)?;)*) => {
        $(fn $name(&self, $($arg: $ty),*) $(-> $ret)? {
            crate::systems::linkage::panel::LinkageViews.$name($($arg),*)
        })*
    };
}

impl crate::panel::SystemViews for KneedViews {
    fn id(&self) -> &'static str {
        super::ID
    }
    delegate! {
        settings(p: Panel<'_>);
        controls(p: Panel<'_>);
        layer_switches(p: Panel<'_>);
        pictures() -> &'static [crate::panel::Picture];
        numbers(ui: &mut egui::Ui, model: &crate::panel::UiModel, snap: Option<&crate::seam::Snapshot>);
        help(ui: &mut egui::Ui);
        scene(snap: &crate::seam::Snapshot, opts: &crate::render::scene::SceneOptions, layout: &crate::render::scene::Layout, out: &mut crate::render::draw::DrawList);
    }
    fn axes<'a>(
        &self,
        model: &'a mut crate::panel::UiModel,
        snap: Option<&crate::seam::Snapshot>,
    ) -> Option<(&'static [&'static str], &'a mut [usize; 3])> {
        crate::systems::linkage::panel::LinkageViews.axes(model, snap)
    }
    fn overlays(&self, p: Panel<'_>, layout: &Layout, ppp: f32, title: &TitleFn) {
        crate::systems::linkage::panel::LinkageViews.overlays(p, layout, ppp, title);
    }
    fn step_help(&self) -> &'static str {
        "advance to the next impact (knee strike or heel strike), stop just before it; again: apply it"
    }
    fn reset_help(&self) -> &'static str {
        "R: back to the gait's x*(0+) just after a heel strike (plus the perturbation)"
    }
}
