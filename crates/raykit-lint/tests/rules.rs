//! One test per rule: a minimal scene that triggers it (code, span and
//! message asserted) and one that must not.

use raykit_analysis::{analyze, AnalysisOptions, DiskLoader};
use raykit_diagnostics::{Diagnostic, Severity};
use raykit_lint::{lint, LintSettings, RULES};

/// The analysis of `text` and its findings; the findings of a check that
/// keeps no syntax tree must be the same.
fn findings(text: &str) -> (raykit_analysis::Analysis, Vec<Diagnostic>) {
    let analyze_keeping_syntax = |keep_syntax| {
        let options = AnalysisOptions {
            keep_syntax,
            ..AnalysisOptions::default()
        };
        analyze(
            "t.ray",
            None,
            text.as_bytes().to_vec(),
            &options,
            &DiskLoader,
        )
    };
    let analysis = analyze_keeping_syntax(true);
    let findings = lint(&analysis, &LintSettings::default());
    let streamed = lint(&analyze_keeping_syntax(false), &LintSettings::default());
    assert_eq!(streamed, findings, "read piece by piece: {text:?}");
    (analysis, findings)
}

/// The one finding of `rule` in `bad`: its span's text and message.
fn one(rule: &str, bad: &str) -> (String, String, Severity) {
    let (analysis, findings) = findings(bad);
    let mine: Vec<&Diagnostic> = findings.iter().filter(|d| d.code == rule).collect();
    assert_eq!(mine.len(), 1, "{rule} in {bad:?}: {findings:#?}");
    let d = mine[0];
    (
        analysis.db.text(d.span).to_owned(),
        d.message.clone(),
        d.severity,
    )
}

fn none(rule: &str, good: &str) {
    let (_, findings) = findings(good);
    assert!(
        findings.iter().all(|d| d.code != rule),
        "{rule} in {good:?}: {findings:#?}"
    );
}

/// Asserts the finding and that `good` has none.
fn case(rule: &str, bad: &str, span: &str, message: &str, good: &str) {
    let (found_span, found_message, severity) = one(rule, bad);
    assert_eq!(found_span, span, "{rule}: span");
    assert_eq!(found_message, message, "{rule}: message");
    let registered = raykit_lint::rules::by_name(rule).expect("a registered rule");
    assert!(severity <= registered.severity || rule == "duplicate-definition");
    none(rule, good);
}

const LIT: &str = "light 1 point 0 0 10\n";

#[test]
fn coincident_eye_look() {
    case(
        "coincident-eye-look",
        "eyep 1 2 3\nlookp 1 2 3\n",
        "lookp 1 2 3",
        "`eyep` and `lookp` are both (1 2 3): the camera looks nowhere",
        "eyep 1 2 3\nlookp 0 0 0\n",
    );
}

#[test]
fn up_parallel_to_view() {
    case(
        "up-parallel-to-view",
        "eyep 0 0 10\nlookp 0 0 0\nup 0 0 1\n",
        "up 0 0 1",
        "`up` (0 0 1) is parallel to the view from `eyep` to `lookp`: the image has no orientation",
        "eyep 0 0 10\nlookp 0 0 0\nup 0 1 0\n",
    );
    let (span, message, _) = one("up-parallel-to-view", "up 0 0 0\n");
    assert_eq!(
        (span.as_str(), message.as_str()),
        ("up 0 0 0", "`up` is zero: the image has no orientation")
    );
}

#[test]
fn fov_out_of_range() {
    case(
        "fov-out-of-range",
        "fov 180\n",
        "fov 180",
        "the horizontal field of view is 180 degrees; it must be above 0 and below 180",
        "fov 179\n",
    );
    let (_, message, _) = one("fov-out-of-range", "fov 45 0\n");
    assert_eq!(
        message,
        "the vertical field of view is 0 degrees; it must be above 0 and below 180"
    );
}

#[test]
fn screen_too_large() {
    case(
        "screen-too-large",
        "screen 1000000 1000000\n",
        "screen 1000000 1000000",
        "`screen 1000000 1000000` is 1000000000000 pixels, more than `raykit render` draws (67108864)",
        "screen 8192 8192\n",
    );
}

#[test]
fn non_square_pixels() {
    case(
        "non-square-pixels",
        "screen 640 480\nfov 45 45\n",
        "fov 45 45",
        "vfov 45 makes pixels non-square on a 640x480 screen; square pixels need vfov 34.52",
        "screen 640 480\nfov 45 34.52\n",
    );
    let (analysis, findings) = findings("screen 640 480\nfov 45 45\n");
    let fix = &findings
        .iter()
        .find(|d| d.code == "non-square-pixels")
        .unwrap()
        .fixes[0];
    assert_eq!(analysis.db.text(fix.edits[0].span), "45");
    assert_eq!(fix.edits[0].replacement, "34.52");
    assert!(
        fix.edits[0].span.start > 20,
        "the vertical angle, not the horizontal"
    );
}

#[test]
fn negative_aperture() {
    case(
        "negative-aperture",
        "aperture -1\n",
        "aperture -1",
        "`aperture` is -1; it must be 0 (a pinhole) or more",
        "aperture 0\n",
    );
}

#[test]
fn non_positive_focaldist() {
    case(
        "non-positive-focaldist",
        "focaldist 0\n",
        "focaldist 0",
        "`focaldist` is 0; it must be positive",
        "focaldist 3\n",
    );
}

#[test]
fn aperture_without_jitter() {
    case(
        "aperture-without-jitter",
        "aperture 0.5\nsample 1\n",
        "aperture 0.5",
        "depth of field with one sample per pixel: the blur will band",
        "aperture 0.5\nsample 3\n",
    );
    let (_, message, _) = one(
        "aperture-without-jitter",
        "aperture 0.5\nsample 4 nojitter\n",
    );
    assert_eq!(
        message,
        "depth of field with `nojitter`: the blur will band"
    );
}

#[test]
fn non_positive_eyesep() {
    case(
        "non-positive-eyesep",
        "eyesep -1\n",
        "eyesep -1",
        "`eyesep` is -1; it must be positive",
        "eyesep 0.8\n",
    );
}

#[test]
fn eyesep_out_of_proportion() {
    case(
        "eyesep-out-of-proportion",
        "eyep 0 -10 0\nlookp 0 0 0\neyesep 10\n",
        "eyesep 10",
        "`eyesep` 10 gives hyperstereo: the scene will look like a small model; a tenth of the eye-to-look distance is 1",
        "eyep 0 -10 0\nlookp 0 0 0\neyesep 1.2\n",
    );
    let (_, message, _) = one(
        "eyesep-out-of-proportion",
        "eyep 0 -10 0\nlookp 0 0 0\neyesep 0.1\n",
    );
    assert_eq!(
        message,
        "`eyesep` 0.1 gives almost no depth effect; a tenth of the eye-to-look distance is 1"
    );
}

#[test]
fn default_eye() {
    case(
        "default-eye",
        "/* a scene */\nsphere 1 0 0 0\n",
        "sphere",
        "the scene leaves `eyep` at its default, (0 -10 0)",
        "eyep 0 -10 0\nsphere 1 0 0 0\n",
    );
    none(
        "default-eye",
        "/* nothing drawn */\nsurface s diffuse 1 1 1\n",
    );
}

#[test]
fn eyep_transform_ignored() {
    case(
        "eyep-transform-ignored",
        "eyep 0 -8 0 translate 0 0 1\n",
        "translate 0 0 1",
        "rayshade 4.0 ignores transformations after `eyep`",
        "eyep 0 -8 1\n",
    );
}

#[test]
fn undefined_name_with_fix() {
    case(
        "undefined-name",
        "surface red diffuse 1 0 0\nsphere redd 1 0 0 0\n",
        "redd",
        "no surface named `redd`",
        "surface red diffuse 1 0 0\nsphere red 1 0 0 0\n",
    );
    let (_, findings) = findings("surface red diffuse 1 0 0\nsphere redd 1 0 0 0\n");
    let fix = &findings
        .iter()
        .find(|d| d.code == "undefined-name")
        .unwrap()
        .fixes[0];
    assert_eq!(fix.edits[0].replacement, "red");
    // The surface the fix offers is not also reported unused.
    assert!(
        findings.iter().all(|d| d.code != "unused-surface"),
        "{findings:#?}"
    );
}

#[test]
fn used_before_definition() {
    case(
        "used-before-definition",
        "sphere red 1 0 0 0\nsurface red diffuse 1 0 0\n",
        "red",
        "surface `red` is used before it is defined",
        "surface red diffuse 1 0 0\nsphere red 1 0 0 0\n",
    );
    none(
        "unused-surface",
        "sphere red 1 0 0 0\nsurface red diffuse 1 0 0\n",
    );
}

#[test]
fn duplicate_definition() {
    case(
        "duplicate-definition",
        "surface red diffuse 1 0 0\nsurface red diffuse 0.5 0 0\nsphere red 1 0 0 0\n",
        "red",
        "surface `red` is defined again",
        "surface red diffuse 1 0 0\nsphere red 1 0 0 0\n",
    );
}

#[test]
fn unused_surface_object_variable() {
    case(
        "unused-surface",
        "surface red diffuse 1 0 0\nsphere 1 0 0 0\n",
        "red",
        "surface `red` is never used",
        "surface red diffuse 1 0 0\nsphere red 1 0 0 0\n",
    );
    case(
        "unused-object",
        "name ball sphere 1 0 0 0\nsphere 1 0 0 0\n",
        "ball",
        "object `ball` is never instantiated",
        "name ball sphere 1 0 0 0\nobject ball\n",
    );
    case(
        "unused-variable",
        "define r 2\nsphere 1 0 0 0\n",
        "r",
        "variable `r` is never used",
        "define r 2\nsphere (r) 0 0 0\n",
    );
    // A file that draws nothing is a library for others to include.
    none("unused-surface", "surface red diffuse 1 0 0\n");
}

#[test]
fn hyphen_in_name() {
    case(
        "hyphen-in-name",
        "define a-b 2\nsphere (a-b) 0 0 0\n",
        "a-b",
        "`a-b` is one name, not `a - b`",
        "define a 3\ndefine b 1\nsphere (a - b) 0 0 0\n",
    );
}

#[test]
fn wrong_kind_of_name() {
    let (_, findings) = findings("sphere (sin) 0 0 0\n");
    assert!(
        findings.iter().any(|d| d.code == "wrong-kind-of-name"),
        "{findings:#?}"
    );
    none("wrong-kind-of-name", "sphere (sin(1)) 0 0 0\n");
}

#[test]
fn non_positive_radius() {
    case(
        "non-positive-radius",
        "sphere 0 1 2 3\n",
        "sphere 0 1 2 3",
        "the sphere's radius is 0; it must be positive",
        "sphere 1 1 2 3\n",
    );
    for (scene, message) in [
        (
            "disc -1 0 0 0 0 0 1\n",
            "the disc's radius is -1; it must be positive",
        ),
        (
            "cylinder 0 0 0 0 0 0 1\n",
            "the cylinder's radius is 0; it must be positive",
        ),
        (
            "cone 0 0 0 0 0 0 0 1\n",
            "the cone's radius is 0; it must be positive",
        ),
        (
            "torus 0 0.5 0 0 0 0 0 1\n",
            "the torus's swept radius is 0; it must be positive",
        ),
        (
            "light 1 extended 0 0 0 10\n",
            "the extended light's radius is 0; it must be positive",
        ),
    ] {
        assert_eq!(one("non-positive-radius", scene).1, message, "{scene}");
    }
    none("non-positive-radius", "cone 0 0 0 0 1 0 0 1\n");
}

#[test]
fn degenerate_triangle() {
    case(
        "degenerate-triangle",
        "triangle 0 0 0 1 1 1 2 2 2\n",
        "triangle 0 0 0 1 1 1 2 2 2",
        "the vertices of this triangle lie on one line",
        "triangle 0 0 0 1 0 0 0 1 0\n",
    );
    assert_eq!(
        one("degenerate-triangle", "triangle 0 0 0 0 0 0 0 1 0\n").1,
        "two vertices of this triangle coincide"
    );
}

#[test]
fn degenerate_polygon() {
    case(
        "degenerate-polygon",
        "polygon 0 0 0 1 0 0 2 0 0\n",
        "polygon 0 0 0 1 0 0 2 0 0",
        "the vertices of this polygon lie on one line",
        "polygon 0 0 0 1 0 0 1 1 0\n",
    );
}

#[test]
fn zero_length_vector() {
    case(
        "zero-length-vector",
        "plane 0 0 0 0 0 0\n",
        "plane 0 0 0 0 0 0",
        "the plane's normal has length 0",
        "plane 0 0 0 0 0 1\n",
    );
    assert_eq!(
        one("zero-length-vector", "cylinder 1 0 0 1 0 0 1\n").1,
        "the cylinder's axis (base to apex) has length 0"
    );
}

#[test]
fn flat_box() {
    case(
        "flat-box",
        "box 0 0 0 1 1 0\n",
        "box 0 0 0 1 1 0",
        "the box has no extent along z",
        // High corner first: rayshade sorts them.
        "box 1 1 1 0 0 0\n",
    );
}

#[test]
fn torus_tube_too_thick() {
    case(
        "torus-tube-too-thick",
        "torus 1 1 0 0 0 0 0 1\n",
        "torus 1 1 0 0 0 0 0 1",
        "the tube radius 1 is not below the swept radius 1: the torus intersects itself",
        "torus 2 0.5 0 0 0 0 0 1\n",
    );
}

#[test]
fn degenerate_blob() {
    case(
        "degenerate-blob",
        "blob 0 1 1 0 0 0\n",
        "blob 0 1 1 0 0 0",
        "the blob's threshold is 0; it must be positive",
        "blob 0.5 1 1 0 0 0\n",
    );
}

#[test]
fn zero_grid_voxels() {
    case(
        "zero-grid-voxels",
        "grid 0 4 4 sphere 1 0 0 0 end\n",
        "grid 0 4 4 sphere 1 0 0 0 end",
        "`grid 0 4 4` needs at least 1 voxel along each axis",
        "grid 4 4 4 sphere 1 0 0 0 end\n",
    );
}

#[test]
fn singular_transform() {
    case(
        "singular-transform",
        "sphere 1 0 0 0 scale 1 0 1\n",
        "scale 1 0 1",
        "`scale` by 0 flattens the object and cannot be undone",
        "sphere 1 0 0 0 scale 1 0.01 1\n",
    );
    assert_eq!(
        one(
            "singular-transform",
            "sphere 1 0 0 0 transform 1 0 0 0 1 0 1 1 0\n"
        )
        .1,
        "this `transform` matrix is singular (its determinant is 0)"
    );
}

#[test]
fn empty_aggregate_and_csg_operand_count() {
    case(
        "empty-aggregate",
        "list end\n",
        "list",
        "this `list` contains no objects",
        "list sphere 1 0 0 0 end\n",
    );
    case(
        "csg-operand-count",
        "union sphere 1 0 0 0 end\n",
        "union",
        "`union` combines exactly two objects; this one has 1",
        "union sphere 1 0 0 0 sphere 1 1 0 0 end\n",
    );
}

#[test]
fn open_csg_operand() {
    case(
        "open-csg-operand",
        "difference box -1 -1 -1 1 1 1 plane 0 0 0 0 0 1 end\n",
        "plane 0 0 0 0 0 1",
        "a plane is not a closed solid, so `difference` cannot tell its inside",
        "difference box -1 -1 -1 1 1 1 sphere 1.2 0 0 0 end\n",
    );
}

#[test]
fn cone_is_cylinder() {
    case(
        "cone-is-cylinder",
        "cone 1 0 0 0 1 0 0 2\n",
        "cone 1 0 0 0 1 0 0 2",
        "both radii of this cone are 1: it is a cylinder",
        "cone 1 0 0 0 0.5 0 0 2\n",
    );
}

#[test]
fn no_light() {
    case(
        "no-light",
        "sphere 1 0 0 0\n",
        "sphere 1 0 0 0",
        "this scene has objects but no light source",
        "light 1 point 0 0 10\nsphere 1 0 0 0\n",
    );
    none("no-light", "light 0.2 ambient\n");
}

#[test]
fn negative_intensity() {
    case(
        "negative-intensity",
        "light -1 point 0 0 10\n",
        "light -1 point 0 0 10",
        "this point light's intensity (-1 -1 -1) is negative",
        LIT,
    );
}

#[test]
fn spot_angles_reversed() {
    case(
        "spot-angles-reversed",
        "light 1 spot 0 0 10 0 0 0 1 30 20\n",
        "light 1 spot 0 0 10 0 0 0 1 30 20",
        "the spot light's inner angle 30 is above its outer angle 20",
        "light 1 spot 0 0 10 0 0 0 1 20 30\n",
    );
}

#[test]
fn area_light_samples() {
    case(
        "area-light-samples",
        "light 1 area 0 0 5 1 0 5 0 0 1 5 4\n",
        "light 1 area 0 0 5 1 0 5 0 0 1 5 4",
        "an area light needs at least 1 sample along each edge; this one has 0 by 4",
        "light 1 area 0 0 5 1 0 5 4 0 1 5 4\n",
    );
}

#[test]
fn non_positive_index() {
    case(
        "non-positive-index",
        "surface glass transp 1 index 0\n",
        "index 0",
        "the index of refraction is 0; it must be positive",
        "surface glass transp 1 index 1.5\n",
    );
}

#[test]
fn transp_without_index() {
    case(
        "transp-without-index",
        "surface glass transp 0.9\n",
        "transp 0.9",
        "this surface is transparent but has index of refraction 1: it bends no light",
        "surface glass transp 0.9 index 1.5\n",
    );
}

#[test]
fn negative_color() {
    case(
        "negative-color",
        "surface s diffuse -0.2 0.5 0.5\n",
        "diffuse -0.2 0.5 0.5",
        "the `diffuse` colour (-0.2 0.5 0.5) has a negative component",
        "surface s diffuse 0.2 0.5 0.5\n",
    );
}

#[test]
fn files_not_found() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("terrain.hf"), b"").unwrap();
    let check = |text: &str| {
        let analysis = analyze(
            "t.ray",
            Some(dir.path().join("t.ray")),
            text.as_bytes().to_vec(),
            &AnalysisOptions::default(),
            &DiskLoader,
        );
        let findings = lint(&analysis, &LintSettings::default());
        findings
            .into_iter()
            .filter(|d| d.code == "file-not-found")
            .map(|d| (analysis.db.text(d.span).to_owned(), d.message, d.notes))
            .collect::<Vec<_>>()
    };
    let found = check("heightfield missing.hf\n");
    assert_eq!(found.len(), 1);
    assert_eq!(found[0].0, "heightfield missing.hf");
    assert_eq!(found[0].1, "cannot find the heightfield file `missing.hf`");
    assert_eq!(
        found[0].2,
        vec![format!(
            "looked for {}",
            dir.path().join("missing.hf").display()
        )]
    );
    assert!(check("heightfield terrain.hf\n").is_empty());
}

#[test]
fn include_not_found_is_a_rule() {
    let (_, findings) = findings("#include \"nowhere.ray\"\n");
    assert!(findings.iter().any(|d| d.code == "include-not-found"));
    assert!(raykit_lint::rules::by_name("include-not-found").is_some());
}

#[test]
fn outfile_ignored() {
    case(
        "outfile-ignored",
        "outfile pic.rle\n",
        "outfile pic.rle",
        "`raykit render` ignores `outfile`",
        "screen 10 10\n",
    );
}

#[test]
fn allow_comment_silences_the_next_line_only() {
    let scene = "/* raykit: allow(unused-surface) */\nsurface red diffuse 1 0 0\nsurface blue diffuse 0 0 1\nsphere 1 0 0 0\n";
    let (analysis, findings) = findings(scene);
    let unused: Vec<&str> = findings
        .iter()
        .filter(|d| d.code == "unused-surface")
        .map(|d| analysis.db.text(d.span))
        .collect();
    assert_eq!(unused, ["blue"]);
    // Builder findings go through the same filter.
    let (_, findings) = self::findings("/* raykit: allow(RK201) */\nsphere nosuch 1 0 0 0\n");
    assert!(
        findings.iter().all(|d| d.code != "undefined-name"),
        "{findings:#?}"
    );
}

#[test]
fn configuration_applies_to_every_rule() {
    let config = raykit_config::LintConfig {
        ignore: vec!["no-light".into()],
        severity: [("undefined-name".to_owned(), "warning".to_owned())].into(),
        ..Default::default()
    };
    let settings = LintSettings::from_lint_config(&config).unwrap();
    let analysis = analyze(
        "t.ray",
        None,
        b"sphere nosuch 1 0 0 0\n".to_vec(),
        &AnalysisOptions::default(),
        &DiskLoader,
    );
    let findings = lint(&analysis, &settings);
    assert!(findings.iter().all(|d| d.code != "no-light"));
    let undefined = findings
        .iter()
        .find(|d| d.code == "undefined-name")
        .unwrap();
    assert_eq!(undefined.severity, Severity::Warning);
}

#[test]
fn every_linter_rule_has_a_test_here() {
    let source = include_str!("rules.rs");
    for rule in RULES {
        if rule.found == raykit_lint::Found::Lint {
            assert!(
                source.contains(&format!("\"{}\"", rule.name)),
                "no test for {}",
                rule.name
            );
        }
    }
}

#[test]
fn no_panics_on_odd_values() {
    for scene in [
        "sphere (1/0) 0 0 0\n",
        "polygon 0 0 0 0 0 0 0 0 0\n",
        "screen 0 0\nfov 45 30\n",
        "eyep 0 0 0\nlookp 0 0 0\nup 0 0 0\neyesep 1\n",
        "grid 0 0 0 end\n",
        "box (0/0) 0 0 1 1 1\n",
    ] {
        let _ = findings(scene);
    }
}

#[test]
fn a_large_scene_checked_in_two_halves_reports_in_file_order() {
    // 60,000 objects are checked on two threads (`geometry.rs`): every
    // 10,000th has a negative radius, the last of them in the second half.
    let mut text = String::from("grid 10 10 10\n");
    for i in 0..60_000 {
        let radius = if i % 10_000 == 9_999 { -1 } else { 1 };
        text += &format!("sphere {radius} {i} 0 0\n");
    }
    text += "end\n";
    let (_, found) = findings(&text);
    let reported: Vec<u32> = found
        .iter()
        .filter(|d| d.code == "non-positive-radius")
        .map(|d| d.span.start)
        .collect();
    let written: Vec<u32> = text
        .match_indices("sphere -1 ")
        .map(|(at, _)| at as u32)
        .collect();
    assert_eq!(written.len(), 6);
    assert_eq!(reported, written);
}
