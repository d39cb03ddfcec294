//! rayshade's noise (Robert Skinner's Perlin-style lattice noise) and the
//! sums built on it, value for value as rayshade 4.0 computes them, so
//! that marble, wood, fBm and the rest draw the same patterns.
//!
//! The lattice is hashed through a 4096-entry permutation shuffled by
//! `drand48` seeded with 1; each lattice point picks a run of a table of
//! 267 pseudo-random numbers (a CRC-16 of the bytes of a scaled vector),
//! whose first entry is the value there and the next three the gradient.
//! Both tables are made once, on first use.

use std::sync::LazyLock;

use glam::DVec3;

/// rayshade adds this to every coordinate so that the lattice index is
/// positive for any point nearer than it.
const LATTICE_SHIFT: f64 = 1_000_000.0;
const HASH_SIZE: usize = 4096;
const RANDOM_TABLE_SIZE: usize = 267;
/// Below this an fBm octave adds nothing visible (rayshade's EPSILON).
const NEGLIGIBLE: f64 = 1e-5;

/// Every double at least this large is an integer.
const INTEGRAL: f64 = 4_503_599_627_370_496.0;

/// `v.floor()`, exactly, but without the library call that x86-64 makes
/// for it when SSE4.1 cannot be assumed (it was a tenth of marble's time).
pub fn floor(v: f64) -> f64 {
    if v.abs() < INTEGRAL {
        let truncated = v as i64 as f64;
        if truncated > v {
            truncated - 1.0
        } else {
            truncated
        }
    } else {
        // Already whole, infinite or NaN.
        v
    }
}

/// Lattice points hash to table indices below this.
const LATTICE_VALUES: usize = 256;
/// The runs [`vector_noise`] reads start up to 8 entries past a lattice
/// point's.
const RUNS: usize = LATTICE_VALUES + 8;

struct Tables {
    hash: [u16; HASH_SIZE],
    /// The run of [`random_numbers`] from each index, its first entry
    /// (the value) already halved as every use takes it: adjacent numbers
    /// for each lattice point, and the same products.
    runs: [[f64; 4]; RUNS],
}

static TABLES: LazyLock<Tables> = LazyLock::new(Tables::new);

/// The 48-bit linear congruential generator of C's `drand48`.
pub struct Drand48(u64);

impl Drand48 {
    /// As `srand48(seed)`.
    pub fn new(seed: u32) -> Self {
        Drand48((u64::from(seed) << 16) | 0x330E)
    }

    /// Uniform in [0, 1).
    pub fn uniform(&mut self) -> f64 {
        self.0 = (self.0.wrapping_mul(0x5_DEEC_E66D).wrapping_add(0xB)) & ((1 << 48) - 1);
        self.0 as f64 / (1u64 << 48) as f64
    }
}

/// The table of the CRC-16 (polynomial 0xA001) rayshade hashes bytes with.
const fn crc_table() -> [u16; 256] {
    let mut table = [0u16; 256];
    let mut i = 0;
    while i < 256 {
        let mut crc = i as u16;
        let mut bit = 0;
        while bit < 8 {
            crc = if crc & 1 != 0 {
                (crc >> 1) ^ 0xA001
            } else {
                crc >> 1
            };
            bit += 1;
        }
        table[i] = crc;
        i += 1;
    }
    table
}

const CRC_TABLE: [u16; 256] = crc_table();

fn crc16(bytes: impl IntoIterator<Item = u8>) -> u16 {
    bytes.into_iter().fold(0u16, |crc, byte| {
        (crc >> 8) ^ CRC_TABLE[usize::from((crc as u8) ^ byte)]
    })
}

/// rayshade's table of pseudo-random numbers in [-1, 1).
fn random_numbers() -> [f64; RANDOM_TABLE_SIZE] {
    let mut random = [0.0; RANDOM_TABLE_SIZE];
    for (i, entry) in random.iter_mut().enumerate() {
        // The CRC of the bytes of the vector (i, i, i) * 0.12345, as
        // a little-endian machine stores three doubles.
        let component = (i as f64 * 0.12345).to_le_bytes();
        let crc = crc16(
            component
                .iter()
                .chain(&component)
                .chain(&component)
                .copied(),
        );
        *entry = f64::from(crc) * (2.0 / 65536.0) - 1.0;
    }
    random
}

impl Tables {
    fn new() -> Tables {
        let mut hash = [0u16; HASH_SIZE];
        for (i, entry) in hash.iter_mut().enumerate() {
            *entry = i as u16;
        }
        let mut rng = Drand48::new(1);
        for i in (1..HASH_SIZE).rev() {
            let j = (rng.uniform() * HASH_SIZE as f64) as usize;
            hash.swap(i, j);
        }
        let random = random_numbers();
        let runs = std::array::from_fn(|i| {
            let r = &random[i..i + 4];
            [r[0] * 0.5, r[1], r[2], r[3]]
        });
        Tables { hash, runs }
    }

    /// rayshade's INCRSUM: the contribution of the run from `m` at
    /// `offset` from its lattice point, weighted by `weight`.
    fn contribution(&self, m: usize, weight: f64, offset: DVec3) -> f64 {
        let [half, gx, gy, gz] = self.runs[m];
        weight * (half + gx * offset.x + gy * offset.y + gz * offset.z)
    }

    /// Calls `each` with the table index, weight and offset of the eight
    /// lattice points around `point`, x varying fastest; `None` for a
    /// point too far out.
    fn for_each_corner(&self, point: DVec3, mut each: impl FnMut(usize, f64, DVec3)) -> bool {
        let shifted = point + DVec3::splat(LATTICE_SHIFT);
        // (NaN fails the comparison too.)
        if !shifted.abs().cmple(DVec3::splat(1e15)).all() {
            return false;
        }
        // Within that range, adding 1.5 * 2^52 rounds a coordinate to the
        // nearest whole number exactly, and leaves that number in the low
        // bits of the sum, offset by 2^51 (a multiple of the hash table's
        // size): the floor and its index without converting to integers.
        const ROUNDING: f64 = 6_755_399_441_055_744.0;
        let below = |v: f64| {
            let sum = v + ROUNDING;
            let nearest = sum - ROUNDING;
            let down = nearest > v;
            let floor = if down { nearest - 1.0 } else { nearest };
            (floor, sum.to_bits() as i64 - i64::from(down))
        };
        let ((cx, ix), (cy, iy), (cz, iz)) = (below(shifted.x), below(shifted.y), below(shifted.z));
        let fraction = shifted - DVec3::new(cx, cy, cz);
        let s_curve = |t: f64| t * t * (3.0 - 2.0 * t);
        // Per axis, the near and far lattice point's weight and offset,
        // worked out once rather than for each of the four corners that
        // share them.
        let axis = |f: f64| {
            let s = s_curve(f);
            ([1.0 - s, s], [f, f - 1.0])
        };
        let ((wx, ox), (wy, oy), (wz, oz)) = (axis(fraction.x), axis(fraction.y), axis(fraction.z));
        // The hash nests x innermost, so the corners share its first two
        // lookups. Masking keeps each index in the table (the entries are
        // below its size anyway), sparing bounds checks.
        let mask = |v: i64| (v & 0xFFF) as usize;
        let h = |i: usize| usize::from(self.hash[i & 0xFFF]);
        let hx = [h(mask(ix)), h(mask(ix + 1))];
        let hxy = [0, 1, 2, 3].map(|c| h(hx[c & 1] ^ mask(iy + (c >> 1) as i64)));
        let wxy = [0, 1, 2, 3].map(|c| wx[c & 1] * wy[c >> 1]);
        for corner in 0..8 {
            let (dx, dy, dz) = (corner & 1, (corner >> 1) & 1, corner >> 2);
            let m = h(hxy[corner & 3] ^ mask(iz + dz as i64)) & 0xFF;
            each(
                m,
                wxy[corner & 3] * wz[dz],
                DVec3::new(ox[dx], oy[dy], oz[dz]),
            );
        }
        true
    }
}

/// rayshade's `Noise3`: smooth lattice noise, mostly within [-1, 1]; 0 for
/// a point that is not finite.
pub fn noise(point: DVec3) -> f64 {
    let tables = &*TABLES;
    let mut sum = 0.0;
    tables.for_each_corner(point, |m, weight, offset| {
        sum += tables.contribution(m, weight, offset);
    });
    sum
}

/// rayshade's `DNoise3`: three noises from staggered runs of the table,
/// which bump maps add to normals.
pub fn vector_noise(point: DVec3) -> DVec3 {
    let tables = &*TABLES;
    let mut sum = DVec3::ZERO;
    tables.for_each_corner(point, |m, weight, offset| {
        sum += DVec3::new(
            tables.contribution(m, weight, offset),
            tables.contribution(m + 4, weight, offset),
            tables.contribution(m + 8, weight, offset),
        );
    });
    sum
}

/// rayshade's `Chaos`: octaves of noise, each at twice the frequency and
/// half the amplitude of the one before.
pub fn chaos(point: DVec3, octaves: i32) -> f64 {
    octave_sum(point, octaves, noise)
}

/// rayshade's `PAChaos`: as [`chaos`], of the octaves' magnitudes.
pub fn absolute_chaos(point: DVec3, octaves: i32) -> f64 {
    octave_sum(point, octaves, |p| noise(p).abs())
}

fn octave_sum(point: DVec3, octaves: i32, octave: impl Fn(DVec3) -> f64) -> f64 {
    let mut sum = 0.0;
    let mut amplitude = 1.0;
    let mut p = point;
    for _ in 0..octaves {
        sum += octave(p) * amplitude;
        amplitude *= 0.5;
        p *= 2.0;
    }
    sum
}

/// rayshade's `fBm`: octaves of noise, each `lambda` times the frequency
/// and `omega` times the amplitude of the one before.
pub fn fbm(point: DVec3, omega: f64, lambda: f64, octaves: i32) -> f64 {
    let mut sum = 0.0;
    let mut amplitude = 1.0;
    let mut p = point;
    for _ in 0..octaves {
        sum += amplitude * noise(p);
        p *= lambda;
        amplitude *= omega;
    }
    sum
}

/// rayshade's `VfBm`: [`fbm`] of [`vector_noise`], stopping once the
/// octaves no longer count.
pub fn vector_fbm(point: DVec3, omega: f64, lambda: f64, octaves: i32) -> DVec3 {
    let mut sum = DVec3::ZERO;
    let mut amplitude = 1.0;
    let mut p = point;
    for _ in 0..octaves {
        sum += amplitude * vector_noise(p);
        amplitude *= omega;
        if amplitude < NEGLIGIBLE {
            break;
        }
        p *= lambda;
    }
    sum
}

/// The amplitude ratio of successive fBm octaves for a Hölder exponent
/// `h`, as rayshade derives it: `lambda^-(h + 1/2)`.
pub fn fbm_omega(h: f64, lambda: f64) -> f64 {
    lambda.powf(-0.5 * (1.0 + 2.0 * h))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn floor_is_the_library_floor() {
        let cases = [
            0.0,
            -0.0,
            0.5,
            -0.5,
            1.0,
            -1.0,
            2.999999,
            -2.000001,
            1e6 + 0.25,
            -1e15,
            4.5e15,
            -4.5e15,
            1e300,
            f64::INFINITY,
            f64::NEG_INFINITY,
        ];
        for v in cases {
            assert_eq!(floor(v), v.floor(), "{v}");
        }
        assert!(floor(f64::NAN).is_nan());
    }

    #[test]
    fn drand48_matches_the_c_library() {
        // srand48(1); drand48() three times, from glibc.
        let mut rng = Drand48::new(1);
        assert_eq!(rng.uniform(), 0.041630344771878214);
        assert_eq!(rng.uniform(), 0.45449244472862915);
        assert_eq!(rng.uniform(), 0.8348172181669149);
    }

    #[test]
    fn the_tables_are_a_permutation_and_numbers_in_range() {
        let tables = &*TABLES;
        let mut seen = tables.hash.to_vec();
        seen.sort_unstable();
        assert!(seen.iter().enumerate().all(|(i, &v)| usize::from(v) == i));
        assert!(random_numbers().iter().all(|r| (-1.0..1.0).contains(r)));
        // The first entry: the CRC of 24 zero bytes is 0.
        assert_eq!(random_numbers()[0], -1.0);
    }

    #[test]
    fn noise_is_deterministic_smooth_and_bounded() {
        let p = DVec3::new(0.25, 0.5, 0.75);
        assert_eq!(noise(p), noise(p));
        let step = DVec3::splat(1e-6);
        assert!((noise(p + step) - noise(p)).abs() < 1e-4);
        for i in 0..500 {
            let q = DVec3::new(i as f64 * 0.37, i as f64 * 0.11 - 3.0, i as f64 * 0.73);
            assert!(noise(q).abs() <= 3.5, "{}", noise(q));
            assert!(vector_noise(q).abs().max_element() <= 3.5);
        }
        assert_eq!(noise(DVec3::splat(f64::NAN)), 0.0);
        assert_eq!(noise(DVec3::splat(1e300)), 0.0);
        assert_eq!(vector_noise(DVec3::splat(f64::INFINITY)), DVec3::ZERO);
    }

    #[test]
    fn at_a_lattice_point_noise_is_half_the_table_entry() {
        // Only the corner at the point itself weighs, at zero offset.
        let tables = &*TABLES;
        let shifted = LATTICE_SHIFT as usize;
        let h = |i: usize| usize::from(tables.hash[i & 0xFFF]);
        let m = h(h(h(shifted + 2) ^ ((shifted + 3) & 0xFFF)) ^ ((shifted + 4) & 0xFFF)) & 0xFF;
        assert_eq!(noise(DVec3::new(2.0, 3.0, 4.0)), random_numbers()[m] * 0.5);
        let v = vector_noise(DVec3::new(2.0, 3.0, 4.0));
        assert_eq!(v.y, random_numbers()[m + 4] * 0.5);
    }

    /// rayshade's Noise3 as written: each corner hashed, weighted and
    /// offset on its own.
    fn noise_as_rayshade_writes_it(point: DVec3) -> f64 {
        let tables = &*TABLES;
        let shifted = point + DVec3::splat(LATTICE_SHIFT);
        let cell = DVec3::new(floor(shifted.x), floor(shifted.y), floor(shifted.z));
        let fraction = shifted - cell;
        let s = fraction * fraction * (DVec3::splat(3.0) - 2.0 * fraction);
        let h = |i: i64| i64::from(tables.hash[(i & 0xFFF) as usize]);
        let random = random_numbers();
        let mut sum = 0.0;
        for corner in 0..8 {
            let d = DVec3::new(
                (corner & 1) as f64,
                ((corner >> 1) & 1) as f64,
                (corner >> 2) as f64,
            );
            let pick = |d: f64, s: f64| if d == 1.0 { s } else { 1.0 - s };
            let weight = pick(d.x, s.x) * pick(d.y, s.y) * pick(d.z, s.z);
            let c = cell + d;
            let m =
                (h(h(h(c.x as i64) ^ (c.y as i64 & 0xFFF)) ^ (c.z as i64 & 0xFFF)) & 0xFF) as usize;
            let o = fraction - d;
            let r = &random[m..m + 4];
            sum += weight * (r[0] * 0.5 + r[1] * o.x + r[2] * o.y + r[3] * o.z);
        }
        sum
    }

    #[test]
    fn noise_is_rayshades_to_the_last_bit() {
        let spread = (0..2000).map(|i| {
            let i = f64::from(i);
            DVec3::new(
                i * 0.371 - 300.0,
                i * -0.113 + 7.0,
                (i * 0.0731).sin() * 50.0,
            )
        });
        // Lattice points and halves (where rounding ties), and points
        // whose shifted coordinates are negative or far out.
        let edges = [
            DVec3::new(2.0, -3.0, 0.0),
            DVec3::new(0.5, -0.5, 1.5),
            DVec3::new(-1e6, -1e6 - 0.5, -1e6 + 0.5),
            DVec3::new(-1e6 - 3.7, -2e6 + 0.25, -7.5e8 - 0.125),
            DVec3::new(9e14 + 0.5, -9e14, 1e6 - 1e-9),
        ];
        for p in spread.chain(edges) {
            assert_eq!(
                noise(p).to_bits(),
                noise_as_rayshade_writes_it(p).to_bits(),
                "{p}"
            );
        }
    }

    #[test]
    fn sums_of_octaves_follow_their_definitions() {
        let p = DVec3::new(1.3, -0.7, 2.1);
        assert_eq!(chaos(p, 0), 0.0);
        assert_eq!(chaos(p, 1), noise(p));
        assert_eq!(chaos(p, 2), noise(p) + 0.5 * noise(p * 2.0));
        assert_eq!(
            absolute_chaos(p, 2),
            noise(p).abs() + 0.5 * noise(p * 2.0).abs()
        );
        assert_eq!(fbm(p, 0.5, 2.0, 2), chaos(p, 2));
        assert_eq!(vector_fbm(p, 0.5, 3.0, 1), vector_noise(p));
        assert!((fbm_omega(0.5, 2.0) - 0.5).abs() < 1e-15);
    }
}
