//! `eomgen_runtime::math::{sin, cos, sin_cos}` against glibc (`f64::sin`,
//! `f64::cos`) and musl (`libm`): at most 1 ulp apart over millions of
//! arguments in every range generated code meets, and the special values.

use eomgen_runtime::math;

/// The distance of `a` and `b` in units in the last place, counted through
/// the bit patterns (consecutive doubles are consecutive integers once the
/// sign-magnitude encoding is made monotonic). `None` when either is NaN, so
/// that a NaN never passes a comparison.
fn ulps(a: f64, b: f64) -> Option<u64> {
    if a.is_nan() || b.is_nan() {
        return None;
    }
    let key = |x: f64| {
        let bits = x.to_bits() as i64;
        if bits < 0 { -(bits & i64::MAX) } else { bits }
    };
    Some(key(a).abs_diff(key(b)))
}

/// splitmix64: reproducible arguments without a dependency.
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }
    /// Uniform in `[-a, a]`.
    fn uniform(&mut self, a: f64) -> f64 {
        let u = (self.next() >> 11) as f64 / (1u64 << 53) as f64;
        a * (2.0 * u - 1.0)
    }
}

/// Compares `sin`, `cos` and `sin_cos` with std and libm over `xs`: panics
/// naming the first argument more than 1 ulp off (or NaN), or when more than
/// [`MAX_OFF_RATE`] of the results differ from glibc's; returns that fraction.
fn check_all(range: &str, xs: impl Iterator<Item = f64>) -> f64 {
    let mut off = 0u64;
    let mut count = 0u64;
    for x in xs {
        let (s, c) = (math::sin(x), math::cos(x));
        let (s2, c2) = math::sin_cos(x);
        assert!(s.to_bits() == s2.to_bits() && c.to_bits() == c2.to_bits(), "{range}: sin_cos({x:e}) != (sin, cos)");
        for (name, got, refs) in [("sin", s, [x.sin(), libm::sin(x)]), ("cos", c, [x.cos(), libm::cos(x)])] {
            for want in refs {
                let d = ulps(got, want);
                assert!(d.is_some_and(|d| d <= 1), "{range}: {name}({x:e} = {:#x}) = {got:e}, reference {want:e} ({d:?} ulp)", x.to_bits());
            }
            off += u64::from(got.to_bits() != refs[0].to_bits());
        }
        count += 1;
    }
    assert!(count > 0, "{range}: no arguments");
    let rate = off as f64 / (2 * count) as f64;
    println!("{range}: {count} arguments, {rate:.2e} of the results 1 ulp from glibc");
    // musl itself differs from glibc in about 3 % of the results (fallback
    // range); a reduction that loses half an ulp (e.g. without `e2`) in 15 %.
    assert!(rate <= MAX_OFF_RATE, "{range}: {rate:.2e} of the results differ from glibc");
    rate
}

fn uniform(seed: u64, a: f64, n: usize) -> impl Iterator<Item = f64> {
    let mut rng = Rng(seed);
    (0..n).map(move |_| rng.uniform(a))
}

const N: usize = 1_000_000;
const MAX_OFF_RATE: f64 = 0.05;

#[test]
fn uniform_ranges_within_one_ulp() {
    for (i, a) in [core::f64::consts::FRAC_PI_4, 4.0, 100.0, 1e5, 1.6e6].into_iter().enumerate() {
        check_all(&format!("[-{a}, {a}]"), uniform(i as u64 + 1, a, N));
    }
}

/// Random doubles of every binade below 2^24 (all three paths) (uniform in
/// the exponent, so small magnitudes get as many samples as large ones).
#[test]
fn log_uniform_within_one_ulp() {
    let mut rng = Rng(7);
    let xs = (0..N).map(move |_| {
        let e = (rng.next() % 1100) as i32 - 1075; // 2^-1075 .. 2^24
        let m = 1.0 + (rng.next() >> 12) as f64 / (1u64 << 52) as f64;
        let sign = if rng.next() & 1 == 0 { 1.0 } else { -1.0 };
        sign * m * 2f64.powi(e)
    });
    check_all("log-uniform", xs);
}

/// Where the reduction cancels: the doubles around `k·π/2` (a few ulps
/// either side), for every small `k` and random `k` up to 2^20 (both reductions).
#[test]
fn near_multiples_of_pi_over_2_within_one_ulp() {
    let mut rng = Rng(11);
    let ks = (1..=4096i64).chain((0..60_000).map(move |_| (rng.next() % (1 << 20)) as i64));
    let xs = ks.flat_map(|k| {
        let x = k as f64 * core::f64::consts::FRAC_PI_2;
        (-8i64..=8).flat_map(move |d| {
            let y = f64::from_bits((x.to_bits() as i64 + d) as u64);
            [y, -y]
        })
    });
    check_all("near k·π/2", xs);
}

/// The hardest cases of the reduction that [`HARD`] lists, and their neighbours.
#[test]
fn hard_reductions_within_one_ulp() {
    let xs = HARD.iter().flat_map(|&b| {
        (-2i64..=2).flat_map(move |d| {
            let y = f64::from_bits((b as i64 + d) as u64);
            [y, -y]
        })
    });
    check_all("hard", xs);
}

/// Tiny and subnormal arguments: sin(x) == x and cos(x) == 1 exactly.
#[test]
fn tiny_and_subnormal() {
    let mut rng = Rng(13);
    for _ in 0..N / 10 {
        let bits = rng.next() % 0x3E40_0000_0000_0000; // below 2^-27
        for x in [f64::from_bits(bits), -f64::from_bits(bits)] {
            assert_eq!(math::sin(x).to_bits(), x.to_bits(), "sin({x:e})");
            assert_eq!(math::cos(x).to_bits(), 1f64.to_bits(), "cos({x:e})");
        }
    }
    check_all("subnormal", (1..100_000u64).map(f64::from_bits));
}

/// The fast path's limit 2^17, where its two-part reduction hands over to the
/// three-part one: the doubles right around it, the largest `n` below it
/// (83443) and the multiples of π/2 either side, dense.
#[test]
fn fast_limit_within_one_ulp() {
    let limit = 131072f64;
    let around = (-20_000i64..20_000).map(|d| f64::from_bits((limit.to_bits() as i64 + d) as u64));
    check_all("2^17 ± 20000 ulp", around.flat_map(|y| [y, -y]));
    let mut rng = Rng(23);
    check_all("2^17 ± 4", (0..N / 4).map(move |_| limit + rng.uniform(4.0)));
    let ks = 83_420i64..83_470; // k·π/2 from 131036 to 131114
    let xs = ks.flat_map(|k| {
        let x = k as f64 * core::f64::consts::FRAC_PI_2;
        (-200i64..=200).map(move |d| f64::from_bits((x.to_bits() as i64 + d) as u64))
    });
    check_all("near k·π/2 around 2^17", xs);
}

/// Between 2^17 and 2^20·π/2 the three-part reduction, out of line.
#[test]
fn medium_range_within_one_ulp() {
    let mut rng = Rng(29);
    let xs = (0..N / 2).map(move |_| {
        let x = rng.uniform(1_647_000.0);
        if x.abs() < 131072.0 { x.signum() * (131072.0 + x.abs()) } else { x }
    });
    check_all("medium", xs);
}

/// Beyond 2^20·π/2 `libm` takes over (and agrees with glibc).
#[test]
fn fallback_range_within_one_ulp() {
    let mut rng = Rng(17);
    let xs = (0..N / 10).map(move |_| {
        let e = 21 + (rng.next() % 1000) as i32; // 2^21 .. 2^1021
        let m = 1.0 + (rng.next() >> 12) as f64 / (1u64 << 52) as f64;
        m * 2f64.powi(e)
    });
    check_all("fallback", xs);
    // The medium range's limit 2^20·π/2, both sides.
    let limit = f64::from_bits(0x4139_21FB_0000_0000);
    check_all("limit", (-1000i64..1000).map(|d| f64::from_bits((limit.to_bits() as i64 + d * 1_000_000) as u64)));
    check_all("max", [f64::MAX, -f64::MAX, 1e300, 1e22].into_iter());
}

#[test]
fn special_values() {
    assert_eq!(math::sin(0.0).to_bits(), 0f64.to_bits());
    assert_eq!(math::sin(-0.0).to_bits(), (-0f64).to_bits());
    assert_eq!(math::sin_cos(-0.0).0.to_bits(), (-0f64).to_bits());
    assert_eq!(math::cos(0.0), 1.0);
    assert_eq!(math::cos(-0.0), 1.0);
    for x in [f64::NAN, -f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
        assert!(math::sin(x).is_nan() && math::cos(x).is_nan(), "{x}");
        let (s, c) = math::sin_cos(x);
        assert!(s.is_nan() && c.is_nan(), "{x}");
    }
    // Odd and even.
    for x in uniform(19, 10.0, 10_000) {
        assert_eq!(math::sin(-x).to_bits(), (-math::sin(x)).to_bits(), "sin(-{x})");
        assert_eq!(math::cos(-x).to_bits(), math::cos(x).to_bits(), "cos(-{x})");
    }
}

#[test]
fn ulps_counts_and_rejects_nan() {
    assert_eq!(ulps(1.0, 1.0), Some(0));
    assert_eq!(ulps(1.0, f64::from_bits(1f64.to_bits() + 1)), Some(1));
    assert_eq!(ulps(0.0, -0.0), Some(0));
    assert_eq!(ulps(f64::from_bits(1), -f64::from_bits(1)), Some(2));
    assert_eq!(ulps(f64::NAN, f64::NAN), None);
    assert_eq!(ulps(1.0, f64::NAN), None);
}

/// Bit patterns of doubles below 2^20·π/2 close to a multiple of π/2 (the
/// three closest, relative to x, of each binade from 1 to 2^20 among the
/// candidates a continued-fraction search of 2^e·2/π finds; π to 120 digits
/// by Machin's formula, exact rational arithmetic).
const HARD: &[u64] = &[
    0x3FF921FB54442D18, // 1.5707963267948966: |x - k·π/2| = 6.1e-17
    0x3FF921FB54442D19, // 1.5707963267948968: |x - k·π/2| = 1.6e-16
    0x3FF921FB54442D17, // 1.5707963267948963: |x - k·π/2| = 2.8e-16
    0x400921FB54442D18, // 3.141592653589793: |x - k·π/2| = 1.2e-16
    0x4012D97C7F3321D2, // 4.71238898038469: |x - k·π/2| = 1.8e-16
    0x401921FB54442D18, // 6.283185307179586: |x - k·π/2| = 2.4e-16
    0x401F6A7A2955385E, // 7.853981633974483: |x - k·π/2| = 3.1e-16
    0x4022D97C7F3321D2, // 9.42477796076938: |x - k·π/2| = 3.7e-16
    0x4025FDBBE9BBA775, // 10.995574287564276: |x - k·π/2| = 4.3e-16
    0x402921FB54442D18, // 12.566370614359172: |x - k·π/2| = 4.9e-16
    0x403DD85A7410F58D, // 29.845130209103036: |x - k·π/2| = 6.1e-16
    0x403AB41B09886FEA, // 26.703537555513243: |x - k·π/2| = 7.4e-16
    0x40378FDB9EFFEA47, // 23.56194490192345: |x - k·π/2| = 8.6e-16
    0x4046C6CBC45DC8DE, // 45.553093477052: |x - k·π/2| = 6.2e-19
    0x4049EB0B2EE64E81, // 51.83627878423159: |x - k·π/2| = 2.4e-16
    0x4043A28C59D5433B, // 39.269908169872416: |x - k·π/2| = 2.5e-16
    0x4056C6CBC45DC8DE, // 91.106186954104: |x - k·π/2| = 1.2e-18
    0x405F05F23C0427AA, // 124.09290981679683: |x - k·π/2| = 4.9e-16
    0x4059EB0B2EE64E81, // 103.67255756846318: |x - k·π/2| = 4.9e-16
    0x4066C6CBC45DC8DE, // 182.212373908208: |x - k·π/2| = 2.5e-18
    0x406E0A9E6AB97DE7, // 240.33183799961918: |x - k·π/2| = 4.9e-16
    0x406AE65F0030F844, // 215.19909677090084: |x - k·π/2| = 4.9e-16
    0x4076C6CBC45DC8DE, // 364.424747816416: |x - k·π/2| = 5.0e-18
    0x4078D69562476091, // 397.41147067910885: |x - k·π/2| = 5.0e-16
    0x4074B7022674312B, // 331.4380249537232: |x - k·π/2| = 4.9e-16
    0x4086C6CBC45DC8DE, // 728.849495632832: |x - k·π/2| = 9.9e-18
    0x408D8063846A06EF, // 944.0485924037329: |x - k·π/2| = 5.0e-16
    0x408B7099E6806F3C, // 878.0751466783472: |x - k·π/2| = 4.8e-16
    0x4096C6CBC45DC8DE, // 1457.698991265664: |x - k·π/2| = 2.0e-17
    0x409FD54A957B5A1E, // 2037.322835852981: |x - k·π/2| = 5.2e-16
    0x40991BB2D56F1C0D, // 1606.9246423111792: |x - k·π/2| = 4.7e-16
    0x40A6C6CBC45DC8DE, // 2915.397982531328: |x - k·π/2| = 4.0e-17
    0x40ADA2F23DFDE4AD, // 3793.4731292096753: |x - k·π/2| = 4.4e-16
    0x40AB4E0B2CEC917E, // 3495.021827118645: |x - k·π/2| = 5.4e-16
    0x40B6C6CBC45DC8DE, // 5830.795965062656: |x - k·π/2| = 7.9e-17
    0x40BFE691F24548FD, // 8166.5701030066675: |x - k·π/2| = 3.8e-16
    0x40B4832C1016648E, // 5251.172120475339: |x - k·π/2| = 4.2e-16
    0x40C6C6CBC45DC8DE, // 11661.591930125313: |x - k·π/2| = 1.6e-16
    0x40C5A4FBEA3A16B6, // 11081.968085537996: |x - k·π/2| = 3.4e-16
    0x40CFE691F24548FD, // 16333.140206013335: |x - k·π/2| = 7.6e-16
    0x40D635E3D74BEFCA, // 22743.560015663308: |x - k·π/2| = 1.8e-16
    0x40D6C6CBC45DC8DE, // 23323.183860250625: |x - k·π/2| = 3.2e-16
    0x40D5A4FBEA3A16B6, // 22163.93617107599: |x - k·π/2| = 6.8e-16
    0x40E67E57CDD4DC54, // 46066.74387591393: |x - k·π/2| = 1.4e-16
    0x40E635E3D74BEFCA, // 45487.120031326616: |x - k·π/2| = 3.6e-16
    0x40E6C6CBC45DC8DE, // 46646.36772050125: |x - k·π/2| = 6.3e-16
    0x40F65A1DD290660F, // 91553.86390724055: |x - k·π/2| = 2.3e-16
    0x40F67E57CDD4DC54, // 92133.48775182787: |x - k·π/2| = 2.7e-16
    0x40F635E3D74BEFCA, // 90974.24006265323: |x - k·π/2| = 7.2e-16
    0x410BF9B3C6059D24, // 229174.47169039503: |x - k·π/2| = 3.2e-16
    0x41065A1DD290660F, // 183107.7278144811: |x - k·π/2| = 4.5e-16
    0x4100DEC1DA5FA53F, // 138200.2316277418: |x - k·π/2| = 4.1e-16
    0x41139C6FD67805A7, // 321307.9594422229: |x - k·π/2| = 4.4e-17
    0x41193C05C9ED3CBC, // 413441.44719405076: |x - k·π/2| = 2.3e-16
    0x411EDB9BBD6273D1, // 505574.93494587863: |x - k·π/2| = 5.0e-16
    0x41239C6FD67805A7, // 642615.9188844458: |x - k·π/2| = 8.9e-17
    0x412A9ADCC7F96CF0, // 871790.3905748408: |x - k·π/2| = 4.0e-16
    0x41293C05C9ED3CBC, // 826882.8943881015: |x - k·π/2| = 4.6e-16
    0x41339C6FD67805A7, // 1285231.8377688916: |x - k·π/2| = 1.8e-16
];
