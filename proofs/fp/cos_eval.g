# obligation: F.sincos
# The cosine polynomial of src/kernels/sincos.rs (`kernel`), as written (binary64, round to
# nearest, no FMA, same operation order):
#
#   z = rh * rh;
#   c = K4 + z * (K6 + z * (K8 + z * (K10 + z * (K12 + z * K14))));
#   hz = z * 0.5;  w = 1 - hz;
#   a = (z * rh) * s;                                  (s: the sine's polynomial, sin_eval.g)
#   cos = w + (((1 - w) - hz) + ((z * z) * c - (rh + a) * rl));   (zc = w + h, the sum
#                                                                  before its last rounding)
#
# ((1 - w) - hz is w's rounding error, up to its own rounding: Gappa bounds that, no exactness
# is assumed.)
#
# Claim: |zc - Cr| <= 3.84e-17 (0.3459 * 2^-53), where Cr = cos(r*) is the exact cosine of the
# exact reduced argument r* = rh + rl + delta, for every double rh with
# 2^-61 <= |rh| <= 0.78541; Cr is in [0.70709, 1), where an ulp is 2^-53, so cos is within
# 0.5 + 0.3459 = 0.846 ulp of cos(r*) (ulps.sollya). The largest term is z's rounding,
# carried into 1 - z/2 (2^-55).
# Hypotheses, each certified elsewhere (as in sin_eval.g):
#   - rl = rho1 rh + rho2, |rho1| <= 2^-52, |rho2| <= 2^-77; delta = delta1 rh + delta2,
#     |delta1| <= 2^-105, |delta2| <= 2^-129 (sincos_reduction.g);
#   - Ch = cos(rh): |(Pc - Ch)/Ch| <= 5.7e-20 for Pc = 1 - rh^2/2 + K4 rh^4 + ... + K14 rh^14,
#     Ch in [0.70709, 1]; Sh = sin(rh) = sg rh with sg in [0.9, 1], and |(Ps - Sh)/Sh| <=
#     3.98e-18 for the sine's polynomial Ps (sincos.sollya);
#   - Taylor's theorem at rh: with d = rl + delta, Cr = Ch - d Sh + q3 d^2, |q3| <= 1/2.
# |rh| < 2^-61 happens only for kd = 0, where rl = delta = 0: then cos = 1, which is cos(rh)
# correctly rounded (1 - rh^2/2 > 1 - 2^-123). By symmetry (every operation is even in
# (rh, rl)) rh > 0 suffices.

@rnd = float<ieee_64, ne>;

S3 = -750599937895081b-52;         # -0.1666666666666663
S5 = 150119987578811b-54;          # 8.333333333321924e-3
S7 = -3660068266415549b-64;        # -1.984126982946496e-4
S9 = 6506786701592277b-71;         # 2.755731358502397e-6
S11 = -1892780611680757b-76;       # -2.5050742812777328e-8
S13 = 6149457442584691b-85;        # 1.5895974919456187e-10
K4 = 6004799503160651b-57;         # 4.1666666666666595e-2
K6 = -800639933753859b-59;         # -1.3888888888873348e-3
K8 = 3660068266736801b-67;         # 2.480158728900809e-5
K10 = -5205429481038861b-74;       # -2.755731421905481e-7
K12 = 5047435921913247b-81;        # 2.087570568855178e-9
K14 = -7030734871273077b-89;       # -1.1358764799839055e-11

rh = rnd(rh_);
rl = rho1 * rh + rho2;
z rnd= rh * rh;
s rnd= S3 + z * (S5 + z * (S7 + z * (S9 + z * (S11 + z * S13))));
zr rnd= z * rh;
a rnd= zr * s;
sa rnd= rh + a;
c rnd= K4 + z * (K6 + z * (K8 + z * (K10 + z * (K12 + z * K14))));
hz rnd= z * 0.5;
w rnd= 1 - hz;
o rnd= 1 - w;
e1 rnd= o - hz;
zz rnd= z * z;
m rnd= zz * c;
p rnd= sa * rl;
g rnd= m - p;
h rnd= e1 + g;
zc = w + h;

Z = rh * rh;
Mc = K4 + Z * (K6 + Z * (K8 + Z * (K10 + Z * (K12 + Z * K14))));
Pc = 1 - Z * 0.5 + (Z * Z) * Mc;
Ms = S3 + Z * (S5 + Z * (S7 + Z * (S9 + Z * (S11 + Z * S13))));
Ps = rh + (Z * rh) * Ms;
Mzc = Pc - Ps * rl;
delta = delta1 * rh + delta2;
d = rl + delta;
Sh = sg * rh;
Cr = Ch - d * Sh + q3 * (d * d);

{ rh in [1b-61, 0.78541]
  /\ rho1 in [-1b-52, 1b-52] /\ rho2 in [-1b-77, 1b-77]
  /\ delta1 in [-1b-105, 1b-105] /\ delta2 in [-1b-129, 1b-129]
  /\ (Pc - Ch) / Ch in [-5.7e-20, 5.7e-20] /\ Ch in [0.70709, 1] /\ sg in [0.9, 1]
  /\ (Ps - Sh) / Sh in [-3.98e-18, 3.98e-18]
  /\ q3 in [-0.5, 0.5]
  -> |zc - Cr| <= 3.84e-17 }

zc - Cr -> (zc - Mzc) + ((Pc - Ch) / Ch) * Ch - rl * ((Ps - Sh) / Sh) * Sh + delta * Sh - q3 * (d * d);
zc - Mzc -> (h - (e1 + g)) + (e1 - (o - hz)) + (o - (1 - w)) - (hz - Z * 0.5) + (g - (m - p)) + (m - zz * c) + (zz * c - Z * Z * Mc) - ((p - sa * rl) + (sa - (rh + a)) * rl + (a - (Z * rh) * Ms) * rl);
$ rh in (1b-60, 1b-30, 1b-10, 0.125, 0.25, 0.375, 0.5, 0.625, 0.6875, 0.75);
