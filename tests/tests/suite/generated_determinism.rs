//! The generator is deterministic: the same model gives the same bytes,
//! from separate derivations and through the build-script `Builder`.
//! (That the text parses with `syn` is checked by `eomgen::emit::rust::emit`
//! itself and by `codegen/tests/suite/emit_rust.rs`.)

use crate::common;

#[test]
fn same_model_same_bytes() {
    for path in common::bundled_models() {
        let model = eomgen::model::load_file(&path).unwrap_or_else(|e| panic!("{e}"));
        let a = eomgen::generate_rust(&model).unwrap();
        let b = eomgen::generate_rust(&model.clone()).unwrap();
        assert_eq!(a, b, "{}", path.display());
        assert!(a.lines().count() > 50, "{}: a real module", path.display());
    }
}

#[test]
fn builder_output_is_reproducible() {
    let base = std::env::temp_dir().join(format!("eomgen-determinism-{}", std::process::id()));
    let (d1, d2) = (base.join("a"), base.join("b"));
    let models = common::bundled_models();
    let f1 = eomgen::Builder::new().models(&models).out_dir(&d1).quiet(true).generate().unwrap();
    let f2 = eomgen::Builder::new().models(&models).out_dir(&d2).quiet(true).generate().unwrap();
    assert_eq!(f1.len(), models.len());
    for (a, b) in f1.iter().zip(&f2) {
        assert_eq!(std::fs::read(a).unwrap(), std::fs::read(b).unwrap(), "{}", a.display());
    }
    // A different model file (one byte of a comment) changes only the header hash.
    let src = std::fs::read_to_string(&models[0]).unwrap();
    let edited = base.join("edited.toml");
    std::fs::write(&edited, format!("# edited\n{src}")).unwrap();
    let f3 = eomgen::Builder::new().model(&edited).out_dir(base.join("c")).quiet(true).generate().unwrap();
    let (t1, t3) = (std::fs::read_to_string(&f1[0]).unwrap(), std::fs::read_to_string(&f3[0]).unwrap());
    let hash_line = |t: &str| t.lines().find(|l| l.starts_with("// FNV-1a")).map(str::to_owned);
    assert_ne!(hash_line(&t1), hash_line(&t3));
    let body = |t: &str| t.lines().filter(|l| !l.starts_with("//")).collect::<Vec<_>>().join("\n");
    assert_eq!(body(&t1), body(&t3), "same model, same code");
    let _ = std::fs::remove_dir_all(&base);
}
