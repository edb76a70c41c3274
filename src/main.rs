//! The `orbitscope` command line: the interactive app (the default), the offscreen
//! `screenshot`, and the headless analyses of hybrid cycles.

use std::path::PathBuf;
use std::process::ExitCode;

use anyhow::{Context, Result, bail};
use clap::{Args, Parser, Subcommand, ValueEnum};

use orbitscope::app::{AppOptions, CaptureOptions, capture, run_app};
use orbitscope::live::{Scenario, SessionConfig};
use orbitscope::scenario::{self, LoadedScenario, ScenarioKind};
use orbitscope::systems::compass::basin::BasinOptions;
use orbitscope::systems::compass::gait::{GaitOptions, find_gait_cold};
use orbitscope::systems::compass::model::{CompassBiped, CompassParams};

#[derive(Parser, Debug)]
#[command(
    name = "orbitscope",
    version,
    about = "Orbital stability of hybrid cycles"
)]
struct Cli {
    #[command(subcommand)]
    command: Option<Command>,
}

#[derive(Subcommand, Debug)]
enum Command {
    /// Find the periodic cycle of a system and analyse its stability.
    Analyze {
        /// Which system.
        system: System,
        #[command(flatten)]
        walker: WalkerArgs,
        /// Print one JSON object instead of a table.
        #[arg(long)]
        json: bool,
        /// Add the virtual holonomic constraint, the hybrid transverse linearization (A0, L,
        /// Φ⊥(Te), the comparison with the lecture's A0) and the moving Poincaré sections.
        #[arg(long)]
        transverse: bool,
    },
    /// Walk from the gait (or a perturbed start) and report every step.
    Simulate {
        /// Which system.
        system: System,
        #[command(flatten)]
        walker: WalkerArgs,
        /// Number of steps (the compass).
        #[arg(long)]
        steps: Option<usize>,
        /// Number of revolutions (the devil stick).
        #[arg(long)]
        periods: Option<usize>,
        /// Perturbation added to the start: compass x*(0+), e.g. `q1=0.01,dq2=-0.05` (rad,
        /// rad/s); devil stick x*(0) on φ = 0, `default` or e.g. `r=0.005,dphi=0.3` (names r,
        /// theta, dr, dtheta, dphi in m, rad, m/s, rad/s).
        #[arg(long)]
        perturb: Option<String>,
        /// Write the per-step table as CSV.
        #[arg(long)]
        csv: Option<PathBuf>,
        /// Hip-torque controller (the actuated compass): `on` = hybrid transverse LQR on the
        /// period-1 gait, `off` = the same walker with u = 0. Without this option: the passive
        /// walker's step table.
        #[arg(long, value_parser = ["on", "off"])]
        controller: Option<String>,
        /// LQR state weights diag(Q) on x⊥ (also used at the jump): compass [I, y, dy]
        /// (default 1,10,1), devil stick [I, y1, y2, dy1, dy2] (default: the scenario's).
        #[arg(long)]
        q: Option<String>,
        /// LQR input weight(s) R: compass one number on the hip torque (default 0.1), devil
        /// stick two numbers on v (default: the scenario's).
        #[arg(long)]
        r: Option<String>,
    },
    /// Follow the gait over a slope range: branches with multipliers, located bifurcations
    /// (period doubling, fold, complex pair turning real), the period-doubling cascade and the
    /// brute-force bifurcation diagram.
    Sweep {
        /// Which system.
        system: System,
        /// Slopes, degrees: FROM:TO:N (N ≥ 2 points, FROM < TO).
        #[arg(long, allow_hyphen_values = true)]
        slope_deg: String,
        #[command(flatten)]
        body: BodyArgs,
        /// Follow the cascade up to this period.
        #[arg(long, default_value_t = 8)]
        max_period: usize,
        /// Transient steps of the brute-force walks.
        #[arg(long, default_value_t = 150)]
        transient: usize,
        /// Steps recorded after the transient.
        #[arg(long, default_value_t = 24)]
        keep: usize,
        /// Write the branch points and the brute-force diagram as CSV.
        #[arg(long)]
        csv: Option<PathBuf>,
        /// Plot the bifurcation diagram as PNG.
        #[arg(long)]
        png: Option<PathBuf>,
        /// Print one JSON object instead of a table.
        #[arg(long)]
        json: bool,
    },
    /// Classify starting points on a 2-D slice of a section through the cycle: converge (in
    /// how many steps or revolutions), another periodic attractor, fall or drop (when). The
    /// compass: Γ+ through the gait, δq̇1 and δq̇2 offsets. The devil stick: φ = 0 through the
    /// planned cycle under its controller, offsets of two of (r, theta, dr, dtheta, dphi)
    /// (`--x dphi:1.5 --y theta:0.3`): which kicks does the LQR catch?
    Basin {
        /// Which system.
        system: System,
        #[command(flatten)]
        walker: WalkerArgs,
        /// Cells per side.
        #[arg(long, default_value_t = 256)]
        grid: usize,
        /// Steps walked (revolutions, for the devil stick) per point.
        #[arg(long, default_value_t = 50)]
        max_steps: usize,
        /// Devil stick: the x axis, COORD:HALF_RANGE with COORD one of r, theta, dr, dtheta,
        /// dphi (m, rad, m/s, rad/s, rad/s).
        #[arg(long, default_value = "dphi:1.5")]
        x: String,
        /// Devil stick: the y axis, as --x.
        #[arg(long, default_value = "theta:0.3")]
        y: String,
        /// Half-range of the δq̇1 offsets, rad/s.
        #[arg(long, default_value_t = 0.4, allow_hyphen_values = true)]
        range_dq1: f64,
        /// Half-range of the δq̇2 offsets, rad/s.
        #[arg(long, default_value_t = 1.5, allow_hyphen_values = true)]
        range_dq2: f64,
        /// Plot the basin as PNG.
        #[arg(long)]
        png: Option<PathBuf>,
        /// Write the grid as CSV (dq1, dq2, fate, steps).
        #[arg(long)]
        csv: Option<PathBuf>,
    },
    /// Plan a hybrid cycle of the actuated compass (hip torque) on a parametric virtual
    /// holonomic constraint q2 = φ(q1, P): solve for P and the boundary values, report the
    /// torque, and check the cycle by simulating the closed loop.
    Plan {
        /// Which system.
        system: System,
        #[command(flatten)]
        walker: WalkerArgs,
        /// Basis and degree of φ: bezier:K or cheb:K.
        #[arg(long, default_value = "bezier:6")]
        vhc: String,
        /// Impacts per cycle: 1 (a symmetric gait) or 2 (a limping gait, the second step
        /// 0.02 rad longer).
        #[arg(long, default_value_t = 1)]
        jumps: usize,
        /// Design step angle θ+ (stance-leg angle just after the impact), rad.
        #[arg(long, default_value_t = 0.2, allow_hyphen_values = true)]
        step_rad: f64,
        /// Hunt for a passive gait instead: homotopy from the planned actuated cycle to zero hip
        /// torque, then raise the degree (uses a Chebyshev φ; --vhc cheb:K sets the final degree,
        /// default 40).
        #[arg(long)]
        hunt: bool,
        /// Print one JSON object instead of a table.
        #[arg(long)]
        json: bool,
    },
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
        #[arg(long, default_value_t = 1_000_000)]
        steps: usize,
        /// Offscreen 1280×720 frames of the app, each advancing the session by 1/60 s.
        #[arg(long, default_value_t = 10_000)]
        frames: usize,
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
    },
    /// Render one frame of the app (scene, plots and panels) to a PNG file with no window.
    Screenshot {
        #[command(flatten)]
        walker: WalkerArgs,
        /// Simulated time of the frame, s (the walker starts on the gait at t = 0).
        #[arg(long, default_value_t = 1.0, allow_hyphen_values = true)]
        time_s: f64,
        /// Image size, WIDTHxHEIGHT px.
        #[arg(long, default_value = "1280x720")]
        size: String,
        /// Perturbation of the start: walker q1=…,dq1=…,q2=…,dq2=… (added to x*(0+)); devil
        /// stick `default` or r=…,theta=…,dr=…,dtheta=…,dphi=… (added to x*(0)).
        #[arg(long, allow_hyphen_values = true)]
        perturb: Option<String>,
        /// Show the walker's bifurcation diagram (ψ = 0.5°..6°) in the bottom-right view.
        #[arg(long)]
        diagram: bool,
        /// Output PNG file.
        #[arg(long)]
        out: PathBuf,
    },
}

#[derive(Subcommand, Debug)]
enum ScenarioAction {
    /// Print a built-in scenario (compass, compass-lqr, toy, devil-stick) as a starting point.
    Dump {
        /// Built-in name: compass, compass-lqr, toy or devil-stick.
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

#[derive(ValueEnum, Clone, Copy, Debug)]
enum System {
    /// The passive compass biped.
    Compass,
    /// The lecture's toy system θ̈ + θ = 0 on θ > 0, θ̇⁺ = θ̇⁻ sin θ̇⁻ at θ = 0.
    Toy,
    /// The devil stick's propeller motion (planned, held by the hybrid transverse LQR).
    DevilStick,
}

#[derive(Args, Debug, Clone, Default)]
struct WalkerArgs {
    /// Scenario: a built-in name (compass, compass-lqr, toy, devil-stick) or a TOML file; the options
    /// below override its values. `orbitscope scenario dump NAME` writes a starting point.
    #[arg(long)]
    scenario: Option<String>,
    /// Slope ψ in degrees (default: the lecture's 0.05 rad).
    #[arg(long, conflicts_with = "slope_rad", allow_hyphen_values = true)]
    slope_deg: Option<f64>,
    /// Slope ψ in radians.
    #[arg(long, allow_hyphen_values = true)]
    slope_rad: Option<f64>,
    #[command(flatten)]
    body: BodyArgs,
}

/// The walker's masses and lengths (everything but the slope).
#[derive(Args, Debug, Clone, Default)]
struct BodyArgs {
    /// Leg mass m, kg.
    #[arg(long, allow_hyphen_values = true)]
    leg_mass_kg: Option<f64>,
    /// Hip mass m_H, kg.
    #[arg(long, allow_hyphen_values = true)]
    hip_mass_kg: Option<f64>,
    /// Foot → leg centre of mass distance a, m.
    #[arg(long, allow_hyphen_values = true)]
    a_m: Option<f64>,
    /// Leg centre of mass → hip distance b, m.
    #[arg(long, allow_hyphen_values = true)]
    b_m: Option<f64>,
    /// Gravity g, m/s².
    #[arg(long, allow_hyphen_values = true)]
    gravity_m_s2: Option<f64>,
}

impl BodyArgs {
    fn apply(&self, p: &mut CompassParams) {
        let set = |dst: &mut f64, v: Option<f64>| {
            if let Some(v) = v {
                *dst = v;
            }
        };
        set(&mut p.leg_mass_kg, self.leg_mass_kg);
        set(&mut p.hip_mass_kg, self.hip_mass_kg);
        set(&mut p.a_m, self.a_m);
        set(&mut p.b_m, self.b_m);
        set(&mut p.gravity_m_s2, self.gravity_m_s2);
    }
}

impl WalkerArgs {
    /// The scenario (built-in "compass" by default) with the command-line overrides applied.
    fn loaded(&self) -> Result<LoadedScenario> {
        let mut sc = scenario::load(self.scenario.as_deref().unwrap_or("compass"))?;
        let p = &mut sc.params;
        if let Some(d) = self.slope_deg {
            p.slope_rad = d.to_radians();
        }
        if let Some(r) = self.slope_rad {
            p.slope_rad = r;
        }
        self.body.apply(p);
        p.validate().context("invalid walker parameters")?;
        Ok(sc)
    }

    fn params(&self) -> Result<CompassParams> {
        let sc = self.loaded()?;
        if sc.kind == ScenarioKind::Toy {
            bail!(
                "scenario {} is the toy system, which has no walker (try `orbitscope analyze toy`)",
                sc.source
            );
        }
        Ok(sc.params)
    }
}

fn session_config(walker: &WalkerArgs, playing: bool) -> Result<SessionConfig> {
    Ok(walker.loaded()?.session_config(playing))
}

fn run(cli: Cli) -> Result<()> {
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
        }) => run_app(AppOptions {
            config: session_config(&walker, !paused)?,
            exit_after_frames,
            screenshot_out,
            probe,
        }),
        Some(Command::Screenshot {
            walker,
            time_s,
            size,
            perturb,
            diagram,
            out,
        }) => {
            let mut config = session_config(&walker, true)?;
            if let Some(p) = perturb.as_deref() {
                if config.scenario == orbitscope::live::Scenario::DevilStick {
                    let d = orbitscope::systems::devil_stick::cli::perturbation(Some(p))?;
                    config.systems.devil_stick.perturbation =
                        [d.r_m, d.theta_rad, d.dr_m_s, d.dtheta_rad_s, d.dphi_rad_s];
                } else if config.scenario == orbitscope::live::Scenario::Toy {
                    let d: f64 = p.trim().parse().with_context(|| {
                        format!("--perturb for the toy is one number δv in rad/s, got {p:?}")
                    })?;
                    if !(d.is_finite() && d.abs() <= 1.0) {
                        bail!("--perturb for the toy must be in [−1, 1] rad/s, got {d}");
                    }
                    config.systems.toy.perturbation_rad_s = d;
                } else {
                    config.systems.compass.perturbation =
                        orbitscope::systems::compass::cli::parse_perturbation(p)?.into();
                }
            }
            let report = capture(&CaptureOptions {
                config,
                time_s,
                size: parse_size(&size)?,
                out: out.clone(),
                diagram,
            })?;
            println!(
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
        Some(Command::Analyze {
            system: System::Compass,
            walker,
            json,
            transverse,
        }) => orbitscope::systems::compass::cli::analyze(walker.params()?, json, transverse),
        Some(Command::Analyze {
            system: System::Toy,
            json,
            ..
        }) => orbitscope::systems::toy::cli::analyze(json),
        Some(Command::Analyze {
            system: System::DevilStick,
            walker,
            json,
            ..
        }) => orbitscope::systems::devil_stick::cli::analyze(walker.scenario.as_deref(), json),
        Some(Command::Simulate {
            system: System::Compass,
            walker,
            steps,
            periods,
            perturb,
            csv,
            controller,
            q,
            r,
        }) => {
            if periods.is_some() {
                bail!("--periods is for the devil stick; the compass takes --steps N");
            }
            let steps = steps.context("simulate compass needs --steps N")?;
            match controller {
                Some(mode) => {
                    let r = match r {
                        None => 0.1,
                        Some(r) => r.trim().parse::<f64>().map_err(|_| {
                            anyhow::anyhow!("--r must be a positive number, got {r:?}")
                        })?,
                    };
                    orbitscope::systems::compass::cli::simulate_controlled(
                        walker.params()?,
                        steps,
                        perturb.as_deref(),
                        csv.as_ref(),
                        mode == "on",
                        q.as_deref().unwrap_or("1,10,1"),
                        r,
                    )
                }
                None => orbitscope::systems::compass::cli::simulate(
                    walker.params()?,
                    steps,
                    perturb.as_deref(),
                    csv.as_ref(),
                ),
            }
        }
        Some(Command::Simulate {
            system: System::DevilStick,
            walker,
            steps,
            periods,
            perturb,
            csv,
            controller,
            q,
            r,
        }) => {
            if steps.is_some() {
                bail!("--steps is for the compass; the devil stick takes --periods N");
            }
            orbitscope::systems::devil_stick::cli::simulate(
                &orbitscope::systems::devil_stick::cli::SimulateArgs {
                    scenario: walker.scenario,
                    periods: periods.context("simulate devil-stick needs --periods N")?,
                    perturb,
                    controller,
                    csv,
                    q,
                    r,
                },
            )
        }
        Some(Command::Simulate {
            system: System::Toy,
            ..
        }) => bail!(
            "simulate supports the compass biped and the devil stick; try `orbitscope analyze toy`"
        ),
        Some(Command::Sweep {
            system: System::Compass,
            slope_deg,
            body,
            max_period,
            transient,
            keep,
            csv,
            png,
            json,
        }) => orbitscope::systems::compass::cli::sweep(
            &slope_deg,
            {
                let mut params = CompassParams::default();
                body.apply(&mut params);
                params
            },
            max_period,
            transient,
            keep,
            csv.as_ref(),
            png.as_ref(),
            json,
        ),
        Some(Command::Sweep {
            system: System::Toy | System::DevilStick,
            ..
        }) => bail!("sweep supports the compass biped only"),
        Some(Command::Basin {
            system: System::Compass,
            walker,
            grid,
            max_steps,
            range_dq1,
            range_dq2,
            png,
            csv,
            ..
        }) => orbitscope::systems::compass::cli::basin(
            walker.params()?,
            BasinOptions {
                grid,
                max_steps,
                range_dq1,
                range_dq2,
                ..BasinOptions::default()
            },
            png.as_deref(),
            csv.as_deref(),
        ),
        Some(Command::Basin {
            system: System::DevilStick,
            walker,
            grid,
            max_steps,
            x,
            y,
            png,
            csv,
            ..
        }) => orbitscope::systems::devil_stick::cli::basin(
            &orbitscope::systems::devil_stick::cli::BasinArgs {
                scenario: walker.scenario.as_deref(),
                grid,
                revolutions: max_steps,
                x: &x,
                y: &y,
                png: png.as_deref(),
                csv: csv.as_deref(),
            },
        ),
        Some(Command::Basin {
            system: System::Toy,
            ..
        }) => bail!(
            "basin supports the compass biped and the devil stick; the toy's cycles are semi-stable (see `orbitscope analyze toy`)"
        ),
        Some(Command::Plan {
            system: System::Compass,
            walker,
            vhc,
            jumps,
            step_rad,
            hunt,
            json,
        }) => orbitscope::systems::compass::cli::plan(
            walker.params()?,
            &vhc,
            jumps,
            step_rad,
            hunt,
            json,
        ),
        Some(Command::Plan {
            system: System::Toy,
            ..
        }) => bail!("for the toy system use `orbitscope analyze toy`"),
        Some(Command::Plan {
            system: System::DevilStick,
            ..
        }) => bail!(
            "the devil stick's propeller cycle is planned by `orbitscope analyze devil-stick`"
        ),
        Some(Command::Soak { steps, frames }) => soak(steps, frames),
        Some(Command::Scenario {
            action: ScenarioAction::Dump { name, out },
        }) => {
            let text = scenario::builtin_text(&name).with_context(|| {
                format!(
                    "unknown built-in scenario {name:?} (built-in: {})",
                    scenario::BUILTIN.map(|b| b.0).join(", ")
                )
            })?;
            match out {
                Some(path) => std::fs::write(&path, text)
                    .with_context(|| format!("cannot write {}", path.display()))?,
                None => print!("{text}"),
            }
            Ok(())
        }
        Some(Command::Scenario {
            action: ScenarioAction::Check { file },
        }) => {
            let sc = scenario::load(&file)?;
            let p = sc.params;
            println!(
                "{}: valid {:?} scenario — {}",
                sc.source, sc.kind, sc.description
            );
            if sc.kind != ScenarioKind::Toy {
                println!(
                    "  walker: m = {} kg, mH = {} kg, a = {} m, b = {} m, g = {} m/s², ψ = {} rad ({:.4}°)",
                    p.leg_mass_kg,
                    p.hip_mass_kg,
                    p.a_m,
                    p.b_m,
                    p.gravity_m_s2,
                    p.slope_rad,
                    p.slope_rad.to_degrees()
                );
            }
            if sc.kind == ScenarioKind::ActuatedCompass {
                let w = sc.controller.weights;
                println!(
                    "  controller: {}, Q = diag({:?}), R = {}, |u| ≤ {} N·m",
                    if sc.controller.enabled { "on" } else { "off" },
                    w.q,
                    w.r,
                    w.max_torque_nm
                );
            }
            Ok(())
        }
    }
}

/// Resident and peak resident memory, kB (Linux /proc; zeros elsewhere).
fn memory_kb() -> (u64, u64) {
    let text = std::fs::read_to_string("/proc/self/status").unwrap_or_default();
    let field = |name: &str| {
        text.lines()
            .find(|l| l.starts_with(name))
            .and_then(|l| l.split_whitespace().nth(1))
            .and_then(|v| v.parse().ok())
            .unwrap_or(0)
    };
    (field("VmRSS:"), field("VmHWM:"))
}

fn soak(steps: usize, frames: usize) -> Result<()> {
    use orbitscope::live::Session;
    use orbitscope::systems::compass::gait::{section_coords, walk_step};
    let params = CompassParams::default();
    let model = CompassBiped::new(params)?;
    let gait = find_gait_cold(&params, &GaitOptions::default())?;
    let opts = GaitOptions {
        sim: orbitscope::dynamics::SimOptions::with_tol(1e-10),
        ..GaitOptions::default()
    };
    let z_star = section_coords(&gait.fixed_point);
    let (rss0, _) = memory_kb();
    let started = std::time::Instant::now();
    let mut x = gait.fixed_point;
    let mut max_drift: f64 = 0.0;
    let mut rss_mid = 0;
    for k in 0..steps {
        let s = walk_step(&model, &x, &opts, k)
            .with_context(|| format!("soak walk, step {}", k + 1))?;
        x = s.post;
        max_drift = max_drift.max((section_coords(&x) - z_star).norm());
        if k == steps / 2 {
            rss_mid = memory_kb().0;
        }
    }
    let walk_s = started.elapsed().as_secs_f64();
    let final_drift = (section_coords(&x) - z_star).norm();
    let (rss_walk, _) = memory_kb();
    println!(
        "walk: {steps} steps in {walk_s:.1} s ({:.2} µs/step); drift from x*(0+): max {max_drift:.3e}, final {final_drift:.3e}; RSS {rss0} → {rss_mid} → {rss_walk} kB",
        1e6 * walk_s / steps.max(1) as f64
    );
    if frames > 0 {
        let mut session = Session::new(SessionConfig::default());
        let mut app = orbitscope::app::OffscreenApp::new([1280, 720])?;
        let mut ui = orbitscope::app::UiModel::new(Scenario::Compass, params.slope_rad, 1.0);
        let mut times = Vec::with_capacity(frames);
        let mut rss_frames = Vec::new();
        for f in 0..frames {
            let t0 = std::time::Instant::now();
            session.advance(1.0 / 60.0);
            let snap = session.snapshot();
            let frame = app.compose(&mut ui, &snap, snap.t_s);
            app.render_composed(&frame)?;
            times.push(t0.elapsed().as_secs_f64() * 1e3);
            if f % (frames / 4).max(1) == 0 {
                rss_frames.push(memory_kb().0);
            }
        }
        let snap = session.snapshot();
        if snap.stopped() {
            bail!("the live walker fell during the soak: {}", snap.status.text);
        }
        let mut sorted = times.clone();
        sorted.sort_by(f64::total_cmp);
        let q = |p: f64| {
            sorted[((p * (sorted.len() - 1) as f64).round() as usize).min(sorted.len() - 1)]
        };
        println!(
            "frames: {frames} in {:.1} s; frame time p50 {:.2} ms, p95 {:.2} ms, p99 {:.2} ms, max {:.2} ms; walker at step {} (t = {:.1} s); RSS over the run {:?} kB",
            times.iter().sum::<f64>() / 1e3,
            q(0.5),
            q(0.95),
            q(0.99),
            q(1.0),
            snap.events(),
            snap.t_s,
            rss_frames
        );
    }
    let (rss, hwm) = memory_kb();
    println!("memory: RSS {rss} kB, peak {hwm} kB");
    Ok(())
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

fn main() -> ExitCode {
    quiet_vulkan_device_select();
    let cli = Cli::parse();
    match run(cli) {
        Ok(()) => ExitCode::SUCCESS,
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
