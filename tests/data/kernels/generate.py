#!/usr/bin/env python3
"""Correctly rounded reference values for tests/kernels.rs, from mpmath at 80 digits or more.

Writes exp.txt, tanh.txt and sincos.txt here. One point per line:

    exp.txt:    x  y  e  d
    tanh.txt:   x  y  e  d  s  es  ds
    sincos.txt: x  y  e  d  c  ec  dc     (y for sin x, c for cos x)

x is the argument and y = RN(f(x)) the correctly rounded value, both as the bits of the
binary64 number (16 hex digits); e is the exponent of ulp(f(x)) (ulp = 2^e, with the binade
of the exact value, 2^-1074 for |f(x)| < 2^-1022); d = (f(x) - y)/ulp(f(x)), the exact
value's offset from y in ulps (|d| <= 1/2, 9 digits). For tanh, s, es, ds are the same for
the slope sech^2(x) = 1 - tanh^2(x); for sincos, c, ec, dc are the same for cos x. The
error of a computed value v in ulps of f(x) is then |(v - y)/2^e - d|, with no further
rounding worth the name.

tanh runs at 80 + |x| digits, so that 1 - |tanh x| ~ 2e^(-2|x|) is resolved.
Seeded: running it again gives the same files. Needs mpmath (pip install mpmath).
Run: python3 tests/data/kernels/generate.py
"""
import math
import os
import random
import struct

from mpmath import mp, mpf

mp.dps = 80
HERE = os.path.dirname(os.path.abspath(__file__))
MAX = mpf(2) ** 1024 * (1 - mpf(2) ** -53)   # f64::MAX
TWO = mpf(2)


def bits(x):
    return struct.unpack("<Q", struct.pack("<d", x))[0]


def from_bits(b):
    return struct.unpack("<d", struct.pack("<Q", b))[0]


def next_after(x, k):
    """The double k steps above x (k < 0: below), for finite x."""
    for _ in range(abs(k)):
        x = math.nextafter(x, math.inf if k > 0 else -math.inf)
    return x


def rn(v):
    """v rounded to the nearest double, ties to even (mpmath's float() does this, also for
    subnormals); +inf beyond MAX + ulp/2."""
    if abs(v) >= MAX + TWO ** 970:
        return math.copysign(math.inf, v)
    return float(v)


def ulp_exp(v):
    """e with ulp(v) = 2^e: the binade of the exact v."""
    v = abs(v)
    if v < TWO ** -1022:
        return -1074
    e = int(mp.floor(mp.log(v, 2)))
    while TWO ** e > v:
        e -= 1
    while TWO ** (e + 1) <= v:
        e += 1
    return e - 52


def entry(v):
    y = rn(v)
    e = ulp_exp(v)
    if math.isinf(y):
        d = 0.0
    else:
        d = float((v - mpf(y)) / TWO ** e)
    return "%016x %d %.9g" % (bits(y), e, d)


def exp_points(rng):
    pts = set()
    ln2n = math.log(2) / 128
    for _ in range(700):
        pts.add(rng.uniform(-745.2, 709.8))
    for _ in range(250):
        pts.add(rng.uniform(-1.0, 1.0))
    for _ in range(150):
        pts.add(rng.choice([-1, 1]) * 10 ** rng.uniform(-320, -3))
    for b in [0, 1, 2, 3, 0x000FFFFFFFFFFFFF, 0x0010000000000000]:
        pts.add(from_bits(b))
        pts.add(-from_bits(b))
    # the reduction's boundaries: x = (m + 1/2) ln2/128, where kd changes, +-1 and +-2 ulps
    for _ in range(100):
        m = rng.randint(-137700, 131000)
        x = (m + 0.5) * ln2n
        for k in (-2, -1, 0, 1, 2):
            pts.add(next_after(x, k))
    # k changes (j wraps): x = m ln2
    for m in list(range(-1075, 1025, 37)) + [-1, 1, 2]:
        x = m * math.log(2)
        for k in (-1, 0, 1):
            pts.add(next_after(x, k))
    # overflow, the subnormal threshold, the underflow to zero
    for x0, n in [(709.782712893384, 40), (-708.3964185322641, 40), (-745.1332191019411, 40),
                  (-745.1332191019412, 10)]:
        for k in range(-n, n + 1):
            pts.add(next_after(x0, k))
    for _ in range(250):
        pts.add(rng.uniform(-745.14, -708.39))   # subnormal results
    return sorted(p for p in pts if -745.2 <= p <= 709.9)


def tanh_points(rng):
    pts = set()
    for _ in range(600):
        pts.add(rng.uniform(-25.0, 25.0))
    for _ in range(350):
        pts.add(rng.choice([-1, 1]) * 10 ** rng.uniform(-320, 0))
    for _ in range(200):
        pts.add(rng.uniform(0.55, 0.7))
    for _ in range(300):
        pts.add(rng.uniform(0.25, 0.625))        # where the rational branch's error peaks
    for _ in range(150):
        pts.add(rng.uniform(0.625, 1.2))         # and the exponential branch's
    for k in range(-150, 151, 3):
        pts.add(next_after(0.625, k))
    for b in [1, 2, 0x000FFFFFFFFFFFFF, 0x0010000000000000]:
        pts.add(from_bits(b))
    for x0 in [2.0 ** -27, 2.0 ** -26, 1e-8]:
        for k in (-2, -1, 0, 1, 2):
            pts.add(next_after(x0, k))
    # where tanh crosses a power of two (its binades), and the ranges of tanh_rational_*.g
    for k in range(1, 12):
        x = float(mp.atanh(TWO ** -k))
        for j in (-3, -2, -1, 0, 1, 2, 3):
            pts.add(next_after(x, j))
    for x in [0.54931, 0.5, 0.2555, 0.12566]:
        for j in (-1, 0, 1):
            pts.add(next_after(x, j))
    for _ in range(60):
        pts.add(rng.uniform(19.0, 19.2))         # the last values below 1
    for _ in range(150):
        pts.add(rng.uniform(25.0, 400.0))
    for _ in range(60):
        pts.add(rng.uniform(350.0, 375.0))       # sech^2 down to its underflow
    pts |= {-x for x in list(pts)[:200]}
    return sorted(p for p in pts if abs(p) < 1e4)


def sincos_points(rng):
    """The kernel's domain |x| < 1024: random, typical joint angles, tiny and subnormal
    arguments, both sides of every seventh quadrant boundary (k + 1/2) pi/2 up to 1024, the doubles
    around every multiple k pi/2 (|k| <= 652, where sin or cos is smallest), and the closest
    approach of a double to a multiple of pi/2 in each binade (sincos.sollya's worst cases)."""
    pts = set()
    for _ in range(500):
        pts.add(rng.uniform(-1024.0, 1024.0))
    for _ in range(500):
        pts.add(rng.uniform(-7.0, 7.0))
    for _ in range(150):
        pts.add(rng.choice([-1, 1]) * 10 ** rng.uniform(-320, 0))
    for b in [1, 2, 0x000FFFFFFFFFFFFF, 0x0010000000000000]:
        pts.add(from_bits(b))
    for x0 in [2.0 ** -27, 2.0 ** -26, 1e-8, 0.7853981633974483, 1023.9999999999999]:
        for k in (-2, -1, 0, 1, 2):
            pts.add(next_after(x0, k))
    half_pi = mp.pi / 2
    for k in range(1, 653):
        near = float(k * half_pi)
        for j in (-1, 0, 1):
            pts.add(next_after(near, j))
        if k % 7 == 0:
            edge = float((k + mpf(1) / 2) * half_pi)
            for j in (-1, 0, 1):
                pts.add(next_after(edge, j))
    # the closest approach in each binade [2^e, 2^(e+1)), e = -1..9 (brute force over k)
    for e in range(-1, 10):
        best = None
        for k in range(1, 653):
            v = k * half_pi
            if not (TWO ** e <= v < TWO ** (e + 1)):
                continue
            x = float(v)
            for j in (-1, 0, 1):
                xj = next_after(x, j)
                d = abs(mpf(xj) - v)
                if TWO ** e <= xj < TWO ** (e + 1) and (best is None or d < best[0]):
                    best = (d, xj)
        if best:
            pts.add(best[1])
    pts |= {-x for x in list(pts)[:300]}
    return sorted(p for p in pts if abs(p) < 1024)


def main():
    rng = random.Random(20261214)
    with open(os.path.join(HERE, "exp.txt"), "w") as out:
        out.write("# x  RN(exp x)  e  d   (tests/data/kernels/generate.py; mpmath, 80 digits)\n")
        for x in exp_points(rng):
            out.write("%016x %s\n" % (bits(x), entry(mp.exp(mpf(x)))))
    with open(os.path.join(HERE, "tanh.txt"), "w") as out:
        out.write("# x  RN(tanh x)  e  d  RN(sech^2 x)  e  d   (generate.py; mpmath, 80 digits)\n")
        for x in tanh_points(rng):
            # 1 - |tanh x| is about 2 e^(-2|x|): enough digits to see it below 1.
            with mp.workdps(80 + int(abs(x))):
                t = mp.tanh(mpf(x))
                s = mp.sech(mpf(x)) ** 2
                out.write("%016x %s %s\n" % (bits(x), entry(t), entry(s)))
    rng = random.Random(20261215)
    with open(os.path.join(HERE, "sincos.txt"), "w") as out:
        out.write("# x  RN(sin x)  e  d  RN(cos x)  e  d   (generate.py; mpmath, 80 digits)\n")
        for x in sincos_points(rng):
            out.write("%016x %s %s\n" % (bits(x), entry(mp.sin(mpf(x))), entry(mp.cos(mpf(x)))))


if __name__ == "__main__":
    main()
