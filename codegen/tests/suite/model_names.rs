//! Names that are Rust keywords are rejected with the keyword as the reason
//! (they become module, field and variable names of the generated code).

fn errors(src: &str) -> String {
    match eomgen::model::parse_str(src, "names.toml") {
        Ok(_) => panic!("accepted:\n{src}"),
        Err(e) => e.to_string(),
    }
}

const BODY: &str = r#"
[[bodies]]
name = "BODY"
mass = 1.0
inertia = [1.0, 1.0, 1.0]

[[joints]]
name = "JOINT"
kind = "revolute"
parent = "world"
child = "BODY"
axis = [0.0, 0.0, 1.0]
"#;

#[test]
fn keywords_are_named_as_the_reason() {
    let model = |name: &str, body: &str, joint: &str| {
        format!("name = \"{name}\"\n{}", BODY.replace("BODY", body).replace("JOINT", joint))
    };
    assert!(eomgen::model::parse_str(&model("pendulum", "bob", "pivot"), "ok.toml").is_ok(), "the template is valid");
    let e = errors(&model("box", "bob", "pivot"));
    assert!(e.contains("model name `box` is reserved (a Rust keyword)"), "{e}");
    let e = errors(&model("pendulum", "self", "gen"));
    assert!(e.contains("body name `self` is reserved (a Rust keyword)"), "{e}");
    assert!(e.contains("joint name `gen` is reserved (a Rust keyword)"), "{e}");
    // Not a keyword: the shape is the reason.
    let e = errors(&model("Pendulum", "bob", "pivot"));
    assert!(e.contains("model name `Pendulum` is not snake_case"), "{e}");
}
