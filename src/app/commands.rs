//! The app's commands on the command line — `app`, `tour`, `screenshot`, `record` and
//! `soak` — their options (clap) and what each runs: the window, the tour and its export, the
//! offscreen captures and the long run. The binary's `main` takes them as one group of its
//! subcommands.

use std::path::PathBuf;

use anyhow::{Context, Result, bail};
use clap::Subcommand;

use crate::app::{AppOptions, CaptureOptions, FrameOptions, capture, run_app};
use crate::seam::SessionConfig;
use crate::systems::compass::cli::WalkerArgs;

/// The app's commands.
#[derive(Subcommand, Debug)]
pub enum AppCommand {
    /// Long run: walk many gait steps and render many offscreen frames of the live session;
    /// reports the drift from the fixed point, the frame-time distribution and the memory.
    /// (`scripts/soak.sh` runs it with the defaults; not part of the test command.)
    Soak {
        /// Gait steps to walk (passive walker at the lecture's slope, from x*(0+)).
        #[arg(long, default_value_t = 1_000_000, value_parser = crate::verbs::count(1, 100_000_000))]
        steps: usize,
        /// Offscreen frames of the app, each advancing the session by 1/60 s (1–1 000 000).
        #[arg(long, default_value_t = 10_000, value_parser = crate::verbs::count(1, 1_000_000))]
        frames: usize,
        /// Frame size, WIDTHxHEIGHT px.
        #[arg(long, default_value = "1280x720")]
        size: String,
        /// Every view on: the surface Z in 3-D, x⊥(t) bottom right, the linearization window
        /// and the tour's caption (the frame budget's worst case).
        #[arg(long)]
        all_views: bool,
        /// Draw every frame in full: the panels not taken from the renderer's region cache
        /// (to measure what the cache saves, in the same run).
        #[arg(long)]
        no_region_cache: bool,
        /// How frames are drawn: `standard` (egui-wgpu's renderer and egui's look, for a
        /// GPU) or `software` (the region cache and a flat look, for a CPU rasterizer);
        /// default: by the adapter (software on a CPU adapter such as llvmpipe).
        #[arg(long, value_enum)]
        render_profile: Option<crate::render::RenderProfile>,
    },
    /// Open the interactive app (what `orbitscope` with no subcommand does).
    App {
        #[command(flatten)]
        #[allow(missing_docs)] // the walker's options: clap documents them
        walker: WalkerArgs,
        /// Start paused.
        #[arg(long)]
        paused: bool,
        /// Exit after this many frames (smoke tests).
        #[arg(long)]
        exit_after_frames: Option<u64>,
        /// Screenshot file (written at exit with --exit-after-frames, else by the S key).
        #[arg(long)]
        screenshot_out: Option<PathBuf>,
        /// Rewrite this JSON file after every frame with what the window shows (title, status,
        /// widgets and their bounds, the snapshot drawn): for tests that drive the window.
        #[arg(long)]
        probe: Option<PathBuf>,
        /// Start in the lecture tour (or the tour of --tour-file).
        #[arg(long)]
        tour: bool,
        /// A tour file (TOML; `orbitscope tour --dump` writes the built-in one).
        #[arg(long)]
        tour_file: Option<PathBuf>,
        /// How frames are drawn: `standard` (egui-wgpu's renderer and egui's look, for a
        /// GPU) or `software` (the region cache and a flat look, for a CPU rasterizer);
        /// default: by the adapter (software on a CPU adapter such as llvmpipe).
        #[arg(long, value_enum)]
        render_profile: Option<crate::render::RenderProfile>,
    },
    /// The lecture as a live tour: its argument in order, each step a configured scene with a
    /// caption and its key formula; → / PageDown next, ← / PageUp back. With --export, every
    /// step as a PNG plus an index (Markdown), for slides.
    Tour {
        /// A tour file (TOML) instead of the built-in lecture tour.
        #[arg(long)]
        file: Option<PathBuf>,
        /// The step to start at (1-based).
        #[arg(long, default_value_t = 1)]
        step: usize,
        /// Write every step to DIR/step-NN.png and DIR/index.md instead of opening the app.
        #[arg(long)]
        export: Option<PathBuf>,
        /// Image size of --export, WIDTHxHEIGHT px.
        #[arg(long, default_value = "1280x720")]
        size: String,
        /// With --export: each animated step (playing, the default) also as DIR/step-NN.gif
        /// of this many simulated seconds from the step's time_s; 0: PNGs only.
        #[arg(long, default_value_t = 3.0)]
        gif_seconds: f64,
        /// Frames per second of the GIFs.
        #[arg(long, default_value_t = 12)]
        gif_fps: u32,
        /// Size of the GIFs, WIDTHxHEIGHT px.
        #[arg(long, default_value = "640x360")]
        gif_size: String,
        /// Print the built-in tour (a starting point for your own) and exit.
        #[arg(long)]
        dump: bool,
        /// How frames are drawn: `standard` (egui-wgpu's renderer and egui's look, for a
        /// GPU) or `software` (the region cache and a flat look, for a CPU rasterizer);
        /// default: by the adapter (software on a CPU adapter such as llvmpipe).
        #[arg(long, value_enum)]
        render_profile: Option<crate::render::RenderProfile>,
    },
    /// Render one frame of the app (scene, plots and panels) to a PNG file with no window.
    Screenshot {
        #[command(flatten)]
        #[allow(missing_docs)] // the walker's options: clap documents them
        walker: WalkerArgs,
        /// Simulated time of the frame, s (the system starts on its cycle at t = 0).
        #[arg(long, default_value_t = 1.0, allow_hyphen_values = true)]
        time_s: f64,
        /// Image size, WIDTHxHEIGHT px.
        #[arg(long, default_value = "1280x720")]
        size: String,
        /// Perturbation of the start, in the scenario's system's words: the walker
        /// q1=…,dq1=…,q2=…,dq2=… (added to x*(0+)); the devil stick `default` or
        /// r=…,theta=…,dr=…,dtheta=…,dphi=… (added to x*(0)); the toy one number δv, rad/s.
        #[arg(long, allow_hyphen_values = true)]
        perturb: Option<String>,
        /// Show the walker's bifurcation diagram (ψ = 0.5°..6°) in the bottom-right view
        /// (`--picture diagram`).
        #[arg(long, conflicts_with = "picture")]
        diagram: bool,
        /// The bottom-right view's picture, computed first: `basin` (every system with a
        /// basin), `diagram` (the walker's bifurcation diagram), `constraint` (the walker's
        /// q2 = φ(q1) with the cycle and the live motion), `transverse` (the walker's
        /// x⊥ = [I, y, ẏ] against t) or `forces` (the devil stick's forces along the cycle).
        #[arg(long, value_parser = ["basin", "diagram", "forces", "constraint", "transverse"])]
        picture: Option<String>,
        /// Output PNG file.
        #[arg(long)]
        out: PathBuf,
        /// Also write one 2-D view of the frame as SVG (vector: its data, axes, labels,
        /// legend and title), the view named by --svg-view.
        #[arg(long)]
        svg: Option<PathBuf>,
        /// The view --svg writes: phase, multipliers or bottom-right.
        #[arg(long, default_value = "bottom-right", requires = "svg")]
        svg_view: String,
        /// One view filling the frame, as a double click on it in the app: mechanism, phase,
        /// 3d, multipliers or bottom-right.
        #[arg(long)]
        maximize: Option<String>,
        /// How frames are drawn: `standard` (egui-wgpu's renderer and egui's look, for a
        /// GPU) or `software` (the region cache and a flat look, for a CPU rasterizer);
        /// default: by the adapter (software on a CPU adapter such as llvmpipe).
        #[arg(long, value_enum)]
        render_profile: Option<crate::render::RenderProfile>,
    },
    /// Record the app's frames over simulated time, offscreen and deterministic: an animated
    /// GIF, an MP4 (through ffmpeg) or a directory of numbered PNGs, for slides.
    Record {
        #[command(flatten)]
        #[allow(missing_docs)] // the walker's options: clap documents them
        walker: WalkerArgs,
        /// Simulated seconds recorded, from the start.
        #[arg(long, default_value_t = 5.0)]
        seconds: f64,
        /// Frames per second (1..=60).
        #[arg(long, default_value_t = 30)]
        fps: u32,
        /// Image size, WIDTHxHEIGHT px.
        #[arg(long, default_value = "1280x720")]
        size: String,
        /// Perturbation of the start, in the scenario's system's words (as `screenshot`).
        #[arg(long, allow_hyphen_values = true)]
        perturb: Option<String>,
        /// The bottom-right view's picture, computed first (as `screenshot --picture`).
        #[arg(long, value_parser = ["basin", "diagram", "forces", "constraint", "transverse"])]
        picture: Option<String>,
        /// FILE.gif, FILE.mp4 (needs ffmpeg) or DIR/ for frame_00000.png, ….
        #[arg(long)]
        out: PathBuf,
        /// How frames are drawn: `standard` (egui-wgpu's renderer and egui's look, for a
        /// GPU) or `software` (the region cache and a flat look, for a CPU rasterizer);
        /// default: by the adapter (software on a CPU adapter such as llvmpipe).
        #[arg(long, value_enum)]
        render_profile: Option<crate::render::RenderProfile>,
    },
}

/// The app with the compass biped at the lecture's slope (`orbitscope` with no command).
pub fn run_default() -> Result<()> {
    run_app(AppOptions {
        config: session_config(&WalkerArgs::default(), true)?,
        ..Default::default()
    })
}

/// Runs one of the app's commands.
pub fn run(command: AppCommand) -> Result<()> {
    match command {
        AppCommand::App {
            walker,
            paused,
            exit_after_frames,
            screenshot_out,
            probe,
            tour,
            tour_file,
            render_profile,
        } => {
            let tour = (tour || tour_file.is_some())
                .then(|| tour_at(tour_file.as_deref(), 1))
                .transpose()?;
            run_app(AppOptions {
                config: match &tour {
                    Some(t) => t.step().config.clone(),
                    None => session_config(&walker, !paused)?,
                },
                exit_after_frames,
                screenshot_out,
                probe,
                tour,
                render_profile,
            })
        }
        AppCommand::Tour {
            file,
            step,
            export,
            size,
            gif_seconds,
            gif_fps,
            gif_size,
            dump,
            render_profile,
        } => {
            if dump {
                crate::out!("{}", crate::app::tour::LECTURE_TOUR);
                return Ok(());
            }
            let t = tour_at(file.as_deref(), step)?;
            match export {
                Some(dir) => {
                    let size = parse_size(&size)?;
                    let n = t.tour.steps.len();
                    let gif = (gif_seconds != 0.0)
                        .then(|| -> anyhow::Result<_> {
                            Ok(crate::app::tour::GifSpec {
                                seconds: gif_seconds,
                                fps: gif_fps,
                                size: parse_size(&gif_size)?,
                            })
                        })
                        .transpose()?;
                    let out = crate::app::tour::export(&t.tour, &dir, size, gif, render_profile)?;
                    crate::outln!(
                        "wrote {n} steps of {} to {} ({}x{} px, {} animated as GIF) and {}",
                        t.tour.source,
                        dir.display(),
                        size[0],
                        size[1],
                        out.gifs.len(),
                        out.index.display()
                    );
                    Ok(())
                }
                None => run_app(AppOptions {
                    config: t.step().config.clone(),
                    tour: Some(t),
                    render_profile,
                    ..Default::default()
                }),
            }
        }
        AppCommand::Screenshot {
            walker,
            time_s,
            size,
            perturb,
            diagram,
            picture,
            out,
            svg,
            svg_view,
            maximize,
            render_profile,
        } => {
            let config = perturbed_config(&walker, perturb.as_deref())?;
            let report = capture(&CaptureOptions {
                frame: FrameOptions {
                    render_profile,
                    config,
                    time_s,
                    size: parse_size(&size)?,
                    picture: if diagram {
                        Some("diagram".to_string())
                    } else {
                        picture
                    },
                    maximize,
                },
                svg: svg.map(|p| (svg_view, p)),
                out: out.clone(),
            })?;
            crate::outln!(
                "wrote {} ({}x{} px, t = {:.3} s, {}; rendered in {:.0} ms on {})",
                out.display(),
                report.layout.full.w,
                report.layout.full.h,
                report.snapshot.t_s,
                report.snapshot.status.text,
                report.render_ms,
                report.adapter
            );
            Ok(())
        }
        AppCommand::Record {
            walker,
            seconds,
            fps,
            size,
            perturb,
            picture,
            out,
            render_profile,
        } => {
            let config = perturbed_config(&walker, perturb.as_deref())?;
            let size = parse_size(&size)?;
            let r = crate::app::record::record(&crate::app::record::RecordOptions {
                picture,
                render_profile,
                progress: std::io::IsTerminal::is_terminal(&std::io::stderr()),
                ..crate::app::record::RecordOptions::new(config, seconds, fps, size, out.clone())
            })?;
            crate::outln!(
                "wrote {} ({} frames of {}x{} px at {fps} fps, {:?}; {:.1} s on {}; {})",
                out.display(),
                r.frames,
                size[0],
                size[1],
                r.format,
                r.wall_s,
                r.adapter,
                r.status
            );
            Ok(())
        }
        AppCommand::Soak {
            steps,
            frames,
            size,
            all_views,
            no_region_cache,
            render_profile,
        } => crate::app::soak::soak(
            steps,
            frames,
            parse_size(&size)?,
            crate::app::soak::SoakViews {
                all_views,
                region_cache: !no_region_cache,
                render_profile,
            },
        ),
    }
}

fn parse_size(s: &str) -> Result<[u32; 2]> {
    let (w, h) = s
        .split_once(['x', 'X'])
        .with_context(|| format!("--size must look like 1280x720, got {s:?}"))?;
    let parse = |v: &str| -> Result<u32> {
        let n: u32 = v
            .trim()
            .parse()
            .with_context(|| format!("--size must look like 1280x720, got {s:?}"))?;
        if !crate::app::frame::SIZE_RANGE_PX.contains(&n) {
            bail!("--size sides must lie in 16..=8192 px, got {s:?}");
        }
        Ok(n)
    };
    Ok([parse(w)?, parse(h)?])
}

/// The tour of `file` (the built-in one without), at step `step` (1-based).
fn tour_at(file: Option<&std::path::Path>, step: usize) -> Result<crate::app::tour::TourState> {
    let tour = crate::app::tour::load(file)?;
    let n = tour.steps.len();
    if step == 0 || step > n {
        anyhow::bail!("--step {step}: the tour has steps 1 to {n}");
    }
    Ok(crate::app::tour::TourState {
        tour: std::sync::Arc::new(tour),
        index: step - 1,
    })
}

fn session_config(walker: &WalkerArgs, playing: bool) -> Result<SessionConfig> {
    Ok(walker
        .loaded(crate::scenario::load)?
        .session_config(playing))
}

/// The playing session of `walker` with the `--perturb` text applied, in the scenario's
/// system's words.
fn perturbed_config(walker: &WalkerArgs, perturb: Option<&str>) -> Result<SessionConfig> {
    let mut config = session_config(walker, true)?;
    if let Some(p) = perturb {
        crate::registry::system(config.scenario)
            .set_perturbation(p, &mut config.systems)
            .map_err(anyhow::Error::msg)?;
    }
    Ok(config)
}
