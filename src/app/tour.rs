//! The lecture as a live tour: a sequence of steps, each a configured scene (system, slope,
//! perturbation, the bottom-right picture, which view is large, the 3-D section family, the
//! linearization window) with a caption and the step's key formula. The tour is data — TOML,
//! the built-in one embedded from `assets/tour/lecture.toml` — so a lecturer can reorder, cut
//! or add steps (`orbitscope tour --file my-tour.toml`); a bad file gets `file:line` errors.
//!
//! In the app, → / PageDown goes to the next step and ← / PageUp back (what presentation
//! clickers send); `orbitscope tour --export DIR` writes every step as a PNG with an index.

use std::path::{Path, PathBuf};
use std::sync::Arc;

use anyhow::{Context, Result, bail};
use serde::Deserialize;

use crate::app::ui::{UiAction, UiModel};
pub use crate::panel::tour::{StepSpec, Tour, TourState, TourStep};
use crate::render::scene::{OrbitCamera, SectionKind};
use crate::seam::Command;

/// The built-in tour through the lecture.
pub const LECTURE_TOUR: &str = include_str!("../../assets/tour/lecture.toml");

pub use crate::render::scene::VIEW_NAMES;

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct TourFile {
    step: Vec<toml::Spanned<StepSpec>>,
}

/// 1-based line of byte offset `at`.
fn line_of(text: &str, at: usize) -> usize {
    text[..at.min(text.len())].matches('\n').count() + 1
}

/// Reads a tour: `None` the built-in lecture tour, else the file.
pub fn load(file: Option<&Path>) -> Result<Tour> {
    match file {
        None => parse(LECTURE_TOUR, "lecture tour (built in)", None),
        Some(p) => {
            let text =
                crate::input::read_text(p, crate::input::MAX_TEXT_BYTES).context("tour file")?;
            parse(&text, &p.display().to_string(), p.parent())
        }
    }
}

/// Parses and checks a tour; `base` resolves relative scenario files. Errors name the file
/// and the line.
pub fn parse(text: &str, source: &str, base: Option<&Path>) -> Result<Tour> {
    let file: TourFile = toml::from_str(text).map_err(|e| {
        let line = e.span().map_or(0, |s| line_of(text, s.start));
        anyhow::anyhow!("{source}:{line}: {}", e.message())
    })?;
    if file.step.is_empty() {
        bail!("{source}: the tour has no [[step]]");
    }
    let mut steps = Vec::with_capacity(file.step.len());
    for (k, spanned) in file.step.into_iter().enumerate() {
        let at = format!("{source}:{}", line_of(text, spanned.span().start));
        let spec = spanned.into_inner();
        let step =
            check(spec, base).with_context(|| format!("{at}: step {} is not valid", k + 1))?;
        steps.push(TourStep { at, ..step });
    }
    Ok(Tour {
        source: source.to_string(),
        steps,
    })
}

fn check(spec: StepSpec, base: Option<&Path>) -> Result<TourStep> {
    let scenario_path = match base {
        Some(dir)
            if crate::registry::scenario(&spec.scenario).is_none()
                && Path::new(&spec.scenario).is_relative() =>
        {
            dir.join(&spec.scenario).display().to_string()
        }
        _ => spec.scenario.clone(),
    };
    let loaded = crate::scenario::load(&scenario_path)
        .with_context(|| format!("scenario {:?}", spec.scenario))?;
    let mut config = loaded.session_config(spec.playing);
    if let Some(p) = &spec.perturb {
        crate::registry::system(config.scenario)
            .set_perturbation(p, &mut config.systems)
            .map_err(|e| anyhow::anyhow!("perturb {p:?}: {e}"))?;
    }
    if let Some(v) = spec.speed {
        if !(v.is_finite() && (crate::seam::MIN_SPEED..=crate::seam::MAX_SPEED).contains(&v)) {
            bail!(
                "speed = {v} is outside {}..{}",
                crate::seam::MIN_SPEED,
                crate::seam::MAX_SPEED
            );
        }
        config.speed = v;
    }
    if !(spec.time_s.is_finite() && (0.0..=600.0).contains(&spec.time_s)) {
        bail!("time_s = {} is outside 0..600 s", spec.time_s);
    }
    let mut commands = Vec::new();
    if let Some(deg) = spec.slope_deg {
        if crate::registry::system_of(config.scenario) != crate::systems::compass::ID {
            bail!(
                "slope_deg is the compass's; {} has its own file",
                config.scenario.name()
            );
        }
        if !(deg.is_finite() && deg > 0.0 && deg < 45.0) {
            bail!("slope_deg = {deg} is outside (0, 45)");
        }
        commands.push(Command::SetSlope {
            slope_rad: deg.to_radians(),
        });
    }
    let views = crate::app::views::views_of(config.scenario);
    let picture = match &spec.picture {
        None => None,
        Some(name) => {
            let p = views.picture(name).with_context(|| {
                let have: Vec<&str> = views.pictures().iter().map(|p| p.name).collect();
                format!(
                    "picture {name:?}: {} has {}",
                    config.scenario.name(),
                    if have.is_empty() {
                        "no pictures".to_string()
                    } else {
                        format!("the pictures {}", have.join(", "))
                    }
                )
            })?;
            commands.extend(p.request.clone());
            Some(p.name)
        }
    };
    if spec.linearization {
        if crate::registry::system_of(config.scenario) != crate::systems::compass::ID {
            bail!("linearization = true is the compass's window");
        }
        commands.push(Command::ComputeLinearization);
    }
    let maximize = match &spec.maximize {
        None => None,
        Some(v) => Some(
            VIEW_NAMES
                .iter()
                .position(|n| n == v)
                .with_context(|| format!("maximize = {v:?}: one of {}", VIEW_NAMES.join(", ")))?,
        ),
    };
    let section_family = match spec.section_family.as_deref() {
        None | Some("orthogonal") => SectionKind::Orthogonal,
        Some("theta") => SectionKind::ThetaConst,
        Some(v) => bail!("section_family = {v:?}: orthogonal or theta"),
    };
    let camera = match spec.camera {
        None => OrbitCamera::default(),
        Some([yaw, pitch]) => {
            if !(yaw.is_finite() && pitch.is_finite() && pitch.abs() <= 85.0) {
                bail!("camera = [{yaw}, {pitch}]: [yaw, pitch] in degrees, |pitch| ≤ 85");
            }
            OrbitCamera {
                yaw_rad: yaw.to_radians() as f32,
                pitch_rad: pitch.to_radians() as f32,
                ..OrbitCamera::default()
            }
        }
    };
    let axes = match &spec.axes {
        None => None,
        Some(names) => {
            let mut scratch = UiModel::from_config(&config);
            let Some((labels, _)) = views.axes(&mut scratch, None) else {
                bail!("axes: {} has no 3-D view", config.scenario.name());
            };
            if names.len() != 3 {
                bail!("axes = {names:?}: three names of {}", labels.join(", "));
            }
            let mut a = [0usize; 3];
            for (slot, name) in a.iter_mut().zip(names) {
                *slot = labels.iter().position(|l| l == name).with_context(|| {
                    format!("axes: {name:?} is not one of {}", labels.join(", "))
                })?;
            }
            Some(a)
        }
    };
    Ok(TourStep {
        spec,
        at: String::new(),
        config,
        commands,
        picture,
        maximize,
        section_family,
        camera,
        axes,
    })
}

/// Sets the whole scene of `step` in `model` — the panels' values, the speed, the picture,
/// the large view, the layers, the camera, the 3-D axes, the linearization window — from the
/// step's fields and the defaults for those it omits (nothing carries over from the step
/// shown before), and returns what starts its session.
pub fn show(step: &TourStep, model: &mut UiModel) -> Vec<UiAction> {
    let fresh = UiModel::from_config(&step.config);
    model.scenario = fresh.scenario;
    model.values = fresh.values;
    model.speed = step.config.speed;
    model.scene = crate::render::scene::SceneOptions {
        picture: step.picture,
        camera: step.camera,
        ..fresh.scene
    };
    model.maximized = step.maximize;
    model.scene.layers.section_family = step.section_family;
    model.scene.layers.equal_scales = step.spec.equal_scales;
    model.scene.layers.z_surface = step.spec.z_surface;
    model.show_linearization = step.spec.linearization;
    let l = &mut model.scene.layers;
    (l.sections, l.moving_section, l.arrows) =
        (step.spec.sections, step.spec.sections, step.spec.sections);
    if let Some(a) = step.axes
        && let Some((_, slot)) = crate::app::views::views_of(step.config.scenario).axes(model, None)
    {
        *slot = a;
    }
    let mut actions = vec![UiAction::Load(Box::new(step.config.clone()))];
    actions.extend(step.commands.iter().cloned().map(UiAction::Command));
    actions
}

/// Starts `state` in `model`: shows its step and asks the session to prepare every other
/// configuration the tour uses (planned on their own threads while the first step is shown),
/// so that a step switch later is at once.
pub fn start(state: TourState, model: &mut UiModel) -> Vec<UiAction> {
    let step = state.step().clone();
    let mut configs: Vec<crate::seam::SessionConfig> = Vec::new();
    for s in &state.tour.steps {
        if !configs.contains(&s.config) {
            configs.push(s.config.clone());
        }
    }
    model.tour = Some(state);
    let mut actions = show(&step, model);
    actions.push(UiAction::Command(Command::Prepare(configs)));
    actions
}

/// Goes `by` steps on (or back) and shows that step; nothing past either end.
pub fn go(model: &mut UiModel, by: isize) -> Vec<UiAction> {
    let Some(t) = &mut model.tour else {
        return Vec::new();
    };
    let n = t.tour.steps.len() as isize;
    let next = (t.index as isize + by).clamp(0, n - 1) as usize;
    if next == t.index {
        return Vec::new();
    }
    t.index = next;
    let step = t.step().clone();
    show(&step, model)
}

/// The GIFs `tour --export` writes for the animated steps.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GifSpec {
    /// Simulated seconds from the step's `time_s`.
    pub seconds: f64,
    /// Frames per second.
    pub fps: u32,
    /// Size, px.
    pub size: [u32; 2],
}

/// What `tour --export` wrote.
pub struct Exported {
    /// The PNGs, one per step.
    pub images: Vec<PathBuf>,
    /// The GIFs of the animated steps.
    pub gifs: Vec<PathBuf>,
    /// The index (Markdown).
    pub index: PathBuf,
}

/// Renders every step of `tour` to `dir/step-NN.png` (at its `time_s`), with `gif` each
/// animated step (`playing`) also to `dir/step-NN.gif`, and writes `dir/index.md` with the
/// titles, captions, formulas and images.
pub fn export(
    tour: &Tour,
    dir: &Path,
    size: [u32; 2],
    gif: Option<GifSpec>,
    profile: Option<crate::render::RenderProfile>,
) -> Result<Exported> {
    // Built beside `dir` and moved into place at the end: a failed export leaves `dir` as it was.
    let out_dir = crate::output::OutDir::create(dir)?;
    let stage = out_dir.staging().to_path_buf();
    let mut app = crate::app::OffscreenApp::with_profile(size, profile)?;
    let mut images = Vec::with_capacity(tour.steps.len());
    let mut gifs = Vec::new();
    let mut index = format!("# {}\n\n", tour.source);
    for (k, step) in tour.steps.iter().enumerate() {
        // The step's session as the app shows it (playing or held as the step says).
        let snapshot = crate::app::frame::advance_to(
            &mut crate::shell::Session::new(step.config.clone()),
            &step.commands,
            step.spec.time_s,
        )
        .with_context(|| format!("{}: step {}", step.at, k + 1))?;
        let mut model = UiModel::from_config(&step.config);
        let _ = show(step, &mut model);
        model.tour = Some(TourState {
            tour: Arc::new(tour.clone()),
            index: k,
        });
        // Twice: egui sizes a window that appears in its first pass and fades it in over the
        // next ones (the caption, the linearization window).
        app.render(&mut model, &snapshot, step.spec.time_s)?;
        let (rgba, _) = app.render(&mut model, &snapshot, step.spec.time_s + 1.0)?;
        let name = format!("step-{:02}.png", k + 1);
        let path = dir.join(&name);
        crate::render::offscreen::write_png(&stage.join(&name), size, &rgba)?;
        index.push_str(&format!(
            "## {}. {}\n\n![{}]({name})\n\n",
            k + 1,
            step.spec.title,
            step.spec.title,
        ));
        // An animated step also as a GIF: the same session, commands and view, from its
        // time_s on.
        if let Some(g) = gif.filter(|_| step.spec.playing) {
            let name = format!("step-{:02}.gif", k + 1);
            let out = dir.join(&name);
            crate::app::record::record(&crate::app::record::RecordOptions {
                view: Some(Box::new(model.clone())),
                commands: step.commands.clone(),
                start_s: step.spec.time_s,
                render_profile: profile,
                ..crate::app::record::RecordOptions::new(
                    step.config.clone(),
                    g.seconds,
                    g.fps,
                    g.size,
                    stage.join(&name),
                )
            })
            .with_context(|| format!("{}: step {}'s GIF", step.at, k + 1))?;
            index.push_str(&format!("![{} (animated)]({name})\n\n", step.spec.title));
            gifs.push(out);
        }
        index.push_str(&format!(
            "{}\n\n`{}`\n\n",
            step.spec.caption, step.spec.formula
        ));
        images.push(path);
    }
    crate::output::write_bytes(&stage.join("index.md"), index.as_bytes())?;
    out_dir.commit()?;
    let index_path = dir.join("index.md");
    Ok(Exported {
        images,
        gifs,
        index: index_path,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_lecture_tour_parses() {
        let t = load(None).unwrap();
        assert!(t.steps.len() >= 15, "{} steps", t.steps.len());
        assert!(
            t.steps
                .iter()
                .all(|s| s.at.starts_with("lecture tour (built in):"))
        );
    }
}
