//! The example scenes shipped with rayshade 4.0, through the preprocessor,
//! the parser and the scene model. The expected numbers are read off the
//! scene files by hand.

mod support;

use std::collections::BTreeMap;
use std::path::Path;

use glam::{DAffine3, DVec3};
use raykit_scene::{
    build, AggregateKind, BuildOptions, LightKind, NodeKind, Primitive, SceneBuild, SurfaceId,
    TextureKind,
};

const EXAMPLES: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/../../../shared/scenes/rayshade4-examples"
);

const ALL: [&str; 12] = [
    "ashtray.ray",
    "balls.ray",
    "blob.ray",
    "boxball.ray",
    "coin.ray",
    "csg.ray",
    "glass.ray",
    "mtv.ray",
    "planet.ray",
    "pool.ray",
    "solids.ray",
    "stripe.ray",
];

fn load_at(name: &str, options: &BuildOptions) -> SceneBuild {
    let path = Path::new(EXAMPLES).join(name);
    let bytes = std::fs::read(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let (preprocessed, parse) = support::parse(name, Some(path), bytes);
    assert!(
        preprocessed.diagnostics.is_empty(),
        "{name}: {:?}",
        preprocessed.diagnostics
    );
    assert!(
        parse.diagnostics.is_empty(),
        "{name}: {:?}",
        parse.diagnostics
    );
    build(&parse.file, options)
}

fn load(name: &str) -> SceneBuild {
    let build = load_at(name, &BuildOptions::default());
    assert!(
        build.diagnostics.is_empty(),
        "{name}: {:?}",
        build.diagnostics
    );
    build
}

fn counts(pairs: &[(&'static str, usize)]) -> BTreeMap<&'static str, usize> {
    pairs.iter().copied().collect()
}

fn close(a: DVec3, b: DVec3) -> bool {
    (a - b).length() < 1e-9
}

fn named_surfaces(build: &SceneBuild) -> Vec<&str> {
    build
        .scene
        .surfaces
        .iter()
        .filter_map(|s| s.name.as_deref())
        .collect()
}

#[test]
fn every_example_builds_without_diagnostics() {
    for name in ALL {
        load(name);
    }
}

#[test]
fn balls() {
    let build = load("balls.ray");
    let scene = &build.scene;
    assert_eq!(scene.render.max_depth.value, 3);
    assert_eq!(scene.camera.eye.value, DVec3::new(2.1, 1.3, 1.7));
    assert!(scene.camera.look.is_set() && scene.camera.up.is_set());
    assert_eq!(scene.camera.hfov.value, 45.0);
    assert_eq!(scene.render.screen.value, [256, 256]);
    assert_eq!(
        scene.render.background.value,
        DVec3::new(0.078, 0.361, 0.753)
    );
    assert_eq!(named_surfaces(&build), ["s1", "s2"]);
    assert_eq!(
        scene.primitive_counts(),
        counts(&[("plane", 1), ("sphere", 10)])
    );
    assert_eq!(scene.light_count(), 3);
    assert!(scene
        .lights
        .iter()
        .all(|l| l.intensity == DVec3::splat(0.288675)));
    assert_eq!(
        scene.lights[1].kind,
        LightKind::Point {
            position: DVec3::new(1.0, -4.0, 4.0)
        }
    );
    assert!(scene.fallback_light().is_none());
    let s2 = scene.surface(SurfaceId(2));
    assert_eq!(s2.attributes.specpow, 3.0);
    assert_eq!(s2.attributes.reflect, 0.5);
    // The first sphere is bump-mapped; the texture is scaled by 0.04.
    let mut textured = Vec::new();
    scene.for_each_primitive_instance(|p| {
        let node = scene.node(p.node);
        if let Some(texture) = node.textures().first() {
            textured.push((
                texture.kind.clone(),
                texture.transform.as_ref().unwrap().matrix,
            ));
        }
    });
    assert_eq!(textured.len(), 1);
    assert_eq!(textured[0].0, TextureKind::Bump { scale: 0.3 });
    assert_eq!(textured[0].1, DAffine3::from_scale(DVec3::splat(0.04)));
}

/// coin.ray, with `starttime -1` and `framelength 1`: frame f starts at
/// time f - 1. Its defines, with length 30, flips 4, zenith 7:
///   spin   = linear(0, 0, 30, 1440)          the coin's rotation, degrees
///   ground = linear(0, 2, 30, -2)            its x and y
///   shift  = linear(0, 0, 30, 30) - 15
///   height = 7 * (1 - shift^2 / 225)         its z
/// Frame 0 is at time -1, before the interval, so linear gives its start
/// values: spin 0, ground 2, shift -15, height 0. Frame 16 is at time 15,
/// half way: spin 720 (two whole turns), ground 0, shift 0, height 7.
#[test]
fn coin_is_animated() {
    let frame = |frame| {
        let build = load_at(
            "coin.ray",
            &BuildOptions {
                frame,
                ..Default::default()
            },
        );
        assert!(build.diagnostics.is_empty(), "{:?}", build.diagnostics);
        build
    };
    let variable = |build: &SceneBuild, name: &str| {
        let variable = build
            .scene
            .variables
            .iter()
            .find(|v| &*v.name == name)
            .unwrap();
        (variable.value.value, variable.value.varies())
    };
    let coin_transforms = |build: &SceneBuild| {
        let mut found = Vec::new();
        build.scene.for_each_primitive_instance(|p| {
            if !matches!(p.primitive, Primitive::Plane(_)) {
                assert!(p.animated);
                found.push(p.world_from_object);
            }
        });
        assert_eq!(found.len(), 3, "a cylinder and two discs");
        found[0]
    };

    let start = frame(0);
    let scene = &start.scene;
    assert_eq!(scene.animation.frames.value, 32);
    assert_eq!(scene.animation.start_time.value, -1.0);
    assert_eq!(scene.animation.shutter.value, 1.0);
    assert_eq!(scene.animation.time, -1.0);
    assert_eq!(scene.camera.eye.value, DVec3::new(0.0, -9.0, 4.0));
    assert_eq!(scene.camera.look.value, DVec3::new(0.0, 0.0, 3.5));
    assert_eq!(scene.camera.hfov.value, 55.0);
    assert_eq!(scene.render.screen.value, [400, 400]);
    assert_eq!(
        (scene.render.samples.value, scene.render.jitter.value),
        (4, true)
    );
    assert_eq!(variable(&start, "length"), (30.0, false));
    assert_eq!(variable(&start, "spin"), (0.0, true));
    assert_eq!(variable(&start, "ground"), (2.0, true));
    assert_eq!(variable(&start, "shift"), (-15.0, true));
    assert_eq!(variable(&start, "height"), (0.0, true));
    let m = coin_transforms(&start);
    assert!(m.matrix3.abs_diff_eq(glam::DMat3::IDENTITY, 1e-12));
    assert!(close(m.translation, DVec3::new(2.0, 2.0, 0.0)));
    assert_eq!(scene.light_count(), 0);
    assert!(scene.fallback_light().is_some());
    assert_eq!(
        scene.primitive_counts(),
        counts(&[("cylinder", 1), ("disc", 2), ("plane", 1)])
    );

    let middle = frame(16);
    let scene = &middle.scene;
    assert_eq!(scene.animation.time, 15.0);
    assert_eq!(variable(&middle, "spin"), (720.0, true));
    assert_eq!(variable(&middle, "ground"), (0.0, true));
    assert_eq!(variable(&middle, "shift"), (0.0, true));
    assert_eq!(variable(&middle, "height"), (7.0, true));
    let m = coin_transforms(&middle);
    assert!(
        m.matrix3.abs_diff_eq(glam::DMat3::IDENTITY, 1e-9),
        "two whole turns"
    );
    assert!(close(m.translation, DVec3::new(0.0, 0.0, 7.0)));

    // The shutter stays open until time 16: spin 768 (48 degrees past two
    // turns), ground -2/15, shift 1, height 7 * (1 - 1/225).
    let (open, shut) = scene.animation.exposure(16);
    assert_eq!((open, shut), (15.0, 16.0));
    let env = scene.environment(16, shut);
    let instance = scene
        .nodes
        .iter()
        .find(|n| matches!(n.kind, NodeKind::Instance(_)))
        .unwrap();
    let transform = instance.transform().unwrap();
    let at_close = transform.matrix_at(&scene.exprs, &env, &mut Vec::new());
    let ground = 2.0 - 4.0 * 16.0 / 30.0;
    assert!(close(
        at_close.translation,
        DVec3::new(ground, ground, 7.0 * (1.0 - 1.0 / 225.0))
    ));
    let axis = DVec3::new(1.0, -1.0, 0.0).normalize();
    let expected = glam::DMat3::from_axis_angle(axis, 48f64.to_radians());
    assert!(at_close.matrix3.abs_diff_eq(expected, 1e-9));
}

#[test]
fn csg() {
    let build = load("csg.ray");
    let scene = &build.scene;
    let objects: Vec<&str> = scene.objects.iter().map(|o| &*o.name).collect();
    assert_eq!(
        objects,
        ["letter_c", "s1", "s3", "letter_s", "g3", "letter_g", "csg"]
    );
    // `s1` is both an object and a surface: separate namespaces.
    assert_eq!(named_surfaces(&build), ["white", "s1", "lgreen"]);
    let unused: Vec<&str> = build.names.unused().map(|(_, d)| &*d.name).collect();
    assert_eq!(unused, ["lgreen"]);
    let expected = counts(&[("box", 7), ("cylinder", 8), ("disc", 16), ("plane", 3)]);
    assert_eq!(scene.primitive_counts(), expected);
    assert_eq!(scene.written_primitive_counts(), expected);
    assert_eq!(scene.light_count(), 3);
    assert!(scene
        .light_sources()
        .all(|l| matches!(l.kind, LightKind::Directional { .. })));
    assert_eq!(scene.camera.eye.value, DVec3::new(10.0, -13.0, 8.0));
    assert_eq!(scene.camera.hfov.value, 20.0);
    // `object s1 csg`: the letters take surface s1, the planes white.
    let mut surfaces = BTreeMap::new();
    scene.for_each_primitive_instance(|p| {
        *surfaces
            .entry(scene.surface(p.surface).name.as_deref().unwrap())
            .or_insert(0) += 1;
    });
    assert_eq!(surfaces, BTreeMap::from([("s1", 31), ("white", 3)]));
    let csg = scene.object(raykit_scene::ObjectId(6));
    let NodeKind::Aggregate(root) = &scene.node(csg.root.unwrap()).kind else {
        panic!("csg is an aggregate");
    };
    assert_eq!(root.kind, AggregateKind::Difference);
    assert_eq!(root.children.len(), 2);
}

#[test]
fn mtv() {
    let build = load("mtv.ray");
    let scene = &build.scene;
    assert_eq!(scene.camera.eye.value, DVec3::new(0.0, 20.0, 8.0));
    assert_eq!(scene.camera.look.value, DVec3::new(0.0, 0.0, 3.5));
    assert_eq!(scene.render.max_depth.value, 10);
    assert_eq!(scene.render.screen.value, [100, 100]);
    assert_eq!(scene.light_count(), 1);
    assert_eq!(scene.lights[0].intensity, DVec3::ONE);
    assert_eq!(
        named_surfaces(&build),
        [
            "red",
            "green",
            "blue",
            "white",
            "glass",
            "redglass",
            "greenglass",
            "m_surf",
            "tv_surf"
        ]
    );
    // The default surface, nine named ones, and the checker's inline one.
    assert_eq!(scene.surfaces.len(), 11);
    assert_eq!(
        scene.primitive_counts(),
        counts(&[("box", 4), ("cylinder", 4), ("disc", 8), ("plane", 1)])
    );
    assert_eq!(
        scene.written_primitive_counts(),
        counts(&[("box", 4), ("cylinder", 1), ("disc", 2), ("plane", 1)])
    );
    let grid = scene.object(raykit_scene::ObjectId(1));
    assert_eq!(&*grid.name, "thingy");
    let NodeKind::Aggregate(thingy) = &scene.node(grid.root.unwrap()).kind else {
        panic!("thingy is a grid");
    };
    assert_eq!(thingy.kind, AggregateKind::Grid { voxels: [6, 6, 6] });
    // `(-4.5^0.5)`: the power binds tighter than the minus.
    let half = 4.5f64.sqrt();
    let first_box = scene
        .nodes
        .iter()
        .find_map(|n| match &n.kind {
            NodeKind::Primitive(Primitive::Box(b)) if b.low.z < 0.0 => Some((b.low, b.high)),
            _ => None,
        })
        .unwrap();
    assert_eq!(
        first_box,
        (DVec3::new(-half, -1.0, -half), DVec3::new(half, 1.0, half))
    );
}

#[test]
fn pool() {
    let build = load("pool.ray");
    let scene = &build.scene;
    assert_eq!(scene.render.max_depth.value, 2);
    assert_eq!(scene.camera.eye.value, DVec3::new(38.0, 100.0, 43.0));
    let distance = (38.0f64 * 38.0 + 100.0 * 100.0 + 43.0 * 43.0).sqrt();
    assert!((scene.view().eye_to_look - distance).abs() < 1e-12);
    assert_eq!(scene.light_count(), 1);
    assert_eq!(
        scene.lights[0].kind,
        LightKind::Point {
            position: DVec3::new(20.0, 0.0, 66.0)
        }
    );
    assert_eq!(scene.lights[0].intensity, DVec3::splat(1.4));
    assert_eq!(named_surfaces(&build).len(), 19);
    assert_eq!(
        scene.primitive_counts(),
        counts(&[("box", 6), ("plane", 6), ("sphere", 16)])
    );
    let floor = scene
        .surfaces
        .iter()
        .find(|s| s.name.as_deref() == Some("floor"))
        .unwrap();
    assert_eq!(floor.attributes.specpow, 18.0);
}

#[test]
fn glass() {
    let build = load("glass.ray");
    let scene = &build.scene;
    assert_eq!(named_surfaces(&build), ["glass", "white", "red"]);
    assert_eq!(
        scene.primitive_counts(),
        counts(&[("cone", 2), ("disc", 4), ("plane", 1), ("torus", 1)])
    );
    assert_eq!(scene.camera.hfov.value, 30.0);
    let mut drawn_with = Vec::new();
    scene.for_each_primitive_instance(|p| drawn_with.push(scene.surface(p.surface)));
    let glass = drawn_with[0];
    assert_eq!(glass.name.as_deref(), Some("glass"));
    assert_eq!(
        (glass.attributes.transp, glass.attributes.index),
        (1.0, 1.3)
    );
    assert_eq!(glass.attributes.body, DVec3::splat(0.8));
    let plane = drawn_with.last().unwrap();
    assert_eq!(plane.name, None);
    assert_eq!(plane.attributes.diffuse, DVec3::splat(0.7));
}

#[test]
fn boxball() {
    let build = load("boxball.ray");
    let scene = &build.scene;
    assert_eq!(scene.render.screen.value, [320, 256]);
    assert_eq!(scene.render.samples.value, 1);
    assert!(scene.render.report.value.verbose);
    assert!(!scene.camera.look.is_set());
    let view = scene.view();
    // The program's hfov·y/x, which raykit draws; the Guide's square
    // pixels beside it.
    assert_eq!(view.vfov, 12.0);
    let square = 2.0 * ((7.5f64).to_radians().tan() * 0.8).atan().to_degrees();
    assert!((view.vfov_square_pixels - square).abs() < 1e-12);
    assert!((view.vfov_square_pixels - 12.02468).abs() < 1e-5);
    assert_eq!(view.vfov_linear, 12.0);
    assert_eq!(view.aspect_ratio, 1.25);
    assert_eq!(
        scene.primitive_counts(),
        counts(&[("box", 27), ("plane", 1), ("sphere", 1)])
    );
    let mut boxes = Vec::new();
    scene.for_each_primitive_instance(|p| {
        if matches!(p.primitive, Primitive::Box(_)) {
            boxes.push(p.surface);
        }
    });
    // Every box takes the grid's `applysurf` surface; the sphere keeps
    // the default one.
    assert!(boxes
        .iter()
        .all(|s| *s == boxes[0] && *s != SurfaceId::DEFAULT));
    assert_eq!(
        scene.surface(boxes[0]).attributes.diffuse,
        DVec3::new(0.8, 0.1, 0.05)
    );
}

#[test]
fn blob_and_planet() {
    let blob = load("blob.ray");
    let scene = &blob.scene;
    assert_eq!(scene.camera.vfov.value, Some(45.0));
    assert_eq!(scene.light_count(), 2);
    let blob_primitive = scene
        .nodes
        .iter()
        .find_map(|n| match &n.kind {
            NodeKind::Primitive(Primitive::Blob {
                threshold,
                elements,
            }) => Some((*threshold, elements.len())),
            _ => None,
        })
        .unwrap();
    assert_eq!(blob_primitive, (0.6, 4));

    let planet = load("planet.ray");
    let scene = &planet.scene;
    assert_eq!(scene.lights[0].intensity, DVec3::new(1.0, 0.9, 0.8));
    let sphere = &scene.nodes[0];
    let texture = &sphere.textures()[0];
    assert_eq!(
        texture.kind,
        TextureKind::Fbm {
            offset: 0.0,
            scale: 1.0,
            h: 0.3,
            lambda: 2.0,
            octaves: 6,
            threshold: -0.2,
            colormap: Some("planet.map".into()),
        }
    );
    assert_eq!(
        texture.transform.as_ref().unwrap().matrix,
        DAffine3::from_scale(DVec3::splat(0.7))
    );
}

#[test]
fn ashtray_instances_its_indentations_four_times() {
    let build = load("ashtray.ray");
    let scene = &build.scene;
    assert_eq!(
        scene.primitive_counts(),
        counts(&[
            ("box", 1),
            ("cylinder", 12),
            ("disc", 24),
            ("plane", 1),
            ("torus", 1)
        ])
    );
    let ashtray = scene
        .nodes
        .iter()
        .rev()
        .find(|n| matches!(n.kind, NodeKind::Instance(_)))
        .unwrap();
    let TextureKind::Image(image) = &ashtray.textures()[0].kind else {
        panic!("an image texture");
    };
    assert_eq!(&*image.file, "/usr/u/utah/img/mandrill.rle");
    assert_eq!(image.mapping.kind, raykit_parser::ast::MappingKind::Planar);
}

#[test]
fn expressions_evaluate_for_editors() {
    use raykit_parser::ast::{ItemKind, ObjectKind};
    let dir = std::path::Path::new(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../../shared/scenes/rayshade4-examples"
    ));
    let path = dir.join("coin.ray");
    let bytes = std::fs::read(&path).unwrap();
    let parse = support::parse("coin.ray", Some(path), bytes).1;
    let built = raykit_scene::build(&parse.file, &Default::default());
    let coin = parse
        .file
        .items
        .iter()
        .find_map(|item| match &item.kind {
            ItemKind::Instance(instance)
                if matches!(instance.object.kind, ObjectKind::Reference { .. }) =>
            {
                Some(instance)
            }
            _ => None,
        })
        .unwrap();
    // `translate (ground) (ground) (height)`: ground is linear(0, 2, 30, -2).
    let raykit_parser::ast::TransformKind::Translate(offset) = &coin.transforms[1].kind else {
        panic!()
    };
    let ground = built.scene.evaluate(&offset.0[0], 0).unwrap();
    assert!(ground.varies);
    // Frame 0 starts at time -1 (starttime -1): linear clamps to 2 before time 0.
    assert_eq!(ground.value, 2.0);
    let later = built.scene.evaluate(&offset.0[0], 16).unwrap();
    assert!(
        (later.value - (2.0 - 4.0 * 15.0 / 30.0)).abs() < 1e-9,
        "{later:?}"
    );
    let lookp = parse
        .file
        .items
        .iter()
        .find_map(|item| match &item.kind {
            ItemKind::Lookp(at) => Some(at),
            _ => None,
        })
        .unwrap();
    let half = built.scene.evaluate(&lookp.0[2], 0).unwrap();
    assert_eq!(
        (half.value, half.varies),
        (3.5, false),
        "(zenith / 2) with zenith 7"
    );
}
