//! Every shared scene rendered as a user gets it (default settings, the
//! reference's size) looks like the picture rayshade 4.0 drew of it, by
//! all three of [`Likeness`]'s measures. The likeness example prints the
//! same figures as a table.

mod shared;

use raykit_render::compare::Likeness;

#[test]
fn every_shared_scene_looks_like_rayshades_picture() {
    let scenes = shared::shared_scenes();
    // 12 examples, 30 raynotes scenes, 2 SPD scenes: a folder that went
    // missing fails here rather than passing on fewer scenes.
    assert_eq!(
        scenes.len(),
        44,
        "{:?}",
        scenes.iter().map(|s| &s.name).collect::<Vec<_>>()
    );
    let mut failures = Vec::new();
    for scene in &scenes {
        let reference = scene.reference_image();
        let ours = scene.render([reference.width(), reference.height()]);
        let likeness = Likeness::of(&(&ours).into(), &(&reference).into());
        println!("{:40} {likeness:?}", scene.name);
        let failed = likeness.failures();
        if !failed.is_empty() {
            failures.push(format!("{}: {}", scene.name, failed.join("; ")));
        }
    }
    assert!(
        failures.is_empty(),
        "unlike rayshade's pictures:\n{}",
        failures.join("\n")
    );
}
