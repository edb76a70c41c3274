//! The windowed app under a virtual X server (Xvfb): it starts, renders frames, writes a
//! screenshot of the window's frame and exits 0. `scripts/test.sh` installs `xvfb`.

use std::process::Command;

/// Runs the app under Xvfb with `args`, returns how many pixels of the window's last frame
/// have the colour `rgba`.
fn window_pixels(name: &str, args: &[&str], rgba: [f32; 4]) -> usize {
    let have_xvfb = Command::new("sh")
        .args(["-c", "command -v xvfb-run"])
        .output()
        .is_ok_and(|o| o.status.success());
    assert!(
        have_xvfb,
        "xvfb-run not found: install Debian's xvfb and xauth (scripts/test.sh does)"
    );
    let dir = std::env::temp_dir().join(format!("orbitscope-window-{name}-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let shot = dir.join("window.png");
    let out = Command::new("xvfb-run")
        .args(["-a", "-s", "-screen 0 1400x900x24"])
        .arg(env!("CARGO_BIN_EXE_orbitscope"))
        .arg("app")
        .args(args)
        .arg("--screenshot-out")
        .arg(&shot)
        .env_remove("WAYLAND_DISPLAY")
        .output()
        .expect("xvfb-run runs");
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "app failed: {stderr}");
    let decoder = png::Decoder::new(std::io::BufReader::new(
        std::fs::File::open(&shot).expect("screenshot written"),
    ));
    let mut reader = decoder.read_info().unwrap();
    let (w, h) = (reader.info().width, reader.info().height);
    assert!(w >= 640 && h >= 400, "{w}x{h}");
    let mut buf = vec![0; reader.output_buffer_size().unwrap()];
    reader.next_frame(&mut buf).unwrap();
    let c = rgba.map(|c| (c * 255.0).round() as u8);
    let n = buf
        .chunks_exact(4)
        .filter(|p| p[0] == c[0] && p[1] == c[1] && p[2] == c[2])
        .count();
    std::fs::remove_dir_all(&dir).ok();
    n
}

#[test]
fn app_opens_a_window_renders_and_exits() {
    // The walker's stance leg is in the picture.
    let n = window_pixels(
        "compass",
        &["--exit-after-frames", "20"],
        orbitscope::render::scene::palette::STANCE_LEG,
    );
    assert!(n > 100, "only {n} stance-leg pixels");
}

#[test]
fn app_opens_the_devil_stick() {
    // The worker plans the cycle first (about half a second): enough frames for the stick to
    // arrive.
    let n = window_pixels(
        "stick",
        &["--scenario", "devil-stick", "--exit-after-frames", "150"],
        orbitscope::render::scene::palette::STICK,
    );
    assert!(n > 100, "only {n} stick pixels");
}
