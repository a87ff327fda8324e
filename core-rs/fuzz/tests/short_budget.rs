//! The fuzz targets on stable Rust at a short fixed budget: each target over a fixed number of
//! seeded pseudo-random byte strings (the same every run), which the targets read with
//! `arbitrary` as libFuzzer's inputs are read. `BILLOW_FUZZ_INPUTS` sets the number per target.
//! The long runs are libFuzzer's (`cargo +nightly fuzz run TARGET`, RELIABILITY.md).

use billow_core::presets::presets;

/// Inputs per target unless `BILLOW_FUZZ_INPUTS` says otherwise: a few seconds each.
const INPUTS: usize = 3000;

fn inputs() -> usize {
    std::env::var("BILLOW_FUZZ_INPUTS")
        .ok()
        .and_then(|n| n.parse().ok())
        .unwrap_or(INPUTS)
}

/// SplitMix64: a fixed generator, so a failure names an input index that reproduces.
struct Bytes(u64);

impl Bytes {
    fn next(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    /// A byte string of 0 to `longest` bytes.
    fn string(&mut self, longest: usize) -> Vec<u8> {
        let len = (self.next() % (longest as u64 + 1)) as usize;
        (0..len).map(|_| self.next() as u8).collect()
    }
}

/// Runs `target` over the seeded inputs; a failing input is written to
/// `target/fuzz-findings/NAME-INDEX` (to replay with `cargo fuzz run NAME FILE`).
fn run(name: &str, target: fn(&[u8]), seed: u64, longest: usize) {
    let mut bytes = Bytes(seed);
    for i in 0..inputs() {
        let input = bytes.string(longest);
        if std::panic::catch_unwind(|| target(&input)).is_err() {
            let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("target/fuzz-findings");
            std::fs::create_dir_all(&dir).unwrap();
            let file = dir.join(format!("{name}-{i}"));
            std::fs::write(&file, &input).unwrap();
            panic!(
                "{name}: input {i} (seed {seed}) failed; written to {}",
                file.display()
            );
        }
    }
}

#[test]
fn animation_ops() {
    run("animation_ops", billow_fuzz::animation_ops, 1, 600);
}

#[test]
fn template_mesh() {
    run("template_mesh", billow_fuzz::template_mesh, 2, 2000);
}

#[test]
fn cape_import() {
    run("cape_import", billow_fuzz::cape_import, 3, 2000);
}

#[test]
fn params_json_bytes() {
    run("params_json", billow_fuzz::params_json, 4, 200);
}

/// Random bytes are rarely JSON: the presets' JSON with one value replaced, a key dropped or the
/// text cut, as a mutating fuzzer's corpus would grow them.
#[test]
fn params_json_mutated_presets() {
    let mut texts: Vec<String> = presets().into_iter().map(|(_, p)| p.to_json()).collect();
    texts.push(keyed_and_edited().to_json());
    let replacements = [
        "0",
        "-1",
        "1e39",
        "-1e39",
        "1e-45",
        "4294967296",
        "0.5",
        "null",
        "true",
        "\"x\"",
        "[]",
        "{}",
        "[0,0]",
        "[1,0]",
        "1e308",
        "NaN",
        "200000",
        "0.25",
        "0.02",
        "0.0005",
    ];
    let mut bytes = Bytes(5);
    for i in 0..inputs() {
        let text = &texts[(bytes.next() % texts.len() as u64) as usize];
        // Every number or literal starts after ':' , ',' or '['.
        let starts: Vec<usize> = text
            .match_indices([':', ',', '['])
            .map(|(at, _)| at + 1)
            .collect();
        let mut mutated = text.clone();
        for _ in 0..1 + bytes.next() % 4 {
            let at = starts[(bytes.next() % starts.len() as u64) as usize].min(mutated.len());
            let end = mutated[at..]
                .find([',', ']', '}'])
                .map_or(mutated.len(), |e| at + e);
            let with = replacements[(bytes.next() % replacements.len() as u64) as usize];
            match bytes.next() % 8 {
                0 => mutated.truncate(at),
                _ if mutated.is_char_boundary(at) && mutated.is_char_boundary(end) => {
                    mutated.replace_range(at..end, with)
                }
                _ => {}
            }
        }
        let outcome = std::panic::catch_unwind(|| billow_fuzz::params_json(mutated.as_bytes()));
        assert!(
            outcome.is_ok(),
            "params_json: mutated input {i} failed: {mutated}"
        );
    }
}

/// The default scene with a track of every arity and ease, and a crest edit.
fn keyed_and_edited() -> billow_core::Params {
    use billow_core::crest_edit::CrestEdit;
    use billow_core::keys::{Ease, Key, Track};
    let key = |frame, value: &[f32], ease| Key {
        frame,
        value: value.to_vec(),
        ease,
    };
    billow_core::Params {
        tracks: vec![
            Track {
                field: "emitters[0].speed".into(),
                keys: vec![
                    key(0, &[0.006], Ease::Smooth),
                    key(60, &[0.01], Ease::Constant),
                ],
            },
            Track {
                field: "emitters[1].height".into(),
                keys: vec![key(10, &[0.02, 0.05], Ease::Linear)],
            },
            Track {
                field: "fill".into(),
                keys: vec![key(0, &[0.0], Ease::Smooth), key(90, &[0.6], Ease::Smooth)],
            },
        ],
        crest_edits: vec![CrestEdit {
            emitter: 0,
            peak: 3,
            frame: 40,
            blend: 10,
            offset: [0.05, 0.0],
            height: 0.02,
            weight: 0.0,
        }],
        ..billow_core::Params::default()
    }
}
