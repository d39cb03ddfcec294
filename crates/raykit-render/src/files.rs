//! The files a scene names: images in rayshade's plain format and
//! colormaps, each read with a size limit.
//!
//! Plain image: a text header `W H`, a newline, then W*H RGB byte triples,
//! top row first. Colormap: up to 256 lines of `r g b` (0-255), the entry
//! for a value v in [0, 1] being line v*255.

use std::path::Path;

use glam::DVec3;

/// Bytes of a texture or colormap file read at most.
pub const MAX_FILE_BYTES: u64 = 64 << 20;
/// Pixels of a texture image at most.
pub const MAX_IMAGE_PIXELS: u64 = 16 << 20;

#[derive(Debug, PartialEq)]
pub struct PlainImage {
    pub width: usize,
    pub height: usize,
    /// Top row first, 0..1.
    pub pixels: Vec<[f32; 3]>,
}

/// A coordinate's position among `n` texels, wrapped into [0, n), and the
/// texel it falls in.
fn texel(coordinate: f64, n: usize) -> (f64, usize) {
    let wrapped = coordinate - coordinate.floor();
    let position = if wrapped.is_finite() {
        wrapped * n as f64
    } else {
        0.0
    };
    // A tiny negative coordinate wraps to 1.0 exactly.
    (position, (position as usize).min(n - 1))
}

impl PlainImage {
    pub fn parse(bytes: &[u8]) -> Result<PlainImage, String> {
        let newline = bytes
            .iter()
            .position(|b| *b == b'\n')
            .ok_or("no header line `WIDTH HEIGHT`")?;
        let header =
            std::str::from_utf8(&bytes[..newline]).map_err(|_| "the header is not text")?;
        let mut numbers = header.split_whitespace().map(str::parse::<u64>);
        let (Some(Ok(width)), Some(Ok(height)), None) =
            (numbers.next(), numbers.next(), numbers.next())
        else {
            return Err(format!(
                "the header `{}` is not `WIDTH HEIGHT`",
                header.trim()
            ));
        };
        if width == 0 || height == 0 || width.saturating_mul(height) > MAX_IMAGE_PIXELS {
            return Err(format!(
                "{width} x {height} is not an image size raykit reads (at most {MAX_IMAGE_PIXELS} pixels)"
            ));
        }
        let data = &bytes[newline + 1..];
        let needed = (width * height * 3) as usize;
        if data.len() < needed {
            return Err(format!(
                "{width} x {height} pixels need {needed} bytes after the header; the file has {}",
                data.len()
            ));
        }
        let pixels = data[..needed]
            .chunks_exact(3)
            .map(|p| [p[0], p[1], p[2]].map(|c| f32::from(c) / 255.0))
            .collect();
        Ok(PlainImage {
            width: width as usize,
            height: height as usize,
            pixels,
        })
    }

    /// The colour at (u, v) as rayshade looks it up: u and v wrap into
    /// [0, 1); the texel is column floor(u W) and row floor(v H), so the
    /// file's first row is v = 0. `smooth` blends it with the texels after
    /// it across and up, the last column and row wrapping to the first.
    pub fn sample(&self, u: f64, v: f64, smooth: bool) -> DVec3 {
        let (x, ix) = texel(u, self.width);
        let (y, iy) = texel(v, self.height);
        let at = |x: usize, y: usize| {
            let [r, g, b] = self.pixels[y * self.width + x];
            DVec3::new(r.into(), g.into(), b.into())
        };
        if !smooth {
            return at(ix, iy);
        }
        let (fx, fy) = (x - ix as f64, y - iy as f64);
        let next = |i: usize, n: usize| if i + 1 == n { 0 } else { i + 1 };
        let (jx, jy) = (next(ix, self.width), next(iy, self.height));
        at(ix, iy) * ((1.0 - fx) * (1.0 - fy))
            + at(jx, iy) * (fx * (1.0 - fy))
            + at(ix, jy) * ((1.0 - fx) * fy)
            + at(jx, jy) * (fx * fy)
    }
}

#[derive(Debug, PartialEq)]
pub struct Colormap {
    entries: Vec<DVec3>,
}

impl Colormap {
    pub fn parse(text: &str) -> Result<Colormap, String> {
        let mut entries = Vec::new();
        for (line_number, line) in text.lines().enumerate() {
            if line.trim().is_empty() {
                continue;
            }
            let values: Vec<f64> = line
                .split_whitespace()
                .map(str::parse)
                .collect::<Result<_, _>>()
                .map_err(|_| format!("line {} is not three numbers", line_number + 1))?;
            let [r, g, b] = values[..] else {
                return Err(format!("line {} is not three numbers", line_number + 1));
            };
            entries.push(DVec3::new(r, g, b) / 255.0);
            if entries.len() > 256 {
                return Err("a colormap has at most 256 entries".into());
            }
        }
        if entries.is_empty() {
            return Err("the colormap is empty".into());
        }
        Ok(Colormap { entries })
    }

    /// Entry `index` (truncated, as C converts it) of rayshade's table of
    /// 256 colours, clamped into it; an entry the file leaves out is black,
    /// as in rayshade's zeroed table.
    pub fn entry(&self, index: f64) -> DVec3 {
        let index = (index as i64).clamp(0, 255) as usize;
        self.entries.get(index).copied().unwrap_or(DVec3::ZERO)
    }
}

/// Reads `path`, refusing files larger than [`MAX_FILE_BYTES`].
pub fn read_limited(path: &Path) -> Result<Vec<u8>, String> {
    use std::io::Read;
    let file = std::fs::File::open(path).map_err(|err| err.to_string())?;
    let mut bytes = Vec::new();
    file.take(MAX_FILE_BYTES + 1)
        .read_to_end(&mut bytes)
        .map_err(|err| err.to_string())?;
    if bytes.len() as u64 > MAX_FILE_BYTES {
        return Err(format!(
            "larger than raykit's limit of {MAX_FILE_BYTES} bytes"
        ));
    }
    Ok(bytes)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn plain_images_are_looked_up_as_rayshade_does() {
        // 2 x 2: the file's first row red, green; its second blue, white.
        let image =
            PlainImage::parse(b"2 2\n\xff\x00\x00\x00\xff\x00\x00\x00\xff\xff\xff\xff").unwrap();
        assert_eq!((image.width, image.height), (2, 2));
        // The first row of the file is v = 0; column floor(u W), row floor(v H).
        assert_eq!(image.sample(0.0, 0.0, false), DVec3::X);
        assert_eq!(image.sample(0.49, 0.49, false), DVec3::X);
        assert_eq!(image.sample(0.5, 0.0, false), DVec3::Y);
        assert_eq!(image.sample(0.0, 0.5, false), DVec3::Z);
        assert_eq!(image.sample(0.75, 0.75, false), DVec3::ONE);
        // Tiling: 1.25 and -0.75 are 0.25.
        assert_eq!(image.sample(1.25, -0.75, false), DVec3::X);
        assert_eq!(image.sample(-1e-18, 0.0, false), DVec3::Y);
        // Smooth: texel values sit at whole positions; at u W = 0.5 the
        // blend is half red, half green, and at the last column it wraps.
        let mid = image.sample(0.25, 0.0, true);
        assert!((mid - DVec3::new(0.5, 0.5, 0.0)).length() < 1e-9, "{mid}");
        let wrapped = image.sample(0.75, 0.0, true);
        assert!(
            (wrapped - DVec3::new(0.5, 0.5, 0.0)).length() < 1e-9,
            "{wrapped}"
        );
        let centre = image.sample(0.25, 0.25, true);
        assert!((centre - DVec3::splat(0.5)).length() < 1e-9, "{centre}");
        assert_eq!(image.sample(f64::NAN, f64::INFINITY, true), DVec3::X);
    }

    #[test]
    fn bad_images_are_errors() {
        assert!(PlainImage::parse(b"").is_err());
        assert!(PlainImage::parse(b"2 2\n\x00").is_err());
        assert!(PlainImage::parse(b"999999 999999\n").is_err());
        assert!(PlainImage::parse(b"x y\n").is_err());
    }

    #[test]
    fn colormap_entries_are_clamped_and_missing_ones_black() {
        let map = Colormap::parse("0 0 0\n255 255 255\n").unwrap();
        assert_eq!(map.entry(1.9), DVec3::ONE);
        assert_eq!(map.entry(2.0), DVec3::ZERO);
        assert_eq!(map.entry(0.0), DVec3::ZERO);
        assert_eq!(map.entry(-3.0), DVec3::ZERO);
        assert_eq!(map.entry(f64::NAN), DVec3::ZERO);
        assert!(Colormap::parse("1 2\n").is_err());
        assert!(Colormap::parse("").is_err());
    }
}
