//! How alike two pictures are, by three measures that together tell a
//! picture that looks like another from one that merely averages alike:
//!
//! - the mean absolute difference per channel once both are box-filtered
//!   down (framing, lighting and colour count; a pixel's shift does not);
//! - the correlation of their luminance at that scale (the same shapes in
//!   the same places, whatever the overall brightness);
//! - their speckle, the mean of |luminance - its 3 x 3 box blur| at full
//!   size: noise a renderer adds, or smoothness it loses, shows here when
//!   the averages hide it.

/// 8-bit RGB pixels, top row first.
pub struct Picture<'a> {
    pub width: u32,
    pub height: u32,
    pub rgb: &'a [u8],
}

impl<'a> From<&'a image::RgbImage> for Picture<'a> {
    fn from(image: &'a image::RgbImage) -> Self {
        Picture {
            width: image.width(),
            height: image.height(),
            rgb: image.as_raw(),
        }
    }
}

impl Picture<'_> {
    /// Rec. 601 luma of each pixel, 0..1, top row first.
    fn luminance(&self) -> Vec<f64> {
        self.rgb
            .chunks_exact(3)
            .map(|p| luma([p[0], p[1], p[2]].map(|c| f64::from(c) / 255.0)))
            .collect()
    }
}

fn luma(rgb: [f64; 3]) -> f64 {
    0.299 * rgb[0] + 0.587 * rgb[1] + 0.114 * rgb[2]
}

/// `picture` averaged down to `size` x `size`.
pub fn downscale(picture: &Picture<'_>, size: u32) -> Vec<[f64; 3]> {
    let mut sums = vec![([0.0f64; 3], 0u32); (size * size) as usize];
    for y in 0..picture.height {
        let cy = (u64::from(y) * u64::from(size) / u64::from(picture.height)) as u32;
        for x in 0..picture.width {
            let cx = (u64::from(x) * u64::from(size) / u64::from(picture.width)) as u32;
            let i = ((y * picture.width + x) * 3) as usize;
            let cell = &mut sums[(cy * size + cx) as usize];
            for c in 0..3 {
                cell.0[c] += f64::from(picture.rgb[i + c]) / 255.0;
            }
            cell.1 += 1;
        }
    }
    sums.into_iter()
        .map(|(sum, n)| sum.map(|s| s / f64::from(n.max(1))))
        .collect()
}

/// The mean absolute difference of `a` and `b` at `size` x `size`.
pub fn mean_error(a: &Picture<'_>, b: &Picture<'_>, size: u32) -> f64 {
    let (a, b) = (downscale(a, size), downscale(b, size));
    let total: f64 = a
        .iter()
        .zip(&b)
        .map(|(p, q)| (0..3).map(|c| (p[c] - q[c]).abs()).sum::<f64>())
        .sum();
    total / (3.0 * a.len() as f64)
}

/// Pearson's correlation of the luminance of `a` and `b` at `size` x
/// `size`. Two flat pictures correlate fully when they are equally bright
/// and not at all otherwise: a flat picture has no shapes to follow.
pub fn luminance_correlation(a: &Picture<'_>, b: &Picture<'_>, size: u32) -> f64 {
    let lum = |p: &Picture<'_>| -> Vec<f64> { downscale(p, size).into_iter().map(luma).collect() };
    let (a, b) = (lum(a), lum(b));
    let n = a.len() as f64;
    let (mean_a, mean_b) = (a.iter().sum::<f64>() / n, b.iter().sum::<f64>() / n);
    let (mut cov, mut var_a, mut var_b) = (0.0, 0.0, 0.0);
    for (x, y) in a.iter().zip(&b) {
        let (dx, dy) = (x - mean_a, y - mean_b);
        cov += dx * dy;
        var_a += dx * dx;
        var_b += dy * dy;
    }
    /// Below this variance (about a grey level's spread) a picture is flat.
    const FLAT: f64 = 1e-9;
    match (var_a < FLAT * n, var_b < FLAT * n) {
        (true, true) => f64::from(u8::from((mean_a - mean_b).abs() < 1.0 / 255.0)),
        (false, false) => cov / (var_a * var_b).sqrt(),
        _ => 0.0,
    }
}

/// The mean of |luminance - its 3 x 3 box blur| over the pixels that have
/// all eight neighbours.
pub fn speckle(picture: &Picture<'_>) -> f64 {
    let (w, h) = (picture.width as usize, picture.height as usize);
    if w < 3 || h < 3 {
        return 0.0;
    }
    let lum = picture.luminance();
    let mut total = 0.0;
    for y in 1..h - 1 {
        for x in 1..w - 1 {
            let around: f64 = (y - 1..=y + 1)
                .flat_map(|yy| (x - 1..=x + 1).map(move |xx| yy * w + xx))
                .map(|i| lum[i])
                .sum();
            total += (lum[y * w + x] - around / 9.0).abs();
        }
    }
    total / ((w - 2) * (h - 2)) as f64
}

/// How alike a render is to a reference picture of the same scene.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Likeness {
    /// [`mean_error`] at an eighth of the reference's size.
    pub mean_error: f64,
    /// [`luminance_correlation`] at that size.
    pub correlation: f64,
    /// The render's [`speckle`] over the reference's.
    pub speckle_ratio: f64,
}

impl Likeness {
    /// The most mean error a likeness allows.
    pub const MAX_MEAN_ERROR: f64 = 0.025;
    /// The least correlation.
    pub const MIN_CORRELATION: f64 = 0.97;
    /// The speckle ratios allowed: as noisy as the reference, give or take
    /// a quarter.
    pub const SPECKLE_RATIOS: std::ops::RangeInclusive<f64> = 0.8..=1.25;

    pub fn of(ours: &Picture<'_>, reference: &Picture<'_>) -> Likeness {
        let size = (reference.width.min(reference.height) / 8).max(1);
        let (ours_speckle, reference_speckle) = (speckle(ours), speckle(reference));
        // Two pictures with no speckle at all are alike in it.
        let speckle_ratio = if reference_speckle == 0.0 {
            if ours_speckle == 0.0 {
                1.0
            } else {
                f64::INFINITY
            }
        } else {
            ours_speckle / reference_speckle
        };
        Likeness {
            mean_error: mean_error(ours, reference, size),
            correlation: luminance_correlation(ours, reference, size),
            speckle_ratio,
        }
    }

    /// The measures that fall outside their bounds, in words; empty when
    /// the pictures are alike.
    pub fn failures(&self) -> Vec<String> {
        let mut failures = Vec::new();
        if self.mean_error > Self::MAX_MEAN_ERROR {
            failures.push(format!(
                "mean error {:.4} > {}",
                self.mean_error,
                Self::MAX_MEAN_ERROR
            ));
        }
        if self.correlation < Self::MIN_CORRELATION {
            failures.push(format!(
                "correlation {:.4} < {}",
                self.correlation,
                Self::MIN_CORRELATION
            ));
        }
        if !Self::SPECKLE_RATIOS.contains(&self.speckle_ratio) {
            failures.push(format!(
                "speckle ratio {:.3} outside {:?}",
                self.speckle_ratio,
                Self::SPECKLE_RATIOS
            ));
        }
        failures
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn picture(width: u32, height: u32, rgb: &[u8]) -> Picture<'_> {
        Picture { width, height, rgb }
    }

    #[test]
    fn same_pictures_score_zero_and_opposites_one() {
        let black = vec![0u8; 4 * 4 * 3];
        let white = vec![255u8; 4 * 4 * 3];
        assert_eq!(
            mean_error(&picture(4, 4, &black), &picture(4, 4, &black), 2),
            0.0
        );
        assert_eq!(
            mean_error(&picture(4, 4, &black), &picture(4, 4, &white), 2),
            1.0
        );
        // Different sizes compare by their downscaled forms.
        let small = vec![255u8; 2 * 2 * 3];
        assert_eq!(
            mean_error(&picture(2, 2, &small), &picture(4, 4, &white), 2),
            0.0
        );
    }

    /// A 16 x 16 grey ramp from left to right, `offset` added to each level.
    fn ramp(offset: u8) -> Vec<u8> {
        (0..16 * 16)
            .flat_map(|i| [((i % 16) * 10) as u8 + offset; 3])
            .collect()
    }

    #[test]
    fn correlation_follows_shapes_not_brightness() {
        let (ramp, brighter) = (ramp(0), ramp(50));
        let (a, b) = (picture(16, 16, &ramp), picture(16, 16, &brighter));
        assert!((luminance_correlation(&a, &b, 4) - 1.0).abs() < 1e-12);
        // The ramp mirrored runs the other way.
        let mirrored: Vec<u8> = ramp
            .chunks_exact(16 * 3)
            .flat_map(|row| {
                row.chunks_exact(3)
                    .rev()
                    .flatten()
                    .copied()
                    .collect::<Vec<_>>()
            })
            .collect();
        let m = picture(16, 16, &mirrored);
        assert!((luminance_correlation(&a, &m, 4) + 1.0).abs() < 1e-12);
        let grey = vec![128u8; 16 * 16 * 3];
        let g = picture(16, 16, &grey);
        assert_eq!(luminance_correlation(&g, &g, 4), 1.0);
        assert_eq!(luminance_correlation(&a, &g, 4), 0.0);
    }

    #[test]
    fn speckle_sees_isolated_dots_and_not_smooth_ramps() {
        let smooth = ramp(0);
        assert!(speckle(&picture(16, 16, &smooth)) < 1e-12);
        // One white dot in black: 8/9 at the dot, 1/9 at each of its eight
        // neighbours, over the 14 x 14 inner pixels.
        let mut dotted = vec![0u8; 16 * 16 * 3];
        dotted[(5 * 16 + 5) * 3..(5 * 16 + 6) * 3].fill(255);
        let expected = (8.0 / 9.0 + 8.0 / 9.0) / 196.0;
        assert!((speckle(&picture(16, 16, &dotted)) - expected).abs() < 1e-12);
    }

    #[test]
    fn a_likeness_names_each_measure_out_of_bounds() {
        let reference = ramp(0);
        let same = Likeness::of(&picture(16, 16, &reference), &picture(16, 16, &reference));
        assert_eq!(same.mean_error, 0.0);
        assert_eq!(same.speckle_ratio, 1.0);
        assert!(same.failures().is_empty(), "{:?}", same.failures());
        let mut dotted = ramp(0);
        for i in (0..16 * 16).step_by(7) {
            dotted[i * 3..i * 3 + 3].fill(255);
        }
        let noisy = Likeness::of(&picture(16, 16, &dotted), &picture(16, 16, &reference));
        let failures = noisy.failures().join("; ");
        assert!(failures.contains("mean error"), "{failures}");
        assert!(failures.contains("speckle ratio"), "{failures}");
    }
}
