//! `grains render DIR`: the built-in stand-in for the tutorial's Blender steps. A CPU ray tracer
//! draws every frame of a run folder (exact spheres with a texture in each particle's own frame, the
//! walls, a sun with shadows) to `DIR/render/frame_NNNN.png`, then makes a video of them:
//! MP4 through ffmpeg when it is installed, else an animated GIF. See `docs/render.md`.
//!
//! Stages, one module each: [`camera`] (pinhole camera, automatic framing) → [`scene`] (one
//! frame's spheres in a [`bvh`], walls, sun) → [`shade`] (tracing, with [`texture`] and
//! [`colormap`]) → [`overlay`] (colour bar, time stamp) → PNG → [`video`].

pub mod bvh;
pub mod camera;
pub mod colormap;
pub mod math;
pub mod overlay;
pub mod scene;
pub mod shade;
pub mod texture;
pub mod video;

#[cfg(test)]
mod tests;

use crate::{PostError, RunDir};
use camera::PinholeCamera;
use grains_core::output::atomic::write_atomic;
use grains_core::{Frame, WallShape};
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use rayon::prelude::*;
use scene::{Bounds, Paint, RenderScene, Setup};
use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::time::Instant;
use texture::{ImageTexture, Texture};

/// How to colour the spheres.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum ColorBy {
    /// The texture (built-in beach ball or `--texture FILE.png`), turning with each particle.
    Texture,
    /// Speed |v| through ParaView's Cool-to-Warm map, with a colour bar.
    Velocity,
}

/// Options of the command.
#[derive(Debug, Clone, clap::Args)]
pub struct RenderArgs {
    /// The run folder written by `grains run`.
    pub dir: PathBuf,
    /// Image size in pixels, WIDTHxHEIGHT.
    #[arg(long, default_value = "1280x720", value_parser = parse_size)]
    pub size: (u32, u32),
    /// Frames per second of the video (one rendered frame per video frame).
    #[arg(long, default_value_t = 50.0)]
    pub fps: f64,
    /// Frames to render, START:END[:STEP], indices into the run's frames, END included
    /// (clamped to the last frame); a single N renders one frame. Default: all.
    #[arg(long, value_name = "START:END[:STEP]")]
    pub frames: Option<String>,
    /// Folder for frame_NNNN.png [default: DIR/render].
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// The video file [default: OUT/movie.mp4; movie.gif when ffmpeg is missing or FILE ends in .gif].
    #[arg(long, value_name = "FILE")]
    pub video: Option<PathBuf>,
    /// Write the PNG frames only.
    #[arg(long)]
    pub no_video: bool,
    /// Samples per pixel (stratified anti-aliasing).
    #[arg(long, default_value_t = 4)]
    pub samples: u32,
    /// An image to paint on every sphere (equirectangular, poles on the body z axis, as Blender's
    /// sphere projection), e.g. the tutorial's ptcl_pattern.png. Default: a built-in beach ball.
    #[arg(long, value_name = "FILE.png")]
    pub texture: Option<PathBuf>,
    /// Colour the spheres by their texture or by speed (with a colour bar).
    #[arg(long, value_enum, default_value_t = ColorBy::Texture)]
    pub color_by: ColorBy,
    /// Speed range of the colour map, MIN,MAX in m/s [default: over the rendered frames].
    #[arg(long, value_name = "MIN,MAX", value_parser = parse_pair)]
    pub speed_range: Option<(f64, f64)>,
    /// Camera position x,y,z in m [default: the scene's camera, else framed automatically].
    #[arg(long, value_name = "X,Y,Z", value_parser = parse_vec3, allow_hyphen_values = true)]
    pub camera_pos: Option<[f64; 3]>,
    /// Point the camera looks at, x,y,z in m.
    #[arg(long, value_name = "X,Y,Z", value_parser = parse_vec3, allow_hyphen_values = true)]
    pub look_at: Option<[f64; 3]>,
    /// Camera up direction x,y,z [default: the scene camera's, else against gravity].
    #[arg(long, value_name = "X,Y,Z", value_parser = parse_vec3, allow_hyphen_values = true)]
    pub up: Option<[f64; 3]>,
    /// Vertical field of view in degrees [default: the scene camera's, else 40].
    #[arg(long, value_name = "DEG")]
    pub fov: Option<f64>,
    /// Ignore the scene's camera: look along −z at the x–y plane, framing all particles of all
    /// rendered frames.
    #[arg(long)]
    pub auto_camera: bool,
    /// Leave out the time stamp in the top-left corner.
    #[arg(long)]
    pub no_time: bool,
}

/// Parse "WIDTHxHEIGHT".
fn parse_size(s: &str) -> Result<(u32, u32), String> {
    let (w, h) = s.split_once(['x', 'X']).ok_or_else(|| format!("size {s:?} is not WIDTHxHEIGHT, e.g. 1280x720"))?;
    let w: u32 = w.trim().parse().map_err(|_| format!("width {w:?} is not a whole number of pixels"))?;
    let h: u32 = h.trim().parse().map_err(|_| format!("height {h:?} is not a whole number of pixels"))?;
    if w < 16 || h < 16 || w > 16384 || h > 16384 {
        return Err(format!("size {w}x{h}: each side must be 16 to 16384 pixels"));
    }
    Ok((w, h))
}

/// Parse "x,y,z".
fn parse_vec3(s: &str) -> Result<[f64; 3], String> {
    let v: Vec<f64> = s
        .split(',')
        .map(|p| p.trim().parse::<f64>().map_err(|_| format!("{p:?} in {s:?} is not a number")))
        .collect::<Result<_, _>>()?;
    match v[..] {
        [x, y, z] if v.iter().all(|c| c.is_finite()) => Ok([x, y, z]),
        [_, _, _] => Err(format!("{s:?}: the components must be finite")),
        _ => Err(format!("{s:?} should be three numbers x,y,z")),
    }
}

/// Parse "a,b" with a < b.
fn parse_pair(s: &str) -> Result<(f64, f64), String> {
    let (a, b) = s.split_once(',').ok_or_else(|| format!("{s:?} should be MIN,MAX"))?;
    let a: f64 = a.trim().parse().map_err(|_| format!("{a:?} is not a number"))?;
    let b: f64 = b.trim().parse().map_err(|_| format!("{b:?} is not a number"))?;
    if !(a.is_finite() && b.is_finite() && a < b) {
        return Err(format!("range {s:?}: MIN must be below MAX"));
    }
    Ok((a, b))
}

/// The run frame indices selected by "START:END[:STEP]" (END included, clamped) out of `n`.
pub fn parse_frames(spec: Option<&str>, n: usize) -> Result<Vec<usize>, PostError> {
    if n == 0 {
        return Ok(Vec::new());
    }
    let Some(spec) = spec else { return Ok((0..n).collect()) };
    let bad = |what: String| PostError::Usage(format!("--frames {spec}: {what} (form START:END[:STEP], END included)"));
    let num = |p: &str, what: &str| -> Result<Option<usize>, PostError> {
        let p = p.trim();
        if p.is_empty() {
            Ok(None)
        } else {
            p.parse::<usize>().map(Some).map_err(|_| bad(format!("{what} {p:?} is not a frame number")))
        }
    };
    let parts: Vec<&str> = spec.split(':').collect();
    let (start, end, step) = match parts[..] {
        [one] => {
            let i = num(one, "frame")?.ok_or_else(|| bad("empty".into()))?;
            (i, i, 1)
        }
        [a, b] => (num(a, "START")?.unwrap_or(0), num(b, "END")?.unwrap_or(n - 1), 1),
        [a, b, c] => (num(a, "START")?.unwrap_or(0), num(b, "END")?.unwrap_or(n - 1), num(c, "STEP")?.unwrap_or(1)),
        _ => return Err(bad("too many ':'".into())),
    };
    if step == 0 {
        return Err(bad("STEP must be at least 1".into()));
    }
    if start >= n {
        return Err(bad(format!("the run has frames 0 to {}", n - 1)));
    }
    let end = end.min(n - 1);
    if end < start {
        return Err(bad(format!("END {end} is before START {start}")));
    }
    Ok((start..=end).step_by(step).collect())
}

/// A progress bar on stderr, hidden when stderr is not a terminal.
fn progress(len: usize, what: &str) -> ProgressBar {
    let target =
        if std::io::stderr().is_terminal() { ProgressDrawTarget::stderr() } else { ProgressDrawTarget::hidden() };
    let pb = ProgressBar::with_draw_target(Some(len as u64), target);
    if let Ok(style) = ProgressStyle::with_template("{msg:>9} [{bar:40}] {pos}/{len} frames  {elapsed} (eta {eta})") {
        pb.set_style(style.progress_chars("=> "));
    }
    pb.set_message(what.to_string());
    pb
}

/// Render one frame to an sRGB image with the overlays; the BVH build time (s) comes back too.
pub fn render_frame(
    frame: &Frame,
    setup: &Setup,
    camera: &PinholeCamera,
    samples: u32,
    time_label: bool,
) -> (shade::Rendered, f64) {
    render_frame_at(frame, None, setup, camera, samples, time_label)
}

/// [`render_frame`] with `walls`, the walls at the frame's time (for walls that move), instead of
/// the setup's when given.
pub fn render_frame_at(
    frame: &Frame,
    walls: Option<&[WallShape]>,
    setup: &Setup,
    camera: &PinholeCamera,
    samples: u32,
    time_label: bool,
) -> (shade::Rendered, f64) {
    let scene = RenderScene::build_at(frame, walls, setup, camera);
    let mut img = shade::render(&scene, camera, samples);
    let mut canvas = overlay::Canvas { rgb: &mut img.rgb, width: img.width, height: img.height };
    if let Paint::Speed { lo, hi } = setup.paint {
        canvas.colour_bar(lo, hi, "speed (m/s)");
    }
    if time_label {
        canvas.time_label(frame.time);
    }
    (img, scene.bvh_seconds)
}

/// Encode RGB bytes as PNG.
pub fn encode_png(rgb: &[u8], width: u32, height: u32) -> Result<Vec<u8>, String> {
    use image::codecs::png::{CompressionType, FilterType, PngEncoder};
    use image::ImageEncoder;
    let mut out = Vec::with_capacity(rgb.len() / 4);
    PngEncoder::new_with_quality(&mut out, CompressionType::Fast, FilterType::Adaptive)
        .write_image(rgb, width, height, image::ExtendedColorType::Rgb8)
        .map_err(|e| e.to_string())?;
    Ok(out)
}

/// Frames kept in memory between the bounds pass and the render pass when this small
/// (particles × frames); larger runs are read twice.
const CACHE_PARTICLE_FRAMES: usize = 2_000_000;

/// Run the command.
pub fn run(args: &RenderArgs) -> Result<(), PostError> {
    let (width, height) = args.size;
    if args.samples == 0 || args.samples > 1024 {
        return Err(PostError::Usage(format!("--samples {}: give 1 to 1024 samples per pixel", args.samples)));
    }
    if !(args.fps > 0.0 && args.fps <= 1000.0) {
        return Err(PostError::Usage(format!("--fps {}: give a frame rate above 0 and up to 1000", args.fps)));
    }
    if let Some(f) = args.fov {
        if !(f > 0.0 && f < 180.0) {
            return Err(PostError::Usage(format!("--fov {f}: give a field of view between 0 and 180 degrees")));
        }
    }
    let t_start = Instant::now();
    let run = RunDir::open(&args.dir)?;
    if run.frames.is_empty() {
        return Err(PostError::Missing { path: args.dir.clone(), what: "the run folder lists no frames".into() });
    }
    let sel = parse_frames(args.frames.as_deref(), run.frames.len())?;
    let texture = match &args.texture {
        Some(p) => Texture::Image(ImageTexture::load(p)?),
        None => Texture::BeachBall,
    };
    let g = run.scene.gravity;
    let up = math::unit(-glam::DVec3::from(g)).map_or([0.0, 1.0, 0.0], |u| u.to_array());

    // Pass 1: bounds (for the automatic camera and the wall region) and the speed range, over
    // every frame to be rendered, so that the view and the colours hold still through the video.
    let first = run.read_frame(sel[0])?;
    let cache = first.len().max(1) * sel.len() <= CACHE_PARTICLE_FRAMES;
    let pb = progress(sel.len(), "reading");
    if cache {
        pb.inc(1);
    }
    let frames: Vec<Frame> = if cache {
        let mut rest: Vec<Frame> = sel[1..]
            .par_iter()
            .map(|&i| {
                let f = run.read_frame(i);
                pb.inc(1);
                f
            })
            .collect::<Result<_, _>>()?;
        rest.insert(0, first);
        rest
    } else {
        vec![first]
    };
    let bounds = if cache {
        frames
            .par_iter()
            .map(|f| {
                let mut b = Bounds::empty();
                b.add_frame(f, up);
                b
            })
            .reduce(Bounds::empty, |a, b| a.merge(&b))
    } else {
        sel.par_iter()
            .map(|&i| {
                let f = run.read_frame(i)?;
                pb.inc(1);
                let mut b = Bounds::empty();
                b.add_frame(&f, up);
                Ok::<_, PostError>(b)
            })
            .try_reduce(Bounds::empty, |a, b| Ok(a.merge(&b)))?
    };
    pb.finish_and_clear();
    if bounds.skipped > 0 {
        eprintln!("warning: {} particle entries with a non-finite position or radius were left out", bounds.skipped);
    }

    let camera = resolve_camera(args, &run, &bounds, up)?;
    let paint = match args.color_by {
        ColorBy::Texture => Paint::Texture(Arc::new(texture)),
        ColorBy::Velocity => {
            let (lo, hi) = args.speed_range.unwrap_or_else(|| speed_range(bounds.speed));
            Paint::Speed { lo, hi }
        }
    };
    // Planes are clipped to the region of all rendered frames (fixed in the setup); walls that
    // move are drawn where they are at each frame's time.
    let setup = Setup::new(&bounds, &run.walls(), g, paint, camera.position);
    let moving = run.walls_move();

    let out_dir = args.out.clone().unwrap_or_else(|| args.dir.join("render"));
    std::fs::create_dir_all(&out_dir).map_err(|e| PostError::io(format!("creating {}", out_dir.display()), e))?;
    let c = &camera;
    println!(
        "rendering {} frame(s) of {} at {width}x{height}, {} samples/pixel; camera at ({:.4}, {:.4}, {:.4}) m, fov {:.1}°",
        sel.len(),
        args.dir.display(),
        args.samples,
        c.position[0],
        c.position[1],
        c.position[2],
        c.fov_deg
    );

    // Pass 2: render. Rows of a frame run in parallel; the PNG of one frame is encoded and
    // written while the next frame renders.
    let pb = progress(sel.len(), "rendering");
    let t_render = Instant::now();
    let mut paths = Vec::with_capacity(sel.len());
    let mut bvh_total = 0.0;
    let mut pending: Option<(PathBuf, shade::Rendered)> = None;
    let write = |path: &Path, img: &shade::Rendered| -> Result<(), PostError> {
        let png = encode_png(&img.rgb, img.width as u32, img.height as u32)
            .map_err(|e| PostError::Format { path: path.to_path_buf(), what: format!("PNG encoding failed: {e}") })?;
        write_atomic(path, &png).map_err(|e| PostError::io(format!("writing {}", path.display()), e))
    };
    for (k, &i) in sel.iter().enumerate() {
        let owned;
        let frame = if cache {
            &frames[k]
        } else {
            owned = if k == 0 { frames[0].clone() } else { run.read_frame(i)? };
            &owned
        };
        let path = out_dir.join(format!("frame_{i:04}.png"));
        let prev = pending.take();
        let walls_now = if moving { Some(run.walls_at(frame.time)) } else { None };
        let (rendered, written) = rayon::join(
            || render_frame_at(frame, walls_now.as_deref(), &setup, &camera, args.samples, !args.no_time),
            || prev.map(|(p, img)| write(&p, &img)).transpose(),
        );
        written?;
        bvh_total += rendered.1;
        pending = Some((path.clone(), rendered.0));
        paths.push(path);
        pb.inc(1);
    }
    if let Some((p, img)) = pending.take() {
        write(&p, &img)?;
    }
    pb.finish_and_clear();
    let secs = t_render.elapsed().as_secs_f64();
    println!(
        "wrote {} PNG frame(s) to {} in {:.1} s ({:.3} s per frame, of which BVH build {:.4} s)",
        paths.len(),
        out_dir.display(),
        secs,
        secs / paths.len() as f64,
        bvh_total / paths.len() as f64
    );
    if let Some(first) = paths.first() {
        println!("first frame: {}", first.display());
    }

    if !args.no_video {
        make_video(args, &paths, width, height, &out_dir)?;
    }
    println!("done in {:.1} s", t_start.elapsed().as_secs_f64());
    Ok(())
}

/// The colour-map range from the speeds seen (m/s): their min..max, or 0..max when they are all
/// equal (one frame of one particle), or 0..1 when there is nothing.
pub fn speed_range((lo, hi): (f64, f64)) -> (f64, f64) {
    if lo.is_nan() || hi.is_nan() || lo > hi {
        (0.0, 1.0)
    } else if hi - lo > 1e-9 * hi.abs().max(1e-30) {
        (lo, hi)
    } else if hi > 0.0 {
        (0.0, hi)
    } else {
        (0.0, 1.0)
    }
}

/// The camera: the scene's (unless `--auto-camera`) or framed on `bounds`, then the command-line
/// overrides.
fn resolve_camera(args: &RenderArgs, run: &RunDir, bounds: &Bounds, up: [f64; 3]) -> Result<PinholeCamera, PostError> {
    let (w, h) = args.size;
    let scene_cam = if args.auto_camera { None } else { run.scene.camera.as_ref() };
    let fov = args.fov.or(scene_cam.map(|c| c.fov_deg)).unwrap_or(40.0);
    let (pos, look, cam_up) = match scene_cam {
        Some(c) => (c.position, c.look_at, c.up),
        None => {
            let (lo, hi) = if bounds.is_empty() { ([-0.5; 3], [0.5; 3]) } else { (bounds.lo, bounds.hi) };
            let auto = PinholeCamera::frame_box(lo, hi, args.up.unwrap_or(up), fov, w, h).map_err(PostError::Usage)?;
            let look = [0.5 * (lo[0] + hi[0]), 0.5 * (lo[1] + hi[1]), 0.5 * (lo[2] + hi[2])];
            (auto.position, look, auto.up)
        }
    };
    PinholeCamera::look_at(
        args.camera_pos.unwrap_or(pos),
        args.look_at.unwrap_or(look),
        args.up.unwrap_or(cam_up),
        fov,
        w,
        h,
    )
    .map_err(|e| PostError::Usage(format!("camera: {e}")))
}

/// Encode the frames into the video, by ffmpeg (MP4) or as a GIF, and say which.
fn make_video(args: &RenderArgs, paths: &[PathBuf], width: u32, height: u32, out_dir: &Path) -> Result<(), PostError> {
    let wants_gif = |p: &Path| p.extension().is_some_and(|e| e.eq_ignore_ascii_case("gif"));
    let requested = args.video.clone().unwrap_or_else(|| out_dir.join("movie.mp4"));
    if let Some(parent) = requested.parent().filter(|p| !p.as_os_str().is_empty()) {
        std::fs::create_dir_all(parent).map_err(|e| PostError::io(format!("creating {}", parent.display()), e))?;
    }
    let t = Instant::now();
    if !wants_gif(&requested) && video::ffmpeg_available() {
        video::write_mp4(paths, width, height, args.fps, &requested)?;
        println!(
            "video: ffmpeg (H.264 MP4, yuv420p, {} fps, {} frames) -> {} ({:.1} s)",
            args.fps,
            paths.len(),
            requested.display(),
            t.elapsed().as_secs_f64()
        );
    } else {
        let gif = if wants_gif(&requested) { requested } else { requested.with_extension("gif") };
        if !wants_gif(args.video.as_deref().unwrap_or(Path::new(""))) {
            println!("video: ffmpeg is not on PATH; writing an animated GIF instead");
        }
        video::write_gif(paths, width, height, args.fps, &gif)?;
        // GIF delays are whole hundredths of a second: say what the file really plays at.
        let gif_fps = 100.0 / (100.0 / args.fps).round().max(1.0);
        println!(
            "video: GIF ({} frames, {} fps) -> {} ({:.1} s)",
            paths.len(),
            overlay::format_value(gif_fps),
            gif.display(),
            t.elapsed().as_secs_f64()
        );
    }
    Ok(())
}
