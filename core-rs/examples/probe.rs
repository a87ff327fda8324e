use billow_core::{paper_displacement, Animation, Params, Template};
use std::time::Instant;
fn main() {
    let n: usize = std::env::args()
        .nth(1)
        .map(|s| s.parse().unwrap())
        .unwrap_or(6000);
    let t0 = Instant::now();
    let t = Template::default_cape(n);
    println!(
        "template {} verts {} tris in {:?}, loops {:?}, pinned {}",
        t.vertex_count(),
        t.triangle_count(),
        t0.elapsed(),
        t.boundary_loops()
            .iter()
            .map(|l| l.len())
            .collect::<Vec<_>>(),
        t.pinned().iter().filter(|&&p| p).count()
    );
    let mut params = Params::default();
    if std::env::args().nth(2).is_some() {
        params.free_edge_strength = 0.0;
    }
    let mut a = Animation::new(t, params).unwrap();
    let t0 = Instant::now();
    for _ in 0..100 {
        a.step();
    }
    println!(
        "100 frames {:?} per frame {:?}",
        t0.elapsed(),
        t0.elapsed() / 100
    );
    println!("peaks {}", a.peaks().len());
    let max = a.offsets().iter().fold(0f32, |m, &x| m.max(x.abs()));
    println!("max offset {max}");
    let mut worst = 0f32;
    for (v, &p) in a.template().uvs().iter().enumerate() {
        let o = paper_displacement(a.peaks(), p);
        worst = worst.max((o - a.field()[v]).abs());
    }
    println!("worst vs oracle (with free edge gain valleys) {worst}");
    a.diagram().sanity_check().unwrap();
    println!("hash {:016x}", a.frame_hash(120));
}
