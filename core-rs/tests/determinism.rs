//! docs/model.md §7: the same parameters give bit-identical frames. The golden hash of the default
//! scene's first 120 frames is shared with the WebAssembly test (web/test), so native and wasm
//! agree.
//!
//! Regenerate only on purpose: `BILLOW_BLESS=1 cargo test -p billow-core --test determinism`.

#![allow(clippy::field_reassign_with_default)]

use billow_core::{Animation, Params, Template};

const GOLDEN: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/golden/default_120.hash");

fn default_hash() -> String {
    let params = Params::default();
    let template = Template::default_cape(params.resolution as usize);
    let mut a = Animation::new(template, params).unwrap();
    format!("{:016x}", a.frame_hash(120))
}

#[test]
fn golden_hash_of_the_default_scene() {
    let hash = default_hash();
    if std::env::var_os("BILLOW_BLESS").is_some() {
        std::fs::write(GOLDEN, format!("{hash}\n")).unwrap();
    }
    let golden = std::fs::read_to_string(GOLDEN).expect("golden file; bless it once");
    assert_eq!(hash, golden.trim(), "the default scene's frames changed");
}

#[test]
fn same_params_same_frames_and_seek_equals_step() {
    let t = Template::default_cape(1500);
    let mut a = Animation::new(t.clone(), Params::default()).unwrap();
    let mut b = Animation::new(t, Params::default()).unwrap();
    for _ in 0..40 {
        a.step();
    }
    b.seek(40);
    assert_eq!(a.positions(), b.positions());
    assert_eq!(a.normals(), b.normals());
    // Back and forth again.
    b.seek(3);
    b.seek(40);
    assert_eq!(a.positions(), b.positions());
}

#[test]
fn a_different_seed_gives_a_different_animation() {
    let t = Template::default_cape(1500);
    let mut a = Animation::new(t.clone(), Params::default()).unwrap();
    let other = Params {
        seed: 2,
        ..Params::default()
    };
    let mut b = Animation::new(t, other).unwrap();
    assert_ne!(a.frame_hash(10), b.frame_hash(10));
}

#[test]
fn frame_zero_is_already_in_motion() {
    let t = Template::default_cape(1500);
    let a = Animation::new(t, Params::default()).unwrap();
    let moving = a.offsets().iter().filter(|o| o.abs() > 0.005).count();
    assert!(
        moving > a.offsets().len() / 4,
        "only {moving} vertices move at frame 0"
    );
}
