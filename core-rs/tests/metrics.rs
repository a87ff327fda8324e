//! The measures behind "no seams, no popping", computed on the default scene and the presets,
//! printed, and asserted against their targets for the default (smooth) profile. The paper
//! profile's figures are printed beside them, and its seam ratio is asserted too: the seams it
//! shows are what the smooth profile exists to remove. `cargo test --release --test metrics --
//! --nocapture` shows the table.

#![allow(clippy::field_reassign_with_default)]

mod common;

use billow_core::body::body_distance;
use billow_core::presets::presets;
use billow_core::{Animation, Params, ProfileKind, Template};
use glam::Vec3;

fn with_profile(params: &Params, profile: ProfileKind) -> Params {
    Params {
        profile,
        ..params.clone()
    }
}

/// The paper's method as written: its profile, no smoothing in time.
fn as_the_paper(params: &Params) -> Params {
    Params {
        profile: ProfileKind::Paper,
        time_smoothing: 0.0,
        ..params.clone()
    }
}

#[test]
fn seam_ratio_between_two_resolutions() {
    // 240 frames at about 2,500 and 10,000 vertices: edges halve.
    let default = Params::default();
    let smooth = common::seam_slope(&default, 2500, 240);
    let smooth_fine = common::seam_slope(&default, 10000, 240);
    let unsmoothed = Params {
        time_smoothing: 0.0,
        ..default.clone()
    };
    let alone = common::seam_slope(&unsmoothed, 2500, 240);
    let alone_fine = common::seam_slope(&unsmoothed, 10000, 240);
    let paper = common::seam_slope(&as_the_paper(&default), 2500, 240);
    let paper_fine = common::seam_slope(&as_the_paper(&default), 10000, 240);
    println!(
        "seam ratio fine/coarse: default {:.3} ({smooth:.3} → {smooth_fine:.3}), smooth profile \
         without smoothing in time {:.3} ({alone:.3} → {alone_fine:.3}), paper {:.3} ({paper:.3} → \
         {paper_fine:.3})",
        smooth_fine / smooth,
        alone_fine / alone,
        paper_fine / paper
    );
    // Target: a continuous field keeps the slope as edges halve (≤ 1.2); a jump doubles it.
    assert!(
        smooth_fine / smooth <= 1.2,
        "smooth profile seam ratio {}",
        smooth_fine / smooth
    );
    assert!(
        alone_fine / alone <= 1.2,
        "smooth profile without smoothing in time: seam ratio {}",
        alone_fine / alone
    );
    // The paper's profile as written has seams (its fans' values do not meet): their slope grows
    // as the edges shrink. An edge that crossed a jump square-on would double it (2.0); the mesh's
    // edges cross the seams at all angles, which brings the measured figure to about 1.6. Above
    // 1.4 is clearly outside the 1.2 a continuous field stays within, so this fails if the paper
    // profile ever stops showing the seams that README describes (or the measure stops seeing them).
    assert!(
        paper_fine / paper > 1.4,
        "paper profile seam ratio {} (it should show seams)",
        paper_fine / paper
    );
}

#[test]
fn pop_ratio_on_the_default_scene_the_presets_and_an_inner_emitter() {
    let mut scenes: Vec<(String, Params)> = presets()
        .into_iter()
        .map(|(n, p)| (n.to_string(), p))
        .collect();
    scenes.push(("inner emitter".into(), common::scene_with_inner_emitter()));
    for (name, params) in scenes {
        let target = 1.5 * common::travel_ratio(&params);
        let pop = |p: &Params| common::pop(p, 2500, 600);
        let (default, unsmoothed) = (
            pop(&params),
            pop(&Params {
                time_smoothing: 0.0,
                ..params.clone()
            }),
        );
        let (smooth, largest) = (default.ratio, default.largest);
        let (profile_only, largest_unsmoothed) = (unsmoothed.ratio, unsmoothed.largest);
        let paper = pop(&as_the_paper(&params)).ratio;
        let paper_smoothed = pop(&with_profile(&params, ProfileKind::Paper)).ratio;
        println!(
            "pop ratio {name:>14}: {smooth:.3} (target ≤ {target:.3}); without smoothing in time \
             {profile_only:.3}; paper {paper:.3}, paper smoothed {paper_smoothed:.3}; \
             largest offset {largest:.4} m ({largest_unsmoothed:.4} m unsmoothed)"
        );
        assert!(
            smooth <= target,
            "{name}: pop ratio {smooth}, target {target}"
        );
        // The smooth profile alone, without smoothing in time, is already far from the paper's
        // pops (a jump between frames makes the ratio about 1).
        assert!(
            profile_only < paper && profile_only <= 0.8,
            "{name}: pop ratio without smoothing {profile_only}, paper {paper}"
        );
    }
}

#[test]
fn loops_repeat_to_the_bit() {
    for (name, params) in presets() {
        let params = Params {
            loop_frames: 150,
            ..params
        };
        let mut a = Animation::new(Template::default_cape(1500), params).unwrap();
        let start = a.positions().to_vec();
        a.seek(150);
        let error = a
            .positions()
            .iter()
            .zip(&start)
            .map(|(x, y)| (x - y).abs())
            .fold(0.0f32, f32::max);
        println!("loop error {name:>14}: {error}");
        assert_eq!(
            a.positions(),
            &start[..],
            "{name}: frame T differs from frame 0"
        );
        a.seek(151);
        let next = a.positions().to_vec();
        a.seek(1);
        assert_eq!(a.positions(), &next[..]);
        // Stepping there gives the same bits as seeking.
        a.seek(0);
        for _ in 0..150 {
            a.step();
        }
        assert_eq!(a.positions(), &start[..], "{name}: stepped frame T");
    }
}

#[test]
fn no_vertex_inside_the_body_on_any_frame_of_any_preset() {
    for (name, params) in presets() {
        let mut a = Animation::new(Template::default_cape(3000), params).unwrap();
        let mut inside = 0;
        let mut closest = f32::MAX;
        for _ in 0..600 {
            for p in a.positions().chunks_exact(3) {
                let d = body_distance(Vec3::from_slice(p));
                closest = closest.min(d);
                if d < 0.0 {
                    inside += 1;
                }
            }
            a.step();
        }
        println!("inside the body {name:>14}: {inside} vertex-frames, closest {closest:.4} m");
        assert_eq!(inside, 0, "{name}");
    }
}
