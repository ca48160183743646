# obligation: F.sincos
# The sine polynomial of src/kernels/sincos.rs (`kernel`), as written (binary64, round to
# nearest, no FMA, same operation order):
#
#   z = rh * rh;
#   s = S3 + z * (S5 + z * (S7 + z * (S9 + z * (S11 + z * S13))));
#   sin = rh + ((z * rh) * s + (rl - (z * 0.5) * rl));     (zs = rh + t, the sum before its
#                                                           last rounding)
#
# Claim: |zs - Sr| <= eps |Sr|, where Sr = sin(r*) is the exact sine of the exact reduced
# argument r* = rh + rl + delta, for every double rh with 2^-61 <= |rh| <= 0.78541, with
# eps = 5.62e-17 for |rh| >= 0.5236 (sin in [0.5, 0.7072]), 2.73e-17 for |rh| in
# [0.2527, 0.5236] (sin in [0.25, 0.5]) and 9.19e-18 below: 0.858, 0.746 and 0.583 ulp after
# the last rounding (ulps.sollya).
# Hypotheses, each certified elsewhere:
#   - rl = rho1 rh + rho2, |rho1| <= 2^-52, |rho2| <= 2^-77 (sincos_reduction.g:
#     |rl| <= (1 + 2^-53)(2^-53 |rh| + 2^-78));
#   - delta = delta1 rh + delta2, |delta1| <= 2^-105, |delta2| <= 2^-129 (sincos_reduction.g:
#     2^-130, plus rl's rounding 2^-53 |e - p3|);
#   - Sh = sin(rh): |(Ps - Sh)/Sh| <= 3.98e-18 (2^-57.8) for Ps = rh + S3 rh^3 + ... + S13 rh^13,
#     and Sh/rh in [0.9, 1] (sincos.sollya);
#   - Taylor's theorem at rh: with d = rl + delta, Sr = Sh + d cos(rh) + q2 d^2, |q2| <= 1/2,
#     and cos(rh) = 1 - rh^2/2 + kappa rh^4 with kappa in [1/24 - 0.78541^2/720, 1/24], inside
#     [0.0408, 0.041667]
#     (the alternating series of cos, its terms decreasing for |rh| < 1; sincos.sollya checks
#     the ends).
# |rh| < 2^-61 happens only for kd = 0 (|r*| >= 2^-60.48 otherwise, sincos.sollya), where
# rl = delta = 0: then sin = rh is sin(rh) correctly rounded (ulps.sollya's argument for tanh).
# By symmetry (every operation is odd in (rh, rl)) rh > 0 suffices.

@rnd = float<ieee_64, ne>;

S3 = -750599937895081b-52;         # -0.1666666666666663
S5 = 150119987578811b-54;          # 8.333333333321924e-3
S7 = -3660068266415549b-64;        # -1.984126982946496e-4
S9 = 6506786701592277b-71;         # 2.755731358502397e-6
S11 = -1892780611680757b-76;       # -2.5050742812777328e-8
S13 = 6149457442584691b-85;        # 1.5895974919456187e-10

rh = rnd(rh_);
rl = rho1 * rh + rho2;
z rnd= rh * rh;
s rnd= S3 + z * (S5 + z * (S7 + z * (S9 + z * (S11 + z * S13))));
zr rnd= z * rh;
a rnd= zr * s;
hz rnd= z * 0.5;
b rnd= hz * rl;
c rnd= rl - b;
t rnd= a + c;
zs = rh + t;

Z = rh * rh;
Ms = S3 + Z * (S5 + Z * (S7 + Z * (S9 + Z * (S11 + Z * S13))));
Mt = (Z * rh) * Ms + (rl - (Z * 0.5) * rl);
Ps = rh + (Z * rh) * Ms;
delta = delta1 * rh + delta2;
d = rl + delta;
Cr = 1 - Z * 0.5 + kappa * (Z * Z);
Sr = Sh + d * Cr + q2 * (d * d);

{ rh in [1b-61, 0.78541]
  /\ rho1 in [-1b-52, 1b-52] /\ rho2 in [-1b-77, 1b-77]
  /\ delta1 in [-1b-105, 1b-105] /\ delta2 in [-1b-129, 1b-129]
  /\ (Ps - Sh) / Sh in [-3.98e-18, 3.98e-18] /\ Sh / rh in [0.9, 1]
  /\ q2 in [-0.5, 0.5] /\ kappa in [0.0408, 0.041667]
  -> (rh in [0.5236, 0.78541] -> |(zs - Sr) / Sr| <= 5.62e-17)
  /\ (rh in [0.2527, 0.5236] -> |(zs - Sr) / Sr| <= 2.73e-17)
  /\ (rh in [1b-61, 0.2527] -> |(zs - Sr) / Sr| <= 9.19e-18) }

(zs - Sr) / Sr -> ((zs - Sr) / rh) / (Sr / rh);
Sr / rh -> Sh / rh + (d / rh) * Cr + q2 * (d / rh) * d;
d / rh -> rho1 + rho2 / rh + delta1 + delta2 / rh;
(zs - Sr) / rh -> (t - Mt) / rh + ((Ps - Sh) / Sh) * (Sh / rh) - (delta1 + delta2 / rh) * (1 - Z * 0.5) - (d / rh) * kappa * (Z * Z) - q2 * (d / rh) * d;
$ rh in (1b-60, 1b-55, 1b-50, 1b-45, 1b-40, 1b-35, 1b-30, 1b-25, 1b-20, 1b-15, 1b-10, 0.03125, 0.046875, 0.0625, 0.078125, 0.09375, 0.109375, 0.125, 0.140625, 0.15625, 0.171875, 0.1875, 0.203125, 0.21875, 0.234375, 0.25, 0.265625, 0.28125, 0.296875, 0.3125, 0.328125, 0.34375, 0.359375, 0.375, 0.390625, 0.40625, 0.421875, 0.4375, 0.453125, 0.46875, 0.484375, 0.5, 0.515625, 0.53125, 0.546875, 0.5625, 0.578125, 0.59375, 0.609375, 0.625, 0.640625, 0.65625, 0.671875, 0.6875, 0.703125, 0.71875, 0.734375, 0.75, 0.765625, 0.78125);
