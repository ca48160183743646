# obligation: F.window-energy
# The window energy of src/window.rs (`AdaptiveWindow::energy` on f64), as written:
#
#   plain branch (w^2 + wbar^2 normal):   spread = state * state + width * width;
#                                          V = error * error / (spread * 2.0);
#   scaled branch (otherwise):             scale = max(|state|, width);  x = error / scale;
#                                          w = state / scale;  wbar = width / scale;
#                                          V = x * x / ((w * w + wbar * wbar) * 2.0);
#
# Claim: relative error of V against V = error^2 / (2 (width^2 + state^2)):
#   plain:  |V/V - 1| <= 4.4409e-16 (4.0001 u), for |error| >= 2^-500, width >= 2^-500,
#           all at most 2^500 and V in [2^-1000, 2^1000] (products and quotient normal);
#   scaled: |V/V - 1| <= 7.2165e-16 (6.5001 u), with X = error/scale and W = (the smaller of
#           state and width)/scale in [0, 1] (the larger one divided by itself is exactly 1,
#           which covers both cases by symmetry), for X in [2^-500, 2^500].
# Outside these ranges V is below 2^-1000 (then E = exp(-V) = 1 exactly, whatever V's
# error) or above 2^1000 (then E = 0 = RN(exp(-V)) exactly, V rounding to +inf or not).
# For the window value E = exp(-V): |E/E - 1| <= (1 + 0.521 * 2^-52) exp(V eps_V) - 1 with
# eps_V the bound above (kernels::tolerance::window_value_relative_error).

@rnd = float<ieee_64, ne>;

# plain branch
x = rnd(x_);
w = rnd(w_);
b = rnd(b_);
ww rnd= w * w;
bb rnd= b * b;
sp rnd= ww + bb;
xx rnd= x * x;
V rnd= xx / (sp * 2);
Mww = w * w;
Mbb = b * b;
Msp = Mww + Mbb;
Mxx = x * x;
MV = Mxx / (Msp * 2);
t = Mww / Msp;

# scaled branch, in the scaled exact quotients X = error/scale, W = smaller/scale
xs = rnd(X);
ws = rnd(W);
wws rnd= ws * ws;
sps rnd= wws + 1;
xxs rnd= xs * xs;
Vs rnd= xxs / (sps * 2);
MVs = X * X / ((W * W + 1) * 2);

{ x in [1b-500, 1b500] /\ w in [0, 1b500] /\ b in [1b-500, 1b500] /\ MV in [1b-1000, 1b1000]
  /\ X in [1b-500, 1b500] /\ W in [0, 1]
  -> |(V - MV) / MV| <= 4.4409e-16 /\ |(Vs - MVs) / MVs| <= 7.2165e-16 }

(V - MV) / MV -> (1 + (V - xx / (sp * 2)) / (xx / (sp * 2))) * (1 + (xx - Mxx) / Mxx)
                 / ((1 + (sp - (ww + bb)) / (ww + bb)) * (1 + ((ww + bb) - Msp) / Msp)) - 1;
((ww + bb) - Msp) / Msp -> (ww - Mww) / Msp + ((bb - Mbb) / Mbb) * (1 - t);
xx / (sp * 2) -> MV * (xx / Mxx) / (sp / Msp);
xx / Mxx -> 1 + (xx - Mxx) / Mxx;
sp / Msp -> (1 + (sp - (ww + bb)) / (ww + bb)) * (1 + ((ww + bb) - Msp) / Msp);
(ww - Mww) / Msp -> ((ww - Mww) / Mww) * t;
$ w in (1b-510);
$ W in (1b-510);
