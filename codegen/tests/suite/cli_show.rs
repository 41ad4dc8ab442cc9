//! `eomgen show` as a user runs it: the planar manipulator's equations in the
//! textbook form, the other formats, `--only`, `--symbolic`, `--stats`.

use std::path::Path;
use std::process::{Command, Output};

fn eomgen(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_eomgen"))
        .current_dir(Path::new(env!("CARGO_MANIFEST_DIR")).join(".."))
        .env("NO_COLOR", "1")
        .args(args)
        .output()
        .unwrap()
}

fn stdout_of(args: &[&str]) -> String {
    let out = eomgen(args);
    let stdout = String::from_utf8_lossy(&out.stdout).into_owned();
    assert!(out.status.success(), "{args:?}\n{stdout}\n{}", String::from_utf8_lossy(&out.stderr));
    stdout
}

/// The line `  <label> = <rhs>` of the text output.
fn entry<'a>(text: &'a str, label: &str) -> Option<&'a str> {
    let prefix = format!("  {label} = ");
    text.lines().find_map(|l| l.strip_prefix(prefix.as_str()))
}

/// The terms of a printed sum, as a sorted list (order-free comparison).
fn terms(rhs: &str) -> Vec<String> {
    let mut out = Vec::new();
    let mut depth = 0;
    let mut current = String::new();
    let chars: Vec<char> = rhs.chars().collect();
    for (i, &c) in chars.iter().enumerate() {
        match c {
            '(' => depth += 1,
            ')' => depth -= 1,
            _ => {}
        }
        let binary = i > 0 && chars[i - 1] == ' ' && chars.get(i + 1) == Some(&' ');
        if depth == 0 && binary && (c == '+' || c == '-') {
            out.push(current.trim().to_string());
            current = String::from(if c == '-' { "-" } else { "" });
        } else {
            current.push(c);
        }
    }
    out.push(current.trim().to_string());
    let mut out: Vec<String> = out.into_iter().map(|t| t.replacen("- ", "-", 1)).collect();
    out.sort();
    out
}

fn sorted(v: &[&str]) -> Vec<String> {
    let mut v: Vec<String> = v.iter().map(|s| s.to_string()).collect();
    v.sort();
    v
}

#[test]
fn planar_manipulator_prints_the_textbook_equations() {
    // models/planar_2dof_manipulator.toml keeps m1, m2, lc1 (link1.com.x), lc2
    // (link2.com.x), I1, I2 (inertia.zz), l1 (elbow.parent_point.x) and g (gravity.y) symbolic.
    let text = stdout_of(&["show", "models/planar_2dof_manipulator.toml"]);
    // legend: coordinates and parameters with their meaning and file value
    for line in ["  q1    shoulder.angle [rad]", "  v2    elbow.rate [rad/s]", "  u1    shoulder.torque [N m]",
        "  m2    link2.mass = 1.5 [kg]", "  c1x   link1.com.x = 0.5 [m]", "  a2x   elbow.parent_point.x = 1 [m]",
        "  gy    gravity.y = -9.81 [m/s²]"] {
        assert!(text.contains(line), "missing `{line}` in\n{text}");
    }
    // M11 = I1 + I2 + m1 lc1² + m2 (l1² + lc2² + 2 l1 lc2 cos q2)
    assert_eq!(
        terms(entry(&text, "M11").expect(&text)),
        sorted(&["I1zz", "I2zz", "m1*c1x^2", "m2*a2x^2", "m2*c2x^2", "2*m2*c2x*a2x*cos(q2)"])
    );
    // M12 = I2 + m2 (lc2² + l1 lc2 cos q2), M22 = I2 + m2 lc2²
    assert_eq!(terms(entry(&text, "M12").expect(&text)), sorted(&["I2zz", "m2*c2x^2", "m2*c2x*a2x*cos(q2)"]));
    assert_eq!(terms(entry(&text, "M22").expect(&text)), sorted(&["I2zz", "m2*c2x^2"]));
    assert!(entry(&text, "M21").is_none(), "only the upper triangle:\n{text}");
    assert!(text.contains("M is symmetric"));
    // h = [-m2 l1 lc2 sin q2 (2 v1 v2 + v2²) + gravity, m2 l1 lc2 sin q2 v1² + gravity] with
    // g_y = -g: gravity part -g_y ((m1 lc1 + m2 l1) cos q1 + m2 lc2 cos(q1 + q2)), expanded.
    assert_eq!(
        terms(entry(&text, "h1").expect(&text)),
        sorted(&[
            "-gy*(m1*c1x + m2*a2x)*cos(q1)",
            "m2*c2x*gy*sin(q1)*sin(q2)",
            "-m2*c2x*gy*cos(q1)*cos(q2)",
            "-2*m2*c2x*a2x*sin(q2)*v1*v2",
            "-m2*c2x*a2x*sin(q2)*v2^2",
        ])
    );
    assert_eq!(
        terms(entry(&text, "h2").expect(&text)),
        sorted(&["m2*c2x*gy*sin(q1)*sin(q2)", "-m2*c2x*gy*cos(q1)*cos(q2)", "m2*c2x*a2x*sin(q2)*v1^2"])
    );
    assert_eq!(entry(&text, "Q1"), Some("u1"));
    assert_eq!(entry(&text, "Q2"), Some("u2"));
    // kinematics: planar, so only z rates; qdot = v is left out
    assert_eq!(entry(&text, "omega_link1.z"), Some("v1"));
    assert_eq!(entry(&text, "omega_link2.z"), Some("v1 + v2"));
    assert!(entry(&text, "omega_link2.x").is_none() && entry(&text, "qdot1").is_none(), "{text}");
    assert!(!text.contains("where"), "small entries print whole:\n{text}");
}

#[test]
fn latex_and_markdown_forms() {
    let latex = stdout_of(&["show", "models/planar_2dof_manipulator.toml", "--format", "latex", "--only", "mass-matrix"]);
    assert!(latex.contains("\\begin{align*}") && latex.contains("\\end{align*}"), "{latex}");
    assert!(latex.contains("M_{22} &= m_{2} c_{2x}^{2} + I_{2zz} \\\\"), "{latex}");
    assert!(latex.contains("2 m_{2} c_{2x} a_{2x} \\cos q_{2}"), "{latex}");
    assert!(!latex.contains("h_{1}"), "--only mass-matrix: {latex}");
    let md = stdout_of(&["show", "models/planar_2dof_manipulator.toml", "--format", "markdown", "--only", "bias,kinematics"]);
    assert!(md.contains("| $m_{1}$ | `link1.mass` | 2 | kg |"), "{md}");
    assert!(md.contains("$$\n\\begin{aligned}"), "{md}");
    assert!(md.contains("\\dot{q}_{1}^{2}"), "v1 is the rate of q1: {md}");
    assert!(md.contains("\\omega_{\\mathrm{link2},z} &= \\dot{q}_{1} + \\dot{q}_{2}"), "{md}");
    assert!(!md.contains("M_{11}"), "{md}");
}

#[test]
fn symbolic_override_all_and_none() {
    // No symbols: numbers only (1.5*0.4*1 = 0.6 for m2 lc2 l1).
    let none = stdout_of(&["show", "models/planar_2dof_manipulator.toml", "--symbolic=", "--only", "mass-matrix"]);
    assert!(none.contains("0 symbolic parameters"), "{none}");
    let m11 = entry(&none, "M11").expect(&none);
    assert!(m11.contains("cos(q2)") && !m11.contains("m1"), "{none}");
    // One override.
    let one = stdout_of(&["show", "models/planar_2dof_manipulator.toml", "--symbolic", "link2.mass", "--only", "mass-matrix"]);
    assert!(one.contains("  m2  link2.mass = 1.5 [kg]") && !one.contains("c1x"), "{one}");
    // all: every mass, com, inertia, joint point.
    let all = stdout_of(&["show", "models/planar_2dof_manipulator.toml", "--symbolic", "all", "--only", "mass-matrix"]);
    for sym in ["m1 ", "c1y ", "I2xx ", "a1x ", "b2z ", "gz "] {
        assert!(all.contains(&format!("  {sym}")), "missing {sym} in\n{all}");
    }
    let bad = eomgen(&["show", "models/planar_2dof_manipulator.toml", "--symbolic", "link9.mass"]);
    assert!(!bad.status.success());
    assert!(String::from_utf8_lossy(&bad.stderr).contains("link9.mass"));
}

#[test]
fn large_entries_fall_back_to_named_intermediates() {
    let text = stdout_of(&["show", "models/satellite_three_link_arm.toml", "--only", "bias"]);
    assert!(text.contains("\nwhere\n"), "{}", &text[..text.len().min(3000)]);
    let longest = text.lines().map(str::len).max().unwrap_or(0);
    assert!(longest < 2000, "no wall of text: a line of {longest} chars");
    // An entry is printed by its structure, never as a bare name of the derivation (`h_0`).
    let wheels = stdout_of(&["show", "models/satellite_three_wheels.toml", "--only", "bias"]);
    let h1 = entry(&wheels, "h1").expect(&wheels);
    assert!(h1.contains('*') && h1.contains("w"), "h1 = {h1}");
    assert!(!wheels.contains("  h_0 = "), "{wheels}");
}

#[test]
fn stats_prints_op_counts_and_the_cheaper_route() {
    let text = stdout_of(&["show", "models/planar_2dof_manipulator.toml", "--stats"]);
    assert!(!text.contains("M11 ="), "--stats alone prints only the counts:\n{text}");
    let row = |name: &str| -> Vec<usize> {
        let line = text.lines().find(|l| l.starts_with(&format!("  {name}"))).unwrap_or_else(|| panic!("{name}\n{text}"));
        let cols: Vec<&str> = line.split_whitespace().collect();
        cols[cols.len() - 7..].iter().map(|x| x.parse().unwrap()).collect()
    };
    let direct = row("forward dynamics, direct");
    let recursive = row("forward dynamics, recursive");
        // total is the sum of the kinds
    assert_eq!(direct[..6].iter().sum::<usize>(), direct[6]);
    assert!(recursive[6] > 0 && row("M(q)")[6] > 0);
    let cheaper = if recursive[6] < direct[6] { "recursive" } else { "direct" };
    assert!(text.contains(&format!("cheaper forward dynamics: {cheaper} ({} vs {}", direct[6], recursive[6])), "{text}");
    let both = stdout_of(&["show", "models/planar_2dof_manipulator.toml", "--stats", "--only", "forces"]);
    assert!(both.contains("Q1 = u1") && both.contains("inverse dynamics"), "{both}");
}
