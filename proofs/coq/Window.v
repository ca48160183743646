(* The adaptive Gaussian window of AVA (src/window.rs), over the reals.

   For an error x (xi_tilde downstream, s upstream) and a window state w (sigma or rho) with
   base width wb > 0 and rates c2 > c3 > 0 (K2 > K3 or H2 > H3):

     V(x, w) = x^2 / (2 (wb^2 + w^2))          (3), and (5) with rho_bar squared (errata E1)
     E(x, w) = exp (- V(x, w))                 AdaptiveWindow::value
     w'      = (c3 - c2 E(x, w)) w             (2b), (10b), (10d); AdaptiveWindow::rate
     theta   = ln (c2 / c3)                    AdaptiveWindow::growth_threshold
     w*(x)   = sqrt (max (0, x^2 / (2 theta) - wb^2))   AdaptiveWindow::ceiling

   This file proves the algebra of the window (where it grows, the closed form of its
   ceiling, the floors of E, the contraction rate of the horizons) and the trajectory facts
   every window shares whatever its input x(.) is: the ceiling bound, the zero equilibrium,
   the decay outside a ball, and necessity of c2 > c3. *)

From Coq Require Import Reals Psatz.
From Coquelicot Require Import Coquelicot.
From AVA Require Import Comparison.
Open Scope R_scope.

Definition V (wb x w : R) : R := x ^ 2 / (2 * (wb ^ 2 + w ^ 2)).
Definition E (wb x w : R) : R := exp (- V wb x w).
Definition theta (c2 c3 : R) : R := ln (c2 / c3).
Definition ceiling (c2 c3 wb x : R) : R :=
  sqrt (Rmax 0 (x ^ 2 / (2 * theta c2 c3) - wb ^ 2)).

(* The ceiling as AdaptiveWindow::ceiling computes it: a = |x| / sqrt(2 theta); 0 if
   a <= wb, else sqrt(a - wb) sqrt(a + wb) (which avoids forming a^2). *)
Definition ceiling_code (c2 c3 wb x : R) : R :=
  let a := Rabs x / sqrt (2 * theta c2 c3) in
  if Rle_dec a wb then 0 else sqrt (a - wb) * sqrt (a + wb).

Lemma spread_pos (wb w : R) : 0 < wb -> 0 < wb ^ 2 + w ^ 2.
Proof. intros H. nra. Qed.

Lemma V_nonneg (wb x w : R) : 0 < wb -> 0 <= V wb x w.
Proof.
  intros H. unfold V. apply Rmult_le_pos; [nra|].
  apply Rlt_le, Rinv_0_lt_compat. assert (0 < wb ^ 2 + w ^ 2) by (apply spread_pos, H). lra.
Qed.

(* W.window over the reals: E in (0, 1]. *)
Lemma E_pos (wb x w : R) : 0 < E wb x w.
Proof. apply exp_pos. Qed.

Lemma E_le_1 (wb x w : R) : 0 < wb -> E wb x w <= 1.
Proof.
  intros H. unfold E. rewrite <- exp_0. apply exp_mono.
  assert (0 <= V wb x w) by (apply V_nonneg, H). lra.
Qed.

(* E is at least exp(-X^2/(2 wb^2)) whenever x^2 <= X^2, for every w: the floors c0 of
   Theorem 1 (d), c of (18) (errata E9) and e of the error envelope all come from this. *)
Lemma E_floor (wb x w X : R) :
  0 < wb -> x ^ 2 <= X ^ 2 -> exp (- (X ^ 2 / (2 * wb ^ 2))) <= E wb x w.
Proof.
  intros Hwb Hx. unfold E, V. apply exp_mono. apply Ropp_le_contravar.
  assert (Hd : 0 < 2 * wb ^ 2) by nra.
  assert (Hd' : 2 * wb ^ 2 <= 2 * (wb ^ 2 + w ^ 2)) by nra.
  unfold Rdiv.
  apply Rle_trans with (x ^ 2 * / (2 * wb ^ 2)).
  - apply Rmult_le_compat_l; [nra|]. apply Rinv_le_contravar; assumption.
  - apply Rmult_le_compat_r; [apply Rlt_le, Rinv_0_lt_compat, Hd | exact Hx].
Qed.

Section Algebra.

Variables c2 c3 wb : R.
Hypothesis Hc3 : 0 < c3.
Hypothesis Hc32 : c3 < c2.
Hypothesis Hwb : 0 < wb.

Let th := theta c2 c3.

Lemma theta_pos : 0 < theta c2 c3.
Proof.
  unfold theta. rewrite <- ln_1. apply ln_increasing; [lra|].
  apply (Rmult_lt_reg_r c3); [lra|]. unfold Rdiv. rewrite Rmult_assoc, Rinv_l by lra. lra.
Qed.

Lemma exp_neg_theta : exp (- theta c2 c3) = c3 / c2.
Proof.
  unfold theta. rewrite exp_Ropp, exp_ln.
  - field. split; lra.
  - apply Rdiv_lt_0_compat; lra.
Qed.

(* The growth condition: c3 - c2 E > 0 <-> 2 theta (wb^2 + w^2) < x^2. *)
Lemma growth_iff (x w : R) :
  0 < c3 - c2 * E wb x w <-> 2 * theta c2 c3 * (wb ^ 2 + w ^ 2) < x ^ 2.
Proof.
  assert (Hs : 0 < wb ^ 2 + w ^ 2) by (apply spread_pos, Hwb).
  assert (HV : V wb x w * (2 * (wb ^ 2 + w ^ 2)) = x ^ 2) by (unfold V; field; lra).
  assert (Hstep : 0 < c3 - c2 * E wb x w <-> E wb x w < exp (- theta c2 c3)).
  { rewrite exp_neg_theta. split; intros H.
    - apply (Rmult_lt_reg_l c2); [lra|]. field_simplify; lra.
    - apply (Rmult_lt_compat_l c2) in H; [|lra]. field_simplify in H; lra. }
  rewrite Hstep. unfold E. split; intros H.
  - apply exp_lt_inv in H. nra.
  - apply exp_increasing. nra.
Qed.

(* The contraction condition: c3 - c2 E < 0 <-> x^2 < 2 theta (wb^2 + w^2). *)
Lemma contract_iff (x w : R) :
  c3 - c2 * E wb x w < 0 <-> x ^ 2 < 2 * theta c2 c3 * (wb ^ 2 + w ^ 2).
Proof.
  assert (Hs : 0 < wb ^ 2 + w ^ 2) by (apply spread_pos, Hwb).
  assert (HV : V wb x w * (2 * (wb ^ 2 + w ^ 2)) = x ^ 2) by (unfold V; field; lra).
  assert (Hstep : c3 - c2 * E wb x w < 0 <-> exp (- theta c2 c3) < E wb x w).
  { rewrite exp_neg_theta. split; intros H.
    - apply (Rmult_lt_reg_l c2); [lra|]. field_simplify; lra.
    - apply (Rmult_lt_compat_l c2) in H; [|lra]. field_simplify in H; lra. }
  rewrite Hstep. unfold E. split; intros H.
  - apply exp_lt_inv in H. nra.
  - apply exp_increasing. nra.
Qed.

Lemma ceiling_nonneg (x : R) : 0 <= ceiling c2 c3 wb x.
Proof. apply sqrt_pos. Qed.

Lemma ceiling_sq (x : R) :
  ceiling c2 c3 wb x ^ 2 = Rmax 0 (x ^ 2 / (2 * theta c2 c3) - wb ^ 2).
Proof. unfold ceiling. apply pow2_sqrt. apply Rmax_l. Qed.

(* |w| < w*(x) <-> 2 theta (wb^2 + w^2) < x^2: the state is below the ceiling exactly where
   the window grows. *)
Lemma below_ceiling_iff (x w : R) :
  Rabs w < ceiling c2 c3 wb x <-> 2 * theta c2 c3 * (wb ^ 2 + w ^ 2) < x ^ 2.
Proof.
  assert (Ht : 0 < theta c2 c3) by apply theta_pos.
  unfold ceiling. rewrite abs_lt_sqrt_iff by apply Rmax_l.
  assert (Hq : w ^ 2 < x ^ 2 / (2 * theta c2 c3) - wb ^ 2 <->
               2 * theta c2 c3 * (wb ^ 2 + w ^ 2) < x ^ 2).
  { assert (Hx : x ^ 2 / (2 * theta c2 c3) * (2 * theta c2 c3) = x ^ 2) by (field; lra).
    split; intros H; nra. }
  rewrite <- Hq. unfold Rmax. destruct (Rle_dec 0 _) as [H|H]; [tauto|].
  split; intros H'; nra.
Qed.

(* An above-the-ceiling state contracts: for m >= w*(x), m^2 < w^2 gives c3 - c2 E < 0. *)
Lemma above_ceiling_contracts (x w m : R) :
  ceiling c2 c3 wb x <= m -> m ^ 2 < w ^ 2 -> c3 - c2 * E wb x w < 0.
Proof.
  intros Hm Hw. apply contract_iff.
  assert (Ht : 0 < theta c2 c3) by apply theta_pos.
  assert (H0 : 0 <= ceiling c2 c3 wb x) by apply ceiling_nonneg.
  assert (Hsq : ceiling c2 c3 wb x ^ 2 <= m ^ 2) by nra.
  rewrite ceiling_sq in Hsq.
  assert (Hq : x ^ 2 / (2 * theta c2 c3) - wb ^ 2 < w ^ 2).
  { apply Rle_lt_trans with (m ^ 2); [|exact Hw].
    apply Rle_trans with (2 := Hsq). apply Rmax_r. }
  assert (Hx : x ^ 2 / (2 * theta c2 c3) * (2 * theta c2 c3) = x ^ 2) by (field; lra).
  nra.
Qed.

(* w* is nondecreasing in |x|. *)
Lemma ceiling_mono (x y : R) : Rabs x <= Rabs y -> ceiling c2 c3 wb x <= ceiling c2 c3 wb y.
Proof.
  intros H. unfold ceiling. apply sqrt_le_1_alt.
  assert (Ht : 0 < theta c2 c3) by apply theta_pos.
  assert (Hxy : x ^ 2 <= y ^ 2).
  { rewrite <- (abs_sq x), <- (abs_sq y). assert (0 <= Rabs x) by apply Rabs_pos. nra. }
  apply Rle_max_compat_l.
  assert (x ^ 2 / (2 * theta c2 c3) <= y ^ 2 / (2 * theta c2 c3)).
  { unfold Rdiv. apply Rmult_le_compat_r; [|exact Hxy].
    apply Rlt_le, Rinv_0_lt_compat. lra. }
  lra.
Qed.

(* w*(x) = 0 exactly when |x| <= wb sqrt(2 theta). *)
Lemma ceiling_zero_iff (x : R) :
  ceiling c2 c3 wb x = 0 <-> Rabs x <= wb * sqrt (2 * theta c2 c3).
Proof.
  assert (Ht : 0 < theta c2 c3) by apply theta_pos.
  assert (Hs : sqrt (2 * theta c2 c3) * sqrt (2 * theta c2 c3) = 2 * theta c2 c3)
    by (apply sqrt_sqrt; lra).
  assert (Hs0 : 0 < sqrt (2 * theta c2 c3)) by (apply sqrt_lt_R0; lra).
  assert (Hx : x ^ 2 / (2 * theta c2 c3) * (2 * theta c2 c3) = x ^ 2) by (field; lra).
  assert (Ha : 0 <= Rabs x) by apply Rabs_pos.
  assert (Hxx : Rabs x ^ 2 = x ^ 2) by apply abs_sq.
  assert (Hkey : Rabs x <= wb * sqrt (2 * theta c2 c3) <->
                 x ^ 2 / (2 * theta c2 c3) - wb ^ 2 <= 0).
  { split; intros H.
    - assert (x ^ 2 <= wb ^ 2 * (2 * theta c2 c3)) by nra. nra.
    - assert (Hle : x ^ 2 <= wb ^ 2 * (2 * theta c2 c3)) by nra.
      destruct (Rle_lt_dec (Rabs x) (wb * sqrt (2 * theta c2 c3))) as [H'|H']; [exact H'|].
      exfalso.
      assert (Hp : 0 < wb * sqrt (2 * theta c2 c3)) by nra.
      assert (Hm : (wb * sqrt (2 * theta c2 c3)) * (wb * sqrt (2 * theta c2 c3))
                   < Rabs x * Rabs x) by (apply Rmult_le_0_lt_compat; lra).
      replace ((wb * sqrt (2 * theta c2 c3)) * (wb * sqrt (2 * theta c2 c3)))
        with (wb ^ 2 * (sqrt (2 * theta c2 c3) * sqrt (2 * theta c2 c3))) in Hm by ring.
      rewrite Hs in Hm. nra. }
  rewrite Hkey. unfold ceiling. split; intros H.
  - destruct (Rle_lt_dec (x ^ 2 / (2 * theta c2 c3) - wb ^ 2) 0) as [H'|H']; [exact H'|].
    exfalso. rewrite Rmax_right in H by lra.
    assert (0 < sqrt (x ^ 2 / (2 * theta c2 c3) - wb ^ 2)) by (apply sqrt_lt_R0; lra). lra.
  - rewrite Rmax_left by exact H. apply sqrt_0.
Qed.

(* w*(x) <= |x| / sqrt(2 theta): the linear (class K) gain that bounds the ceiling. *)
Lemma ceiling_le_gain (x : R) : ceiling c2 c3 wb x <= Rabs x / sqrt (2 * theta c2 c3).
Proof.
  assert (Ht : 0 < theta c2 c3) by apply theta_pos.
  assert (Hs0 : 0 < sqrt (2 * theta c2 c3)) by (apply sqrt_lt_R0; lra).
  assert (Hs : sqrt (2 * theta c2 c3) ^ 2 = 2 * theta c2 c3) by (apply pow2_sqrt; lra).
  unfold ceiling. apply sqrt_le_of_sq.
  - apply Rmult_le_pos; [apply Rabs_pos | apply Rlt_le, Rinv_0_lt_compat, Hs0].
  - apply Rmax_lub.
    + apply pow_le. apply Rmult_le_pos; [apply Rabs_pos | apply Rlt_le, Rinv_0_lt_compat, Hs0].
    + replace ((Rabs x / sqrt (2 * theta c2 c3)) ^ 2) with (x ^ 2 / (2 * theta c2 c3)).
      * nra.
      * unfold Rdiv. rewrite Rpow_mult_distr, abs_sq, pow_inv, Hs. reflexivity.
Qed.

(* The code's way of computing the ceiling is the closed form. *)
Lemma ceiling_code_eq (x : R) : ceiling_code c2 c3 wb x = ceiling c2 c3 wb x.
Proof.
  assert (Ht : 0 < theta c2 c3) by apply theta_pos.
  assert (Hs0 : 0 < sqrt (2 * theta c2 c3)) by (apply sqrt_lt_R0; lra).
  assert (Hs : sqrt (2 * theta c2 c3) ^ 2 = 2 * theta c2 c3) by (apply pow2_sqrt; lra).
  set (a := Rabs x / sqrt (2 * theta c2 c3)).
  assert (Ha2 : a ^ 2 = x ^ 2 / (2 * theta c2 c3)).
  { unfold a, Rdiv. rewrite Rpow_mult_distr, abs_sq, pow_inv, Hs. reflexivity. }
  assert (Ha0 : 0 <= a).
  { unfold a. apply Rmult_le_pos; [apply Rabs_pos | apply Rlt_le, Rinv_0_lt_compat, Hs0]. }
  unfold ceiling_code. fold a. unfold ceiling. rewrite <- Ha2.
  destruct (Rle_dec a wb) as [H|H].
  - rewrite Rmax_left by nra. rewrite sqrt_0. reflexivity.
  - rewrite Rmax_right by nra. rewrite <- sqrt_mult_alt by lra. f_equal. ring.
Qed.

(* Item 1 of issue 12, in one statement: the window grows exactly below its ceiling,
     c3 - c2 exp(-x^2/(2(wb^2 + w^2))) > 0  <->  2 theta (wb^2 + w^2) < x^2  <->  |w| < w*(x). *)
Lemma ceiling_equivalence (x w : R) :
  (0 < c3 - c2 * exp (- (x ^ 2 / (2 * (wb ^ 2 + w ^ 2)))) <->
   2 * theta c2 c3 * (wb ^ 2 + w ^ 2) < x ^ 2) /\
  (2 * theta c2 c3 * (wb ^ 2 + w ^ 2) < x ^ 2 <-> Rabs w < ceiling c2 c3 wb x).
Proof.
  split; [apply (growth_iff x w) | symmetry; apply below_ceiling_iff].
Qed.

(* The contraction rate of the horizons (T2.horizon):
     x^2 <= wb^2 theta  ->  c3 - c2 E(x, w) <= c3 - sqrt(c2 c3) < 0, for every w. *)
Lemma contraction_rate (x w : R) :
  x ^ 2 <= wb ^ 2 * theta c2 c3 ->
  c3 - c2 * E wb x w <= c3 - sqrt (c2 * c3) /\ c3 - sqrt (c2 * c3) < 0.
Proof.
  intros Hx.
  assert (Ht : 0 < theta c2 c3) by apply theta_pos.
  assert (Hsq : sqrt (c2 * c3) * sqrt (c2 * c3) = c2 * c3) by (apply sqrt_sqrt; nra).
  assert (Hs0 : 0 <= sqrt (c2 * c3)) by apply sqrt_pos.
  split.
  - (* V <= theta / 2, so E >= exp(-theta/2) = sqrt(c3/c2) and c2 E >= sqrt(c2 c3). *)
    assert (HV : V wb x w <= theta c2 c3 / 2).
    { unfold V. assert (Hs : 0 < wb ^ 2 + w ^ 2) by (apply spread_pos, Hwb).
      apply (Rmult_le_reg_r (2 * (wb ^ 2 + w ^ 2))); [lra|].
      unfold Rdiv. rewrite Rmult_assoc, Rinv_l by lra. nra. }
    assert (HE : exp (- (theta c2 c3 / 2)) <= E wb x w) by (unfold E; apply exp_mono; lra).
    assert (Hh : exp (- (theta c2 c3 / 2)) * exp (- (theta c2 c3 / 2)) = c3 / c2).
    { rewrite <- exp_plus. replace (- (theta c2 c3 / 2) + - (theta c2 c3 / 2))
        with (- theta c2 c3) by field. apply exp_neg_theta. }
    assert (Hh0 : 0 < exp (- (theta c2 c3 / 2))) by apply exp_pos.
    (* c2 exp(-theta/2) = sqrt(c2 c3): both are positive with square c2 c3. *)
    assert (Hc : c2 * exp (- (theta c2 c3 / 2)) = sqrt (c2 * c3)).
    { assert (Hsq2 : (c2 * exp (- (theta c2 c3 / 2))) ^ 2 = c2 * c3).
      { replace ((c2 * exp (- (theta c2 c3 / 2))) ^ 2)
          with (c2 * c2 * (exp (- (theta c2 c3 / 2)) * exp (- (theta c2 c3 / 2)))) by ring.
        rewrite Hh. field. lra. }
      rewrite <- Hsq2. rewrite sqrt_pow2; [reflexivity|]. nra. }
    nra.
  - (* sqrt(c2 c3) > sqrt(c3 c3) = c3. *)
    assert (c3 * c3 < c2 * c3) by nra.
    nra.
Qed.

End Algebra.

(* Trajectories of one window driven by an arbitrary error signal x(.), from time t0:
   w differentiable at every t >= t0 with w'(t) = (c3 - c2 E(x(t), w(t))) w(t). Nothing is
   assumed of x (not even continuity): only its values enter. *)

Section Trajectory.

Variables c2 c3 wb t0 : R.
Hypothesis Hc3 : 0 < c3.
Hypothesis Hc32 : c3 < c2.
Hypothesis Hwb : 0 < wb.
Variables x w : R -> R.
Hypothesis Hw : forall t, t0 <= t -> is_derive w t ((c3 - c2 * E wb (x t) (w t)) * w t).

Lemma window_sq_derive (t : R) :
  t0 <= t -> is_derive (fun u => w u ^ 2) t (2 * (c3 - c2 * E wb (x t) (w t)) * w t ^ 2).
Proof.
  intros Ht. assert (H := sq_derive w t _ (Hw t Ht)).
  apply (is_derive_ext _ _ _ _ (fun _ => eq_refl)) in H.
  replace (2 * (c3 - c2 * E wb (x t) (w t)) * w t ^ 2)
    with (2 * w t * ((c3 - c2 * E wb (x t) (w t)) * w t)) by ring.
  exact H.
Qed.

Lemma window_continuous (t : R) : t0 <= t -> continuous w t.
Proof. intros Ht. apply (is_derive_continuous w t _ (Hw t Ht)). Qed.

(* The ceiling bound: if |x| <= r on [t0, t] then |w(t)| <= max(|w(t0)|, w*(r)).
   (Theorem 1 (b), Lemma 1's sigma ceiling, Lemma 3's gain.) *)
Lemma window_ceiling_bound (t r : R) :
  t0 <= t -> (forall u, t0 <= u <= t -> Rabs (x u) <= r) ->
  Rabs (w t) <= Rmax (Rabs (w t0)) (ceiling c2 c3 wb r).
Proof.
  intros Ht Hx.
  set (m := Rmax (Rabs (w t0)) (ceiling c2 c3 wb r)).
  assert (Hm0 : 0 <= m) by (unfold m; apply Rle_trans with (Rabs (w t0));
                              [apply Rabs_pos | apply Rmax_l]).
  apply abs_le_of_sq; [exact Hm0|].
  apply (barrier (fun u => w u ^ 2) t0 t (m ^ 2) Ht).
  - intros u Hu. apply (is_derive_continuous _ u _ (window_sq_derive u (proj1 Hu))).
  - apply sq_le_of_abs. apply Rmax_l.
  - intros u Hu Habove.
    assert (Hd := window_sq_derive u (Rlt_le _ _ (proj1 Hu))).
    split; [exists (2 * (c3 - c2 * E wb (x u) (w u)) * w u ^ 2); exact Hd|].
    derive_subst Hd.
    assert (Hr : Rabs (x u) <= r) by (apply Hx; lra).
    assert (Hc : ceiling c2 c3 wb (x u) <= m).
    { apply Rle_trans with (ceiling c2 c3 wb r); [|apply Rmax_r].
      apply ceiling_mono; auto.
      apply Rle_trans with r; [exact Hr|apply Rle_abs]. }
    assert (Hneg := above_ceiling_contracts c2 c3 wb Hc3 Hc32 Hwb (x u) (w u) m Hc Habove).
    assert (0 <= w u ^ 2) by nra. nra.
Qed.

(* The contraction of the horizons: if x^2 <= wb^2 theta on [t1, oo) (t1 >= t0), then
   |w(t)| <= |w(t1)| exp(-(sqrt(c2 c3) - c3)(t - t1)). *)
Lemma window_decay (t1 : R) :
  t0 <= t1 -> (forall u, t1 <= u -> x u ^ 2 <= wb ^ 2 * theta c2 c3) ->
  forall t, t1 <= t ->
  Rabs (w t) <= Rabs (w t1) * exp (- (sqrt (c2 * c3) - c3) * (t - t1)).
Proof.
  intros Ht1 Hx t Ht.
  set (k := sqrt (c2 * c3) - c3).
  assert (Hg := gronwall (fun u => w u ^ 2)
                  (fun u => 2 * (c3 - c2 * E wb (x u) (w u)) * w u ^ 2) (- 2 * k) t1).
  assert (Hsq : w t ^ 2 <= w t1 ^ 2 * exp (- 2 * k * (t - t1))).
  { apply Hg; [| |exact Ht].
    - intros u Hu. apply window_sq_derive. lra.
    - intros u Hu. destruct (contraction_rate c2 c3 wb Hc3 Hc32 Hwb (x u) (w u) (Hx u Hu))
        as [H1 _].
      unfold k. assert (0 <= w u ^ 2) by nra. nra. }
  apply abs_le_of_sq.
  - apply Rmult_le_pos; [apply Rabs_pos | apply Rlt_le, exp_pos].
  - replace ((Rabs (w t1) * exp (- k * (t - t1))) ^ 2)
      with (w t1 ^ 2 * (exp (- k * (t - t1)) * exp (- k * (t - t1)))).
    + rewrite <- exp_plus. replace (- k * (t - t1) + - k * (t - t1)) with (- 2 * k * (t - t1))
        by ring. exact Hsq.
    + rewrite <- (abs_sq (w t1)). ring.
Qed.

(* Decay outside a ball: if the rate is at most -kappa (kappa >= 0) wherever |x| <= r and
   w^2 >= m^2, and |x| <= r on [t0, t], then w(t)^2 <= m^2 + w(t0)^2 exp(-2 kappa (t - t0)).
   Lemma 3's ISS estimate and asymptotic gain are both instances. *)
Lemma window_decay_outside (r m kappa : R) :
  0 <= kappa ->
  (forall y v, Rabs y <= r -> m ^ 2 <= v ^ 2 -> c3 - c2 * E wb y v <= - kappa) ->
  forall t, t0 <= t -> (forall u, t0 <= u <= t -> Rabs (x u) <= r) ->
  w t ^ 2 <= m ^ 2 + w t0 ^ 2 * exp (- 2 * kappa * (t - t0)).
Proof.
  intros Hk Hrate t Ht Hx.
  set (g := fun u => w u ^ 2 - m ^ 2 - w t0 ^ 2 * exp (- 2 * kappa * (u - t0))).
  set (dg := fun u => 2 * (c3 - c2 * E wb (x u) (w u)) * w u ^ 2
                      + 2 * kappa * (w t0 ^ 2 * exp (- 2 * kappa * (u - t0)))).
  assert (Hgd : forall u, t0 <= u -> is_derive g u (dg u)).
  { intros u Hu. unfold g, dg.
    assert (Hd := Hw u Hu).
    auto_derive.
    - repeat split; try exact I. eexists; exact Hd.
    - derive_subst Hd. unfold Rminus. ring. }
  assert (Hg : g t <= 0).
  { apply (barrier g t0 t 0 Ht).
    - intros u Hu. apply (is_derive_continuous g u _ (Hgd u (proj1 Hu))).
    - unfold g. replace (t0 - t0) with 0 by ring. rewrite Rmult_0_r, exp_0.
      assert (0 <= m ^ 2) by apply pow2_ge_0. lra.
    - intros u Hu Hpos.
      assert (Hd := Hgd u (Rlt_le _ _ (proj1 Hu))).
      split; [exists (dg u); exact Hd|]. derive_subst Hd.
      unfold g in Hpos. unfold dg.
      set (e := w t0 ^ 2 * exp (- 2 * kappa * (u - t0))) in *.
      assert (He : 0 <= e) by (unfold e; apply Rmult_le_pos; [apply pow2_ge_0 |
                                                            apply Rlt_le, exp_pos]).
      assert (Hm : m ^ 2 <= w u ^ 2) by lra.
      assert (Hr := Hrate (x u) (w u) (Hx u (conj (Rlt_le _ _ (proj1 Hu)) (proj2 Hu))) Hm).
      assert (0 <= m ^ 2) by apply pow2_ge_0.
      assert (0 <= w u ^ 2) by apply pow2_ge_0.
      nra. }
  unfold g in Hg. lra.
Qed.

End Trajectory.

(* W.zero-equilibrium, for any rates c2, c3 > 0 and any error signal: a window whose state
   is 0 at t0 stays 0. (Grönwall on w^2 with w^2' <= 2 c3 w^2.) *)
Lemma window_zero (c2 c3 wb t0 : R) (x w : R -> R) :
  0 < c2 -> 0 < wb ->
  (forall t, t0 <= t -> is_derive w t ((c3 - c2 * E wb (x t) (w t)) * w t)) ->
  w t0 = 0 -> forall t, t0 <= t -> w t = 0.
Proof.
  intros Hc2 Hwb Hw H0 t Ht.
  assert (Hsq : w t ^ 2 <= w t0 ^ 2 * exp (2 * Rabs c3 * (t - t0))).
  { apply (gronwall (fun u => w u ^ 2)
             (fun u => 2 * w u * ((c3 - c2 * E wb (x u) (w u)) * w u))); [| |exact Ht].
    - intros u Hu. apply sq_derive, Hw, Hu.
    - intros u Hu. assert (0 < E wb (x u) (w u)) by apply E_pos.
      assert (0 <= w u ^ 2) by apply pow2_ge_0.
      assert (c3 <= Rabs c3) by apply Rle_abs.
      assert (0 <= c2 * E wb (x u) (w u) * w u ^ 2).
      { apply Rmult_le_pos; [|exact H1]. apply Rmult_le_pos; lra. }
      replace (2 * w u * ((c3 - c2 * E wb (x u) (w u)) * w u))
        with (2 * c3 * w u ^ 2 - 2 * (c2 * E wb (x u) (w u) * w u ^ 2)) by ring.
      nra. }
  rewrite H0 in Hsq. replace (0 ^ 2 * exp (2 * Rabs c3 * (t - t0))) with 0 in Hsq by ring.
  assert (0 <= w t ^ 2) by apply pow2_ge_0.
  assert (w t ^ 2 = 0) by lra. nra.
Qed.

(* Necessity of c2 > c3 (T1.necessity, L3.necessity): with 0 < c2 <= c3 the state's modulus
   never decreases, |w(t)| >= |w(t0)| e^{(c3 - c2)(t - t0)}, whatever the error signal. *)
Lemma window_necessity (c2 c3 wb t0 : R) (x w : R -> R) :
  0 < c2 -> c2 <= c3 -> 0 < wb ->
  (forall t, t0 <= t -> is_derive w t ((c3 - c2 * E wb (x t) (w t)) * w t)) ->
  (forall s t, t0 <= s -> s <= t -> Rabs (w s) <= Rabs (w t)) /\
  (forall t, t0 <= t -> Rabs (w t0) * exp ((c3 - c2) * (t - t0)) <= Rabs (w t)).
Proof.
  intros Hc2 Hc23 Hwb Hw.
  assert (Hd : forall u, t0 <= u ->
            is_derive (fun u => w u ^ 2) u (2 * w u * ((c3 - c2 * E wb (x u) (w u)) * w u)))
    by (intros u Hu; apply sq_derive, Hw, Hu).
  assert (Hrate : forall u, (c3 - c2) <= c3 - c2 * E wb (x u) (w u)).
  { intros u. assert (E wb (x u) (w u) <= 1) by (apply E_le_1, Hwb). nra. }
  split.
  - intros s t Hs Hst.
    assert (Hsq : w s ^ 2 <= w t ^ 2).
    { apply (nondecreasing_on (fun u => w u ^ 2)
               (fun u => 2 * w u * ((c3 - c2 * E wb (x u) (w u)) * w u)) s t Hst).
      - intros u Hu. apply Hd. lra.
      - intros u Hu. specialize (Hrate u). assert (0 <= w u ^ 2) by apply pow2_ge_0. nra. }
    apply abs_le_of_sq; [apply Rabs_pos|]. rewrite abs_sq. exact Hsq.
  - intros t Ht.
    assert (Hsq : w t0 ^ 2 * exp (2 * (c3 - c2) * (t - t0)) <= w t ^ 2).
    { apply (gronwall_lower (fun u => w u ^ 2)
               (fun u => 2 * w u * ((c3 - c2 * E wb (x u) (w u)) * w u))); [| |exact Ht].
      - exact Hd.
      - intros u Hu. specialize (Hrate u). assert (0 <= w u ^ 2) by apply pow2_ge_0. nra. }
    assert (Hexp : exp (2 * (c3 - c2) * (t - t0))
                   = exp ((c3 - c2) * (t - t0)) * exp ((c3 - c2) * (t - t0))).
    { rewrite <- exp_plus. f_equal. ring. }
    rewrite Hexp in Hsq.
    assert (0 < exp ((c3 - c2) * (t - t0))) by apply exp_pos.
    assert (0 <= Rabs (w t0)) by apply Rabs_pos.
    assert (0 <= Rabs (w t)) by apply Rabs_pos.
    rewrite <- (abs_sq (w t0)), <- (abs_sq (w t)) in Hsq.
    nra.
Qed.

Lemma ceiling_abs (c2 c3 wb x : R) : ceiling c2 c3 wb (Rabs x) = ceiling c2 c3 wb x.
Proof. unfold ceiling. rewrite abs_sq. reflexivity. Qed.
