//! A perceptual distance between two pictures: both are box-filtered down
//! to a small square, where noise, aliasing and a pixel's shift no longer
//! count but framing, lighting and colour do, and their mean absolute
//! difference per channel is taken (0 the same, 1 black against white).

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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn same_pictures_score_zero_and_opposites_one() {
        let black = vec![0u8; 4 * 4 * 3];
        let white = vec![255u8; 4 * 4 * 3];
        let pic = |rgb| Picture {
            width: 4,
            height: 4,
            rgb,
        };
        assert_eq!(mean_error(&pic(&black), &pic(&black), 2), 0.0);
        assert_eq!(mean_error(&pic(&black), &pic(&white), 2), 1.0);
        // Different sizes compare by their downscaled forms.
        let small = vec![255u8; 2 * 2 * 3];
        let small = Picture {
            width: 2,
            height: 2,
            rgb: &small,
        };
        assert_eq!(mean_error(&small, &pic(&white), 2), 0.0);
    }
}
