# obligation: F.monitor-rounding
# The per-joint operations of the upstream Lyapunov monitor and of the blend (9), as written
# (binary64, round to nearest, no FMA):
#
#   src/lyapunov.rs, upstream_report:  local = e_rho[i] * damping[i] * s[i] * s[i]
#                                       (((E * H) * s) * s)
#   src/cascade/mod.rs, blend:          v = -(window * x * gain) + (-window + 1.0) * global
#                                       (-((E * s) * k) + (-E + 1) * g)
#
# Claims, for operands whose products stay normal (E in [2^-400, 1 - 2^-53], the others in
# the ranges below):
#   |l/l - 1| <= 3.3307e-16 (gamma_3), l = E H s^2;
#   |a/A - 1| <= 2.2205e-16 (gamma_2), a = RN(RN(E s) k), A = E s k;
#   |b/B - 1| <= 2.2205e-16 (gamma_2), b = RN(RN(1 - E) g), B = (1 - E) g;
#   |v/v - 1| <= 3.3307e-16 (gamma_3) when s and g have opposite signs (the sector condition;
#   by symmetry s > 0 > g here), v = -A + B.
# Without the sign condition the last two give |v - v| <= gamma_3 (|A| + |B|) (v = RN(-a + b):
# |v - v| <= u|-a + b| + gamma_2 (|A| + |B|) <= gamma_3 (|A| + |B|)). E = 1 gives b = 0 and
# v = -a; E = 0 gives a = 0 and v = RN(g): both within these bounds. A product that underflows
# adds at most 2^-1075 (kernels::tolerance counts it in eta W). The n-term sums of the
# monitor (rate = sum s_i v_i, bound = -sum l_i) follow from these by the classical recursive
# summation bound (Higham, Lemma 3.1): proofs/fp/README.md, "Monitors".

@rnd = float<ieee_64, ne>;

E = rnd(E_);
H = rnd(H_);
s = rnd(s_);
k = rnd(k_);
g = rnd(g_);

l rnd= ((E * H) * s) * s;
Ml = E * H * s * s;

a rnd= (E * s) * k;
om rnd= -E + 1;
b rnd= om * g;
v rnd= -a + b;
A = E * s * k;
B = (-E + 1) * g;
Mv = -A + B;
tA = A / (A - B);

{ E in [1b-400, 0.99999999999999988] /\ H in [1b-200, 1b200] /\ s in [1b-100, 1b100]
  /\ k in [1b-200, 1b200] /\ g in [-1b100, -1b-100]
  -> |(l - Ml) / Ml| <= 3.3307e-16 /\ |(a - A) / A| <= 2.2205e-16
  /\ |(b - B) / B| <= 2.2205e-16 /\ |(v - Mv) / Mv| <= 3.3307e-16 }

(b - B) / B -> (1 + (b - om * g) / (om * g)) * (1 + (om - (-E + 1)) / (-E + 1)) - 1;
(v - Mv) / Mv -> (1 + (v - (-a + b)) / (-a + b)) * (1 + ((-a + b) - Mv) / Mv) - 1;
((-a + b) - Mv) / Mv -> ((a - A) / A) * tA + ((b - B) / B) * (1 - tA);
-a + b -> Mv * (1 + ((-a + b) - Mv) / Mv);
$ tA in 16;
$ E in (0.5);
