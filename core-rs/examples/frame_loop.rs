//! Steps a bench scene in a loop, for profilers: `frame_loop VERTICES PEAKS FRAMES`.
#[path = "../benches/common/mod.rs"]
mod common;

use billow_core::{Animation, Template};
use common::scene;
use std::time::Instant;

fn main() {
    let a: Vec<usize> = std::env::args()
        .skip(1)
        .map(|s| s.parse().unwrap())
        .collect();
    let (v, p, f) = (a[0], a[1], a[2]);
    let mut anim = Animation::new(Template::default_cape(v), scene(p)).unwrap();
    anim.step();
    let t = Instant::now();
    for _ in 0..f {
        anim.step();
    }
    println!(
        "{} vertices {} peaks: {:.3} ms/frame",
        anim.template().vertex_count(),
        anim.peaks().len(),
        t.elapsed().as_secs_f64() * 1e3 / f as f64
    );
}
