//! The bundled ray tracer: renders a [`Scene`] to an image.
//!
//! [`render`] lowers the scene ([`world`]: transformations composed, CSG
//! trees, a BVH), then traces pixels on all cores as rayshade does: one
//! sample each, then jittered `sample` x `sample` strata, each from its
//! own point of the lens and weighted by the scene's `filter`, wherever
//! neighbouring pixels differ by more than `contrast`. Nothing is
//! allocated per ray.
//! A render can be cancelled through its [`CancelToken`]; bad input
//! (sizes, files) is an error value, not a panic.
//!
//! Camera conventions (eye position, vfov derivation) come from the
//! scene's own [`raykit_scene::Convention`], chosen when it was built.

pub mod atmosphere;
pub mod bvh;
pub mod camera;
pub mod compare;
pub mod files;
pub mod noise;
pub mod ray;
pub mod sampling;
pub mod shade;
pub mod shapes;
pub mod textures;
pub mod world;

#[cfg(test)]
mod tests;

use std::collections::HashMap;
use std::path::PathBuf;
use std::sync::atomic::{AtomicBool, AtomicU32, Ordering};
use std::sync::{Arc, Mutex};

use glam::DVec3;
use raykit_diagnostics::Diagnostic;
use raykit_scene::{DataSearch, FilterKind, Scene};
use raykit_span::Span;
use rayon::prelude::*;

pub use camera::Eye;
use files::{Colormap, PlainImage};
use sampling::Rng;
use shade::Tracer;
use shapes::Heightfield;
use world::World;

/// Shared between a render and whoever may stop it.
#[derive(Clone, Debug, Default)]
pub struct CancelToken(Arc<AtomicBool>);

impl CancelToken {
    pub fn cancel(&self) {
        self.0.store(true, Ordering::Relaxed);
    }

    pub fn is_cancelled(&self) -> bool {
        self.0.load(Ordering::Relaxed)
    }
}

#[derive(Clone, Copy, PartialEq, Eq, Debug)]
pub enum Stereo {
    /// One eye of the pair.
    Eye(Eye),
    /// Both, composed red (left) and cyan (right).
    Anaglyph,
}

/// The ray depth of a preview, as rayshade's `-p`.
pub const PREVIEW_MAX_DEPTH: u32 = 0;
/// A cap on `maxdepth`: deeper trees add nothing visible and only cost.
pub const MAX_DEPTH_LIMIT: u32 = 64;
/// A cap on `sample`: 32 x 32 samples per pixel.
pub const MAX_SAMPLES: u32 = 32;

#[derive(Clone, Debug)]
pub struct RenderOptions {
    /// Pixels across and up, instead of the scene's `screen`.
    pub size: Option<[u32; 2]>,
    /// Instead of the scene's `sample`.
    pub samples: Option<u32>,
    /// One sample, no reflection or refraction, hard shadows: thumbnails.
    pub preview: bool,
    pub stereo: Option<Stereo>,
    /// Instead of the scene's `eyesep`.
    pub eye_separation: Option<f64>,
    /// The largest image (width times height) that is rendered.
    pub max_pixels: u64,
    pub resources: Resources,
    pub cancel: CancelToken,
}

impl Default for RenderOptions {
    fn default() -> Self {
        RenderOptions {
            size: None,
            samples: None,
            preview: false,
            stereo: None,
            eye_separation: None,
            max_pixels: 1 << 26,
            resources: Resources::default(),
            cancel: CancelToken::default(),
        }
    }
}

/// Where a scene's image, colormap and heightfield files are looked for,
/// and the ones already read.
#[derive(Debug, Default)]
pub struct Resources {
    /// Where the files are looked for.
    pub search: DataSearch,
    images: Mutex<HashMap<Box<str>, Arc<PlainImage>>>,
    colormaps: Mutex<HashMap<Box<str>, Arc<Colormap>>>,
    heightfields: Mutex<HashMap<Box<str>, Arc<Heightfield>>>,
}

impl Clone for Resources {
    fn clone(&self) -> Self {
        Resources::new(self.search.clone())
    }
}

impl Resources {
    pub fn new(search: impl Into<DataSearch>) -> Self {
        Resources {
            search: search.into(),
            ..Default::default()
        }
    }

    /// The file a scene's `name` refers to, by the scene model's one rule
    /// ([`DataSearch`]).
    pub fn locate(&self, name: &str) -> Option<PathBuf> {
        self.search.locate(name)
    }

    fn read(&self, name: &str, what: &str, span: Span) -> Result<Vec<u8>, Box<Diagnostic>> {
        let found = self.locate(name).ok_or_else(|| {
            Diagnostic::error(
                "file-not-found",
                span,
                format!("cannot find the {what} `{name}`"),
            )
            .with_note("raykit looks beside the scene, then in the -I directories")
        })?;
        files::read_limited(&found)
            .map_err(|err| {
                Diagnostic::error(
                    "file-unreadable",
                    span,
                    format!("cannot read the {what} `{name}`: {err}"),
                )
            })
            .map_err(Box::new)
    }

    pub fn image(&self, name: &str, span: Span) -> Result<Arc<PlainImage>, Box<Diagnostic>> {
        let mut cache = self.images.lock().unwrap_or_else(|e| e.into_inner());
        if let Some(image) = cache.get(name) {
            return Ok(image.clone());
        }
        let bytes = self.read(name, "image", span)?;
        let image = Arc::new(PlainImage::parse(&bytes).map_err(|err| {
            Diagnostic::error(
                "bad-image",
                span,
                format!("the image `{name}` is not in rayshade's plain format: {err}"),
            )
        })?);
        cache.insert(name.into(), image.clone());
        Ok(image)
    }

    pub fn heightfield(&self, name: &str, span: Span) -> Result<Arc<Heightfield>, Box<Diagnostic>> {
        let mut cache = self.heightfields.lock().unwrap_or_else(|e| e.into_inner());
        if let Some(field) = cache.get(name) {
            return Ok(field.clone());
        }
        let bytes = self.read(name, "heightfield", span)?;
        let field = Arc::new(Heightfield::parse(&bytes).map_err(|err| {
            Diagnostic::error(
                "bad-heightfield",
                span,
                format!("the heightfield `{name}` cannot be read: {err}"),
            )
        })?);
        cache.insert(name.into(), field.clone());
        Ok(field)
    }

    pub fn colormap(&self, name: &str, span: Span) -> Result<Arc<Colormap>, Box<Diagnostic>> {
        let mut cache = self.colormaps.lock().unwrap_or_else(|e| e.into_inner());
        if let Some(map) = cache.get(name) {
            return Ok(map.clone());
        }
        let bytes = self.read(name, "colormap", span)?;
        let text = String::from_utf8_lossy(&bytes);
        let map = Arc::new(Colormap::parse(&text).map_err(|err| {
            Diagnostic::error(
                "bad-colormap",
                span,
                format!("the colormap `{name}` cannot be read: {err}"),
            )
        })?);
        cache.insert(name.into(), map.clone());
        Ok(map)
    }
}

/// The image formats `raykit render` writes.
#[derive(Clone, Copy, PartialEq, Eq, Debug)]
pub enum OutputFormat {
    Png,
    Ppm,
    Jpeg,
    Bmp,
}

impl OutputFormat {
    /// Named in messages about a name that is none of them.
    pub const NAMES: &'static str = "PNG (.png), PPM (.ppm), JPEG (.jpg, .jpeg) and BMP (.bmp)";

    /// The format a file name asks for, by its extension; `None` for any
    /// other.
    pub fn of_name(name: &std::path::Path) -> Option<OutputFormat> {
        let extension = name.extension()?.to_str()?.to_ascii_lowercase();
        Some(match extension.as_str() {
            "png" => OutputFormat::Png,
            "ppm" => OutputFormat::Ppm,
            "jpg" | "jpeg" => OutputFormat::Jpeg,
            "bmp" => OutputFormat::Bmp,
            _ => return None,
        })
    }
}

/// A rendered picture: linear RGB, top row first.
#[derive(Clone, Debug, PartialEq)]
pub struct Image {
    pub width: u32,
    pub height: u32,
    pub pixels: Vec<[f32; 3]>,
}

impl Image {
    /// 8 bits per channel, clamped and, as rayshade writes them, truncated.
    pub fn to_rgb8(&self) -> image::RgbImage {
        let bytes = self
            .pixels
            .iter()
            .flat_map(|p| p.map(|c| (c.clamp(0.0, 1.0) * 255.0) as u8))
            .collect();
        image::RgbImage::from_raw(self.width, self.height, bytes).expect("width * height pixels")
    }

    pub fn encode_png(&self) -> Result<Vec<u8>, String> {
        self.encode(OutputFormat::Png)
    }

    /// The picture in `format`.
    pub fn encode(&self, format: OutputFormat) -> Result<Vec<u8>, String> {
        let format = match format {
            OutputFormat::Ppm => return Ok(self.encode_ppm()),
            OutputFormat::Png => image::ImageFormat::Png,
            OutputFormat::Jpeg => image::ImageFormat::Jpeg,
            OutputFormat::Bmp => image::ImageFormat::Bmp,
        };
        let mut out = std::io::Cursor::new(Vec::new());
        self.to_rgb8()
            .write_to(&mut out, format)
            .map_err(|err| err.to_string())?;
        Ok(out.into_inner())
    }

    /// Binary PPM (P6).
    pub fn encode_ppm(&self) -> Vec<u8> {
        let mut out = format!("P6\n{} {}\n255\n", self.width, self.height).into_bytes();
        out.extend_from_slice(self.to_rgb8().as_raw());
        out
    }
}

#[derive(Debug)]
pub struct Rendered {
    pub image: Image,
}

#[derive(Debug)]
pub enum RenderError {
    Cancelled,
    /// The scene or the options make no picture; the diagnostics say why.
    Invalid(Vec<Diagnostic>),
}

impl std::fmt::Display for RenderError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            RenderError::Cancelled => f.write_str("the render was cancelled"),
            RenderError::Invalid(diagnostics) => {
                let messages: Vec<&str> = diagnostics.iter().map(|d| d.message.as_str()).collect();
                f.write_str(&messages.join("; "))
            }
        }
    }
}

/// Called with (rows done, rows in all) as rows finish, from any thread.
pub type Progress<'a> = &'a (dyn Fn(u32, u32) + Sync);

/// The part of the screen that is rendered: x and y ranges in screen
/// pixels, y counted from the bottom.
#[derive(Clone, Copy, PartialEq, Eq, Debug)]
pub struct Region {
    pub x: [u32; 2],
    pub y: [u32; 2],
}

/// The screen size and the part of it to render, from the scene's
/// `screen`, `window` and `crop` and the options' size.
pub fn region(
    scene: &Scene,
    size: Option<[u32; 2]>,
) -> Result<([u32; 2], Region), Box<Diagnostic>> {
    let written = scene.render.screen.value;
    let screen = match size {
        Some(size) => size,
        None => {
            if written[0] <= 0 || written[1] <= 0 {
                return Err(Diagnostic::error(
                    "bad-screen",
                    scene.render.screen.set_at.unwrap_or_default(),
                    format!(
                        "a screen of {} x {} pixels cannot be rendered",
                        written[0], written[1]
                    ),
                )
                .into());
            }
            [written[0] as u32, written[1] as u32]
        }
    };
    if screen[0] == 0 || screen[1] == 0 {
        return Err(Diagnostic::error(
            "bad-screen",
            Span::default(),
            "the image would have no pixels",
        )
        .into());
    }
    let window = scene.render.window.value.map(|[x0, x1, y0, y1]| {
        // A window written for the scene's screen scales with a size given
        // instead.
        let scale = |v: i32, axis: usize| {
            let factor = f64::from(screen[axis]) / f64::from(written[axis].max(1));
            ((f64::from(v) * factor).round().max(0.0) as u32).min(screen[axis] - 1)
        };
        let (x0, x1) = (scale(x0.min(x1), 0), scale(x0.max(x1), 0));
        let (y0, y1) = (scale(y0.min(y1), 1), scale(y0.max(y1), 1));
        ([x0, x1 + 1], [y0, y1 + 1])
    });
    let (wx, wy) = window.unwrap_or(([0, screen[0]], [0, screen[1]]));
    let [left, right, bottom, top] = scene.render.crop.value.map(|c| {
        if c.is_finite() {
            c.clamp(0.0, 1.0)
        } else {
            0.0
        }
    });
    let crop = |range: [u32; 2], a: f64, b: f64| {
        let (a, b) = (a.min(b), a.max(b));
        let span = f64::from(range[1] - range[0]);
        let start = range[0] + (a * span).round() as u32;
        let end = range[0] + (b * span).round() as u32;
        [start, end.max(start + 1).min(range[1].max(start + 1))]
    };
    let region = Region {
        x: crop([wx[0], wx[1]], left, right),
        y: crop([wy[0], wy[1]], bottom, top),
    };
    Ok((screen, region))
}

/// Renders `scene` with `options`.
pub fn render(
    scene: &Scene,
    options: &RenderOptions,
    progress: Progress<'_>,
) -> Result<Rendered, RenderError> {
    let (screen, region) =
        region(scene, options.size).map_err(|d| RenderError::Invalid(vec![*d]))?;
    let width = region.x[1] - region.x[0];
    let height = region.y[1] - region.y[0];
    if u64::from(width) * u64::from(height) > options.max_pixels {
        // The scene's `screen` when it decides the size; else the size
        // asked for, which has no place in the scene.
        let at = match options.size {
            None => scene.render.screen.set_at.unwrap_or_default(),
            Some(_) => Span::default(),
        };
        return Err(RenderError::Invalid(vec![Diagnostic::error(
            "image-too-large",
            at,
            format!(
                "a {width} x {height} image is more than the limit of {} pixels",
                options.max_pixels
            ),
        )]));
    }
    let (world, diagnostics) = World::build(scene, &options.resources);
    if diagnostics.iter().any(Diagnostic::is_error) {
        return Err(RenderError::Invalid(diagnostics));
    }
    let separation = options.eye_separation.or(scene.camera.eye_separation.value);
    let eye_separation = |eye| match separation {
        Some(separation) => Ok((eye, separation)),
        None => Err(RenderError::Invalid(vec![Diagnostic::error(
            "no-eye-separation",
            Span::default(),
            "stereo rendering needs an eye separation: `eyesep` in the scene or --eyesep",
        )])),
    };
    let job = Job {
        scene,
        world: &world,
        options,
        screen,
        region,
    };
    let image = match options.stereo {
        None => job.trace(None, progress)?,
        Some(Stereo::Eye(eye)) => job.trace(Some(eye_separation(eye)?), progress)?,
        Some(Stereo::Anaglyph) => {
            let left = job.trace(Some(eye_separation(Eye::Left)?), progress)?;
            let right = job.trace(Some(eye_separation(Eye::Right)?), progress)?;
            anaglyph(&left, &right)
        }
    };
    Ok(Rendered { image })
}

/// Red from the left eye's luminance, green and blue from the right's.
pub fn anaglyph(left: &Image, right: &Image) -> Image {
    let luminance = |p: &[f32; 3]| 0.299 * p[0] + 0.587 * p[1] + 0.114 * p[2];
    Image {
        width: left.width,
        height: left.height,
        pixels: left
            .pixels
            .iter()
            .zip(&right.pixels)
            .map(|(l, r)| {
                let r = luminance(r);
                [luminance(l), r, r]
            })
            .collect(),
    }
}

/// Whether samples spanning `low`..`high` differ by more than `contrast`
/// in some channel, by rayshade's measure (max - min) / (max + min).
fn exceeds(low: DVec3, high: DVec3, contrast: DVec3) -> bool {
    (0..3).any(|c| {
        let sum = high[c] + low[c];
        sum > 0.0 && (high[c] - low[c]) / sum > contrast[c]
    })
}

/// A pixel after its first sample: the sample's weighted colour, the
/// stratum it took, and the pixel's generator to go on with.
struct FirstSample {
    color: DVec3,
    weight: f64,
    stratum: u32,
    rng: Rng,
}

/// Traces the samples of pixels: one stratum of `side` x `side` at a time.
struct Sampler<'a> {
    camera: &'a camera::Camera,
    tracer: &'a Tracer<'a>,
    side: u32,
    jitter: bool,
    /// The Gaussian filter's standard deviation in pixels, for `filter
    /// gauss`.
    gauss: Option<f64>,
}

impl Sampler<'_> {
    /// The colour of stratum `index` of pixel (x, y) and its weight.
    fn sample(&self, x: u32, y: u32, index: u32, rng: &mut Rng) -> (DVec3, f64) {
        let n = self.side;
        let (i, j) = (index % n, index / n);
        let (jx, jy) = if self.jitter {
            (rng.uniform(), rng.uniform())
        } else {
            (0.5, 0.5)
        };
        let dx = (f64::from(i) + jx) / f64::from(n);
        let dy = (f64::from(j) + jy) / f64::from(n);
        // The lens point from a stratum shuffled against the pixel's, so
        // focus blur and antialiasing do not align.
        let lens = if self.camera.has_lens() {
            let k = (index * 7 + 3) % (n * n);
            [
                (f64::from(k % n) + rng.uniform()) / f64::from(n),
                (f64::from(k / n) + rng.uniform()) / f64::from(n),
            ]
        } else {
            [0.0, 0.0]
        };
        // rayshade's pixel (x, y) is the square about the screen point
        // (x, y), rows counted from the top; here y counts from the bottom,
        // so the square below the point is (x - 1/2, y + 1/2) up.
        let mut ray = self
            .camera
            .ray(f64::from(x) + dx - 0.5, f64::from(y) + dy + 0.5, lens);
        // The moment of the shutter, stratified like the position so a
        // pixel's samples spread over it.
        ray.moment = ((f64::from(index) + rng.uniform()) / f64::from(n * n)
            * world::MOTION_SLICES as f64) as usize;
        let weight = match self.gauss {
            Some(sigma) => {
                let (ox, oy) = (dx - 0.5, dy - 0.5);
                (-(ox * ox + oy * oy) / (2.0 * sigma * sigma)).exp()
            }
            None => 1.0,
        };
        let color = self.tracer.trace(&ray, 0, 1.0, 0, index, rng);
        (color * weight, weight)
    }

    /// Pixel (x, y) from one sample of a stratum picked at random.
    fn first(&self, x: u32, y: u32, salt: u64) -> FirstSample {
        let mut rng = Rng::for_pixel(x, y, salt);
        let strata = self.side * self.side;
        let stratum = ((rng.uniform() * f64::from(strata)) as u32).min(strata - 1);
        let (color, weight) = self.sample(x, y, stratum, &mut rng);
        FirstSample {
            color,
            weight,
            stratum,
            rng,
        }
    }

    /// The pixel with every stratum sampled: its first sample and the rest.
    fn complete(&self, x: u32, y: u32, first: &FirstSample) -> DVec3 {
        let mut rng = first.rng.clone();
        let (mut sum, mut total_weight) = (first.color, first.weight);
        for index in (0..self.side * self.side).filter(|&k| k != first.stratum) {
            let (color, weight) = self.sample(x, y, index, &mut rng);
            sum += color;
            total_weight += weight;
        }
        sum / total_weight
    }
}

struct Job<'a> {
    scene: &'a Scene,
    world: &'a World,
    options: &'a RenderOptions,
    screen: [u32; 2],
    region: Region,
}

impl Job<'_> {
    fn trace(&self, eye: Option<(Eye, f64)>, progress: Progress<'_>) -> Result<Image, RenderError> {
        let scene = self.scene;
        let view = scene.camera.view(
            [self.screen[0] as i32, self.screen[1] as i32],
            scene.defaults().vfov_rule,
        );
        let camera = camera::Camera::new(&scene.camera, &view, self.screen, eye);
        let max_depth = if self.options.preview {
            PREVIEW_MAX_DEPTH
        } else {
            scene
                .render
                .max_depth
                .value
                .clamp(0, MAX_DEPTH_LIMIT as i32) as u32
        };
        let samples = if self.options.preview {
            1
        } else {
            self.options
                .samples
                .unwrap_or(scene.render.samples.value.max(1) as u32)
                .clamp(1, MAX_SAMPLES)
        };
        let tracer = Tracer::new(scene, self.world, max_depth, samples, self.options.preview);
        let jitter = scene.render.jitter.value && !self.options.preview;
        let filter = scene.render.filter.value;
        // A Gaussian of this standard deviation (in pixels) has the
        // filter's width as its full width at half maximum.
        let gauss = (filter.kind == FilterKind::Gauss).then(|| (filter.width / 2.355).max(1e-3));
        let width = self.region.x[1] - self.region.x[0];
        let height = self.region.y[1] - self.region.y[0];
        let salt = match eye {
            Some((Eye::Left, _)) => 1,
            Some((Eye::Right, _)) => 2,
            None => 0,
        } ^ (u64::from(scene.animation.frame) << 8);
        let sampler = Sampler {
            camera: &camera,
            tracer: &tracer,
            side: samples,
            jitter,
            gauss,
        };
        let contrast = scene.render.contrast.value;
        let rows_done = AtomicU32::new(0);
        let cancel = &self.options.cancel;
        let report = || {
            let done = rows_done.fetch_add(1, Ordering::Relaxed) + 1;
            progress(done, 2 * height);
        };
        // rayshade's adaptive supersampling: every pixel takes one sample;
        // then wherever a pixel and its four neighbours differ by more
        // than `contrast`, all five take every stratum. A lens varies
        // within a pixel however flat it looks, so those pixels always do.
        let first: Vec<Vec<FirstSample>> = (0..height)
            .into_par_iter()
            .map(|row| {
                if cancel.is_cancelled() {
                    return Err(RenderError::Cancelled);
                }
                // The top row of the image is the highest of the screen.
                let y = self.region.y[1] - 1 - row;
                let samples = (0..width)
                    .map(|column| sampler.first(self.region.x[0] + column, y, salt))
                    .collect();
                report();
                Ok(samples)
            })
            .collect::<Result<_, _>>()?;
        // Each pixel's first value, and whether it contrasts with its
        // neighbours, are worked out once: deciding whether a pixel is
        // refined asks both of five pixels.
        let values: Vec<DVec3> = first
            .iter()
            .flatten()
            .map(|sample| sample.color / sample.weight)
            .collect();
        let value = |row: u32, column: u32| values[(row * width + column) as usize];
        let contrasting = |row: u32, column: u32| {
            let centre = value(row, column);
            let (mut low, mut high) = (centre, centre);
            let neighbours = [
                (row.wrapping_sub(1), column),
                (row + 1, column),
                (row, column.wrapping_sub(1)),
                (row, column + 1),
            ];
            for (r, c) in neighbours {
                if r < height && c < width {
                    low = low.min(value(r, c));
                    high = high.max(value(r, c));
                }
            }
            exceeds(low, high, contrast)
        };
        let full = samples > 1;
        let everywhere = camera.has_lens();
        let contrasts: Vec<bool> = if full && !everywhere {
            (0..height)
                .into_par_iter()
                .flat_map_iter(|row| (0..width).map(move |column| contrasting(row, column)))
                .collect()
        } else {
            Vec::new()
        };
        let contrasts_at = |row: u32, column: u32| contrasts[(row * width + column) as usize];
        let mut pixels = vec![[0.0f32; 3]; width as usize * height as usize];
        pixels
            .par_chunks_mut(width as usize)
            .enumerate()
            .try_for_each(|(row, out)| {
                if cancel.is_cancelled() {
                    return Err(RenderError::Cancelled);
                }
                let row = row as u32;
                let y = self.region.y[1] - 1 - row;
                for (column, pixel) in (0..width).zip(out.iter_mut()) {
                    let refine = full
                        && (everywhere
                            || contrasts_at(row, column)
                            || (row > 0 && contrasts_at(row - 1, column))
                            || (row + 1 < height && contrasts_at(row + 1, column))
                            || (column > 0 && contrasts_at(row, column - 1))
                            || (column + 1 < width && contrasts_at(row, column + 1)));
                    let color = if refine {
                        let sample = &first[row as usize][column as usize];
                        sampler.complete(self.region.x[0] + column, y, sample)
                    } else {
                        value(row, column)
                    };
                    *pixel = [color.x as f32, color.y as f32, color.z as f32].map(|c| {
                        if c.is_finite() {
                            c
                        } else {
                            0.0
                        }
                    });
                }
                report();
                Ok(())
            })?;
        Ok(Image {
            width,
            height,
            pixels,
        })
    }
}
