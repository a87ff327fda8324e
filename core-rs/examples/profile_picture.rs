//! Draws the paper profile and Billow's smooth profile on the same frame of the default scene,
//! side by side over the pattern, as `docs/profiles.png` (or the path given):
//!
//! `cargo run --release -p billow-core --example profile_picture [-- out.png]`
//!
//! Red is outward, blue inward, white zero (±6 cm); grey is outside the pattern. The paper
//! profile's seams are the straight cuts from each peak to its cell's corners. The field is drawn
//! through a template whose vertices are the pixels (so without pinning and without the free-edge
//! rule, which needs the cape's own boundary, and without smoothing in time: the profiles alone);
//! the peaks are the default scene's.

use billow_core::{Animation, Params, ProfileKind, Template};

const W: usize = 520; // one panel
const H: usize = 440;
const GAP: usize = 12;

fn colour(m: f32) -> [u8; 3] {
    let t = (m / 0.06).clamp(-1.0, 1.0);
    let (r, g, b) = if t >= 0.0 {
        (1.0, 1.0 - t, 1.0 - t)
    } else {
        (1.0 + t, 1.0 + t, 1.0)
    };
    [(r * 255.0) as u8, (g * 255.0) as u8, (b * 255.0) as u8]
}

/// A minimal PNG: RGB, one zlib stream of stored (uncompressed) blocks.
fn png(width: usize, height: usize, rgb: &[u8]) -> Vec<u8> {
    fn crc(bytes: &[u8]) -> u32 {
        let mut c = 0xFFFF_FFFFu32;
        for &b in bytes {
            c ^= b as u32;
            for _ in 0..8 {
                c = if c & 1 != 0 {
                    0xEDB8_8320 ^ (c >> 1)
                } else {
                    c >> 1
                };
            }
        }
        !c
    }
    fn chunk(out: &mut Vec<u8>, kind: &[u8], body: &[u8]) {
        out.extend((body.len() as u32).to_be_bytes());
        let mut c = kind.to_vec();
        c.extend_from_slice(body);
        out.extend_from_slice(&c);
        out.extend(crc(&c).to_be_bytes());
    }
    let mut raw = Vec::new();
    for row in rgb.chunks(width * 3) {
        raw.push(0); // filter: none
        raw.extend_from_slice(row);
    }
    let mut z = vec![0x78, 0x01];
    for (k, block) in raw.chunks(65535).enumerate() {
        let last = (k + 1) * 65535 >= raw.len();
        z.push(last as u8);
        z.extend((block.len() as u16).to_le_bytes());
        z.extend((!(block.len() as u16)).to_le_bytes());
        z.extend_from_slice(block);
    }
    let (mut a, mut b) = (1u32, 0u32);
    for &x in &raw {
        a = (a + x as u32) % 65521;
        b = (b + a) % 65521;
    }
    z.extend(((b << 16) | a).to_be_bytes());
    let mut out = b"\x89PNG\r\n\x1a\n".to_vec();
    let mut ihdr = Vec::new();
    ihdr.extend((width as u32).to_be_bytes());
    ihdr.extend((height as u32).to_be_bytes());
    ihdr.extend([8, 2, 0, 0, 0]);
    chunk(&mut out, b"IHDR", &ihdr);
    chunk(&mut out, b"IDAT", &z);
    chunk(&mut out, b"IEND", &[]);
    out
}

fn main() {
    let path = std::env::args()
        .nth(1)
        .unwrap_or_else(|| "docs/profiles.png".into());
    let frame = 60;
    let cape = Template::default_cape(6000);
    let bounds = cape.bounds();
    let outline: Vec<glam::Vec2> = cape.boundary_loops()[0]
        .iter()
        .map(|&v| cape.uvs()[v as usize])
        .collect();
    let inside = |p: glam::Vec2| {
        let mut odd = false;
        for k in 0..outline.len() {
            let (a, b) = (outline[k], outline[(k + 1) % outline.len()]);
            if (a.y > p.y) != (b.y > p.y) && p.x < a.x + (p.y - a.y) / (b.y - a.y) * (b.x - a.x) {
                odd = !odd;
            }
        }
        odd
    };
    // A template whose vertices are the pixels, over the same box as the cape's pattern (so the
    // emitters send the same peaks).
    let mut positions = Vec::new();
    let mut uvs = Vec::new();
    for y in 0..H {
        for x in 0..W {
            let u = bounds.min.x + (x as f32 + 0.5) / W as f32 * (bounds.max.x - bounds.min.x);
            let v = bounds.max.y - (y as f32 + 0.5) / H as f32 * (bounds.max.y - bounds.min.y);
            uvs.extend([u, v]);
            positions.extend([u, v, 0.0]);
        }
    }
    let n = W * H;
    let mut indices = Vec::new();
    for y in 0..H - 1 {
        for x in 0..W - 1 {
            let i = (y * W + x) as u32;
            let w = W as u32;
            indices.extend([i, i + 1, i + w, i + 1, i + 1 + w, i + w]);
        }
    }
    let normals = [0.0f32, 0.0, 1.0].repeat(n);
    let pixels = Template::from_mesh(&positions, &normals, &uvs, &indices, &vec![false; n])
        .expect("a pixel grid is a valid mesh");
    let width = 2 * W + GAP;
    let mut rgb = vec![40u8; width * H * 3];
    for (panel, profile) in [ProfileKind::Paper, ProfileKind::Smooth]
        .into_iter()
        .enumerate()
    {
        let params = Params {
            profile,
            pin_radius: 0.0,
            free_edge_strength: 0.0,
            time_smoothing: 0.0,
            ..Params::default()
        };
        let mut animation = Animation::new(pixels.clone(), params).expect("default params");
        animation.seek(frame);
        for y in 0..H {
            for x in 0..W {
                let k = y * W + x;
                let p = glam::Vec2::new(uvs[2 * k], uvs[2 * k + 1]);
                let c = if inside(p) {
                    colour(animation.field()[k])
                } else {
                    [70, 70, 70]
                };
                let o = (y * width + panel * (W + GAP) + x) * 3;
                rgb[o..o + 3].copy_from_slice(&c);
            }
        }
    }
    std::fs::write(&path, png(width, H, &rgb)).expect("write the picture");
    println!("wrote {path}");
}
