//! The whole scene of a frame: the views of the snapshot's system (its [`SystemViews`], found
//! through the registry), zoomed to the maximized view if one is; with no snapshot yet, the
//! views' empty backgrounds. The app's shell names no system.

use crate::panel::SystemViews;
use crate::render::draw::DrawList;
use crate::render::scene::{Layout, SceneOptions, palette};
use crate::seam::{Scenario, Snapshot};

/// Builds the whole scene: the views of the snapshot's system; with no snapshot yet, or while
/// its system is still planning, the views' empty backgrounds (the UI writes on them why).
pub fn build_scene(
    snap: Option<&Snapshot>,
    opts: &SceneOptions,
    layout: &Layout,
    out: &mut DrawList,
) {
    out.viewports.clear();
    out.clear = palette::CLEAR;
    match snap.filter(|s| !s.preparing) {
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

/// The views of the system serving `scenario`.
pub fn views_of(scenario: Scenario) -> &'static dyn SystemViews {
    crate::registry::entry(scenario).views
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
