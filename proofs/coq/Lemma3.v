(* Lemma 3 (proofs/lemma-3.md): each rho window (15),
     rho' = (H3 - H2 E(s, rho)) rho,   E = exp (- s^2 / (2 (rb^2 + rho^2)))   (rho_bar squared, E1)
   is ISS with input s, for H2 > H3 > 0, rb > 0. The input s is any function of time (only
   its values enter); rho is differentiable at every t >= 0 with the derivative above.
   theta = ln(H2/H3), rho*(r) = sqrt(max(0, r^2/(2 theta) - rb^2)) the ceiling. *)

From Coq Require Import Reals Psatz.
From Coquelicot Require Import Coquelicot.
From AVA Require Import Comparison Window.
Open Scope R_scope.

Section Lemma3.

Variables H2 H3 rb : R.
Hypothesis HH3 : 0 < H3.
Hypothesis HH32 : H3 < H2.
Hypothesis Hrb : 0 < rb.
Variables s rho : R -> R.
Hypothesis Hrho : forall t, 0 <= t ->
  is_derive rho t ((H3 - H2 * E rb (s t) (rho t)) * rho t).

Let Hrho_from (t0 : R) : 0 <= t0 -> forall t, t0 <= t ->
  is_derive rho t ((H3 - H2 * E rb (s t) (rho t)) * rho t).
Proof. intros H0 t Ht. apply Hrho. lra. Qed.

(* obligation: L3.rho-ceiling *)
(* If |s| <= r on [0, t] then |rho(t)| <= max(|rho(0)|, rho*(r)), and rho*(r) <= r/sqrt(2 theta). *)
Lemma L3_rho_ceiling (t r : R) :
  0 <= t -> (forall u, 0 <= u <= t -> Rabs (s u) <= r) ->
  Rabs (rho t) <= Rmax (Rabs (rho 0)) (ceiling H2 H3 rb r) /\
  ceiling H2 H3 rb r <= r / sqrt (2 * theta H2 H3).
Proof.
  intros Ht Hs. split.
  - exact (window_ceiling_bound H2 H3 rb 0 HH3 HH32 Hrb s rho Hrho t r Ht Hs).
  - assert (Hr : 0 <= r) by (apply Rle_trans with (Rabs (s 0)); [apply Rabs_pos | apply Hs; lra]).
    rewrite <- (Rabs_pos_eq r Hr) at 2. apply ceiling_le_gain; assumption.
Qed.

(* The uniform contraction margin of the ISS estimate: kappa0 = H2 e^{-theta/4} - H3 > 0. *)
Lemma L3_kappa0_pos : 0 < H2 * exp (- (theta H2 H3 / 4)) - H3.
Proof.
  assert (Ht := theta_pos H2 H3 HH3 HH32).
  assert (exp (- theta H2 H3) < exp (- (theta H2 H3 / 4))) by (apply exp_increasing; lra).
  rewrite (exp_neg_theta H2 H3 HH3 HH32) in H.
  apply (Rmult_lt_compat_l H2) in H; [|lra].
  replace (H2 * (H3 / H2)) with H3 in H by (field; lra). lra.
Qed.

(* The ISS estimate from any start time tau >= 0: if |s| <= r on [tau, t],
     |rho(t)| <= |rho(tau)| e^{-kappa0 (t - tau)} + 2 r / sqrt(2 theta). *)
Lemma L3_iss_from (tau t r : R) :
  0 <= tau -> tau <= t -> (forall u, tau <= u <= t -> Rabs (s u) <= r) ->
  Rabs (rho t) <= Rabs (rho tau) * exp (- (H2 * exp (- (theta H2 H3 / 4)) - H3) * (t - tau))
                  + 2 * r / sqrt (2 * theta H2 H3).
Proof.
  intros Htau Ht Hs.
  assert (Hk := L3_kappa0_pos).
  set (k0 := H2 * exp (- (theta H2 H3 / 4)) - H3) in *.
  assert (Hth := theta_pos H2 H3 HH3 HH32).
  assert (Hr : 0 <= r) by (apply Rle_trans with (Rabs (s tau)); [apply Rabs_pos | apply Hs; lra]).
  assert (Hq0 : 0 < sqrt (2 * theta H2 H3)) by (apply sqrt_lt_R0; lra).
  assert (Hq : sqrt (2 * theta H2 H3) ^ 2 = 2 * theta H2 H3) by (apply pow2_sqrt; lra).
  set (m := 2 * r / sqrt (2 * theta H2 H3)).
  assert (Hm0 : 0 <= m) by (unfold m; apply Rmult_le_pos; [lra | apply Rlt_le, Rinv_0_lt_compat, Hq0]).
  assert (Hm2 : m ^ 2 * theta H2 H3 = 2 * r ^ 2).
  { unfold m, Rdiv. rewrite Rpow_mult_distr, pow_inv, Hq. field. lra. }
  assert (Hrate : forall y w, Rabs y <= r -> m ^ 2 <= w ^ 2 -> H3 - H2 * E rb y w <= - k0).
  { intros y w Hy Hw.
    (* V <= theta/4: (theta/4) 2 (rb^2 + w^2) >= theta w^2 / 2 >= theta m^2 / 2 = r^2 >= y^2. *)
    assert (Hy2 : y ^ 2 <= r ^ 2) by (apply sq_le_of_abs, Hy).
    assert (HV : V rb y w <= theta H2 H3 / 4).
    { unfold V. assert (Hs0 : 0 < rb ^ 2 + w ^ 2) by (apply spread_pos, Hrb).
      apply (Rmult_le_reg_r (2 * (rb ^ 2 + w ^ 2))); [lra|].
      unfold Rdiv at 1. rewrite Rmult_assoc, Rinv_l by lra.
      assert (theta H2 H3 * m ^ 2 <= theta H2 H3 * w ^ 2) by (apply Rmult_le_compat_l; lra).
      assert (0 <= rb ^ 2) by apply pow2_ge_0.
      nra. }
    assert (HE : exp (- (theta H2 H3 / 4)) <= E rb y w) by (unfold E; apply exp_mono; lra).
    unfold k0. nra. }
  assert (Hsq := window_decay_outside H2 H3 rb tau s rho (Hrho_from tau Htau) r m k0
                   (Rlt_le _ _ Hk) Hrate t Ht Hs).
  apply abs_le_of_sq.
  - apply Rplus_le_le_0_compat; [apply Rmult_le_pos; [apply Rabs_pos | apply Rlt_le, exp_pos]|].
    exact Hm0.
  - fold m. assert (He : exp (- 2 * k0 * (t - tau)) = exp (- k0 * (t - tau)) ^ 2).
    { simpl. rewrite Rmult_1_r, <- exp_plus. f_equal. ring. }
    rewrite He in Hsq.
    assert (0 <= Rabs (rho tau) * exp (- k0 * (t - tau)))
      by (apply Rmult_le_pos; [apply Rabs_pos | apply Rlt_le, exp_pos]).
    rewrite <- (abs_sq (rho tau)) in Hsq. nra.
Qed.

(* obligation: L3.iss *)
(* An explicit ISS estimate (no appeal to Sontag and Wang needed): if |s| <= r on [0, t],
     |rho(t)| <= |rho(0)| e^{-kappa0 t} + 2 r / sqrt(2 theta),   kappa0 = H2 e^{-theta/4} - H3 > 0;
   beta(a, t) = a e^{-kappa0 t} is class KL and gamma(r) = 2r/sqrt(2 theta) class K. *)
Lemma L3_iss (t r : R) :
  0 <= t -> (forall u, 0 <= u <= t -> Rabs (s u) <= r) ->
  0 < H2 * exp (- (theta H2 H3 / 4)) - H3 /\
  Rabs (rho t) <= Rabs (rho 0) * exp (- (H2 * exp (- (theta H2 H3 / 4)) - H3) * t)
                  + 2 * r / sqrt (2 * theta H2 H3).
Proof.
  intros Ht Hs. split; [exact L3_kappa0_pos|].
  assert (H := L3_iss_from 0 t r (Rle_refl 0) Ht Hs). replace (t - 0) with t in H by ring.
  exact H.
Qed.

(* Decay above the gain, with a margin for every eps > 0, including the boundary case
   r = rb sqrt(2 theta) where rho*(r) = 0: if |s| <= r from t0 on, then for every eps > 0,
   eventually |rho| <= rho*(r) + eps. *)
Lemma L3_gain_eventually (t0 r : R) :
  0 <= t0 -> (forall t, t0 <= t -> Rabs (s t) <= r) ->
  forall eps, 0 < eps -> exists T, t0 <= T /\ forall t, T <= t ->
    Rabs (rho t) <= ceiling H2 H3 rb r + eps.
Proof.
  intros Ht0 Hs eps Heps.
  set (c := ceiling H2 H3 rb r).
  assert (Hc0 : 0 <= c) by apply ceiling_nonneg.
  set (m := c + eps / 2).
  (* The margin: at |s| = r, rho = m the window contracts strictly (m^2 > c^2). *)
  assert (Hcontract : H3 - H2 * E rb r m < 0).
  { apply (above_ceiling_contracts H2 H3 rb HH3 HH32 Hrb r m c (Rle_refl c)).
    unfold m. nra. }
  set (k := - (H3 - H2 * E rb r m)).
  assert (Hk : 0 < k) by (unfold k; lra).
  assert (Hrate : forall y w, Rabs y <= r -> m ^ 2 <= w ^ 2 -> H3 - H2 * E rb y w <= - k).
  { intros y w Hy Hw. unfold k.
    assert (Hy2 : y ^ 2 <= r ^ 2) by (apply sq_le_of_abs, Hy).
    assert (HE : E rb r m <= E rb y w).
    { unfold E, V. apply exp_mono. apply Ropp_le_contravar.
      assert (Hs1 : 0 < rb ^ 2 + m ^ 2) by (apply spread_pos, Hrb).
      assert (Hs2 : 0 < rb ^ 2 + w ^ 2) by (apply spread_pos, Hrb).
      unfold Rdiv. apply Rle_trans with (r ^ 2 * / (2 * (rb ^ 2 + w ^ 2))).
      - apply Rmult_le_compat_r; [apply Rlt_le, Rinv_0_lt_compat; lra | exact Hy2].
      - apply Rmult_le_compat_l; [apply pow2_ge_0|]. apply Rinv_le_contravar; lra. }
    nra. }
  destruct (exp_eventually_below (rho t0 ^ 2) (2 * k) t0 ((c + eps) ^ 2 - m ^ 2))
    as [T [HT HTb]].
  - apply pow2_ge_0.
  - lra.
  - unfold m. nra.
  - exists T. split; [exact HT|]. intros t Ht.
    assert (Hsq := window_decay_outside H2 H3 rb t0 s rho (Hrho_from t0 Ht0) r m k
                     (Rlt_le _ _ Hk) Hrate t (Rle_trans _ _ _ HT Ht)).
    assert (Hsq' := Hsq (fun u Hu => Hs u (proj1 Hu))).
    specialize (HTb t Ht).
    replace (- 2 * k * (t - t0)) with (- (2 * k) * (t - t0)) in Hsq' by ring.
    apply abs_le_of_sq; [lra|]. lra.
Qed.

(* rho* is right-continuous: rho*(r + eta) <= rho*(r) + eps/2 for a small enough eta > 0. *)
Lemma ceiling_right_continuous (r eps : R) :
  0 <= r -> 0 < eps ->
  exists eta, 0 < eta /\ ceiling H2 H3 rb (r + eta) <= ceiling H2 H3 rb r + eps / 2.
Proof.
  intros Hr Heps.
  assert (Hth := theta_pos H2 H3 HH3 HH32).
  set (eta := Rmin 1 (eps ^ 2 * theta H2 H3 / (2 * (2 * r + 1)))).
  assert (He0 : 0 < eta).
  { apply Rmin_pos; [lra|]. apply Rdiv_lt_0_compat; [|lra]. apply Rmult_lt_0_compat; [apply pow_lt|]; lra. }
  assert (He1 : eta <= 1) by apply Rmin_l.
  assert (He2 : eta <= eps ^ 2 * theta H2 H3 / (2 * (2 * r + 1))) by apply Rmin_r.
  exists eta. split; [exact He0|].
  set (c := ceiling H2 H3 rb r). assert (Hc0 : 0 <= c) by apply ceiling_nonneg.
  rewrite <- (Rabs_pos_eq (ceiling H2 H3 rb (r + eta))) by apply ceiling_nonneg.
  apply abs_le_of_sq; [assert (0 <= c) by apply ceiling_nonneg; lra|].
  rewrite ceiling_sq.
  assert (Hcs : c ^ 2 = Rmax 0 (r ^ 2 / (2 * theta H2 H3) - rb ^ 2))
    by apply ceiling_sq.
  (* max(0, a + d) <= max(0, a) + d for d >= 0, with d = ((r+eta)^2 - r^2)/(2 theta). *)
  set (d := ((r + eta) ^ 2 - r ^ 2) / (2 * theta H2 H3)).
  assert (Hd0 : 0 <= d) by (unfold d; apply Rmult_le_pos; [nra | apply Rlt_le, Rinv_0_lt_compat; lra]).
  assert (Hd : d <= eps ^ 2 / 4).
  { unfold d. apply (Rmult_le_reg_r (2 * theta H2 H3)); [lra|].
    unfold Rdiv at 1. rewrite Rmult_assoc, Rinv_l, Rmult_1_r by lra.
    assert (Hprod : eta * (2 * r + 1) <= eps ^ 2 * theta H2 H3 / 2).
    { apply (Rmult_le_compat_r (2 * r + 1)) in He2; [|lra].
      replace (eps ^ 2 * theta H2 H3 / (2 * (2 * r + 1)) * (2 * r + 1))
        with (eps ^ 2 * theta H2 H3 / 2) in He2 by (field; lra). exact He2. }
    assert (eta * eta <= eta) by nra. nra. }
  assert (Hsplit : (r + eta) ^ 2 / (2 * theta H2 H3) - rb ^ 2
                   = (r ^ 2 / (2 * theta H2 H3) - rb ^ 2) + d) by (unfold d; field; lra).
  rewrite Hsplit.
  assert (Hmax : Rmax 0 ((r ^ 2 / (2 * theta H2 H3) - rb ^ 2) + d)
                 <= Rmax 0 (r ^ 2 / (2 * theta H2 H3) - rb ^ 2) + d).
  { apply Rmax_lub.
    - assert (0 <= Rmax 0 (r ^ 2 / (2 * theta H2 H3) - rb ^ 2)) by apply Rmax_l. lra.
    - assert (r ^ 2 / (2 * theta H2 H3) - rb ^ 2 <= Rmax 0 (r ^ 2 / (2 * theta H2 H3) - rb ^ 2))
        by apply Rmax_r. lra. }
  rewrite <- Hcs in Hmax.
  assert (0 <= c) by apply ceiling_nonneg. nra.
Qed.

(* obligation: L3.asymptotic-gain *)
(* The asymptotic gain, with the boundary case r = rb sqrt(2 theta) (rho*(r) = 0) included:
   (i)   if |s| <= r from t0 on, then for every eps > 0 eventually |rho| <= rho*(r) + eps;
   (ii)  if limsup |s| <= r (for every eta > 0, eventually |s| <= r + eta), then
         limsup |rho| <= rho*(r) (for every eps > 0, eventually |rho| <= rho*(r) + eps);
   (iii) rho*(r) <= gamma(r) = r / sqrt(2 theta), and gamma is class K (0 at 0, strictly
         increasing, continuous): limsup |rho| <= gamma(limsup |s|). *)
Lemma L3_asymptotic_gain :
  (forall t0 r, 0 <= t0 -> (forall t, t0 <= t -> Rabs (s t) <= r) ->
     forall eps, 0 < eps -> exists T, t0 <= T /\ forall t, T <= t ->
       Rabs (rho t) <= ceiling H2 H3 rb r + eps) /\
  (forall r, 0 <= r ->
     (forall eta, 0 < eta -> exists T, 0 <= T /\ forall t, T <= t -> Rabs (s t) <= r + eta) ->
     forall eps, 0 < eps -> exists T, 0 <= T /\ forall t, T <= t ->
       Rabs (rho t) <= ceiling H2 H3 rb r + eps) /\
  (forall r, 0 <= r -> ceiling H2 H3 rb r <= r / sqrt (2 * theta H2 H3)) /\
  (0 / sqrt (2 * theta H2 H3) = 0 /\
   (forall r1 r2, r1 < r2 -> r1 / sqrt (2 * theta H2 H3) < r2 / sqrt (2 * theta H2 H3)) /\
   (forall r, continuous (fun r => r / sqrt (2 * theta H2 H3)) r)).
Proof.
  assert (Hth := theta_pos H2 H3 HH3 HH32).
  assert (Hq0 : 0 < sqrt (2 * theta H2 H3)) by (apply sqrt_lt_R0; lra).
  split; [exact L3_gain_eventually|].
  split.
  - intros r Hr Hs eps Heps.
    destruct (ceiling_right_continuous r eps Hr Heps) as [eta [Heta Hc]].
    destruct (Hs eta Heta) as [T0 [HT0 HT0b]].
    destruct (L3_gain_eventually T0 (r + eta) HT0 HT0b (eps / 2) ltac:(lra)) as [T [HT HTb]].
    exists T. split; [lra|]. intros t Ht. specialize (HTb t Ht). lra.
  - split.
    + intros r Hr. rewrite <- (Rabs_pos_eq r Hr) at 2. apply ceiling_le_gain; assumption.
    + split; [unfold Rdiv; ring|]. split.
      * intros r1 r2 H. unfold Rdiv. apply Rmult_lt_compat_r; [apply Rinv_0_lt_compat, Hq0 | exact H].
      * intros r. unfold Rdiv.
        apply (continuous_mult (fun r => r) (fun _ => / sqrt (2 * theta H2 H3))).
        -- apply continuous_id.
        -- apply continuous_const.
Qed.

(* obligation: L3.converging-input *)
(* s -> 0 implies rho -> 0. *)
Lemma L3_converging_input :
  (forall eta, 0 < eta -> exists T, 0 <= T /\ forall t, T <= t -> Rabs (s t) <= eta) ->
  forall eps, 0 < eps -> exists T, 0 <= T /\ forall t, T <= t -> Rabs (rho t) <= eps.
Proof.
  intros Hs eps Heps.
  destruct L3_asymptotic_gain as [_ [Hlimsup _]].
  assert (Hc : ceiling H2 H3 rb 0 = 0).
  { apply (ceiling_zero_iff H2 H3 rb HH3 HH32 Hrb). rewrite Rabs_R0.
    apply Rmult_le_pos; [lra | apply sqrt_pos]. }
  destruct (Hlimsup 0 (Rle_refl 0)) with (eps := eps) as [T [HT HTb]]; [|exact Heps|].
  - intros eta Heta. destruct (Hs eta Heta) as [T [HT HTb]]. exists T. split; [exact HT|].
    intros t Ht. rewrite Rplus_0_l. apply HTb, Ht.
  - exists T. split; [exact HT|]. intros t Ht. specialize (HTb t Ht). rewrite Hc in HTb. lra.
Qed.

End Lemma3.

(* obligation: L3.necessity *)
(* With H3 >= H2 (> 0) the rho window never contracts, for any input s (s = 0 included):
   |rho| is nondecreasing and |rho(t)| >= |rho(0)| e^{(H3 - H2) t}. *)
Lemma L3_necessity (H2 H3 rb : R) (s rho : R -> R) :
  0 < H2 -> H2 <= H3 -> 0 < rb ->
  (forall t, 0 <= t -> is_derive rho t ((H3 - H2 * E rb (s t) (rho t)) * rho t)) ->
  (forall u t, 0 <= u -> u <= t -> Rabs (rho u) <= Rabs (rho t)) /\
  (forall t, 0 <= t -> Rabs (rho 0) * exp ((H3 - H2) * t) <= Rabs (rho t)).
Proof.
  intros HH2 HH23 Hrb Hrho.
  destruct (window_necessity H2 H3 rb 0 s rho HH2 HH23 Hrb Hrho) as [Hm He].
  split; [exact Hm|]. intros t Ht. specialize (He t Ht). replace (t - 0) with t in He by ring.
  exact He.
Qed.
