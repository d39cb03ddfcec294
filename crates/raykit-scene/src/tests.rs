//! Building scenes from hand-made syntax trees.

use glam::{DAffine3, DVec3};
use raykit_parser::ast::{AggregateKind as Agg, BinaryOp, ItemKind, SurfaceBase};

use crate::test_ast::*;
use crate::*;

fn build_items(items: Vec<raykit_parser::ast::Item>) -> SceneBuild {
    build(&file(items), &BuildOptions::default())
}

fn codes(build: &SceneBuild) -> Vec<&'static str> {
    build.diagnostics.iter().map(|d| d.code).collect()
}

fn instances(scene: &Scene) -> Vec<(DAffine3, SurfaceId)> {
    let mut found = Vec::new();
    scene.for_each_primitive_instance(|p| found.push((p.world_from_object, p.surface)));
    found
}

#[test]
fn an_empty_file_has_every_default_of_the_guide_when_asked() {
    let options = BuildOptions {
        convention: Convention::Guide,
        ..BuildOptions::default()
    };
    let build = build(&file(vec![]), &options);
    assert!(build.diagnostics.is_empty());
    let scene = &build.scene;
    let camera = &scene.camera;
    assert_eq!(camera.eye.value, DVec3::new(0.0, -8.0, 0.0));
    assert!(!camera.eye.is_set());
    assert_eq!(camera.look.value, DVec3::ZERO);
    assert_eq!(camera.up.value, DVec3::Z);
    assert_eq!(camera.hfov.value, 45.0);
    assert_eq!(camera.aperture.value, 0.0);
    assert_eq!(camera.eye_separation.value, None);
    let view = scene.view();
    assert_eq!(view.focal_distance, 8.0);
    assert!((view.vfov - 45.0).abs() < 1e-12);
    let render = &scene.render;
    assert_eq!(render.screen.value, [512, 512]);
    assert_eq!(render.max_depth.value, 15);
    assert_eq!(render.cutoff.value, DVec3::splat(0.002));
    assert_eq!((render.samples.value, render.jitter.value), (3, true));
    assert_eq!(render.contrast.value, DVec3::new(0.25, 0.2, 0.4));
    assert_eq!(render.background.value, DVec3::ZERO);
    assert!(render.transparent_shadows());
    assert_eq!(scene.atmosphere.index.value, 1.0);
    assert_eq!(scene.ambient_light.value, DVec3::ONE);
    assert_eq!(scene.animation.frames.value, 1);
    assert_eq!(scene.animation.exposure(0), (0.0, 0.0));
    let fallback = scene.fallback_light().unwrap();
    assert_eq!(
        fallback.kind,
        LightKind::Directional {
            direction: DVec3::new(1.0, -1.0, 1.0)
        }
    );
    assert_eq!(scene.surfaces.len(), 1);
    assert_eq!(
        scene.surface(SurfaceId::DEFAULT).attributes.diffuse,
        DVec3::splat(0.6)
    );
    assert!(scene.primitive_counts().is_empty());
}

#[test]
fn the_program_convention_is_the_default_and_has_its_own_defaults() {
    // Every scene was tuned by the pictures the program drew.
    assert_eq!(Convention::default(), Convention::Rayshade4);
    let options = BuildOptions::default();
    let build = build(
        &file(vec![item(ItemKind::Screen {
            x: Box::new(num(640.0)),
            y: Box::new(num(480.0)),
        })]),
        &options,
    );
    let scene = &build.scene;
    assert_eq!(scene.camera.eye.value, DVec3::new(0.0, -10.0, 0.0));
    assert_eq!(scene.render.max_depth.value, 5);
    assert_eq!(scene.render.contrast.value, DVec3::new(0.2, 0.15, 0.3));
    assert_eq!(scene.view().vfov, 33.75);
    assert_eq!(scene.defaults().unset_surface.body, DVec3::ONE);
}

#[test]
fn settings_record_where_they_were_set_and_warn_when_repeated() {
    let first = item(ItemKind::Maxdepth(Box::new(num(3.0))));
    let first_span = first.span;
    let second = item(ItemKind::Maxdepth(Box::new(num(7.9))));
    let second_span = second.span;
    let build = build_items(vec![first, second]);
    assert_eq!(build.scene.render.max_depth.value, 7);
    assert_eq!(build.scene.render.max_depth.set_at, Some(second_span));
    assert_eq!(codes(&build), ["repeated-setting"]);
    assert_eq!(build.diagnostics[0].related[0].span, first_span);
}

#[test]
fn constants_cannot_vary_with_time() {
    let build = build_items(vec![
        define("t", bin(BinaryOp::Mul, var("time"), num(2.0))),
        item(ItemKind::Fov {
            horizontal: Box::new(var("t")),
            vertical: None,
        }),
    ]);
    assert_eq!(codes(&build), ["varies-with-time"]);
    assert_eq!(
        build.diagnostics[0].message,
        "`fov` cannot vary with time; only transforms and `define` may"
    );
}

#[test]
fn undefined_names_suggest_the_closest_of_their_kind() {
    let red = surface_def("red", Some(inline(vec![diffuse(1.0, 0.0, 0.0)])));
    let build = build_items(vec![
        red,
        draw(sphere(Some(named("redd")), 1.0, [0.0; 3]), vec![]),
    ]);
    assert_eq!(codes(&build), ["undefined-name"]);
    let diagnostic = &build.diagnostics[0];
    assert_eq!(diagnostic.message, "no surface named `redd`");
    assert_eq!(diagnostic.fixes[0].edits[0].replacement, "red");
    // The sphere is still drawn, with the default surface.
    assert_eq!(instances(&build.scene)[0].1, SurfaceId::DEFAULT);
}

#[test]
fn names_of_another_kind_are_not_suggested() {
    let build = build_items(vec![
        define("red", num(1.0)),
        draw(reference(None, "redd"), vec![]),
    ]);
    assert_eq!(build.diagnostics[0].message, "no object named `redd`");
    assert!(build.diagnostics[0].fixes.is_empty());
}

#[test]
fn a_name_defined_later_is_used_before_its_definition() {
    let use_item = draw(sphere(Some(named("mud")), 1.0, [0.0; 3]), vec![]);
    let definition = surface_def("mud", Some(inline(vec![diffuse(0.7, 0.3, 0.0)])));
    let build = build_items(vec![use_item, definition]);
    assert_eq!(codes(&build), ["used-before-definition"]);
    assert_eq!(
        build.diagnostics[0].message,
        "surface `mud` is used before it is defined"
    );
    assert_eq!(
        build.diagnostics[0].related[0].message,
        "defined here, later"
    );

    let build = build_items(vec![
        define("a", bin(BinaryOp::Add, var("b"), num(1.0))),
        define("b", num(2.0)),
    ]);
    assert_eq!(codes(&build), ["used-before-definition"]);
}

#[test]
fn duplicate_definitions_warn_and_the_later_one_counts_from_there() {
    let first = surface_def("s", Some(inline(vec![diffuse(1.0, 0.0, 0.0)])));
    let first_name = match &first.kind {
        ItemKind::SurfaceDef(definition) => definition.name.span,
        _ => unreachable!(),
    };
    let build = build_items(vec![
        first,
        draw(sphere(Some(named("s")), 1.0, [0.0; 3]), vec![]),
        surface_def("s", Some(inline(vec![diffuse(0.0, 1.0, 0.0)]))),
        draw(sphere(Some(named("s")), 1.0, [0.0; 3]), vec![]),
    ]);
    assert_eq!(codes(&build), ["duplicate-definition"]);
    assert_eq!(
        build.diagnostics[0].severity,
        raykit_diagnostics::Severity::Warning
    );
    assert_eq!(build.diagnostics[0].related[0].span, first_name);
    let colours: Vec<DVec3> = instances(&build.scene)
        .iter()
        .map(|(_, surface)| build.scene.surface(*surface).attributes.diffuse)
        .collect();
    assert_eq!(colours, [DVec3::X, DVec3::Y]);
    // Each use refers to the definition in force.
    let definitions: Vec<_> = build
        .names
        .references
        .iter()
        .map(|r| r.definition)
        .collect();
    assert_eq!(definitions, [Some(DefinitionId(0)), Some(DefinitionId(1))]);
}

#[test]
fn redefining_a_variable_is_an_error_and_the_new_value_counts() {
    let build = build_items(vec![
        define("r", num(1.0)),
        define("r", num(2.0)),
        draw(
            sphere(None, 1.0, [0.0; 3]),
            vec![translate(var("r"), num(0.0), num(0.0))],
        ),
        define("pi", num(3.0)),
    ]);
    assert_eq!(
        codes(&build),
        ["duplicate-definition", "duplicate-definition"]
    );
    assert!(build.diagnostics.iter().all(|d| d.is_error()));
    assert_eq!(instances(&build.scene)[0].0.translation.x, 2.0);
}

#[test]
fn every_use_is_recorded_and_unused_names_are_found() {
    let build = build_items(vec![
        surface_def("used", Some(inline(vec![diffuse(1.0, 1.0, 1.0)]))),
        surface_def("unused", Some(inline(vec![diffuse(1.0, 1.0, 1.0)]))),
        define("x", num(1.0)),
        draw(
            sphere(Some(named("used")), 1.0, [0.0; 3]),
            vec![translate(var("x"), var("x"), num(0.0))],
        ),
    ]);
    let uses: Vec<_> = build.names.references.iter().map(|r| r.kind).collect();
    assert_eq!(
        uses,
        [NameKind::Surface, NameKind::Variable, NameKind::Variable]
    );
    let unused: Vec<&str> = build.names.unused().map(|(_, d)| &*d.name).collect();
    assert_eq!(unused, ["unused"]);
    let x = build.names.references[1];
    match build.names.at(x.span.file, x.span.start) {
        Some(names::NameAt::Reference(found)) => {
            assert_eq!(found.definition, Some(DefinitionId(2)))
        }
        other => panic!("{other:?}"),
    }
}

#[test]
fn applysurf_binds_following_objects_in_its_block_only() {
    let mirror = surface_def("mirror", Some(inline(vec![diffuse(0.05, 0.05, 0.05)])));
    let inner = aggregate(
        Agg::List,
        vec![
            applysurf(inline(vec![diffuse(0.0, 0.0, 1.0)])),
            draw(sphere(None, 1.0, [0.0; 3]), vec![]),
            draw(
                sphere(
                    Some(surface(SurfaceBase::Cursurf(span()), vec![])),
                    1.0,
                    [0.0; 3],
                ),
                vec![],
            ),
        ],
    );
    let build = build_items(vec![
        draw(sphere(None, 1.0, [0.0; 3]), vec![]),
        mirror,
        applysurf(named("mirror")),
        draw(sphere(None, 1.0, [0.0; 3]), vec![]),
        draw(inner, vec![]),
        draw(sphere(None, 1.0, [0.0; 3]), vec![]),
    ]);
    assert!(build.diagnostics.is_empty(), "{:?}", build.diagnostics);
    let scene = &build.scene;
    let diffuse: Vec<f64> = instances(scene)
        .iter()
        .map(|(_, s)| scene.surface(*s).attributes.diffuse.z)
        .collect();
    // default, mirror, blue (inner applysurf), blue (cursurf), mirror again
    assert_eq!(diffuse, [0.6, 0.05, 1.0, 1.0, 0.05]);
}

#[test]
fn cursurf_without_applysurf_is_the_default_surface_and_modifiers_copy() {
    let cursurf_modified = surface(SurfaceBase::Cursurf(span()), vec![diffuse(1.0, 0.0, 0.0)]);
    let named_modified = surface(
        SurfaceBase::Named(name("base")),
        vec![diffuse(0.0, 1.0, 0.0)],
    );
    let base = surface_def(
        "base",
        Some(inline(vec![
            raykit_parser::ast::SurfaceComponentKind::Ambient(vector(0.1, 0.2, 0.3)),
            diffuse(0.5, 0.5, 0.5),
        ])),
    );
    let build = build_items(vec![
        base,
        draw(sphere(Some(cursurf_modified), 1.0, [0.0; 3]), vec![]),
        draw(sphere(Some(named_modified), 1.0, [0.0; 3]), vec![]),
    ]);
    let scene = &build.scene;
    let surfaces: Vec<&Surface> = instances(scene)
        .iter()
        .map(|(_, s)| scene.surface(*s))
        .collect();
    assert_eq!(
        surfaces[0].origin,
        SurfaceOrigin::Copy {
            of: SurfaceId::DEFAULT
        }
    );
    assert_eq!(surfaces[0].attributes.ambient, DVec3::splat(0.1));
    assert_eq!(surfaces[0].attributes.diffuse, DVec3::X);
    assert_eq!(surfaces[1].attributes.ambient, DVec3::new(0.1, 0.2, 0.3));
    assert_eq!(surfaces[1].attributes.diffuse, DVec3::Y);
    assert!(surfaces[1].written_at(Attribute::Ambient).is_some());
    assert!(surfaces[1].written_at(Attribute::Specular).is_none());
    // The program: what a surface leaves unset is zero but for its body
    // (1 1 1), specpow (15) and extinction (1).
    assert_eq!(surfaces[1].attributes.specular, DVec3::ZERO);
    assert_eq!(surfaces[1].attributes.body, DVec3::ONE);
    assert_eq!(surfaces[1].attributes.specpow, 15.0);
    assert_eq!(surfaces[1].attributes.index, 1.0);
}

#[test]
fn a_named_objects_transforms_apply_before_the_instances() {
    // name thing sphere 1 0 0 0 scale 2 2 2
    // object thing translate 1 0 0 rotate 0 0 1 90
    let build = build_items(vec![
        name_def(
            "thing",
            sphere(None, 1.0, [0.0; 3]),
            vec![scale(2.0, 2.0, 2.0)],
        ),
        draw(
            reference(None, "thing"),
            vec![
                translate(num(1.0), num(0.0), num(0.0)),
                rotate([0.0, 0.0, 1.0], num(90.0)),
            ],
        ),
    ]);
    assert!(build.diagnostics.is_empty(), "{:?}", build.diagnostics);
    let found = instances(&build.scene);
    assert_eq!(found.len(), 1);
    let p = found[0].0.transform_point3(DVec3::X);
    // (1,0,0) scaled to (2,0,0), moved to (3,0,0), turned to (0,3,0).
    assert!((p - DVec3::new(0.0, 3.0, 0.0)).length() < 1e-12, "{p}");
    assert_eq!(build.scene.primitive_counts()["sphere"], 1);
}

#[test]
fn named_objects_count_once_per_instance() {
    let build = build_items(vec![
        name_def(
            "pair",
            aggregate(
                Agg::List,
                vec![
                    draw(sphere(None, 1.0, [0.0; 3]), vec![]),
                    draw(sphere(None, 1.0, [2.0, 0.0, 0.0]), vec![]),
                ],
            ),
            vec![],
        ),
        name_def("unused", sphere(None, 1.0, [0.0; 3]), vec![]),
        draw(reference(None, "pair"), vec![]),
        draw(reference(None, "pair"), vec![]),
        draw(reference(None, "pair"), vec![]),
    ]);
    assert_eq!(build.scene.primitive_counts()["sphere"], 6);
    assert_eq!(build.scene.written_primitive_counts()["sphere"], 3);
    assert_eq!(instances(&build.scene).len(), 6);
}

#[test]
fn an_instance_takes_the_surface_written_on_it_for_primitives_without_one() {
    let build = build_items(vec![
        surface_def("copper", Some(inline(vec![diffuse(0.7, 0.3, 0.2)]))),
        surface_def("gold", Some(inline(vec![diffuse(1.0, 0.8, 0.0)]))),
        name_def(
            "coin",
            aggregate(
                Agg::List,
                vec![
                    draw(sphere(None, 1.0, [0.0; 3]), vec![]),
                    draw(sphere(Some(named("gold")), 1.0, [0.0; 3]), vec![]),
                ],
            ),
            vec![],
        ),
        draw(reference(Some(named("copper")), "coin"), vec![]),
    ]);
    let scene = &build.scene;
    let names: Vec<&str> = instances(scene)
        .iter()
        .map(|(_, s)| scene.surface(*s).name.as_deref().unwrap())
        .collect();
    assert_eq!(names, ["copper", "gold"]);
}

#[test]
fn animated_defines_are_evaluated_at_the_frame_and_kept_for_later() {
    // define spin (linear(0, 0, 30, 1440)); starttime -1 written last.
    let spin = call("linear", vec![num(0.0), num(0.0), num(30.0), num(1440.0)]);
    let items = vec![
        define("spin", spin),
        draw(
            sphere(None, 1.0, [0.0; 3]),
            vec![rotate([1.0, -1.0, 0.0], var("spin"))],
        ),
        item(ItemKind::Starttime(Box::new(neg(num(1.0))))),
    ];
    let ast = file(items);
    let at_frame = |frame| {
        build(
            &ast,
            &BuildOptions {
                frame,
                ..Default::default()
            },
        )
    };
    let frame16 = at_frame(16);
    assert!(frame16.diagnostics.is_empty(), "{:?}", frame16.diagnostics);
    let scene = &frame16.scene;
    assert_eq!(scene.animation.time, 15.0);
    assert_eq!(scene.variables[0].value.value, 720.0);
    assert!(scene.variables[0].value.varies());
    let transform = scene.nodes[0].transform().unwrap();
    assert!(transform.varies());
    assert_eq!(transform.steps[0].values()[3].value, 720.0);
    // Re-evaluated at another moment, as motion blur needs.
    let env = scene.environment(0, -1.0);
    let mut stack = Vec::new();
    assert_eq!(
        transform.steps[0].values()[3].at(&scene.exprs, &env, &mut stack),
        0.0
    );
    let at_start = transform.matrix_at(&scene.exprs, &env, &mut stack);
    assert!(at_start.matrix3.abs_diff_eq(glam::DMat3::IDENTITY, 1e-12));
    assert_eq!(at_frame(0).scene.variables[0].value.value, 0.0);
}

#[test]
fn modulo_by_zero_is_reported() {
    let build = build_items(vec![item(ItemKind::Print(Box::new(bin(
        BinaryOp::Mod,
        num(5.0),
        num(0.5),
    ))))]);
    assert_eq!(codes(&build), ["division-by-zero"]);
    let build = build_items(vec![item(ItemKind::Print(Box::new(bin(
        BinaryOp::Mul,
        var("dtor"),
        num(180.0),
    ))))]);
    assert_eq!(build.scene.prints[0].text, "3.141540");
}

#[test]
fn integers_are_truncated_and_range_checked() {
    let build = build_items(vec![
        item(ItemKind::Screen {
            x: Box::new(num(640.9)),
            y: Box::new(neg(num(480.2))),
        }),
        item(ItemKind::Frames(Box::new(num(1e12)))),
    ]);
    assert_eq!(build.scene.render.screen.value, [640, -480]);
    assert_eq!(codes(&build), ["integer-out-of-range"]);
}

#[test]
fn csg_needs_two_operands() {
    let build = build_items(vec![draw(
        aggregate(
            Agg::Difference,
            vec![draw(sphere(None, 1.0, [0.0; 3]), vec![])],
        ),
        vec![],
    )]);
    assert_eq!(codes(&build), ["csg-operand-count"]);
}

/// A sphere inside `depth` nested lists.
fn nested_sphere(depth: u32) -> raykit_parser::ast::Object {
    let mut object = sphere(None, 1.0, [0.0; 3]);
    for _ in 0..depth {
        object = aggregate(Agg::List, vec![draw(object, vec![])]);
    }
    object
}

/// The messages of `build`'s `nesting-too-deep` findings.
fn too_deep(build: &SceneBuild) -> Vec<&str> {
    build
        .diagnostics
        .iter()
        .filter(|d| d.code == "nesting-too-deep")
        .map(|d| d.message.as_str())
        .collect()
}

/// The nodes on the longest path down from the world, walked without
/// recursion (the scenes here nest thousands deep).
fn nodes_on_the_longest_path(scene: &Scene) -> u32 {
    let mut deepest = 0;
    let mut open = vec![(scene.world, 1)];
    while let Some((id, level)) = open.pop() {
        deepest = deepest.max(level);
        match &scene.node(id).kind {
            NodeKind::Primitive(_) => {}
            NodeKind::Aggregate(aggregate) => {
                open.extend(aggregate.children.iter().map(|&child| (child, level + 1)));
            }
            NodeKind::Instance(object) => {
                open.extend(scene.object(*object).root.map(|root| (root, level + 1)))
            }
        }
    }
    deepest
}

#[test]
fn the_nesting_limit_can_be_lowered() {
    let options = BuildOptions {
        max_nesting: 2,
        ..BuildOptions::default()
    };
    let build = build(&file(vec![draw(nested_sphere(3), vec![])]), &options);
    let found = too_deep(&build);
    assert_eq!(found.len(), 1);
    assert!(found[0].contains("limit (2, `limits.nesting-depth`"));
}

#[test]
fn an_instance_is_as_deep_as_its_named_object_and_one_more() {
    // world > list > instance > list > list > sphere: six nodes.
    let items = || {
        file(vec![
            name_def("deep", nested_sphere(2), vec![]),
            draw(
                aggregate(Agg::List, vec![draw(reference(None, "deep"), vec![])]),
                vec![],
            ),
        ])
    };
    let limit = |max_nesting| BuildOptions {
        max_nesting,
        ..BuildOptions::default()
    };
    let fits = build(&items(), &limit(6));
    assert!(too_deep(&fits).is_empty(), "{:?}", fits.diagnostics);
    assert_eq!(nodes_on_the_longest_path(&fits.scene), 6);
    assert_eq!(fits.scene.node(fits.scene.world).depth, 6);
    assert_eq!(too_deep(&build(&items(), &limit(5))).len(), 1);
}

#[test]
fn nesting_deeper_than_the_limit_is_cut_off() {
    let ast = file(vec![draw(nested_sphere(objects::MAX_NESTING + 5), vec![])]);
    let build = build(&ast, &BuildOptions::default());
    let found = too_deep(&build);
    assert_eq!(found.len(), 1);
    assert!(found[0].contains("10000"));
    assert!(nodes_on_the_longest_path(&build.scene) <= objects::MAX_NESTING);
    // Dropping a tree this deep recurses once per level; it is not what
    // this test is about.
    std::mem::forget(ast);
}

#[test]
fn a_hundred_thousand_triangles_build_compactly() {
    use raykit_parser::ast::{ObjectKind, Primitive as P};
    let triangle = |i: usize| {
        let x = i as f64;
        draw(
            object(ObjectKind::Primitive {
                surface: Some(named("grey")),
                primitive: P::Triangle {
                    vertices: Box::new([
                        vector(x, 0.0, 0.0),
                        vector(x + 1.0, 0.0, 0.0),
                        vector(x, 1.0, 0.0),
                    ]),
                },
            }),
            vec![],
        )
    };
    let mut items = vec![surface_def(
        "grey",
        Some(inline(vec![diffuse(0.5, 0.5, 0.5)])),
    )];
    items.extend((0..100_000).map(triangle));
    let ast = file(items);
    let build = build(&ast, &BuildOptions::default());
    assert!(build.diagnostics.is_empty());
    assert_eq!(build.scene.primitive_counts()["triangle"], 100_000);
    assert_eq!(
        build.scene.surfaces.len(),
        2,
        "the triangles share one surface"
    );
    // A large scene is mostly nodes of one kind: every kind larger than a
    // sphere is boxed, and so are the transformations and textures
    // written after an object, so that a node takes 72 bytes, not 128.
    assert_eq!(std::mem::size_of::<Node>(), 72);
    assert_eq!(std::mem::size_of::<Reference>(), 24);
}
