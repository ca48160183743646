# The exponential branch of stable_tanh in src/global.rs AS IT WAS before issue 15 (before the kernels
# were wired in; it now calls kernels::tanh_dual), for a >= 0.625, on f64:
#
#   u = (a * -2.0).exp();            (libm's exp: NOT certified here)
#   t = (-u + 1.0) / (u + 1.0);      (z = num/den is the quotient before its rounding)
#
# Claim, CONDITIONAL on libm's exp being within 1 ulp of e^(-2a) (an assumption about the
# platform's libm, which no script here can check): |z - Y| <= 1.7709e-16 = 1.5951 * 2^-53,
# Y = tanh(a) = (1 - u)/(1 + u) in [0.5546, 1), so t is within 0.5 + 1.5951 = 2.096 ulp of
# tanh(a) (ulps.sollya; the bound exceeds one ulp, but z <= 1, so z never crosses into the
# binade above Y, which is all the rounding lemma needs then). Its rational branch is the
# same expression as the kernel's, certified by tanh_rational_1.g ... _5.g (0.985 ulp). The kernels' tanh (tanh_exp.g,
# 0.764 ulp) needs no such assumption.
# Hypotheses: u = e^(-2a) in [0, e^-1.25] (exp.sollya: e^-1.25 <= 0.28651); uh = libm's
# value, with |uh - u| <= 2^-52 u (one ulp: u < 1/2) and so |uh - u| <= 2^-54, for u normal.
# For u < 2^-1022 (a > 354.1), 1 - uh and 1 + uh round to 1, so t = 1 = RN(tanh(a)).

@rnd = float<ieee_64, ne>;

uh = rnd(uh_);
num rnd= -uh + 1;
den rnd= uh + 1;
z = num / den;
Y = (1 - u) / (1 + u);
{ u in [1b-1022, 0.28651] /\ uh in [0, 0.2866] /\ uh - u in [-1b-54, 1b-54] /\ (uh - u) / u in [-1b-52, 1b-52]
  -> |z - Y| <= 1.7709e-16 /\ z <= 1 }
z - Y -> (num - (-uh + 1)) / den - (-uh + 1) * (den - (uh + 1)) / (den * (uh + 1)) + ((-uh + 1) / (uh + 1) - Y);
(-uh + 1) / (uh + 1) - Y -> -2 * (uh - u) / ((uh + 1) * (1 + u));
uh - u -> ((uh - u) / u) * u;
$ u in (1b-1000, 1b-60, 0.02, 0.04, 0.06, 0.08, 0.1, 0.12, 0.14, 0.16, 0.18, 0.2, 0.22, 0.24, 0.26, 0.28);
uh -> u + (uh - u);
