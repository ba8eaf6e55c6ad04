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

use crate::field::{many_particles, three_quarter_direction, ColorField, RunSurvey};
use crate::{PostError, RunDir};
use camera::PinholeCamera;
use grains_core::output::atomic::write_atomic;
use grains_core::{Frame, WallShape};
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use scene::{Bounds, Paint, RenderScene, Setup};
use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::time::Instant;
use texture::{ImageTexture, Texture};

/// How to colour the spheres.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ColorBy {
    /// The texture (built-in beach ball or `--texture FILE.png`), turning with each particle.
    Texture,
    /// A field through ParaView's Cool-to-Warm map, with a colour bar.
    Field(ColorField),
}

/// Parse `--color-by`: `texture` or a field name (`velocity` is taken as `speed`).
fn parse_color_by(s: &str) -> Result<ColorBy, String> {
    use clap::ValueEnum;
    match s {
        "texture" => Ok(ColorBy::Texture),
        "velocity" => Ok(ColorBy::Field(ColorField::Speed)),
        _ => ColorField::from_str(s, true).map(ColorBy::Field).map_err(|_| {
            let names: Vec<&str> = ColorField::ALL.iter().map(|f| f.name()).collect();
            format!("{s:?} is not texture or one of {}", names.join(", "))
        }),
    }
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
    /// Colour the spheres: texture, speed, angular-speed, contacts, force, material, id or radius
    /// (a field gets a colour bar) [default: texture for up to 10 particles, else speed].
    #[arg(long, value_name = "FIELD", value_parser = parse_color_by)]
    pub color_by: Option<ColorBy>,
    /// Range of the colour map, MIN,MAX in the field's unit [default: the field's range over the
    /// whole run, the same whichever frames are rendered].
    #[arg(long, visible_alias = "speed-range", value_name = "MIN,MAX", value_parser = parse_pair)]
    pub range: Option<(f64, f64)>,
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
    /// Ignore the scene's camera and frame all particles of the whole run: along −z at the x–y
    /// plane for up to 10 particles, from an oblique three-quarter view for more.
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
    if let Paint::Field { field, lo, hi } = setup.paint {
        canvas.colour_bar(lo, hi, field.title());
    }
    canvas.scale_bar(camera, setup.centre);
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

    // Pass 1: the survey of the whole run (bounds for the automatic camera and the wall region,
    // the colour range), so that the view and the colours are the same whichever frames are
    // rendered.
    let survey = run.survey()?;
    let bounds = bounds_of(&survey, up);
    let many = many_particles(survey.max_particles);
    let camera = resolve_camera(args, &run, &bounds, up, many)?;
    let color_by = args.color_by.unwrap_or(if many { ColorBy::Field(ColorField::Speed) } else { ColorBy::Texture });
    let paint = match color_by {
        ColorBy::Texture => Paint::Texture(Arc::new(texture)),
        ColorBy::Field(field) => {
            let [lo, hi] = args.range.map_or_else(|| survey.color_range(field), |(a, b)| [a, b]);
            Paint::Field { field, lo, hi }
        }
    };
    // Planes are cut to the region of the whole run (fixed in the setup); walls that move are
    // drawn where they are at each frame's time.
    let setup = Setup::new(&bounds, &run.walls(), g, paint, camera.position);
    let moving = run.walls_move();

    let out_dir = args.out.clone().unwrap_or_else(|| args.dir.join("render"));
    std::fs::create_dir_all(&out_dir).map_err(|e| PostError::io(format!("creating {}", out_dir.display()), e))?;
    let c = &camera;
    grains_core::say!(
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
    for &i in &sel {
        let frame = run.read_frame(i)?;
        let path = out_dir.join(format!("frame_{i:04}.png"));
        let prev = pending.take();
        let walls_now = if moving { Some(setup.drawn(&run.walls_at(frame.time))) } else { None };
        let (rendered, written) = rayon::join(
            || render_frame_at(&frame, walls_now.as_deref(), &setup, &camera, args.samples, !args.no_time),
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
    grains_core::say!(
        "wrote {} PNG frame(s) to {} in {:.1} s ({:.3} s per frame, of which BVH build {:.4} s)",
        paths.len(),
        out_dir.display(),
        secs,
        secs / paths.len() as f64,
        bvh_total / paths.len() as f64
    );
    if let Some(first) = paths.first() {
        grains_core::say!("first frame: {}", first.display());
    }

    if !args.no_video {
        make_video(args, &paths, width, height, &out_dir)?;
    }
    grains_core::say!("done in {:.1} s", t_start.elapsed().as_secs_f64());
    Ok(())
}

/// The renderer's bounds from the survey of the whole run; the lowest point along `up` is taken at
/// the lowest corner of the bounding box (exact when up is a coordinate axis).
pub fn bounds_of(survey: &RunSurvey, up: [f64; 3]) -> Bounds {
    if survey.max_particles == 0 {
        return Bounds::empty();
    }
    let (lo, hi) = (survey.lo, survey.hi);
    let min_height = (0..8)
        .map(|c| {
            let p = [0, 1, 2].map(|k| if c >> k & 1 == 0 { lo[k] } else { hi[k] });
            p[0] * up[0] + p[1] * up[1] + p[2] * up[2]
        })
        .fold(f64::INFINITY, f64::min);
    let speed = survey.ranges[ColorField::Speed.index()];
    Bounds { lo, hi, max_radius: survey.max_radius, min_height, speed: (speed[0], speed[1]), skipped: 0 }
}

/// The camera: the scene's (unless `--auto-camera`) or framed on `bounds`, then the command-line
/// overrides.
fn resolve_camera(
    args: &RenderArgs,
    run: &RunDir,
    bounds: &Bounds,
    up: [f64; 3],
    many: bool,
) -> Result<PinholeCamera, PostError> {
    let (w, h) = args.size;
    let scene_cam = if args.auto_camera { None } else { run.scene.camera.as_ref() };
    let fov = args.fov.or(scene_cam.map(|c| c.fov_deg)).unwrap_or(40.0);
    let (pos, look, cam_up) = match scene_cam {
        Some(c) => (c.position, c.look_at, c.up),
        None => {
            let (mut lo, mut hi) = if bounds.is_empty() { ([-0.5; 3], [0.5; 3]) } else { (bounds.lo, bounds.hi) };
            if many {
                // The oblique view frames the container too (its faces as drawn), not only the
                // particles: a box's lid and the top of a hopper stay in the picture.
                let (glo, ghi) = grains_core::faces::grow(lo, hi, grains_core::faces::REGION_GROWTH);
                for w in grains_core::faces::drawn_walls(&run.walls(), glo, ghi) {
                    if let WallShape::Mesh { vertices, .. } = w {
                        for v in vertices.iter().filter(|v| v.iter().all(|x| x.is_finite())) {
                            for k in 0..3 {
                                lo[k] = lo[k].min(v[k]);
                                hi[k] = hi[k].max(v[k]);
                            }
                        }
                    }
                }
            }
            let up = args.up.unwrap_or(up);
            let auto = if many {
                PinholeCamera::frame_box_from(lo, hi, three_quarter_direction(up), up, fov, w, h)
            } else {
                PinholeCamera::frame_box(lo, hi, up, fov, w, h)
            }
            .map_err(PostError::Usage)?;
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
        grains_core::say!(
            "video: ffmpeg (H.264 MP4, yuv420p, {} fps, {} frames) -> {} ({:.1} s)",
            args.fps,
            paths.len(),
            requested.display(),
            t.elapsed().as_secs_f64()
        );
    } else {
        let gif = if wants_gif(&requested) { requested } else { requested.with_extension("gif") };
        if !wants_gif(args.video.as_deref().unwrap_or(Path::new(""))) {
            grains_core::say!("video: ffmpeg is not on PATH; writing an animated GIF instead");
        }
        video::write_gif(paths, width, height, args.fps, &gif)?;
        // GIF delays are whole hundredths of a second: say what the file really plays at.
        let gif_fps = 100.0 / (100.0 / args.fps).round().max(1.0);
        grains_core::say!(
            "video: GIF ({} frames, {} fps) -> {} ({:.1} s)",
            paths.len(),
            overlay::format_value(gif_fps),
            gif.display(),
            t.elapsed().as_secs_f64()
        );
    }
    Ok(())
}
