# obligation: F.tanh
# The rational branch of src/kernels/tanh.rs (`tanh_core` for a < 0.625; the same expression
# as the first branch of stable_tanh before issue 15), as written: binary64, round to
# nearest, no FMA.
#
#   s = a * a;  p = (s * P0 + P1) * s + P2;  q = ((s + Q0) * s + Q1) * s + Q2;
#   y = a + a * (s * p / q);         (z = a + m, m = a * (s * p / q), is the sum before rounding)
#
# (In the kernel, (s * p) / q is the division the two branches share: its operands are
# selected before it, so it is the same IEEE division.)
#
# Range 5 of 5 (tanh_rational_1.g ... _5.g differ only in this range, its bound and its
# split; check.sh checks that the rest is identical): for every double a in [1b-1074, 0.12566],
# |z - Y| <= 7.99e-18 |Y|, Y = tanh(a); tanh(a) below 0.1250023: any binade.
# ulps.sollya turns the five bounds into ulps of tanh(a): at most 0.985 ulp on (0, 0.625]
# (a = 0 gives 0 exactly; negative a by oddness). Hypothesis: |R(a)/Y - 1| <= 4.901e-18 for
# the exact rational R (tanh_rational.sollya).

@rnd = float<ieee_64, ne>;

P0 = -8686535570190155b-53;        # P[0] = -0.964_399_179_425_052_3
P1 = -6986752386820141b-46;        # P[1] = -99.287_723_100_191_85
P2 = -7101471536973155b-42;        # P[2] = -1_614.687_684_417_084_5
Q0 = 3969208072015299b-45;         # Q[0] = 112.811_678_491_632_93
Q1 = 2457945479224061b-40;         # Q[1] = 2_235.488_390_601_004_5
Q2 = 1331525913182467b-38;         # Q[2] = 4_844.063_053_251_255

a = rnd(a_);
s rnd= a * a;
p rnd= (s * P0 + P1) * s + P2;
q rnd= ((s + Q0) * s + Q1) * s + Q2;
w rnd= s * p / q;
m rnd= a * w;
z = a + m;

Ms = a * a;
Mp = (Ms * P0 + P1) * Ms + P2;
Mq = ((Ms + Q0) * Ms + Q1) * Ms + Q2;
Mw = Ms * Mp / Mq;
R = a + a * Mw;

{ a in [1b-1074, 0.12566] /\ (R - Y) / Y in [-4.901e-18, 4.901e-18]
  -> |(z - Y) / Y| <= 7.99e-18 }

(z - Y) / Y -> (z - R) / R * (R / Y) + (R - Y) / Y;
R / Y -> 1 + (R - Y) / Y;
(z - R) / R -> ((m - a * w) / a + (w - Mw)) / (1 + Mw);
$ a in (1b-600, 1b-300, 1b-100, 1b-27, 1b-26, 1b-25, 1b-24, 1b-23, 1b-22, 1b-21, 1b-20, 1b-19,
         1b-18, 1b-17, 1b-16, 1b-15, 1b-14, 1b-13, 1b-12, 1b-11, 1b-10, 1b-9, 1b-8, 1b-7, 1b-6,
         1b-5, 1b-4);
