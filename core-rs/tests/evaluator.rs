//! The accelerated per-frame evaluator against the brute-force oracle, on every vertex.

#![allow(clippy::field_reassign_with_default)]

mod common;

use billow_core::{paper_displacement, Animation, Params, Template};

fn check_scene(name: &str, mut params: Params, template: &Template, frames: u32) {
    // The oracle is the paper profile and knows nothing of the free-edge rule's valley gain.
    params.profile = billow_core::ProfileKind::Paper;
    params.free_edge_strength = 0.0;
    let mut animation = Animation::new(template.clone(), params).unwrap();
    for frame in 0..frames {
        let peaks = animation.peaks().to_vec();
        for (v, &p) in template.uvs().iter().enumerate() {
            let want = paper_displacement(&peaks, p);
            let got = animation.field()[v];
            assert!(
                (got - want).abs() <= 1e-5,
                "{name}, frame {frame}, vertex {v} at {p}: evaluator {got}, oracle {want}"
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

#[test]
fn smooth_field_is_the_same_with_cells_clipped_near_the_pattern() {
    // The animation clips the smooth profile's cells to the pattern's box grown by twice the
    // widest peak plus three grid spacings; neighbours it loses must change nothing.
    use billow_core::evaluator::Evaluator;
    use billow_core::PowerDiagram;
    let template = Template::default_cape(1500);
    let bounds = template.bounds();
    let mut rng = common::TestRng(0x5eed);
    for round in 0..40 {
        let mut peaks = common::random_peaks(&mut rng, 4 + round * 3);
        // Some far outside the pattern too.
        for p in peaks.iter_mut().step_by(5) {
            p.pos = p.pos * 2.5 - glam::Vec2::splat(0.8);
        }
        let life: Vec<f32> = peaks.iter().map(|_| rng.range(0.0, 1.0) as f32).collect();
        let powers: Vec<f32> = peaks
            .iter()
            .zip(&life)
            .map(|(p, &l)| billow_core::smooth::birth_power(p.weight, l, 0.3))
            .collect();
        let h = billow_core::smooth::grid_spacing(
            &billow_core::Params::default().emitters,
            bounds,
            template.vertex_count(),
        );
        let widest = peaks.iter().map(|p| p.weight).fold(0.0, f32::max);
        let field = |reach: Option<f32>| {
            let mut diagram = PowerDiagram::new();
            diagram.set_reach(reach);
            diagram.build_with_powers(&peaks, &powers, bounds, |_| 1.0);
            let mut evaluator = Evaluator::new(template.uvs(), bounds);
            let mut out = vec![0.0; template.vertex_count()];
            evaluator.evaluate(
                &diagram,
                template.uvs(),
                billow_core::ProfileKind::Smooth,
                &life,
                h,
                &|_| 1.0,
                &mut out,
            );
            out
        };
        assert_eq!(
            field(None),
            field(Some(2.0 * widest + 3.0 * h)),
            "round {round}"
        );
    }
}
