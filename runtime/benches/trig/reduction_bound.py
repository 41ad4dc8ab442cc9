#!/usr/bin/env python3
"""Error bound of the fast path's reduction in runtime/src/math.rs.

    python3 runtime/benches/trig/reduction_bound.py   (needs mpmath)

For |x| < 2^17 the reduced argument is y0 + y1 with an absolute error of at
most |n|*(|pi/2 - A - B - C| + 2^-52*C) (the module doc's argument). For each
binade [2^e, 2^(e+1)) this bounds |n| by the binade's largest n and |y| from
below by the best approximation of the second kind of 2^(52-e)*pi/2 (the
continued fraction's last convergent with denominator <= that n), and prints
the worst ratio: the reduced argument's relative error.
"""
import struct
from mpmath import mp, mpf, floor, pi, log

mp.dps = 300
PIO2 = pi / 2


def f64(bits):
    return mpf(struct.unpack('>d', struct.pack('>Q', bits))[0])


A, B, C = f64(0x3FF921FB54440000), f64(0x3D868C234C4C0000), f64(0x3B298A2E03707345)
LIMIT_EXP = 17


def min_distance(alpha, nmax):
    """min over 1 <= q <= nmax of |q*alpha - p| (p nearest): (q, distance)."""
    a, h0, h1, k0, k1, best = alpha, 0, 1, 1, 0, None
    while True:
        ai = int(floor(a))
        h0, h1, k0, k1 = h1, ai * h1 + h0, k1, ai * k1 + k0
        if k1 > nmax:
            return best
        best = (k1, abs(k1 * alpha - h1))
        a = 1 / (a - ai)


def main():
    delta = abs(PIO2 - A - B - C)
    print(f'pi/2 - A = 2^{float(log(PIO2 - A, 2)):.2f}, C = 2^{float(log(C, 2)):.2f}, '
          f'|pi/2 - A - B - C| = 2^{float(log(delta, 2)):.2f}')
    nmax_all = int(mp.nint(2**LIMIT_EXP * 2 / pi))
    worst = (0, None)
    for e in range(0, LIMIT_EXP):
        alpha = PIO2 * mpf(2)**(52 - e)
        nmax = min(int(floor(mpf(2)**53 / alpha)) + 1, nmax_all)
        q, d = min_distance(alpha, nmax)
        y = d * mpf(2)**(e - 52)
        rel = nmax * (delta + mpf(2)**-52 * C) / y
        print(f'[2^{e}, 2^{e + 1}): |n| <= {nmax}, |y| >= {float(y):.3e} (n = {q}), '
              f'relative error <= 2^{float(log(rel, 2)):.2f}')
        worst = max(worst, (rel, e), key=lambda w: w[0])
    print(f'worst: 2^{float(log(worst[0], 2)):.2f} (|n| <= {nmax_all} below 2^{LIMIT_EXP}; '
          f'products exact for |n| < 2^18)')


if __name__ == '__main__':
    main()
