//! The implementation of `eomgen_runtime::math` before session 8 (commit
//! bfcbaf7), verbatim but for this line and the module doc, for the side-by-side bench.
/// `round(x·2/π)` through the 2^52 trick: adding `1.5·2^52` leaves the
/// integer in the low mantissa bits (round to nearest, no conversion).
const TO_INT: f64 = 6755399441055744.0; // 1.5 * 2^52
/// 53 bits of 2/π.
const INV_PIO2: f64 = f64::from_bits(0x3FE4_5F30_6DC9_C883);
/// π/2 in three 33-bit parts and the tail of the last one (fdlibm's
/// `pio2_1`, `pio2_2`, `pio2_3`, `pio2_3t`): `k·PIO2_i` is exact for `|k| < 2^20`.
const PIO2_1: f64 = f64::from_bits(0x3FF9_21FB_5440_0000);
const PIO2_2: f64 = f64::from_bits(0x3DD0_B461_1A60_0000);
const PIO2_3: f64 = f64::from_bits(0x3BA3_198A_2E00_0000);
const PIO2_3T: f64 = f64::from_bits(0x397B_839A_2520_49C1);
/// High word of `2^20·π/2`: below it the fast path is exact enough
/// (fdlibm's limit of the medium case).
const FAST_LIMIT_HI: u32 = 0x4139_21FB;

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
    let fast = fast_sin_cos(x);
    if in_fast_range(x) {
        pick(fast, 0)
    } else {
        slow_sin(x)
    }
}

/// The cosine of `x` (radians), within 1 ulp.
#[inline(always)]
pub fn cos(x: f64) -> f64 {
    let fast = fast_sin_cos(x);
    if in_fast_range(x) {
        pick(fast, 1)
    } else {
        slow_cos(x)
    }
}

/// `(sin(x), cos(x))`, bit for bit the same as [`sin`] and [`cos`].
#[inline(always)]
pub fn sin_cos(x: f64) -> (f64, f64) {
    let fast = fast_sin_cos(x);
    if in_fast_range(x) {
        (pick(fast, 0), pick(fast, 1))
    } else {
        slow_sin_cos(x)
    }
}

/// `|x| < 2^20·π/2` (false for NaN and ±∞: their high word is larger).
#[inline(always)]
fn in_fast_range(x: f64) -> bool {
    ((x.to_bits() >> 32) as u32 & 0x7FFF_FFFF) < FAST_LIMIT_HI
}

/// The kernels' results for the reduced argument and the quadrant `n mod 4`.
/// Meaningless (but no panic) outside the fast range.
#[derive(Clone, Copy)]
struct Reduced {
    sin: f64,
    cos: f64,
    n: u64,
}

/// sin or cos (`shift` 0 or 1) of the original argument from the kernels:
/// quadrant `n + shift`; odd swaps sin and cos, 2 and 3 flip the sign. A
/// select and an xor of the sign bit, no branch.
#[inline(always)]
fn pick(r: Reduced, shift: u64) -> f64 {
    let q = r.n.wrapping_add(shift);
    let v = if q & 1 == 0 { r.sin } else { r.cos };
    f64::from_bits(v.to_bits() ^ ((q & 2) << 62))
}

/// Reduction of `x` by π/2 to `y0 + y1` (|y| ≲ π/4) and both kernels.
/// fdlibm's medium case runs its second and third round only after a
/// cancellation; here they always run, which costs a few flops and no branch,
/// and so the rounding error `e2` of the second round, zero after a
/// cancellation, is kept. `n·PIO2_i` is exact and `x - n·PIO2_1` is exact
/// (Sterbenz); `e2`, `e3` are the rounding errors of the other two
/// subtractions (Fast2Sum; when its magnitude condition fails the subtraction
/// is exact and the error term computes to 0).
#[inline(always)]
fn fast_sin_cos(x: f64) -> Reduced {
    let t = x * INV_PIO2 + TO_INT;
    let n = t.to_bits(); // low bits: n mod 4 (the 2^51 offset is a multiple of 4)
    let f_n = t - TO_INT;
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
    Reduced {
        sin: kernel_sin(y0, y1),
        cos: kernel_cos(y0, y1),
        n,
    }
}

/// fdlibm `__kernel_sin(x, y, 1)`: sin(x + y) for |x| ≲ π/4, |y| ≪ ulp(x).
#[inline(always)]
fn kernel_sin(x: f64, y: f64) -> f64 {
    let z = x * x;
    let w = z * z;
    let r = S2 + z * (S3 + z * S4) + z * w * (S5 + z * S6);
    let v = z * x;
    x - ((z * (0.5 * y - v * r) - y) - v * S1)
}

/// fdlibm `__kernel_cos(x, y)`: cos(x + y) for |x| ≲ π/4, |y| ≪ ulp(x).
#[inline(always)]
fn kernel_cos(x: f64, y: f64) -> f64 {
    let z = x * x;
    let w = z * z;
    let r = z * (C1 + z * (C2 + z * C3)) + w * w * (C4 + z * (C5 + z * C6));
    let hz = 0.5 * z;
    let w = 1.0 - hz;
    w + (((1.0 - w) - hz) + (z * r - x * y))
}

/// Out of line and cold, so that the fast path's code stays compact.
#[cold]
#[inline(never)]
fn slow_sin(x: f64) -> f64 {
    libm::sin(x)
}

#[cold]
#[inline(never)]
fn slow_cos(x: f64) -> f64 {
    libm::cos(x)
}

#[cold]
#[inline(never)]
fn slow_sin_cos(x: f64) -> (f64, f64) {
    libm::sincos(x)
}
