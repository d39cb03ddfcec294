//! Unit tests: primitives against analytic hits, transformations, CSG
//! truth tables, lights, and whole tiny renders.

use glam::{DAffine3, DVec3};
use raykit_analysis::{analyze, AnalysisOptions, DiskLoader};
use raykit_scene::{
    BoxCorners, ConeShape, CylinderShape, DiscShape, PlaneShape, Primitive, Scene, TorusShape,
};

use crate::ray::Ray;
use crate::shapes::Shape;
use crate::world::{CsgOp, World, CLUSTERED_LIST};
use crate::{render, RenderOptions, Resources};

fn shape(primitive: Primitive) -> Shape {
    Shape::from_primitive(&primitive).expect("drawable")
}

fn ray(origin: [f64; 3], direction: [f64; 3]) -> Ray {
    Ray::new(DVec3::from(origin), DVec3::from(direction).normalize())
}

fn assert_hit(shape: &Shape, ray: &Ray, t: f64, normal: [f64; 3]) {
    let hit = shape.hit(ray, 1e-9, f64::INFINITY, true).expect("a hit");
    assert!((hit.t - t).abs() < 1e-9, "t {} not {t}", hit.t);
    assert!(
        (hit.normal - DVec3::from(normal)).length() < 1e-9,
        "normal {} not {normal:?}",
        hit.normal
    );
}

pub(crate) fn scene(text: &str) -> Scene {
    let analysis = analyze(
        "test.ray",
        None,
        text.as_bytes().to_vec(),
        &AnalysisOptions::default(),
        &DiskLoader,
    );
    assert_eq!(analysis.error_count(), 0, "{:?}", analysis.diagnostics());
    analysis.scene.scene
}

fn world(text: &str) -> World {
    let (world, diagnostics) = World::build(&scene(text), &Resources::default());
    assert!(diagnostics.is_empty(), "{diagnostics:?}");
    world
}

#[test]
fn sphere_from_outside_inside_and_grazing() {
    let s = shape(Primitive::Sphere {
        radius: 2.0,
        center: DVec3::ZERO,
    });
    assert_hit(
        &s,
        &ray([0.0, -10.0, 0.0], [0.0, 1.0, 0.0]),
        8.0,
        [0.0, -1.0, 0.0],
    );
    // From the centre: the far side, normal still outward.
    assert_hit(
        &s,
        &ray([0.0, 0.0, 0.0], [0.0, 1.0, 0.0]),
        2.0,
        [0.0, 1.0, 0.0],
    );
    // Just outside the silhouette misses; just inside hits.
    assert!(s
        .hit(
            &ray([2.000001, -10.0, 0.0], [0.0, 1.0, 0.0]),
            0.0,
            f64::INFINITY,
            true
        )
        .is_none());
    assert!(s
        .hit(
            &ray([1.999999, -10.0, 0.0], [0.0, 1.0, 0.0]),
            0.0,
            f64::INFINITY,
            true
        )
        .is_some());
    // Behind the ray: no hit.
    assert!(s
        .hit(
            &ray([0.0, 10.0, 0.0], [0.0, 1.0, 0.0]),
            0.0,
            f64::INFINITY,
            true
        )
        .is_none());
}

#[test]
fn box_faces_and_inside() {
    let b = shape(Primitive::Box(Box::new(BoxCorners {
        low: DVec3::splat(1.0),
        high: DVec3::splat(-1.0),
    })));
    assert_hit(
        &b,
        &ray([-5.0, 0.0, 0.0], [1.0, 0.0, 0.0]),
        4.0,
        [-1.0, 0.0, 0.0],
    );
    assert_hit(
        &b,
        &ray([0.0, 0.0, 5.0], [0.0, 0.0, -1.0]),
        4.0,
        [0.0, 0.0, 1.0],
    );
    assert_hit(
        &b,
        &ray([0.0, 0.0, 0.0], [0.0, 1.0, 0.0]),
        1.0,
        [0.0, 1.0, 0.0],
    );
    assert!(b
        .hit(
            &ray([-5.0, 1.5, 0.0], [1.0, 0.0, 0.0]),
            0.0,
            f64::INFINITY,
            true
        )
        .is_none());
}

#[test]
fn plane_and_disc() {
    let p = shape(Primitive::Plane(Box::new(PlaneShape {
        point: DVec3::new(0.0, 0.0, -1.0),
        normal: DVec3::new(0.0, 0.0, 3.0),
    })));
    assert_hit(
        &p,
        &ray([0.0, 0.0, 4.0], [0.0, 0.0, -1.0]),
        5.0,
        [0.0, 0.0, 1.0],
    );
    // Parallel to the plane: never.
    assert!(p
        .hit(
            &ray([0.0, 0.0, 4.0], [1.0, 0.0, 0.0]),
            0.0,
            f64::INFINITY,
            true
        )
        .is_none());
    let d = shape(Primitive::Disc(Box::new(DiscShape {
        radius: 1.0,
        center: DVec3::ZERO,
        normal: DVec3::Z,
    })));
    assert_hit(
        &d,
        &ray([0.5, 0.0, 2.0], [0.0, 0.0, -1.0]),
        2.0,
        [0.0, 0.0, 1.0],
    );
    assert!(d
        .hit(
            &ray([1.5, 0.0, 2.0], [0.0, 0.0, -1.0]),
            0.0,
            f64::INFINITY,
            true
        )
        .is_none());
}

#[test]
fn shapes_placed_by_an_even_transformation_are_hit_where_their_rays_would_be() {
    let turned = DAffine3::from_translation(DVec3::new(1.0, -2.0, 0.5))
        * DAffine3::from_axis_angle(DVec3::new(1.0, 2.0, 3.0).normalize(), 0.7);
    // Scaled evenly across the z axis, and along it by another amount.
    let across_z = turned * DAffine3::from_scale(DVec3::new(2.0, 2.0, 3.0));
    let evenly = turned * DAffine3::from_scale(DVec3::splat(2.0));
    let cases = [
        (
            Primitive::Sphere {
                radius: 1.0,
                center: DVec3::new(0.2, 0.0, 0.1),
            },
            evenly,
        ),
        (
            Primitive::Disc(Box::new(DiscShape {
                radius: 1.0,
                center: DVec3::new(0.0, 0.0, 0.5),
                normal: DVec3::Z,
            })),
            across_z,
        ),
        (
            Primitive::Cone(Box::new(ConeShape {
                base_radius: 1.0,
                base: DVec3::ZERO,
                apex_radius: 0.4,
                apex: DVec3::new(0.0, 0.0, 1.0),
            })),
            across_z,
        ),
    ];
    for (primitive, matrix) in cases {
        let own = shape(primitive);
        let placed = own.placed(&matrix).expect("kept its kind");
        let normal_to_world = matrix.matrix3.inverse().transpose();
        for i in 0..40 {
            let target = matrix.transform_point3(DVec3::new(
                (i % 7) as f64 * 0.3 - 0.9,
                (i % 5) as f64 * 0.3 - 0.6,
                (i % 3) as f64 * 0.4,
            ));
            let r = ray(
                [9.0, -7.0, 5.0],
                (target - DVec3::new(9.0, -7.0, 5.0)).into(),
            );
            let local = r.transformed(&matrix.inverse());
            let expected = own.hit(&local, 1e-9, f64::INFINITY, false);
            let hit = placed.hit(&r, 1e-9, f64::INFINITY, false);
            assert_eq!(hit.is_some(), expected.is_some(), "{placed:?} ray {i}");
            if let (Some(hit), Some(expected)) = (hit, expected) {
                let normal = (normal_to_world * expected.normal).normalize();
                assert!((hit.t - expected.t).abs() < 1e-9, "ray {i}");
                assert!((hit.normal.normalize() - normal).length() < 1e-9, "ray {i}");
            }
        }
    }
    // Squashed across its axis, a cylinder is no longer one.
    let cylinder = shape(Primitive::Cylinder(Box::new(CylinderShape {
        radius: 1.0,
        base: DVec3::ZERO,
        apex: DVec3::Z,
    })));
    assert!(cylinder
        .placed(&DAffine3::from_scale(DVec3::new(1.0, 2.0, 1.0)))
        .is_none());
}

#[test]
fn cylinder_is_open_and_cone_slopes() {
    let c = shape(Primitive::Cylinder(Box::new(CylinderShape {
        radius: 1.0,
        base: DVec3::ZERO,
        apex: DVec3::new(0.0, 0.0, 2.0),
    })));
    assert_hit(
        &c,
        &ray([-5.0, 0.0, 1.0], [1.0, 0.0, 0.0]),
        4.0,
        [-1.0, 0.0, 0.0],
    );
    assert_hit(
        &c,
        &ray([0.0, 0.0, 1.0], [1.0, 0.0, 0.0]),
        1.0,
        [1.0, 0.0, 0.0],
    );
    // Down the open axis: no caps.
    assert!(c
        .hit(
            &ray([0.0, 0.0, 5.0], [0.0, 0.0, -1.0]),
            0.0,
            f64::INFINITY,
            true
        )
        .is_none());
    // Above the top.
    assert!(c
        .hit(
            &ray([-5.0, 0.0, 2.5], [1.0, 0.0, 0.0]),
            0.0,
            f64::INFINITY,
            true
        )
        .is_none());
    // A cone from radius 1 at z=0 to 0 at z=1: at z=0.5 the radius is 0.5,
    // and the normal leans up at 45 degrees.
    let k = shape(Primitive::Cone(Box::new(ConeShape {
        base_radius: 1.0,
        base: DVec3::ZERO,
        apex_radius: 0.0,
        apex: DVec3::Z,
    })));
    let s = std::f64::consts::FRAC_1_SQRT_2;
    assert_hit(
        &k,
        &ray([-5.0, 0.0, 0.5], [1.0, 0.0, 0.0]),
        4.5,
        [-s, 0.0, s],
    );
}

#[test]
fn torus_ring_and_hole() {
    let t = shape(Primitive::Torus(Box::new(TorusShape {
        swept_radius: 2.0,
        tube_radius: 0.5,
        center: DVec3::ZERO,
        up: DVec3::Z,
    })));
    assert_hit(
        &t,
        &ray([-5.0, 0.0, 0.0], [1.0, 0.0, 0.0]),
        2.5,
        [-1.0, 0.0, 0.0],
    );
    assert_hit(
        &t,
        &ray([2.0, 0.0, 5.0], [0.0, 0.0, -1.0]),
        4.5,
        [0.0, 0.0, 1.0],
    );
    // Through the hole.
    assert!(t
        .hit(
            &ray([0.0, 0.0, 5.0], [0.0, 0.0, -1.0]),
            0.0,
            f64::INFINITY,
            true
        )
        .is_none());
    // From inside the tube.
    assert_hit(
        &t,
        &ray([2.0, 0.0, 0.0], [1.0, 0.0, 0.0]),
        0.5,
        [1.0, 0.0, 0.0],
    );
}

#[test]
fn triangles_polygons_and_phong_normals() {
    let vertices = [DVec3::ZERO, DVec3::X, DVec3::Y];
    let t = shape(Primitive::Triangle {
        vertices: Box::new(vertices),
    });
    assert_hit(
        &t,
        &ray([0.2, 0.2, 1.0], [0.0, 0.0, -1.0]),
        1.0,
        [0.0, 0.0, 1.0],
    );
    assert!(t
        .hit(
            &ray([0.8, 0.8, 1.0], [0.0, 0.0, -1.0]),
            0.0,
            f64::INFINITY,
            true
        )
        .is_none());
    // Edge-on: a grazing ray in the triangle's plane misses.
    assert!(t
        .hit(
            &ray([-1.0, 0.2, 0.0], [1.0, 0.0, 0.0]),
            0.0,
            f64::INFINITY,
            true
        )
        .is_none());
    let phong = shape(Primitive::PhongTriangle(Box::new(
        raykit_scene::objects::PhongTriangle {
            vertices,
            normals: [DVec3::Z, DVec3::new(1.0, 0.0, 1.0), DVec3::Z],
        },
    )));
    let hit = phong
        .hit(
            &ray([0.5, 0.25, 1.0], [0.0, 0.0, -1.0]),
            0.0,
            f64::INFINITY,
            true,
        )
        .unwrap();
    assert!(
        hit.normal.x > 0.0 && hit.normal.z > 0.0,
        "interpolated: {}",
        hit.normal
    );
    // An L-shaped (concave) polygon: its notch is empty.
    let l = shape(Primitive::Polygon {
        vertices: [
            [0.0, 0.0],
            [2.0, 0.0],
            [2.0, 1.0],
            [1.0, 1.0],
            [1.0, 2.0],
            [0.0, 2.0],
        ]
        .map(|[x, y]| DVec3::new(x, y, 0.0))
        .into(),
    });
    assert_hit(
        &l,
        &ray([0.5, 1.5, 3.0], [0.0, 0.0, -1.0]),
        3.0,
        [0.0, 0.0, 1.0],
    );
    assert!(l
        .hit(
            &ray([1.5, 1.5, 3.0], [0.0, 0.0, -1.0]),
            0.0,
            f64::INFINITY,
            true
        )
        .is_none());
}

#[test]
fn blob_of_one_element_is_a_sphere_where_the_field_meets_the_threshold() {
    use raykit_scene::objects::BlobElement;
    let element = BlobElement {
        strength: 1.0,
        radius: 2.0,
        center: DVec3::ZERO,
    };
    // (1 - r^2/4)^2 = 0.25 at r^2 = 2.
    let b = shape(Primitive::Blob {
        threshold: 0.25,
        elements: [element].into(),
    });
    let r = 2f64.sqrt();
    assert_hit(
        &b,
        &ray([0.0, -10.0, 0.0], [0.0, 1.0, 0.0]),
        10.0 - r,
        [0.0, -1.0, 0.0],
    );
    assert_hit(
        &b,
        &ray([0.0, 0.0, 0.0], [1.0, 0.0, 0.0]),
        r,
        [1.0, 0.0, 0.0],
    );
    assert!(b
        .hit(
            &ray([1.5, -10.0, 0.0], [0.0, 1.0, 0.0]),
            0.0,
            f64::INFINITY,
            true
        )
        .is_none());
    // Two elements fuse: between them the field is higher than either's.
    let pair = shape(Primitive::Blob {
        threshold: 0.25,
        elements: [
            BlobElement {
                center: DVec3::new(-1.2, 0.0, 0.0),
                ..element
            },
            BlobElement {
                center: DVec3::new(1.2, 0.0, 0.0),
                ..element
            },
        ]
        .into(),
    });
    assert!(pair
        .hit(
            &ray([0.0, -10.0, 0.0], [0.0, 1.0, 0.0]),
            0.0,
            f64::INFINITY,
            true
        )
        .is_some());
}

#[test]
fn degenerate_primitives_draw_nothing_and_unsupported_ones_say_so() {
    assert_eq!(
        shape(Primitive::Sphere {
            radius: 0.0,
            center: DVec3::ZERO
        }),
        Shape::Nothing
    );
    assert_eq!(
        shape(Primitive::Triangle {
            vertices: Box::new([DVec3::ZERO; 3]),
        }),
        Shape::Nothing
    );
    assert_eq!(
        shape(Primitive::Plane(Box::new(PlaneShape {
            point: DVec3::ZERO,
            normal: DVec3::ZERO
        }))),
        Shape::Nothing
    );
}

#[test]
fn heightfields_are_read_and_hit_per_cell() {
    // A 3 x 3 field rising along x: z = x.
    let mut bytes = 3i32.to_ne_bytes().to_vec();
    for _y in 0..3 {
        for x in [0.0f32, 0.5, 1.0] {
            bytes.extend(x.to_ne_bytes());
        }
    }
    let field = crate::shapes::Heightfield::parse(&bytes).unwrap();
    let s = Shape::Heightfield(std::sync::Arc::new(field));
    let n = std::f64::consts::FRAC_1_SQRT_2;
    assert_hit(
        &s,
        &ray([0.3, 0.6, 5.0], [0.0, 0.0, -1.0]),
        4.7,
        [-n, 0.0, n],
    );
    assert_hit(
        &s,
        &ray([0.9, 0.1, 5.0], [0.0, 0.0, -1.0]),
        4.1,
        [-n, 0.0, n],
    );
    // A grazing ray across the field, above it, then one that dives in.
    assert!(s
        .hit(
            &ray([-1.0, 0.5, 1.01], [1.0, 0.0, 0.0]),
            0.0,
            f64::INFINITY,
            true
        )
        .is_none());
    let hit = s
        .hit(
            &ray([-1.0, 0.5, 0.5], [1.0, 0.0, 0.0]),
            0.0,
            f64::INFINITY,
            true,
        )
        .unwrap();
    assert!((hit.t - 1.5).abs() < 1e-9, "{}", hit.t);
    assert!(crate::shapes::Heightfield::parse(&bytes[..20]).is_err());
    assert!(crate::shapes::Heightfield::parse(b"").is_err());
}

#[test]
fn transformations_move_hits_and_keep_world_distances() {
    let w = world("sphere 1 0 0 0 scale 2 2 2 translate 5 0 0");
    let hit = w
        .hit(
            &ray([5.0, -10.0, 0.0], [0.0, 1.0, 0.0]),
            1e-9,
            f64::INFINITY,
        )
        .unwrap();
    assert!((hit.t - 8.0).abs() < 1e-9, "{}", hit.t);
    assert!((hit.normal - DVec3::NEG_Y).length() < 1e-9);
    // A non-uniform scale: normals by the inverse transpose.
    let w = world("sphere 1 0 0 0 scale 1 2 1 rotate 0 0 1 90");
    let hit = w
        .hit(
            &ray([-10.0, 0.0, 0.0], [1.0, 0.0, 0.0]),
            1e-9,
            f64::INFINITY,
        )
        .unwrap();
    assert!((hit.t - 8.0).abs() < 1e-9, "{}", hit.t);
    // `transform` matrices and named-object instances compose.
    let w = world(
        "name thing sphere 1 0 0 0\nobject thing transform 1 0 0 0 1 0 0 0 1 translate 0 0 3",
    );
    let hit = w
        .hit(
            &ray([0.0, -10.0, 3.0], [0.0, 1.0, 0.0]),
            1e-9,
            f64::INFINITY,
        )
        .unwrap();
    assert!((hit.t - 9.0).abs() < 1e-9);
    let _ = DAffine3::IDENTITY;
}

#[test]
fn csg_truth_tables() {
    for (op, a, b, expected) in [
        (CsgOp::Union, false, false, false),
        (CsgOp::Union, true, false, true),
        (CsgOp::Union, false, true, true),
        (CsgOp::Intersect, true, false, false),
        (CsgOp::Intersect, true, true, true),
        (CsgOp::Difference, true, false, true),
        (CsgOp::Difference, true, true, false),
        (CsgOp::Difference, false, true, false),
    ] {
        assert_eq!(op.combine(a, b), expected, "{op:?} {a} {b}");
    }
    // Two spheres of radius 1 at x = -0.5 and 0.5, along the x axis.
    let along = ray([-5.0, 0.0, 0.0], [1.0, 0.0, 0.0]);
    let first = |text: &str| {
        world(text)
            .hit(&along, 1e-9, f64::INFINITY)
            .map(|h| (h.t, h.normal.x))
    };
    let pair = "sphere 1 -0.5 0 0 sphere 1 0.5 0 0 end";
    let (t, n) = first(&format!("union {pair}")).unwrap();
    assert!((t - 3.5).abs() < 1e-9 && n < 0.0);
    let (t, _) = first(&format!("intersect {pair}")).unwrap();
    assert!((t - 4.5).abs() < 1e-9, "{t}");
    // The difference's first surface is the left sphere; from inside the
    // hollow, the subtracted sphere's surface faces back at the ray.
    let (t, _) = first(&format!("difference {pair}")).unwrap();
    assert!((t - 3.5).abs() < 1e-9);
    let w = world(&format!("difference {pair}"));
    let inside = ray([-0.6, 0.0, 0.0], [1.0, 0.0, 0.0]);
    let hit = w.hit(&inside, 1e-9, f64::INFINITY).unwrap();
    assert!((hit.t - 0.1).abs() < 1e-9 && hit.normal.x > 0.0, "{hit:?}");
    // Disjoint intersection: nothing.
    assert!(first("intersect sphere 1 -3 0 0 sphere 1 3 0 0 end").is_none());
}

#[test]
fn a_large_list_inside_csg_subtracts_as_a_short_one_does() {
    // A box with a row of dimples in its top face, x = -7, -6, ...: a
    // list of lists one member short of a hierarchy of its own, and one
    // member past it.
    let dimpled = |count: usize| {
        let spheres: String = (0..count)
            .map(|i| format!("list sphere 0.3 {} 0 1 end\n", i as f64 - 7.0))
            .collect();
        world(&format!(
            "difference box -8 -1 -1 8 1 1 list {spheres} end end"
        ))
    };
    for count in [CLUSTERED_LIST - 1, CLUSTERED_LIST + 1] {
        let w = dimpled(count);
        for x in [-7.0, -6.5, 0.0, 3.0, 5.0] {
            let down = ray([x, 0.0, 5.0], [0.0, 0.0, -1.0]);
            let t = w.hit(&down, 1e-9, f64::INFINITY).expect("the box").t;
            let dimple = x.fract() == 0.0 && x + 7.0 < count as f64;
            let expected = if dimple { 4.3 } else { 4.0 };
            assert!((t - expected).abs() < 1e-9, "{count} dimples, x = {x}: {t}");
        }
    }
}

/// The colour of the centre pixel of `text` rendered at 5x5, one sample.
fn centre(text: &str) -> [f32; 3] {
    let options = RenderOptions {
        size: Some([5, 5]),
        samples: Some(1),
        ..Default::default()
    };
    let rendered = render(&scene(text), &options, &|_, _| {}).expect("renders");
    rendered.image.pixels[12]
}

#[test]
fn every_light_kind_lights_a_facing_wall() {
    let wall = "eyep 0 -10 0 lookp 0 0 0 fov 10 surface s ambient 0 0 0 diffuse 1 1 1\npolygon s -5 0 -5 5 0 -5 5 0 5 -5 0 5\n";
    for light in [
        "light 1 point 0 -5 0",
        "light 1 directional 0 -1 0",
        "light 1 spot 0 -5 0 0 0 0 1 30 40",
        "light 1 extended 0.5 0 -5 0",
        "light 1 area -1 -5 -1 1 -5 -1 2 -1 -5 1 2",
    ] {
        let lit = centre(&format!("{wall}{light}"));
        assert!(lit[0] > 0.9, "{light}: {lit:?}");
    }
    // A spot aimed away leaves it dark; a light behind the wall too.
    let dark = centre(&format!("{wall}light 1 spot 0 -5 0 0 -10 0 1 10 20"));
    assert!(dark[0] < 0.01, "{dark:?}");
    let behind = centre(&format!("{wall}light 1 point 0 5 0"));
    assert!(behind[0] < 0.01, "{behind:?}");
}

#[test]
fn each_crossing_is_offered_once_until_the_visitor_stops() {
    let balls = world("sphere 1 0 5 0\nsphere 1 5 5 0\nplane 0 0 -1 0 0 1");
    let crossings = |x: f64, t_max: f64, stop_after: usize| {
        let mut ts = Vec::new();
        let all = balls.each_crossing(&ray([x, 0.0, 0.0], [0.0, 1.0, 0.0]), 1e-5, t_max, |hit| {
            ts.push(hit.t);
            ts.len() < stop_after
        });
        ts.sort_by(f64::total_cmp);
        (all, ts)
    };
    let (all, ts) = crossings(0.0, 10.0, usize::MAX);
    assert!(all);
    assert_eq!(ts.len(), 2);
    assert!(
        (ts[0] - 4.0).abs() < 1e-9 && (ts[1] - 6.0).abs() < 1e-9,
        "{ts:?}"
    );
    assert_eq!(crossings(0.0, 5.0, usize::MAX).1.len(), 1);
    assert_eq!(crossings(0.0, 3.0, usize::MAX), (true, Vec::new()));
    assert_eq!(crossings(-5.0, 10.0, usize::MAX), (true, Vec::new()));
    assert!(!crossings(0.0, 10.0, 1).0);
    // A hollow ball: one walk offers its four surfaces in order, each
    // facing out of the shell.
    let shell = world("difference sphere 2 0 20 0 sphere 1 0 20 0 end");
    let mut met = Vec::new();
    let along = ray([0.0, 0.0, 0.0], [0.0, 1.0, 0.0]);
    assert!(shell.each_crossing(&along, 1e-5, f64::INFINITY, |hit| {
        met.push((hit.t, hit.normal.y.signum()));
        true
    }));
    let expected = [(18.0, -1.0), (19.0, 1.0), (21.0, -1.0), (22.0, 1.0)];
    assert_eq!(met.len(), 4, "{met:?}");
    for ((t, side), (t_expected, side_expected)) in met.into_iter().zip(expected) {
        assert!(
            (t - t_expected).abs() < 1e-9 && side == side_expected,
            "{t} {side}"
        );
    }
}

#[test]
fn shadows_darken_and_transparent_objects_lighten_them() {
    let base = "eyep 0 -10 0 lookp 0 0 0 fov 10 surface s ambient 0 0 0 diffuse 1 1 1\npolygon s -5 0 -5 5 0 -5 5 0 5 -5 0 5\nlight 1 point 0 -5 0\n";
    let blocked = centre(&format!(
        "{base}surface o ambient 0 0 0 diffuse 0 0 0\ndisc o 0.5 0 -2 0 0 1 0"
    ));
    assert!(blocked[0] < 0.01, "{blocked:?}");
    let through = centre(&format!(
        "{base}surface g ambient 0 0 0 transp 0.5 body 1 1 1\ndisc g 0.5 0 -2 0 0 1 0"
    ));
    // Half the light gets through to the wall, and half of what the wall
    // sends back gets through to the eye.
    assert!((through[0] - 0.25).abs() < 0.01, "{through:?}");
    let opaque = centre(&format!("shadowtransp\n{base}surface g ambient 0 0 0 transp 0.5 body 1 1 1\ndisc g 0.5 0 -2 0 0 1 0"));
    assert!(opaque[0] < 0.01, "{opaque:?}");
}

#[test]
fn mirrors_reflect_and_background_shows_where_nothing_is() {
    let empty = centre("background 0.2 0.4 0.6");
    assert_eq!(empty, [0.2, 0.4, 0.6]);
    let mirror = centre("eyep 0 -10 0 fov 10 background 0 0 1 surface m ambient 0 0 0 diffuse 0 0 0 specular 1 1 1 specpow 1000 reflect 1\nlight 0 point 0 0 100\npolygon m -5 0 -5 5 0 -5 5 0 5 -5 0 5");
    assert!(mirror[2] > 0.9 && mirror[0] < 0.05, "{mirror:?}");
}

#[test]
fn textures_change_colour_at_fixed_points() {
    let base = "eyep 0 -10 0 fov 1 surface w ambient 1 1 1 diffuse 0 0 0\nsurface k ambient 0 0 0 diffuse 0 0 0\n";
    // The origin falls in the checker cell (-1, -1, -1) (odd: the second
    // surface) or (-2, -1, -1) (even: the object's own).
    let black = centre(&format!(
        "{base}polygon w -5 0 -5 5 0 -5 5 0 5 -5 0 5 texture checker k translate 0.5 0.5 0.5"
    ));
    let white = centre(&format!(
        "{base}polygon w -5 0 -5 5 0 -5 5 0 5 -5 0 5 texture checker k translate 1.5 0.5 0.5"
    ));
    assert!(white[0] > 0.99 && black[0] < 0.01, "{white:?} {black:?}");
}

#[test]
fn missing_files_are_reported_not_dropped_silently() {
    let text = "heightfield hf.dat\nsphere 1 0 0 0 texture mount nowhere.map 0.1 0.5";
    let (_, diagnostics) = World::build(&scene(text), &Resources::default());
    let messages: Vec<&str> = diagnostics.iter().map(|d| d.message.as_str()).collect();
    let said = |what: &str| messages.iter().any(|m| m.contains(what));
    assert!(said("cannot find the heightfield `hf.dat`"), "{messages:?}");
    assert!(
        said("cannot find the colormap `nowhere.map`"),
        "{messages:?}"
    );
}

#[test]
fn cancelled_renders_stop_with_an_error() {
    let options = RenderOptions {
        size: Some([8, 8]),
        ..Default::default()
    };
    options.cancel.cancel();
    assert!(matches!(
        render(&scene("sphere 1 0 0 0"), &options, &|_, _| {}),
        Err(crate::RenderError::Cancelled)
    ));
}

#[test]
fn window_crop_and_pixel_limits_shape_the_image() {
    let options = RenderOptions {
        size: Some([20, 10]),
        samples: Some(1),
        ..Default::default()
    };
    let rendered = render(&scene("crop 0 0.5 0 1"), &options, &|_, _| {}).unwrap();
    assert_eq!((rendered.image.width, rendered.image.height), (10, 10));
    let rendered = render(
        &scene("screen 20 10 window 2 5 0 3"),
        &RenderOptions {
            samples: Some(1),
            ..Default::default()
        },
        &|_, _| {},
    )
    .unwrap();
    assert_eq!((rendered.image.width, rendered.image.height), (4, 4));
    let limited = RenderOptions {
        size: Some([100, 100]),
        max_pixels: 99,
        ..Default::default()
    };
    assert!(render(&scene(""), &limited, &|_, _| {}).is_err());
    // Stereo needs a separation.
    let stereo = RenderOptions {
        size: Some([4, 4]),
        stereo: Some(crate::Stereo::Anaglyph),
        ..Default::default()
    };
    assert!(render(&scene(""), &stereo, &|_, _| {}).is_err());
    assert!(render(&scene("eyesep 0.5"), &stereo, &|_, _| {}).is_ok());
}

#[test]
fn hostile_numbers_do_not_panic() {
    for text in [
        "sphere 1e308 0 0 0",
        "sphere 1 1e308 0 0 scale 0 0 0",
        "box 0 0 0 0 0 0",
        "cone 1 0 0 0 1 0 0 0",
        "torus 1 1e-300 0 0 0 0 0 1",
        "polygon 0 0 0 0 0 0 0 0 0",
        "fov 0 eyep 0 0 0 lookp 0 0 0 sphere 1 0 0 0",
        "maxdepth 100000 surface m reflect 1 specular 1 1 1 sphere 1 0 0 0 sphere 1 0 -3 0",
        "sphere 1 0 0 0 texture cloud 1 0 2 1000000000 0 0 0",
        "sphere 1 0 0 0 texture sky 0 0 0 5 1 1 texture gloss -1e308",
        "sphere 1 0 0 0 texture windy 1e308 1e308 1e308 1e308 99 1e308 1e308 1",
        "sphere 1 0 0 0 texture fbm 0 1 0 0 100 0 texture fbmbump 1e308 1 0 1e308 9",
        "atmosphere mist 1 1 1 0 0 0 0 0 fogdeck 0 0 0 0 0 0 -5 1 1 1 0 0 0 sphere 1 0 0 0",
        "atmosphere mist 1 1 1 1e308 1e308 1e308 1e308 1e-308 sphere 1 0 0 0",
    ] {
        let options = RenderOptions {
            size: Some([6, 6]),
            samples: Some(1),
            ..Default::default()
        };
        let _ = render(&scene(text), &options, &|_, _| {});
    }
}

#[test]
fn csg_nested_too_deep_is_an_error_not_a_stack_overflow() {
    let depth = crate::world::MAX_CSG_NESTING + 5;
    let text = format!(
        "union sphere 1 0 0 0 {} sphere 0.5 0 0 0 {} end",
        "list ".repeat(depth),
        "end ".repeat(depth)
    );
    let (_, diagnostics) = World::build(&scene(&text), &Resources::default());
    assert!(
        diagnostics.iter().any(|d| d.code == "csg-too-deep"),
        "{diagnostics:?}"
    );
}

#[test]
fn moving_objects_are_placed_at_each_moment_of_an_open_shutter() {
    // The sphere moves from x = 0 to x = 4 while the shutter is open.
    let w = world("shutter 1 sphere 0.5 0 0 0 translate (4*time) 0 0");
    let at = |x: f64, moment: usize| {
        let mut r = ray([x, -10.0, 0.0], [0.0, 1.0, 0.0]);
        r.moment = moment;
        w.hit(&r, 1e-9, f64::INFINITY).is_some()
    };
    let last = crate::world::MOTION_SLICES - 1;
    assert!(at(0.1, 0) && !at(0.1, last));
    assert!(!at(3.9, 0) && at(3.9, last));
    // With the shutter closed, only the frame's start counts.
    let still = world("sphere 0.5 0 0 0 translate (4*time) 0 0");
    let mut r = ray([3.9, -10.0, 0.0], [0.0, 1.0, 0.0]);
    r.moment = last;
    assert!(still.hit(&r, 1e-9, f64::INFINITY).is_none());
}

#[test]
fn sphere_uv_turns_from_x_towards_y_and_rises_from_the_lower_pole() {
    use crate::shapes::sphere_uv;
    let close = |a: glam::DVec2, u: f64, v: f64| (a.x - u).abs() < 1e-12 && (a.y - v).abs() < 1e-12;
    assert!(close(sphere_uv(DVec3::X), 0.0, 0.5));
    assert!(close(sphere_uv(DVec3::Y), 0.25, 0.5));
    assert!(close(sphere_uv(-DVec3::X), 0.5, 0.5));
    assert!(close(sphere_uv(-DVec3::Y), 0.75, 0.5));
    assert!(close(sphere_uv(-DVec3::Z), 0.0, 0.0));
    assert!(close(sphere_uv(DVec3::Z), 0.0, 1.0));
}

#[test]
fn cylinders_measure_u_from_rayshades_canonical_frame() {
    use crate::shapes::rayshade_across;
    let close = |a: DVec3, b: DVec3| (a - b).length() < 1e-12;
    let [x, y] = rayshade_across(DVec3::Z);
    assert!(close(x, DVec3::X) && close(y, DVec3::Y));
    // Along x, rayshade turns its canonical z about -y by -90 degrees.
    let [x, y] = rayshade_across(DVec3::X);
    assert!(close(x, -DVec3::Z) && close(y, DVec3::Y), "{x} {y}");
    // Whatever the axis, the two are a right-handed frame around it.
    let axis = DVec3::new(1.0, 2.0, -0.5).normalize();
    let [x, y] = rayshade_across(axis);
    assert!(close(x.cross(y), axis), "{x} {y}");
}

#[test]
fn heightfield_cells_split_along_rayshades_diagonal() {
    // 2 x 2 altitudes, only the corner (1, 1) raised. rayshade splits the
    // cell from (1, 0) to (0, 1), so below that diagonal the field is flat.
    let mut bytes = 2i32.to_ne_bytes().to_vec();
    for h in [0.0f32, 0.0, 0.0, 1.0] {
        bytes.extend(h.to_ne_bytes());
    }
    let field = crate::shapes::Heightfield::parse(&bytes).unwrap();
    let s = Shape::Heightfield(std::sync::Arc::new(field));
    assert_hit(
        &s,
        &ray([0.6, 0.3, 5.0], [0.0, 0.0, -1.0]),
        5.0,
        [0.0, 0.0, 1.0],
    );
    // Above it, the plane through (1, 0, 0), (1, 1, 1) and (0, 1, 0).
    let hit = s
        .hit(
            &ray([0.8, 0.6, 5.0], [0.0, 0.0, -1.0]),
            0.0,
            f64::INFINITY,
            false,
        )
        .unwrap();
    assert!((hit.t - (5.0 - 0.4)).abs() < 1e-9, "{}", hit.t);
}
