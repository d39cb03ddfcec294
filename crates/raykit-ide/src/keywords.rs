//! What each keyword means, in the User's Guide's words: a summary, the
//! numbers it takes and the defaults. Hovers, signature help, inlay hints
//! and completion snippets all read this one table.

/// A run of numbers that means one thing (`centre` is 3 numbers).
#[derive(Clone, Copy, PartialEq, Eq, Debug)]
pub struct Param {
    pub name: &'static str,
    pub numbers: u8,
}

const fn p(name: &'static str, numbers: u8) -> Param {
    Param { name, numbers }
}

#[derive(Clone, Copy, PartialEq, Eq, Debug)]
pub enum Role {
    Setting,
    Light,
    Surface,
    SurfaceComponent,
    Primitive,
    Aggregate,
    Transform,
    Texture,
    Other,
}

#[derive(Clone, Copy, PartialEq, Eq, Debug)]
pub struct KeywordDoc {
    pub keyword: &'static str,
    pub role: Role,
    /// How it is written, e.g. `sphere [surface] radius x y z`.
    pub synopsis: &'static str,
    pub summary: &'static str,
    /// The numbers, in order; a primitive may have a surface before them.
    pub params: &'static [Param],
    /// Numbers that may repeat after `params` (polygon vertices, blob elements).
    pub repeated: &'static [Param],
    pub default: Option<&'static str>,
}

const fn doc(
    keyword: &'static str,
    role: Role,
    synopsis: &'static str,
    summary: &'static str,
    params: &'static [Param],
    default: Option<&'static str>,
) -> KeywordDoc {
    KeywordDoc {
        keyword,
        role,
        synopsis,
        summary,
        params,
        repeated: &[],
        default,
    }
}

use Role::*;

const XYZ: u8 = 3;

pub const KEYWORDS: &[KeywordDoc] = &[
    doc("eyep", Setting, "eyep x y z", "Place the virtual camera at the given position.", &[p("position", XYZ)], Some("(0, -10, 0), the rayshade 4.0 program's (the Guide says (0, -8, 0))")),
    doc("lookp", Setting, "lookp x y z", "Point the virtual camera toward the given position.", &[p("look point", XYZ)], Some("the origin (0, 0, 0)")),
    doc("up", Setting, "up x y z", "The \"up\" direction of the image; it need not be perpendicular to the view direction nor normalised.", &[p("up", XYZ)], Some("(0, 0, 1)")),
    doc("fov", Setting, "fov hfov [vfov]", "The horizontal and vertical field of view, in degrees. Without vfov it is derived from hfov and the screen.", &[p("hfov", 1), p("vfov", 1)], Some("hfov 45; vfov hfov·y/x, the program's (the Guide says square pixels)")),
    doc("aperture", Setting, "aperture radius", "Use a lens of the given radius: objects off the focal plane blur (depth of field).", &[p("radius", 1)], Some("0, a pinhole camera")),
    doc("focaldist", Setting, "focaldist distance", "Put the focal plane this far from the camera.", &[p("distance", 1)], Some("the distance from eyep to lookp")),
    doc("eyesep", Setting, "eyesep separation", "The camera separation for rendering stereo pairs.", &[p("separation", 1)], None),
    doc("screen", Setting, "screen x y", "The image size in pixels (synonym: resolution).", &[p("width", 1), p("height", 1)], Some("512 512")),
    doc("resolution", Setting, "resolution x y", "The image size in pixels (synonym of screen).", &[p("width", 1), p("height", 1)], Some("512 512")),
    doc("window", Setting, "window minx maxx miny maxy", "Render only this window of the image, in pixels.", &[p("min x", 1), p("max x", 1), p("min y", 1), p("max y", 1)], Some("the whole image")),
    doc("crop", Setting, "crop left right bottom top", "Render only this part of the image, as fractions from 0 to 1.", &[p("left", 1), p("right", 1), p("bottom", 1), p("top", 1)], Some("0 1 0 1")),
    doc("background", Setting, "background r g b", "The colour of rays that hit nothing.", &[p("colour", 3)], Some("black")),
    doc("maxdepth", Setting, "maxdepth level", "Spawn no rays deeper than this level; rays from the eye are depth 0.", &[p("level", 1)], Some("5, the program's (the Guide says 15)")),
    doc("sample", Setting, "sample n [jitter | nojitter]", "Take n×n samples per pixel, jittered unless nojitter.", &[p("n", 1)], Some("3, jittered")),
    doc("contrast", Setting, "contrast r g b", "The largest contrast between neighbouring samples allowed before a pixel is supersampled.", &[p("contrast", 3)], Some("0.2 0.15 0.3, the program's (the Guide says 0.25 0.2 0.4)")),
    doc("cutoff", Setting, "cutoff intensity", "Spawn no ray whose contribution falls below this (one number or r g b).", &[p("cutoff", 1)], Some("0.002")),
    doc("filter", Setting, "filter box|gauss [width]", "The pixel filter and its width.", &[p("width", 1)], Some("box, width 1 (gauss: 1.8)")),
    doc("report", Setting, "report [verbose] [quiet] [lines] [file]", "What to report while rendering, and where.", &[p("lines", 1)], Some("every 10 lines")),
    doc("outfile", Setting, "outfile filename", "Where rayshade writes the image (raykit render writes where -o says).", &[], None),
    doc("shadowtransp", Setting, "shadowtransp", "Light through transparent objects is not attenuated by them.", &[], None),
    doc("frames", Setting, "frames n", "The number of frames to render.", &[p("frames", 1)], Some("1")),
    doc("starttime", Setting, "starttime time", "The time of the first frame.", &[p("time", 1)], Some("0")),
    doc("shutter", Setting, "shutter t", "The shutter is open for t units of time in each frame (motion blur).", &[p("open time", 1)], Some("0")),
    doc("framelength", Setting, "framelength dt", "The time between frames.", &[p("frame length", 1)], Some("1")),
    doc("print", Setting, "print value", "Print a value while the scene is read.", &[p("value", 1)], None),
    doc("define", Setting, "define name value", "Give a name to a value (a number or a parenthesised expression; it may vary with time).", &[p("value", 1)], None),
    doc("light", Light, "light intensity type ...", "A light source: ambient, point, directional, extended, spot or area. The intensity is one number (grey) or r g b.", &[p("intensity", 1)], None),
    doc("point", Light, "light I point x y z", "A point light at the given position.", &[p("position", XYZ)], None),
    doc("directional", Light, "light I directional x y z", "A light infinitely far away, in the given direction from every point it lights.", &[p("direction", XYZ)], None),
    doc("extended", Light, "light I extended radius x y z", "A spherical light of the given radius: soft shadows.", &[p("radius", 1), p("position", XYZ)], None),
    doc("spot", Light, "light I spot x y z tx ty tz falloff [in out]", "A spotlight at a position pointing at another, falling off as cos^falloff, between an inner and an outer angle.", &[p("position", XYZ), p("aim", XYZ), p("falloff", 1), p("inner angle", 1), p("outer angle", 1)], Some("angles 0°, the program's, which lights only the axis (the Guide says 180°)")),
    doc("area", Light, "light I area p1 p2 usamples p3 vsamples", "A quadrilateral light: corner p1, u corner p2, v corner p3, sampled usamples × vsamples.", &[p("corner", XYZ), p("u corner", XYZ), p("u samples", 1), p("v corner", XYZ), p("v samples", 1)], None),
    doc("noshadow", SurfaceComponent, "noshadow", "Cast no shadows (after a light: it casts none).", &[], None),
    doc("surface", Surface, "surface name [components]", "Define a named surface. A component left out is zero.", &[], None),
    doc("applysurf", Surface, "applysurf surface", "The surface for following objects in this block that name none.", &[], None),
    doc("cursurf", Surface, "cursurf [components]", "The current applysurf surface, optionally modified.", &[], None),
    doc("ambient", SurfaceComponent, "ambient r g b", "The surface's colour under ambient light (after `light I`: an ambient light).", &[p("colour", 3)], None),
    doc("diffuse", SurfaceComponent, "diffuse r g b", "The diffuse colour.", &[p("colour", 3)], None),
    doc("specular", SurfaceComponent, "specular r g b", "The colour of specular highlights.", &[p("colour", 3)], None),
    doc("body", SurfaceComponent, "body r g b", "The colour of light passing through a transparent body.", &[p("colour", 3)], None),
    doc("specpow", SurfaceComponent, "specpow exponent", "The Phong exponent: larger is a smaller, sharper highlight.", &[p("exponent", 1)], None),
    doc("reflect", SurfaceComponent, "reflect reflectivity", "How much the surface mirrors (synonym: reflective).", &[p("reflectivity", 1)], None),
    doc("reflective", SurfaceComponent, "reflective reflectivity", "How much the surface mirrors (synonym of reflect).", &[p("reflectivity", 1)], None),
    doc("transp", SurfaceComponent, "transp transparency", "How much light passes through (synonym: transparent).", &[p("transparency", 1)], None),
    doc("transparent", SurfaceComponent, "transparent transparency", "How much light passes through (synonym of transp).", &[p("transparency", 1)], None),
    doc("index", SurfaceComponent, "index n", "The index of refraction.", &[p("index", 1)], Some("1, the program's (the Guide says that of the atmosphere)")),
    doc("extinct", SurfaceComponent, "extinct coefficient", "How fast light dims inside the body.", &[p("coefficient", 1)], None),
    doc("translu", SurfaceComponent, "translu strength r g b exponent", "Translucency: light seen through the surface (synonym: translucency).", &[p("strength", 1), p("colour", 3), p("exponent", 1)], None),
    doc("translucency", SurfaceComponent, "translucency strength r g b exponent", "Translucency (synonym of translu).", &[p("strength", 1), p("colour", 3), p("exponent", 1)], None),
    doc("sphere", Primitive, "sphere [surface] radius x y z", "A sphere.", &[p("radius", 1), p("centre", XYZ)], None),
    doc("box", Primitive, "box [surface] x1 y1 z1 x2 y2 z2", "An axis-aligned box between two opposite corners.", &[p("corner", XYZ), p("opposite corner", XYZ)], None),
    doc("plane", Primitive, "plane [surface] x y z nx ny nz", "An infinite plane through a point.", &[p("point", XYZ), p("normal", XYZ)], None),
    doc("disc", Primitive, "disc [surface] radius x y z nx ny nz", "A disc with a centre and a normal.", &[p("radius", 1), p("centre", XYZ), p("normal", XYZ)], None),
    doc("cylinder", Primitive, "cylinder [surface] radius x1 y1 z1 x2 y2 z2", "An open cylinder (no end caps) from base to apex.", &[p("radius", 1), p("base", XYZ), p("apex", XYZ)], None),
    doc("cone", Primitive, "cone [surface] r1 x1 y1 z1 r2 x2 y2 z2", "An open truncated cone (no end caps).", &[p("base radius", 1), p("base", XYZ), p("apex radius", 1), p("apex", XYZ)], None),
    doc("torus", Primitive, "torus [surface] R r x y z ux uy uz", "A torus: swept radius R, tube radius r, centre and up direction.", &[p("swept radius", 1), p("tube radius", 1), p("centre", XYZ), p("up", XYZ)], None),
    doc("triangle", Primitive, "triangle [surface] v1 v2 v3 | v1 n1 v2 n2 v3 n3", "A flat triangle, or a Phong-shaded one with a normal at each vertex.", &[p("v1", XYZ), p("v2", XYZ), p("v3", XYZ)], None),
    doc("triangleuv", Primitive, "triangleuv [surface] (v n u v) ×3", "A Phong triangle with texture coordinates at each vertex.", &[p("v1", XYZ), p("n1", XYZ), p("uv1", 2), p("v2", XYZ), p("n2", XYZ), p("uv2", 2), p("v3", XYZ), p("n3", XYZ), p("uv3", 2)], None),
    KeywordDoc { repeated: &[p("vertex", XYZ)], ..doc("polygon", Primitive, "polygon [surface] x y z ...", "A planar polygon through its vertices in order (synonym: poly).", &[], None) },
    KeywordDoc { repeated: &[p("vertex", XYZ)], ..doc("poly", Primitive, "poly [surface] x y z ...", "A planar polygon (synonym of polygon).", &[], None) },
    KeywordDoc { repeated: &[p("strength", 1), p("radius", 1), p("centre", XYZ)], ..doc("blob", Primitive, "blob [surface] threshold (strength radius x y z) ...", "A blob (metaball) surface of the given threshold.", &[p("threshold", 1)], None) },
    doc("heightfield", Primitive, "heightfield [surface] file", "A height field read from a file of heights.", &[], None),
    doc("list", Aggregate, "list ... end", "A list of objects.", &[], None),
    doc("grid", Aggregate, "grid xvox yvox zvox ... end", "Objects in a uniform grid of voxels, for speed.", &[p("voxels", XYZ)], None),
    doc("union", Aggregate, "union objects ... end", "The union of closed objects.", &[], None),
    doc("intersect", Aggregate, "intersect objects ... end", "The intersection of closed objects.", &[], None),
    doc("difference", Aggregate, "difference objects ... end", "The first object with the others removed.", &[], None),
    doc("name", Other, "name objname object", "Store an object under a name, without drawing it.", &[], None),
    doc("object", Other, "object [surface] objname", "Draw a copy of a named object.", &[], None),
    doc("translate", Transform, "translate x y z", "Move by the given offset.", &[p("offset", XYZ)], None),
    doc("scale", Transform, "scale x y z", "Scale by the given factors.", &[p("factors", XYZ)], None),
    doc("rotate", Transform, "rotate x y z angle", "Rotate about an axis by an angle in degrees.", &[p("axis", XYZ), p("angle", 1)], None),
    doc("transform", Transform, "transform a b c d e f g h i [x y z]", "Apply a 3×3 matrix, row by row, and an optional translation.", &[p("row 1", XYZ), p("row 2", XYZ), p("row 3", XYZ), p("translation", XYZ)], None),
    doc("texture", Texture, "texture type ...", "A texture on the object: checker, blotch, bump, marble, fbm, fbmbump, wood, gloss, cloud, sky, stripe, windy, mount or image.", &[], None),
    doc("checker", Texture, "checker surface", "A 3D checkerboard alternating with the given surface.", &[], None),
    doc("blotch", Texture, "blotch blend surface", "Blotches of the given surface.", &[p("blend", 1)], None),
    doc("bump", Texture, "bump scale", "Random bumps of the given scale.", &[p("scale", 1)], None),
    doc("marble", Texture, "marble [colormap]", "Marble veins, coloured by an optional colormap.", &[], None),
    doc("fbm", Texture, "fbm offset scale h lambda octaves threshold [colormap]", "Fractional Brownian motion colouring.", &[p("offset", 1), p("scale", 1), p("h", 1), p("lambda", 1), p("octaves", 1), p("threshold", 1)], None),
    doc("fbmbump", Texture, "fbmbump offset scale h lambda octaves", "Fractional Brownian motion bumps.", &[p("offset", 1), p("scale", 1), p("h", 1), p("lambda", 1), p("octaves", 1)], None),
    doc("wood", Texture, "wood", "Wood grain.", &[], None),
    doc("gloss", Texture, "gloss glossiness", "Glossy (blurred) reflection.", &[p("glossiness", 1)], None),
    doc("cloud", Texture, "cloud scale h lambda octaves cthresh lthresh transcale", "Clouds.", &[p("scale", 1), p("h", 1), p("lambda", 1), p("octaves", 1), p("cthresh", 1), p("lthresh", 1), p("transcale", 1)], None),
    doc("sky", Texture, "sky scale h lambda octaves cthresh lthresh", "A cloudy sky.", &[p("scale", 1), p("h", 1), p("lambda", 1), p("octaves", 1), p("cthresh", 1), p("lthresh", 1)], None),
    doc("stripe", Texture, "stripe surface width bump [mapping]", "Stripes of the given surface.", &[p("width", 1), p("bump", 1)], None),
    doc("windy", Texture, "windy scale windscale chaoscale bumpscale octaves tscale hscale offset", "Wind-blown water.", &[p("scale", 1), p("wind scale", 1), p("chaos scale", 1), p("bump scale", 1), p("octaves", 1), p("tscale", 1), p("hscale", 1), p("offset", 1)], None),
    doc("mount", Texture, "mount colormap turbulence slope", "Mountain colouring by height.", &[p("turbulence", 1), p("slope", 1)], None),
    doc("image", Texture, "image file [options]", "An image mapped onto the surface.", &[], None),
    doc("atmosphere", Other, "atmosphere [index] effects", "The medium around everything: an index of refraction and fog, mist or fogdeck.", &[p("index", 1)], Some("index 1")),
    doc("fog", Other, "fog r g b tr tg tb", "Fog of a colour and a per-channel thinness.", &[p("colour", 3), p("thinness", 3)], None),
    doc("mist", Other, "mist r g b tr tg tb zero scale", "Low-lying mist.", &[p("colour", 3), p("thinness", 3), p("zero height", 1), p("scale", 1)], None),
    doc("fogdeck", Other, "fogdeck altitude offset sx sy sz chaos octaves r g b tr tg tb", "A deck of fractal fog.", &[p("altitude", 1), p("offset", 1), p("scale", XYZ), p("chaos scale", 1), p("octaves", 1), p("colour", 3), p("thinness", 3)], Some("drawn as the rayshade 4.0 program draws it, which fogs only vertical rays (its integer `abs` makes every other slope 0); the Guide means fog beyond the deck")),
];

/// The documentation of a keyword, if it has any.
pub fn keyword_doc(keyword: &str) -> Option<&'static KeywordDoc> {
    KEYWORDS.iter().find(|doc| doc.keyword == keyword)
}

impl KeywordDoc {
    /// The parameter that the `index`-th number (from 0) is part of, and
    /// the number's place inside it.
    pub fn param_of_number(&self, index: usize) -> Option<(&'static Param, usize)> {
        let mut start = 0;
        for param in self.params {
            if index < start + param.numbers as usize {
                return Some((param, index - start));
            }
            start += param.numbers as usize;
        }
        let cycle: usize = self.repeated.iter().map(|p| p.numbers as usize).sum();
        if cycle == 0 {
            return None;
        }
        let mut within = (index - start) % cycle;
        for param in self.repeated {
            if within < param.numbers as usize {
                return Some((param, within));
            }
            within -= param.numbers as usize;
        }
        None
    }

    pub fn markdown(&self) -> String {
        let mut text = format!(
            "**{}** — `{}`\n\n{}",
            self.keyword, self.synopsis, self.summary
        );
        if let Some(default) = self.default {
            text.push_str(&format!("\n\nDefault: {default}."));
        }
        text
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_keyword_of_the_lexer_that_takes_arguments_is_documented() {
        for kind in raykit_lexer::KEYWORDS {
            let text = kind.keyword_text().unwrap();
            let plain = [
                "verbose",
                "quiet",
                "jitter",
                "nojitter",
                "gauss",
                "end",
                "component",
                "range",
                "smooth",
                "textsurf",
                "tile",
                "map",
                "uv",
                "spherical",
                "cylindrical",
                "planar",
            ];
            if !plain.contains(&text) {
                assert!(keyword_doc(text).is_some(), "`{text}` has no documentation");
            }
        }
    }

    #[test]
    fn numbers_find_their_parameter() {
        let name = |doc: &KeywordDoc, i| doc.param_of_number(i).map(|(p, at)| (p.name, at));
        let sphere = keyword_doc("sphere").unwrap();
        assert_eq!(name(sphere, 0), Some(("radius", 0)));
        assert_eq!(name(sphere, 2), Some(("centre", 1)));
        assert_eq!(name(sphere, 4), None);
        let blob = keyword_doc("blob").unwrap();
        assert_eq!(name(blob, 0), Some(("threshold", 0)));
        assert_eq!(name(blob, 1), Some(("strength", 0)));
        assert_eq!(name(blob, 3), Some(("centre", 0)));
        assert_eq!(name(blob, 6), Some(("strength", 0)));
        let polygon = keyword_doc("polygon").unwrap();
        assert_eq!(name(polygon, 3), Some(("vertex", 0)));
    }
}
