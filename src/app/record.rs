//! `orbitscope record`: the app's frames over a stretch of simulated time, rendered offscreen
//! and written as an animated GIF (the `gif` crate), an MP4 (through ffmpeg, when installed) or
//! a directory of numbered PNGs — for slides. Deterministic: the session advances in the app's
//! 60 Hz ticks from its start, each frame at t0 + k / fps, exactly as `orbitscope screenshot
//! --time-s` would draw it.

use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::Instant;

use anyhow::{Context as _, Result, bail};

use super::frame::OffscreenApp;
use super::ui::UiModel;
use crate::seam::SessionConfig;
use crate::shell::Session;

/// Most frames per second (the app's tick).
pub const MAX_FPS: u32 = 60;
/// The GIF quantizer's speed (NeuQuant samples every `GIF_SPEED`-th pixel; 1..=30): the
/// scene's flat colours and thin lines survive the coarsest sampling, which is several times
/// faster than the default 10.
pub const GIF_SPEED: i32 = 30;
/// Longest recording, s of simulated time.
pub const MAX_SECONDS: f64 = 600.0;

/// What a recording writes, from the output's name.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum RecordFormat {
    /// `*.gif`: an animated GIF, looping.
    Gif,
    /// `*.mp4`: H.264 through ffmpeg.
    Mp4,
    /// A directory (an existing one, or a path ending in `/`): `frame_00000.png`, ….
    PngDir,
}

impl RecordFormat {
    /// The format of `out`: by its extension, or a directory.
    pub fn of(out: &Path) -> Result<Self> {
        let s = out.to_string_lossy();
        if out.is_dir() || s.ends_with('/') {
            return Ok(Self::PngDir);
        }
        match out.extension().and_then(|e| e.to_str()) {
            Some(e) if e.eq_ignore_ascii_case("gif") => Ok(Self::Gif),
            Some(e) if e.eq_ignore_ascii_case("mp4") => Ok(Self::Mp4),
            _ => bail!(
                "--out must be a .gif or .mp4 file or a directory (ending in /) for PNG frames, got {}",
                out.display()
            ),
        }
    }
}

/// What `orbitscope record` renders.
#[derive(Clone, Debug)]
pub struct RecordOptions {
    /// The session (scenario, parameters, perturbation).
    pub config: SessionConfig,
    /// Simulated seconds recorded (from t = 0).
    pub seconds: f64,
    /// Frames per second (1..=60).
    pub fps: u32,
    /// Image size, px.
    pub size: [u32; 2],
    /// The output (its format from its name).
    pub out: PathBuf,
    /// The bottom-right view's picture by name (computed first), as `screenshot --picture`.
    pub picture: Option<String>,
    /// Show a progress bar on standard error.
    pub progress: bool,
    /// The view options drawn (a tour step's: its large view, layers, camera); `None`: the
    /// configuration's defaults (with `picture`).
    pub view: Option<Box<UiModel>>,
    /// Commands applied once the session has started (a tour step's slope, its requests).
    pub commands: Vec<crate::seam::Command>,
    /// Simulated time of the first frame, s (the session is simulated there first).
    pub start_s: f64,
    /// The render profile (`None`: the adapter's).
    pub render_profile: Option<crate::render::RenderProfile>,
}

impl RecordOptions {
    /// `seconds` of `config` from its start at `fps` and `size` into `out`, with the
    /// configuration's own view: what `orbitscope record` does.
    pub fn new(
        config: SessionConfig,
        seconds: f64,
        fps: u32,
        size: [u32; 2],
        out: PathBuf,
    ) -> Self {
        Self {
            config,
            seconds,
            fps,
            size,
            out,
            picture: None,
            progress: false,
            view: None,
            commands: Vec::new(),
            start_s: 0.0,
            render_profile: None,
        }
    }
}

/// What a recording did.
#[derive(Clone, Debug)]
pub struct RecordReport {
    /// Frames written.
    pub frames: usize,
    /// The format.
    pub format: RecordFormat,
    /// Wall-clock time, s.
    pub wall_s: f64,
    /// The adapter used.
    pub adapter: String,
    /// The session's status at the last frame.
    pub status: String,
}

/// Where the frames go.
enum Sink {
    Gif(gif::Encoder<crate::output::OutFile>),
    /// ffmpeg writing the output's staging file.
    Mp4(std::process::Child, crate::output::OutFile),
    Dir(crate::output::OutDir),
}

/// The ffmpeg command, if one runs.
fn ffmpeg() -> Option<&'static str> {
    Command::new("ffmpeg")
        .arg("-version")
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .status()
        .ok()
        .filter(|s| s.success())
        .map(|_| "ffmpeg")
}

/// Records `opts` (see the module).
pub fn record(opts: &RecordOptions) -> Result<RecordReport> {
    if !(1..=MAX_FPS).contains(&opts.fps) {
        bail!("--fps must lie in 1..={MAX_FPS}, got {}", opts.fps);
    }
    if !(opts.seconds.is_finite() && opts.seconds > 0.0 && opts.seconds <= MAX_SECONDS) {
        bail!(
            "--seconds must lie in (0, {MAX_SECONDS}] s, got {}",
            opts.seconds
        );
    }
    let format = RecordFormat::of(&opts.out)?;
    let views = crate::app::views::views_of(opts.config.scenario);
    let picture = match opts.picture.as_deref() {
        None => None,
        Some(name) => Some(views.picture(name).with_context(|| {
            format!(
                "the {} scenario has no picture {name:?}",
                opts.config.scenario.name()
            )
        })?),
    };

    let frames = ((opts.seconds * f64::from(opts.fps)).round() as usize).max(1);
    let [w, h] = opts.size;
    let mut sink = match format {
        RecordFormat::Gif => {
            if w > u32::from(u16::MAX) || h > u32::from(u16::MAX) {
                bail!("a GIF is at most 65535 px a side");
            }
            let file = crate::output::OutFile::create(&opts.out)?;
            let mut e =
                gif::Encoder::new(file, w as u16, h as u16, &[]).context("cannot start the GIF")?;
            e.set_repeat(gif::Repeat::Infinite)?;
            Sink::Gif(e)
        }
        RecordFormat::Mp4 => {
            let Some(cmd) = ffmpeg() else {
                bail!(
                    "an MP4 needs ffmpeg, which is not installed (Debian/Ubuntu: sudo apt-get install ffmpeg); record a .gif or a directory of PNGs (--out frames/) instead"
                );
            };
            let file = crate::output::OutFile::create(&opts.out)?;
            let child = Command::new(cmd)
                .args([
                    "-y",
                    "-loglevel",
                    "error",
                    "-f",
                    "rawvideo",
                    "-pix_fmt",
                    "rgba",
                ])
                .args(["-s", &format!("{w}x{h}"), "-r", &opts.fps.to_string()])
                .args([
                    "-i",
                    "-",
                    "-pix_fmt",
                    "yuv420p",
                    "-vf",
                    "pad=ceil(iw/2)*2:ceil(ih/2)*2",
                    "-f",
                    "mp4",
                ])
                .arg(file.staging_path())
                .stdin(Stdio::piped())
                .spawn()
                .context("cannot start ffmpeg")?;
            Sink::Mp4(child, file)
        }
        RecordFormat::PngDir => Sink::Dir(crate::output::OutDir::create(&opts.out)?),
    };

    let started = Instant::now();
    let mut session = Session::new(SessionConfig {
        playing: true,
        ..opts.config.clone()
    });
    session.finish_jobs();
    for c in picture
        .and_then(|p| p.request.clone())
        .into_iter()
        .chain(opts.commands.iter().cloned())
    {
        session.apply(c);
        session.finish_jobs();
    }
    let mut app = OffscreenApp::with_profile(opts.size, opts.render_profile)?;
    let mut model = match &opts.view {
        Some(m) => (**m).clone(),
        None => UiModel::from_config(&opts.config),
    };
    if picture.is_some() {
        model.scene.picture = picture.map(|p| p.name);
    }
    let bar = if opts.progress {
        indicatif::ProgressBar::new(frames as u64)
    } else {
        indicatif::ProgressBar::hidden()
    };
    let tick = 1.0 / 60.0;
    let mut status = String::new();
    if !(opts.start_s.is_finite() && (0.0..=MAX_SECONDS).contains(&opts.start_s)) {
        bail!(
            "the start must lie in [0, {MAX_SECONDS}] s, got {}",
            opts.start_s
        );
    }
    for k in 0..frames {
        let t = opts.start_s + k as f64 / f64::from(opts.fps);
        while session.t_s() < t - 1e-9 {
            let before = session.t_s();
            session.simulate((t - session.t_s()).min(tick));
            if session.t_s() <= before {
                break; // stopped (a fall, a rest): the frames show it standing still
            }
        }
        let snap = session.snapshot();
        status = snap.status.text.clone();
        let (mut rgba, _) = app.render(&mut model, &snap, t)?;
        match &mut sink {
            Sink::Gif(e) => {
                let mut f = gif::Frame::from_rgba_speed(w as u16, h as u16, &mut rgba, GIF_SPEED);
                // Centiseconds, rounded (a GIF's clock).
                f.delay = (100.0 / f64::from(opts.fps)).round() as u16;
                e.write_frame(&f).context("cannot write a GIF frame")?;
            }
            Sink::Mp4(child, _) => {
                let stdin = child.stdin.as_mut().context("ffmpeg's input is closed")?;
                stdin
                    .write_all(&rgba)
                    .context("ffmpeg stopped reading its frames")?;
            }
            Sink::Dir(dir) => {
                let path = dir.staging().join(format!("frame_{k:05}.png"));
                crate::render::offscreen::write_png(&path, opts.size, &rgba)?;
            }
        }
        bar.inc(1);
    }
    bar.finish_and_clear();
    match sink {
        Sink::Gif(e) => {
            e.into_inner().context("cannot finish the GIF")?.commit()?;
        }
        Sink::Mp4(mut child, file) => {
            drop(child.stdin.take());
            let s = child.wait().context("ffmpeg did not finish")?;
            if !s.success() {
                bail!("ffmpeg failed ({s}) writing {}", opts.out.display());
            }
            file.commit()?;
        }
        Sink::Dir(dir) => dir.commit()?,
    }
    Ok(RecordReport {
        frames,
        format,
        wall_s: started.elapsed().as_secs_f64(),
        adapter: app.device_summary(),
        status,
    })
}

/// Frames per second of the app's live recording ("record GIF").
pub const LIVE_FPS: u32 = 10;
/// Longest live recording, s.
pub const LIVE_MAX_S: f64 = 20.0;
/// Frames the live recording's encoder may fall behind before frames are dropped.
pub const LIVE_QUEUE: usize = 6;

/// A recording of the app's window as it runs: the window sends each captured frame (its
/// RGBA pixels and the time since the previous one) to an encoder thread that quantizes and
/// writes the GIF as the frames come. Memory stays bounded: when the encoder falls
/// [`LIVE_QUEUE`] frames behind, frames are dropped (and counted).
pub struct LiveRecording {
    /// The GIF.
    pub path: PathBuf,
    size: [u32; 2],
    frames: Option<std::sync::mpsc::SyncSender<(Vec<u8>, u16)>>,
    encoder: Option<std::thread::JoinHandle<Result<usize>>>,
    started: Instant,
    last: Option<Instant>,
    /// Frames handed to the encoder.
    pub sent: usize,
    /// Frames dropped because the encoder was behind.
    pub dropped: usize,
}

impl LiveRecording {
    /// Starts a recording of `size` px frames into `path`.
    pub fn start(path: PathBuf, size: [u32; 2]) -> Result<Self> {
        let [w, h] = size;
        if w == 0 || h == 0 || w > u32::from(u16::MAX) || h > u32::from(u16::MAX) {
            bail!("a GIF is 1..=65535 px a side, the window is {w}x{h}");
        }
        let file = crate::output::OutFile::create(&path)?;
        let (tx, rx) = std::sync::mpsc::sync_channel::<(Vec<u8>, u16)>(LIVE_QUEUE);
        let encoder = std::thread::Builder::new()
            .name("orbitscope-gif".into())
            .spawn(move || -> Result<usize> {
                let mut e = gif::Encoder::new(file, w as u16, h as u16, &[])
                    .context("cannot start the GIF")?;
                e.set_repeat(gif::Repeat::Infinite)?;
                let mut n = 0;
                for (mut rgba, delay) in rx {
                    let mut f =
                        gif::Frame::from_rgba_speed(w as u16, h as u16, &mut rgba, GIF_SPEED);
                    f.delay = delay;
                    e.write_frame(&f).context("cannot write a GIF frame")?;
                    n += 1;
                }
                e.into_inner().context("cannot finish the GIF")?.commit()?;
                Ok(n)
            })
            .context("cannot start the GIF encoder's thread")?;
        Ok(Self {
            path,
            size,
            frames: Some(tx),
            encoder: Some(encoder),
            started: Instant::now(),
            last: None,
            sent: 0,
            dropped: 0,
        })
    }

    /// Seconds since the start.
    pub fn elapsed_s(&self) -> f64 {
        self.started.elapsed().as_secs_f64()
    }

    /// Whether a frame is due now (at [`LIVE_FPS`]), and the recording still takes frames.
    pub fn wants_frame(&self) -> bool {
        self.frames.is_some()
            && self
                .last
                .is_none_or(|t| t.elapsed().as_secs_f64() >= 1.0 / f64::from(LIVE_FPS))
    }

    /// The frame's pixels (`size` px RGBA); a frame of another size (the window was resized)
    /// ends the recording.
    pub fn push(&mut self, rgba: Vec<u8>, size: [u32; 2]) {
        if size != self.size {
            self.stop();
            return;
        }
        let now = Instant::now();
        // The delay of this frame is the interval to the next: approximated by the last
        // interval (a GIF's clock counts centiseconds).
        let dt = self
            .last
            .map_or(1.0 / f64::from(LIVE_FPS), |t| (now - t).as_secs_f64());
        self.last = Some(now);
        let delay = (dt * 100.0).round().clamp(2.0, 500.0) as u16;
        if let Some(tx) = &self.frames {
            match tx.try_send((rgba, delay)) {
                Ok(()) => self.sent += 1,
                Err(std::sync::mpsc::TrySendError::Full(_)) => self.dropped += 1,
                Err(std::sync::mpsc::TrySendError::Disconnected(_)) => self.frames = None,
            }
        }
        if self.elapsed_s() >= LIVE_MAX_S {
            self.stop();
        }
    }

    /// Still taking frames (not stopped yet).
    pub fn taking_frames(&self) -> bool {
        self.frames.is_some()
    }

    /// Takes no more frames; the encoder finishes the ones it has.
    pub fn stop(&mut self) {
        self.frames = None;
    }

    /// Once stopped and the encoder is done: the frames written (or why it failed).
    pub fn finished(&mut self) -> Option<Result<usize>> {
        if self.frames.is_some() || !self.encoder.as_ref().is_some_and(|e| e.is_finished()) {
            return None;
        }
        let e = self.encoder.take()?;
        Some(
            e.join()
                .unwrap_or_else(|_| Err(anyhow::anyhow!("the GIF encoder panicked"))),
        )
    }
}
