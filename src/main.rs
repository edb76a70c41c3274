//! The `orbitscope` command line: the interactive app (the default), the offscreen
//! `screenshot`, scenario files, the soak run, and each registered system's analyses under
//! the verbs of [`orbitscope::cli`] (`orbitscope analyze compass`, `basin devil-stick`, …).

use std::path::PathBuf;
use std::process::ExitCode;

use anyhow::{Context, Result, bail};
use clap::{CommandFactory, FromArgMatches, Parser, Subcommand};

use orbitscope::app::{AppOptions, CaptureOptions, capture, run_app};
use orbitscope::scenario;
use orbitscope::seam::SessionConfig;
use orbitscope::systems::compass::cli::WalkerArgs;

#[derive(Parser, Debug)]
#[command(
    name = "orbitscope",
    version,
    about = "Orbital stability of hybrid cycles",
    after_help = "Analyses: orbitscope VERB SYSTEM [OPTIONS], e.g. `orbitscope analyze compass`, `orbitscope basin devil-stick --grid 64 --png b.png`; `orbitscope VERB --help` lists the systems that answer VERB."
)]
struct Cli {
    #[command(subcommand)]
    command: Option<Command>,
}

#[derive(Subcommand, Debug)]
enum Command {
    /// Put the parts of a sharded `basin` or `sweep` (each run with `--shard K/N --partial
    /// FILE`) together: checks each part (version, digest, items) and that they are the N
    /// shards of one computation, then writes the outputs named here (CSV, PNG, SVG) and the
    /// text exactly as one run on one machine would.
    Merge {
        /// The partial files, in any order.
        #[arg(required = true)]
        parts: Vec<PathBuf>,
        /// Write the merged computation's PNG figure here.
        #[arg(long, value_name = "FILE")]
        png: Option<PathBuf>,
        /// Write the merged computation's CSV table here.
        #[arg(long, value_name = "FILE")]
        csv: Option<PathBuf>,
        /// Write the merged computation's SVG figure here.
        #[arg(long, value_name = "FILE")]
        svg: Option<PathBuf>,
    },
    /// The method × scenario table: which verb runs with `--scenario NAME` for every built-in
    /// scenario, and why the others do not.
    Methods,
    /// Scenario files: write a built-in one, or check a file.
    Scenario {
        #[command(subcommand)]
        action: ScenarioAction,
    },
    /// Long run: walk many gait steps and render many offscreen frames of the live session;
    /// reports the drift from the fixed point, the frame-time distribution and the memory.
    /// (`scripts/soak.sh` runs it with the defaults; not part of the test command.)
    Soak {
        /// Gait steps to walk (passive walker at the lecture's slope, from x*(0+)).
        #[arg(long, default_value_t = 1_000_000, value_parser = orbitscope::verbs::count(1, 100_000_000))]
        steps: usize,
        /// Offscreen frames of the app, each advancing the session by 1/60 s (1–1 000 000).
        #[arg(long, default_value_t = 10_000, value_parser = orbitscope::verbs::count(1, 1_000_000))]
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
        render_profile: Option<orbitscope::render::RenderProfile>,
    },
    /// Open the interactive app (what `orbitscope` with no subcommand does).
    App {
        #[command(flatten)]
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
        render_profile: Option<orbitscope::render::RenderProfile>,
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
        render_profile: Option<orbitscope::render::RenderProfile>,
    },
    /// Render one frame of the app (scene, plots and panels) to a PNG file with no window.
    Screenshot {
        #[command(flatten)]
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
        /// How frames are drawn: `standard` (egui-wgpu's renderer and egui's look, for a
        /// GPU) or `software` (the region cache and a flat look, for a CPU rasterizer);
        /// default: by the adapter (software on a CPU adapter such as llvmpipe).
        #[arg(long, value_enum)]
        render_profile: Option<orbitscope::render::RenderProfile>,
    },
    /// Record the app's frames over simulated time, offscreen and deterministic: an animated
    /// GIF, an MP4 (through ffmpeg) or a directory of numbered PNGs, for slides.
    Record {
        #[command(flatten)]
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
        render_profile: Option<orbitscope::render::RenderProfile>,
    },
}

#[derive(Subcommand, Debug)]
enum ScenarioAction {
    /// Print a built-in scenario as a starting point.
    Dump {
        /// Built-in name (every registered scenario).
        #[arg(value_parser = clap::builder::PossibleValuesParser::new(
            orbitscope::registry::builtins().map(|b| b.scenario.name()),
        ))]
        name: String,
        /// Write it to this file instead of standard output.
        #[arg(long)]
        out: Option<PathBuf>,
    },
    /// Validate a scenario file (or a built-in name) and print what it sets.
    Check {
        /// File or built-in name.
        file: String,
    },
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
        if !(16..=8192).contains(&n) {
            bail!("--size sides must lie in 16..=8192 px, got {s:?}");
        }
        Ok(n)
    };
    Ok([parse(w)?, parse(h)?])
}

/// The tour of `file` (the built-in one without), at step `step` (1-based).
fn tour_at(
    file: Option<&std::path::Path>,
    step: usize,
) -> Result<orbitscope::app::tour::TourState> {
    let tour = orbitscope::app::tour::load(file)?;
    let n = tour.steps.len();
    if step == 0 || step > n {
        anyhow::bail!("--step {step}: the tour has steps 1 to {n}");
    }
    Ok(orbitscope::app::tour::TourState {
        tour: std::sync::Arc::new(tour),
        index: step - 1,
    })
}

fn session_config(walker: &WalkerArgs, playing: bool) -> Result<SessionConfig> {
    Ok(walker
        .loaded(orbitscope::scenario::load)?
        .session_config(playing))
}

/// The playing session of `walker` with the `--perturb` text applied, in the scenario's
/// system's words.
fn perturbed_config(walker: &WalkerArgs, perturb: Option<&str>) -> Result<SessionConfig> {
    let mut config = session_config(walker, true)?;
    if let Some(p) = perturb {
        orbitscope::registry::system(config.scenario)
            .set_perturbation(p, &mut config.systems)
            .map_err(anyhow::Error::msg)?;
    }
    Ok(config)
}

fn run() -> Result<()> {
    run_args(std::env::args_os().collect())
}

/// `orbitscope merge PARTS… [--png F] [--csv F] [--svg F]`: the parts verified and merged,
/// the computation they identify run again on the merged items, with merge's own outputs.
fn merge(parts: &[PathBuf], outputs: [(&str, Option<PathBuf>); 3]) -> Result<()> {
    let identify =
        |command: &[String]| orbitscope::cli::parse_computation(command).map(|c| c.options);
    let command = orbitscope::shard::merge(parts, identify)?;
    let computation = orbitscope::cli::parse_computation(&command).map_err(anyhow::Error::msg)?;
    let mut args: Vec<std::ffi::OsString> = vec!["orbitscope".into()];
    args.extend(computation.args.iter().map(std::ffi::OsString::from));
    for (name, path) in outputs {
        let Some(path) = path else { continue };
        if !computation.outputs.contains(&name) {
            bail!(
                "`{}` writes no --{name} (it writes: {})",
                computation.name,
                computation
                    .outputs
                    .iter()
                    .map(|o| format!("--{o}"))
                    .collect::<Vec<_>>()
                    .join(", ")
            );
        }
        args.push(format!("--{name}").into());
        args.push(path.into_os_string());
    }
    run_args(args)?;
    if orbitscope::shard::merged_pending() {
        bail!(
            "`orbitscope {}` took none of the merged items: it is not a command that shards",
            command.join(" ")
        );
    }
    Ok(())
}

fn run_args(args: Vec<std::ffi::OsString>) -> Result<()> {
    let args = orbitscope::cli::route_by_scenario(args).map_err(anyhow::Error::msg)?;
    let matches = orbitscope::cli::with_verbs(Cli::command()).get_matches_from(args);
    if let Some((name, args)) = matches.subcommand()
        && let Some(done) = orbitscope::cli::run_verb(name, args)
    {
        return done;
    }
    let cli = Cli::from_arg_matches(&matches)?;
    match cli.command {
        None => run_app(AppOptions {
            config: session_config(&WalkerArgs::default(), true)?,
            ..Default::default()
        }),
        Some(Command::App {
            walker,
            paused,
            exit_after_frames,
            screenshot_out,
            probe,
            tour,
            tour_file,
            render_profile,
        }) => {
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
        Some(Command::Tour {
            file,
            step,
            export,
            size,
            gif_seconds,
            gif_fps,
            gif_size,
            dump,
            render_profile,
        }) => {
            if dump {
                orbitscope::out!("{}", orbitscope::app::tour::LECTURE_TOUR);
                return Ok(());
            }
            let t = tour_at(file.as_deref(), step)?;
            match export {
                Some(dir) => {
                    let size = parse_size(&size)?;
                    let n = t.tour.steps.len();
                    let gif = (gif_seconds != 0.0)
                        .then(|| -> anyhow::Result<_> {
                            Ok(orbitscope::app::tour::GifSpec {
                                seconds: gif_seconds,
                                fps: gif_fps,
                                size: parse_size(&gif_size)?,
                            })
                        })
                        .transpose()?;
                    let out =
                        orbitscope::app::tour::export(&t.tour, &dir, size, gif, render_profile)?;
                    orbitscope::outln!(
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
        Some(Command::Screenshot {
            walker,
            time_s,
            size,
            perturb,
            diagram,
            picture,
            out,
            svg,
            svg_view,
            render_profile,
        }) => {
            let config = perturbed_config(&walker, perturb.as_deref())?;
            let report = capture(&CaptureOptions {
                svg: svg.map(|p| (svg_view, p)),
                render_profile,
                config,
                time_s,
                size: parse_size(&size)?,
                out: out.clone(),
                picture: if diagram {
                    Some("diagram".to_string())
                } else {
                    picture
                },
            })?;
            orbitscope::outln!(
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
        Some(Command::Record {
            walker,
            seconds,
            fps,
            size,
            perturb,
            picture,
            out,
            render_profile,
        }) => {
            let config = perturbed_config(&walker, perturb.as_deref())?;
            let size = parse_size(&size)?;
            let r = orbitscope::app::record::record(&orbitscope::app::record::RecordOptions {
                picture,
                render_profile,
                progress: std::io::IsTerminal::is_terminal(&std::io::stderr()),
                ..orbitscope::app::record::RecordOptions::new(
                    config,
                    seconds,
                    fps,
                    size,
                    out.clone(),
                )
            })?;
            orbitscope::outln!(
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
        Some(Command::Soak {
            steps,
            frames,
            size,
            all_views,
            no_region_cache,
            render_profile,
        }) => orbitscope::app::soak::soak(
            steps,
            frames,
            parse_size(&size)?,
            orbitscope::app::soak::SoakViews {
                all_views,
                region_cache: !no_region_cache,
                render_profile,
            },
        ),
        Some(Command::Methods) => {
            orbitscope::out!("{}", orbitscope::cli::methods_text());
            Ok(())
        }
        Some(Command::Merge {
            parts,
            png,
            csv,
            svg,
        }) => merge(&parts, [("png", png), ("csv", csv), ("svg", svg)]),
        Some(Command::Scenario {
            action: ScenarioAction::Dump { name, out },
        }) => {
            let text = scenario::builtin_text(&name).with_context(|| {
                format!(
                    "unknown built-in scenario {name:?} (built-in: {})",
                    scenario::builtin_names()
                )
            })?;
            match out {
                Some(path) => orbitscope::output::write_bytes(&path, text.as_bytes())?,
                None => orbitscope::out!("{text}"),
            }
            Ok(())
        }
        Some(Command::Scenario {
            action: ScenarioAction::Check { file },
        }) => {
            let sc = scenario::load(&file)?;
            orbitscope::outln!(
                "{}: valid {} scenario — {}",
                sc.source,
                sc.kind.name(),
                sc.description
            );
            for line in orbitscope::registry::system(sc.kind).describe(sc.kind, &sc.systems) {
                orbitscope::outln!("  {line}");
            }
            Ok(())
        }
    }
}

/// Mesa's device-select Vulkan layer asks the Wayland compositor for the default GPU; with no
/// XDG_RUNTIME_DIR there is no compositor to ask, and libwayland prints "error: XDG_RUNTIME_DIR
/// is invalid or not set in the environment." twice on every successful render. The layer is
/// then of no use (wgpu picks the adapter itself), so it is switched off for this process.
fn quiet_vulkan_device_select() {
    let runtime_dir_ok =
        std::env::var_os("XDG_RUNTIME_DIR").is_some_and(|d| std::path::Path::new(&d).is_dir());
    if !runtime_dir_ok && std::env::var_os("NODEVICE_SELECT").is_none() {
        // SAFETY: called first thing in main, before any other thread exists.
        unsafe { std::env::set_var("NODEVICE_SELECT", "1") };
    }
}

/// A closed standard output (`orbitscope analyze compass | head`) is an error of the write
/// (`EPIPE`, see [`orbitscope::output::StdoutError`]), not a signal that kills the process in
/// the middle of writing an output file: SIGPIPE is ignored, as the Rust runtime does by
/// default (set again here in case the parent left it at its default).
fn ignore_sigpipe() {
    #[cfg(unix)]
    // SAFETY: called first thing in main, before any other thread exists; SIG_IGN is a valid
    // disposition for SIGPIPE.
    unsafe {
        libc::signal(libc::SIGPIPE, libc::SIG_IGN);
    }
}

/// SIGINT, SIGTERM and SIGHUP remove the outputs not yet committed (their targets keep what
/// they held) and end the process as the signal would (status 130).
fn clean_exit_on_signals() {
    let _ = ctrlc::set_handler(|| {
        orbitscope::output::remove_pending();
        std::process::exit(130);
    });
}

fn main() -> ExitCode {
    ignore_sigpipe();
    quiet_vulkan_device_select();
    clean_exit_on_signals();
    let result = run().and_then(|()| Ok(orbitscope::output::flush_stdout()?));
    match result {
        Ok(()) => ExitCode::SUCCESS,
        // `orbitscope … | head`: the reader has what it wanted; end quietly, with the status
        // of a process ended by SIGPIPE (128 + 13) so that a pipeline can tell.
        Err(e)
            if e.chain().any(|c| {
                matches!(
                    c.downcast_ref::<orbitscope::output::StdoutError>(),
                    Some(orbitscope::output::StdoutError::Closed)
                )
            }) =>
        {
            ExitCode::from(141)
        }
        Err(e) => {
            eprintln!("error: {}", error_text(&e));
            ExitCode::FAILURE
        }
    }
}

/// The error and its causes in one line, each cause once: many library errors already print
/// their source in their own message (`in step 1: fall …`), and `{:#}` would repeat it.
fn error_text(e: &anyhow::Error) -> String {
    let mut text = String::new();
    for cause in e.chain() {
        let part = cause.to_string();
        if !text.contains(&part) {
            if !text.is_empty() {
                text.push_str(": ");
            }
            text.push_str(&part);
        }
    }
    text
}
