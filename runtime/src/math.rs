//! `sin` and `cos` for generated code: inlined, branchless for the joint
//! angles a model sees, pure Rust (`no_std`, no allocation, no panic), and
//! built for a short dependent chain from `x` to the result, since the
//! forward dynamics of a small model is latency-bound and starts with them.
//!
//! For `|x| < 2^17` (about 1.3e5) `x` is reduced by π/2 with a two-part
//! Cody-Waite constant and a rounded third part: `n = round(x·2/π)`,
//! `r = x - n·A` (exact), `y0 = r - n·B` with its exact rounding error `e`,
//! `y1 = e - n·C`; then the minimax polynomials of fdlibm's `__kernel_sin` and
//! `__kernel_cos` (same coefficients) are evaluated for `y0 + y1` in Estrin
//! form, and the quadrant picks one of them and its sign with bit
//! operations, not branches. `y0` is ready 6 flops after `x` (fdlibm's
//! three-round reduction and renormalisation: 12) and the polynomials take 9
//! more (fdlibm's Horner form: 12), so the chain is 15 flops plus the
//! quadrant's select, against 24 before session 8 (measured on Zen 5: about
//! 47 cycles for the pair, against 90; `cargo bench -p eomgen-runtime
//! --bench trig`).
//!
//! Every intermediate of the reduction and the kernels passes through
//! `scalar`, an identity that LLVM cannot see through. Without it LLVM's
//! SLP vectorizer packs the sine and cosine polynomials into `mulpd`/`addpd`
//! pairs, whose shuffles put about 13 cycles on the path of the pair (60
//! cycles instead of 47) and cost 15 % of throughput; the results are the
//! same bit for bit either way.
//!
//! Error of the reduction: with `A`, `B` on the grids 2^-34 and 2^-73 and
//! `|n| ≤ 83443 < 2^17`, `n·A`, `n·B` and `x - n·A` are exact (35-bit factors;
//! Sterbenz), and `r - n·B` is exact when `|r| < |n·B|` (the difference is
//! below `2|n|·2^-38.5 < 2^-20`, on the grid 2^-73), so `e` is exact
//! (Fast2Sum otherwise). What is left is `n·(π/2 - A - B - C)` (below
//! `|n|·2^-130.4`) and the roundings of `n·C` and `e - n·C` (below
//! `2^-53·|n|·2^-76.3` and `2^-106·|y0|`): at most `|n|·2^-127.9` in all.
//! In each binade of `|x| ≥ 1` the distance from a double to the nearest
//! multiple of π/2 is bounded below through the continued fraction of
//! `2^(52-e)·π/2` (e.g. 45.553093477052 is 6.2e-19 from 29·π/2), and that
//! bound is at least 2^58.9 times the error bound for the binade's largest
//! `n` (`runtime/benches/trig/reduction_bound.py`); below 1, `n` is 0 (exact)
//! or ±1 (`|y| > 0.57`). So the reduced argument's relative error is below
//! 2^-58.9, under 1/50 ulp in the result. `y1` is at most
//! `ulp(y0)/2 + 2^-60`, small enough for the kernels' first-order treatment
//! of the tail.
//!
//! For `2^17 ≤ |x| < 2^20·π/2` the reduction is that of the medium case of
//! fdlibm/musl `__rem_pio2` (three 33-bit parts, always run, branch-free),
//! inline on the other side of the range test, with the same kernels;
//! beyond, and for non-finite `x`, [`libm::sincos`], out of line. [`sin`],
//! [`cos`] and [`sin_cos`] of the same `x` run the same code in every range,
//! so they agree bit for bit, and inlined side by side the compiler computes
//! the shared work once (a first version called the medium range out of
//! line: two calls for `sin` and `cos`, 240 cycles against 97 before).
//!
//! The results are within 1 ulp of the correctly rounded value (the tests
//! compare with glibc and musl over millions of arguments, densest where the
//! reduction cancels and around the range limits); they may differ from
//! `libm`'s and `std`'s by 1 ulp. The sign of zero is kept
//! (`sin(-0.0) == -0.0`); NaN and ±∞ give NaN.
//!
//! Why not `f64::sin` / `f64::cos`: they need `std`, and LLVM turns the pair
//! into a call of glibc `sincos`, which clobbers every vector register and
//! branches on the argument's range (mispredicted for random joint angles).
//! Why no FMA: generated code is built for baseline x86-64, where `mul_add`
//! is a library call.

/// `round(x·2/π)` through the 2^52 trick: adding `1.5·2^52` leaves the
/// integer in the low mantissa bits (round to nearest, no conversion).
const TO_INT: f64 = 6755399441055744.0; // 1.5 * 2^52
/// 53 bits of 2/π.
const INV_PIO2: f64 = f64::from_bits(0x3FE4_5F30_6DC9_C883);

/// π/2 for the fast path: `PIO2_A` on the grid 2^-34 (35 bits; π/2's bits
/// 2^-35 to 2^-38 are zero, so `π/2 - PIO2_A < 2^-38.5`), `PIO2_B` the next
/// part on the grid 2^-73 (35 bits), `PIO2_C` the rest rounded to 53 bits
/// (`|π/2 - A - B - C| < 2^-130.4`). `n·A` and `n·B` are exact for `|n| < 2^18`.
const PIO2_A: f64 = f64::from_bits(0x3FF9_21FB_5444_0000);
const PIO2_B: f64 = f64::from_bits(0x3D86_8C23_4C4C_0000);
const PIO2_C: f64 = f64::from_bits(0x3B29_8A2E_0370_7345);
/// High word of 2^17: below it the fast path's reduction holds (|n| ≤ 83443).
const FAST_LIMIT_HI: u32 = 0x4100_0000;

/// π/2 for the medium path in three 33-bit parts and the tail of the last
/// one (fdlibm's `pio2_1`, `pio2_2`, `pio2_3`, `pio2_3t`): `k·PIO2_i` is exact
/// for `|k| < 2^20`.
const PIO2_1: f64 = f64::from_bits(0x3FF9_21FB_5440_0000);
const PIO2_2: f64 = f64::from_bits(0x3DD0_B461_1A60_0000);
const PIO2_3: f64 = f64::from_bits(0x3BA3_198A_2E00_0000);
const PIO2_3T: f64 = f64::from_bits(0x397B_839A_2520_49C1);
/// High word of `2^20·π/2`: fdlibm's limit of the medium case.
const MEDIUM_LIMIT_HI: u32 = 0x4139_21FB;

/// fdlibm `__kernel_sin` coefficients (public domain, SunPro).
const S1: f64 = f64::from_bits(0xBFC5_5555_5555_5549);
const S2: f64 = f64::from_bits(0x3F81_1111_1110_F8A6);
const S3: f64 = f64::from_bits(0xBF2A_01A0_19C1_61D5);
const S4: f64 = f64::from_bits(0x3EC7_1DE3_57B1_FE7D);
const S5: f64 = f64::from_bits(0xBE5A_E5E6_8A2B_9CEB);
const S6: f64 = f64::from_bits(0x3DE5_D93A_5ACF_D57C);
/// fdlibm `__kernel_cos` coefficients (public domain, SunPro).
const C1: f64 = f64::from_bits(0x3FA5_5555_5555_554C);
const C2: f64 = f64::from_bits(0xBF56_C16C_16C1_5177);
const C3: f64 = f64::from_bits(0x3EFA_01A0_19CB_1590);
const C4: f64 = f64::from_bits(0xBE92_7E4F_809C_52AD);
const C5: f64 = f64::from_bits(0x3E21_EE9E_BDB4_B1C4);
const C6: f64 = f64::from_bits(0xBDA8_FAE9_BE88_38D4);

/// The sine of `x` (radians), within 1 ulp.
#[inline(always)]
pub fn sin(x: f64) -> f64 {
    let fast = with_kernels(fast_reduce(x));
    if in_fast_range(x) { pick(fast, 0) } else { beyond_fast(x).0 }
}

/// The cosine of `x` (radians), within 1 ulp.
#[inline(always)]
pub fn cos(x: f64) -> f64 {
    let fast = with_kernels(fast_reduce(x));
    if in_fast_range(x) { pick(fast, 1) } else { beyond_fast(x).1 }
}

/// `(sin(x), cos(x))`, bit for bit the same as [`sin`] and [`cos`].
#[inline(always)]
pub fn sin_cos(x: f64) -> (f64, f64) {
    let fast = with_kernels(fast_reduce(x));
    if in_fast_range(x) { (pick(fast, 0), pick(fast, 1)) } else { beyond_fast(x) }
}

/// `|x| ≥ 2^17`: the three-part reduction inline (for a joint that spins
/// past 2^17 rad every call comes here, the range test still predicted, and
/// `sin` and `cos` of the angle share the work), beyond 2^20·π/2 and for NaN
/// and ±∞ `libm`, out of line.
#[inline(always)]
fn beyond_fast(x: f64) -> (f64, f64) {
    let r = with_kernels(medium_reduce(x));
    if in_medium_range(x) { (pick(r, 0), pick(r, 1)) } else { huge_sin_cos(x) }
}

/// The absolute value's high word (sign cleared).
#[inline(always)]
fn high_word(x: f64) -> u32 {
    (x.to_bits() >> 32) as u32 & 0x7FFF_FFFF
}

/// `|x| < 2^17` (false for NaN and ±∞: their high word is larger).
#[inline(always)]
fn in_fast_range(x: f64) -> bool {
    high_word(x) < FAST_LIMIT_HI
}

/// `|x| < 2^20·π/2` (false for NaN and ±∞).
#[inline(always)]
fn in_medium_range(x: f64) -> bool {
    high_word(x) < MEDIUM_LIMIT_HI
}

/// The kernels' results for the reduced argument and the quadrant `n mod 4`.
#[derive(Clone, Copy)]
struct Reduced {
    sin: f64,
    cos: f64,
    n: u64,
}

/// sin or cos (`shift` 0 or 1) of the original argument from the kernels:
/// quadrant `n + shift`; odd swaps sin and cos, 2 and 3 flip the sign. A
/// select of the bit patterns and an xor of the sign bit, no branch: LLVM
/// lowers a select of doubles on an integer condition to a branch, which
/// random angles mispredict; `select_unpredictable` of the bits compiles to a
/// `cmov` (measured: faster than a multiply-add with factors looked up by
/// the quadrant).
#[inline(always)]
fn pick(r: Reduced, shift: u64) -> f64 {
    let q = r.n.wrapping_add(shift);
    let v = core::hint::select_unpredictable(q & 1 == 0, r.sin.to_bits(), r.cos.to_bits());
    f64::from_bits(v ^ ((q & 2) << 62))
}

/// `n = round(x·2/π)` as a double and in the low bits of an integer (`n mod
/// 4` is right there: the 2^51 offset is a multiple of 4).
#[inline(always)]
fn quadrant(x: f64) -> (f64, u64) {
    let t = x * INV_PIO2 + TO_INT;
    (t - TO_INT, t.to_bits())
}

/// Both kernels for a reduced argument `(y0, y1, n)`.
#[inline(always)]
fn with_kernels((y0, y1, n): (f64, f64, u64)) -> Reduced {
    let (sin, cos) = kernels(y0, y1);
    Reduced { sin, cos, n }
}

/// Reduction of `|x| < 2^17` by π/2 to `y0 + y1` (|y| ≲ π/4) and `n`; the
/// error argument is in the module doc.
#[inline(always)]
fn fast_reduce(x: f64) -> (f64, f64, u64) {
    let (f_n, n) = quadrant(x);
    let f_n = scalar(f_n);
    let r = scalar(x - scalar(f_n * PIO2_A));
    let b = scalar(f_n * PIO2_B);
    let y0 = scalar(r - b);
    let e = scalar(scalar(r - y0) - b); // r - b == y0 + e
    let y1 = scalar(e - scalar(f_n * PIO2_C));
    (y0, y1, n)
}

/// sin and cos of `x + y` for |x| ≲ π/4, |y| ≲ ulp(x): fdlibm's
/// `__kernel_sin(x, y, 1)` and `__kernel_cos(x, y)` polynomials in Estrin
/// form: powers of `x` and pairs of coefficients computed side by side and
/// shared by both, so the depth is 9 flops for sin and 8 for cos (fdlibm's
/// Horner form: 12 and 11). The tail enters to first order as in fdlibm:
/// `y·(1 - x²/2)` and `-x·y`. Measured against mpmath, the largest errors
/// (|x| near π/4) are 0.78 ulp for sin and 0.76 for cos (fdlibm: 0.76, 0.76).
#[inline(always)]
fn kernels(x: f64, y: f64) -> (f64, f64) {
    let s = scalar;
    let z = s(x * x);
    let z2 = s(z * z);
    let hz = s(0.5 * z);
    // sin(x + y) = x - u, u = y·(x²/2 - 1) - S2·x⁵ - … - S6·x¹³ - S1·x³:
    // the largest term last, so that it is rounded once at its magnitude (as
    // in fdlibm; summing it earlier cost 0.06 ulp). `x - u` rather than
    // `x + …` so that sin(-0) is -0 (u is +0 there). Written out, without
    // the `s`: ((y (hz - 1) - x3 z S2) - x7 (S3 + z S4)) - x7 z2 (S5 + z S6).
    let x3 = s(z * x);
    let x7 = s(x3 * z2);
    let tail = s(s(y * s(hz - 1.0)) - s(s(x3 * z) * S2));
    let mid = s(x7 * s(S3 + s(z * S4)));
    let high = s(s(x7 * z2) * s(S5 + s(z * S6)));
    let small = s(s(tail - mid) - high);
    let u = s(small - s(x3 * S1));
    // cos(x + y) = w + ((1 - w) - hz + C1·z² + … + C6·z⁷ - x·y), w = 1 - hz
    // (fdlibm: `(1 - w) - hz` is the exact rounding error of `w`); `c` is
    // z2 (C1 + z C2) - x y, `d` is z2 z2 ((C3 + z C4) + z2 (C5 + z C6)).
    let w = s(1.0 - hz);
    let c = s(s(z2 * s(C1 + s(z * C2))) - s(x * y));
    let d = s(s(z2 * z2) * s(s(C3 + s(z * C4)) + s(z2 * s(C5 + s(z * C6)))));
    let cos = s(w + s(s(c + s(s(1.0 - w) - hz)) + d));
    (s(x - u), cos)
}

/// `x`, through an empty `asm!` on x86-64 with SSE2 (no instruction: the
/// value stays in its SSE register) that LLVM cannot see through, so that
/// the SLP vectorizer leaves the kernels scalar (module doc); the identity
/// on other targets (and on soft-float x86-64 such as `x86_64-unknown-none`,
/// which has no SSE registers).
#[inline(always)]
fn scalar(x: f64) -> f64 {
    #[cfg(all(target_arch = "x86_64", target_feature = "sse2"))]
    {
        let mut x = x;
        // SAFETY: the template is empty: no instruction, no memory, no stack,
        // no flags; `x` is read and written in place in an xmm register.
        unsafe { core::arch::asm!("/* {0} */", inout(xmm_reg) x, options(pure, nomem, nostack, preserves_flags)) };
        x
    }
    #[cfg(not(all(target_arch = "x86_64", target_feature = "sse2")))]
    x
}

/// `|x| ≥ 2^20·π/2` and NaN: out of line and cold, so that the inline code
/// stays compact.
#[cold]
#[inline(never)]
fn huge_sin_cos(x: f64) -> (f64, f64) {
    libm::sincos(x)
}

/// Reduction of `|x| < 2^20·π/2` as in fdlibm's medium case, whose second and
/// third round run only after a cancellation; here they always run, which
/// costs a few flops and no branch, and so the rounding error `e2` of the
/// second round, zero after a cancellation, is kept. `n·PIO2_i` is exact and
/// `x - n·PIO2_1` is exact (Sterbenz); `e2`, `e3` are the rounding errors of
/// the other two subtractions (Fast2Sum; when its magnitude condition fails
/// the subtraction is exact and the error term computes to 0).
#[inline(always)]
fn medium_reduce(x: f64) -> (f64, f64, u64) {
    let (f_n, n) = quadrant(x);
    let r1 = x - f_n * PIO2_1;
    let w2 = f_n * PIO2_2;
    let r2 = r1 - w2;
    let e2 = (r1 - r2) - w2; // r1 - w2 == r2 + e2
    let w3 = f_n * PIO2_3;
    let r3 = r2 - w3;
    let e3 = (r2 - r3) - w3; // r2 - w3 == r3 + e3
    let w = f_n * PIO2_3T - (e3 + e2); // x - n·π/2 ≈ r3 - w
    let y0 = r3 - w;
    let y1 = (r3 - y0) - w;
    (y0, y1, n)
}
