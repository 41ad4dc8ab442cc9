//! `eomgen report MODEL -o DIR`: a well-formed, self-contained page with the
//! topology tree, parameter tables, layout, op counts and MathML equations.

use std::path::{Path, PathBuf};
use std::process::Command;

use quick_xml::Reader;
use quick_xml::events::Event;

fn report(model: &str, name: &str) -> String {
    let dir: PathBuf = std::env::temp_dir().join(format!("eomgen-report-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let out = Command::new(env!("CARGO_BIN_EXE_eomgen"))
        .current_dir(Path::new(env!("CARGO_MANIFEST_DIR")).join(".."))
        .env("NO_COLOR", "1")
        .args(["report", model, "-o"])
        .arg(&dir)
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let html = std::fs::read_to_string(dir.join("index.html")).unwrap();
    let _ = std::fs::remove_dir_all(&dir);
    html
}

/// Parse the page as XML (after the doctype): every element balanced. Returns
/// the start tags with their attributes as text, in document order.
fn elements(html: &str) -> Vec<(String, String)> {
    let body = html.strip_prefix("<!DOCTYPE html>\n").expect("doctype first");
    let mut reader = Reader::from_str(body);
    let mut stack: Vec<String> = Vec::new();
    let mut tags = Vec::new();
    loop {
        match reader.read_event() {
            Ok(Event::Start(e)) => {
                let name = String::from_utf8_lossy(e.name().as_ref()).into_owned();
                let attrs = String::from_utf8_lossy(e.attributes_raw()).into_owned();
                tags.push((name.clone(), attrs));
                stack.push(name);
            }
            Ok(Event::Empty(e)) => {
                let name = String::from_utf8_lossy(e.name().as_ref()).into_owned();
                tags.push((name, String::from_utf8_lossy(e.attributes_raw()).into_owned()));
            }
            Ok(Event::End(e)) => {
                let name = String::from_utf8_lossy(e.name().as_ref()).into_owned();
                assert_eq!(stack.pop().as_deref(), Some(name.as_str()), "unbalanced </{name}>");
            }
            Ok(Event::GeneralRef(r)) => {
                // Only the XML entities and numeric references (no `&nbsp;`, which XML lacks).
                let name = r.decode().expect("entity name").into_owned();
                assert!(name.starts_with('#') || ["amp", "lt", "gt", "quot", "apos"].contains(&name.as_str()), "&{name};");
            }
            Ok(Event::Eof) => break,
            Ok(_) => {}
            Err(e) => panic!("not well-formed at {}: {e}", reader.buffer_position()),
        }
    }
    assert!(stack.is_empty(), "unclosed: {stack:?}");
    tags
}

fn count(tags: &[(String, String)], name: &str, attr: &str) -> usize {
    tags.iter().filter(|(n, a)| n == name && a.contains(attr)).count()
}

#[test]
fn planar_manipulator_report_is_well_formed_and_self_contained() {
    let html = report("models/planar_2dof_manipulator.toml", "planar");
    let tags = elements(&html);
    // Topology: world + 2 bodies as boxes, 2 joints as labelled edges.
    assert_eq!(count(&tags, "svg", ""), 1);
    assert_eq!(count(&tags, "g", "class=\"world\""), 1);
    assert_eq!(count(&tags, "g", "class=\"body\""), 2);
    assert_eq!(count(&tags, "g", "class=\"joint\""), 2);
    assert!(html.contains(">shoulder (revolute)</text>") && html.contains(">elbow (revolute)</text>"), "{html}");
    assert!(html.contains(">link1</text>") && html.contains(">world</text>"));
    // Equations in MathML: M11, M12, M22 (upper triangle).
    let display = count(&tags, "math", "display=\"block\"");
    assert!(display >= 3 + 2 + 2 + 2, "{display} equations");
    for m in ["<msub><mi>M</mi><mn>11</mn></msub><mo>=</mo>", "<msub><mi>M</mi><mn>12</mn></msub><mo>=</mo>", "<msub><mi>M</mi><mn>22</mn></msub><mo>=</mo>"] {
        assert!(html.contains(m), "missing {m}");
    }
    assert!(!html.contains("<msub><mi>M</mi><mn>21</mn></msub>"));
    // cos q2 in M11, written as a function application
    assert!(html.contains("<mi>cos</mi><mo>&#x2061;</mo><msub><mi>q</mi><mn>2</mn></msub>"));
    // Tables: bodies, joints, symbols, layout, op counts.
    for text in ["<td>link2</td><td class=\"n\">1.5</td>", "<td>elbow</td><td>revolute</td><td>link1</td><td>link2</td><td>[1, 0, 0]</td>",
        "<td>elbow.parent_point.x</td>", "<td>shoulder.angle</td><td>rad</td>", "<td>elbow.torque</td><td>N m</td>",
        "forward dynamics, recursive", "Cheaper forward dynamics", "[0, -9.81, 0] m/s²"] {
        assert!(html.contains(text), "missing {text}");
    }
    // No network: the only URLs are the XML namespaces; no scripts, no external resources.
    let namespaces = ["http://www.w3.org/1999/xhtml", "http://www.w3.org/2000/svg", "http://www.w3.org/1998/Math/MathML"];
    let mut rest = html.clone();
    for ns in namespaces {
        rest = rest.replace(&format!("\"{ns}\""), "\"\"");
    }
    assert!(!rest.contains("http://") && !rest.contains("https://"), "a URL besides the namespaces");
    assert_eq!(count(&tags, "script", "") + count(&tags, "link", "") + count(&tags, "img", ""), 0);
}

#[test]
fn branched_free_floating_model_draws_every_body() {
    let html = report("models/satellite_three_wheels.toml", "wheels");
    let tags = elements(&html);
    let model = eomgen::model::load_file(Path::new(env!("CARGO_MANIFEST_DIR")).join("../models/satellite_three_wheels.toml")).unwrap();
    assert_eq!(count(&tags, "g", "class=\"body\""), model.bodies.len());
    assert_eq!(count(&tags, "g", "class=\"joint\""), model.joints.len());
    assert!(html.contains("(free)</text>"));
    // The three wheels hang off the bus side by side (same depth, distinct x).
    let xs: Vec<&str> = tags
        .iter()
        .filter(|(n, _)| n == "rect")
        .filter_map(|(_, a)| a.split("x=\"").nth(1).and_then(|s| s.split('"').next()))
        .collect();
    let mut unique = xs.clone();
    unique.sort();
    unique.dedup();
    assert!(unique.len() >= 3, "{xs:?}");
    assert!(count(&tags, "math", "display=\"block\"") > 0);
}
