//! The web app's TypeScript parameter types are the Rust types: the committed generated file
//! must be what `npm run ts-types` writes now.

#[path = "../ts/declarations.rs"]
mod declarations;

#[test]
fn the_committed_typescript_types_are_up_to_date() {
    let committed = std::fs::read_to_string(declarations::PATH).unwrap_or_default();
    assert!(
        committed == declarations::declarations(),
        "{} is out of date: run `npm run ts-types` and commit it",
        declarations::PATH
    );
}
