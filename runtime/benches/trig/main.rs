//! Latency and throughput of `eomgen_runtime::math::{sin, cos}` against the
//! implementation before session 8 ([`old`]), side by side in one run:
//!
//!     taskset -c 1 cargo bench -p eomgen-runtime --bench trig
//!
//! Latency: a dependent chain `x ← 2.2·(sin x + cos x)`, so that each call
//! waits for the previous one (the map is chaotic on [-3.1, 3.1]: every
//! quadrant comes up); the chain's own mul and add are measured alone and
//! reported apart; the same chain offset by 2^18 runs in the range where the
//! new code uses the old three-part reduction. Throughput: `sin_cos` over
//! independent random angles (|x| ≤ 1.6e6: 92 % of them beyond 2^17).
//! Cycles come from a chain of dependent integer adds (1 cycle each), so they
//! are core cycles whatever the TSC does. Every figure is the best of
//! [`ROUNDS`] short runs, the rounds interleaving all of them, so that old and
//! new meet the same load (the machine is shared).

use std::hint::black_box;
use std::time::Instant;

mod old;

const CHAIN: usize = 100_000;
const ROUNDS: usize = 60;
const ARGS: usize = 1024;

/// Nanoseconds per step of `x ← step(x)`.
fn chain_ns(step: impl Fn(f64) -> f64) -> f64 {
    let mut x = black_box(0.5f64);
    let start = Instant::now();
    for _ in 0..CHAIN {
        x = step(x);
    }
    black_box(x);
    start.elapsed().as_secs_f64() * 1e9 / CHAIN as f64
}

/// Nanoseconds per argument of `f` over independent arguments.
fn throughput_ns(xs: &[f64], f: impl Fn(f64) -> (f64, f64)) -> f64 {
    let rounds = CHAIN / xs.len();
    let mut out = vec![(0.0, 0.0); xs.len()];
    let start = Instant::now();
    for _ in 0..rounds {
        for (o, &x) in out.iter_mut().zip(black_box(xs)) {
            *o = f(x);
        }
        black_box(&mut out);
    }
    start.elapsed().as_secs_f64() * 1e9 / (rounds * xs.len()) as f64
}

/// Nanoseconds per cycle: 64 dependent integer `add`s per loop iteration.
fn cycle_ns() -> f64 {
    let iterations = 20_000u64;
    let start = Instant::now();
    let mut acc = 0u64;
    // SAFETY: register-only arithmetic, no memory access, no stack use.
    unsafe {
        core::arch::asm!(
            "2:",
            ".rept 64", "add {acc}, 1", ".endr",
            "dec {n}", "jnz 2b",
            acc = inout(reg) acc, n = inout(reg) iterations => _,
            options(nomem, nostack),
        );
    }
    black_box(acc);
    start.elapsed().as_secs_f64() * 1e9 / (iterations * 64) as f64
}

/// splitmix64, for reproducible arguments in [-a, a].
fn args(a: f64) -> Vec<f64> {
    let mut s = 0x1234_5678u64;
    (0..ARGS)
        .map(|_| {
            s = s.wrapping_add(0x9E37_79B9_7F4A_7C15);
            let mut z = s;
            z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
            z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
            z ^= z >> 31;
            a * (2.0 * (z >> 11) as f64 / (1u64 << 53) as f64 - 1.0)
        })
        .collect()
}

type Case = (String, Box<dyn Fn() -> f64>);

/// The measurements, new next to old.
fn cases() -> Vec<Case> {
    use eomgen_runtime::math as new;
    let mut cases: Vec<Case> = vec![
        (
            "chain overhead alone (add, mul)".into(),
            Box::new(|| chain_ns(|x| 2.2 * (x + 0.25))),
        ),
        (
            "latency sin(x) + cos(x), new".into(),
            Box::new(|| chain_ns(|x| 2.2 * (new::sin(x) + new::cos(x)))),
        ),
        (
            "latency sin(x) + cos(x), old".into(),
            Box::new(|| chain_ns(|x| 2.2 * (old::sin(x) + old::cos(x)))),
        ),
        (
            "latency sin(x) alone (+ mul), new".into(),
            Box::new(|| chain_ns(|x| 3.0 * new::sin(x))),
        ),
        (
            "latency sin(x) alone (+ mul), old".into(),
            Box::new(|| chain_ns(|x| 3.0 * old::sin(x))),
        ),
        (
            "latency cos(x) alone (+ mul, add), new".into(),
            Box::new(|| chain_ns(|x| 3.0 * new::cos(x) + 0.1)),
        ),
        (
            "latency cos(x) alone (+ mul, add), old".into(),
            Box::new(|| chain_ns(|x| 3.0 * old::cos(x) + 0.1)),
        ),
        // 2^17 ≤ |x| < 2^20·π/2: the new code's three-part reduction.
        ("latency sin(x) + cos(x) near 2^18, new".into(), Box::new(|| chain_ns(|x| 262144.0 + 2.2 * (new::sin(x) + new::cos(x))))),
        ("latency sin(x) + cos(x) near 2^18, old".into(), Box::new(|| chain_ns(|x| 262144.0 + 2.2 * (old::sin(x) + old::cos(x))))),
    ];
    for a in [core::f64::consts::PI, 20.0, 1e5, 1.6e6] {
        let xs = std::rc::Rc::new(args(a));
        let ys = xs.clone();
        cases.push((
            format!("throughput sin_cos, |x| <= {a}, new"),
            Box::new(move || throughput_ns(&xs, new::sin_cos)),
        ));
        cases.push((
            format!("throughput sin_cos, |x| <= {a}, old"),
            Box::new(move || throughput_ns(&ys, old::sin_cos)),
        ));
    }
    cases
}

fn main() {
    if std::env::args().any(|a| a == "--test" || a == "--list") {
        return; // `cargo test --all-targets` runs benches once; nothing to do
    }
    let cases = cases();
    let mut best = vec![f64::INFINITY; cases.len()];
    let mut cycle = f64::INFINITY;
    for _ in 0..ROUNDS {
        cycle = cycle.min(cycle_ns());
        for (b, (_, run)) in best.iter_mut().zip(&cases) {
            *b = b.min(run());
        }
    }
    println!(
        "core clock {:.2} GHz (dependent integer adds); best of {ROUNDS} rounds",
        1.0 / cycle
    );
    for ((name, _), ns) in cases.iter().zip(best) {
        println!("{name:<44} {ns:7.2} ns  {:6.1} cycles", ns / cycle);
    }
}
