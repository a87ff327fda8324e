//! Once running, a frame does not allocate (counted by a global allocator in this test binary,
//! per thread: the test harness's own threads allocate as they report other tests).

use billow_core::{Animation, Params, Template};
use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;

struct Counting;

thread_local! {
    /// This thread's allocations so far (a const-initialised cell: reading it allocates nothing).
    static COUNT: Cell<usize> = const { Cell::new(0) };
}

/// This thread's allocations so far.
fn allocations() -> usize {
    COUNT.with(|c| c.get())
}

fn count() {
    // A thread being torn down has no cell any more: its allocations are not a frame's.
    let _ = COUNT.try_with(|c| c.set(c.get() + 1));
}

// SAFETY: forwards to the system allocator, only counting.
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        count();
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        count();
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

/// The tests take turns (each counts on its own thread; one at a time keeps a test's frames from
/// sharing the cores with another's setup).
static ONE_AT_A_TIME: std::sync::Mutex<()> = std::sync::Mutex::new(());

#[test]
fn steps_do_not_allocate_once_running() {
    let _turn = ONE_AT_A_TIME.lock().unwrap_or_else(|e| e.into_inner());
    let mut a = Animation::new(Template::default_cape(2000), Params::default()).unwrap();
    // Warm up: buffers grow to the scene's largest frame.
    for _ in 0..600 {
        a.step();
    }
    let before = allocations();
    for _ in 0..300 {
        a.step();
    }
    let after = allocations();
    assert_eq!(
        after - before,
        0,
        "{} allocations in 300 frames",
        after - before
    );
}

/// The cape on the walking mannequin: the pose, the skinning, the posed push-out and the
/// motion's wind allocate nothing per frame either.
#[test]
fn steps_of_the_walking_cape_do_not_allocate() {
    let _turn = ONE_AT_A_TIME.lock().unwrap_or_else(|e| e.into_inner());
    let params = Params {
        clip: billow_core::skeleton::mannequin::WALK.into(),
        ..Params::default()
    };
    let mut a = Animation::new(Template::default_cape(2000), params).unwrap();
    for _ in 0..600 {
        a.step();
    }
    let before = allocations();
    for _ in 0..300 {
        a.step();
    }
    let after = allocations();
    assert_eq!(
        after - before,
        0,
        "{} allocations in 300 frames",
        after - before
    );
}

/// An imported cape in two UV islands sewn by a seam: its welds and seam blend allocate nothing
/// per frame either.
#[test]
fn steps_on_an_imported_cape_with_a_seam_do_not_allocate() {
    let _turn = ONE_AT_A_TIME.lock().unwrap_or_else(|e| e.into_inner());
    let (cols, rows) = (30, 24);
    let (mut positions, mut uvs, mut indices) = (Vec::new(), Vec::new(), Vec::new());
    for (c0, c1, shift) in [(0, cols / 2, 0.0), (cols / 2, cols, 0.2)] {
        let base = (positions.len() / 3) as u32;
        for j in 0..=rows {
            for i in c0..=c1 {
                let (u, v) = (1.3 * i as f32 / cols as f32, 1.1 * j as f32 / rows as f32);
                positions.extend([0.65 - u, 0.4 + v, -0.2]);
                uvs.extend([u + shift, v]);
            }
        }
        let id = |i: usize, j: usize| base + (j * (c1 - c0 + 1) + i - c0) as u32;
        for j in 0..rows {
            for i in c0..c1 {
                let (a, b, c, d) = (id(i, j), id(i + 1, j), id(i + 1, j + 1), id(i, j + 1));
                indices.extend([a, b, c, a, c, d]);
            }
        }
    }
    let mesh = billow_core::CapeMesh {
        positions: &positions,
        normals: None,
        uvs: &uvs,
        indices: &indices,
    };
    let imported = Template::import(
        &mesh,
        &billow_core::CapeSettings::default(),
        &billow_core::template::NoAvatar,
    )
    .unwrap();
    assert!(imported.report.weld_groups > 0, "the cape has a seam");
    let mut a = Animation::new(imported.template, Params::default()).unwrap();
    for _ in 0..600 {
        a.step();
    }
    let before = allocations();
    for _ in 0..300 {
        a.step();
    }
    let after = allocations();
    assert_eq!(
        after - before,
        0,
        "{} allocations in 300 frames",
        after - before
    );
}

/// A player's per-frame skinning: a pose refilled from a clip, then positions and normals
/// skinned into the caller's buffers, allocates nothing.
#[test]
fn posing_and_skinning_do_not_allocate() {
    use billow_core::skeleton::{
        ChannelInput, Clip, Interpolation, Path, Pose, Skeleton, SkeletonInput, Skin,
    };
    let _turn = ONE_AT_A_TIME.lock().unwrap_or_else(|e| e.into_inner());
    let skeleton = Skeleton::new(&SkeletonInput {
        names: &[],
        parents: &[-1, 0, 1],
        translations: &[0.0, 1.0, 0.0, 0.0, 0.3, 0.0, 0.0, 0.3, 0.0],
        rotations: &[0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0],
        scales: &[1.0; 9],
        inverse_binds: &[],
    })
    .unwrap();
    let (s, c) = (0.3f32.sin(), 0.3f32.cos());
    let swing = [0.0, 0.0, 0.0, 1.0, s, 0.0, 0.0, c, 0.0, 0.0, 0.0, 1.0];
    let clip = Clip::new(
        &skeleton,
        &[ChannelInput {
            joint: 1,
            path: Path::Rotation,
            interpolation: Interpolation::Linear,
            times: &[0.0, 0.5, 1.0],
            values: &swing,
        }],
        true,
    )
    .unwrap();
    let n = 2000;
    let joints: Vec<u32> = (0..n).flat_map(|v| [v % 3, (v + 1) % 3, 0, 0]).collect();
    let weights: Vec<f32> = (0..n).flat_map(|_| [0.7, 0.3, 0.0, 0.0]).collect();
    let skin = Skin::new(&skeleton, &joints, &weights).unwrap();
    let rest: Vec<f32> = (0..3 * n).map(|i| (i as f32 * 0.37).sin()).collect();
    let normals: Vec<f32> = (0..n).flat_map(|_| [0.0, 0.0, 1.0]).collect();
    let (mut positions, mut skinned_normals) =
        (vec![0.0; 3 * n as usize], vec![0.0; 3 * n as usize]);
    let mut pose = Pose::rest(&skeleton);
    let before = allocations();
    for frame in 0..300 {
        pose.set(&skeleton, &clip, frame as f64 / 30.0);
        skin.deform(&pose, &rest, &normals, &mut positions, &mut skinned_normals)
            .unwrap();
    }
    let after = allocations();
    assert_eq!(
        after - before,
        0,
        "{} allocations in 300 frames",
        after - before
    );
    assert!(positions.iter().all(|x| x.is_finite()));
}
