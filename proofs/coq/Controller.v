(* The implementation's own obligations (proofs/controller.md) that are statements about real
   numbers: the window's range and partial derivatives (src/window.rs) and the slopes of the
   built-in global controllers (src/global.rs). The floating-point side of these (no NaN,
   underflow of E to 0, the scaled branches, stable_tanh's rational branch) is not covered
   here. *)

From Coq Require Import Reals Psatz.
From Coquelicot Require Import Coquelicot.
From AVA Require Import Comparison Window Global.
Open Scope R_scope.

(* obligation: W.window *)
(* Over the reals, for wb > 0: V >= 0 and E = exp(-V) lies in (0, 1], with E = 1 exactly at
   x = 0. *)
Lemma W_window (wb x w : R) :
  0 < wb ->
  0 <= V wb x w /\ 0 < E wb x w /\ E wb x w <= 1 /\ (E wb x w = 1 <-> x = 0).
Proof.
  intros Hwb. split; [apply V_nonneg, Hwb|]. split; [apply E_pos|]. split; [apply E_le_1, Hwb|].
  assert (Hs : 0 < wb ^ 2 + w ^ 2) by (apply spread_pos, Hwb).
  split; intros H.
  - unfold E in H. rewrite <- exp_0 in H. apply exp_inv in H.
    unfold V in H. assert (Hx : x ^ 2 = 0).
    { assert (H' : x ^ 2 / (2 * (wb ^ 2 + w ^ 2)) = 0) by lra.
      apply (Rmult_eq_compat_r (2 * (wb ^ 2 + w ^ 2))) in H'. field_simplify in H'; lra. }
    nra.
  - subst. unfold E, V. replace (0 ^ 2 / (2 * (wb ^ 2 + w ^ 2))) with 0 by (field; lra).
    rewrite Ropp_0. apply exp_0.
Qed.

(* obligation: W.partials *)
(* dE/dx = -E x/(wb^2 + w^2) and dE/dw = E x^2 w/(wb^2 + w^2)^2, and the latter equals the
   code's E (2V) w/(wb^2 + w^2) (AdaptiveWindow::evaluate). *)
Lemma W_partials (wb x w : R) :
  0 < wb ->
  is_derive (fun x => E wb x w) x (- E wb x w * x / (wb ^ 2 + w ^ 2)) /\
  is_derive (fun w => E wb x w) w (E wb x w * x ^ 2 * w / (wb ^ 2 + w ^ 2) ^ 2) /\
  E wb x w * x ^ 2 * w / (wb ^ 2 + w ^ 2) ^ 2
    = E wb x w * (2 * V wb x w) * (w / (wb ^ 2 + w ^ 2)).
Proof.
  intros Hwb. assert (Hs : 0 < wb ^ 2 + w ^ 2) by (apply spread_pos, Hwb).
  split; [|split].
  - unfold E, V. auto_derive; [lra|]. unfold Rdiv; simpl. field. lra.
  - unfold E, V. auto_derive.
    + assert (0 < wb ^ 2 + w ^ 2) by (apply spread_pos, Hwb). nra.
    + unfold Rdiv; simpl. field. lra.
  - unfold V. field. lra.
Qed.

(* obligation: G.slope *)
(* For the built-ins, the slope the code reports is the derivative of the value:
   tanh saturation v(x) = -b tanh(kx/b): v'(x) = -k (1 - tanh^2(kx/b)), v'(0) = -k;
   linear v(x) = -k x: v'(x) = -k. (A user's controller is checked by check_slope.) *)
Lemma G_slope (b k : R) :
  0 < b -> 0 < k ->
  (forall x, is_derive (tanh_sat b k) x (tanh_slope b k x)) /\ tanh_slope b k 0 = - k /\
  (forall x, is_derive (linear_gain k) x (- k)).
Proof.
  intros Hb Hk. split; [exact (tanh_sat_derive b k Hb)|].
  split; [exact (tanh_sat_slope_0 b k)|].
  exact (proj1 (proj2 (linear_gain_props k Hk))).
Qed.
