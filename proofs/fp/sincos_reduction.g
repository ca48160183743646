# obligation: F.sincos
# The range reduction of src/kernels/sincos.rs (`reduce`), as written: binary64, round to
# nearest, no FMA, same operation order.
#
#   kb = x * TWO_OVER_PI + SHIFT;  kd = kb - SHIFT;
#   y1 = x - kd * PIO2_1;  p2 = kd * PIO2_2;  rh = y1 - p2;
#   bv = rh - y1;  e = (y1 - (rh - bv)) - (p2 + bv);          (2Sum: e = y1 - p2 - rh exactly)
#   rl = e - kd * PIO2_3;
#
# Claim: for every double x in [0.78, 1024), kd is an integer in [0, 652], kd * PIO2_1,
# kd * PIO2_2 and y1 are exact, |rh| <= 0.78541, |p3| = |RN(kd * PIO2_3)| <= 2^-78, and
# rh + e - p3 is within 2^-130 of the exact reduced argument r* = x - kd pi/2.
# e is not computed here: it is the exact error of rh = RN(y1 - p2) (Knuth's 2Sum, exact for
# any two doubles; the cited theorem), defined below as y1 - p2 - rh.
# Then rl = RN(e - p3) adds its own rounding, |rl - (e - p3)| <= 2^-53 |e - p3|, and
# |e| <= 2^-53 |rh|: sin_eval.g and cos_eval.g take r* = rh + rl + delta with
# |delta| <= 2^-106 |rh| + 2^-129.9.
# Below 0.78, kd = 0 (|x * 2/pi| < 0.4966) and every step is exact: rh = x, rl = 0, r* = x.
# Negative x: RN is odd and kd(-x) = -kd(x) (x * TWO_OVER_PI + SHIFT rounds to the nearest
# integer, ties to even, SHIFT being even), so every intermediate is negated.
#
# pi/2 is not a Gappa constant: L = PIO2_1 + PIO2_2 + PIO2_3 + Lr with |Lr| <= 2^-141 (checked
# by sincos.sollya, which also prints the constants' dyadic forms).

@rnd = float<ieee_64, ne>;

TOP = 5734161139222659b-53;        # TWO_OVER_PI = 0.6366197723675814
SHIFT = 6755399441055744;          # SHIFT       = 1.5 * 2^52
C1 = 6908435304715b-42;            # PIO2_1      = 1.5707963267948344
C2 = 4815100994353b-86;            # PIO2_2      = 6.223372171896261e-14
C3 = 153385564950825b-135;         # PIO2_3      = 3.5215598651832e-27

x = rnd(x_);
z rnd= x * TOP;
kb rnd= z + SHIFT;
kd rnd= kb - SHIFT;
khi rnd= kd * C1;
y1 rnd= x - khi;
p2 rnd= kd * C2;
rh rnd= y1 - p2;
p3 rnd= kd * C3;
e = y1 - p2 - rh;

L = C1 + C2 + C3 + Lr;             # pi/2
rs = x - kd * L;                   # the exact reduced argument

{ x in [0.78, 1024]
  /\ |Lr| <= 1b-141
  -> kd in [0, 652]
  /\ khi - kd * C1 in [0, 0]
  /\ p2 - kd * C2 in [0, 0]
  /\ y1 - (x - khi) in [0, 0]
  /\ |rh| <= 0.78541
  /\ |rs| <= 0.78541
  /\ |p3| <= 1b-78
  /\ |rh + e - p3 - rs| <= 1b-130 }

# x - kd*L = x(1 - TOP*L) - (z - x*TOP)*L + (z - kd)*L, and z - kd is the rounding of kb.
rs -> x * (1 - TOP * L) - (z - x * TOP) * L + (z - kd) * L;
z - kd -> (z + SHIFT - kb) + (kb - SHIFT - kd);
x - khi -> rs + kd * (L - C1) - (khi - kd * C1);
y1 - p2 -> rs + kd * (L - C1 - C2) + (y1 - (x - khi)) - (khi - kd * C1) - (p2 - kd * C2);
rh + e - p3 - rs -> kd * Lr - (p3 - kd * C3) + (y1 - (x - khi)) - (khi - kd * C1) - (p2 - kd * C2);
