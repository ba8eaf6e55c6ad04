//! The movie: MP4 (H.264, yuv420p) through the `ffmpeg` program when it is on PATH, else an
//! animated GIF with the `image` crate. Either is written under a temporary name and renamed into
//! place, so a reader never sees half a video.

use crate::PostError;
use grains_core::output::atomic::{temp_name, AtomicFile};
use std::io::{Read, Write};
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};

/// How the video was made.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Route {
    /// MP4, H.264, through ffmpeg.
    Ffmpeg,
    /// Animated GIF, through the `image` crate.
    Gif,
}

/// True when an `ffmpeg` program runs.
pub fn ffmpeg_available() -> bool {
    Command::new("ffmpeg")
        .arg("-version")
        .stdin(Stdio::null())
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .status()
        .map(|s| s.success())
        .unwrap_or(false)
}

/// Read a rendered PNG back as RGB, checking its size.
fn read_png(path: &Path, width: u32, height: u32) -> Result<image::RgbImage, PostError> {
    let img = image::open(path)
        .map_err(|e| PostError::Format {
            path: path.to_path_buf(),
            what: format!("cannot read the rendered frame: {e}"),
        })?
        .to_rgb8();
    if img.width() != width || img.height() != height {
        return Err(PostError::Format {
            path: path.to_path_buf(),
            what: format!("frame is {}x{}, expected {width}x{height}", img.width(), img.height()),
        });
    }
    Ok(img)
}

/// Encode the PNG `frames` (all `width`×`height`) at `fps` frames per second into `out` by
/// piping raw RGB to ffmpeg (libx264, yuv420p; odd sizes are padded to even).
pub fn write_mp4(frames: &[PathBuf], width: u32, height: u32, fps: f64, out: &Path) -> Result<(), PostError> {
    let tmp = temp_name(out);
    let mut child = Command::new("ffmpeg")
        .args(["-y", "-hide_banner", "-loglevel", "error", "-f", "rawvideo", "-pix_fmt", "rgb24"])
        .args(["-s", &format!("{width}x{height}"), "-framerate", &format!("{fps}"), "-i", "-"])
        .args(["-vf", "pad=ceil(iw/2)*2:ceil(ih/2)*2", "-c:v", "libx264", "-preset", "medium", "-crf", "18"])
        .args(["-pix_fmt", "yuv420p", "-r", &format!("{fps}"), "-movflags", "+faststart", "-f", "mp4"])
        .arg(&tmp)
        .stdin(Stdio::piped())
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .map_err(|e| PostError::External(format!("cannot start ffmpeg: {e}")))?;
    // Drain stderr on a thread so that a chatty ffmpeg cannot block on a full pipe.
    let mut err = child.stderr.take();
    let err_thread = std::thread::spawn(move || {
        let mut s = String::new();
        if let Some(e) = err.as_mut() {
            let _ = e.read_to_string(&mut s);
        }
        s
    });
    let mut feed = || -> Result<(), PostError> {
        let mut stdin = child.stdin.take().ok_or_else(|| PostError::External("ffmpeg has no input pipe".into()))?;
        for f in frames {
            let img = read_png(f, width, height)?;
            stdin
                .write_all(img.as_raw())
                .map_err(|e| PostError::External(format!("ffmpeg stopped reading frames ({e})")))?;
        }
        Ok(())
    };
    let fed = feed();
    let status = child.wait().map_err(|e| PostError::io("waiting for ffmpeg", e))?;
    let stderr = err_thread.join().unwrap_or_default();
    // When ffmpeg failed, its own message says why (a failed write is only the symptom).
    let result = if !status.success() {
        Err(PostError::External(format!("ffmpeg failed ({status}): {}", stderr.trim())))
    } else {
        fed.and_then(|()| {
            std::fs::rename(&tmp, out).map_err(|e| PostError::io(format!("renaming to {}", out.display()), e))
        })
    };
    if result.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    result
}

/// Encode the PNG `frames` into an animated GIF `out` (looping), one frame every 1/fps s
/// (GIF delays are whole hundredths of a second, so 50 fps is exact).
pub fn write_gif(frames: &[PathBuf], width: u32, height: u32, fps: f64, out: &Path) -> Result<(), PostError> {
    use image::codecs::gif::{GifEncoder, Repeat};
    use image::{Delay, Frame};
    let io = |e: std::io::Error| PostError::io(format!("writing {}", out.display()), e);
    let enc_err =
        |e: image::ImageError| PostError::Format { path: out.to_path_buf(), what: format!("GIF encoding failed: {e}") };
    let mut file = AtomicFile::create(out).map_err(io)?;
    {
        // Speed 10 of 30: NeuQuant colour quantisation good enough for smooth shading, ~4× faster
        // than the best-quality setting.
        let mut enc = GifEncoder::new_with_speed(file.writer(), 10);
        enc.set_repeat(Repeat::Infinite).map_err(enc_err)?;
        let centis = (100.0 / fps).round().max(1.0) as u32;
        for f in frames {
            let img = read_png(f, width, height)?;
            let rgba = image::DynamicImage::ImageRgb8(img).to_rgba8();
            let delay = Delay::from_numer_denom_ms(centis * 10, 1);
            enc.encode_frame(Frame::from_parts(rgba, 0, 0, delay)).map_err(enc_err)?;
        }
    }
    file.commit().map_err(io)
}
