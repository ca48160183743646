(* The errata (proofs/errata.md) whose content is a statement about real numbers:
   E2 (the tanh saturation), E4 (the reference acceleration carries a_d), E8 (the unforced
   downstream is UGAS, with rates that depend on the initial state only, not on the initial
   time), E9 (the explicit c of (18)). *)

From Coq Require Import Reals Psatz.
From Coquelicot Require Import Coquelicot.
From AVA Require Import Comparison Window Global Theorem1 Theorem2 Lemma4.
Open Scope R_scope.

(* obligation: E2.tanh-saturation *)
(* v(x) = -b tanh(kx/b), b, k > 0: |v(x)| < b, and b is the least bound (no stray factor);
   x v(x) <= 0; v'(0) = -k; and stable_tanh's large-argument formula
   (1 - e^{-2a})/(1 + e^{-2a}), odd-extended, is tanh exactly. *)
Lemma E2_tanh_saturation (b k : R) :
  0 < b -> 0 < k ->
  (forall x, Rabs (tanh_sat b k x) < b) /\
  (forall eps, 0 < eps < 1 -> exists x, b * (1 - eps) < Rabs (tanh_sat b k x)) /\
  (forall x, x * tanh_sat b k x <= 0) /\
  is_derive (tanh_sat b k) 0 (- k) /\
  (forall a, tanh a = (1 - exp (-2 * a)) / (1 + exp (-2 * a)) /\ tanh (- a) = - tanh a).
Proof.
  intros Hb Hk.
  split; [exact (tanh_sat_bound b k Hb)|].
  split; [exact (tanh_sat_bound_sharp b k Hb Hk)|].
  split; [exact (tanh_sat_sector b k Hb Hk)|].
  split.
  - rewrite <- (tanh_sat_slope_0 b k). apply tanh_sat_derive, Hb.
  - intros a. split; [apply tanh_large_branch | apply tanh_odd].
Qed.

(* obligation: E4.reference-acceleration *)
(* With s = (v - v_d) - w(xi_tilde, sigma) (6) and v_r = v - s (errata E3), along a motion
   with xi_tilde' = v - v_d, the reference acceleration is
     a_r = d(v - s)/dt = a_d + (dw/dx)(v - v_d) + (dw/dsigma) sigma',
   with a_d of coefficient one (the printed (v' - a_d) - s' would drop it). *)
Lemma E4_reference_acceleration (K1 sb : R) (v dv : R -> R) (vel xi sigma vd : R -> R)
    (t ds ad : R) :
  0 < sb -> (forall y, is_derive v y (dv y)) ->
  is_derive xi t (vel t - vd t) -> is_derive sigma t ds -> is_derive vd t ad ->
  is_derive (fun u => vel u - ((vel u - vd u) - drift K1 sb v (xi u) (sigma u))) t
    (ad + d_drift_d_error K1 sb v dv (xi t) (sigma t) * (vel t - vd t)
        + d_drift_d_sigma K1 sb v (xi t) (sigma t) * ds).
Proof.
  intros Hsb Hv Hxi Hsig Hvd.
  apply (is_derive_ext (fun u => vd u + drift K1 sb v (xi u) (sigma u))).
  - assert (Heq : forall u : R, vd u + drift K1 sb v (xi u) (sigma u)
                               = vel u - ((vel u - vd u) - drift K1 sb v (xi u) (sigma u)))
      by (intros u; ring).
    exact Heq.
  - apply C_reference_acceleration; assumption.
Qed.

(* Shifting time: a solution from t0 is a solution from 0 of the same autonomous system. *)
Lemma shift_derive (f : R -> R) (t0 u l : R) :
  is_derive f (u + t0) l -> is_derive (fun u => f (u + t0)) u l.
Proof.
  intros H. auto_derive.
  - eexists; exact H.
  - derive_subst H. ring.
Qed.

(* obligation: E8.autonomous-ugas *)
(* The unforced downstream of one joint (s = 0, sector-abiding v) is UGAS: for every r, eps
   there is one T, depending on r, eps and the gains only, such that every solution from
   any initial time t0 with |xi(t0)|, |sigma(t0)| <= r satisfies
     |xi(t)| <= |xi(t0)| exp(-K1 exp(-r^2/(2 sb^2)) (t - t0))      for t >= t0,
     |sigma(t)| <= max(|sigma(t0)|, sigma*(xi(t0)))                 for t >= t0,
     |xi(t)| <= eps and |sigma(t)| <= eps                            for t >= t0 + T.
   (The rate depends on the initial state only, and nothing on t0.) *)
Lemma E8_autonomous_ugas (K1 K2 K3 sb : R) (v : R -> R) :
  0 < K1 -> 0 < K3 -> K3 < K2 -> 0 < sb -> (forall y, y * v y <= 0) ->
  forall r eps, 0 < r -> 0 < eps ->
  exists T, 0 <= T /\
  forall (t0 : R) (xi sigma : R -> R),
  (forall t, t0 <= t -> is_derive xi t
     (- K1 * E sb (xi t) (sigma t) * xi t + (1 - E sb (xi t) (sigma t)) * v (xi t))) ->
  (forall t, t0 <= t -> is_derive sigma t ((K3 - K2 * E sb (xi t) (sigma t)) * sigma t)) ->
  Rabs (xi t0) <= r -> Rabs (sigma t0) <= r ->
  (forall t, t0 <= t ->
     Rabs (xi t) <= Rabs (xi t0) * exp (- (K1 * exp (- (r ^ 2 / (2 * sb ^ 2)))) * (t - t0))) /\
  (forall t, t0 <= t -> Rabs (sigma t) <= Rmax (Rabs (sigma t0)) (ceiling K2 K3 sb (xi t0))) /\
  (forall t, t0 + T <= t -> Rabs (xi t) <= eps /\ Rabs (sigma t) <= eps).
Proof.
  intros HK1 HK3 HK32 Hsb Hv r eps Hr Heps.
  destruct (ds_e_bar K2 K3 HK3 HK32) as [He1 [He2 He3]].
  set (eb := (1 + K3 / K2) / 2) in *.
  assert (Heb0 : 0 < eb) by (assert (0 < K3 / K2) by (apply Rdiv_lt_0_compat; lra); unfold eb; lra).
  set (m := - ln eb).
  assert (Hm : 0 < m) by (unfold m; assert (ln eb < 0) by (rewrite <- ln_1; apply ln_increasing; lra); lra).
  set (cr := exp (- (r ^ 2 / (2 * sb ^ 2)))).
  assert (Hcr : 0 < cr) by apply exp_pos.
  set (B := Rmax r (ceiling K2 K3 sb r)).
  assert (HB : 0 <= B) by (unfold B; apply Rle_trans with r; [lra | apply Rmax_l]).
  (* T1: from then on the error is small enough for E >= e_bar; T2: sigma's decay;
     T3: the error's. All depend on r, eps and the gains only. *)
  destruct (exp_eventually_below (r ^ 2) (2 * (K1 * cr)) 0 (2 * sb ^ 2 * m)) as [T1 [HT1 HT1b]].
  { apply pow2_ge_0. } { apply Rmult_lt_0_compat; [lra|]. apply Rmult_lt_0_compat; lra. }
  { apply Rmult_lt_0_compat; [nra|lra]. }
  destruct (exp_eventually_below B ((K2 - K3) / 2) T1 eps) as [T2 [HT2 HT2b]];
    [exact HB | lra | exact Heps |].
  destruct (exp_eventually_below r (K1 * cr) 0 eps) as [T3 [HT3 HT3b]];
    [lra | apply Rmult_lt_0_compat; lra | exact Heps |].
  exists (Rmax T2 T3). split; [apply Rle_trans with T3; [exact HT3 | apply Rmax_r]|].
  intros t0 xi sigma Hxi Hsig Hx0 Hs0.
  (* The shifted solution X(u) = xi(u + t0), S(u) = sigma(u + t0) starts at u = 0. *)
  set (X := fun u => xi (u + t0)). set (S := fun u => sigma (u + t0)).
  assert (HX : forall u, 0 <= u -> is_derive X u
            (- K1 * E sb (X u) (S u) * X u + (1 - E sb (X u) (S u)) * v (X u))).
  { intros u Hu. apply shift_derive, Hxi. lra. }
  assert (HS : forall u, 0 <= u -> is_derive S u ((K3 - K2 * E sb (X u) (S u)) * S u)).
  { intros u Hu. apply shift_derive, Hsig. lra. }
  assert (HX0 : X 0 = xi t0) by (unfold X; f_equal; ring).
  assert (HS0 : S 0 = sigma t0) by (unfold S; f_equal; ring).
  assert (Hshift : forall t, X (t - t0) = xi t /\ S (t - t0) = sigma t)
    by (intros t; unfold X, S; split; f_equal; ring).
  (* The error bound, uniform: c0(X) >= cr. *)
  assert (HXd : forall u, 0 <= u -> Rabs (X u) <= Rabs (X 0) * exp (- (K1 * cr) * u)).
  { intros u Hu. apply Rle_trans with (1 := ds_error_decay K1 sb HK1 Hsb v Hv X S HX u Hu).
    apply Rmult_le_compat_l; [apply Rabs_pos|]. apply exp_mono.
    assert (cr <= exp (- (X 0 ^ 2 / (2 * sb ^ 2)))).
    { unfold cr. apply exp_mono. apply Ropp_le_contravar. unfold Rdiv.
      apply Rmult_le_compat_r; [apply Rlt_le, Rinv_0_lt_compat; nra|].
      apply sq_le_of_abs. rewrite HX0. exact Hx0. }
    assert (0 <= K1 * (exp (- (X 0 ^ 2 / (2 * sb ^ 2))) - cr)) by (apply Rmult_le_pos; lra).
    nra. }
  assert (Hsig_bound : forall u, 0 <= u ->
            Rabs (S u) <= Rmax (Rabs (S 0)) (ceiling K2 K3 sb (X 0)))
    by exact (ds_sigma_bound K1 K2 K3 sb HK1 HK3 HK32 Hsb v Hv X S HX HS).
  split; [|split].
  - intros t Ht. destruct (Hshift t) as [<- _]. rewrite <- HX0. apply HXd. lra.
  - intros t Ht. destruct (Hshift t) as [_ <-]. rewrite <- HS0, <- HX0. apply Hsig_bound. lra.
  - intros t Ht. assert (H2 := Rmax_l T2 T3). assert (H3 := Rmax_r T2 T3).
    destruct (Hshift t) as [<- <-]. set (u := t - t0). assert (Hu : Rmax T2 T3 <= u) by (unfold u; lra).
    split.
    + apply Rle_trans with (1 := HXd u ltac:(lra)).
      specialize (HT3b u ltac:(lra)). replace (u - 0) with u in HT3b by ring.
      apply Rle_trans with (2 := HT3b). apply Rmult_le_compat_r; [apply Rlt_le, exp_pos|].
      rewrite HX0. exact Hx0.
    + (* From T1 on, E >= e_bar; sigma^2 then decays at rate K2 - K3. *)
      assert (HE : forall w, T1 <= w -> eb <= E sb (X w) (S w)).
      { intros w Hw. assert (Hxw := HXd w ltac:(lra)).
        assert (Hxw2 : X w ^ 2 <= r ^ 2 * exp (- (2 * (K1 * cr)) * (w - 0))).
        { apply sq_le_of_abs in Hxw.
          apply Rle_trans with (1 := Hxw).
          replace ((Rabs (X 0) * exp (- (K1 * cr) * w)) ^ 2)
            with (X 0 ^ 2 * exp (- (2 * (K1 * cr)) * (w - 0))).
          - apply Rmult_le_compat_r; [apply Rlt_le, exp_pos|].
            apply sq_le_of_abs. rewrite HX0. exact Hx0.
          - rewrite <- (abs_sq (X 0)). replace (- (2 * (K1 * cr)) * (w - 0))
              with (- (K1 * cr) * w + - (K1 * cr) * w) by ring. rewrite exp_plus. ring. }
        specialize (HT1b w Hw).
        assert (Hq : X w ^ 2 <= sqrt (2 * sb ^ 2 * m) ^ 2) by (rewrite pow2_sqrt by nra; lra).
        assert (HF := E_floor sb (X w) (S w) _ Hsb Hq).
        rewrite pow2_sqrt in HF by nra.
        replace (- (2 * sb ^ 2 * m / (2 * sb ^ 2))) with (ln eb) in HF by (unfold m; field; nra).
        rewrite exp_ln in HF by exact Heb0. exact HF. }
      assert (HST : Rabs (S T1) <= B).
      { apply Rle_trans with (1 := Hsig_bound T1 HT1). unfold B. apply Rmax_le_compat.
        - rewrite HS0. exact Hs0.
        - apply ceiling_mono; try assumption.
          rewrite HX0, (Rabs_pos_eq r) by lra. exact Hx0. }
      assert (Hdec : Rabs (S u) <= Rabs (S T1) * exp (- ((K2 - K3) / 2) * (u - T1))).
      { apply abs_exp_of_sq.
        replace (2 * (- ((K2 - K3) / 2) * (u - T1))) with (- (K2 - K3) * (u - T1)) by field.
        apply (gronwall (fun w => S w ^ 2)
                 (fun w => 2 * (K3 - K2 * E sb (X w) (S w)) * S w ^ 2) (- (K2 - K3)) T1);
          [| | lra].
        - intros w Hw. apply (window_sq_derive K2 K3 sb 0 X S HS w). lra.
        - intros w Hw. specialize (HE w Hw).
          assert (0 <= S w ^ 2) by apply pow2_ge_0.
          assert (K3 - K2 * E sb (X w) (S w) <= - ((K2 - K3) / 2)).
          { rewrite <- He3. assert (K2 * eb <= K2 * E sb (X w) (S w))
              by (apply Rmult_le_compat_l; lra). lra. }
          nra. }
      specialize (HT2b u ltac:(lra)).
      apply Rle_trans with (1 := Hdec). apply Rle_trans with (2 := HT2b).
      apply Rmult_le_compat_r; [apply Rlt_le, exp_pos | exact HST].
Qed.

(* obligation: E9.explicit-c *)
(* The c of (18) is c = min_i exp(-(lambda_M/lambda_m)|s(t0)|^2/(2 rb_i^2)) (the code's fold
   from 1), c > 0, and along the upstream E_rho,i(t) >= c for every joint and every rho; c
   depends on |s(t0)| only, nonincreasingly (so (18) gives exponential decay on each ball:
   UGAS, not global exponential stability). *)
Lemma E9_explicit_c (n : nat) (lm lM t0 : R) (U dU : R -> R) (s : nat -> R -> R)
    (rb : nat -> R) :
  0 < lm -> lm <= lM ->
  (forall t, t0 <= t -> is_derive U t (dU t)) ->
  (forall t, t0 <= t -> lm * norm2 s n t <= 2 * U t /\ 2 * U t <= lM * norm2 s n t) ->
  (forall i, (i < n)%nat -> 0 < rb i) ->
  (forall t, t0 <= t -> dU t <= 0) ->
  0 < window_floor rb (lM / lm * norm2 s n t0) n /\
  (forall t, t0 <= t -> forall i, (i < n)%nat -> forall rho,
     window_floor rb (lM / lm * norm2 s n t0) n <= E (rb i) (s i t) rho) /\
  (forall r1 r2, r1 <= r2 -> window_floor rb r2 n <= window_floor rb r1 n).
Proof.
  intros Hlm HlmM HU H16 Hrb Hneg.
  destruct (L4_uniform_c n lm lM t0 Hlm HlmM U dU s HU H16 rb Hrb Hneg) as [H1 H2].
  split; [exact H1|]. split; [exact H2|].
  intros r1 r2 Hr. apply (window_floor_antitone rb n r1 r2 Hr).
Qed.
