//! Whatever the parser makes of arbitrary input, building a scene from it
//! must not panic.

mod support;

use proptest::prelude::*;
use raykit_scene::{build, BuildOptions, Convention};

const WORDS: &[&str] = &[
    "eyep",
    "lookp",
    "up",
    "fov",
    "aperture",
    "focaldist",
    "eyesep",
    "screen",
    "window",
    "crop",
    "report",
    "maxdepth",
    "sample",
    "filter",
    "box",
    "gauss",
    "contrast",
    "cutoff",
    "background",
    "shadowtransp",
    "outfile",
    "frames",
    "starttime",
    "shutter",
    "framelength",
    "print",
    "define",
    "light",
    "ambient",
    "point",
    "directional",
    "extended",
    "spot",
    "area",
    "noshadow",
    "atmosphere",
    "mist",
    "fog",
    "fogdeck",
    "surface",
    "applysurf",
    "cursurf",
    "diffuse",
    "specular",
    "specpow",
    "reflect",
    "transp",
    "index",
    "translu",
    "body",
    "extinct",
    "name",
    "object",
    "list",
    "grid",
    "union",
    "intersect",
    "difference",
    "end",
    "sphere",
    "plane",
    "disc",
    "cylinder",
    "cone",
    "torus",
    "triangle",
    "triangleuv",
    "polygon",
    "blob",
    "heightfield",
    "translate",
    "scale",
    "rotate",
    "transform",
    "texture",
    "checker",
    "bump",
    "marble",
    "wood",
    "stripe",
    "image",
    "map",
    "uv",
    "planar",
    "(",
    ")",
    ",",
    "+",
    "-",
    "*",
    "/",
    "%",
    "^",
    "0",
    "1",
    "-1",
    "2.5",
    "1e308",
    "1e999",
    "0.0",
    "time",
    "frame",
    "pi",
    "linear",
    "sin",
    "hypot",
    "x",
    "red",
    "s-1",
];

fn pipeline(text: String, convention: Convention) {
    let parse = support::parse("fuzz.ray", None, text.into_bytes()).1;
    let built = build(
        &parse.file,
        &BuildOptions {
            frame: 3,
            convention,
            ..BuildOptions::default()
        },
    );
    let scene = &built.scene;
    let _ = (
        scene.primitive_counts(),
        scene.view(),
        scene.environment(7, 1.5),
    );
    scene.for_each_primitive_instance(|_| {});
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(300))]

    #[test]
    fn token_soup_never_panics(words in prop::collection::vec(prop::sample::select(WORDS), 0..300), program in any::<bool>()) {
        let convention = if program { Convention::Rayshade4 } else { Convention::Guide };
        pipeline(words.join(" "), convention);
    }
}

#[test]
fn animated_names_and_odd_numbers() {
    pipeline(
        "define a (time) define b (a * a % 0) define a (b) print (1 % 0) \
         sphere (b) 0 0 0 rotate 0 0 0 (a) translate (1e999) (-1e999) (0/0) \
         name n list object n end object n object m screen 1e300 -5 fov (frame)"
            .into(),
        Convention::Guide,
    );
}
