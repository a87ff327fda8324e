//! Steps a bench scene in a loop, for profilers: `frame_loop VERTICES PEAKS FRAMES [--raw]`
//! (`--raw`: smoothing in time off, the bench's "unsmoothed" rows).
#[path = "../benches/common/mod.rs"]
mod common;

use billow_core::{Animation, Template};
use common::{scene, unsmoothed};
use std::time::Instant;

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let raw = args.iter().any(|a| a == "--raw");
    let a: Vec<usize> = args
        .iter()
        .filter(|a| !a.starts_with("--"))
        .map(|s| {
            s.parse()
                .expect("usage: frame_loop VERTICES PEAKS FRAMES [--raw]")
        })
        .collect();
    let (v, p, f) = (a[0], a[1], a[2]);
    let params = if raw { unsmoothed(p) } else { scene(p) };
    let mut anim = Animation::new(Template::default_cape(v), params).unwrap();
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
