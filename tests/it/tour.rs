//! The lecture tour: the built-in tour's every step loads, renders, and differs from its
//! neighbours; navigation moves through the steps and restarts the session as each step
//! says; a bad tour file is answered with file:line errors.

use orbitscope::app::tour::{self, TourState};
use orbitscope::app::ui::{UiAction, UiModel};
use std::sync::Arc;

#[test]
fn every_step_of_the_lecture_tour_renders_and_differs_from_its_neighbours() {
    let t = tour::load(None).expect("the built-in tour");
    assert!(t.steps.len() >= 15, "{} steps", t.steps.len());
    let dir = std::env::temp_dir().join(format!("orbitscope-tour-{}", std::process::id()));
    let size = [640, 360];
    let out = tour::export(&t, &dir, size, None, None).expect("export");
    assert_eq!(out.images.len(), t.steps.len());
    let images: Vec<Vec<u8>> = out
        .images
        .iter()
        .map(|p| {
            let (rgb, w, h) = read_png(p);
            assert_eq!((w, h), (size[0], size[1]));
            rgb
        })
        .collect();
    for (k, w) in images.windows(2).enumerate() {
        let differ = w[0]
            .chunks(3)
            .zip(w[1].chunks(3))
            .filter(|(a, b)| a != b)
            .count();
        let share = differ as f64 / (size[0] * size[1]) as f64;
        assert!(
            share > 0.02,
            "steps {} and {} look alike ({:.1} % of the pixels differ)",
            k + 1,
            k + 2,
            100.0 * share
        );
    }
    let index = std::fs::read_to_string(&out.index).unwrap();
    for (k, s) in t.steps.iter().enumerate() {
        assert!(index.contains(&s.spec.title));
        assert!(index.contains(&format!("step-{:02}.png", k + 1)));
    }
    // Reproducible (issue 33): no wall-clock text in the images, so a second export — into a
    // new directory, and again over the first — gives the same bytes, file for file.
    let first: Vec<Vec<u8>> = out
        .images
        .iter()
        .map(|p| std::fs::read(p).unwrap())
        .collect();
    let again = std::env::temp_dir().join(format!("orbitscope-tour-again-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&again);
    let second = tour::export(&t, &again, size, None, None).expect("export again");
    let third = tour::export(&t, &dir, size, None, None).expect("export over the first");
    for ((a_bytes, b), c) in first.iter().zip(&second.images).zip(&third.images) {
        assert!(
            *a_bytes == std::fs::read(b).unwrap(),
            "{} differs between runs",
            b.display()
        );
        assert!(
            *a_bytes == std::fs::read(c).unwrap(),
            "{} differs between runs",
            c.display()
        );
    }
    assert_eq!(
        std::fs::read_to_string(&second.index).unwrap(),
        index,
        "the index differs"
    );
    let _ = std::fs::remove_dir_all(&dir);
    let _ = std::fs::remove_dir_all(&again);
}

#[test]
fn navigation_restarts_the_session_as_each_step_says() {
    let t = Arc::new(tour::load(None).unwrap());
    let mut model = UiModel::new(Default::default(), 1.0);
    model.tour = Some(TourState {
        tour: t.clone(),
        index: 0,
    });
    // Back from the first step: nothing.
    assert!(tour::go(&mut model, -1).is_empty());
    // On: the second step's session, its large view.
    let a = tour::go(&mut model, 1);
    assert!(matches!(&a[0], UiAction::Load(c) if **c == t.steps[1].config));
    assert_eq!(model.maximized, t.steps[1].maximize);
    assert_eq!(model.tour.as_ref().unwrap().index, 1);
    // To the toy: the menu follows.
    let toy = t
        .steps
        .iter()
        .position(|s| s.spec.scenario == "toy")
        .expect("a toy step");
    tour::go(&mut model, toy as isize - 1);
    assert_eq!(model.scenario.name(), "toy");
    // A step with the linearization asks for it and opens the window.
    let lin = t.steps.iter().position(|s| s.spec.linearization).unwrap();
    let k = model.tour.as_ref().unwrap().index as isize;
    let a = tour::go(&mut model, lin as isize - k);
    assert!(model.show_linearization);
    assert!(a.contains(&UiAction::Command(
        orbitscope::seam::Command::ComputeLinearization
    )));
    // Past the last step: nothing.
    let n = t.steps.len() as isize;
    tour::go(&mut model, n);
    assert!(tour::go(&mut model, 1).is_empty());
    assert_eq!(model.tour.as_ref().unwrap().index, t.steps.len() - 1);
}

#[test]
fn a_bad_tour_file_gets_file_and_line() {
    let err = |text: &str| {
        format!(
            "{:#}",
            tour::parse(text, "my-tour.toml", None).expect_err(text)
        )
    };
    let e = err("[[step]]\ntitle = \"a\"\nscenario = \"compass\"\ncolour = 3\n");
    assert!(e.starts_with("my-tour.toml:4:"), "{e}");
    assert!(e.contains("colour"), "{e}");
    let e = err(
        "[[step]]\ntitle = \"a\"\nscenario = \"compass\"\n\n[[step]]\ntitle = \"b\"\nscenario = \"walker\"\n",
    );
    assert!(e.starts_with("my-tour.toml:5: step 2"), "{e}");
    assert!(e.contains("walker"), "{e}");
    let e = err("[[step]]\ntitle = \"a\"\nscenario = \"toy\"\npicture = \"diagram\"\n");
    assert!(
        e.contains("my-tour.toml:1: step 1") && e.contains("diagram"),
        "{e}"
    );
    let e = err("[[step]]\ntitle = \"a\"\nscenario = \"compass\"\nmaximize = \"left\"\n");
    assert!(e.contains("mechanism, phase, 3d"), "{e}");
    let e = err("[[step]]\ntitle = \"a\"\nscenario = \"toy\"\nslope_deg = 3.0\n");
    assert!(e.contains("slope_deg"), "{e}");
    let e = err("title = \"no steps\"\n");
    assert!(e.starts_with("my-tour.toml:"), "{e}");
    let e = err("[[step]]\ntitle = \"a\"\nscenario = \"compass\"\nperturb = \"dq7=1\"\n");
    assert!(e.contains("perturb") && e.contains("dq7"), "{e}");
    let e =
        err("[[step]]\ntitle = \"a\"\nscenario = \"compass\"\naxes = [\"q1\", \"q3\", \"q2\"]\n");
    assert!(e.contains("q3") && e.contains("q1, q̇1, q2, q̇2"), "{e}");
    let e = err("[[step]]\ntitle = \"a\"\nscenario = \"toy\"\naxes = [\"q1\", \"q2\", \"q̇2\"]\n");
    assert!(e.contains("no 3-D view"), "{e}");
    let e = err("[[step]]\ntitle = \"a\"\nscenario = \"compass\"\ncamera = [10.0, 95.0]\n");
    assert!(e.contains("camera") && e.contains("85"), "{e}");
    assert!(tour::load(Some(std::path::Path::new("/no/such/tour.toml"))).is_err());
}

/// A step's camera, axes and section switch reach the view options.
#[test]
fn a_step_sets_the_3d_camera_axes_and_sections() {
    let t = tour::parse(
        "[[step]]\ntitle = \"a\"\nscenario = \"compass\"\n\n[[step]]\ntitle = \"b\"\nscenario = \"compass-limping\"\ncamera = [10.0, 60.0]\naxes = [\"q1\", \"q̇1\", \"q̇2\"]\nsections = false\n",
        "t.toml",
        None,
    )
    .unwrap();
    let mut model = UiModel::new(Default::default(), 1.0);
    tour::show(&t.steps[1], &mut model);
    let cam = model.scene.camera;
    assert!((cam.yaw_rad - 10f32.to_radians()).abs() < 1e-6);
    assert!((cam.pitch_rad - 60f32.to_radians()).abs() < 1e-6);
    assert_eq!(
        model
            .scene
            .axes
            .of(orbitscope::systems::compass::ID, [0, 2, 1]),
        [0, 1, 3]
    );
    let l = model.scene.layers;
    assert!(!l.sections && !l.moving_section && !l.arrows);
    // The next step without them: the default camera and the sections again.
    tour::show(&t.steps[0], &mut model);
    assert_eq!(model.scene.camera, Default::default());
    assert!(model.scene.layers.sections && model.scene.layers.moving_section);
}

/// A PNG's RGB bytes and size.
fn read_png(p: &std::path::Path) -> (Vec<u8>, u32, u32) {
    let decoder = png::Decoder::new(std::io::BufReader::new(
        std::fs::File::open(p).expect("a PNG"),
    ));
    let mut reader = decoder.read_info().unwrap();
    let mut buf = vec![0; reader.output_buffer_size().unwrap()];
    let info = reader.next_frame(&mut buf).unwrap();
    let channels = info.color_type.samples();
    let rgb = buf.chunks(channels).flat_map(|c| c[..3].to_vec()).collect();
    (rgb, info.width, info.height)
}

fn read_rgb(p: &std::path::Path) -> Vec<u8> {
    read_png(p).0
}

/// `tour --export` with GIFs: an animated step gets step-NN.gif (its frame count, size, frames
/// that move, the step's view: the first frame is the step's PNG at the same size), a step
/// held still (`playing = false`) gets none; the index links both.
#[test]
fn export_writes_a_gif_for_each_animated_step() {
    let t = tour::parse(
        "[[step]]\ntitle = \"walks\"\nscenario = \"compass\"\nmaximize = \"phase\"\ntime_s = 0.5\n\n[[step]]\ntitle = \"still\"\nscenario = \"toy\"\nplaying = false\n",
        "t.toml",
        None,
    )
    .unwrap();
    let dir = std::env::temp_dir().join(format!("orbitscope-tour-gif-{}", std::process::id()));
    let gif = tour::GifSpec {
        seconds: 1.0,
        fps: 8,
        size: [320, 180],
    };
    let out = tour::export(&t, &dir, [320, 180], Some(gif), None).expect("export");
    assert_eq!(out.gifs, [dir.join("step-01.gif")]);
    assert!(!dir.join("step-02.gif").exists());
    let index = std::fs::read_to_string(&out.index).unwrap();
    assert!(
        index.contains("(step-01.gif)") && !index.contains("step-02.gif"),
        "{index}"
    );
    let mut opts = gif::DecodeOptions::new();
    opts.set_color_output(gif::ColorOutput::RGBA);
    let mut dec = opts
        .read_info(std::fs::File::open(dir.join("step-01.gif")).unwrap())
        .unwrap();
    assert_eq!((dec.width(), dec.height()), (320, 180));
    let mut frames = Vec::new();
    while let Some(f) = dec.read_next_frame().unwrap() {
        frames.push(f.buffer.to_vec());
    }
    assert_eq!(frames.len(), 8);
    let differ = |a: &[u8], b: &[u8]| a.iter().zip(b).filter(|(x, y)| x != y).count();
    assert!(differ(&frames[0], &frames[7]) > 500, "the walker moves");
    // The GIF shows the step's view: its first frame (t = time_s) is the PNG, up to the
    // GIF's 256 colours.
    let png = read_rgb(&dir.join("step-01.png"));
    let close = png
        .chunks(3)
        .zip(frames[0].chunks(4))
        .filter(|(a, b)| (0..3).all(|i| (a[i] as i32 - b[i] as i32).abs() < 24))
        .count();
    assert!(
        close as f64 > 0.97 * (320 * 180) as f64,
        "{close} of {} pixels as in the PNG",
        320 * 180
    );
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn every_step_looks_the_same_whatever_was_shown_before() {
    // Issue 35: a step sets its whole scene. Each step as the export makes it (a fresh session
    // and view) against the app's path — one session and one view model, every step shown in
    // order and then in reverse order, each after all the others.
    let t = tour::load(None).unwrap();
    let size = [480, 270];
    let dir = std::env::temp_dir().join(format!("orbitscope-tour-order-{}", std::process::id()));
    let fresh: Vec<Vec<u8>> = tour::export(&t, &dir, size, None, None)
        .unwrap()
        .images
        .iter()
        .map(|p| read_png(p).0)
        .collect();
    let mut app = orbitscope::app::OffscreenApp::new(size).unwrap();
    let mut session = orbitscope::shell::Session::new(t.steps[0].config.clone());
    let mut model = UiModel::from_config(&t.steps[0].config);
    // As the app starts a tour: every configuration it uses prepared at once.
    for a in tour::start(
        TourState {
            tour: Arc::new(t.clone()),
            index: 0,
        },
        &mut model,
    ) {
        if let UiAction::Command(c @ orbitscope::seam::Command::Prepare(_)) = a {
            session.apply(c);
        }
    }
    // The tour once its plans are ready (until then its band counts them: a line the export,
    // which plans each step on its own, does not show).
    session.finish_all_jobs();
    let [ready, total] = session.snapshot().prepared.expect("the tour's Prepare");
    assert_eq!(ready, total, "every prepared configuration planned");
    let n = t.steps.len();
    let shared = Arc::new(t.clone());
    let mut wrong = Vec::new();
    for (pass, k) in (0..n)
        .map(|k| ("in order", k))
        .chain((0..n).rev().map(|k| ("in reverse", k)))
    {
        let step = &t.steps[k];
        let mut commands = Vec::new();
        for a in tour::show(step, &mut model) {
            match a {
                UiAction::Load(c) => session.apply(orbitscope::seam::Command::Load(c)),
                UiAction::Command(c) => commands.push(c),
                other => panic!("a tour step asked for {other:?}"),
            }
        }
        model.tour = Some(TourState {
            tour: shared.clone(),
            index: k,
        });
        let snap = orbitscope::app::advance_to(&mut session, &commands, step.spec.time_s).unwrap();
        app.render(&mut model, &snap, step.spec.time_s).unwrap();
        let (rgba, _) = app
            .render(&mut model, &snap, step.spec.time_s + 1.0)
            .unwrap();
        let rgb: Vec<u8> = rgba.chunks(4).flat_map(|p| [p[0], p[1], p[2]]).collect();
        let differ = rgb
            .chunks(3)
            .zip(fresh[k].chunks(3))
            .filter(|(a, b)| a != b)
            .count();
        if differ > 0 {
            let name = format!("step-{:02}-{}.png", k + 1, pass.replace(' ', "-"));
            orbitscope::render::offscreen::write_png(&dir.join(&name), size, &rgba).unwrap();
            wrong.push(format!(
                "step {} {pass}: {differ} pixels differ ({})",
                k + 1,
                dir.join(name).display()
            ));
        }
    }
    assert!(
        wrong.is_empty(),
        "steps that depend on what came before:\n{}",
        wrong.join("\n")
    );
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn the_caption_band_hides_no_view() {
    use orbitscope::render::scene::{CAPTION_BAND_PT, Layout};
    for [w, h] in [[1280, 720], [1920, 1080]] {
        for ppp in [1.0, 1.5] {
            for maximized in [None, Some(0), Some(2), Some(4)] {
                let l = Layout::with_caption_band(w, h, ppp, CAPTION_BAND_PT).maximize(maximized);
                let c = l.caption;
                assert!(c.w > 0.0 && c.h >= (CAPTION_BAND_PT * ppp).min(h as f32 / 3.0) - 1.0);
                // The band lies inside the target, above the status bar.
                assert!(c.y + c.h <= h as f32 && c.x + c.w <= w as f32 + 0.5);
                for v in l.views().iter().filter(|v| v.w > 0.0) {
                    let overlap_x = v.x < c.x + c.w && c.x < v.x + v.w;
                    let overlap_y = v.y < c.y + c.h && c.y < v.y + v.h;
                    assert!(
                        !(overlap_x && overlap_y),
                        "{w}×{h} at {ppp}, {maximized:?}: view {v:?} reaches into the caption {c:?}"
                    );
                }
            }
        }
    }
}

/// The colour a caption would call `c`: grey (and black) by saturation, else by hue.
fn colour_name(c: [f32; 4]) -> &'static str {
    let [r, g, b] = [c[0], c[1], c[2]];
    let (max, min) = (r.max(g).max(b), r.min(g).min(b));
    if max - min < 0.15 {
        return if max < 0.25 { "black" } else { "grey" };
    }
    let d = max - min;
    let h = if max == r {
        60.0 * ((g - b) / d).rem_euclid(6.0)
    } else if max == g {
        60.0 * ((b - r) / d + 2.0)
    } else {
        60.0 * ((r - g) / d + 4.0)
    };
    match h {
        h if !(15.0..345.0).contains(&h) => "red",
        h if h < 45.0 => "orange",
        h if h < 70.0 => "yellow",
        h if h < 165.0 => "green",
        h if h < 195.0 => "teal",
        h if h < 260.0 => "blue",
        _ => "purple",
    }
}

#[test]
fn every_caption_says_what_its_step_computes_and_shows() {
    use orbitscope::render::axes::Mark;
    use orbitscope::systems::SnapshotFrames;
    use orbitscope::systems::linkage::frame::LinkageFrame;
    let t = tour::load(None).unwrap();
    let mut app = orbitscope::app::OffscreenApp::new([1280, 720]).unwrap();
    let step = |title: &str| {
        t.steps
            .iter()
            .find(|s| s.spec.title == title)
            .unwrap_or_else(|| panic!("a step {title:?}"))
    };
    let snap_of = |s: &tour::TourStep| {
        orbitscope::app::advance_to(
            &mut orbitscope::shell::Session::new(s.config.clone()),
            &s.commands,
            0.0,
        )
        .unwrap()
    };
    let says = |s: &tour::TourStep, what: &str| {
        let text = format!("{} {}", s.spec.caption, s.spec.formula);
        assert!(
            text.contains(what),
            "step {:?} should say {what:?}: {text}",
            s.spec.title
        );
    };
    // The colours a caption names are those of entries in the legends of the views it shows
    // (the one maximized, else all; a dashed line where it names dashes).
    for s in &t.steps {
        let snap = snap_of(s);
        let mut model = UiModel::from_config(&s.config);
        let _ = tour::show(s, &mut model);
        let _ = app.compose(&mut model, &snap, 0.0);
        let entries: Vec<_> = app
            .draw_list()
            .viewports
            .iter()
            .filter(|v| v.rect.w > 0.0)
            .flat_map(|v| {
                let a = v.axes.iter().flat_map(|a| a.legend.iter());
                a.chain(v.axes3d.iter().flat_map(|a| a.legend.iter()))
            })
            .cloned()
            .collect();
        let named: Vec<(&str, Mark)> = entries
            .iter()
            .map(|e| (colour_name(e.color), e.mark))
            .collect();
        let words = s.spec.caption.to_lowercase();
        for w in words.split(|c: char| !c.is_alphanumeric()) {
            let ok = match w {
                "blue" | "red" | "orange" | "yellow" | "green" | "grey" | "purple" | "teal" => {
                    named.iter().any(|(n, _)| *n == w)
                }
                "dashed" | "dashes" => named.iter().any(|(_, m)| *m == Mark::Dashed),
                _ => true,
            };
            assert!(
                ok,
                "step {:?} names {w:?}, which none of its legends shows: {:?}",
                s.spec.title,
                entries
                    .iter()
                    .map(|e| (&e.name, colour_name(e.color)))
                    .collect::<Vec<_>>()
            );
        }
    }
    // The numbers quoted are the computed ones.
    let transverse = step("Transverse coordinates x⊥ = [I, y, ẏ]");
    let w = snap_of(transverse).walker().clone();
    let g = w.gait.as_ref().unwrap();
    assert!(
        g.multipliers.iter().any(|m| m[1].abs() > 0.1),
        "a complex pair"
    );
    says(transverse, &format!("|λ| = {:.2}", g.spectral_radius));
    says(transverse, &format!("δq̇1 = {} rad/s", w.perturbation[1]));
    let lqr = step("Orbital stabilization past period doubling");
    says(
        lqr,
        &format!(
            "ψ = {:.1}°",
            snap_of(lqr).walker().params.slope_rad.to_degrees()
        ),
    );
    let stick = step("The devil stick's propeller motion");
    let sf = snap_of(stick);
    let cycle = sf.stick().unwrap().cycle.clone().unwrap();
    says(stick, &format!("T = {:.2} s", cycle.period_s));
    says(stick, "once per revolution (at φ = 2π");
    for (title, rate, what) in [
        ("A planned cycle: the torso biped", "ρ = ", "0.1 rad/s"),
        (
            "Two impacts per step: the kneed walker",
            "factor ",
            "0.05 rad/s",
        ),
    ] {
        let s = step(title);
        let snap = snap_of(s);
        let f = snap.frame::<LinkageFrame>().unwrap();
        says(
            s,
            &format!("{rate}{:.2}", f.gait.as_ref().unwrap().spectral_radius),
        );
        says(s, &format!("{what} off"));
        assert_eq!(
            f.perturbation[1],
            what[..what.find(' ').unwrap()].parse::<f64>().unwrap()
        );
    }
}
