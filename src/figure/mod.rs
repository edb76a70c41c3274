//! Figures for files — the command line's plots (PNG through the renderer offscreen, SVG
//! through the `svg` crate), the basins' CSV and raster, the vector export of the app's views —
//! and what every egui context needs to draw text (the fonts, a quiet input). Below the app:
//! the systems' commands and the app both use it; it uses only the renderer.

pub mod axes;
pub mod fates;
pub mod fonts;
pub mod plot;
pub mod svg;

/// Raw input of a `size_px` screen with no events.
pub fn quiet_input(size_px: [u32; 2], pixels_per_point: f32, time_s: f64) -> egui::RawInput {
    let size = egui::vec2(size_px[0] as f32, size_px[1] as f32) / pixels_per_point;
    let mut raw = egui::RawInput {
        screen_rect: Some(egui::Rect::from_min_size(egui::Pos2::ZERO, size)),
        time: Some(time_s),
        ..Default::default()
    };
    raw.viewports
        .entry(egui::ViewportId::ROOT)
        .or_default()
        .native_pixels_per_point = Some(pixels_per_point);
    raw
}
