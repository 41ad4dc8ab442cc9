//! The JSON Schemas of model and campaign files: the committed copies in
//! docs/ are current, every model file of the repository validates (checked
//! by an independent validator, the `jsonschema` crate), files with
//! form errors do not, and `eomgen schema` prints the same text.

use std::path::{Path, PathBuf};
use std::process::Command;

use eomgen::schema::{CampaignSpec, ModelFile, SchemaKind, schema, schema_text};

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("..")
}

fn toml_files(dir: &Path) -> Vec<PathBuf> {
    let mut files: Vec<PathBuf> = std::fs::read_dir(dir)
        .unwrap_or_else(|e| panic!("{}: {e}", dir.display()))
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|x| x == "toml") && !p.ends_with("Cargo.toml"))
        .collect();
    files.sort();
    assert!(!files.is_empty(), "no model files in {}", dir.display());
    files
}

/// Every valid model file of the repository: the bundled models and the examples'.
fn good_models() -> Vec<PathBuf> {
    let mut files = toml_files(&root().join("models"));
    files.push(root().join("examples/build-rs-demo/sat.toml"));
    files
}

/// A TOML file as the JSON value a validator sees (NaN and infinities become null).
fn json_of(text: &str, name: &str) -> serde_json::Value {
    toml::from_str(text).unwrap_or_else(|e| panic!("{name}: {e}"))
}

fn validator(kind: SchemaKind) -> jsonschema::Validator {
    jsonschema::validator_for(&schema(kind)).expect("the schema is a valid JSON Schema")
}

fn problems(v: &jsonschema::Validator, instance: &serde_json::Value) -> Vec<String> {
    v.iter_errors(instance).map(|e| format!("{} at {}", e, e.instance_path())).collect()
}

#[test]
fn committed_schemas_are_current() {
    for (kind, file) in [(SchemaKind::Model, "model.schema.json"), (SchemaKind::Campaign, "campaign.schema.json")] {
        let path = root().join("docs").join(file);
        let committed = std::fs::read_to_string(&path).unwrap_or_default();
        assert!(
            committed == schema_text(kind),
            "{} is stale: run `cargo run -p eomgen -- schema {} > docs/{file}`",
            path.display(),
            if kind == SchemaKind::Model { "model" } else { "campaign" },
        );
    }
}

#[test]
fn every_model_file_validates_and_deserializes() {
    let v = validator(SchemaKind::Model);
    for path in good_models() {
        let name = path.display().to_string();
        let text = std::fs::read_to_string(&path).unwrap();
        eomgen::model::parse_str(&text, &name).unwrap_or_else(|e| panic!("{e}"));
        let errors = problems(&v, &json_of(&text, &name));
        assert!(errors.is_empty(), "{name} does not validate: {errors:#?}");
        toml::from_str::<ModelFile>(&text).unwrap_or_else(|e| panic!("{name}: the schema's types: {e}"));
    }
}

#[test]
fn files_with_form_errors_do_not_validate() {
    use eomgen::model::ErrorKind;
    let v = validator(SchemaKind::Model);
    let mut checked = 0;
    for path in toml_files(&root().join("tests/bad-models")) {
        let name = path.display().to_string();
        let text = std::fs::read_to_string(&path).unwrap();
        let Err(errors) = eomgen::model::parse_str(&text, &name) else { panic!("{name} is accepted") };
        let form = errors
            .errors
            .iter()
            .any(|e| matches!(e.kind, ErrorKind::UnknownKey | ErrorKind::WrongType | ErrorKind::NonFinite));
        if !form || errors.errors.iter().any(|e| e.kind == ErrorKind::Syntax) {
            continue;
        }
        checked += 1;
        // A number beyond f64's range is already a TOML error for serde-based readers.
        let Ok(json) = toml::from_str::<serde_json::Value>(&text) else { continue };
        assert!(!v.is_valid(&json), "{name}: the parser finds form errors, the schema none");
    }
    assert!(checked >= 5, "only {checked} bad models with form errors");
}

#[test]
fn a_misspelt_key_anywhere_fails_validation() {
    let v = validator(SchemaKind::Model);
    let text = std::fs::read_to_string(root().join("models/satellite_three_wheels.toml")).unwrap();
    for (from, to) in [
        ("name = \"bus\"", "nmae = \"bus\""),
        ("mass = 500.0", "mass = \"500\""),
        ("kind = \"free\"", "kind = \"fre\""),
        ("shape = { box = [1.0, 1.0, 1.0] }", "shape = { box = [1.0, 1.0] }"),
        ("radius = 0.15, length", "radius = 0.15, lenght"),
        ("wheel_x = { rate = 20.0 }", "wheel_x = { rates = 20.0 }"),
        ("direction = [0.0, 1.0, 0.0]", "direction = [0.0, 1.0, 0.0]\ncolour = \"red\""),
    ] {
        assert!(text.contains(from), "{from}");
        let bad = text.replacen(from, to, 1);
        assert!(!v.is_valid(&json_of(&bad, to)), "`{to}` validates");
    }
}

const CAMPAIGN: &str = r#"
model = "sat.toml"
runs = 200
seed = 42
duration = 100.0
method = "dopri5"
tol = 1e-8
output_interval = 0.5
[[dispersions]]
path = "bus.mass"
normal = { mean = 500.0, std = 10.0 }
[[dispersions]]
path = "initial.base.angular_velocity[2]"
uniform = { low = -0.01, high = 0.01 }
"#;

#[test]
fn campaign_files_validate_and_deserialize() {
    let v = validator(SchemaKind::Campaign);
    let errors = problems(&v, &json_of(CAMPAIGN, "campaign"));
    assert!(errors.is_empty(), "{errors:#?}");
    let spec: CampaignSpec = toml::from_str(CAMPAIGN).unwrap();
    assert_eq!((spec.runs, spec.seed, spec.dispersions.len()), (200, 42, 2));
    for (from, to) in [
        ("normal = { mean = 500.0, std = 10.0 }", "normal = { mean = 500.0, std = 10.0 }\nuniform = { low = 1.0, high = 2.0 }"),
        ("normal = { mean = 500.0, std = 10.0 }", ""),
        ("normal = { mean = 500.0, std = 10.0 }", "normal = { mean = 500.0, sigma = 10.0 }"),
        ("runs = 200", "runs = 0"),
        ("runs = 200", "runs = 2.5"),
        ("seed = 42", "seed = -1"),
        ("duration = 100.0", "duration = 0.0"),
        ("method = \"dopri5\"", "method = \"euler\""),
        ("model = \"sat.toml\"", "models = \"sat.toml\""),
    ] {
        let bad = CAMPAIGN.replacen(from, to, 1);
        assert!(!v.is_valid(&json_of(&bad, to)), "`{to}` validates");
    }
}

#[test]
fn the_cli_prints_the_schemas() {
    for (arg, kind) in [("model", SchemaKind::Model), ("campaign", SchemaKind::Campaign)] {
        let out = Command::new(env!("CARGO_BIN_EXE_eomgen")).args(["schema", arg]).output().unwrap();
        assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
        assert_eq!(String::from_utf8(out.stdout).unwrap(), schema_text(kind));
    }
}
