//! One test per production of GRAMMAR.md: each alternative is accepted and
//! builds the right node; each arity error is caught with a message in
//! words.

mod common;

use common::{number, only_item, parse_text};
use raykit_parser::ast::*;

fn primitive(text: &str) -> Primitive {
    match only_item(text) {
        ItemKind::Instance(instance) => match instance.object.kind {
            ObjectKind::Primitive { primitive, .. } => primitive,
            other => panic!("{text}: not a primitive: {other:?}"),
        },
        other => panic!("{text}: not an object: {other:?}"),
    }
}

#[test]
fn camera_and_image_settings() {
    assert!(matches!(only_item("eyep 0 -8 0"), ItemKind::Eyep(eyep) if eyep.transforms.is_empty()));
    assert!(
        matches!(only_item("eyep 0 1 0 rotate 0 0 1 (time*10)"), ItemKind::Eyep(eyep) if eyep.transforms.len() == 1)
    );
    assert!(matches!(only_item("lookp 0 0 0"), ItemKind::Lookp(_)));
    assert!(matches!(only_item("up 0 0 1"), ItemKind::Up(_)));
    assert!(matches!(
        only_item("fov 45"),
        ItemKind::Fov { vertical: None, .. }
    ));
    assert!(matches!(
        only_item("fov 45 30"),
        ItemKind::Fov {
            vertical: Some(_),
            ..
        }
    ));
    assert!(matches!(only_item("aperture 0.1"), ItemKind::Aperture(_)));
    assert!(matches!(only_item("focaldist 10"), ItemKind::Focaldist(_)));
    assert!(matches!(only_item("eyesep .5"), ItemKind::Eyesep(_)));
    assert!(matches!(
        only_item("screen 640 480"),
        ItemKind::Screen { .. }
    ));
    assert!(matches!(
        only_item("resolution 640 480"),
        ItemKind::Screen { .. }
    ));
    assert!(matches!(
        only_item("window 0 10 0 10"),
        ItemKind::Window { .. }
    ));
    assert!(matches!(only_item("crop 0 .5 0 .5"), ItemKind::Crop { .. }));
    assert!(matches!(
        only_item("report"),
        ItemKind::Report(report) if matches!(*report, Report {
            verbose: false,
            quiet: false,
            lines: None,
            file: None
        })
    ));
    assert!(matches!(
        only_item("report verbose quiet 10 log.txt"),
        ItemKind::Report(report) if matches!(*report, Report {
            verbose: true,
            quiet: true,
            lines: Some(_),
            file: Some(_)
        })
    ));
    assert!(matches!(only_item("maxdepth 5"), ItemKind::Maxdepth(_)));
    assert!(matches!(
        only_item("sample 3"),
        ItemKind::Sample { jitter: None, .. }
    ));
    assert!(matches!(
        only_item("sample 3 jitter"),
        ItemKind::Sample {
            jitter: Some(true),
            ..
        }
    ));
    assert!(matches!(
        only_item("sample 1 nojitter"),
        ItemKind::Sample {
            jitter: Some(false),
            ..
        }
    ));
    assert!(matches!(
        only_item("filter box"),
        ItemKind::Filter {
            kind: FilterKind::Box,
            width: None
        }
    ));
    assert!(matches!(
        only_item("filter gauss 1.5"),
        ItemKind::Filter {
            kind: FilterKind::Gauss,
            width: Some(_)
        }
    ));
    assert!(matches!(
        only_item("contrast .2 .15 .3"),
        ItemKind::Contrast(_)
    ));
    assert!(matches!(
        only_item("cutoff .002"),
        ItemKind::Cutoff(cutoff) if matches!(*cutoff, Intensity::Grey(_))
    ));
    assert!(matches!(
        only_item("cutoff .1 .2 .3"),
        ItemKind::Cutoff(cutoff) if matches!(*cutoff, Intensity::Color(_))
    ));
    assert!(matches!(
        only_item("background .1 .3 .8"),
        ItemKind::Background(_)
    ));
    assert!(matches!(only_item("shadowtransp"), ItemKind::Shadowtransp));
    assert!(
        matches!(only_item("outfile ../out/pic.rle"), ItemKind::Outfile(name) if &*name.text == "../out/pic.rle")
    );
    assert!(matches!(only_item("frames 32"), ItemKind::Frames(_)));
    assert!(matches!(only_item("starttime -1"), ItemKind::Starttime(e) if number(&e) == -1.0));
    assert!(matches!(only_item("shutter 1"), ItemKind::Shutter(_)));
    assert!(matches!(
        only_item("framelength 1"),
        ItemKind::Framelength(_)
    ));
    assert!(matches!(only_item("print (1+2)"), ItemKind::Print(_)));
    assert!(
        matches!(only_item("define spin (linear(0, 0, 30, 360))"), ItemKind::Define { name, .. } if &*name.text == "spin")
    );
}

#[test]
fn every_light_type() {
    let light = |text: &str| match only_item(text) {
        ItemKind::Light(light) => light,
        other => panic!("{other:?}"),
    };
    assert!(matches!(light("light .3 ambient").kind, LightKind::Ambient));
    assert!(matches!(
        light("light 1 1 1 point 1 2 3").intensity,
        Intensity::Color(_)
    ));
    let point = light("light 1 point 1 2 3 noshadow");
    assert!(point.noshadow && matches!(point.intensity, Intensity::Grey(_)));
    assert!(matches!(
        light("light 1 directional 1 -1 1").kind,
        LightKind::Directional { .. }
    ));
    assert!(matches!(
        light("light 1 extended 1.5 -15 20 15").kind,
        LightKind::Extended { .. }
    ));
    assert!(matches!(
        light("light 1 spot 0 0 10 0 0 0 20").kind,
        LightKind::Spot { angles: None, .. }
    ));
    assert!(matches!(
        light("light 1 spot 0 0 10 0 0 0 20 10 15").kind,
        LightKind::Spot {
            angles: Some(_),
            ..
        }
    ));
    assert!(matches!(
        light("light 1 area 0 0 5 1 0 5 4 0 1 5 4").kind,
        LightKind::Area { .. }
    ));
}

#[test]
fn surfaces_named_modified_cursurf_and_inline() {
    let ItemKind::SurfaceDef(def) = only_item("surface red ambient .2 0 0 diffuse .8 0 0 specpow 20 reflective .5 transparent .1 index 1.5 extinct .1 translucency .5 1 1 1 10 body 1 1 1 noshadow specular 1 1 1") else {
        panic!()
    };
    assert_eq!(&*def.name.text, "red");
    let surface = def.surface.unwrap();
    assert!(matches!(surface.base, SurfaceBase::Inline));
    assert_eq!(surface.components.len(), 11);
    assert!(matches!(
        only_item("surface black"),
        ItemKind::SurfaceDef(definition) if definition.surface.is_none()
    ));
    let ItemKind::SurfaceDef(copy) = only_item("surface red2 red diffuse 1 0 0") else {
        panic!()
    };
    assert!(matches!(copy.surface.unwrap().base, SurfaceBase::Named(n) if &*n.text == "red"));
    assert!(matches!(
        only_item("applysurf cursurf specpow 3"),
        ItemKind::ApplySurf(surface) if matches!(surface.base, SurfaceBase::Cursurf(_))
    ));
    // An inline surface is followed by the primitive's own numbers.
    let Primitive::Sphere(sphere) =
        primitive("sphere ambient .06 .05 .04 diffuse .9 .85 .8 1.0 0 0 0")
    else {
        panic!()
    };
    assert_eq!(number(&sphere.radius), 1.0);
    assert_eq!(number(&sphere.center.0[0]), 0.0);
}

#[test]
fn every_primitive() {
    assert!(matches!(primitive("sphere 1 0 0 0"), Primitive::Sphere(_)));
    assert!(matches!(
        primitive("sphere s1 1 0 0 0"),
        Primitive::Sphere(_)
    ));
    assert!(matches!(primitive("box -1 -1 -1 1 1 1"), Primitive::Box(_)));
    assert!(matches!(
        primitive("plane 0 0 0 0 0 1"),
        Primitive::Plane(_)
    ));
    assert!(matches!(
        primitive("disc 1 0 0 0 0 0 1"),
        Primitive::Disc(_)
    ));
    assert!(matches!(
        primitive("cylinder 1 0 0 0 0 0 1"),
        Primitive::Cylinder(_)
    ));
    assert!(matches!(
        primitive("cone 1 0 0 0 .5 0 0 1"),
        Primitive::Cone(_)
    ));
    assert!(matches!(
        primitive("torus 1 .2 0 0 0 0 0 1"),
        Primitive::Torus(_)
    ));
    assert!(matches!(
        primitive("triangle 0 0 0 1 0 0 0 1 0"),
        Primitive::Triangle { .. }
    ));
    assert!(matches!(
        primitive("triangle 0 0 0 0 0 1  1 0 0 0 0 1  0 1 0 0 0 1"),
        Primitive::PhongTriangle { .. }
    ));
    assert!(matches!(
        primitive("triangleuv 0 0 0 0 0 1 0 0  1 0 0 0 0 1 1 0  0 1 0 0 0 1 0 1"),
        Primitive::TriangleUv { .. }
    ));
    assert!(
        matches!(primitive("polygon 0 0 0 1 0 0 1 1 0 0 1 0"), Primitive::Polygon { vertices } if vertices.len() == 4)
    );
    assert!(
        matches!(primitive("poly 0 0 0 1 0 0 1 1 0"), Primitive::Polygon { vertices } if vertices.len() == 3)
    );
    assert!(
        matches!(primitive("blob .5 1 1 0 0 0 1 1 1 0 0"), Primitive::Blob(blob) if blob.elements.len() == 2)
    );
    assert!(
        matches!(primitive("heightfield hf.dat"), Primitive::Heightfield { file } if &*file.text == "hf.dat")
    );
    assert!(
        matches!(primitive("heightfield s1 ../data/hf.dat"), Primitive::Heightfield { file } if &*file.text == "../data/hf.dat")
    );
}

#[test]
fn signs_are_separate_and_apply_to_the_number() {
    let Primitive::Sphere(sphere) = primitive("sphere 1 - 1 0 0") else {
        panic!()
    };
    assert_eq!(number(&sphere.center.0[0]), -1.0);
}

#[test]
fn aggregates_csg_names_and_instances() {
    let ItemKind::Instance(list) = only_item(
        "list sphere 1 0 0 0 surface s diffuse 1 1 1 applysurf s name n sphere 1 0 0 0 end",
    ) else {
        panic!()
    };
    let ObjectKind::Aggregate(aggregate) = list.object.kind else {
        panic!()
    };
    assert!(matches!(aggregate.kind, AggregateKind::List));
    assert_eq!(aggregate.items.len(), 4);
    assert!(aggregate.end.is_some());
    let ItemKind::Instance(grid) = only_item("grid 3 2 1 sphere 1 0 0 0 end") else {
        panic!()
    };
    assert!(matches!(
        grid.object.kind,
        ObjectKind::Aggregate(Aggregate {
            kind: AggregateKind::Grid { .. },
            ..
        })
    ));
    for csg in ["union", "intersect", "difference"] {
        let text = format!("{csg} sphere 1 0 0 0 box 0 0 0 1 1 1 end");
        assert!(matches!(only_item(&text), ItemKind::Instance(_)), "{csg}");
    }
    let ItemKind::NameDef(def) = only_item("name coin list cylinder 1 0 0 0 0 0 .2 end") else {
        panic!()
    };
    assert_eq!(&*def.name.text, "coin");
    let ItemKind::Instance(reference) =
        only_item("object copper coin rotate 1 -1 0 (spin) translate 0 0 1")
    else {
        panic!()
    };
    assert!(
        matches!(reference.object.kind, ObjectKind::Reference { surface: Some(_), ref name } if &*name.text == "coin")
    );
    assert_eq!(reference.transforms.len(), 2);
    let ItemKind::Instance(bare) = only_item("object coin") else {
        panic!()
    };
    assert!(matches!(
        bare.object.kind,
        ObjectKind::Reference { surface: None, .. }
    ));
}

#[test]
fn every_transform() {
    let ItemKind::Instance(instance) = only_item(
        "sphere 1 0 0 0 translate 1 2 3 scale 2 2 2 rotate 0 0 1 90 transform 1 0 0 0 1 0 0 0 1 transform 1 0 0 0 1 0 0 0 1 5 5 5",
    ) else {
        panic!()
    };
    let kinds: Vec<_> = instance.transforms.iter().map(|t| &t.kind).collect();
    assert!(matches!(
        kinds[..],
        [
            TransformKind::Translate(_),
            TransformKind::Scale(_),
            TransformKind::Rotate { .. },
            TransformKind::Matrix {
                translation: None,
                ..
            },
            TransformKind::Matrix {
                translation: Some(_),
                ..
            }
        ]
    ));
}

#[test]
fn every_texture_and_mapping() {
    let textures = [
        "checker red",
        "checker diffuse .8 .1 .05",
        "blotch .5 red",
        "bump .2",
        "marble",
        "marble planet.map",
        "fbm 0 1 .3 2 6 -.2",
        "fbm 0 1 .3 2 6 -.2 planet.map",
        "fbmbump 0 1 .3 2 6",
        "wood",
        "gloss .5",
        "cloud 1 .5 2 6 .1 .5 1",
        "sky 1 .5 2 6 .1 .5",
        "stripe white 0.1 3",
        "stripe white 0.1 3 map cylindrical",
        "windy 1 1 1 1 6 1 1 0",
        "mount planet.map .5 1",
        "image mandrill.rle",
        "image ../img/m.rle component diffuse range 1 0 smooth textsurf white tile 2 2 map uv",
        "image m.rle component bump map planar 0 0 0 0 0 1 1 0 0",
        "image m.rle map spherical",
    ];
    for texture in textures {
        let text = format!("sphere 1 0 0 0 texture {texture} scale 2 2 2");
        let ItemKind::Instance(instance) = only_item(&text) else {
            panic!()
        };
        assert_eq!(instance.textures.len(), 1, "{texture}");
        assert!(
            !matches!(instance.textures[0].kind, TextureKind::Invalid),
            "{texture}"
        );
        assert_eq!(instance.textures[0].transforms.len(), 1, "{texture}");
    }
}

#[test]
fn atmosphere_effects() {
    let ItemKind::Atmosphere(atmosphere) = only_item(
        "atmosphere 1 fog .5 .5 .5 10 10 10 mist 1 1 1 .5 .5 .5 0 1 fogdeck 1 0 1 1 1 1 6 1 1 1 1 1 1",
    ) else {
        panic!()
    };
    assert!(atmosphere.index.is_some());
    assert_eq!(atmosphere.effects.len(), 3);
    assert!(
        matches!(only_item("atmosphere fog .5 .5 .5 10 10 10"), ItemKind::Atmosphere(a) if a.index.is_none())
    );
}

#[test]
fn expressions_follow_rayshade_precedence() {
    let define = |text: &str| match only_item(&format!("define x {text}")) {
        ItemKind::Define { value, .. } => value,
        other => panic!("{other:?}"),
    };
    let ExprKind::Paren(inner) = define("(-2^2)").kind else {
        panic!()
    };
    assert!(
        matches!(&inner.kind, ExprKind::Unary(UnaryOp::Neg, operand) if matches!(operand.kind, ExprKind::Binary(BinaryOp::Pow, _)))
    );
    let ExprKind::Paren(inner) = define("(1 + 2 * 3)").kind else {
        panic!()
    };
    assert!(
        matches!(&inner.kind, ExprKind::Binary(BinaryOp::Add, sides) if matches!(sides[1].kind, ExprKind::Binary(BinaryOp::Mul, _)))
    );
    let ExprKind::Paren(inner) = define("(2 ^ 3 ^ 2)").kind else {
        panic!()
    };
    assert!(
        matches!(&inner.kind, ExprKind::Binary(BinaryOp::Pow, sides) if matches!(sides[1].kind, ExprKind::Binary(BinaryOp::Pow, _)))
    );
    let ExprKind::Paren(inner) = define("(a-b)").kind else {
        panic!()
    };
    assert!(
        matches!(&inner.kind, ExprKind::Var(name) if &*name.text == "a-b"),
        "a-b is one name"
    );
    let ExprKind::Paren(inner) = define("(hypot(3, 4) % 2 - sin(pi/2))").kind else {
        panic!()
    };
    assert!(matches!(inner.kind, ExprKind::Binary(BinaryOp::Sub, _)));
    let ExprKind::Paren(inner) = define("(linear(0, 0, length, 360 * flips))").kind else {
        panic!()
    };
    assert!(matches!(&inner.kind, ExprKind::Call(call) if call.args.len() == 4));
}

#[test]
fn arity_errors_say_what_was_expected() {
    let cases = [
        ("sphere 1 2 3", "`sphere` takes a radius and a centre: 4 numbers, found 3"),
        ("box 0 0 0 1 1", "`box` takes two opposite corners: 6 numbers, found 5"),
        ("plane 0 0 0 0 0", "`plane` takes a point and a normal: 6 numbers, found 5"),
        ("disc 1 0 0 0 0 0", "`disc` takes a radius, a centre and a normal: 7 numbers, found 6"),
        ("triangle 0 0 0 1 0 0 0 1", "`triangle` takes three vertices x y z, or three vertices each followed by its normal: 9 or 18 numbers, found 8"),
        ("polygon 0 0 0 1 0", "`polygon` takes its vertices, x y z each: a multiple of 3 numbers, at least 3, found 5"),
        ("eyep 0 1", "`eyep` takes the eye position x y z: 3 numbers, found 2"),
        ("fov 1 2 3", "`fov` takes the horizontal and optionally the vertical field of view in degrees: 1 or 2 numbers, found 3"),
        ("screen 640", "`screen` takes the image width and height in pixels: 2 numbers, found 1"),
        ("light 1 1 point 0 0 0", "`light` takes a grey level or an r g b colour: 1 or 3 numbers, found 2"),
        ("light 1 spot 0 0 0 1 1 1", "`spot` takes a position, a point it aims at, a falloff and optionally the inner and outer angles: 7 or 9 numbers, found 6"),
        ("sphere 1 0 0 0 translate 1 2", "`translate` takes x y z: 3 numbers, found 2"),
        ("sphere 1 0 0 0 rotate 0 0 1", "`rotate` takes an axis x y z and an angle in degrees: 4 numbers, found 3"),
        ("surface s ambient 1 1", "`ambient` takes a colour: r g b: 3 numbers, found 2"),
        ("sphere 1 0 0 0 texture fbm 1 2", "`fbm` takes an offset, a scale, h, lambda, octaves and a threshold: 6 numbers, found 2"),
    ];
    for (text, message) in cases {
        let parsed = parse_text(text);
        assert_eq!(parsed.messages(), vec![message.to_owned()], "{text}");
    }
}

#[test]
fn keywords_cannot_be_names() {
    let parsed =
        parse_text("surface wood diffuse 1 1 1\nname sphere list sphere 1 0 0 0 end\ndefine box 3");
    assert_eq!(
        parsed.messages(),
        vec![
            "`wood` is a keyword and cannot name a surface",
            "`sphere` is a keyword and cannot name an object",
            "`box` is a keyword and cannot name a variable",
        ]
    );
    assert_eq!(parsed.error_texts(), vec!["wood", "sphere", "box"]);
    assert_eq!(parsed.items().len(), 3, "the definitions are kept");
}

#[test]
fn recovery_reports_every_independent_error() {
    let text = "\
eyep 0 -8
sphere 1 0 0 0
light 1 flashlight 0 0 0
surface s ambient 1 1
box 0 0 0 1 1 1
polygon 0 0 0 1
fov 1 2 3
plane 0 0 0 0 0 1
";
    let parsed = parse_text(text);
    assert_eq!(
        parsed.parse.diagnostics.len(),
        5,
        "{:#?}",
        parsed.messages()
    );
    let lines: Vec<u32> = parsed
        .parse
        .diagnostics
        .iter()
        .map(|d| parsed.db.get(d.span.file).line_col(d.span.start).line + 1)
        .collect();
    assert_eq!(lines, vec![1, 3, 4, 6, 7]);
    let kept = parsed
        .items()
        .iter()
        .filter(|i| matches!(i.kind, ItemKind::Instance(_)))
        .count();
    assert!(kept >= 3, "the good objects survive");
}

#[test]
fn structural_errors() {
    let parsed = parse_text("list sphere 1 0 0 0");
    assert_eq!(parsed.messages(), vec!["this `list` has no `end`"]);
    let parsed = parse_text("sphere 1 0 0 0 end");
    assert_eq!(
        parsed.messages(),
        vec!["`end` has no `list`, `grid`, `union`, `intersect` or `difference` to close"]
    );
    let parsed = parse_text("list eyep 0 0 0 sphere 1 0 0 0 end");
    assert_eq!(parsed.messages(), vec!["`eyep` cannot appear inside an aggregate: only objects, surfaces, `applysurf` and `name` can"]);
    let parsed = parse_text("sphere 1 0 0 0 foo");
    assert_eq!(
        parsed.messages(),
        vec!["expected an object, a surface, a light or a setting, found the name `foo`"]
    );
    let parsed = parse_text("define x (a /b)");
    assert_eq!(
        parsed.messages(),
        vec!["`/b` reads as a file name, not a division: write spaces around `/`"]
    );
    let parsed = parse_text("light 1 flashlight");
    assert!(
        parsed.messages()[0].contains("a light type"),
        "{:?}",
        parsed.messages()
    );
}

#[test]
fn spans_point_at_the_source() {
    let parsed = parse_text("  sphere 1 2 3\n");
    assert_eq!(parsed.error_texts(), vec!["sphere 1 2 3"]);
    let parsed = parse_text("sphere 1 0 0 0 translate 1 2\n");
    assert_eq!(parsed.error_texts(), vec!["translate 1 2"]);
}

/// Every keyword that takes numbers, given one number too few (or too
/// many), reports its own count.
#[test]
fn every_arity_error_is_caught() {
    let cases: &[(&str, &str, usize)] = &[
        ("lookp 0 0", "lookp", 2),
        ("up 0 0", "up", 2),
        ("aperture", "aperture", 0),
        ("focaldist 1 2", "focaldist", 2),
        ("eyesep", "eyesep", 0),
        ("resolution 1 2 3", "screen", 3),
        ("window 0 1 2", "window", 3),
        ("crop 0 1 2", "crop", 3),
        ("maxdepth", "maxdepth", 0),
        ("sample", "sample", 0),
        ("contrast 1 2", "contrast", 2),
        ("cutoff 1 2", "cutoff", 2),
        ("background 1 2", "background", 2),
        ("frames", "frames", 0),
        ("starttime", "starttime", 0),
        ("shutter 1 2", "shutter", 2),
        ("framelength", "framelength", 0),
        ("print", "print", 0),
        ("define x", "define", 0),
        ("report 1 2", "report", 2),
        ("filter box 1 2", "filter", 2),
        ("light 1 point 1 2", "point", 2),
        ("light 1 directional 1 2", "directional", 2),
        ("light 1 extended 1 2 3", "extended", 3),
        ("light 1 area 0 0 0 1 0 0 4 0 1 0", "area", 10),
        ("atmosphere 1 2 fog 1 1 1 1 1 1", "atmosphere", 2),
        ("atmosphere fog 1 1 1 1 1", "fog", 5),
        ("atmosphere mist 1 1 1 1 1 1 1", "mist", 7),
        ("atmosphere fogdeck 1 1 1 1 1 1 1 1 1 1 1 1", "fogdeck", 12),
        ("cylinder 1 0 0 0 0 0", "cylinder", 6),
        ("cone 1 0 0 0 1 0 0", "cone", 7),
        ("torus 1 .2 0 0 0 0 0", "torus", 7),
        ("triangleuv 0 0 0 0 0 1 0 0", "triangleuv", 8),
        ("blob .5 1 1 0 0", "blob", 5),
        ("grid 1 1 sphere 1 0 0 0 end", "grid", 2),
        ("sphere 1 0 0 0 scale 1 1", "scale", 2),
        (
            "sphere 1 0 0 0 transform 1 0 0 0 1 0 0 0 1 1",
            "transform",
            10,
        ),
        ("surface s diffuse 1 1", "diffuse", 2),
        ("surface s specular 1", "specular", 1),
        ("surface s body", "body", 0),
        ("surface s specpow", "specpow", 0),
        ("surface s reflect", "reflect", 0),
        ("surface s transparent", "transp", 0),
        ("surface s index", "index", 0),
        ("surface s extinct", "extinct", 0),
        ("surface s translu .5 1 1 1", "translu", 4),
        ("sphere 1 0 0 0 texture blotch red", "blotch", 0),
        ("sphere 1 0 0 0 texture bump", "bump", 0),
        ("sphere 1 0 0 0 texture fbmbump 1 2 3 4", "fbmbump", 4),
        ("sphere 1 0 0 0 texture gloss", "gloss", 0),
        ("sphere 1 0 0 0 texture cloud 1 2 3 4 5 6", "cloud", 6),
        ("sphere 1 0 0 0 texture sky 1 2 3 4 5", "sky", 5),
        ("sphere 1 0 0 0 texture stripe red 1", "stripe", 1),
        ("sphere 1 0 0 0 texture windy 1 2 3 4 5 6 7", "windy", 7),
        ("sphere 1 0 0 0 texture mount planet.map 1", "mount", 1),
        ("sphere 1 0 0 0 texture image m.rle range 1", "range", 1),
        ("sphere 1 0 0 0 texture image m.rle tile 1", "tile", 1),
        (
            "sphere 1 0 0 0 texture image m.rle map planar 0 0 0",
            "map",
            3,
        ),
    ];
    for &(text, keyword, found) in cases {
        let parsed = parse_text(text);
        let messages = parsed.messages();
        assert_eq!(messages.len(), 1, "{text}: {messages:?}");
        let message = &messages[0];
        assert!(
            message.starts_with(&format!("`{keyword}` takes "))
                && message.ends_with(&format!(", found {found}")),
            "{text}: {message}"
        );
    }
}

// Input nested far deeper than any scene needs: the parser answers with one
// error that names the limit, in bounded memory, and the tree it builds can
// be dropped on a small thread stack (the language server analyses on
// threads of 2 MiB).

const DEPTH: usize = 100_000;

/// Parses and drops `text` on a thread with a 2 MiB stack; returns the
/// messages.
fn messages_on_a_small_stack(text: String) -> Vec<String> {
    std::thread::Builder::new()
        .stack_size(2 << 20)
        .spawn(move || parse_text(&text).messages())
        .unwrap()
        .join()
        .expect("parsing and dropping overflowed a 2 MiB stack")
}

#[test]
fn every_way_of_nesting_an_expression_meets_the_limit() {
    let open = "(".repeat(DEPTH);
    let close = ")".repeat(DEPTH);
    let ones = vec!["1"; DEPTH];
    for (how, expression) in [
        ("parentheses", format!("({open}1{close})")),
        ("calls", format!("({}1{close})", "sin(".repeat(DEPTH))),
        ("a sum", format!("({})", ones.join("+"))),
        ("powers", format!("({})", ones.join("^"))),
        ("signs", format!("({}1)", "-".repeat(DEPTH))),
    ] {
        let messages = messages_on_a_small_stack(format!("sphere {expression} 0 0 0\n"));
        assert_eq!(
            messages,
            ["this expression nests more than 256 deep, the most raykit reads"],
            "{how}"
        );
    }
}

#[test]
fn expressions_up_to_the_limit_are_read() {
    let depth = 200;
    let text = format!("sphere {}1{} 0 0 0\n", "(".repeat(depth), ")".repeat(depth));
    assert_eq!(messages_on_a_small_stack(text), Vec::<String>::new());
}

#[test]
fn aggregates_nested_past_the_parsers_limit_are_skipped_to_their_end() {
    let text = format!(
        "{}sphere 1 0 0 0\n{}sphere 2 0 0 0\n",
        "list\n".repeat(DEPTH),
        "end\n".repeat(DEPTH)
    );
    // The scene model reports objects nested this deep; the parser only
    // has to stop descending and find the object after them.
    assert_eq!(
        messages_on_a_small_stack(text.clone()),
        Vec::<String>::new()
    );
    let parsed = std::thread::Builder::new()
        .stack_size(2 << 20)
        .spawn(move || {
            let parsed = parse_text(&text);
            let last = parsed.items().last().map(|item| item.kind.clone());
            (parsed.items().len(), last)
        })
        .unwrap()
        .join()
        .unwrap();
    assert_eq!(parsed.0, 2);
    let Some(ItemKind::Instance(instance)) = parsed.1 else {
        panic!("the sphere after the lists: {:?}", parsed.1)
    };
    assert!(matches!(instance.object.kind, ObjectKind::Primitive { .. }));
}

#[test]
fn a_misspelt_keyword_gets_the_nearest_item_keyword_offered() {
    let parsed = parse_text("spere 1 0 0 0\nsphere 1 0 0 0\n");
    let diagnostic = &parsed.parse.diagnostics[0];
    assert!(
        diagnostic.message.contains("found the name `spere`"),
        "{diagnostic:?}"
    );
    assert_eq!(diagnostic.label, "did you mean `sphere`?");
    let fix = &diagnostic.fixes[0];
    assert!(!fix.safe);
    assert_eq!(parsed.db.text(fix.edits[0].span), "spere");
    assert_eq!(fix.edits[0].replacement, "sphere");
    // A name far from every keyword gets no guess.
    let parsed = parse_text("teapot 1 0 0 0\n");
    assert!(parsed.parse.diagnostics[0].fixes.is_empty());
    assert_eq!(parsed.parse.diagnostics[0].label, "");
}
