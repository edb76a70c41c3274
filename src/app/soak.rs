//! `orbitscope soak`: the long run that checks the walker stays on its gait and the app's
//! frames stay fast and its memory flat (`scripts/soak.sh`; not part of the test command).

use anyhow::{Context, Result, bail};

use crate::systems::compass::gait::{GaitOptions, find_gait_cold};
use crate::systems::compass::model::{CompassBiped, CompassParams};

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

/// What the soak's frames show and how they are drawn.
#[derive(Clone, Copy, Debug)]
pub struct SoakViews {
    /// Every view on (the surface Z, x⊥(t), the linearization window, the tour's caption).
    pub all_views: bool,
    /// In the software profile: the panels from the renderer's region cache (the app's way);
    /// off: drawn in full.
    pub region_cache: bool,
    /// The render profile (`None`: the adapter's).
    pub render_profile: Option<crate::render::RenderProfile>,
}

/// `orbitscope soak`: walks `steps` gait steps of the passive walker at the lecture's slope
/// from x*(0+) (the drift from the fixed point, the memory), then renders `frames` offscreen
/// `size_px` frames of the live session, each 1/60 s on (the frame-time distribution), with
/// the `views` asked.
pub fn soak(steps: usize, frames: usize, size_px: [u32; 2], views: SoakViews) -> Result<()> {
    let all_views = views.all_views;
    use crate::seam::SessionConfig;
    use crate::shell::Session;
    use crate::systems::compass::gait::{section_coords, walk_step};
    let params = CompassParams::default();
    let model = CompassBiped::new(params)?;
    let gait = find_gait_cold(&params, &GaitOptions::default())?;
    let opts = GaitOptions {
        sim: crate::dynamics::SimOptions::with_tol(crate::systems::compass::gait::WALK_TOL),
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
    crate::outln!(
        "walk: {steps} steps in {walk_s:.1} s ({:.2} µs/step); drift from x*(0+): max {max_drift:.3e}, final {final_drift:.3e}; RSS {rss0} → {rss_mid} → {rss_walk} kB",
        1e6 * walk_s / steps.max(1) as f64
    );
    if frames > 0 {
        let mut session = Session::new(SessionConfig::default());
        let mut app = crate::app::OffscreenApp::with_profile(size_px, views.render_profile)?;
        app.set_cache_regions(views.region_cache);
        let mut ui = crate::app::UiModel::new(crate::systems::compass::PASSIVE, 1.0);
        if all_views {
            session.apply(crate::seam::Command::ComputeLinearization);
            session.finish_jobs();
            ui.every_view_on()?;
        }
        let mut times = Vec::with_capacity(frames);
        // Panels and windows taken from the region cache, their rows and the rows redrawn.
        let mut cached = (0usize, 0usize, 0u64, 0u64);
        let mut rss_frames = Vec::new();
        for f in 0..frames {
            let t0 = std::time::Instant::now();
            session.advance(1.0 / 60.0);
            let snap = session.snapshot();
            let frame = app.compose(&mut ui, &snap, snap.t_s);
            app.render_composed(&frame)?;
            times.push(t0.elapsed().as_secs_f64() * 1e3);
            let c = app.cache_stats();
            cached.0 += c.regions - c.covered;
            cached.1 += c.covered;
            cached.2 += u64::from(c.rows);
            cached.3 += u64::from(c.rows_drawn);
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
        let software = app.profile() == crate::render::RenderProfile::Software;
        if views.region_cache && software {
            let n = frames.max(1) as f64;
            crate::outln!(
                "region cache: {:.2} panels and {:.2} windows per frame from the cache, {:.1} % of their rows drawn again",
                cached.0 as f64 / n,
                cached.1 as f64 / n,
                100.0 * cached.3 as f64 / cached.2.max(1) as f64
            );
        }
        crate::outln!(
            "frames: {frames} of {}x{}{} in {:.1} s on {}; frame time p50 {:.2} ms, p95 {:.2} ms, p99 {:.2} ms, max {:.2} ms; walker at step {} (t = {:.1} s); RSS over the run {:?} kB",
            size_px[0],
            size_px[1],
            match (all_views, views.region_cache || !software) {
                (true, true) => ", every view on",
                (true, false) => ", every view on, no region cache",
                (false, true) => "",
                (false, false) => ", no region cache",
            },
            times.iter().sum::<f64>() / 1e3,
            app.device_summary(),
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
    crate::outln!("memory: RSS {rss} kB, peak {hwm} kB");
    Ok(())
}
