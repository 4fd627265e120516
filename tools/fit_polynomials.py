#!/usr/bin/env python3
"""Fits the polynomials of the exact op set's `ln` (LN_Q, src/exact/consts.rs), of the
inverse normal CDF (NORM_CENTRAL, NORM_TAIL, NORM_FAR_TAIL, src/sampling/dist/mod.rs) and of the
normal tail (NORM_Q, same file) and prints them with their worst error when the f32
coefficients are evaluated by Horner's rule in f32. Pure Python (math, struct), no packages.

ln(1 + f) = f + f^2 Q(f), f in [sqrt(1/2) - 1, sqrt(2) - 1], Q of degree 8 in powers of f.

Inverse normal: z = x g, x = 1 - 2 p', w = -ln(1 - x^2), g = sqrt(2) erfinv(x) / x; central
g(w) for w in [0, 5) in powers of w - 5/2, tails g(s), s = sqrt(w), in powers of s - 13/4 and
s - 25/4.

Normal tail: Q(x) = e^(-x^2/2) t P(s), t = 4/(4 + x), s = x/(4 + x), x in [0, 9.5] (s in
[0, 19/27]), P in powers of s - 3/8.
"""
import math
import struct


def f32(v):
    return struct.unpack("f", struct.pack("f", v))[0]


def erfinv(x, one_minus_x):
    """erf(y) = x by Newton, on erfc when x is near 1 (1 - x given without cancellation)."""
    d = lambda y: 2.0 / math.sqrt(math.pi) * math.exp(-y * y)
    if x < 0.5:
        y = x * math.sqrt(math.pi) / 2.0
        for _ in range(60):
            y -= (math.erf(y) - x) / d(y)
        return y
    y = math.sqrt(-math.log(one_minus_x))
    for _ in range(200):
        step = (math.erfc(y) - one_minus_x) / -d(y)
        y -= step
        if abs(step) < 1e-17 * y:
            break
    return y


def g_of_w(w):
    x = math.sqrt(-math.expm1(-w))
    if x == 0.0:
        return math.sqrt(math.pi / 2.0)
    return math.sqrt(2.0) * erfinv(x, math.exp(-w) / (1.0 + x)) / x


def fit(f, a, b, degree, mid):
    """Chebyshev interpolant of f on [a, b], as powers of (v - mid)."""
    n = degree + 1
    t_nodes = [math.cos(math.pi * (k + 0.5) / n) for k in range(n)]
    fv = [f((a + b) / 2 + (b - a) / 2 * t) for t in t_nodes]
    cheb = [2.0 / n * sum(fv[k] * math.cos(math.pi * j * (k + 0.5) / n) for k in range(n))
            for j in range(n)]
    cheb[0] /= 2.0
    # T_j(t) as powers of t, t = (v - c) / h.
    powers = [[1.0], [0.0, 1.0]]
    for j in range(2, n):
        nxt = [0.0] * (j + 1)
        for i, v in enumerate(powers[j - 1]):
            nxt[i + 1] += 2.0 * v
        for i, v in enumerate(powers[j - 2]):
            nxt[i] -= v
        powers.append(nxt)
    c, h = (a + b) / 2.0, (b - a) / 2.0
    mono = [0.0] * n
    for j in range(n):
        for i, v in enumerate(powers[j]):
            mono[i] += cheb[j] * v / h**i
    # Re-expand from powers of (v - c) to powers of (v - mid).
    shift = mid - c
    out = [0.0] * n
    for i, ci in enumerate(mono):
        for k in range(i + 1):
            out[k] += ci * math.comb(i, k) * shift ** (i - k)
    return [f32(v) for v in out]


def horner_f32(cs, u):
    acc = cs[-1]
    for ci in reversed(cs[:-1]):
        acc = f32(f32(acc * u) + ci)
    return acc


def report(name, f, a, b, degree, mid):
    cs = fit(f, a, b, degree, mid)
    worst = max(abs(horner_f32(cs, f32(v - mid)) / f(v) - 1.0)
                for v in (a + (b - a) * i / 4000 for i in range(4001)))
    print(f"{name} (degree {degree}, worst relative error {worst:.2e}):")
    print("  " + ", ".join(repr(c) for c in cs))


def ln_q(f):
    if abs(f) < 1e-4:
        return -0.5 + f / 3.0 - f * f / 4.0 + f**3 / 5.0
    return (math.log1p(f) - f) / (f * f)


def report_ln():
    """Q, and the worst ulp error of the f32 ln built on it for several exponents."""
    cs = fit(ln_q, math.sqrt(0.5) - 1.0, math.sqrt(2.0) - 1.0, 8, 0.0)
    ln2_hi = struct.unpack("f", struct.pack("I", 0x3F317200))[0]
    ln2_lo = f32(math.log(2.0) - ln2_hi)
    worst = 0.0
    for e in [0, 1, -1, 5, -20, 60, -126]:
        for i in range(20001):
            m = f32(math.sqrt(0.5) + (math.sqrt(2.0) - math.sqrt(0.5)) * i / 20000)
            f = f32(m - 1.0)
            lnm = f32(f32(f32(f * f) * horner_f32(cs, f)) + f)
            y = f32(f32(e * ln2_hi) + f32(f32(e * ln2_lo) + lnm))
            ref = e * math.log(2.0) + math.log(m)
            if ref != 0.0:
                ulp = 2.0 ** (math.frexp(abs(ref))[1] - 24)
                worst = max(worst, abs(y - ref) / ulp)
    print(f"LN_Q (degree 8, worst error of ln {worst:.2f} ulp):")
    print("  " + ", ".join(repr(c) for c in cs))


report_ln()
report("NORM_CENTRAL", g_of_w, 0.0, 5.0, 10, 2.5)
report("NORM_TAIL", lambda s: g_of_w(s * s), math.sqrt(5.0), 4.25, 9, 3.25)
report("NORM_FAR_TAIL", lambda s: g_of_w(s * s), 4.25, 8.3, 8, 6.25)


def tail_p(s):
    x = 4.0 * s / (1.0 - s)
    return 0.5 * math.erfc(x / math.sqrt(2.0)) * math.exp(0.5 * x * x) / (1.0 - s)


report("NORM_Q", tail_p, 0.0, 9.5 / 13.5, 10, 0.375)
