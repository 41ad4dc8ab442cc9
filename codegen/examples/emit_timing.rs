//! Generation time of model files, derive and emit apart: the best of
//! `--runs` runs each (the minimum is the figure least disturbed by other
//! load on the machine), with the emitted size.
//!
//! `cargo run --release -p eomgen --example emit_timing -- --runs 5 models/satellite.toml g1.toml`
//! prints one Markdown row per model file (BENCHMARKS.md, issue 11 "Scaling").

use std::time::{Duration, Instant};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mut args: Vec<String> = std::env::args().skip(1).collect();
    let mut runs = 5;
    if let Some(i) = args.iter().position(|a| a == "--runs") {
        runs = args.get(i + 1).ok_or("--runs needs a number")?.parse()?;
        args.drain(i..i + 2);
    }
    if args.is_empty() {
        return Err("usage: emit_timing [--runs N] MODEL.toml...".into());
    }
    println!("| model | nv | derive ms | emit ms | generation ms | lines |");
    println!("|---|---|---|---|---|---|");
    for path in &args {
        let model = eomgen::model::load_file(std::path::Path::new(path))?;
        let (mut derive, mut emit) = (Duration::MAX, Duration::MAX);
        let mut lines = 0;
        for _ in 0..runs.max(1) {
            let start = Instant::now();
            let derived = eomgen::derive::derive(&model);
            let mid = Instant::now();
            let text = eomgen::emit::rust::emit(&derived, &eomgen::emit::EmitOptions::default())?;
            let end = Instant::now();
            derive = derive.min(mid - start);
            emit = emit.min(end - mid);
            lines = text.lines().count();
        }
        let ms = |d: Duration| d.as_secs_f64() * 1e3;
        println!(
            "| {} | {} | {:.1} | {:.1} | {:.1} | {lines} |",
            model.name,
            model.nv(),
            ms(derive),
            ms(emit),
            ms(derive) + ms(emit)
        );
    }
    Ok(())
}
