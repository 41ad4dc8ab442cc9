//! The emitter writes the statements of the function bodies as text itself
//! (`emit::rust` module docs); `prettyplease` formats the rest. Formatting
//! the whole module again with `syn` + `prettyplease` must not change a
//! line: the text layout is `prettyplease`'s, on every bundled model, with
//! `no_std` calls and with bodies split into helper parts.

use std::path::PathBuf;

use eomgen::emit::EmitOptions;
use eomgen::emit::rust::emit;

/// The lines that are not blank and not `//` comments (what `syn` keeps).
fn code_lines(text: &str) -> Vec<&str> {
    text.lines().filter(|l| !l.trim().is_empty() && !l.trim_start().starts_with("// ")).collect()
}

#[test]
fn emitted_text_is_a_fixed_point_of_prettyplease() {
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../models");
    let mut models: Vec<PathBuf> = std::fs::read_dir(&dir)
        .expect("models/")
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|x| x == "toml") && !p.ends_with("Cargo.toml"))
        .collect();
    models.sort();
    assert!(models.len() >= 5, "bundled models in {}", dir.display());
    let variants = [
        ("default", EmitOptions::default()),
        ("no_std", EmitOptions { no_std: true, ..EmitOptions::default() }),
        ("parts of 7", EmitOptions { max_statements_per_fn: 7, ..EmitOptions::default() }),
    ];
    let mut wrapped = 0;
    for path in &models {
        let model = eomgen::model::load_file(path).unwrap_or_else(|e| panic!("{e}"));
        let d = eomgen::derive::derive(&model);
        for (what, opts) in &variants {
            let text = emit(&d, opts).unwrap_or_else(|e| panic!("{} ({what}): {e}", path.display()));
            let file = syn::parse_file(&text).unwrap_or_else(|e| panic!("{} ({what}): {e}", path.display()));
            let again = prettyplease::unparse(&file);
            let (ours, theirs) = (code_lines(&text), code_lines(&again));
            let first_diff = ours.iter().zip(&theirs).position(|(a, b)| a != b);
            assert!(
                first_diff.is_none() && ours.len() == theirs.len(),
                "{} ({what}): line {:?} differs: {:?} vs {:?}",
                path.display(),
                first_diff,
                first_diff.map(|i| ours[i]),
                first_diff.map(|i| theirs[i])
            );
            wrapped += ours.windows(2).filter(|w| w[0].starts_with("        let ") && !w[0].ends_with(';')).count();
        }
    }
    assert!(wrapped > 100, "only {wrapped} wrapped `let`s: the check would not see the line breaking");
}
