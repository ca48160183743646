(* Theorem 2 (proofs/theorem-2.md): what of the derivation of the closed loop is a statement
   about one joint's real functions. The matrix steps (C.closed-loop: subtracting (8) from
   (4); L4.decrease: U' = s^T v with M' = C + C^T) are not formalized here.

   The drift of (10c), per joint (every matrix in (10c)-(10d) is diagonal):
     w(x, sigma) = - E K1 x + (1 - E) v(x),   E = exp(-x^2/(2(sb^2 + sigma^2)))
   (cascade::blend), and the reference velocity v_r = v_d + w (errata E3). *)

From Coq Require Import Reals Psatz.
From Coquelicot Require Import Coquelicot.
From AVA Require Import Comparison Window Lemma1 Lemma3 Lemma4.
Open Scope R_scope.

Definition drift (K1 sb : R) (v : R -> R) (x sg : R) : R :=
  - E sb x sg * K1 * x + (1 - E sb x sg) * v x.

(* The partials of Downstream::terms, with dE/dx, dE/dsigma of W.partials. *)
Definition dE_dx (sb x sg : R) : R := - E sb x sg * x / (sb ^ 2 + sg ^ 2).
Definition dE_ds (sb x sg : R) : R := E sb x sg * x ^ 2 * sg / (sb ^ 2 + sg ^ 2) ^ 2.
Definition d_drift_d_error (K1 sb : R) (v dv : R -> R) (x sg : R) : R :=
  - K1 * (E sb x sg + x * dE_dx sb x sg) - dE_dx sb x sg * v x + (1 - E sb x sg) * dv x.
Definition d_drift_d_sigma (K1 sb : R) (v : R -> R) (x sg : R) : R :=
  - dE_ds sb x sg * (K1 * x + v x).

(* obligation: C.reference-acceleration *)
(* Along any motion with xi_tilde, sigma, v_d differentiable at t (derivatives dx, ds, a_d)
   and v_g1 differentiable with slope dv, the reference velocity v_r = v_d + w(xi_tilde, sigma)
   has the time derivative
     a_r = a_d + (dw/dx) dx + (dw/dsigma) ds,
     dw/dx = -K1 (E + x dE/dx) - (dE/dx) v + (1 - E) v',  dw/dsigma = -(dE/dsigma)(K1 x + v),
   the closed form Downstream::terms computes (with dx = v - v_d and ds = sigma's rate): the
   desired acceleration enters with coefficient one (errata E4). *)
Lemma C_reference_acceleration (K1 sb : R) (v dv : R -> R) (xi sigma vd : R -> R)
    (t dx ds ad : R) :
  0 < sb ->
  (forall y, is_derive v y (dv y)) ->
  is_derive xi t dx -> is_derive sigma t ds -> is_derive vd t ad ->
  is_derive (fun u => vd u + drift K1 sb v (xi u) (sigma u)) t
    (ad + d_drift_d_error K1 sb v dv (xi t) (sigma t) * dx
        + d_drift_d_sigma K1 sb v (xi t) (sigma t) * ds).
Proof.
  intros Hsb Hv Hxi Hsig Hvd.
  assert (Hs : 0 < sb ^ 2 + sigma t ^ 2) by (apply spread_pos, Hsb).
  assert (Hvx := Hv (xi t)).
  unfold drift, d_drift_d_error, d_drift_d_sigma, dE_dx, dE_ds, E, V.
  auto_derive.
  - repeat split; try (eexists; eassumption); try exact I; nra.
  - derive_subst Hvd. derive_subst Hxi. derive_subst Hsig. derive_subst Hvx.
    unfold Rdiv; simpl. field. nra.
Qed.

(* ---- T2.ugb: the explicit bounds of theorem-2.md step 3, composed ------------------------ *)

Section UGB.

Variable n : nat.
Variables lm lM h : R.
Hypothesis Hlm : 0 < lm.
Hypothesis HlmM : lm <= lM.
Hypothesis Hh : 0 < h.
Variables U dU : R -> R.
Variables s rho xi sigma v1 v2 : nat -> R -> R.
Variables H1 H2 H3 rb K1 K2 K3 sb : nat -> R.
Hypothesis Hgains : forall i, (i < n)%nat ->
  h <= H1 i /\ 0 < H3 i /\ H3 i < H2 i /\ 0 < rb i /\
  0 < K1 i /\ 0 < K3 i /\ K3 i < K2 i /\ 0 < sb i.
Hypothesis Hsectors : forall i y, (i < n)%nat -> y * v1 i y <= 0 /\ y * v2 i y <= 0.
(* (16) with global eigenvalue bounds (T2.inertia-bounds) and (17) (L4.decrease). *)
Hypothesis HU : forall t, 0 <= t -> is_derive U t (dU t).
Hypothesis H16 : forall t, 0 <= t -> lm * norm2 s n t <= 2 * U t /\ 2 * U t <= lM * norm2 s n t.
Hypothesis H17 : forall t, 0 <= t ->
  dU t = sumj (fun i => (1 - E (rb i) (s i t) (rho i t)) * (s i t * v2 i (s i t))
                        - E (rb i) (s i t) (rho i t) * H1 i * s i t ^ 2) n.
(* (10b), (10c), (10d) per joint; s continuous (it is, along a solution). *)
Hypothesis Hs : forall i t, (i < n)%nat -> continuous (s i) t.
Hypothesis Hrho : forall i t, (i < n)%nat -> 0 <= t ->
  is_derive (rho i) t ((H3 i - H2 i * E (rb i) (s i t) (rho i t)) * rho i t).
Hypothesis Hxi : forall i t, (i < n)%nat -> 0 <= t ->
  is_derive (xi i) t (- K1 i * E (sb i) (xi i t) (sigma i t) * xi i t
                      + (1 - E (sb i) (xi i t) (sigma i t)) * v1 i (xi i t) + s i t).
Hypothesis Hsig : forall i t, (i < n)%nat -> 0 <= t ->
  is_derive (sigma i) t ((K3 i - K2 i * E (sb i) (xi i t) (sigma i t)) * sigma i t).

(* obligation: T2.upstream-ugas *)
(* The upstream estimate along every solution of the whole loop (the step Theorem 3 needs but
   does not get from (12a), which depends on z2 through M and C): with c, S0 as in T2.ugb,
   theta_i = ln(H2_i/H3_i), kappa_i = H2_i e^{-theta_i/4} - H3_i > 0, for t >= 0,
     |s(t)| <= S0 e^{-(c h/lambda_M) t},
     |rho_i(t)| <= (|rho_i(0)| + 2 S0/sqrt(2 theta_i)) e^{-kappa_i t/2}
                   + (2 S0/sqrt(2 theta_i)) e^{-(c h/lambda_M) t/2}:
   a class-KL bound in |z1(0)| = |(s(0), rho(0))| and t that nothing of z2(.) enters (only
   (16), (17) and (10b) are used) and that does not depend on the initial time. *)
Lemma T2_upstream_ugas :
  let c := window_floor rb (lM / lm * norm2 s n 0) n in
  let S0 := sqrt (lM / lm) * sqrt (norm2 s n 0) in
  forall t, 0 <= t ->
    sqrt (norm2 s n t) <= S0 * exp (- (c * h / lM) * t) /\
    forall i, (i < n)%nat ->
      0 < H2 i * exp (- (theta (H2 i) (H3 i) / 4)) - H3 i /\
      Rabs (rho i t) <=
        (Rabs (rho i 0) + 2 * S0 / sqrt (2 * theta (H2 i) (H3 i)))
          * exp (- (H2 i * exp (- (theta (H2 i) (H3 i) / 4)) - H3 i) * (t / 2))
        + 2 * S0 / sqrt (2 * theta (H2 i) (H3 i)) * exp (- (c * h / lM) * (t / 2)).
Proof.
  intros c S0 t Ht.
  assert (Hrb : forall i, (i < n)%nat -> 0 < rb i) by (intros i Hi; apply Hgains, Hi).
  assert (HH1 : forall i, (i < n)%nat -> h <= H1 i) by (intros i Hi; apply Hgains, Hi).
  assert (Hsec2 : forall i y, (i < n)%nat -> y * v2 i y <= 0) by (intros i y Hi; apply Hsectors, Hi).
  assert (HE := L4_exponential n lm lM 0 Hlm HlmM U dU s HU H16 rb Hrb rho v2 H1 h Hh HH1 Hsec2 H17).
  cbv zeta in HE. destruct HE as [_ HE]. fold c in HE.
  (* |s(u)| <= S0 e^{-(c h/lambda_M) u} for u >= 0. *)
  assert (Hs_exp : forall u, 0 <= u -> sqrt (norm2 s n u) <= S0 * exp (- (c * h / lM) * u)).
  { intros u Hu. destruct (HE u Hu) as [_ [H1' H2']]. replace (u - 0) with u in H1' by ring.
    apply Rle_trans with (1 := H1'). apply Rmult_le_compat_r; [apply Rlt_le, exp_pos | exact H2']. }
  assert (Hsi : forall i u, (i < n)%nat -> Rabs (s i u) <= sqrt (norm2 s n u)).
  { intros i u Hi. rewrite <- sqrt_Rsqr_abs. apply sqrt_le_1_alt.
    rewrite Rsqr_pow2. apply component_le_norm2, Hi. }
  assert (Hc : 0 < c) by apply window_floor_pos.
  assert (HlM : 0 < lM) by lra.
  assert (Hr : 0 < c * h / lM) by (apply Rdiv_lt_0_compat; [apply Rmult_lt_0_compat|]; lra).
  assert (HS0 : 0 <= S0) by (apply Rmult_le_pos; apply sqrt_pos).
  split; [apply Hs_exp, Ht|].
  intros i Hi.
  destruct (Hgains i Hi) as [_ [HH3 [HH32 [Hrbi _]]]].
  set (G := 2 / sqrt (2 * theta (H2 i) (H3 i))).
  set (k := H2 i * exp (- (theta (H2 i) (H3 i) / 4)) - H3 i).
  assert (Hk := L3_kappa0_pos (H2 i) (H3 i) HH3 HH32). fold k in Hk.
  assert (Hth := theta_pos (H2 i) (H3 i) HH3 HH32).
  assert (HG : 0 <= G) by (unfold G; apply Rdiv_le_0_compat; [lra | apply sqrt_lt_R0; lra]).
  split; [exact Hk|].
  set (tau := t / 2).
  assert (Htau : 0 <= tau <= t) by (unfold tau; lra).
  (* On [0, tau]: |s_i| <= S0. *)
  assert (H1s := L3_iss_from (H2 i) (H3 i) (rb i) HH3 HH32 Hrbi (s i) (rho i)
                   (fun u Hu => Hrho i u Hi Hu) 0 tau S0 (Rle_refl 0) (proj1 Htau)).
  assert (H1s' : Rabs (rho i tau) <= Rabs (rho i 0) + G * S0).
  { fold k in H1s. replace (2 * S0 / sqrt (2 * theta (H2 i) (H3 i))) with (G * S0) in H1s
      by (unfold G; field; apply Rgt_not_eq, sqrt_lt_R0; lra).
    assert (Hb : forall u, 0 <= u <= tau -> Rabs (s i u) <= S0).
    { intros u Hu. apply Rle_trans with (1 := Hsi i u Hi).
      apply Rle_trans with (1 := Hs_exp u (proj1 Hu)).
      rewrite <- (Rmult_1_r S0) at 2. apply Rmult_le_compat_l; [exact HS0|].
      rewrite <- exp_0. apply exp_mono. nra. }
    specialize (H1s Hb).
    assert (exp (- k * (tau - 0)) <= 1) by (rewrite <- exp_0; apply exp_mono; nra).
    assert (0 <= Rabs (rho i 0)) by apply Rabs_pos. nra. }
  (* On [tau, t]: |s_i| <= S0 e^{-(c h/lambda_M) tau}. *)
  assert (H2s := L3_iss_from (H2 i) (H3 i) (rb i) HH3 HH32 Hrbi (s i) (rho i)
                   (fun u Hu => Hrho i u Hi Hu) tau t (S0 * exp (- (c * h / lM) * tau))
                   (proj1 Htau) (proj2 Htau)).
  fold k in H2s.
  assert (Hb2 : forall u, tau <= u <= t -> Rabs (s i u) <= S0 * exp (- (c * h / lM) * tau)).
  { intros u Hu. apply Rle_trans with (1 := Hsi i u Hi).
    apply Rle_trans with (1 := Hs_exp u ltac:(lra)).
    apply Rmult_le_compat_l; [exact HS0|]. apply exp_mono. nra. }
  specialize (H2s Hb2).
  replace (t - tau) with (t / 2) in H2s by (unfold tau; field).
  fold tau. fold G.
  replace (2 * S0 / sqrt (2 * theta (H2 i) (H3 i))) with (G * S0)
    by (unfold G; field; apply Rgt_not_eq, sqrt_lt_R0; lra).
  replace (2 * (S0 * exp (- (c * h / lM) * tau)) / sqrt (2 * theta (H2 i) (H3 i)))
    with (G * S0 * exp (- (c * h / lM) * tau)) in H2s
    by (unfold G; field; apply Rgt_not_eq, sqrt_lt_R0; lra).
  apply Rle_trans with (1 := H2s).
  apply Rplus_le_compat_r. unfold tau in *. apply Rmult_le_compat_r; [apply Rlt_le, exp_pos|].
  exact H1s'.
Qed.

(* obligation: T2.ugb *)
(* The solutions of (12) are UGB, with theorem-2.md step 3's bounds: for every t >= 0 and
   joint i, with S0 = sqrt(lambda_M/lambda_m) |s(0)|, c the floor of E9 and
   L = S0 lambda_M/(c h) (L4.integrable),
     |s(t)| <= S0,                    |rho_i(t)| <= max(|rho_i(0)|, rho_i*(S0)),
     |xi_i(t)| <= |xi_i(0)| + L,       |sigma_i(t)| <= max(|sigma_i(0)|, sigma_i*(|xi_i(0)| + L)).
   Each bound depends on the state at time 0 only; since the hypotheses do not mention the
   time origin (M(t) enters only through (16) and (17)), the same holds from any initial time:
   the bounds are uniform in t0. *)
Lemma T2_ugb :
  let S0 := sqrt (lM / lm) * sqrt (norm2 s n 0) in
  let L := S0 * lM / (window_floor rb (lM / lm * norm2 s n 0) n * h) in
  forall t, 0 <= t ->
    sqrt (norm2 s n t) <= S0 /\
    forall i, (i < n)%nat ->
      Rabs (rho i t) <= Rmax (Rabs (rho i 0)) (ceiling (H2 i) (H3 i) (rb i) S0) /\
      Rabs (xi i t) <= Rabs (xi i 0) + L /\
      Rabs (sigma i t) <= Rmax (Rabs (sigma i 0)) (ceiling (K2 i) (K3 i) (sb i) (Rabs (xi i 0) + L)).
Proof.
  intros S0 L t Ht.
  assert (Hrb : forall i, (i < n)%nat -> 0 < rb i) by (intros i Hi; apply Hgains, Hi).
  assert (HH1 : forall i, (i < n)%nat -> h <= H1 i) by (intros i Hi; apply Hgains, Hi).
  assert (Hsec2 : forall i y, (i < n)%nat -> y * v2 i y <= 0) by (intros i y Hi; apply Hsectors, Hi).
  assert (Hneg := L4_decrease_nonpos n 0 dU s rb Hrb rho v2 H1 h Hh HH1 Hsec2 H17).
  (* |s(u)| <= S0 for every u >= 0, hence every |s_i(u)| <= S0. *)
  assert (Hsu : forall u, 0 <= u -> sqrt (norm2 s n u) <= S0).
  { intros u Hu. exact (proj2 (proj2 (L4_ugb n lm lM 0 Hlm HlmM U dU s HU H16 Hneg u Hu))). }
  assert (Hsi : forall i u, (i < n)%nat -> Rabs (s i u) <= sqrt (norm2 s n u)).
  { intros i u Hi. rewrite <- sqrt_Rsqr_abs. apply sqrt_le_1_alt.
    rewrite Rsqr_pow2. apply component_le_norm2, Hi. }
  split; [apply Hsu, Ht|].
  intros i Hi.
  destruct (Hgains i Hi) as [_ [HH3 [HH32 [Hrbi [HK1 [HK3 [HK32 Hsb]]]]]]].
  destruct (Hsectors i 0 Hi) as [_ _].
  assert (Hsec1 : forall y, y * v1 i y <= 0) by (intros y; apply Hsectors, Hi).
  (* The integral of |s_i| over [0, t] is at most L. *)
  assert (Hint : RInt (fun u => Rabs (s i u)) 0 t <= L).
  { apply Rle_trans with (RInt (fun u => sqrt (norm2 s n u)) 0 t).
    - apply RInt_le; [exact Ht | | |].
      + apply (@ex_RInt_continuous R_CompleteNormedModule). intros z _.
        apply continuous_Rabs_comp, Hs, Hi.
      + apply (@ex_RInt_continuous R_CompleteNormedModule). intros z _.
        apply (continuous_comp (fun u => norm2 s n u) sqrt); [|apply continuous_sqrt].
        unfold norm2. apply (sumj_continuous (fun j u => s j u ^ 2)). intros j Hj.
        apply (continuous_mult (s j) (fun u => s j u ^ 1)); [apply Hs, Hj|].
        apply (continuous_mult (s j) (fun _ => 1)); [apply Hs, Hj | apply continuous_const].
      + intros u _. apply Hsi, Hi.
    - exact (L4_integrable n lm lM 0 U dU s rb rho v2 H1 h Hlm HlmM HU H16 Hrb Hh HH1 Hsec2 H17
               (fun j u Hj => Hs j u Hj) t Ht). }
  assert (HL : 0 <= RInt (fun u => Rabs (s i u)) 0 t).
  { apply RInt_ge_0; [exact Ht | | intros; apply Rabs_pos].
    apply (@ex_RInt_continuous R_CompleteNormedModule). intros z _.
    apply continuous_Rabs_comp, Hs, Hi. }
  split; [|split].
  - apply (proj1 (L3_rho_ceiling (H2 i) (H3 i) (rb i) HH3 HH32 Hrbi (s i) (rho i)
                    (fun u Hu => Hrho i u Hi Hu) t S0 Ht
                    (fun u Hu => Rle_trans _ _ _ (Hsi i u Hi) (Hsu u (proj1 Hu))))).
  - assert (H := L1_error_bound (K1 i) (sb i) HK1 Hsb (v1 i) Hsec1 (s i) (fun u => Hs i u Hi)
                   (xi i) (sigma i) (fun u Hu => Hxi i u Hi Hu) t Ht).
    lra.
  - assert (H := L1_sigma_ceiling (K1 i) (K2 i) (K3 i) (sb i) HK1 HK3 HK32 Hsb (v1 i) Hsec1 (s i)
                   (fun u => Hs i u Hi) (xi i) (sigma i) (fun u Hu => Hxi i u Hi Hu)
                   (fun u Hu => Hsig i u Hi Hu) t Ht).
    change (Rabs (sigma i t) <= Rmax (Rabs (sigma i 0))
              (ceiling (K2 i) (K3 i) (sb i) (Rabs (xi i 0) + RInt (fun u => Rabs (s i u)) 0 t))) in H.
    apply Rle_trans with (1 := H). apply Rmax_le_compat; [lra|].
    apply ceiling_mono; try assumption.
    assert (0 <= Rabs (xi i 0)) by apply Rabs_pos.
    rewrite (Rabs_pos_eq (Rabs (xi i 0) + RInt (fun u => Rabs (s i u)) 0 t)) by lra.
    rewrite (Rabs_pos_eq (Rabs (xi i 0) + L)) by lra. lra.
Qed.

End UGB.
