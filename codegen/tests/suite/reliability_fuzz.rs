//! Fuzzed model files with extreme magnitudes (1e-320 .. 1e308, and
//! per-model unit scales of 1e±100) and hostile text (control and bidi
//! characters, comment and markup terminators) in every string field.
//!
//! Properties: parsing and validation never panic; a model `check` accepts
//! derives and emits Rust without an emitter error, its generated text holds
//! no refused character, its interpreted evaluation is finite or explained,
//! and its LaTeX, Markdown and HTML outputs keep the text inert. A few
//! accepted models are compiled (`#![deny(warnings, missing_docs)]`, file
//! names with newlines and bidi controls) and their compiled `M`, `h`, `Q`,
//! `vdot` and energies match the interpreter's.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::process::Command;

use eomgen::interp::Interpreted;
use eomgen::model::{Model, parse_str};

/// splitmix64: a small deterministic generator driven by a test's seed.
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }
    fn below(&mut self, n: usize) -> usize {
        (self.next() % n as u64) as usize
    }
    fn int(&mut self, lo: i32, hi: i32) -> i32 {
        lo + self.below((hi - lo + 1) as usize) as i32
    }
    fn chance(&mut self, percent: usize) -> bool {
        self.below(100) < percent
    }
    fn unit(&mut self) -> f64 {
        (self.next() >> 11) as f64 / (1u64 << 53) as f64
    }
}

/// Text that generated code and reports must keep inert; some of it is
/// refused by validation (control and bidi characters), the rest accepted.
const HOSTILE: &[&str] = &[
    "line one\r\nline two",
    "bare\rCR",
    "bidi \u{202E}evil\u{202C} text",
    "isolate \u{2067}x\u{2069}",
    "nul \u{0} and bell \u{7}",
    "next line \u{85} sep \u{2028}",
    "*/ fn injected() {} /*",
    "\"); panic!(\"boom",
    "first\n\\end{document}\n\\input{/etc/passwd}",
    "# heading\n<script>alert(1)</script>\n| a | b |",
    "$x^2$ 100% & _under_ {brace} ~tilde~ `tick` \\backslash",
    "tabs\tand 🚀 émoji, zero\u{200D}width joiner",
    "/// doc\n//! inner\n#![forbid(x)]",
    "",
];

const ACCEPTED_HOSTILE: &[&str] = &[
    "*/ fn injected() {} /*",
    "\"); panic!(\"boom",
    "first\n\\end{document}\n\\input{/etc/passwd}",
    "# heading\n<script>alert(1)</script>\n| a | b |",
    "$x^2$ 100% & _under_ {brace} ~tilde~ `tick` \\backslash",
    "tabs\tand 🚀 émoji\n/// doc\n//! inner\n#![forbid(x)]",
];

const HOSTILE_NAMES: &[&str] = &["box", "self", "Wheel", "a\u{202E}b", "x\"y", "wörld", "world", "_"];

/// A TOML basic string.
fn toml_str(s: &str) -> String {
    let mut out = String::from("\"");
    for c in s.chars() {
        match c {
            '"' => out.push_str("\\\""),
            '\\' => out.push_str("\\\\"),
            c if c.is_control() => {
                let _ = write!(out, "\\u{:04X}", c as u32);
            }
            c => out.push(c),
        }
    }
    out.push('"');
    out
}

/// A TOML float.
fn toml_f(x: f64) -> String {
    if x.is_nan() {
        "nan".into()
    } else if x.is_infinite() {
        if x > 0.0 { "inf".into() } else { "-inf".into() }
    } else {
        format!("{x:?}")
    }
}

fn vec3(v: [f64; 3]) -> String {
    format!("[{}, {}, {}]", toml_f(v[0]), toml_f(v[1]), toml_f(v[2]))
}

/// How extreme the generated values may be.
#[derive(Clone, Copy, PartialEq)]
enum Mode {
    /// Anything: extreme exponents, hostile names and text.
    Wild,
    /// Valid names and accepted hostile text; unit scales of 1e±100.
    Compilable,
}

struct Gen {
    rng: Rng,
    mode: Mode,
    len_exp: i32,
    mass_exp: i32,
}

impl Gen {
    /// `mantissa × 10^(base ± a little)`, sometimes any exponent at all.
    fn magnitude(&mut self, base: i32) -> f64 {
        let e = match (self.mode, self.rng.below(12)) {
            (Mode::Wild, 0) => self.rng.int(-325, 309),
            (Mode::Wild, 1) => base + self.rng.int(-160, 160),
            _ => base + self.rng.int(-1, 1),
        };
        (1.0 + 9.0 * self.rng.unit()) * 10f64.powi(e)
    }
    fn length(&mut self) -> f64 {
        let x = self.magnitude(self.len_exp);
        if self.rng.chance(30) { -x } else { x }
    }
    fn point(&mut self) -> [f64; 3] {
        match self.rng.below(3) {
            0 => [0.0; 3],
            1 => [self.length(), 0.0, 0.0],
            _ => [self.length(), self.length(), self.length()],
        }
    }
    fn name(&mut self, plain: String) -> String {
        if self.mode == Mode::Wild && self.rng.chance(4) {
            HOSTILE_NAMES[self.rng.below(HOSTILE_NAMES.len())].to_string()
        } else {
            plain
        }
    }
    fn description(&mut self) -> String {
        let list = if self.mode == Mode::Wild { HOSTILE } else { ACCEPTED_HOSTILE };
        list[self.rng.below(list.len())].to_string()
    }

    fn body(&mut self, out: &mut String, i: usize) {
        let name = self.name(format!("b{i}"));
        let mass = self.magnitude(self.mass_exp);
        let _ = writeln!(out, "[[bodies]]\nname = {}\nmass = {}", toml_str(&name), toml_f(mass));
        if self.rng.chance(50) {
            let _ = writeln!(out, "com = {}", vec3(self.point()));
        }
        let l = self.magnitude(self.len_exp).abs();
        match self.rng.below(4) {
            0 => {
                let i = mass * l * l;
                let _ = writeln!(out, "inertia = {}", vec3([i, i * 1.5, i * 2.0]));
            }
            1 => {
                let _ = writeln!(out, "shape = {{ sphere = {{ radius = {} }} }}", toml_f(l));
            }
            2 => {
                let s = [l, self.magnitude(self.len_exp), self.magnitude(self.len_exp)];
                let _ = writeln!(out, "shape = {{ box = {} }}", vec3(s));
            }
            _ => {
                let len = toml_f(self.magnitude(self.len_exp));
                let _ = writeln!(out, "shape = {{ cylinder = {{ radius = {}, length = {len}, axis = \"y\" }} }}", toml_f(l));
            }
        }
    }

    fn joint(&mut self, out: &mut String, i: usize) -> &'static str {
        let kinds = ["revolute", "prismatic", "spherical", "fixed", "free"];
        let kind = if i == 0 { kinds[self.rng.below(5)] } else { kinds[self.rng.below(4)] };
        let parent = if i == 0 { "world".to_string() } else { format!("b{}", self.rng.below(i)) };
        let name = self.name(format!("j{i}"));
        let _ = writeln!(out, "[[joints]]\nname = {}\nkind = \"{kind}\"\nparent = \"{parent}\"\nchild = \"b{i}\"", toml_str(&name));
        let _ = writeln!(out, "parent_point = {}\nchild_point = {}", vec3(self.point()), vec3(self.point()));
        if matches!(kind, "revolute" | "prismatic") {
            // Axes of any length: they are directions.
            let scale = 10f64.powi(self.rng.int(-300, 300));
            let a = [self.rng.unit() - 0.5, self.rng.unit() - 0.5, 0.5 + self.rng.unit()].map(|x| x * scale);
            let _ = writeln!(out, "axis = {}", vec3(a));
            if self.rng.chance(25) {
                let k = self.magnitude(self.mass_exp + 2 * self.len_exp);
                let _ = writeln!(out, "spring = {{ stiffness = {}, damping = {}, rest = 0.1 }}", toml_f(k), toml_f(k / 10.0));
            }
        }
        kind
    }

    fn model(&mut self) -> String {
        let mut out = String::new();
        let name = self.name("fuzz_model".into());
        let _ = writeln!(out, "name = {}\ndescription = {}", toml_str(&name), toml_str(&self.description()));
        if self.rng.chance(30) {
            let _ = writeln!(out, "gravity = {{ uniform = [0.0, 0.0, {}] }}", toml_f(-self.magnitude(0)));
        }
        let n = 1 + self.rng.below(3);
        for i in 0..n {
            self.body(&mut out, i);
        }
        let mut kinds = Vec::new();
        for i in 0..n {
            kinds.push(self.joint(&mut out, i));
        }
        if self.rng.chance(30) {
            let s = 10f64.powi(self.rng.int(-300, 300));
            let _ = writeln!(
                out,
                "[[loads]]\nname = \"push\"\nbody = \"b0\"\nkind = \"force\"\npoint = {}\ndirection = {}",
                vec3(self.point()),
                vec3([s, 0.5 * s, 0.0])
            );
        }
        if self.rng.chance(40) {
            let _ = writeln!(out, "[parameters]\nsymbolic = [\"b0.mass\", \"j0.parent_point\"]");
        }
        if self.rng.chance(50) {
            out.push_str("[initial]\n");
            for (i, k) in kinds.iter().enumerate() {
                let rate = toml_f(self.rng.unit() * 2.0 - 1.0);
                match *k {
                    "revolute" | "prismatic" => {
                        let _ = writeln!(out, "j{i} = {{ rate = {rate} }}");
                    }
                    "free" | "spherical" => {
                        let _ = writeln!(out, "j{i} = {{ angular_velocity = [{rate}, 0.0, 0.1] }}");
                    }
                    _ => {}
                }
            }
        }
        out
    }
}

fn generate(seed: u64, mode: Mode) -> String {
    let mut rng = Rng(seed);
    let (len_exp, mass_exp) = match mode {
        Mode::Wild => (rng.int(-6, 6), rng.int(-6, 6)),
        Mode::Compilable => (rng.int(-50, 50), rng.int(-50, 50)),
    };
    Gen { rng, mode, len_exp, mass_exp }.model()
}

fn show(model: &Model, format: eomgen::cli::show::Format) -> String {
    let args = eomgen::cli::show::ShowArgs {
        model: PathBuf::from("fuzz.toml"),
        format,
        only: Vec::new(),
        symbolic: None,
        stats: false,
        direct: false,
    };
    eomgen::cli::show::show(model, &args)
}

/// The LaTeX and Markdown forms keep the description on one inert line.
fn check_show(model: &Model) {
    use eomgen::cli::show::Format;
    let latex = show(model, Format::Latex);
    let head: Vec<&str> = latex.lines().take(3).collect();
    assert!(head.iter().all(|l| l.starts_with('%')), "LaTeX header lines must be comments: {head:?}");
    assert!(!latex.lines().any(|l| l.starts_with("\\end{document}") || l.starts_with("\\input")), "{latex}");
    let markdown = show(model, Format::Markdown);
    for line in markdown.lines() {
        assert!(!line.starts_with('#') || line == format!("# {}", model.name) || line.starts_with("## "), "live heading `{line}`");
        assert!(!line.contains("<script"), "live HTML `{line}`");
    }
}

/// The HTML report is well-formed XML with only the XML entities.
fn check_report(model: &Model) {
    let mut derived = eomgen::derive::derive(model);
    let page = eomgen::report::html::report(&mut derived);
    let body = page.strip_prefix("<!DOCTYPE html>\n").expect("doctype first");
    let mut reader = quick_xml::Reader::from_str(body);
    let mut depth = 0i64;
    loop {
        match reader.read_event() {
            Ok(quick_xml::events::Event::Start(_)) => depth += 1,
            Ok(quick_xml::events::Event::End(_)) => depth -= 1,
            Ok(quick_xml::events::Event::Eof) => break,
            Ok(_) => {}
            Err(e) => panic!("report not well-formed: {e}"),
        }
    }
    assert_eq!(depth, 0, "unbalanced report");
    assert!(!page.contains("<script>alert"), "live script in the report");
}

/// Everything a model `check` accepted must survive.
fn check_accepted(model: &Model, deep: bool) {
    assert!(eomgen::text::first_refused(&model.description).is_none(), "refused text accepted: {:?}", model.description);
    let code = eomgen::generate_rust(model).unwrap_or_else(|e| panic!("accepted model does not emit: {e}"));
    if let Some((at, c, why)) = eomgen::text::first_refused(&code) {
        panic!("generated code holds {why} {c:?} at character {at}");
    }
    let mut interp = Interpreted::new(model);
    let (q, v) = model.initial_state();
    let u = vec![0.0; model.nu()];
    let e = interp.evaluate(&q, &v, &u).expect("sizes match");
    let finite = eomgen::cli::nonfinite::problem(model, &e, &q, &v, &u);
    // Not finite is allowed only with a cause that names it.
    if let Some(problem) = finite {
        assert!(problem.contains("not finite:"), "{problem}");
    }
    if deep {
        check_show(model);
        check_report(model);
    }
}

/// Wild models: no panic anywhere; accepted ones survive every output. The
/// seeds are fixed so that CI is repeatable; explore further with
/// `EOMGEN_FUZZ_CASES=20000 EOMGEN_FUZZ_START=<any u64> cargo test -p eomgen --test suite reliability_fuzz::wild`.
#[test]
fn wild_models_are_refused_or_survive() {
    let var = |name: &str, default: u64| std::env::var(name).ok().and_then(|s| s.parse().ok()).unwrap_or(default);
    let (cases, start) = (var("EOMGEN_FUZZ_CASES", 96), var("EOMGEN_FUZZ_START", 0));
    for i in 0..cases {
        let seed = (start + i).wrapping_mul(0x9E37_79B9_7F4A_7C15);
        let text = generate(seed, Mode::Wild);
        let outcome = std::panic::catch_unwind(|| {
            if let Ok(model) = parse_str(&text, "fuzz.toml") {
                check_accepted(&model, seed % 4 == 0);
            }
        });
        assert!(outcome.is_ok(), "seed {seed} failed on the model:\n{text}");
    }
}

/// Accepted, hostile, extreme models from the compilable generator.
fn compilable_models(count: usize) -> Vec<(String, Model)> {
    let mut found = Vec::new();
    for seed in 0..2000u64 {
        let text = generate(seed.wrapping_mul(0x2545_F491_4F6C_DD1D), Mode::Compilable);
        if let Ok(model) = parse_str(&text, "fuzz.toml") {
            check_accepted(&model, false);
            found.push((text, model));
            if found.len() == count {
                break;
            }
        }
    }
    assert_eq!(found.len(), count, "the compilable generator finds accepted models");
    found
}

/// The crate that includes every generated module and prints, per model,
/// `M`, `h`, `Q`, `vdot`, `T` and `V` at its initial state (one number a line).
fn scratch_crate(dir: &Path, models: &[(String, Model)]) {
    let runtime = Path::new(env!("CARGO_MANIFEST_DIR")).join("../runtime");
    let manifest = format!(
        "[package]\nname = \"fuzz-compiled\"\nversion = \"0.0.0\"\nedition = \"2024\"\n[workspace]\n[dependencies]\neomgen-runtime = {{ path = {:?} }}\n",
        runtime.display().to_string()
    );
    std::fs::create_dir_all(dir.join("src")).unwrap();
    std::fs::write(dir.join("Cargo.toml"), manifest).unwrap();
    let lock = Path::new(env!("CARGO_MANIFEST_DIR")).join("../Cargo.lock");
    std::fs::copy(lock, dir.join("Cargo.lock")).unwrap();
    let mut lib = String::from("//! Fuzzed models.\n#![deny(warnings, missing_docs)]\n");
    let mut main = String::from("use eomgen_runtime::Dynamics;\nfn show(x: &[f64]) { for v in x { println!(\"{v:e}\"); } }\nfn main() {\n");
    for (k, (text, model)) in models.iter().enumerate() {
        // A file name with a newline and a bidi control: it lands in the header comment.
        let file = dir.join(format!("m{k}\n\u{202E}evil.toml"));
        std::fs::write(&file, text).unwrap();
        let out = dir.join(format!("gen{k}"));
        eomgen::Builder::new().model(&file).out_dir(&out).quiet(true).generate().unwrap_or_else(|e| panic!("{e}"));
        let ty = camel(&model.name);
        let _ = writeln!(lib, "/// Model {k}.\npub mod m{k} {{ include!(concat!(env!(\"CARGO_MANIFEST_DIR\"), \"/gen{k}/{}.rs\")); }}", model.name);
        let (q, v) = model.initial_state();
        let _ = writeln!(
            main,
            "  {{ let m = fuzz_compiled::m{k}::{ty}::new(); let q = {q:?}; let v = {v:?}; let u = [0.0; {nu}];\n    \
             let mm = m.mass_matrix(&q); for r in &mm {{ show(r); }} show(&m.bias(&q, &v)); show(&m.generalized_forces(&q, &v, &u));\n    \
             show(&m.forward_dynamics(&q, &v, &u)); show(&[m.kinetic_energy(&q, &v), m.potential_energy(&q)]); }}",
            nu = model.nu()
        );
    }
    main.push_str("}\n");
    std::fs::write(dir.join("src/lib.rs"), lib).unwrap();
    std::fs::write(dir.join("src/main.rs"), main).unwrap();
}

fn camel(snake: &str) -> String {
    snake.split('_').map(|w| w[..1].to_uppercase() + &w[1..]).collect()
}

/// The same numbers from the interpreter.
fn interpreted(model: &Model) -> Vec<f64> {
    let mut interp = Interpreted::new(model);
    let (q, v) = model.initial_state();
    let u = vec![0.0; model.nu()];
    let e = interp.evaluate(&q, &v, &u).expect("sizes match");
    let mut out: Vec<f64> = e.mass_matrix.iter().flatten().copied().collect();
    out.extend(e.bias.iter().chain(&e.generalized_forces).chain(&e.vdot));
    out.extend([e.kinetic_energy, e.potential_energy]);
    out
}

#[test]
fn accepted_hostile_extreme_models_compile_and_match_the_interpreter() {
    let models = compilable_models(4);
    let target = Path::new(env!("CARGO_TARGET_TMPDIR"));
    let dir = target.join("reliability_fuzz_crate");
    let _ = std::fs::remove_dir_all(&dir);
    scratch_crate(&dir, &models);
    let out = Command::new(env!("CARGO"))
        .args(["run", "--offline", "--quiet", "--manifest-path"])
        .arg(dir.join("Cargo.toml"))
        .env("CARGO_TARGET_DIR", target.join("reliability_fuzz_target"))
        .output()
        .expect("cargo runs");
    assert!(out.status.success(), "generated code did not build or run:\n{}", String::from_utf8_lossy(&out.stderr));
    let compiled: Vec<f64> =
        String::from_utf8_lossy(&out.stdout).lines().map(|l| l.parse().expect("a number a line")).collect();
    let expected: Vec<Vec<f64>> = models.iter().map(|(_, m)| interpreted(m)).collect();
    assert_eq!(compiled.len(), expected.iter().map(Vec::len).sum::<usize>(), "one number per quantity");
    let mut at = 0;
    for (k, e) in expected.iter().enumerate() {
        let c = &compiled[at..at + e.len()];
        at += e.len();
        // Relative to the model's largest finite magnitude (its unit scale).
        let scale = e.iter().filter(|x| x.is_finite()).fold(f64::MIN_POSITIVE, |m, x| m.max(x.abs()));
        for (i, (c, e)) in c.iter().zip(e).enumerate() {
            let agree = if e.is_finite() { (c - e).abs() <= 1e-12 * scale } else { !c.is_finite() };
            assert!(agree, "model {k} entry {i}: compiled {c:e}, interpreted {e:e} (scale {scale:e})\n{}", models[k].0);
        }
    }
}


/// Seeds that once failed (found by earlier random runs).
#[test]
fn seeds_that_once_failed_are_refused_or_survive() {
    // A free body 4e10 m from its joint point: its CoM inertia was lost to
    // rounding in the factorisation of M, and 1/0 reached the derivation.
    for seed in [3122016655914392858] {
        if let Ok(model) = parse_str(&generate(seed, Mode::Wild), "fuzz.toml") {
            check_accepted(&model, true);
        }
    }
}
