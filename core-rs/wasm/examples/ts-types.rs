//! Rewrites web/src/core/params.generated.ts from the Rust types (`npm run ts-types`).

#[path = "../ts/declarations.rs"]
mod declarations;

fn main() -> std::io::Result<()> {
    std::fs::write(declarations::PATH, declarations::declarations())?;
    println!("wrote {}", declarations::PATH);
    Ok(())
}
