//! The `orbitscope` command line: the interactive app (the default), the offscreen
//! `screenshot`, and the headless analyses of hybrid cycles.

use std::io::Write;
use std::path::PathBuf;
use std::process::ExitCode;

use anyhow::{Context, Result, bail};
use clap::{Args, Parser, Subcommand, ValueEnum};

use orbitscope::app::{AppOptions, CaptureOptions, capture, run_app};
use orbitscope::live::{Scenario, SessionConfig};
use orbitscope::scenario::{self, LoadedScenario, ScenarioKind};
use orbitscope::systems::compass::basin::BasinOptions;
use orbitscope::systems::compass::gait::{GaitOptions, find_gait, find_gait_cold, walk};
use orbitscope::systems::compass::model::{CompassBiped, CompassParams, CompassState};
use orbitscope::systems::compass::planner::{VhcBasis, hunt_passive_gait, plan_compass_cycle};
use orbitscope::systems::compass::report::{CompassReport, analyze_compass};
use orbitscope::systems::compass::transverse_report::analyze_transverse;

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

fn parse_perturbation(s: &str) -> Result<CompassState> {
    let mut d = CompassState::zeros();
    for part in s.split(',').map(str::trim).filter(|p| !p.is_empty()) {
        let Some((name, value)) = part.split_once('=') else {
            bail!("perturbation '{part}' is not NAME=VALUE (names: q1, dq1, q2, dq2)");
        };
        let idx = match name.trim() {
            "q1" => 0,
            "dq1" => 1,
            "q2" => 2,
            "dq2" => 3,
            other => bail!("unknown state component '{other}' (names: q1, dq1, q2, dq2)"),
        };
        let v: f64 = value
            .trim()
            .parse()
            .with_context(|| format!("perturbation value '{value}' for {name} is not a number"))?;
        if !v.is_finite() {
            bail!("perturbation value for {name} is not finite");
        }
        d[idx] += v;
    }
    Ok(d)
}

fn fmt_c(c: &[f64; 2]) -> String {
    if c[1] == 0.0 {
        format!("{:+.10}", c[0])
    } else {
        format!(
            "{:+.10} {:+.10}i  (|.| = {:.10})",
            c[0],
            c[1],
            c[0].hypot(c[1])
        )
    }
}

fn print_report(r: &CompassReport) {
    let v4 = |v: &[f64; 4]| format!("[{:+.8}, {:+.8}, {:+.8}, {:+.8}]", v[0], v[1], v[2], v[3]);
    println!("Passive compass biped, period-1 gait");
    println!(
        "  slope                 {:.6} rad = {:.4} deg",
        r.slope_rad, r.slope_deg
    );
    println!("  period Te             {:.10} s", r.period_s);
    println!("  x*(0+) [q1 dq1 q2 dq2] {}", v4(&r.fixed_point));
    println!("  x*(Te-)               {}", v4(&r.pre_impact));
    println!("  f*(0)                 {}", v4(&r.field_at_start));
    println!("  m+                    {}", v4(&r.guard_normal));
    println!("  cos(m+, f*(0))        {:.6}", r.cos_normal_field);
    println!(
        "  Newton                {} iterations, residual {:.2e}",
        r.newton_iterations, r.newton_residual
    );
    println!("  Poincare map on T Gamma+ (basis e1=(1,0,-1,0), e2=(0,1,0,0), e3=(0,0,0,1)):");
    for row in &r.poincare_jacobian {
        println!("    [{:+.10} {:+.10} {:+.10}]", row[0], row[1], row[2]);
    }
    println!("  multipliers (exact: variational equations + saltation)");
    for c in &r.multipliers {
        println!("    {}", fmt_c(c));
    }
    println!("  multipliers (central differences of the return map)");
    for c in &r.multipliers_fd {
        println!("    {}", fmt_c(c));
    }
    println!("  max |J_exact - J_fd|  {:.2e}", r.jacobian_fd_max_diff);
    println!("  spectral radius       {:.10}", r.spectral_radius);
    println!(
        "  contraction per step  {}  (simulated walkers, steps {}..{} of {}, {})",
        r.contraction_per_step
            .map_or("undetermined".to_string(), |c| format!("{c:.10}")),
        r.contraction.window[0],
        r.contraction.window[1],
        r.contraction.steps,
        r.contraction.dominant
    );
    println!(
        "  gait is {}",
        if r.spectral_radius < 1.0 {
            "STABLE"
        } else {
            "UNSTABLE"
        }
    );
    if let Some(note) = &r.lecture_comparison_note {
        println!("Lecture comparison: {note}");
    } else {
        println!("Lecture comparison");
    }
    for item in &r.lecture_comparison {
        println!(
            "  {:<18} lecture {:<22} ours {:<26} {}",
            item.quantity,
            item.lecture,
            item.ours,
            if item.agrees { "ok" } else { "DIFFERS" }
        );
        println!("      {}", item.explanation);
    }
}

fn analyze(walker: &WalkerArgs, json: bool, transverse: bool) -> Result<()> {
    let params = walker.params()?;
    let report = analyze_compass(&params)?;
    let extra = if transverse {
        let gait = find_gait_cold(&params, &GaitOptions::default())?;
        Some(analyze_transverse(&gait).context("transverse analysis failed")?)
    } else {
        None
    };
    if json {
        let mut v = serde_json::to_value(&report)?;
        if let (Some(t), Some(obj)) = (&extra, v.as_object_mut()) {
            obj.insert("vhc".into(), serde_json::to_value(&t.vhc)?);
            obj.insert("transverse".into(), serde_json::to_value(&t.transverse)?);
            obj.insert("sections".into(), serde_json::to_value(&t.sections)?);
        }
        println!("{}", serde_json::to_string(&v)?);
    } else {
        print_report(&report);
        if let Some(t) = &extra {
            print_transverse(t, report.lecture_comparison_note.as_deref());
        }
    }
    Ok(())
}

fn print_matrix(name: &str, m: &[[f64; 3]; 3]) {
    for (i, row) in m.iter().enumerate() {
        let label = if i == 0 { name } else { "" };
        println!(
            "  {label:<22}[{:+.9} {:+.9} {:+.9}]",
            row[0], row[1], row[2]
        );
    }
}

fn print_eigs(name: &str, v: &[[f64; 2]]) {
    let parts: Vec<String> = v
        .iter()
        .map(|c| format!("{:+.9}{:+.9}i (|.| = {:.9})", c[0], c[1], c[0].hypot(c[1])))
        .collect();
    println!("  {name:<22}{}", parts.join(", "));
}

/// The transverse report; the comparison with the lecture's A0 only where the lecture's
/// numbers apply (`not_compared` says why not).
fn print_transverse(
    t: &orbitscope::systems::compass::transverse_report::TransverseReport,
    not_compared: Option<&str>,
) {
    let tr = &t.transverse;
    println!("Virtual holonomic constraint and hybrid transverse linearization");
    println!("  constraint            {}", t.vhc.generator);
    println!(
        "  annihilator B⊥        [{}, {}]  (of the hip-torque input)",
        t.vhc.annihilator[0], t.vhc.annihilator[1]
    );
    println!("  |phi' − dq2/dq1|      {:.2e}", t.vhc.phi_prime_mismatch);
    println!("  max |I| on the cycle  {:.2e}", tr.max_integral_on_cycle);
    println!(
        "  gamma+/gamma-         theta = {:+.6} / {:+.6} rad; jump dtheta+ = {:.6} dtheta- (leaves Z by {:.1e})",
        t.vhc.gamma_plus_theta, t.vhc.gamma_minus_theta, t.vhc.jump_gain, t.vhc.jump_leaves_z
    );
    println!("  x_perp                [I, y, dy], y = q2 − phi(q1)");
    print_matrix("A0 = L Phi_perp(Te)", &tr.a0);
    print_matrix("L", &tr.jump);
    print_matrix("Phi_perp(Te)", &tr.arc_transition);
    println!(
        "  Phi_perp two routes   {:.2e} (integrating A(tau) vs projected variational equations)",
        tr.arc_transition_route_difference
    );
    print_eigs("eig(A0)", &tr.eigenvalues);
    println!("  vs Poincare map       {:.2e}", tr.eigenvalues_vs_poincare);
    let c = &tr.lecture_a0_comparison;
    if let Some(why) = not_compared {
        println!("  lecture A0            {why}");
    } else {
        print_lecture_a0(c);
    }
    println!("Moving Poincare sections (eigenvalues of the linearized return map)");
    for s in &t.sections {
        println!(
            "  {:<22}{} phases, max |eig − multipliers| = {:.2e}",
            s.family,
            s.tau_s.len(),
            s.max_difference
        );
    }
}

fn print_lecture_a0(c: &orbitscope::systems::compass::transverse_report::LectureA0Comparison) {
    print_matrix("lecture A0", &c.lecture_a0);
    print_eigs("eig(lecture A0)", &c.lecture_eigenvalues);
    print_eigs("eig(A0), no proj.", &c.without_projection_eigenvalues);
    println!(
        "  trace lecture / ours  {:+.6} / {:+.6}",
        c.trace[0], c.trace[1]
    );
    println!(
        "  det lecture / ours    {:+.6} / {:+.6}",
        c.determinant[0], c.determinant[1]
    );
    println!("  comparison            {}", c.explanation);
}

#[allow(clippy::too_many_arguments)]
fn simulate_controlled(
    walker: &WalkerArgs,
    n_steps: usize,
    perturb: Option<&str>,
    csv: Option<&PathBuf>,
    on: bool,
    q: &str,
    r: f64,
) -> Result<()> {
    use orbitscope::systems::compass::lqr::{LqrWeights, design, walk_controlled};
    let params = walker.params()?;
    let qv: Vec<f64> = q
        .split(',')
        .map(|v| v.trim().parse::<f64>())
        .collect::<Result<_, _>>()
        .map_err(|_| anyhow::anyhow!("--q must be three numbers like 1,10,1, got {q:?}"))?;
    if qv.len() != 3 || qv.iter().any(|v| !(v.is_finite() && *v >= 0.0)) {
        bail!("--q must be three non-negative numbers like 1,10,1, got {q:?}");
    }
    if !(r.is_finite() && r > 0.0) {
        bail!("--r must be a positive number, got {r}");
    }
    let weights = LqrWeights {
        q: [qv[0], qv[1], qv[2]],
        q_jump: [qv[0], qv[1], qv[2]],
        r,
        ..LqrWeights::default()
    };
    let delta = match perturb {
        Some(s) => parse_perturbation(s)?,
        None => CompassState::new(0.0, 0.02, 0.0, -0.05),
    };
    let mut out = match csv {
        Some(path) => Some(std::io::BufWriter::new(
            std::fs::File::create(path)
                .with_context(|| format!("cannot write CSV file {}", path.display()))?,
        )),
        None => None,
    };
    let d = design(&params, weights).context("controller design failed")?;
    let rho_cl = d.riccati.closed_loop_radius();
    println!(
        "actuated compass at {:.4} deg: period-1 gait Te = {:.6} s, open-loop rho = {:.6} ({}); hybrid transverse LQR (Q = diag({q}), R = {r}): closed-loop rho = {:.6}, Riccati periodic after {} periods",
        params.slope_rad.to_degrees(),
        d.gait.period_s,
        d.gait.spectral_radius(),
        if d.gait.spectral_radius() < 1.0 {
            "stable"
        } else {
            "unstable"
        },
        rho_cl,
        d.riccati.periods
    );
    println!(
        "controller {}; start x0 = x*(0+) + [{}, {}, {}, {}]",
        if on { "ON" } else { "OFF (u = 0)" },
        delta[0],
        delta[1],
        delta[2],
        delta[3]
    );
    let w = walk_controlled(&d, &(d.gait.fixed_point + delta), n_steps, on);
    if let Some(o) = out.as_mut() {
        writeln!(o, "step,distance_to_gait,max_hip_torque_nm")?;
    }
    println!("  step  |z - z*| on Gamma+   max |u| (N m)");
    for (k, (dist, u)) in w.distances.iter().zip(&w.max_torque_nm).enumerate() {
        println!("  {:>4}  {dist:<20.6e} {u:.3e}", k + 1);
        if let Some(o) = out.as_mut() {
            writeln!(o, "{},{dist:.12e},{u:.9}", k + 1)?;
        }
    }
    if let Some(mut o) = out {
        o.flush()?;
    }
    if on {
        if let Some(c) = w.contraction(2) {
            println!("  measured contraction per step {c:.6} (predicted {rho_cl:.6})");
        }
    } else if let Some(last) = w.distances.last() {
        println!(
            "  open loop: |z - z*| = {last:.3e} after {} steps (the unstable gait is left)",
            w.distances.len()
        );
    }
    if let Some(f) = w.failure {
        bail!("the walk of {n_steps} steps failed: {f}");
    }
    Ok(())
}

fn simulate(
    walker: &WalkerArgs,
    n_steps: usize,
    perturb: Option<&str>,
    csv: Option<&PathBuf>,
) -> Result<()> {
    let params = walker.params()?;
    let delta = match perturb {
        Some(s) => parse_perturbation(s)?,
        None => CompassState::zeros(),
    };
    let opts = GaitOptions::default();
    let model = CompassBiped::new(params)?;
    let gait = find_gait_cold(&params, &opts)?;
    let mut out = match csv {
        Some(path) => Some(std::io::BufWriter::new(
            std::fs::File::create(path)
                .with_context(|| format!("cannot write CSV file {}", path.display()))?,
        )),
        None => None,
    };
    let x0 = gait.fixed_point + delta;
    let result = walk(&model, &x0, n_steps, &opts);
    println!(
        "gait at {:.4} deg: Te = {:.8} s; start x0 = x*(0+) + [{}, {}, {}, {}]",
        params.slope_rad.to_degrees(),
        gait.period_s,
        delta[0],
        delta[1],
        delta[2],
        delta[3]
    );
    println!(
        "{:>5} {:>12} {:>12} {:>13} {:>13} {:>13} {:>13} {:>11}",
        "step", "t_s", "period_s", "q1", "dq1", "q2", "dq2", "|x-x*|"
    );
    if let Some(w) = out.as_mut() {
        writeln!(
            w,
            "step,t_s,period_s,q1_rad,dq1_rad_s,q2_rad,dq2_rad_s,distance_to_gait"
        )?;
    }
    let mut t = 0.0;
    for (k, s) in result.steps.iter().enumerate() {
        t += s.duration_s;
        let x = s.post;
        let dist = (x - gait.fixed_point).norm();
        let row = [t, s.duration_s, x[0], x[1], x[2], x[3], dist];
        println!(
            "{:>5} {:>12.6} {:>12.8} {:>+13.8} {:>+13.8} {:>+13.8} {:>+13.8} {:>11.3e}",
            k + 1,
            row[0],
            row[1],
            row[2],
            row[3],
            row[4],
            row[5],
            row[6]
        );
        if let Some(w) = out.as_mut() {
            write!(w, "{}", k + 1)?;
            for v in row {
                write!(w, ",{v:.17e}")?;
            }
            writeln!(w)?;
        }
    }
    if let Some(mut w) = out {
        w.flush()?;
    }
    if let Some(e) = result.failure {
        bail!("the walk of {n_steps} steps failed {e}");
    }
    Ok(())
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
                    config.systems.compass.perturbation = parse_perturbation(p)?.into();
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
        }) => analyze(&walker, json, transverse),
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
                    simulate_controlled(
                        &walker,
                        steps,
                        perturb.as_deref(),
                        csv.as_ref(),
                        mode == "on",
                        q.as_deref().unwrap_or("1,10,1"),
                        r,
                    )
                }
                None => simulate(&walker, steps, perturb.as_deref(), csv.as_ref()),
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
        }) => {
            let params = walker.params()?;
            if hunt {
                let degree = if vhc == "bezier:6" {
                    40
                } else {
                    match VhcBasis::parse(&vhc)? {
                        (VhcBasis::Chebyshev, d) => d,
                        (VhcBasis::Bezier, _) => {
                            bail!("--hunt uses a Chebyshev constraint (--vhc cheb:K)")
                        }
                    }
                };
                let h = hunt_passive_gait(&params, degree, step_rad)?;
                let x = h.fixed_point;
                let check = find_gait(
                    &params,
                    &nalgebra::Vector3::new(x[0], x[1], x[3]),
                    &GaitOptions::default(),
                );
                if json {
                    println!(
                        "{}",
                        serde_json::to_string(&serde_json::json!({
                            "hunted": h,
                            "newton_from_hunted": check.as_ref().ok().map(|g| serde_json::json!({
                                "fixed_point": [g.fixed_point[0], g.fixed_point[1], g.fixed_point[2], g.fixed_point[3]],
                                "period_s": g.period_s,
                                "spectral_radius": g.spectral_radius(),
                            })),
                        }))?
                    );
                    return Ok(());
                }
                let a = &h.cycle.arcs[0];
                println!(
                    "Passive gait hunted with a Chebyshev constraint of degree {} ({} homotopy/degree stages)",
                    h.cycle.degree, h.stages
                );
                println!("  residual              {:.2e}", h.cycle.residual);
                println!(
                    "  x*(0+)                [{:+.9}, {:+.9}, {:+.9}, {:+.9}]",
                    x[0], x[1], x[2], x[3]
                );
                println!("  period                {:.9} s", a.duration_s);
                println!("  max |hip torque| on the arc {:.2e} N·m", a.max_torque_nm);
                match check {
                    Ok(g) => {
                        let d = (0..4)
                            .map(|i| (x[i] - g.fixed_point[i]).abs())
                            .fold(0.0, f64::max);
                        println!(
                            "  Newton shooting from it: |Δx*(0+)| = {d:.2e}, Te = {:.9} s, ρ = {:.4} ({})",
                            g.period_s,
                            g.spectral_radius(),
                            if g.spectral_radius() < 1.0 {
                                "stable"
                            } else {
                                "unstable"
                            }
                        );
                    }
                    Err(e) => println!("  Newton shooting from it failed: {e}"),
                }
                return Ok(());
            }
            let (basis, degree) = VhcBasis::parse(&vhc)?;
            let c = plan_compass_cycle(&params, basis, degree, jumps, step_rad)?;
            if json {
                println!("{}", serde_json::to_string(&c)?);
                return Ok(());
            }
            println!(
                "Planned cycle of the actuated compass at ψ = {:.4}° with φ = {vhc} on [{:.3}, {:.3}] rad",
                params.slope_rad.to_degrees(),
                c.domain[0],
                c.domain[1]
            );
            println!(
                "  residual              {:.2e} ({} iterations)",
                c.residual, c.iterations
            );
            for (k, a) in c.arcs.iter().enumerate() {
                let b = a.boundary;
                println!(
                    "  arc {}: theta+ {:+.6}, theta- {:+.6}, dtheta+ {:+.6}, dtheta- {:+.6}",
                    k + 1,
                    b[0],
                    b[1],
                    b[2],
                    b[3]
                );
                println!(
                    "         duration {:.6} s, max |hip torque| {:.3} N·m, min dtheta² {:.4}",
                    a.duration_s, a.max_torque_nm, a.min_theta_dot_sq
                );
                let coeffs: Vec<String> = a.coeffs.iter().map(|v| format!("{v:+.6}")).collect();
                println!("         P = [{}]", coeffs.join(", "));
            }
            println!(
                "  check: computed-torque closed loop from the planned start returns to it within {:.2e} after {:.6} s",
                c.simulated_return_error, c.simulated_period_s
            );
            Ok(())
        }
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
