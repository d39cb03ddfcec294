//! Large, valid scenes for benchmarks: deterministic, so every run and
//! every machine measures the same bytes.

use std::fmt::Write;

/// A small linear congruential generator: reproducible without a crate.
struct Lcg(u64);

impl Lcg {
    fn next_unit(&mut self) -> f64 {
        self.0 = self
            .0
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (self.0 >> 11) as f64 / (1u64 << 53) as f64
    }
}

fn header(out: &mut String, what: &str) {
    let _ = writeln!(out, "/* raykit benchmark scene: {what} */");
    out.push_str("eyep 0 -120 60\nlookp 0 0 0\nup 0 0 1\nfov 50\nscreen 512 384\n");
    out.push_str("light 1 1 1 directional 1 -1 1\n");
    out.push_str("surface red ambient .1 0 0 diffuse .8 .1 .1 specular .5 .5 .5 specpow 20\n");
    out.push_str("surface blue ambient 0 0 .1 diffuse .1 .1 .8\n");
}

/// `count` spheres on a square grid, alternating two surfaces.
pub fn spheres(count: usize) -> String {
    let mut out = String::with_capacity(count * 40 + 512);
    header(&mut out, &format!("{count} spheres in a grid"));
    let side = (count as f64).sqrt().ceil() as usize;
    out.push_str("grid 64 64 1\n");
    for i in 0..count {
        let (x, y) = ((i % side) as f64, (i / side) as f64);
        let surface = if i % 2 == 0 { "red" } else { "blue" };
        let _ = writeln!(
            out,
            "\tsphere {surface} 0.4 {:.2} {:.2} 0",
            x - side as f64 / 2.0,
            y - side as f64 / 2.0
        );
    }
    out.push_str("end\n");
    out
}

/// `count` flat triangles with seven-decimal coordinates: about 120 bytes
/// each, so 100,000 make a scene of about 12 MB.
pub fn triangles(count: usize) -> String {
    let mut out = String::with_capacity(count * 125 + 512);
    header(&mut out, &format!("{count} triangles"));
    let mut random = Lcg(0x5eed);
    out.push_str("list\n");
    for i in 0..count {
        // Both surfaces in use: a benchmark scene must check clean.
        out.push_str(if i % 2 == 0 {
            "triangle red"
        } else {
            "triangle blue"
        });
        for _ in 0..9 {
            let _ = write!(out, " {:.7}", random.next_unit() * 600.0 - 300.0);
        }
        out.push('\n');
    }
    out.push_str("end\n");
    out
}

/// The `index`th scene of a folder of many small ones: 50 to 149 spheres,
/// about 2 to 5 KB.
pub fn folder_scene(index: usize) -> String {
    spheres(50 + index % 100)
}

/// The file name of the `index`th scene of such a folder.
pub fn folder_scene_name(index: usize) -> String {
    format!("scene{index:05}.ray")
}

/// How many triangles make a scene of about `bytes` bytes.
pub fn triangles_for_size(bytes: usize) -> usize {
    bytes.div_ceil(TRIANGLE_BYTES)
}

/// The bytes of one triangle line of [`triangles`], on average.
const TRIANGLE_BYTES: usize = 123;

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sizes_are_as_promised() {
        let t = triangles(1000);
        assert!((115_000..130_000).contains(&t.len()), "{}", t.len());
        assert_eq!(t.matches("\ntriangle ").count(), 1000);
        assert_eq!(spheres(100).matches("sphere ").count(), 100);
        assert_eq!(triangles(10), triangles(10), "deterministic");
        let sized = triangles(triangles_for_size(1_000_000)).len();
        assert!((950_000..1_050_000).contains(&sized), "{sized}");
        assert_ne!(folder_scene(0), folder_scene(1));
        assert_eq!(folder_scene_name(7), "scene00007.ray");
    }
}
