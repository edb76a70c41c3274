//! Vector figures: a plot (the command line's sweep and basin) and the app's 2-D views as SVG,
//! parsed back: the curves' points where the data put them on the figure's own axes (the plot
//! area's clip rectangle and range; a view's axes), tick labels at their values, the names,
//! legends and titles as text; the command line's `--svg` options and their errors.

use std::collections::HashMap;
use std::process::Command;

use orbitscope::figure::plot::{PlotSpec, Raster, Series, Style, render_plot_svg};
use orbitscope::render::axes::data_to_px;
use orbitscope::seam::SessionConfig;
use orbitscope::shell::Session;
use orbitscope::systems::SnapshotFrames;
use svg::parser::Event;

/// The elements of an SVG: (tag, attributes) in order, and the texts with their element's
/// attributes.
struct Parsed {
    tags: Vec<(String, HashMap<String, String>)>,
    texts: Vec<(String, HashMap<String, String>)>,
}

fn parse(text: &str) -> Parsed {
    let mut tags = Vec::new();
    let mut texts = Vec::new();
    let mut last_text_attrs = None;
    for e in svg::read(text).expect("an SVG") {
        match e {
            Event::Tag(name, kind, attrs) => {
                let a: HashMap<String, String> = attrs
                    .iter()
                    .map(|(k, v)| (k.clone(), v.to_string()))
                    .collect();
                if name == "text" && kind == svg::node::element::tag::Type::Start {
                    last_text_attrs = Some(a.clone());
                }
                tags.push((name.to_string(), a));
            }
            Event::Text(t) => {
                if let Some(a) = last_text_attrs.take() {
                    texts.push((t.to_string(), a));
                }
            }
            _ => {}
        }
    }
    Parsed { tags, texts }
}

fn num(a: &HashMap<String, String>, k: &str) -> f64 {
    a.get(k)
        .unwrap_or_else(|| panic!("no {k} in {a:?}"))
        .parse()
        .unwrap()
}

fn points(a: &HashMap<String, String>) -> Vec<(f64, f64)> {
    a["points"]
        .split(' ')
        .map(|p| {
            let (x, y) = p.split_once(',').unwrap();
            (x.parse().unwrap(), y.parse().unwrap())
        })
        .collect()
}

fn rgb(c: [f32; 4]) -> String {
    let b = |v: f32| (v.clamp(0.0, 1.0) * 255.0).round() as u8;
    format!("rgb({},{},{})", b(c[0]), b(c[1]), b(c[2]))
}

#[test]
fn a_plot_as_svg_has_its_curve_where_the_data_put_it() {
    let data: Vec<[f64; 2]> = (0..=20)
        .map(|k| {
            let x = k as f64 * 0.1;
            [x, x * x]
        })
        .collect();
    let color = [0.1, 0.3, 0.8, 1.0];
    let spec = PlotSpec {
        title: "a parabola".into(),
        x_label: "x (m)".into(),
        y_label: "y (m²)".into(),
        x_range: [0.0, 2.0],
        y_range: [-0.5, 4.5],
        series: vec![Series {
            name: "y = x²".into(),
            color,
            style: Style::Line(2.0),
            parts: vec![data.clone()],
        }],
        raster: Some(Raster {
            cells: vec![vec![0, 1], vec![1, 1]],
            colors: vec![[0.9, 0.2, 0.2, 1.0], [0.2, 0.9, 0.2, 1.0]],
            names: vec!["red class".into(), "green class".into()],
        }),
        legend_order: None,
    };
    let dir = std::env::temp_dir().join(format!("orbitscope-svg-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("plot.svg");
    render_plot_svg(&spec, [800, 500], &path).unwrap();
    let p = parse(&std::fs::read_to_string(&path).unwrap());
    // The plot area: the clip path's rectangle.
    let clip = p
        .tags
        .iter()
        .skip_while(|(n, _)| n != "clipPath")
        .find(|(n, _)| n == "rect")
        .map(|(_, a)| a.clone())
        .expect("a clip rectangle");
    let (x, y, w, h) = (
        num(&clip, "x"),
        num(&clip, "y"),
        num(&clip, "width"),
        num(&clip, "height"),
    );
    let to_px = |q: [f64; 2]| (x + q[0] / 2.0 * w, y + (1.0 - (q[1] + 0.5) / 5.0) * h);
    let curve = p
        .tags
        .iter()
        .find(|(n, a)| n == "polyline" && a.get("stroke") == Some(&rgb(color)))
        .map(|(_, a)| points(a))
        .expect("the series' polyline");
    assert_eq!(curve.len(), data.len());
    for (q, v) in data.iter().zip(&curve) {
        let e = to_px(*q);
        assert!(
            (e.0 - v.0).abs() < 0.02 && (e.1 - v.1).abs() < 0.02,
            "{q:?} drawn at {v:?}, expected {e:?}"
        );
    }
    // Both raster classes are filled, each once per run of equal cells: 3 polygons.
    let cells = p
        .tags
        .iter()
        .filter(|(n, a)| {
            n == "polygon"
                && [rgb([0.9, 0.2, 0.2, 1.0]), rgb([0.2, 0.9, 0.2, 1.0])]
                    .contains(a.get("fill").unwrap())
        })
        .count();
    assert_eq!(cells, 3);
    // The texts: title, axis names, legend entries, and tick labels at their values.
    let names: Vec<&str> = p.texts.iter().map(|(t, _)| t.as_str()).collect();
    for want in [
        "a parabola",
        "x (m)",
        "y (m²)",
        "y = x²",
        "red class",
        "green class",
    ] {
        assert!(names.contains(&want), "{want} in {names:?}");
    }
    let one = p
        .texts
        .iter()
        .find(|(t, a)| t == "1.0" && a.get("text-anchor").map(String::as_str) == Some("middle"))
        .expect("the x tick 1.0");
    assert!((num(&one.1, "x") - (x + 0.5 * w)).abs() < 0.02);
}

#[test]
fn a_view_as_svg_is_its_data_on_its_axes_with_its_title() {
    let mut s = Session::new(SessionConfig {
        scenario: orbitscope::registry::scenario("compass").unwrap(),
        playing: true,
        ..SessionConfig::default()
    });
    s.finish_jobs();
    for _ in 0..60 {
        s.simulate(1.0 / 60.0);
    }
    let snap = s.snapshot();
    let mut app = orbitscope::app::frame::OffscreenApp::new([1280, 720]).unwrap();
    let mut model = orbitscope::app::ui::UiModel::from_config(&SessionConfig::default());
    let (_, layout) = app.render(&mut model, &snap, 1.0).unwrap();
    let draw = app.draw_list();
    assert_eq!(
        orbitscope::figure::svg::plot_view_names(draw, &layout),
        ["phase", "multipliers", "bottom-right"]
    );
    let doc = orbitscope::figure::svg::frame_view_svg(draw, &layout, "phase").unwrap();
    let p = parse(&doc.to_string());
    // The view as drawn: its viewport, its axes' mapping.
    let v = draw
        .viewports
        .iter()
        .find(|v| {
            v.frame
                .is_some_and(|f| f.x == layout.phase.x && f.y == layout.phase.y)
        })
        .unwrap();
    let origin = v.frame.unwrap();
    let g = snap.walker().gait.clone().unwrap();
    let cycle_q1 = p
        .tags
        .iter()
        .filter(|(n, a)| {
            n == "polyline"
                && a.get("stroke") == Some(&rgb(orbitscope::render::scene::palette::CYCLE_Q1))
        })
        .map(|(_, a)| points(a))
        .max_by_key(|pts| pts.len())
        .expect("the cycle's (q1, q̇1) polyline");
    assert_eq!(cycle_q1.len(), g.cycle.len());
    for (x, pt) in g.cycle.iter().zip(&cycle_q1) {
        let (px, py) = data_to_px(v, x[0], x[1]).unwrap();
        let (ex, ey) = ((px - origin.x) as f64, (py - origin.y) as f64);
        assert!(
            (ex - pt.0).abs() < 0.02 && (ey - pt.1).abs() < 0.02,
            "(q1, q̇1) = ({}, {}) drawn at {pt:?}, expected ({ex}, {ey})",
            x[0],
            x[1]
        );
    }
    let texts: Vec<&str> = p.texts.iter().map(|(t, _)| t.as_str()).collect();
    for want in [
        "combined phase portrait",
        "q1, q2 (rad)",
        "q̇1, q̇2 (rad/s)",
        "cycle (q1, q̇1)",
        "reset (jump)",
    ] {
        assert!(texts.contains(&want), "{want} in {texts:?}");
    }
    // Every x tick label sits at its value on the view's axis.
    let axes = v.axes.as_ref().unwrap();
    for (t, label) in &axes.x_ticks {
        let (px, _) = data_to_px(v, *t, axes.y.range[0]).unwrap();
        let at = p
            .texts
            .iter()
            .find(|(s, _)| s == label)
            .unwrap_or_else(|| panic!("tick {label}"));
        assert!((num(&at.1, "x") - (px - origin.x) as f64).abs() < 0.02);
    }
    // The mechanism and the 3-D view are not plots.
    let e = orbitscope::figure::svg::frame_view_svg(draw, &layout, "3d").unwrap_err();
    assert!(format!("{e:#}").contains("not a 2-D plot"), "{e:#}");
}

fn orbitscope_cli(args: &[&str]) -> (i32, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_orbitscope"))
        .args(args)
        .env("NODEVICE_SELECT", "1")
        .output()
        .unwrap();
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stdout).into(),
        String::from_utf8_lossy(&out.stderr).into(),
    )
}

#[test]
fn the_command_lines_svg_options_write_figures_and_refuse_what_is_not_a_plot() {
    let dir = std::env::temp_dir().join(format!("orbitscope-svg-cli-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let f = |n: &str| dir.join(n).display().to_string();
    let (code, _, err) = orbitscope_cli(&[
        "sweep",
        "compass",
        "--slope-deg",
        "2:3:6",
        "--svg",
        &f("sweep.svg"),
    ]);
    assert_eq!(code, 0, "{err}");
    let p = parse(&std::fs::read_to_string(f("sweep.svg")).unwrap());
    let texts: Vec<&str> = p.texts.iter().map(|(t, _)| t.as_str()).collect();
    assert!(texts.contains(&"period 1, stable"), "{texts:?}");
    assert!(texts.contains(&"slope ψ (degrees)"), "{texts:?}");
    let (code, _, err) = orbitscope_cli(&[
        "basin",
        "compass",
        "--grid",
        "8",
        "--max-steps",
        "5",
        "--svg",
        &f("basin.svg"),
    ]);
    assert_eq!(code, 0, "{err}");
    assert!(
        parse(&std::fs::read_to_string(f("basin.svg")).unwrap())
            .tags
            .iter()
            .any(|(n, _)| n == "polygon")
    );
    let (code, _, err) = orbitscope_cli(&[
        "screenshot",
        "--scenario",
        "toy",
        "--time-s",
        "1",
        "--out",
        &f("toy.png"),
        "--svg",
        &f("toy.svg"),
        "--svg-view",
        "phase",
    ]);
    assert_eq!(code, 0, "{err}");
    assert!(
        std::fs::read_to_string(f("toy.svg"))
            .unwrap()
            .contains("<polyline")
    );
    // Views that are not 2-D plots, and names that are no view.
    for (view, why) in [("3d", "not a 2-D plot"), ("left", "mechanism, phase, 3d")] {
        let (code, _, err) = orbitscope_cli(&[
            "screenshot",
            "--time-s",
            "0.5",
            "--out",
            &f("c.png"),
            "--svg",
            &f("c.svg"),
            "--svg-view",
            view,
        ]);
        assert_eq!(code, 1, "{view}");
        assert!(err.contains(why), "{view}: {err}");
    }
}

/// The text boxes of an SVG as a real renderer lays them out (resvg's usvg, with the DejaVu
/// Sans the figures name, from `assets/fonts/`), in canvas px: (text, box [x0, y0, x1, y1]).
/// A text and its box [x0, y0, x1, y1], px.
type TextBox = (String, [f32; 4]);

fn laid_out_texts(svg_text: &str) -> (Vec<TextBox>, [f32; 2], resvg::tiny_skia::Pixmap) {
    let resolver = resvg::usvg::FontdbResolver::new(|| {
        let mut db = resvg::usvg::fontdb::Database::new();
        db.load_font_data(
            std::fs::read(concat!(
                env!("CARGO_MANIFEST_DIR"),
                "/assets/fonts/DejaVuSans.ttf"
            ))
            .expect("the shipped font"),
        );
        db.set_sans_serif_family("DejaVu Sans");
        db
    });
    let tree = resvg::usvg::Tree::from_str(
        svg_text,
        &resvg::usvg::Options::default(),
        &resvg::usvg::Resolvers {
            font: &resolver,
            ..Default::default()
        },
    )
    .expect("resvg parses the figure");
    fn walk(g: &resvg::usvg::Group, out: &mut Vec<TextBox>) {
        for n in g.children() {
            match n {
                resvg::usvg::Node::Group(g) => walk(g, out),
                resvg::usvg::Node::Text(t) => {
                    let b = t.abs_bounding_box();
                    let s: String = t.chunks().iter().map(|c| c.text()).collect();
                    out.push((s, [b.left(), b.top(), b.right(), b.bottom()]));
                }
                _ => {}
            }
        }
    }
    let mut texts = Vec::new();
    walk(tree.root(), &mut texts);
    let size = tree.size();
    let mut pixmap =
        resvg::tiny_skia::Pixmap::new(size.width() as u32, size.height() as u32).expect("a canvas");
    resvg::render(
        &tree,
        resvg::tiny_skia::Transform::default(),
        &mut pixmap.as_mut(),
    );
    (texts, [size.width(), size.height()], pixmap)
}

fn overlap(a: &[f32; 4], b: &[f32; 4]) -> bool {
    a[0] < b[2] && b[0] < a[2] && a[1] < b[3] && b[1] < a[3]
}

/// Issue 33: the sweep's figure rendered by resvg (which, like rsvg-convert, ignores
/// `dominant-baseline`): every text inside the canvas, no two texts on each other — the title
/// clear of the y-axis name — each text really inked, and the title and the y-axis name at the
/// heights the PNG has them (its rows of dark pixels above the plot).
#[test]
fn the_sweep_figure_renders_its_texts_apart_and_inside_in_resvg() {
    let dir = std::env::temp_dir().join(format!("orbitscope-svg-resvg-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let out = Command::new(env!("CARGO_BIN_EXE_orbitscope"))
        .current_dir(&dir)
        .args([
            "sweep",
            "compass",
            "--slope-deg",
            "2:4.8:9",
            "--transient",
            "30",
            "--keep",
            "8",
            "--svg",
            "s.svg",
            "--png",
            "s.png",
        ])
        .output()
        .expect("runs");
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let text = std::fs::read_to_string(dir.join("s.svg")).unwrap();
    assert!(
        !text.contains("dominant-baseline"),
        "viewer-dependent placement"
    );
    let (texts, [w, h], pixmap) = laid_out_texts(&text);
    assert!(texts.len() > 10, "{texts:?}");
    for (s, b) in &texts {
        assert!(
            b[0] >= 0.0 && b[1] >= 0.0 && b[2] <= w && b[3] <= h,
            "{s:?} at {b:?} leaves the {w}x{h} canvas"
        );
        // Inked: some pixel inside the box is dark.
        let inked = (b[1].floor() as u32..b[3].ceil() as u32).any(|y| {
            (b[0].floor() as u32..b[2].ceil() as u32).any(|x| {
                pixmap
                    .pixel(x.min(w as u32 - 1), y.min(h as u32 - 1))
                    .is_some_and(|p| p.alpha() > 128 && p.red() < 120)
            })
        });
        assert!(inked, "{s:?} not drawn");
    }
    for (i, (sa, a)) in texts.iter().enumerate() {
        for (sb, b) in &texts[i + 1..] {
            assert!(!overlap(a, b), "{sa:?} {a:?} overlaps {sb:?} {b:?}");
        }
    }
    let find = |needle: &str| {
        texts
            .iter()
            .find(|(s, _)| s.contains(needle))
            .unwrap_or_else(|| panic!("no text {needle:?} in {texts:?}"))
            .1
    };
    let title = find("bifurcation diagram");
    let y_name = find("inter-leg angle");
    assert!(
        title[3] < y_name[1],
        "title {title:?} above the y name {y_name:?}"
    );
    // The PNG: bands of rows with dark pixels above the plot's frame.
    let decoder = png::Decoder::new(std::io::BufReader::new(
        std::fs::File::open(dir.join("s.png")).unwrap(),
    ));
    let mut reader = decoder.read_info().unwrap();
    let mut buf = vec![0; reader.output_buffer_size().unwrap()];
    let info = reader.next_frame(&mut buf).unwrap();
    let channels = info.line_size / info.width as usize;
    let dark_row = |y: usize| {
        (0..info.width as usize).any(|x| {
            let p = &buf[y * info.line_size + x * channels..];
            p[0] < 100 && p[1] < 100 && p[2] < 100
        })
    };
    let mut bands: Vec<(usize, usize)> = Vec::new();
    for y in 0..(y_name[3] as usize + 6) {
        if dark_row(y) {
            match bands.last_mut() {
                Some(b) if b.1 + 1 == y => b.1 = y,
                _ => bands.push((y, y)),
            }
        }
    }
    assert!(
        bands.len() >= 2,
        "PNG rows with text above the plot: {bands:?}"
    );
    for (band, svg_box, what) in [(bands[0], title, "title"), (bands[1], y_name, "y name")] {
        assert!(
            (band.0 as f32 - svg_box[1]).abs() <= 4.0 && (band.1 as f32 - svg_box[3]).abs() <= 4.0,
            "the {what}: PNG rows {band:?}, SVG box {svg_box:?}"
        );
    }
    assert!(
        bands[0].1 + 4 < bands[1].0,
        "the PNG's title runs into the y name: {bands:?}"
    );
    let _ = std::fs::remove_dir_all(&dir);
}
