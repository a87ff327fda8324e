//! The paper profile's per-frame field against the brute-force oracle, on every vertex.

#![allow(clippy::field_reassign_with_default)]

mod common;

use billow_core::{paper_displacement, Animation, Params, Template};

fn check_scene(name: &str, mut params: Params, template: &Template, frames: u32) {
    // The oracle is the paper profile and knows nothing of the free-edge rule's valley gain.
    params.profile = billow_core::ProfileKind::Paper;
    params.free_edge_strength = 0.0;
    // Each frame's own field, not its average with its neighbours in time.
    params.time_smoothing = 0.0;
    let mut animation = Animation::new(template.clone(), params).unwrap();
    for frame in 0..frames {
        let peaks = animation.peaks().to_vec();
        for (v, &p) in template.uvs().iter().enumerate() {
            let want = paper_displacement(&peaks, p);
            let got = animation.field()[v];
            assert!(
                (got - want).abs() <= 1e-5,
                "{name}, frame {frame}, vertex {v} at {p}: profile {got}, oracle {want}"
            );
        }
        animation.diagram().sanity_check().unwrap();
        for _ in 0..7 {
            animation.step();
        }
    }
}

#[test]
fn default_scene_agrees_with_the_oracle_on_every_vertex() {
    let template = Template::default_cape(3000);
    check_scene("default", Params::default(), &template, 12);
}

#[test]
fn inner_emitter_agrees_with_the_oracle_on_every_vertex() {
    let template = Template::default_cape(3000);
    check_scene(
        "inner emitter",
        common::scene_with_inner_emitter(),
        &template,
        12,
    );
}

#[test]
fn dense_scene_agrees_with_the_oracle_on_every_vertex() {
    let template = Template::default_cape(3000);
    check_scene("dense", common::dense_scene(), &template, 8);
}

#[test]
fn heavy_weights_hide_peaks_and_still_agree() {
    // Weights larger than the spacing: peaks outside their own cells and hidden peaks.
    let template = Template::default_cape(2000);
    let mut params = Params::default();
    for e in &mut params.emitters {
        e.spacing = 0.2;
        e.weight = [0.05, 0.5];
    }
    check_scene("heavy", params, &template, 10);
}

#[test]
fn free_edge_rule_moves_and_raises_peaks_near_the_hem() {
    let template = Template::default_cape(2000);
    let mut animation = Animation::new(template, Params::default()).unwrap();
    let mut raised = 0;
    for _ in 0..200 {
        animation.step();
        for (p, live) in animation.peaks().iter().zip(animation.live_peaks()) {
            assert!(p.height.abs() >= live.height.abs() && p.weight >= live.weight);
            if p.height.abs() > live.height.abs() {
                raised += 1;
            }
        }
    }
    assert!(raised > 0, "no peak came near a free edge in 200 frames");
}
