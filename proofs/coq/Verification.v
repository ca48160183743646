(* The derived bounds and horizons (proofs/verification.md, src/verification/envelope.rs):
   the blending floor, the sector floors of the built-ins, T2.rate-bound, the error
   envelope L1.error-envelope (the convolution, the code's closed forms, the tail the
   horizons use) and the windows' contraction after onset (T2.horizon). *)

From Coq Require Import Reals Psatz.
From Coquelicot Require Import Coquelicot.
From AVA Require Import Comparison Window Global Lemma1 Lemma4.
Open Scope R_scope.

(* ---- Blending ------------------------------------------------------------------------ *)

(* envelope.rs::blended_rate: for 0 <= e <= E <= 1,
     E a + (1 - E) beta >= min(a, e a + (1 - e) beta)
   (affine in E, so its minimum over [e, 1] is at an end). *)
Lemma blending_floor (a beta e E' : R) :
  0 <= e -> e <= E' -> E' <= 1 ->
  Rmin a (e * a + (1 - e) * beta) <= E' * a + (1 - E') * beta.
Proof.
  intros He HeE HE1.
  destruct (Rle_lt_dec beta a) as [Hba|Hab].
  - apply Rle_trans with (e * a + (1 - e) * beta); [apply Rmin_r|]. nra.
  - apply Rle_trans with a; [apply Rmin_l|]. nra.
Qed.

(* One joint's damping: with E in [c, 1] and the sector floor y v(y) <= -beta y^2,
     (1 - E) y v(y) - E H1 y^2 <= - min(H1, c H1 + (1 - c) beta) y^2. *)
Lemma joint_damping (H1 beta c E' y vy : R) :
  0 <= c -> c <= E' -> E' <= 1 -> y * vy <= - beta * y ^ 2 ->
  (1 - E') * (y * vy) - E' * H1 * y ^ 2 <= - Rmin H1 (c * H1 + (1 - c) * beta) * y ^ 2.
Proof.
  intros Hc HcE HE1 Hfl.
  assert (Hb := blending_floor H1 beta c E' Hc HcE HE1).
  assert (Hy : 0 <= y ^ 2) by apply pow2_ge_0.
  assert ((1 - E') * (y * vy) <= (1 - E') * (- beta * y ^ 2)) by (apply Rmult_le_compat_l; lra).
  assert (Rmin H1 (c * H1 + (1 - c) * beta) * y ^ 2 <= (E' * H1 + (1 - E') * beta) * y ^ 2)
    by (apply Rmult_le_compat_r; lra).
  nra.
Qed.

(* ---- Sector floors of the built-ins (envelope.rs::sector_floor) --------------------- *)

(* The code's sector_floor(r) is a valid floor on |y| <= r: for the tanh saturation
   k (tanh(X)/X), X = k r/b, if r > 0 and k if r = 0; for the linear gain k. *)
Lemma sector_floor_builtins (b k r : R) :
  0 < b -> 0 < k -> 0 <= r ->
  (forall y, Rabs y <= r ->
     y * tanh_sat b k y
     <= - (if Req_EM_T r 0 then k else k * (tanh (k * r / b) / (k * r / b))) * y ^ 2) /\
  (forall y, y * linear_gain k y <= - k * y ^ 2).
Proof.
  intros Hb Hk Hr. split.
  - intros y Hy. destruct (Req_EM_T r 0) as [H0|H0].
    + assert (Hy0 : y = 0).
      { destruct (Req_dec y 0) as [Hy0|Hy0]; [exact Hy0|].
        assert (H := Rabs_pos_lt y Hy0). lra. }
      subst. unfold tanh_sat. rewrite Rmult_0_l. lra.
    + destruct (tanh_sat_floor b k Hb Hk r y ltac:(lra) Hy) as [Hform [_ Hsec]].
      rewrite <- Hform. exact Hsec.
  - exact (proj2 (proj2 (linear_gain_props k Hk))).
Qed.

(* ---- T2.rate-bound -------------------------------------------------------------------- *)

Section RateBound.

Variable n : nat.
Variables lm lM t0 : R.
Hypothesis Hlm : 0 < lm.
Hypothesis HlmM : lm <= lM.
Variables U dU : R -> R.
Variables s rho v : nat -> R -> R.
Variables rb H1 beta : nat -> R.
Hypothesis HU : forall t, t0 <= t -> is_derive U t (dU t).
(* (16), with constant eigenvalue bounds of M (T2.inertia-bounds, an assumption). *)
Hypothesis H16 : forall t, t0 <= t -> lm * norm2 s n t <= 2 * U t /\ 2 * U t <= lM * norm2 s n t.
(* (17), per joint (L4.decrease). *)
Hypothesis H17 : forall t, t0 <= t ->
  dU t = sumj (fun i => (1 - E (rb i) (s i t) (rho i t)) * (s i t * v i (s i t))
                        - E (rb i) (s i t) (rho i t) * H1 i * s i t ^ 2) n.
Hypothesis Hrb : forall i, (i < n)%nat -> 0 < rb i.
Hypothesis HH1 : forall i, (i < n)%nat -> 0 < H1 i.
Hypothesis Hsector : forall i y, (i < n)%nat -> y * v i y <= 0.

(* A = sqrt(2 U(t0)/lambda_m); c_i = exp(-A^2/(2 rb_i^2)); h_i = min(H1_i, c_i H1_i + (1 - c_i) beta_i). *)
Let A := sqrt (2 * U t0 / lm).
Let ci (i : nat) := exp (- (A ^ 2 / (2 * rb i ^ 2))).
Let hi (i : nat) := Rmin (H1 i) (ci i * H1 i + (1 - ci i) * beta i).

(* The sector floors beta_i of v_g2 on the ball |y| <= A. *)
Hypothesis Hfloor : forall i y, (i < n)%nat -> Rabs y <= A -> y * v i y <= - beta i * y ^ 2.

(* obligation: T2.rate-bound *)
(* Along (10a), with h <= h_i for every joint and h >= 0:
     U' <= -h |s|^2,  U(t) <= U(t0) e^{-2h(t - t0)/lambda_M},  |s(t)| <= A e^{-h(t - t0)/lambda_M}
   (envelope.rs: damping = min_i h_i, sliding_radius = A, sliding_rate = h/lambda_M). *)
Lemma T2_rate_bound (h : R) :
  0 <= h -> (forall i, (i < n)%nat -> h <= hi i) ->
  forall t, t0 <= t ->
    dU t <= - h * norm2 s n t /\
    U t <= U t0 * exp (- (2 * h / lM) * (t - t0)) /\
    sqrt (norm2 s n t) <= A * exp (- (h / lM) * (t - t0)).
Proof.
  intros Hh Hhi.
  assert (HlM : 0 < lM) by lra.
  (* U is nonincreasing (the sector conditions), so |s_i(t)| <= A. *)
  assert (Hneg : forall t, t0 <= t -> dU t <= 0).
  { intros t Ht. rewrite (H17 t Ht), <- (sumj_zero n). apply sumj_le. intros i Hi.
    assert (HE0 := E_pos (rb i) (s i t) (rho i t)).
    assert (HE1 := E_le_1 (rb i) (s i t) (rho i t) (Hrb i Hi)).
    assert (Hv := Hsector i (s i t) Hi). assert (HH := HH1 i Hi).
    assert (0 <= s i t ^ 2) by apply pow2_ge_0.
    assert ((1 - E (rb i) (s i t) (rho i t)) * (s i t * v i (s i t)) <= 0) by nra.
    assert (0 <= E (rb i) (s i t) (rho i t) * H1 i * s i t ^ 2)
      by (apply Rmult_le_pos; [apply Rmult_le_pos|]; lra).
    lra. }
  assert (HU0 : 0 <= U t0).
  { destruct (H16 t0 (Rle_refl t0)) as [H1' _]. assert (0 <= norm2 s n t0) by apply norm2_nonneg.
    nra. }
  assert (HA2 : A ^ 2 = 2 * U t0 / lm)
    by (unfold A; apply pow2_sqrt; apply Rmult_le_pos; [lra | apply Rlt_le, Rinv_0_lt_compat, Hlm]).
  assert (Hsi : forall t i, t0 <= t -> (i < n)%nat -> s i t ^ 2 <= A ^ 2).
  { intros t i Ht Hi.
    assert (HUt : U t <= U t0).
    { apply (nonincreasing_on U dU t0 t Ht); intros u Hu; [apply HU | apply Hneg]; lra. }
    destruct (H16 t Ht) as [Hl _].
    apply Rle_trans with (norm2 s n t); [apply component_le_norm2, Hi|].
    rewrite HA2. apply (Rmult_le_reg_l lm); [exact Hlm|].
    replace (lm * (2 * U t0 / lm)) with (2 * U t0) by (field; lra). lra. }
  assert (Hdamp : forall t, t0 <= t -> dU t <= - h * norm2 s n t).
  { intros t Ht. rewrite (H17 t Ht). unfold norm2. rewrite <- sumj_scal.
    apply sumj_le. intros i Hi.
    assert (Hc : ci i <= E (rb i) (s i t) (rho i t))
      by (apply E_floor; [apply Hrb, Hi | apply Hsi; assumption]).
    assert (Hc0 : 0 <= ci i) by (apply Rlt_le, exp_pos).
    assert (HE1 := E_le_1 (rb i) (s i t) (rho i t) (Hrb i Hi)).
    assert (Hfl : s i t * v i (s i t) <= - beta i * s i t ^ 2).
    { apply Hfloor; [exact Hi|]. apply abs_le_of_sq; [apply sqrt_pos | apply Hsi; assumption]. }
    assert (Hj := joint_damping (H1 i) (beta i) (ci i) _ (s i t) (v i (s i t)) Hc0 Hc HE1 Hfl).
    fold (hi i) in Hj.
    assert (h * s i t ^ 2 <= hi i * s i t ^ 2)
      by (apply Rmult_le_compat_r; [apply pow2_ge_0 | apply Hhi, Hi]).
    lra. }
  intros t Ht. split; [apply Hdamp, Ht|].
  apply (storage_decay U dU (norm2 s n) t0 lm lM h Hlm HlM Hh (norm2_nonneg s n) HU Hdamp H16 t Ht).
Qed.

End RateBound.

(* ---- L1.error-envelope ----------------------------------------------------------------- *)

(* The convolution  int_0^t e^{-lambda (t - tau)} e^{-mu tau} dtau. *)
Definition conv (l m t : R) : R := RInt (fun tau => exp (- l * (t - tau)) * exp (- m * tau)) 0 t.

(* The code's evaluation (envelope.rs::convolution): a = min, b = max, d = b - a;
   t e^{-at} when d t < 1e-12, else e^{-at} (1 - e^{-d t})/d. *)
Definition conv_code (l m t : R) : R :=
  let a := Rmin l m in let d := Rmax l m - Rmin l m in
  if Rlt_dec (d * t) (1e-12) then t * exp (- a * t)
  else exp (- a * t) * (1 - exp (- d * t)) / d.

Lemma conv_integrand_continuous (l m t : R) :
  forall tau, continuous (fun tau => exp (- l * (t - tau)) * exp (- m * tau)) tau.
Proof.
  intros tau. apply (is_derive_continuous _ tau
    ((l * exp (- l * (t - tau))) * exp (- m * tau) + exp (- l * (t - tau)) * (- m * exp (- m * tau)))).
  auto_derive; [repeat split | unfold Rminus; ring].
Qed.

Lemma conv_ex (l m t a b : R) : ex_RInt (fun tau => exp (- l * (t - tau)) * exp (- m * tau)) a b.
Proof.
  apply (@ex_RInt_continuous R_CompleteNormedModule). intros z _. apply conv_integrand_continuous.
Qed.

(* conv = e^{-l t} G(t), G(t) = int_0^t e^{(l - m) tau} dtau. *)
Lemma conv_factor (l m t : R) :
  conv l m t = exp (- l * t) * RInt (fun tau => exp ((l - m) * tau)) 0 t.
Proof.
  unfold conv.
  rewrite <- (RInt_scal (V := R_CompleteNormedModule)).
  - apply RInt_ext. intros x _. unfold scal; simpl; unfold mult; simpl.
    rewrite <- !exp_plus. f_equal. ring.
  - apply (@ex_RInt_continuous R_CompleteNormedModule). intros z _.
    apply (is_derive_continuous _ z ((l - m) * exp ((l - m) * z))).
    auto_derive; [exact I | ring].
Qed.

(* conv' = -l conv + e^{-m t}. *)
Lemma conv_derive (l m t : R) : is_derive (conv l m) t (- l * conv l m t + exp (- m * t)).
Proof.
  apply (is_derive_ext (fun t => exp (- l * t) * RInt (fun tau => exp ((l - m) * tau)) 0 t)).
  - intros u. symmetry. apply conv_factor.
  - rewrite conv_factor.
    assert (Hc : forall z, continuous (fun tau => exp ((l - m) * tau)) z).
    { intros z. apply (is_derive_continuous _ z ((l - m) * exp ((l - m) * z))).
      auto_derive; [exact I | ring]. }
    auto_derive.
    + split; [|split; [|exact I]].
      * apply (@ex_RInt_continuous R_CompleteNormedModule). intros z _. apply Hc.
      * apply filter_forall. intros z. apply continuity_pt_filterlim, Hc.
    + replace (exp (- m * t)) with (exp (- l * t) * exp ((l - m) * t))
        by (rewrite <- exp_plus; f_equal; ring). ring.
Qed.

Lemma conv_0 (l m : R) : conv l m 0 = 0.
Proof. unfold conv. apply (@RInt_point R_CompleteNormedModule). Qed.

Lemma conv_nonneg (l m t : R) : 0 <= t -> 0 <= conv l m t.
Proof.
  intros Ht. unfold conv. apply RInt_ge_0; [exact Ht | apply conv_ex |].
  intros x _. apply Rmult_le_pos; apply Rlt_le, exp_pos.
Qed.

(* The closed forms and the bound t e^{-at} that makes the code's small-d branch an upper
   bound. *)
Lemma L1_error_envelope_convolution (l m t : R) :
  0 < l -> 0 < m -> 0 <= t ->
  (l <> m -> conv l m t = exp (- Rmin l m * t) * (1 - exp (- (Rmax l m - Rmin l m) * t))
                          / (Rmax l m - Rmin l m)) /\
  (l = m -> conv l m t = t * exp (- l * t)) /\
  conv l m t <= t * exp (- Rmin l m * t) /\
  conv l m t <= conv_code l m t.
Proof.
  intros Hl Hm Ht.
  (* The value through G(t) = int_0^t e^{(l-m) tau}. *)
  assert (HG : forall k, RInt (fun tau => exp (k * tau)) 0 t
                         = if Req_EM_T k 0 then t else (exp (k * t) - 1) / k).
  { intros k. destruct (Req_EM_T k 0) as [Hk|Hk].
    - subst. rewrite (RInt_ext _ (fun _ => 1)).
      + rewrite (RInt_const (V := R_CompleteNormedModule)). unfold scal; simpl; unfold mult; simpl. ring.
      + intros x _. rewrite Rmult_0_l. apply exp_0.
    - apply is_RInt_unique.
      replace ((exp (k * t) - 1) / k) with (exp (k * t) / k - exp (k * 0) / k)
        by (rewrite Rmult_0_r, exp_0; field; exact Hk).
      apply (is_RInt_derive (fun tau => exp (k * tau) / k) (fun tau => exp (k * tau))).
      + intros x _. auto_derive; [exact I | field; exact Hk].
      + intros x _. apply (is_derive_continuous _ x (k * exp (k * x))).
        auto_derive; [exact I | ring]. }
  assert (Hbound : conv l m t <= t * exp (- Rmin l m * t)).
  { unfold conv. rewrite <- (Rmult_1_l (t * _)).
    replace (1 * (t * exp (- Rmin l m * t))) with (RInt (fun _ => exp (- Rmin l m * t)) 0 t).
    2: { rewrite (RInt_const (V := R_CompleteNormedModule)). unfold scal; simpl; unfold mult; simpl. ring. }
    apply RInt_le; [exact Ht | apply conv_ex | apply ex_RInt_const |].
    intros x Hx. rewrite <- exp_plus. apply exp_mono.
    assert (Hmin1 := Rmin_l l m). assert (Hmin2 := Rmin_r l m).
    assert (Rmin l m * (t - x) <= l * (t - x)) by (apply Rmult_le_compat_r; lra).
    assert (Rmin l m * x <= m * x) by (apply Rmult_le_compat_r; lra).
    nra. }
  assert (Hne : l <> m -> conv l m t = exp (- Rmin l m * t) * (1 - exp (- (Rmax l m - Rmin l m) * t))
                                       / (Rmax l m - Rmin l m)).
  { intros Hlm. rewrite conv_factor, HG.
    destruct (Req_EM_T (l - m) 0) as [H0|H0]; [exfalso; apply Hlm; lra|].
    destruct (Rle_lt_dec l m) as [Hle|Hlt].
    - rewrite Rmin_left, Rmax_right by lra.
      replace (exp (- l * t) * ((exp ((l - m) * t) - 1) / (l - m)))
        with ((exp (- l * t) * exp ((l - m) * t) - exp (- l * t)) / (l - m)) by (field; lra).
      rewrite <- exp_plus.
      replace (exp (- l * t) * (1 - exp (- (m - l) * t)))
        with (exp (- l * t) - exp (- l * t) * exp (- (m - l) * t)) by ring.
      rewrite <- exp_plus.
      replace (- l * t + (l - m) * t) with (- m * t) by ring.
      replace (- l * t + - (m - l) * t) with (- m * t) by ring. field. lra.
    - rewrite Rmin_right, Rmax_left by lra.
      replace (exp (- l * t) * ((exp ((l - m) * t) - 1) / (l - m)))
        with ((exp (- l * t) * exp ((l - m) * t) - exp (- l * t)) / (l - m)) by (field; lra).
      rewrite <- exp_plus.
      replace (exp (- m * t) * (1 - exp (- (l - m) * t)))
        with (exp (- m * t) - exp (- m * t) * exp (- (l - m) * t)) by ring.
      rewrite <- exp_plus.
      replace (- l * t + (l - m) * t) with (- m * t) by ring.
      replace (- m * t + - (l - m) * t) with (- l * t) by ring. field. lra. }
  split; [exact Hne|]. split.
  - intros Heq. subst. rewrite conv_factor, HG.
    destruct (Req_EM_T (m - m) 0) as [_|H0]; [ring | exfalso; apply H0; ring].
  - split; [exact Hbound|].
    unfold conv_code.
    destruct (Rlt_dec ((Rmax l m - Rmin l m) * t) 1e-12) as [_|Hbig]; [exact Hbound|].
    destruct (Req_EM_T l m) as [Heq|Hlm].
    + (* d = 0 never takes this branch: d t = 0 < 1e-12. *)
      subst.
      exfalso. apply Hbig. rewrite Rmax_left, Rmin_left by lra. lra.
    + rewrite (Hne Hlm). lra.
Qed.

(* The envelope env(t) = x0 e^{-lambda t} + A conv(lambda, mu, t) (Envelope::error). *)
Definition envelope (x0 A l m t : R) : R := x0 * exp (- l * t) + A * conv l m t.

Lemma envelope_derive (x0 A l m t : R) :
  is_derive (envelope x0 A l m) t (- l * envelope x0 A l m t + A * exp (- m * t)).
Proof.
  unfold envelope. generalize (conv_derive l m t). generalize (conv l m). intros c Hc.
  auto_derive.
  - eexists; exact Hc.
  - derive_subst Hc. ring.
Qed.

Section ErrorEnvelope.

Variables K1 sb X A mu beta : R.
Hypothesis HK1 : 0 < K1.
Hypothesis Hsb : 0 < sb.
Hypothesis Hmu : 0 < mu.
Hypothesis Hbeta : 0 <= beta.
Variable v : R -> R.
(* The sector floor of v_g1 on the ball |y| <= X. *)
Hypothesis Hfloor : forall y, Rabs y <= X -> y * v y <= - beta * y ^ 2.
Variables s xi sigma : R -> R.
(* The joint's component of s, bounded by T2.rate-bound's envelope. *)
Hypothesis Hs : forall t, 0 <= t -> Rabs (s t) <= A * exp (- mu * t).
(* (10c), and Lemma 1's bound |xi_tilde| <= X (L1.error-bound with X = |xi_tilde(0)| + L). *)
Hypothesis Hxi : forall t, 0 <= t ->
  is_derive xi t (- K1 * E sb (xi t) (sigma t) * xi t
                  + (1 - E sb (xi t) (sigma t)) * v (xi t) + s t).
Hypothesis HX : forall t, 0 <= t -> Rabs (xi t) <= X.

(* e = exp(-X^2/(2 sb^2)) and lambda = min(K1, e K1 + (1 - e) beta) (Envelope::new). *)
Let e := exp (- (X ^ 2 / (2 * sb ^ 2))).
Let lambda := Rmin K1 (e * K1 + (1 - e) * beta).

Lemma lambda_pos : 0 < lambda.
Proof.
  unfold lambda. assert (He0 : 0 < e) by apply exp_pos.
  assert (He1 : e <= 1) by (unfold e; rewrite <- exp_0; apply exp_mono;
                            assert (0 <= X ^ 2 / (2 * sb ^ 2)) by
                              (apply Rmult_le_pos; [apply pow2_ge_0 |
                                 apply Rlt_le, Rinv_0_lt_compat; nra]); lra).
  apply Rmin_pos; [exact HK1|]. nra.
Qed.

(* obligation: L1.error-envelope *)
(* |xi_tilde(t)| <= |xi_tilde(0)| e^{-lambda t} + A int_0^t e^{-lambda (t - tau)} e^{-mu tau} dtau
   for every t >= 0, sigma(.) being any function (only E >= e is used). *)
Lemma L1_error_envelope (t : R) :
  0 <= t -> Rabs (xi t) <= envelope (Rabs (xi 0)) A lambda mu t.
Proof.
  intros Ht.
  assert (HA : 0 <= A).
  { assert (H := Hs 0 (Rle_refl 0)). rewrite Rmult_0_r, exp_0, Rmult_1_r in H.
    assert (0 <= Rabs (s 0)) by apply Rabs_pos. lra. }
  assert (Hl := lambda_pos).
  set (f := fun u => Rabs (xi u) - envelope (Rabs (xi 0)) A lambda mu u).
  assert (Hf : f t <= 0).
  { apply (barrier f 0 t 0 Ht).
    - intros u Hu. unfold f.
      apply (continuous_minus (fun u => Rabs (xi u)) (envelope (Rabs (xi 0)) A lambda mu)).
      + apply continuous_Rabs_comp. apply (is_derive_continuous xi u _ (Hxi u (proj1 Hu))).
      + apply (is_derive_continuous _ u _ (envelope_derive _ _ _ _ u)).
    - unfold f, envelope. rewrite conv_0, Rmult_0_r, exp_0. lra.
    - intros u Hu Hpos.
      assert (Hu0 : 0 <= u) by lra.
      assert (Henv0 : 0 <= envelope (Rabs (xi 0)) A lambda mu u).
      { unfold envelope. apply Rplus_le_le_0_compat.
        - apply Rmult_le_pos; [apply Rabs_pos | apply Rlt_le, exp_pos].
        - apply Rmult_le_pos; [exact HA | apply conv_nonneg, Hu0]. }
      assert (Hne : xi u <> 0) by (intros H0; unfold f in Hpos; rewrite H0, Rabs_R0 in Hpos; lra).
      set (Eu := E sb (xi u) (sigma u)).
      set (d := - K1 * Eu * xi u + (1 - Eu) * v (xi u) + s u).
      set (env := envelope (Rabs (xi 0)) A lambda mu).
      assert (Hd : is_derive f u (sign (xi u) * d - (- lambda * env u + A * exp (- mu * u)))).
      { unfold f. apply (is_derive_ext (fun u => minus (Rabs (xi u)) (env u))); [reflexivity|].
        apply (@is_derive_minus R_AbsRing R_NormedModule).
        - apply abs_derive; [apply Hxi, Hu0 | exact Hne].
        - apply envelope_derive. }
      split; [eexists; exact Hd|]. derive_subst Hd.
      (* sign(xi) d <= - (K1 E + (1 - E) beta) |xi| + |s| <= - lambda |xi| + A e^{-mu u}. *)
      assert (HE0 : 0 < Eu) by apply E_pos.
      assert (HE1 : Eu <= 1) by (apply E_le_1, Hsb).
      assert (HEe : e <= Eu) by (apply E_floor; [exact Hsb | apply sq_le_of_abs, HX, Hu0]).
      assert (He0 : 0 <= e) by (apply Rlt_le, exp_pos).
      assert (Hbl := blending_floor K1 beta e Eu He0 HEe HE1). fold lambda in Hbl.
      assert (H1 := sign_mul_self (xi u)).
      assert (H2 := sign_mul_floor (xi u) (v (xi u)) beta Hne (Hfloor (xi u) (HX u Hu0))).
      assert (H3 := sign_mul_abs (xi u) (s u)).
      assert (H4 := Hs u Hu0).
      assert (Hax : 0 <= Rabs (xi u)) by apply Rabs_pos.
      replace (sign (xi u) * d)
        with (- K1 * Eu * (sign (xi u) * xi u) + (1 - Eu) * (sign (xi u) * v (xi u))
              + sign (xi u) * s u) by (unfold d; ring).
      rewrite H1.
      assert ((1 - Eu) * (sign (xi u) * v (xi u)) <= (1 - Eu) * (- beta * Rabs (xi u)))
        by (apply Rmult_le_compat_l; lra).
      assert (lambda * Rabs (xi u) <= (Eu * K1 + (1 - Eu) * beta) * Rabs (xi u))
        by (apply Rmult_le_compat_r; lra).
      unfold f in Hpos. fold env in Hpos.
      assert (0 <= lambda * (Rabs (xi u) - env u)) by (apply Rmult_le_pos; lra).
      nra. }
  unfold f in Hf. lra.
Qed.

End ErrorEnvelope.

(* The tail of the envelope used by the horizons (Envelope::error_tail):
     g(t) = (x0 + A t) e^{-a t},  tail(t) = g(max(t, peak)),
     peak = max(0, 1/a - x0/A) if A > 0, else 0;   a = min(lambda, mu). *)
Definition tail_g (x0 A a t : R) : R := (x0 + A * t) * exp (- a * t).
Definition peak (x0 A a : R) : R := if Rlt_dec 0 A then Rmax 0 (1 / a - x0 / A) else 0.
Definition tail (x0 A a t : R) : R := tail_g x0 A a (Rmax t (peak x0 A a)).

Lemma tail_g_derive (x0 A a t : R) :
  is_derive (tail_g x0 A a) t ((A - a * (x0 + A * t)) * exp (- a * t)).
Proof. unfold tail_g. auto_derive; [exact I | ring]. Qed.

(* L1.error-envelope's tail: for a = min(lambda, mu) > 0, x0, A >= 0: the envelope at every
   tau >= t is at most tail(t), and tail is nonincreasing (so the time the code finds by
   bisection, tail(t_c) <= level, bounds the error for good after t_c). *)
Lemma L1_error_envelope_tail (x0 A l m : R) :
  0 < l -> 0 < m -> 0 <= x0 -> 0 <= A ->
  (forall t tau, 0 <= t -> t <= tau -> envelope x0 A l m tau <= tail x0 A (Rmin l m) t) /\
  (forall t1 t2, t1 <= t2 -> tail x0 A (Rmin l m) t2 <= tail x0 A (Rmin l m) t1).
Proof.
  intros Hl Hm Hx0 HA.
  set (a := Rmin l m). assert (Ha : 0 < a) by (apply Rmin_pos; lra).
  set (p := peak x0 A a).
  assert (Hp0 : 0 <= p) by (unfold p, peak; destruct (Rlt_dec 0 A); [apply Rmax_l | lra]).
  (* g increases up to the peak and decreases after it. *)
  assert (Hafter : forall s, p <= s -> A - a * (x0 + A * s) <= 0).
  { intros s Hs. unfold p, peak in Hs. destruct (Rlt_dec 0 A) as [HA0|HA0].
    - assert (H := Rmax_r 0 (1 / a - x0 / A)).
      assert (Hs' : 1 / a - x0 / A <= s) by lra.
      apply (Rmult_le_compat_l (a * A)) in Hs'; [|nra].
      replace (a * A * (1 / a - x0 / A)) with (A - a * x0) in Hs' by (field; lra). nra.
    - assert (A = 0) by lra. subst. nra. }
  assert (Hbefore : forall s, s <= p -> 0 < p -> 0 <= A - a * (x0 + A * s)).
  { intros s Hsp Hp. unfold p, peak in Hsp, Hp. destruct (Rlt_dec 0 A) as [HA0|HA0]; [|lra].
    destruct (Rle_lt_dec (1 / a - x0 / A) 0) as [Hn|Hq].
    - rewrite Rmax_left in Hp by lra. lra.
    - rewrite Rmax_right in Hsp by lra.
      apply (Rmult_le_compat_l (a * A)) in Hsp; [|nra].
      replace (a * A * (1 / a - x0 / A)) with (A - a * x0) in Hsp by (field; lra). nra. }
  assert (Hdec : forall s1 s2, p <= s1 -> s1 <= s2 -> tail_g x0 A a s2 <= tail_g x0 A a s1).
  { intros s1 s2 H1 H12.
    apply (nonincreasing_on (tail_g x0 A a) (fun t => (A - a * (x0 + A * t)) * exp (- a * t)) s1 s2 H12).
    - intros t _. apply tail_g_derive.
    - intros t Ht. assert (H := Hafter t ltac:(lra)).
      assert (0 < exp (- a * t)) by apply exp_pos. nra. }
  assert (Hinc : forall s, 0 <= s -> s <= p -> tail_g x0 A a s <= tail_g x0 A a p).
  { intros s Hs Hsp. destruct (Req_dec s p) as [->|Hsp']; [lra|].
    apply (nondecreasing_on (tail_g x0 A a) (fun t => (A - a * (x0 + A * t)) * exp (- a * t)) s p Hsp).
    - intros t _. apply tail_g_derive.
    - intros t Ht. assert (H := Hbefore t ltac:(lra) ltac:(lra)).
      assert (0 < exp (- a * t)) by apply exp_pos. nra. }
  split.
  - intros t tau Ht Htau.
    (* envelope(tau) <= g(tau) <= g(max(tau, p)) <= g(max(t, p)). *)
    assert (Hg : envelope x0 A l m tau <= tail_g x0 A a tau).
    { unfold envelope, tail_g.
      destruct (L1_error_envelope_convolution l m tau Hl Hm ltac:(lra)) as [_ [_ [Hc _]]].
      fold a in Hc.
      assert (x0 * exp (- l * tau) <= x0 * exp (- a * tau)).
      { apply Rmult_le_compat_l; [exact Hx0|]. apply exp_mono.
        assert (a <= l) by apply Rmin_l. nra. }
      assert (A * conv l m tau <= A * (tau * exp (- a * tau))) by (apply Rmult_le_compat_l; lra).
      lra. }
    apply Rle_trans with (1 := Hg). unfold tail.
    fold p.
    assert (Hm1 : tail_g x0 A a tau <= tail_g x0 A a (Rmax tau p)).
    { destruct (Rle_lt_dec tau p) as [H|H].
      - rewrite Rmax_right by exact H. apply Hinc; lra.
      - rewrite Rmax_left by lra. lra. }
    apply Rle_trans with (1 := Hm1). apply Hdec; [apply Rmax_r|].
    apply Rmax_le_compat; lra.
  - intros t1 t2 H12. unfold tail. fold p. apply Hdec; [apply Rmax_r|]. apply Rmax_le_compat; lra.
Qed.

(* ---- T2.horizon ------------------------------------------------------------------------ *)

(* obligation: T2.horizon *)
(* The windows close at a rate fixed by the gains. For a window with c2 > c3 > 0, wb > 0,
   theta = ln(c2/c3) and any error signal x(.):
   (i)   x^2 <= wb^2 theta gives c3 - c2 E <= c3 - sqrt(c2 c3) < 0 for every w;
   (ii)  if |x| <= wb sqrt(theta) from t_c on, then
         |w(t)| <= |w(t_c)| e^{-(sqrt(c2 c3) - c3)(t - t_c)} for t >= t_c;
   (iii) hence, with B >= |w(t_c)| (the UGB bound) and 0 < level < B, |w(t)| <= level for
         t >= t_c + ln(B/level)/(sqrt(c2 c3) - c3) (Envelope::horizons, window_time).
   The error's time t_c comes from L1_error_envelope_tail: tail(t_c) <= wb sqrt(theta) keeps
   |x| below it for good. *)
Lemma T2_horizon (c2 c3 wb tc B level : R) (x w : R -> R) :
  0 < c3 -> c3 < c2 -> 0 < wb -> 0 <= tc ->
  (forall t, 0 <= t -> is_derive w t ((c3 - c2 * E wb (x t) (w t)) * w t)) ->
  (forall y u, y ^ 2 <= wb ^ 2 * theta c2 c3 ->
     c3 - c2 * E wb y u <= c3 - sqrt (c2 * c3) /\ c3 - sqrt (c2 * c3) < 0) /\
  ((forall t, tc <= t -> Rabs (x t) <= wb * sqrt (theta c2 c3)) ->
   (forall t, tc <= t ->
      Rabs (w t) <= Rabs (w tc) * exp (- (sqrt (c2 * c3) - c3) * (t - tc))) /\
   (Rabs (w tc) <= B -> 0 < level -> level < B ->
    forall t, tc + ln (B / level) / (sqrt (c2 * c3) - c3) <= t -> Rabs (w t) <= level)).
Proof.
  intros Hc3 Hc32 Hwb Htc Hw.
  assert (Hrate := contraction_rate c2 c3 wb Hc3 Hc32 Hwb).
  split; [exact Hrate|].
  intros Hx.
  assert (Hth := theta_pos c2 c3 Hc3 Hc32).
  assert (Hx2 : forall u, tc <= u -> x u ^ 2 <= wb ^ 2 * theta c2 c3).
  { intros u Hu. assert (H := sq_le_of_abs _ _ (Hx u Hu)).
    rewrite Rpow_mult_distr, pow2_sqrt in H by lra. exact H. }
  assert (Hdec := window_decay c2 c3 wb 0 Hc3 Hc32 Hwb x w Hw tc Htc Hx2).
  split; [exact Hdec|].
  intros HB Hl HlB t Ht.
  destruct (Hrate 0 0 ltac:(rewrite pow_i by lia; nra)) as [_ Hk].
  set (k := sqrt (c2 * c3) - c3) in *.
  assert (Hk0 : 0 < k) by (unfold k; lra).
  assert (Htc' : tc <= t).
  { assert (0 < ln (B / level) / k); [|lra].
    apply Rdiv_lt_0_compat; [|exact Hk0]. rewrite <- ln_1. apply ln_increasing; [lra|].
    apply (Rmult_lt_reg_r level); [lra|]. unfold Rdiv. rewrite Rmult_assoc, Rinv_l by lra. lra. }
  apply Rle_trans with (1 := Hdec t Htc').
  assert (Hexp : exp (- k * (t - tc)) <= level / B).
  { replace (level / B) with (exp (- ln (B / level))).
    - apply exp_mono. assert (ln (B / level) / k <= t - tc) by lra.
      apply (Rmult_le_compat_l k) in H; [|lra].
      replace (k * (ln (B / level) / k)) with (ln (B / level)) in H by (field; lra). nra.
    - rewrite exp_Ropp, exp_ln by (apply Rdiv_lt_0_compat; lra). field. lra. }
  apply Rle_trans with (B * (level / B)).
  - apply Rmult_le_compat; [apply Rabs_pos | apply Rlt_le, exp_pos | exact HB | exact Hexp].
  - right. field. lra.
Qed.
