//! The windowed app under a virtual X server (Xvfb): it starts, renders frames, writes a
//! screenshot of the window's frame and exits 0. `scripts/test.sh` installs `xvfb`.

use std::process::Command;

#[test]
fn app_opens_a_window_renders_and_exits() {
    let have_xvfb = Command::new("sh")
        .args(["-c", "command -v xvfb-run"])
        .output()
        .is_ok_and(|o| o.status.success());
    assert!(
        have_xvfb,
        "xvfb-run not found: install Debian's xvfb and xauth (scripts/test.sh does)"
    );
    let dir = std::env::temp_dir().join(format!("orbitscope-window-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let shot = dir.join("window.png");
    let out = Command::new("xvfb-run")
        .args(["-a", "-s", "-screen 0 1400x900x24"])
        .arg(env!("CARGO_BIN_EXE_orbitscope"))
        .args(["app", "--exit-after-frames", "20", "--screenshot-out"])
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
    // The walker's stance leg is in the picture.
    let leg = orbitscope::render::scene::palette::STANCE_LEG.map(|c| (c * 255.0).round() as u8);
    let n = buf
        .chunks_exact(4)
        .filter(|p| p[0] == leg[0] && p[1] == leg[1] && p[2] == leg[2])
        .count();
    assert!(n > 100, "only {n} stance-leg pixels");
    std::fs::remove_dir_all(&dir).ok();
}
