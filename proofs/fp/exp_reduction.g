# obligation: F.exp
# The range reduction of src/kernels/exp.rs (`reduce`), as written: binary64, round to
# nearest, no FMA, same operation order.
#
#   kb = x * INV_LN2_N + SHIFT;  kd = kb - SHIFT;
#   r  = (x + kd * NEG_LN2_HI_N) + kd * NEG_LN2_LO_N;
#
# Claim: for every double x in [-747, 747] (exp clamps to [-746, 710]; tanh reduces 2|x| in
# [1.25, 747]), kd is an integer with |kd| <= 137945 < 2^18, the computed r and the exact
# reduced argument r* = x - kd * ln2/128 are both at most 355*2^-17 in magnitude (the
# interval on which exp.sollya certifies the polynomial), and |r - r*| <= 2^-61.
#
# ln2/128 is not a Gappa constant: L is a real with the enclosure below (200-bit bounds,
# checked by exp.sollya). The constants are the binary64 values of the decimal literals of
# exp.rs (exp.sollya prints these dyadic forms; check.sh checks they appear here).

@rnd = float<ieee_64, ne>;

INV = 3248660424278399b-44;        # INV_LN2_N    = 184.6649652337873
SHIFT = 6755399441055744;          # SHIFT        = 1.5 * 2^52
NHI = -23816355775b-42;            # NEG_LN2_HI_N = -0.0054152123482253955
NLO = 7988006341064857b-96;        # NEG_LN2_LO_N = 1.0082281460997769e-13

x = rnd(x_);
z rnd= x * INV;
kb rnd= z + SHIFT;
kd rnd= kb - SHIFT;
khi rnd= kd * NHI;
t rnd= x + khi;
klo rnd= kd * NLO;
r rnd= t + klo;

rs = x - kd * L;                   # the exact reduced argument

{ x in [-747, 747]
  /\ L in [556922287356315859773128075548773653166636146774545375368901b-206,
           1113844574712631719546256151097547306333272293549090750737803b-207]
  -> kd in [-137945, 137945]
  /\ khi - kd * NHI in [0, 0]
  /\ |r - rs| <= 1b-61
  /\ |r| <= 355b-17
  /\ |rs| <= 355b-17 }

# x - kd*L = x(1 - INV*L) - (z - x*INV)*L + (z - kd)*L, and z - kd is the rounding of kb.
rs -> x * (1 - INV * L) - (z - x * INV) * L + (z - kd) * L;
z - kd -> (z + SHIFT - kb) + (kb - SHIFT - kd);
x + khi -> rs + kd * (L + NHI) + (khi - kd * NHI);
r - rs -> (r - (t + klo)) + (klo - kd * NLO) + kd * (NHI + NLO + L) + (t - (x + khi)) + (khi - kd * NHI);
$ x in (-1b-9, 1b-9);
