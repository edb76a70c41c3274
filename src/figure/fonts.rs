//! The fonts of every egui context the app makes (window, offscreen frames, plots): DejaVu Sans
//! and DejaVu Sans Mono (shipped in `assets/fonts/`, from Debian's `fonts-dejavu-core`, licence
//! beside them) first, egui's defaults after them (for emoji). DejaVu has what egui's defaults
//! lack — the combining dot of q̇ and θ̇, ⊥ of x⊥, Γ±, subscripts — and it must be the primary
//! font: egui shapes a letter and its combining mark with one font (the letter's), and drops a
//! mark that font lacks, so a fallback font would never be asked for the dot. DejaVu Sans
//! places marks at the height of x-height letters: on q, r, y, φ they are right, on θ the dot
//! sinks into the letter (the labels write dθ for θ̇ until the marks are positioned).

use std::sync::Arc;

use egui::{FontData, FontDefinitions, FontFamily};

/// DejaVu Sans (Bitstream Vera licence, see `assets/fonts/LICENSE-DejaVu.txt`).
const DEJAVU_SANS: &[u8] = include_bytes!("../../assets/fonts/DejaVuSans.ttf");
/// DejaVu Sans Mono (same licence).
const DEJAVU_SANS_MONO: &[u8] = include_bytes!("../../assets/fonts/DejaVuSansMono.ttf");

/// DejaVu first, egui's fonts after it.
pub fn definitions() -> FontDefinitions {
    let mut fonts = FontDefinitions::default();
    for (name, data, family) in [
        ("dejavu-sans", DEJAVU_SANS, FontFamily::Proportional),
        ("dejavu-sans-mono", DEJAVU_SANS_MONO, FontFamily::Monospace),
    ] {
        fonts
            .font_data
            .insert(name.into(), Arc::new(FontData::from_static(data)));
        fonts
            .families
            .entry(family)
            .or_default()
            .insert(0, name.into());
    }
    fonts
}

/// Installs [`definitions`] in `ctx`.
pub fn install(ctx: &egui::Context) {
    ctx.set_fonts(definitions());
}
