# obligation: F.exp
# The evaluation of src/kernels/exp.rs (`table_and_poly`, then `t + tp`), as written:
#
#   r2 = r * r;
#   tmp = tail + r + r2 * (C2 + r * C3) + (r2 * r2) * (C4 + r * C5);   (left to right)
#   tp = T * tmp;
#   y = T + tp;                         (z = T + tp is the sum before its last rounding)
#
# Claim: |z - Y| <= 2.2896e-18 |Y| (2^-58.59), where Y = 2^(j/128) e^(r*) is the exact value
# (scaled by 2^-k), for every double r with |r| <= 355*2^-17, every table entry (T, tail),
# and r* the exact reduced argument. Hypotheses, each certified elsewhere:
#   - |r| <= 355*2^-17 and |r - r*| <= 2^-61                          (exp_reduction.g)
#   - T in [1, 2], |tail| <= 2^-53, and tau := 2^(j/128)/T - 1 satisfies |tau - tail| <= 2^-106
#                                                                       (exp.sollya, table)
#   - Mh := e^r - 1 and Ms := e^(r*) - 1 (exact reals), with
#       |(Pr - Mh)/(1 + Mh)| <= 2^-65  where Pr = r + C2 r^2 + ... + C5 r^5 (exp.sollya)
#       |(Ms - Mh)/(1 + Mh)| <= 2^-60  since |e^(r* - r) - 1| <= e^(2^-61) - 1   (exp.sollya)
#       |Mh|, |Ms| <= 0.003                                               (exp.sollya)
# T is taken in [1, 2]: the scaling by 2^k in exp.rs is applied after this sum (exact).

@rnd = float<ieee_64, ne>;

C2 = 2251799813685103b-52;         # C2 = 0.4999999999999678
C3 = 3002399751580595b-54;         # C3 = 0.16666666666668134
C4 = 750600193437831b-54;          # C4 = 0.041666680852138815
C5 = 600479882840111b-56;          # C5 = 0.008333332396916346

r = rnd(r_);
tail = rnd(tail_);
T = rnd(T_);

r2 rnd= r * r;
tmp rnd= ((tail + r) + r2 * (C2 + r * C3)) + (r2 * r2) * (C4 + r * C5);
tp rnd= T * tmp;
z = T + tp;

Mtmp = ((tail + r) + (r * r) * (C2 + r * C3)) + ((r * r) * (r * r)) * (C4 + r * C5);
Pr = r + C2 * r * r + C3 * r * r * r + C4 * r * r * r * r + C5 * r * r * r * r * r;
Y = T * (1 + tau) * (1 + Ms);

{ r in [-355b-17, 355b-17] /\ T in [1, 2] /\ tail in [-1b-53, 1b-53]
  /\ tau - tail in [-1b-106, 1b-106]
  /\ Mh in [-0.003, 0.003] /\ Ms in [-0.003, 0.003]
  /\ (Pr - Mh) / (1 + Mh) in [-1b-65, 1b-65]
  /\ (Ms - Mh) / (1 + Mh) in [-1b-60, 1b-60]
  -> |(z - Y) / Y| <= 2.2896e-18 /\ z in [0.99, 2.02] }

(z - Y) / Y -> ((z - Y) / T) / ((1 + tau) * (1 + Ms));
(z - Y) / T -> (tp - T * tmp) / T + (tmp - Mtmp) + (tail - tau) + (Pr - Mh) - (Ms - Mh) - tau * Ms;
Pr - Mh -> ((Pr - Mh) / (1 + Mh)) * (1 + Mh);
Ms - Mh -> ((Ms - Mh) / (1 + Mh)) * (1 + Mh);
