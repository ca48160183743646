# obligation: F.tanh
# The exponential branch of src/kernels/tanh.rs (`tanh_core` for a >= 0.625), as written, for
# 0.625 <= a <= 373.5 (binary64, round to nearest, no FMA, same operation order). The kernel
# works scaled by 2^-k: e^(2a) = (hi + lo) 2^k from `exp_split`, I = 2^-k = i1 * i2 (k in
# [1, 1078]; i1, i2 normal powers of two), and
#
#   iota = i1 * i2;  d = hi + iota;  ed = (hi - d) + iota;  qs = 2 / d;  f = (qs * i1) * i2;
#   h = 1 - f;  eh = (1 - h) - f;  c = (f * (qs * 0.5)) * (ed + lo);  y = h + (eh + c)
#
# (qs * i1 is exact, so f = RN(qs * I), and iota = RN(I); 2 / d is the division the two
# branches share, its operands selected before it: the same IEEE division). z = h + (eh + c) is the sum
# before the last rounding; f is 2/(1 + e^(2a)) rounded, h + eh = 1 - f (Fast2Sum: Gappa
# bounds the difference, the first term of the decomposition below), and c
# corrects f for the neglected parts ed + lo of 1 + e^(2a).
#
# Claim: |z - Y| <= 2.924e-17 = 0.2634 * 2^-53 where Y = tanh(a) = 1 - 2I/(I + Et), Et the
# exact e^(2a) 2^-k; Y is in [0.5546, 1), where an ulp is 2^-53, so y is within
# 0.5 + 0.2634 = 0.764 ulp of tanh(a) (ulps.sollya). The cases on I: I is a power of two, and
# the division's rounding (the largest term) is 1/2 ulp of f = qs * I, which Gappa sees only
# when I is fixed; tanh_exp.g takes k = 1 ... 6 one by one, this script k >= 7 as one range,
# where |z - Y| <= 3.549e-18 is within the bound above. It is tanh_exp.g but for the goal
# (check.sh checks that the two files differ only there).
# Hypotheses: exp_eval.g on x = 2a (|(hi + lo - Et)/Et| <= 2.2896e-18, hi in [0.99, 2.02]);
# Et in [0.997, 2.006] and I/Et = e^(-2a) <= e^(-1.25) <= 0.28651 (exp.sollya);
# |lo| <= 2^-53 hi, and hi + lo = T + tp exactly (lo = (T - hi) + tp is the error of
# hi = RN(T + tp) by Fast2Sum, |T| >= |tp|: Dekker 1971, the one cited theorem here).
# For a > 373.5 the kernel returns its value at 373.5, which is 1 = RN(tanh(a)) (tested).

@rnd = float<ieee_64, ne>;

hi = rnd(hi_);
lo = rnd(lo_);
iota = rnd(I);
d rnd= hi + iota;
oe rnd= hi - d;
ed rnd= oe + iota;
qs rnd= 2 / d;
f rnd= qs * I;
h rnd= 1 - f;
oh rnd= 1 - h;
eh rnd= oh - f;
qh rnd= qs * 0.5;
fq rnd= f * qh;
el rnd= ed + lo;
c rnd= fq * el;
ehc rnd= eh + c;
z = h + ehc;
D = I + Et;
F = 2 * I / D;
Y = 1 - F;
dE = Et - hi - lo;
Mc = 2 * I * (ed + lo) / (d * d);
{ hi in [0.99, 2.02] /\ Et in [0.997, 2.006] /\ (hi + lo - Et) / Et in [-2.2896e-18, 2.2896e-18]
  /\ lo / hi in [-1b-53, 1b-53] /\ I / Et in [0, 0.28651]
  /\ I in [1b-1078, 1b-7]
  -> |z - Y| <= 3.549e-18 }

z - Y -> (h + eh - (1 - f)) + (ehc - (eh + c)) + (c - Mc) + 2 * I * (ed + lo) * (D - d) / (d * d * D)
         - (f - qs * I) - (qs - 2 / d) * I - 2 * I * (dE + (I - iota) - (ed - (hi + iota - d))) / (d * D);
oh - f -> ((1 - f) - h) + (oh - (1 - h));
h + eh - (1 - f) -> (eh - (oh - f)) + (oh - (1 - h));
oe + iota -> (oe - (hi - d)) - (d - (hi + iota));
ed - (hi + iota - d) -> (ed - (oe + iota)) + (oe - (hi - d));
D - d -> (ed + lo) + dE + (I - iota) - (ed - (hi + iota - d));
dE -> ((hi + lo - Et) / Et) * (-Et);
c - Mc -> (c - fq * el) + (fq - 2 * I / (d * d)) * el + 2 * I / (d * d) * (el - (ed + lo));
fq - 2 * I / (d * d) -> (fq - f * qh) + (f - qs * I) * qh + I * qs * (qh - qs * 0.5) + I * (qs - 2 / d) * (qs + 2 / d) * 0.5;
