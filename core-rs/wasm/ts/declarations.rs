//! The TypeScript declarations of the data that crosses the boundary as JSON, written from the
//! Rust types by ts-rs. Shared by `examples/ts-types.rs` (which writes the file) and
//! `tests/ts_types.rs` (which fails when the committed file differs).

use billow_core::crest_edit::CrestEdit;
use billow_core::keys::{Ease, Key, Track};
use billow_core::params::{ChoiceValue, FieldChoice, FieldLimit};
use billow_core::{EmitterParams, Params, ProfileKind};
use ts_rs::{Config, TS};

/// Where the web app keeps the generated declarations.
pub const PATH: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/../../web/src/core/params.generated.ts"
);

/// The text of the generated file.
pub fn declarations() -> String {
    let cfg = Config::new();
    let mut out = String::from(
        "// Generated from billow-core's Rust types (ts-rs) by `npm run ts-types`; do not edit.\n\
         // `cargo test -p billow-wasm` fails when this file is out of date.\n",
    );
    for decl in [
        ProfileKind::decl(&cfg),
        EmitterParams::decl(&cfg),
        Ease::decl(&cfg),
        Key::decl(&cfg),
        Track::decl(&cfg),
        CrestEdit::decl(&cfg),
        Params::decl(&cfg),
        FieldLimit::decl(&cfg),
        ChoiceValue::decl(&cfg),
        FieldChoice::decl(&cfg),
    ] {
        out.push_str("\nexport ");
        out.push_str(&decl);
        out.push('\n');
    }
    // ts-rs ends some lines with a space; formatters and diffs read better without.
    out.lines()
        .map(|line| line.trim_end())
        .collect::<Vec<_>>()
        .join("\n")
        + "\n"
}
