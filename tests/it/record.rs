//! `orbitscope record` (issue 17.2): offscreen, deterministic animation export — a looping GIF
//! with the frame count, size and delay asked for and frames that differ, a directory of PNGs
//! identical from run to run, MP4 through ffmpeg when it is installed (and a clear error saying
//! how to install it when not), and clear errors for bad options.

use std::process::Command;

fn orbitscope(args: &[&str]) -> (i32, String, String) {
    // In the temporary directory: a relative --out never lands in the repository.
    let out = Command::new(env!("CARGO_BIN_EXE_orbitscope"))
        .args(args)
        .current_dir(std::env::temp_dir())
        .output()
        .expect("binary runs");
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

fn dir(name: &str) -> std::path::PathBuf {
    let d = std::env::temp_dir().join(format!("orbitscope-record-{name}-{}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d
}

#[test]
fn a_gif_has_the_frames_size_and_delay_asked_for_and_they_move() {
    let d = dir("gif");
    let out = d.join("wheel.gif");
    let (code, stdout, err) = orbitscope(&[
        "record",
        "--scenario",
        "rimless-wheel",
        "--seconds",
        "1",
        "--fps",
        "10",
        "--size",
        "320x200",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{err}");
    assert!(stdout.contains("10 frames of 320x200 px"), "{stdout}");
    let mut opts = gif::DecodeOptions::new();
    opts.set_color_output(gif::ColorOutput::RGBA);
    let mut dec = opts
        .read_info(std::fs::File::open(&out).unwrap())
        .expect("a GIF");
    assert_eq!((dec.width(), dec.height()), (320, 200));
    let mut frames: Vec<Vec<u8>> = Vec::new();
    while let Some(f) = dec.read_next_frame().unwrap() {
        assert_eq!(f.delay, 10, "1/10 s per frame");
        assert_eq!((f.width, f.height), (320, 200));
        frames.push(f.buffer.to_vec());
    }
    assert_eq!(frames.len(), 10);
    // The wheel rolls: the first and last frames differ, and so do neighbours.
    let differ = |a: &[u8], b: &[u8]| a.iter().zip(b).filter(|(x, y)| x != y).count();
    assert!(differ(&frames[0], &frames[9]) > 1000);
    assert!(differ(&frames[4], &frames[5]) > 100);
    std::fs::remove_dir_all(&d).ok();
}

#[test]
fn a_png_directory_is_the_same_from_run_to_run() {
    let d = dir("png");
    let read = |sub: &str| -> Vec<Vec<u8>> {
        let out = d.join(sub);
        let (code, _, err) = orbitscope(&[
            "record",
            "--seconds",
            "0.5",
            "--fps",
            "8",
            "--size",
            "256x160",
            "--out",
            &format!("{}/", out.display()),
        ]);
        assert_eq!(code, 0, "{err}");
        (0..4)
            .map(|k| std::fs::read(out.join(format!("frame_{k:05}.png"))).unwrap())
            .collect()
    };
    let (a, b) = (read("a"), read("b"));
    assert_eq!(a, b, "deterministic frames");
    assert_ne!(a[0], a[3], "the walker moves");
    assert!(!d.join("a").join("frame_00004.png").exists(), "4 frames");
    std::fs::remove_dir_all(&d).ok();
}

#[test]
fn mp4_needs_ffmpeg_and_says_how_to_get_it() {
    let d = dir("mp4");
    let out = d.join("walk.mp4");
    let (code, stdout, err) = orbitscope(&[
        "record",
        "--seconds",
        "0.5",
        "--fps",
        "10",
        "--size",
        "320x200",
        "--out",
        out.to_str().unwrap(),
    ]);
    let have_ffmpeg = Command::new("ffmpeg")
        .arg("-version")
        .output()
        .is_ok_and(|o| o.status.success());
    if have_ffmpeg {
        assert_eq!(code, 0, "{err}");
        assert!(stdout.contains("5 frames"), "{stdout}");
        assert!(std::fs::metadata(&out).unwrap().len() > 1000);
    } else {
        assert_eq!(code, 1);
        assert!(
            err.contains("needs ffmpeg") && err.contains("apt-get install ffmpeg"),
            "{err}"
        );
    }
    std::fs::remove_dir_all(&d).ok();
}

#[test]
fn bad_options_are_clear_errors() {
    for (args, says) in [
        (
            vec!["--fps", "0", "--out", "x.gif"],
            "--fps must lie in 1..=60",
        ),
        (
            vec!["--fps", "61", "--out", "x.gif"],
            "--fps must lie in 1..=60",
        ),
        (
            vec!["--seconds", "0", "--out", "x.gif"],
            "--seconds must lie in (0, 600]",
        ),
        (
            vec!["--out", "x.txt"],
            "--out must be a .gif or .mp4 file or a directory",
        ),
        (
            vec!["--size", "10x10", "--out", "x.gif"],
            "--size sides must lie in 16..=8192",
        ),
        (
            vec![
                "--scenario",
                "toy",
                "--picture",
                "diagram",
                "--out",
                "x.gif",
            ],
            "has no picture \"diagram\"",
        ),
    ] {
        let mut a = vec!["record"];
        a.extend(args.iter().copied());
        let (code, _, err) = orbitscope(&a);
        assert_eq!(code, 1, "{args:?}: {err}");
        assert!(err.contains(says), "{args:?}: {err}");
        assert!(!err.contains("panicked"), "{err}");
    }
}
