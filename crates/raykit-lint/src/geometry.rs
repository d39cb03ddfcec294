//! Objects rayshade accepts but cannot draw, or draws wrongly: degenerate
//! primitives, flattening transformations, CSG of open surfaces. Each
//! primitive is checked once as written, however often it is drawn.

use glam::{DMat3, DVec3};
use raykit_diagnostics::{Diagnostic, Severity};
use raykit_scene::{AggregateKind, Node, NodeId, NodeKind, Primitive, StepKind, Transform};
use raykit_span::Span;

use crate::{number, Context};

/// Relative size below which a length, an area or a determinant counts as
/// zero: well above rounding, well below anything a scene means.
const DEGENERATE: f64 = 1e-12;

/// From this many nodes the scene is checked in two halves, the second
/// on another thread: the check runs when the scene is built, and the
/// other thread of a large check has nothing left to do.
const NODES_FOR_TWO_THREADS: usize = 50_000;

pub(crate) fn check(cx: &mut Context<'_>) {
    let nodes = &cx.scene.nodes;
    if nodes.len() < NODES_FOR_TWO_THREADS {
        return check_nodes(cx, nodes);
    }
    let (first, second) = nodes.split_at(nodes.len() / 2);
    let mut other = Context {
        findings: Vec::new(),
        ..*cx
    };
    let second_half_checked = std::thread::scope(|scope| {
        let spawned =
            std::thread::Builder::new().spawn_scoped(scope, || check_nodes(&mut other, second));
        check_nodes(cx, first);
        spawned.is_ok()
    });
    if !second_half_checked {
        check_nodes(&mut other, second);
    }
    // In file order: the first half's findings, then the second's.
    cx.findings.append(&mut other.findings);
}

fn check_nodes(cx: &mut Context<'_>, nodes: &[Node]) {
    for node in nodes {
        match &node.kind {
            NodeKind::Primitive(primitive) => self::primitive(cx, primitive, node.span),
            NodeKind::Aggregate(aggregate) => {
                if let AggregateKind::Grid { voxels } = aggregate.kind {
                    if voxels.iter().any(|&count| count < 1) {
                        cx.report(Diagnostic::error(
                            "zero-grid-voxels",
                            node.span,
                            format!(
                                "`grid {} {} {}` needs at least 1 voxel along each axis",
                                voxels[0], voxels[1], voxels[2]
                            ),
                        ));
                    }
                }
                if aggregate.kind.is_csg() {
                    for &child in &aggregate.children {
                        open_csg_operand(cx, node, aggregate.kind, child);
                    }
                }
            }
            NodeKind::Instance(_) => {}
        }
        if let Some(transform) = node.transform() {
            singular_transform(cx, transform);
        }
        for texture in node.textures() {
            if let Some(transform) = &texture.transform {
                singular_transform(cx, transform);
            }
        }
    }
}

fn radius(cx: &mut Context<'_>, span: Span, what: &str, radius: f64) {
    if radius <= 0.0 {
        cx.report(
            Diagnostic::warning(
                "non-positive-radius",
                span,
                format!("{what} is {}; it must be positive", number(radius)),
            )
            .with_note("rayshade drops a degenerate object"),
        );
    }
}

fn zero_vector(cx: &mut Context<'_>, span: Span, what: &str, vector: DVec3) {
    if vector.length_squared() == 0.0 {
        cx.report(
            Diagnostic::warning("zero-length-vector", span, format!("{what} has length 0"))
                .with_note("a zero direction gives no orientation; rayshade drops the object"),
        );
    }
}

fn primitive(cx: &mut Context<'_>, primitive: &Primitive, span: Span) {
    match primitive {
        Primitive::Sphere { radius: r, .. } => radius(cx, span, "the sphere's radius", *r),
        Primitive::Disc(disc) => {
            radius(cx, span, "the disc's radius", disc.radius);
            zero_vector(cx, span, "the disc's normal", disc.normal);
        }
        Primitive::Plane(plane) => zero_vector(cx, span, "the plane's normal", plane.normal),
        Primitive::Cylinder(cylinder) => {
            radius(cx, span, "the cylinder's radius", cylinder.radius);
            zero_vector(
                cx,
                span,
                "the cylinder's axis (base to apex)",
                cylinder.apex - cylinder.base,
            );
        }
        Primitive::Cone(c) => {
            cone(cx, span, c.base_radius, c.apex_radius);
            zero_vector(cx, span, "the cone's axis (base to apex)", c.apex - c.base);
        }
        Primitive::Torus(torus) => {
            let (swept, tube) = (torus.swept_radius, torus.tube_radius);
            radius(cx, span, "the torus's swept radius", swept);
            radius(cx, span, "the torus's tube radius", tube);
            zero_vector(cx, span, "the torus's up vector", torus.up);
            if tube > 0.0 && tube >= swept {
                cx.report(Diagnostic::warning(
                    "torus-tube-too-thick",
                    span,
                    format!(
                        "the tube radius {} is not below the swept radius {}: the torus intersects itself",
                        number(tube),
                        number(swept)
                    ),
                ));
            }
        }
        Primitive::Box(corners) => {
            let (low, high) = (corners.low.to_array(), corners.high.to_array());
            let flat: Vec<&str> = ["x", "y", "z"]
                .into_iter()
                .zip(low.into_iter().zip(high))
                .filter(|(_, (low, high))| low == high)
                .map(|(axis, _)| axis)
                .collect();
            if !flat.is_empty() {
                cx.report(
                    Diagnostic::warning(
                        "flat-box",
                        span,
                        format!("the box has no extent along {}", flat.join(" and ")),
                    )
                    .with_note("rayshade drops it as degenerate"),
                );
            }
        }
        Primitive::Triangle { vertices } => triangle(cx, span, vertices),
        Primitive::PhongTriangle(triangle) => self::triangle(cx, span, &triangle.vertices),
        Primitive::TriangleUv(triangle) => self::triangle(cx, span, &triangle.vertices),
        Primitive::Polygon { vertices } => polygon(cx, span, vertices),
        Primitive::Blob {
            threshold,
            elements,
        } => {
            let problem = if elements.is_empty() {
                Some("the blob has no elements".to_owned())
            } else if *threshold <= 0.0 {
                Some(format!(
                    "the blob's threshold is {}; it must be positive",
                    number(*threshold)
                ))
            } else {
                None
            };
            if let Some(message) = problem {
                cx.report(Diagnostic::warning("degenerate-blob", span, message));
            }
        }
        Primitive::Heightfield { .. } => {}
    }
}

fn cone(cx: &mut Context<'_>, span: Span, base_radius: f64, apex_radius: f64) {
    // One end may come to a point; both cannot, and neither may be negative.
    if base_radius < 0.0 || apex_radius < 0.0 || (base_radius == 0.0 && apex_radius == 0.0) {
        let bad = if base_radius <= 0.0 && !(base_radius == 0.0 && apex_radius > 0.0) {
            base_radius
        } else {
            apex_radius
        };
        radius(cx, span, "the cone's radius", bad.min(0.0));
    } else if base_radius == apex_radius {
        cx.report(Diagnostic::new(
            Severity::Hint,
            "cone-is-cylinder",
            span,
            format!(
                "both radii of this cone are {}: it is a cylinder",
                number(base_radius)
            ),
        ));
    }
}

fn triangle(cx: &mut Context<'_>, span: Span, [a, b, c]: &[DVec3; 3]) {
    let message = if a == b || b == c || a == c {
        "two vertices of this triangle coincide"
    } else if is_collinear(*a, *b, *c) {
        "the vertices of this triangle lie on one line"
    } else {
        return;
    };
    cx.report(
        Diagnostic::warning("degenerate-triangle", span, message)
            .with_note("a triangle without area has no normal; rayshade drops it"),
    );
}

fn is_collinear(a: DVec3, b: DVec3, c: DVec3) -> bool {
    let (ab, ac) = (b - a, c - a);
    let scale = ab.length_squared().max(ac.length_squared());
    ab.cross(ac).length_squared() <= DEGENERATE * scale * scale
}

fn polygon(cx: &mut Context<'_>, span: Span, vertices: &[DVec3]) {
    let message = if vertices.len() < 3 {
        format!(
            "a polygon needs at least 3 vertices; this one has {}",
            vertices.len()
        )
    } else if newell_normal(vertices).length_squared()
        <= DEGENERATE * extent_squared(vertices) * extent_squared(vertices)
    {
        "the vertices of this polygon lie on one line".to_owned()
    } else {
        return;
    };
    cx.report(
        Diagnostic::warning("degenerate-polygon", span, message)
            .with_note("a polygon without area has no plane; rayshade drops it"),
    );
}

/// Twice the polygon's vector area: zero when it has no plane.
fn newell_normal(vertices: &[DVec3]) -> DVec3 {
    vertices
        .iter()
        .zip(vertices.iter().cycle().skip(1))
        .map(|(a, b)| a.cross(*b))
        .sum()
}

fn extent_squared(vertices: &[DVec3]) -> f64 {
    let first = vertices[0];
    vertices
        .iter()
        .map(|v| (*v - first).length_squared())
        .fold(0.0, f64::max)
}

/// Kinds that bound no volume, and rayshade's uncapped tubes.
fn is_open(primitive: &Primitive) -> bool {
    matches!(
        primitive,
        Primitive::Plane(_)
            | Primitive::Disc(_)
            | Primitive::Triangle { .. }
            | Primitive::PhongTriangle(_)
            | Primitive::TriangleUv(_)
            | Primitive::Polygon { .. }
            | Primitive::Heightfield { .. }
            | Primitive::Cylinder(_)
            | Primitive::Cone(_)
    )
}

fn open_csg_operand(cx: &mut Context<'_>, csg: &Node, kind: AggregateKind, operand: NodeId) {
    let scene = cx.scene;
    let node = scene.node(operand);
    let primitive = match &node.kind {
        NodeKind::Primitive(primitive) => primitive,
        NodeKind::Instance(object) => match scene
            .object(*object)
            .root
            .map(|root| &scene.node(root).kind)
        {
            Some(NodeKind::Primitive(primitive)) => primitive,
            _ => return,
        },
        NodeKind::Aggregate(_) => return,
    };
    if !is_open(primitive) {
        return;
    }
    cx.report(
        Diagnostic::warning(
            "open-csg-operand",
            node.span,
            format!(
                "a {} is not a closed solid, so `{}` cannot tell its inside",
                primitive.kind(),
                kind.keyword()
            ),
        )
        .with_related(Span { end: csg.span.start + kind.keyword().len() as u32, ..csg.span }, "in this CSG object")
        .with_note("the Guide says CSG needs closed objects; rayshade's cylinders and cones have no end caps"),
    );
}

fn singular_transform(cx: &mut Context<'_>, transform: &Transform) {
    for step in &transform.steps {
        let message = match &step.kind {
            StepKind::Scale(factors) if factors.iter().any(|f| f.value == 0.0) => {
                "`scale` by 0 flattens the object and cannot be undone"
            }
            StepKind::Matrix(values) => {
                let m = values.map(|v| v.value);
                let matrix =
                    DMat3::from_cols_array(&[m[0], m[1], m[2], m[3], m[4], m[5], m[6], m[7], m[8]]);
                let scale = matrix
                    .to_cols_array()
                    .iter()
                    .map(|v| v.abs())
                    .fold(0.0, f64::max);
                if matrix.determinant().abs() > DEGENERATE * scale * scale * scale {
                    continue;
                }
                "this `transform` matrix is singular (its determinant is 0)"
            }
            _ => continue,
        };
        cx.report(
            Diagnostic::warning("singular-transform", step.span, message).with_note(
                "rayshade inverts every transformation to trace rays in the object's space",
            ),
        );
    }
}
