//! A seek computed in slices (`begin_seek` / `continue_seek`, what the app's core worker drives so
//! a newer request can supersede it) gives the same bits as one `seek`, however it is sliced; one
//! left unfinished never corrupts what follows.

#![allow(clippy::field_reassign_with_default)]

use billow_core::{Animation, Params, Template};

/// The default scene with smoothing in time, so a seek computes 6r + 1 raw frames.
fn smoothed() -> Params {
    let mut p = Params::default();
    p.time_smoothing = 0.2;
    p
}

fn animation(params: Params) -> Animation {
    Animation::new(Template::default_cape(1500), params).unwrap()
}

#[test]
fn sliced_seek_equals_seek_for_every_slice_size() {
    let mut whole = animation(smoothed());
    whole.seek(57);
    let raw = animation(smoothed()).begin_seek(57);
    // 6r + 1 raw frames: r > 0 with smoothing on.
    assert!(raw > 1, "smoothing in time is on: {raw} raw frames");
    for slice in [1, 2, 5, raw - 1, raw, raw + 3] {
        let mut sliced = animation(smoothed());
        let total = sliced.begin_seek(57);
        assert_eq!(total, raw);
        let mut calls = 1;
        while !sliced.continue_seek(slice) {
            calls += 1;
        }
        assert_eq!(calls, raw.div_ceil(slice), "slice {slice}");
        assert_eq!(sliced.frame(), 57);
        assert_eq!(sliced.positions(), whole.positions(), "slice {slice}");
        assert_eq!(sliced.normals(), whole.normals(), "slice {slice}");
        assert_eq!(sliced.peaks(), whole.peaks(), "slice {slice}");
    }
}

#[test]
fn the_frame_shown_stays_until_a_sliced_seek_is_done() {
    let mut a = animation(smoothed());
    a.seek(10);
    let before = a.positions().to_vec();
    a.begin_seek(90);
    assert!(!a.continue_seek(1));
    assert_eq!(a.frame(), 10);
    assert_eq!(a.positions(), &before[..]);
}

#[test]
fn an_unfinished_sliced_seek_leaves_steps_and_seeks_exact() {
    let mut reference = animation(smoothed());
    reference.seek(11);
    let mut a = animation(smoothed());
    a.seek(10);
    a.begin_seek(200);
    assert!(!a.continue_seek(3));
    // Dropped: the next step starts from frame 10 again.
    a.step();
    assert_eq!(a.frame(), 11);
    assert_eq!(a.positions(), reference.positions());
    a.begin_seek(300);
    assert!(!a.continue_seek(2));
    a.seek(11);
    assert_eq!(a.positions(), reference.positions());
}

#[test]
fn sliced_set_params_equals_set_params() {
    let mut whole = animation(smoothed());
    whole.seek(33);
    let mut sliced = whole.clone();
    let mut next = smoothed();
    next.seed = 9;
    next.pin_radius = 0.25;
    whole.set_params(next.clone()).unwrap();
    let raw = sliced.begin_set_params(next).unwrap();
    assert!(raw > 1);
    while !sliced.continue_seek(4) {}
    assert_eq!(sliced.frame(), 33);
    assert_eq!(sliced.positions(), whole.positions());
    assert_eq!(sliced.deformability(), whole.deformability());
}

#[test]
fn without_smoothing_a_sliced_seek_is_one_raw_frame() {
    let mut p = Params::default();
    p.time_smoothing = 0.0;
    let mut whole = animation(p.clone());
    whole.seek(21);
    let mut sliced = animation(p);
    assert_eq!(sliced.begin_seek(21), 1);
    assert!(sliced.continue_seek(1));
    assert_eq!(sliced.positions(), whole.positions());
}
