//! The planned compass in the live app: the one-jump and the limping two-jump cycle walked
//! under the computed hip torque — back at the start after every cycle, x⊥ ≈ 0 on the way,
//! a kick pulled back — each arc's F(γk−) against γk+ (on it for one jump, off it by the
//! computed distance for the limping cycle, checked on the drawn geometry), and the closed
//! loop's multipliers against the hybrid zero dynamics' ∏ δ²Ψ.

use orbitscope::seam::{Command, SessionConfig, Snapshot};
use orbitscope::shell::Session;
use orbitscope::systems::compass::ReducedView;
use orbitscope::systems::planned::PlannedFrame;

fn session(scenario: &str) -> Session {
    let mut s = Session::new(SessionConfig {
        scenario: orbitscope::registry::scenario(scenario).expect("a built-in scenario"),
        playing: true,
        ..SessionConfig::default()
    });
    s.finish_jobs();
    s.apply(Command::Reset);
    s
}

fn planned(snap: &Snapshot) -> &PlannedFrame {
    snap.frame::<PlannedFrame>().expect("the planned compass")
}

/// Runs in 60 Hz ticks to `t_s`, calling `visit` after each.
fn run_to(s: &mut Session, t_s: f64, mut visit: impl FnMut(&Snapshot)) {
    while s.t_s() < t_s - 1e-9 {
        s.simulate((t_s - s.t_s()).min(1.0 / 60.0));
        visit(&s.snapshot());
    }
}

/// Distance from `x` to the line γ+ of a drawn arc: (θ+, v, φ(θ+), φ′(θ+) v), computed from the
/// view's own grid (the end at θ+).
fn distance_to_drawn_gamma_plus(r: &ReducedView, x: &[f64; 4]) -> f64 {
    let i = r.plus_index();
    let (a, p, dp) = (r.theta[i], r.phi[i], r.dphi[i]);
    // Least squares over v of |(x1 − v, x3 − dp v)|.
    let v = (x[1] + dp * x[3]) / (1.0 + dp * dp);
    let d = [x[0] - a, x[2] - p, x[1] - v, x[3] - dp * v];
    d.iter().map(|c| c * c).sum::<f64>().sqrt()
}

#[test]
fn the_one_jump_planned_cycle_walks_on_its_constraint_and_its_jump_keeps_z() {
    let mut s = session("compass-planned");
    let snap = s.snapshot();
    let f = planned(&snap);
    let plan = f.plan.clone().expect("planned");
    assert_eq!(plan.cycle.arcs.len(), 1);
    let r = plan.gait.reduced.as_ref().expect("arc 1's view");
    assert!(plan.gait.more_arcs.is_empty());
    // The jump keeps Z: F(γ−) on γ+, by the planner's number and on the drawn curves.
    assert!(plan.gaps[0].own_gamma_plus < 1e-9, "{:?}", plan.gaps);
    for x in &r.gamma_minus_image {
        let d = distance_to_drawn_gamma_plus(r, x);
        assert!(d < 1e-9, "drawn F(γ−) {x:?} is {d:e} from γ+");
    }
    let start = plan.cycle.arcs[0].start_state;
    let period = plan.gait.period_s;
    let mut worst_y = 0.0f64;
    let mut posts: Vec<(f64, [f64; 4])> = Vec::new();
    run_to(&mut s, 10.0 * period + 0.1, |snap| {
        let w = &planned(snap).walker;
        for h in &w.history {
            if let Some(t) = h.transverse {
                worst_y = worst_y.max(t[1].abs()).max(t[2].abs());
            }
            if h.after_impact && posts.last().is_none_or(|p| h.t_s > p.0 + 1e-9) {
                posts.push((h.t_s, h.x));
            }
        }
    });
    let snap = s.snapshot();
    let w = &planned(&snap).walker;
    assert!(!w.fallen);
    assert_eq!(
        w.step_index, 10,
        "ten steps of {period:.4} s in {:.3} s",
        snap.t_s
    );
    assert!(
        worst_y < 1e-7,
        "|y|, |ẏ| up to {worst_y:e} on the unperturbed cycle"
    );
    // Every post-impact state is the start again.
    assert_eq!(posts.len(), 10);
    for (_, x) in &posts {
        let e = (0..4).map(|i| (x[i] - start[i]).abs()).fold(0.0, f64::max);
        assert!(e < 1e-7, "x(0+) {x:?} vs the start {start:?}: {e:e}");
    }
}

#[test]
fn the_limping_cycle_walks_two_different_steps_back_to_its_start() {
    let mut s = session("compass-limping");
    let snap = s.snapshot();
    let plan = planned(&snap).plan.clone().expect("planned");
    assert_eq!(plan.cycle.arcs.len(), 2);
    let [arc1, arc2] = [&plan.cycle.arcs[0], &plan.cycle.arcs[1]];
    // Two different steps.
    assert!((arc1.boundary[0] - arc2.boundary[0]).abs() > 0.015);
    assert_eq!(plan.gait.inner_jumps.len(), 1);
    let start = arc1.start_state;
    let second = arc2.start_state;
    let mut arcs_seen = Vec::new();
    run_to(&mut s, 3.0 * plan.gait.period_s + 0.05, |snap| {
        let f = planned(snap);
        if arcs_seen.last() != Some(&f.arc) {
            arcs_seen.push(f.arc);
        }
    });
    let snap = s.snapshot();
    let w = &planned(&snap).walker;
    assert!(!w.fallen);
    assert_eq!(w.step_index, 6);
    assert_eq!(arcs_seen, [0, 1, 0, 1, 0, 1, 0]);
    let close =
        |x: &[f64; 4], y: &[f64; 4]| (0..4).map(|i| (x[i] - y[i]).abs()).fold(0.0, f64::max);
    let posts: Vec<&[f64; 4]> = w
        .history
        .iter()
        .filter(|h| h.after_impact)
        .map(|h| &h.x)
        .collect();
    assert_eq!(posts.len(), 6);
    for (k, x) in posts.iter().enumerate() {
        // Impacts 1, 3, 5 start arc 2; impacts 2, 4, 6 the cycle again.
        let want = if k % 2 == 0 { &second } else { &start };
        assert!(close(x, want) < 1e-7, "impact {}: {x:?} vs {want:?}", k + 1);
    }
    // The two post-impact states differ (a limp, not one gait walked twice).
    assert!(close(&start, &second) > 0.015);
}

#[test]
fn the_limping_cycles_jump_leaves_its_own_surface_by_the_computed_distance() {
    let mut s = session("compass-limping");
    let snap = s.snapshot();
    let plan = planned(&snap).plan.clone().expect("planned");
    let arcs: Vec<&ReducedView> = plan.gait.arcs().collect();
    assert_eq!(arcs.len(), 2);
    for k in 0..2 {
        let (own, next) = (arcs[k], arcs[(k + 1) % 2]);
        // The drawn F(γk−) at the cycle's speed (factor 1, the middle of the band).
        let mid = own.gamma_minus_image[3];
        let d_own = distance_to_drawn_gamma_plus(own, &mid);
        let d_next = distance_to_drawn_gamma_plus(next, &mid);
        let g = plan.gaps[k];
        assert!(
            (d_own - g.own_gamma_plus).abs() < 1e-9,
            "arc {}: drawn {d_own} vs computed {}",
            k + 1,
            g.own_gamma_plus
        );
        assert!(
            d_own > 0.05,
            "arc {}: F(γ−) only {d_own} off its own γ+",
            k + 1
        );
        // On the other arc's γ+, every speed of the band (the jump is linear in q̇).
        for x in &own.gamma_minus_image {
            let d = distance_to_drawn_gamma_plus(next, x);
            assert!(
                d < 1e-9,
                "arc {}: F(γ−) point {x:?} is {d:e} off γ{}+",
                k + 1,
                (k + 1) % 2 + 1
            );
        }
        assert!(d_next < 1e-9 && g.next_gamma_plus < 1e-9);
        // Every drawn vertex of Z_k is on its constraint.
        for i in 0..own.theta.len() {
            let (p, _, _) = plan.cycle.constraint(k, own.theta[i]);
            assert!((own.phi[i] - p).abs() < 1e-12);
        }
    }
}

#[test]
fn the_closed_loops_multipliers_contain_the_zero_dynamics_multiplier() {
    for name in ["compass-planned", "compass-limping"] {
        let mut s = session(name);
        let snap = s.snapshot();
        let plan = planned(&snap).plan.clone().expect("planned");
        let zd = plan.zero_dynamics_multiplier;
        let m = &plan.multipliers;
        eprintln!("{name}: multipliers {m:?}, zero dynamics {zd}");
        assert_eq!(m.len(), 3);
        assert!(zd > 0.0 && zd < 1.0, "{name}: ∏ δ²Ψ = {zd}");
        let nearest = m
            .iter()
            .map(|c| (c[0] - zd).hypot(c[1]))
            .fold(f64::INFINITY, f64::min);
        assert!(
            nearest < 1e-4,
            "{name}: multipliers {m:?} vs the zero dynamics {zd}"
        );
        // The others are y's and ẏ's, crushed by the stiff computed torque.
        let small = m.iter().filter(|c| c[0].hypot(c[1]) < 1e-3).count();
        assert_eq!(small, 2, "{name}: {m:?}");
        assert!((plan.gait.spectral_radius - zd).abs() < 1e-4);
    }
}

#[test]
fn a_kick_off_the_limping_cycle_is_pulled_back_to_the_constraint() {
    let mut s = session("compass-limping");
    run_to(&mut s, 0.3, |_| {});
    s.apply(Command::Kick {
        dx: vec![0.0, 0.0, 0.03, 0.0],
    });
    let mut y_after_kick = None;
    run_to(&mut s, 0.32, |snap| {
        if let Some(t) = planned(snap)
            .walker
            .history
            .last()
            .and_then(|h| h.transverse)
        {
            y_after_kick.get_or_insert(t[1]);
        }
    });
    let y0 = y_after_kick.expect("x⊥ on the arc");
    assert!(y0.abs() > 0.01, "the kick moved y by {y0}");
    run_to(&mut s, 3.0, |_| {});
    let snap = s.snapshot();
    let w = &planned(&snap).walker;
    assert!(!w.fallen, "{}", snap.status.text);
    let y = w
        .history
        .last()
        .and_then(|h| h.transverse)
        .expect("on an arc");
    assert!(
        y[1].abs() < 1e-6 && y[2].abs() < 1e-5,
        "x⊥ = {y:?} 2.7 s after the kick"
    );
    assert!(w.step_index >= 3);
}

/// The lecture tour's captions quote this system's numbers: they must be the computed ones.
#[test]
fn the_tours_quoted_numbers_are_the_computed_ones() {
    let tour = orbitscope::app::tour::load(None).expect("the built-in tour");
    let text = |title: &str| {
        let s = tour
            .steps
            .iter()
            .find(|s| s.spec.title == title)
            .unwrap_or_else(|| panic!("a step {title:?}"));
        format!("{} {}", s.spec.caption, s.spec.formula)
    };
    let mut s = session("compass-limping");
    let snap = s.snapshot();
    let plan = planned(&snap).plan.clone().expect("planned");
    let gap = format!("{:.3}", plan.gaps[0].own_gamma_plus);
    assert!(text("Two jumps: F(γ−) off γ+").contains(&gap), "{gap}");
    let rho = format!("{:.3}", plan.zero_dynamics_multiplier);
    assert!(text("The limping cycle walks").contains(&rho), "{rho}");
    assert!(plan.cycle.simulated_return_error < 5e-11);
}

/// While the cycle is planned on its thread, every view is a card that says so: no half-made
/// cycle, no axes fitted to nothing (issue 35); once it is planned the views draw it.
#[test]
fn while_planning_every_view_says_so_and_draws_nothing() {
    let config = orbitscope::scenario::load("compass-limping")
        .unwrap()
        .session_config(true);
    let mut s = orbitscope::shell::Session::new(config.clone());
    let snap = s.snapshot();
    assert!(
        snap.preparing,
        "the limping cycle is planned on a thread of its own"
    );
    let mut app = orbitscope::app::OffscreenApp::new([1280, 720]).unwrap();
    let mut model = orbitscope::app::ui::UiModel::from_config(&config);
    let (rgba, _) = app.render(&mut model, &snap, 0.0).unwrap();
    let dir = std::env::temp_dir().join(format!("orbitscope-planning-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    orbitscope::render::offscreen::write_png(&dir.join("planning.png"), [1280, 720], &rgba)
        .unwrap();
    let draw = app.draw_list();
    assert_eq!(draw.viewports.len(), 5);
    for v in &draw.viewports {
        assert!(
            v.lines.is_empty() && v.shapes.is_empty() && v.planes.is_empty() && v.axes.is_none(),
            "a view draws while planning: {:?}",
            v.rect
        );
    }
    assert_eq!(draw.titles.len(), 5);
    assert!(draw.titles.iter().all(|(_, t)| t == "planning…"));
    s.finish_jobs();
    let snap = s.snapshot();
    assert!(!snap.preparing);
    app.render(&mut model, &snap, 0.0).unwrap();
    let draw = app.draw_list();
    assert!(
        draw.viewports
            .iter()
            .all(|v| !v.lines.is_empty() || !v.shapes.is_empty())
    );
    assert!(draw.titles.iter().all(|(_, t)| t != "planning…"));
    let _ = std::fs::remove_dir_all(&dir);
}
