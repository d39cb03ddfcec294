//! The camera (the Guide's chapter on it): a position, a direction, an
//! orientation, fields of view, depth of field and stereo.

use raykit_diagnostics::{Diagnostic, Edit, Fix, Severity};
use raykit_span::Span;

use crate::{number, vector, Context};

/// How far (in degrees) a written vfov may be from the square-pixel one
/// before it is reported: a value copied to two decimals is meant square.
const SQUARE_PIXEL_TOLERANCE: f64 = 0.01;

/// How far from the Guide's tenth an eye separation may be, as a factor
/// either way.
const EYESEP_FACTOR: f64 = 3.0;

pub(crate) fn check(cx: &mut Context<'_>) {
    coincident_eye_look(cx);
    up_parallel_to_view(cx);
    fields_of_view(cx);
    depth_of_field(cx);
    eye_separation(cx);
    default_eye(cx);
    screen_too_large(cx);
}

fn screen_too_large(cx: &mut Context<'_>) {
    let screen = &cx.scene.render.screen;
    let Some(span) = screen.set_at else {
        return;
    };
    let [width, height] = screen.value.map(|side| u64::from(side.unsigned_abs()));
    let pixels = width * height;
    let limit = cx.settings.max_pixels;
    if pixels <= limit {
        return;
    }
    cx.report(
        Diagnostic::warning(
            "screen-too-large",
            span,
            format!("`screen {width} {height}` is {pixels} pixels, more than `raykit render` draws ({limit})"),
        )
        .with_note("the limit is `limits.max-pixels` in raykit.toml or `raykit render --max-pixels`; `--size` or `--width` renders smaller"),
    );
}

fn coincident_eye_look(cx: &mut Context<'_>) {
    let camera = &cx.scene.camera;
    if camera.eye.value != camera.look.value {
        return;
    }
    let Some(span) = camera.look.set_at.or(camera.eye.set_at) else {
        return;
    };
    let mut diagnostic = Diagnostic::error(
        "coincident-eye-look",
        span,
        format!(
            "`eyep` and `lookp` are both ({}): the camera looks nowhere",
            vector(camera.eye.value)
        ),
    )
    .with_note("rayshade cannot render a view without a direction");
    if let (Some(eye), Some(look)) = (camera.eye.set_at, camera.look.set_at) {
        if eye != look {
            diagnostic = diagnostic.with_related(eye, "the eye is here");
        }
    }
    cx.report(diagnostic);
}

fn up_parallel_to_view(cx: &mut Context<'_>) {
    let camera = &cx.scene.camera;
    let direction = camera.look.value - camera.eye.value;
    let up = camera.up.value;
    if direction == glam::DVec3::ZERO {
        return; // coincident-eye-look says it
    }
    let parallel = up.cross(direction).length() <= 1e-9 * up.length() * direction.length();
    if !parallel {
        return;
    }
    let Some(span) = camera
        .up
        .set_at
        .or(camera.look.set_at)
        .or(camera.eye.set_at)
    else {
        return;
    };
    let message = if up == glam::DVec3::ZERO {
        "`up` is zero: the image has no orientation".to_owned()
    } else {
        format!(
            "`up` ({}) is parallel to the view from `eyep` to `lookp`: the image has no orientation",
            vector(up)
        )
    };
    cx.report(
        Diagnostic::error("up-parallel-to-view", span, message)
            .with_note("choose an `up` that is not along the line from the eye to the look point"),
    );
}

fn fields_of_view(cx: &mut Context<'_>) {
    let camera = &cx.scene.camera;
    let Some(span) = camera.hfov.set_at.or(camera.vfov.set_at) else {
        return;
    };
    let out_of_range = |angle: f64| !(angle > 0.0 && angle < 180.0);
    for (which, angle) in [
        ("horizontal", Some(camera.hfov.value)),
        ("vertical", camera.vfov.value),
    ] {
        if let Some(angle) = angle.filter(|angle| out_of_range(*angle)) {
            cx.report(Diagnostic::error(
                "fov-out-of-range",
                span,
                format!(
                    "the {which} field of view is {} degrees; it must be above 0 and below 180",
                    number(angle)
                ),
            ));
        }
    }
    non_square_pixels(cx);
}

fn non_square_pixels(cx: &mut Context<'_>) {
    let camera = &cx.scene.camera;
    let (Some(vfov), Some(span)) = (camera.vfov.value, camera.vfov.set_at) else {
        return;
    };
    let hfov = camera.hfov.value;
    if !(hfov > 0.0 && hfov < 180.0 && vfov > 0.0 && vfov < 180.0) {
        return;
    }
    let view = cx.scene.view();
    let square = view.vfov_square_pixels;
    if (vfov - square).abs() <= SQUARE_PIXEL_TOLERANCE {
        return;
    }
    let [x, y] = cx.scene.render.screen.value;
    let mut diagnostic = Diagnostic::warning(
        "non-square-pixels",
        span,
        format!(
            "vfov {} makes pixels non-square on a {x}x{y} screen; square pixels need vfov {:.2}",
            number(vfov),
            square
        ),
    )
    .with_note(
        "left out, vfov is derived from hfov and the screen: hfov·y/x in the rayshade 4.0 program, which raykit draws, square pixels in the Guide",
    );
    if let Some(screen) = cx.scene.render.screen.set_at {
        diagnostic = diagnostic.with_related(screen, "the screen is set here");
    }
    if let Some(vertical) = camera.vfov_written {
        diagnostic = diagnostic.with_fix(Fix {
            title: format!("use vfov {square:.2}"),
            edits: vec![Edit {
                span: vertical,
                replacement: format!("{square:.2}"),
            }],
            // It changes the picture's proportions, which is the point,
            // but the user should choose it.
            safe: false,
        });
    }
    cx.report(diagnostic);
}

fn depth_of_field(cx: &mut Context<'_>) {
    let camera = &cx.scene.camera;
    let render = &cx.scene.render;
    if let Some(span) = camera.aperture.set_at {
        let aperture = camera.aperture.value;
        if aperture < 0.0 {
            cx.report(Diagnostic::error(
                "negative-aperture",
                span,
                format!(
                    "`aperture` is {}; it must be 0 (a pinhole) or more",
                    number(aperture)
                ),
            ));
        } else if aperture > 0.0 && (render.samples.value <= 1 || !render.jitter.value) {
            let why = if render.samples.value <= 1 {
                "one sample per pixel"
            } else {
                "`nojitter`"
            };
            let mut diagnostic = Diagnostic::warning(
                "aperture-without-jitter",
                span,
                format!("depth of field with {why}: the blur will band"),
            )
            .with_note("the Guide advises jittered sampling with an aperture, e.g. `sample 3`");
            if let Some(sample) = render.samples.set_at.or(render.jitter.set_at) {
                diagnostic = diagnostic.with_related(sample, "sampling is set here");
            }
            cx.report(diagnostic);
        }
    }
    if let (Some(distance), Some(span)) =
        (camera.focal_distance.value, camera.focal_distance.set_at)
    {
        if distance <= 0.0 {
            cx.report(Diagnostic::error(
                "non-positive-focaldist",
                span,
                format!("`focaldist` is {}; it must be positive", number(distance)),
            ));
        }
    }
}

fn eye_separation(cx: &mut Context<'_>) {
    let camera = &cx.scene.camera;
    let (Some(separation), Some(span)) =
        (camera.eye_separation.value, camera.eye_separation.set_at)
    else {
        return;
    };
    if separation <= 0.0 {
        cx.report(Diagnostic::error(
            "non-positive-eyesep",
            span,
            format!("`eyesep` is {}; it must be positive", number(separation)),
        ));
        return;
    }
    let suggested = camera.eye_to_look() / 10.0;
    if suggested <= 0.0 {
        return;
    }
    let effect = if separation > suggested * EYESEP_FACTOR {
        "hyperstereo: the scene will look like a small model"
    } else if separation < suggested / EYESEP_FACTOR {
        "almost no depth effect"
    } else {
        return;
    };
    cx.report(
        Diagnostic::new(
            Severity::Hint,
            "eyesep-out-of-proportion",
            span,
            format!(
                "`eyesep` {} gives {effect}; a tenth of the eye-to-look distance is {}",
                number(separation),
                number(suggested)
            ),
        )
        .with_note("the Guide suggests about a tenth of the distance from `eyep` to `lookp`"),
    );
}

fn default_eye(cx: &mut Context<'_>) {
    if cx.scene.camera.eye.is_set() || !cx.has_objects() {
        return;
    }
    let root = cx.root();
    let Some(&first) = cx.scene.first_items.iter().find(|at| at.file == root) else {
        return;
    };
    let eye = cx.scene.defaults().eye;
    let written = format!("eyep {}", vector(eye));
    cx.report(
        Diagnostic::new(
            Severity::Hint,
            "default-eye",
            first,
            format!("the scene leaves `eyep` at its default, ({})", vector(eye)),
        )
        .with_note(
            "the rayshade 4.0 program uses (0, -10, 0), as raykit does; the Guide gives (0, -8, 0)",
        )
        .with_fix(Fix {
            title: format!("write `{written}`"),
            edits: vec![Edit {
                span: Span::new(root, first.start, first.start),
                replacement: format!("{written}\n"),
            }],
            // The eye raykit uses already; written out, rayshade agrees.
            safe: true,
        }),
    );
}
