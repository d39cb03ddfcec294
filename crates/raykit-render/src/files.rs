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

    /// The colour at (u, v) in [0, 1]^2, v up; bilinear when `smooth`.
    pub fn sample(&self, u: f64, v: f64, smooth: bool) -> DVec3 {
        let x = u.clamp(0.0, 1.0) * (self.width as f64 - 1.0);
        let y = (1.0 - v.clamp(0.0, 1.0)) * (self.height as f64 - 1.0);
        let at = |x: usize, y: usize| {
            let [r, g, b] =
                self.pixels[y.min(self.height - 1) * self.width + x.min(self.width - 1)];
            DVec3::new(r.into(), g.into(), b.into())
        };
        if !smooth {
            return at(x.round() as usize, y.round() as usize);
        }
        let (x0, y0) = (x.floor() as usize, y.floor() as usize);
        let (fx, fy) = (x.fract(), y.fract());
        let top = at(x0, y0).lerp(at(x0 + 1, y0), fx);
        let bottom = at(x0, y0 + 1).lerp(at(x0 + 1, y0 + 1), fx);
        top.lerp(bottom, fy)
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
    fn plain_images_parse_and_sample() {
        let image = PlainImage::parse(b"2 1\n\xff\x00\x00\x00\x00\xff").unwrap();
        assert_eq!((image.width, image.height), (2, 1));
        assert_eq!(image.sample(0.0, 0.5, false), DVec3::X);
        assert_eq!(image.sample(1.0, 0.5, false), DVec3::Z);
        let mid = image.sample(0.5, 0.5, true);
        assert!((mid - DVec3::new(0.5, 0.0, 0.5)).length() < 1e-9);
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
