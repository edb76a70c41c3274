//! The bouncing ball, the system added through the one engine's recipe: its bounce by the
//! generic Newton shooting against the closed form (Holmes 1982), its multipliers by the
//! variational equations against central differences, against the closed-form Jacobian and
//! against the exact parabolic flight; the generic sweep's period doubling and fold where the
//! closed form puts them; the generic analyze, simulate and basin; the live run and its views.

use crate::common;

use nalgebra::Vector2;
use orbitscope::app::OffscreenApp;
use orbitscope::app::ui::UiModel;
use orbitscope::methods::poincare::{multipliers, return_jacobian, return_jacobian_fd, return_map};
use orbitscope::seam::{SessionConfig, SystemConfigs};
use orbitscope::shell::Session;
use orbitscope::systems::bouncing_ball::model::{
    AfterImpact, BallParams, BallSystem, closed_form, exact_return,
};
use orbitscope::systems::bouncing_ball::{self as ball, BallConfig, BallFrame};

fn params(e: f64, a_m: f64) -> BallParams {
    BallParams {
        restitution: e,
        amplitude_m: a_m,
        ..BallParams::default()
    }
}

/// Sorted (re, im) pairs, for comparing two spectra.
fn sorted(v: &[nalgebra::Complex<f64>]) -> Vec<[f64; 2]> {
    let mut p: Vec<[f64; 2]> = v.iter().map(|c| [c.re, c.im]).collect();
    p.sort_by(|a, b| a[0].total_cmp(&b[0]).then(a[1].total_cmp(&b[1])));
    p
}

fn spectra_distance(a: &[[f64; 2]], b: &[[f64; 2]]) -> f64 {
    a.iter()
        .zip(b)
        .map(|(x, y)| (x[0] - y[0]).hypot(x[1] - y[1]))
        .fold(0.0, f64::max)
}

#[test]
fn newton_finds_the_closed_form_bounce_and_its_multipliers() {
    // A complex pair (e = 0.5, A = 12.5 mm), a real pair near the doubling (A = 15 mm), a
    // lively ball (e = 0.8).
    for (e, a) in [(0.5, 0.0125), (0.5, 0.015), (0.8, 0.006)] {
        let p = params(e, a);
        let cf = closed_form(&p, 1).expect("above the fold");
        let orbit = ball::bounce(&p).expect("Newton finds the bounce");
        let z = orbit.points[0];
        assert!(
            (z[0] - cf.phase_rad).abs() < 1e-9 && (z[1] - cf.velocity_m_s).abs() < 1e-9,
            "e = {e}, A = {a}: Newton {z:?} against the closed form ({}, {})",
            cf.phase_rad,
            cf.velocity_m_s
        );
        assert!((orbit.step_durations_s[0] - cf.flight_s).abs() < 1e-10);
        let newton = sorted(&orbit.multipliers);
        let closed = sorted(&multipliers(&cf.jacobian));
        let d = spectra_distance(&newton, &closed);
        assert!(
            d < 1e-7,
            "e = {e}, A = {a}: {newton:?} against {closed:?} ({d:.1e})"
        );
        // The impact map contracts areas by e² (det J = e²).
        let det: f64 = orbit.multipliers.iter().map(|c| c.norm()).product();
        assert!((det - e * e).abs() < 1e-8, "det = {det}, e² = {}", e * e);
        // The cycle reported to every method is the same bounce, physical.
        let c = ball::cycle(&p).unwrap();
        assert_eq!(c.physical(), Some(true), "{:?}", c.unphysical);
        assert!((c.period_s - cf.flight_s).abs() < 1e-10);
    }
}

#[test]
fn the_simulated_impact_map_is_the_exact_parabola_and_its_jacobian_three_ways() {
    let p = params(0.5, 0.0125);
    let (sys, section) = (BallSystem { params: p }, AfterImpact { params: p });
    let opts = ball::return_options(&p);
    let z_star = ball::bounce(&p).unwrap().points[0];
    // Starts around the bounce, and far from it (several table periods of flight).
    for dz in [[0.0, 0.0], [0.3, -0.05], [-0.4, 0.1], [1.0, 0.8]] {
        let z = z_star + Vector2::new(dz[0], dz[1]);
        let simulated = return_map(&sys, &section, &z, &opts).unwrap();
        let (tau, exact) = exact_return(&p, &z, opts.max_time_s).expect("an impact");
        assert!(
            (simulated.time_s - tau).abs() < 1e-10 && (simulated.z - exact).norm() < 1e-9,
            "from {z:?}: simulated ({}, {:?}) against the parabola ({tau}, {exact:?})",
            simulated.time_s,
            simulated.z
        );
        // The Jacobian by the variational equations and saltation, by central differences
        // of the simulated map, and by central differences of the exact parabola.
        let (_, variational) = return_jacobian(&sys, &section, &z, &opts).unwrap();
        let fd = return_jacobian_fd(&sys, &section, &z, 1e-6, &opts).unwrap();
        let h = 1e-6;
        let mut exact_fd = nalgebra::Matrix2::zeros();
        for k in 0..2 {
            let (mut zp, mut zm) = (z, z);
            zp[k] += h;
            zm[k] -= h;
            let p1 = exact_return(&p, &zp, opts.max_time_s).unwrap().1;
            let m1 = exact_return(&p, &zm, opts.max_time_s).unwrap().1;
            exact_fd.set_column(k, &((p1 - m1) / (2.0 * h)));
        }
        let scale = variational.norm().max(1.0);
        assert!(
            (variational - fd).norm() < 1e-6 * scale,
            "from {z:?}: variational {variational} against differences {fd}"
        );
        assert!(
            (variational - exact_fd).norm() < 1e-6 * scale,
            "from {z:?}: variational {variational} against the parabola's differences {exact_fd}"
        );
    }
}

/// The generic sweep's JSON over `values` of the amplitude.
fn sweep_json(from: f64, to: f64, n: usize) -> serde_json::Value {
    let param = format!("ball.amplitude_m={from}:{to}:{n}");
    let (code, out, err) = common::orbitscope(&[
        "sweep",
        "--scenario",
        "bouncing-ball",
        "--param",
        &param,
        "--json",
    ]);
    assert_eq!(code, 0, "{err}");
    serde_json::from_str(&out).expect("one JSON object")
}

#[test]
fn the_generic_sweep_finds_the_period_doubling_and_the_fold_of_the_closed_form() {
    let cf = closed_form(&BallParams::default(), 1).unwrap();
    let json = sweep_json(0.011, 0.02, 19);
    let text = json.to_string();
    let changes = json["crossings"].as_array().expect("stability changes");
    let doubling = changes
        .iter()
        .find(|c| {
            c["kind"]
                .as_str()
                .is_some_and(|k| k.contains("period doubling"))
        })
        .unwrap_or_else(|| panic!("no period doubling in {text}"));
    let at = doubling["at"].as_f64().unwrap();
    assert!(
        (at - cf.doubling_amplitude_m).abs() < 1e-7,
        "period doubling at {at} m, closed form {} m",
        cf.doubling_amplitude_m
    );
    // Below the fold there is no bounce: the sweep loses it where cos θ* = 1 (the phase is
    // counted from −π/2, so θ* → 0 there is no cut for Newton).
    let json = sweep_json(0.0105, 0.0095, 11);
    let text = json.to_string();
    let lost = json["crossings"]
        .as_array()
        .and_then(|c| {
            c.iter()
                .find(|c| c["kind"].as_str().is_some_and(|k| k.contains("lost")))
        })
        .unwrap_or_else(|| panic!("the bounce is not lost below the fold: {text}"));
    let at = lost["at"].as_f64().unwrap();
    assert!(
        (at - cf.fold_amplitude_m).abs() < 1e-8,
        "lost at {at} m, the fold at {} m",
        cf.fold_amplitude_m
    );
}

#[test]
fn the_generic_verbs_analyze_simulate_and_basin_answer_for_the_ball() {
    let cf = closed_form(&BallParams::default(), 1).unwrap();
    let (code, out, err) =
        common::orbitscope(&["analyze", "--scenario", "bouncing-ball", "--json"]);
    assert_eq!(code, 0, "{err}");
    let j: serde_json::Value = serde_json::from_str(&out).unwrap();
    assert_eq!(j["physical"], true);
    let start = &j["cycle"]["start"];
    assert!(
        (start[0][1].as_f64().unwrap() - cf.phase_rad).abs() < 1e-9,
        "{start}"
    );
    assert!(
        (j["spectral_radius"].as_f64().unwrap() - 0.5).abs() < 1e-8,
        "|λ| = e for a complex pair"
    );

    // From 0.2 rad late the iterates close in on z* (a complex pair of modulus 0.5): after 40
    // bounces within 1e-9 of it, on average by ρ per bounce.
    let (code, out, err) = common::orbitscope(&[
        "simulate",
        "--scenario",
        "bouncing-ball",
        "--steps",
        "40",
        "--perturb",
        "phase=0.2",
        "--json",
    ]);
    assert_eq!(code, 0, "{err}");
    let j: serde_json::Value = serde_json::from_str(&out).unwrap();
    let steps = j["steps"].as_array().unwrap();
    assert_eq!(steps.len(), 41);
    let last = steps[40]["distance"].as_f64().unwrap();
    assert!(last < 1e-9, "distance after 40 bounces {last}");
    // A bad name is one line naming the section's coordinates.
    let (code, _, err) = common::orbitscope(&[
        "simulate",
        "--scenario",
        "bouncing-ball",
        "--steps",
        "3",
        "--perturb",
        "q=1",
    ]);
    assert_ne!(code, 0);
    assert!(err.contains("phase, v"), "{err}");

    let dir = tempfile::tempdir().unwrap();
    let csv = dir.path().join("basin.csv");
    let (code, out, err) = common::orbitscope(&[
        "basin",
        "--scenario",
        "bouncing-ball",
        "--grid",
        "16",
        "--json",
        "--csv",
        csv.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{err}");
    let j: serde_json::Value = serde_json::from_str(&out).unwrap();
    let text = j.to_string();
    let rows = j["fates"].as_array().unwrap_or_else(|| panic!("{text}"));
    assert_eq!(rows.len(), 16);
    assert!(
        rows.iter().all(|r| r.as_array().map(Vec::len) == Some(16)),
        "{text}"
    );
    // Starts near z* are caught; chattering starts come to rest on the table.
    let counts = &j["counts"];
    assert!(counts["converged"].as_u64().unwrap() > 0, "{counts}");
    assert_eq!(
        counts["converged"].as_u64().unwrap()
            + counts["fell"].as_u64().unwrap()
            + counts["other_attractor"].as_u64().unwrap()
            + counts["undecided"].as_u64().unwrap(),
        256
    );
    assert!(std::fs::read_to_string(&csv).unwrap().lines().count() > 16 * 16);
}

#[test]
fn the_live_ball_bounces_onto_its_bounce_and_its_views_draw_it() {
    let mut s = Session::new(SessionConfig {
        scenario: ball::SCENARIO,
        systems: SystemConfigs::default().with(BallConfig::default()),
        playing: true,
        ..SessionConfig::default()
    });
    let f = s
        .snapshot()
        .frame::<BallFrame>()
        .expect("the ball's frame")
        .clone();
    let c = f.cycle.clone().expect("its bounce");
    assert!((c.z_star[0] - c.closed_z.unwrap()[0]).abs() < 1e-9);
    // 8 s of the app's 60 Hz ticks: 40 table periods, about as many impacts.
    for _ in 0..480 {
        s.advance(1.0 / 60.0);
    }
    let snap = s.snapshot();
    let f = snap.frame::<BallFrame>().unwrap().clone();
    assert!(f.impacts >= 35, "{} impacts in 8 s", f.impacts);
    let d = *f.distances.last().unwrap();
    assert!(
        d < 1e-6,
        "distance to the bounce after {} impacts: {d}",
        f.impacts
    );
    // The history's heights: the ball never below the table.
    assert!(f.history.iter().all(|h| h.x[0] >= h.table_m - 1e-9));

    let mut app = OffscreenApp::new([960, 600]).expect("a GPU adapter (lavapipe in CI)");
    let mut model = UiModel::new(ball::SCENARIO, 1.0);
    let (rgba, layout) = app.render(&mut model, &snap, snap.t_s).expect("render");
    let views = app.draw_list().viewports.clone();
    assert_eq!(views.len(), 5, "five views");
    // The table view shows the table's brown slab and the ball's dark disc.
    let counts = |rect: &orbitscope::render::draw::RectPx, c: [u8; 3]| {
        let mut n = 0;
        for y in rect.y as u32..(rect.y + rect.h) as u32 {
            for x in rect.x as u32..(rect.x + rect.w) as u32 {
                let p = common::pixel(&rgba, 960, x as f32, y as f32);
                n += usize::from((0..3).all(|i| (p[i] as i32 - c[i] as i32).abs() <= 8));
            }
        }
        n
    };
    let ground = orbitscope::render::scene::palette::GROUND.map(|v| (v * 255.0).round() as u8);
    let live = orbitscope::render::scene::palette::LIVE.map(|v| (v * 255.0).round() as u8);
    assert!(
        counts(&layout.mechanism, [ground[0], ground[1], ground[2]]) > 500,
        "the table"
    );
    assert!(
        counts(&layout.phase, [live[0], live[1], live[2]]) > 50,
        "the ball's height y(t)"
    );
    assert!(
        counts(&layout.section3d, [live[0], live[1], live[2]]) > 10,
        "the iterates"
    );
}
