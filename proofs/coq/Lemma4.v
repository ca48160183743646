(* Lemma 4 (proofs/lemma-4.md): the s subsystem (14a) is UGAS, with the constant c of (18)
   explicit (errata E9).

   The Lyapunov function U(t) = 1/2 s^T M(t) s is kept abstract: the lemmas take as
   hypotheses exactly what the paper's (16) and (17) give, for n joints with s_i(t):
     (16)  lambda_m |s(t)|^2 <= 2 U(t) <= lambda_M |s(t)|^2,   0 < lambda_m <= lambda_M
           (T2.inertia-bounds, an assumption on the robot);
     (17)  U'(t) = sum_i [(1 - E_i) s_i v_i(s_i) - E_i H1_i s_i^2],
           E_i = exp(-s_i^2/(2(rb_i^2 + rho_i(t)^2)))        (L4.decrease: from (10a) and
           M' = C + C^T; a matrix identity, not re-proved here),
   with U differentiable at every t >= t0 and rho_i(.) arbitrary functions. |s|^2 is
   sumj (fun i => s_i(t)^2) n. *)

From Coq Require Import Reals Psatz.
From Coquelicot Require Import Coquelicot.
From AVA Require Import Comparison Window.
Open Scope R_scope.

Definition norm2 (s : nat -> R -> R) (n : nat) (t : R) : R := sumj (fun i => s i t ^ 2) n.

(* The code's c (lyapunov::lemma4_window_floor): the fold of min over the joints from 1 of
   exp(-reach/(2 rb_i^2)), reach = (lambda_M/lambda_m) |s(t0)|^2. *)
Fixpoint window_floor (rb : nat -> R) (reach : R) (n : nat) : R :=
  match n with
  | O => 1
  | S k => Rmin (window_floor rb reach k) (exp (- (reach / (2 * rb k ^ 2))))
  end.

Lemma window_floor_pos (rb : nat -> R) (reach : R) (n : nat) : 0 < window_floor rb reach n.
Proof.
  induction n as [|k IH]; simpl; [lra|].
  apply Rmin_pos; [exact IH | apply exp_pos].
Qed.

Lemma window_floor_le (rb : nat -> R) (reach : R) (n i : nat) :
  (i < n)%nat -> window_floor rb reach n <= exp (- (reach / (2 * rb i ^ 2))).
Proof.
  induction n as [|k IH]; intros Hi; [lia|]. simpl.
  destruct (Nat.eq_dec i k) as [->|Hne]; [apply Rmin_r|].
  apply Rle_trans with (window_floor rb reach k); [apply Rmin_l | apply IH; lia].
Qed.

(* c decreases as the reach grows. *)
Lemma window_floor_antitone (rb : nat -> R) (n : nat) (r1 r2 : R) :
  r1 <= r2 -> window_floor rb r2 n <= window_floor rb r1 n.
Proof.
  intros Hr. induction n as [|k IH]; simpl; [lra|].
  apply Rmin_glb.
  - apply Rle_trans with (window_floor rb r2 k); [apply Rmin_l | exact IH].
  - apply Rle_trans with (exp (- (r2 / (2 * rb k ^ 2)))); [apply Rmin_r|].
    apply exp_mono. apply Ropp_le_contravar. unfold Rdiv.
    apply Rmult_le_compat_r; [|exact Hr].
    destruct (Req_dec (rb k) 0) as [H0|H0].
    + rewrite H0. replace (2 * 0 ^ 2) with 0 by ring. rewrite Rinv_0. lra.
    + apply Rlt_le, Rinv_0_lt_compat.
      assert (0 < rb k ^ 2) by (rewrite <- Rsqr_pow2; apply Rlt_0_sqr, H0). lra.
Qed.

Lemma norm2_nonneg (s : nat -> R -> R) (n : nat) (t : R) : 0 <= norm2 s n t.
Proof. apply sumj_nonneg. intros i _. apply pow2_ge_0. Qed.

Lemma component_le_norm2 (s : nat -> R -> R) (n i : nat) (t : R) :
  (i < n)%nat -> s i t ^ 2 <= norm2 s n t.
Proof. intros Hi. apply (term_le_sumj (fun i => s i t ^ 2) n i); [intros; apply pow2_ge_0|exact Hi]. Qed.

(* The Grönwall step shared by L4.exponential and T2.rate-bound: from U' <= -h |s|^2 and
   (16), U(t) <= U(t0) e^{-2h(t - t0)/lambda_M} and
   |s(t)| <= sqrt(2 U(t0)/lambda_m) e^{-h(t - t0)/lambda_M}. *)
Lemma storage_decay (U dU N : R -> R) (t0 lm lM h : R) :
  0 < lm -> 0 < lM -> 0 <= h -> (forall t, 0 <= N t) ->
  (forall t, t0 <= t -> is_derive U t (dU t)) ->
  (forall t, t0 <= t -> dU t <= - h * N t) ->
  (forall t, t0 <= t -> lm * N t <= 2 * U t /\ 2 * U t <= lM * N t) ->
  forall t, t0 <= t ->
    U t <= U t0 * exp (- (2 * h / lM) * (t - t0)) /\
    sqrt (N t) <= sqrt (2 * U t0 / lm) * exp (- (h / lM) * (t - t0)).
Proof.
  intros Hlm HlM Hh HN HU HdU H16 t Ht.
  assert (HUt : U t <= U t0 * exp (- (2 * h / lM) * (t - t0))).
  { apply (gronwall U dU (- (2 * h / lM)) t0 HU); [|exact Ht].
    intros u Hu. destruct (H16 u Hu) as [_ H2]. specialize (HdU u Hu).
    assert (Hn : 2 * U u / lM <= N u).
    { apply (Rmult_le_reg_r lM); [lra|]. unfold Rdiv. rewrite Rmult_assoc, Rinv_l by lra. lra. }
    assert (h * (2 * U u / lM) <= h * N u) by (apply Rmult_le_compat_l; lra).
    replace (- (2 * h / lM) * U u) with (- (h * (2 * U u / lM))) by (field; lra). lra. }
  split; [exact HUt|].
  destruct (H16 t Ht) as [H1 _].
  destruct (H16 t0 (Rle_refl t0)) as [H1' H2'].
  assert (HN0 := HN t0).
  assert (HU0 : 0 <= U t0) by nra.
  assert (HNt : N t <= 2 * U t0 / lm * exp (- (2 * h / lM) * (t - t0))).
  { apply (Rmult_le_reg_l lm); [exact Hlm|].
    replace (lm * (2 * U t0 / lm * exp (- (2 * h / lM) * (t - t0))))
      with (2 * (U t0 * exp (- (2 * h / lM) * (t - t0)))) by (field; lra). lra. }
  replace (2 * U t0 / lm * exp (- (2 * h / lM) * (t - t0)))
    with ((sqrt (2 * U t0 / lm) * exp (- (h / lM) * (t - t0))) ^ 2) in HNt.
  - apply sqrt_le_of_sq; [|exact HNt].
    apply Rmult_le_pos; [apply sqrt_pos | apply Rlt_le, exp_pos].
  - rewrite Rpow_mult_distr, pow2_sqrt.
    + simpl. rewrite Rmult_1_r, <- exp_plus. f_equal. f_equal. field. lra.
    + apply Rmult_le_pos; [lra | apply Rlt_le, Rinv_0_lt_compat, Hlm].
Qed.

Section Lemma4.

Variable n : nat.
Variables lm lM t0 : R.
Hypothesis Hlm : 0 < lm.
Hypothesis HlmM : lm <= lM.
Variables U dU : R -> R.
Variable s : nat -> R -> R.
Hypothesis HU : forall t, t0 <= t -> is_derive U t (dU t).
Hypothesis H16 : forall t, t0 <= t -> lm * norm2 s n t <= 2 * U t /\ 2 * U t <= lM * norm2 s n t.

(* obligation: L4.ugb *)
(* From (16) and U' <= 0: U(t) <= U(t0), |s(t)|^2 <= (lambda_M/lambda_m) |s(t0)|^2 and
   |s(t)| <= sqrt(lambda_M/lambda_m) |s(t0)|, for every initial time t0. *)
Lemma L4_ugb :
  (forall t, t0 <= t -> dU t <= 0) ->
  forall t, t0 <= t ->
    U t <= U t0 /\ norm2 s n t <= lM / lm * norm2 s n t0 /\
    sqrt (norm2 s n t) <= sqrt (lM / lm) * sqrt (norm2 s n t0).
Proof.
  intros Hneg t Ht.
  assert (HUt : U t <= U t0).
  { apply (nonincreasing_on U dU t0 t Ht).
    - intros u Hu. apply HU. lra.
    - intros u Hu. apply Hneg. lra. }
  destruct (H16 t Ht) as [H1 _]. destruct (H16 t0 (Rle_refl t0)) as [_ H2].
  assert (HN : norm2 s n t <= lM / lm * norm2 s n t0).
  { apply (Rmult_le_reg_l lm); [exact Hlm|].
    replace (lm * (lM / lm * norm2 s n t0)) with (lM * norm2 s n t0) by (field; lra). lra. }
  split; [exact HUt|]. split; [exact HN|].
  rewrite <- sqrt_mult_alt by (apply Rmult_le_pos; [lra | apply Rlt_le, Rinv_0_lt_compat; lra]).
  apply sqrt_le_1_alt. exact HN.
Qed.

Variable rb : nat -> R.
Hypothesis Hrb : forall i, (i < n)%nat -> 0 < rb i.

(* obligation: L4.uniform-c *)
(* Along the upstream (U' <= 0), for every joint i and every rho (any real, so c does not
   depend on rho(.)): E_rho,i(t) >= c = min_i exp(-(lambda_M/lambda_m)|s(t0)|^2/(2 rb_i^2)) > 0. *)
Lemma L4_uniform_c :
  (forall t, t0 <= t -> dU t <= 0) ->
  0 < window_floor rb (lM / lm * norm2 s n t0) n /\
  forall t, t0 <= t -> forall i, (i < n)%nat -> forall rho,
    window_floor rb (lM / lm * norm2 s n t0) n <= E (rb i) (s i t) rho.
Proof.
  intros Hneg. split; [apply window_floor_pos|].
  intros t Ht i Hi rho.
  set (reach := lM / lm * norm2 s n t0).
  assert (Hreach : 0 <= reach).
  { unfold reach. apply Rmult_le_pos; [|apply norm2_nonneg].
    apply Rmult_le_pos; [lra | apply Rlt_le, Rinv_0_lt_compat; lra]. }
  apply Rle_trans with (exp (- (reach / (2 * rb i ^ 2)))); [apply window_floor_le, Hi|].
  destruct (L4_ugb Hneg t Ht) as [_ [HN _]].
  assert (Hsi : s i t ^ 2 <= sqrt reach ^ 2).
  { rewrite pow2_sqrt by exact Hreach.
    apply Rle_trans with (norm2 s n t); [apply component_le_norm2, Hi | exact HN]. }
  assert (H := E_floor (rb i) (s i t) rho (sqrt reach) (Hrb i Hi) Hsi).
  rewrite pow2_sqrt in H by exact Hreach. exact H.
Qed.

(* The upstream's inputs for (17): the states rho_i(.), the global controllers v_i with the
   sector condition, the damping H1_i >= h > 0. *)
Variable rho : nat -> R -> R.
Variable v : nat -> R -> R.
Variable H1 : nat -> R.
Variable h : R.
Hypothesis Hh : 0 < h.
Hypothesis HH1 : forall i, (i < n)%nat -> h <= H1 i.
Hypothesis Hsector : forall i y, (i < n)%nat -> y * v i y <= 0.
Hypothesis H17 : forall t, t0 <= t ->
  dU t = sumj (fun i => (1 - E (rb i) (s i t) (rho i t)) * (s i t * v i (s i t))
                        - E (rb i) (s i t) (rho i t) * H1 i * s i t ^ 2) n.

Lemma L4_decrease_nonpos : forall t, t0 <= t -> dU t <= 0.
Proof.
  intros t Ht. rewrite (H17 t Ht). rewrite <- (sumj_zero n).
  apply sumj_le. intros i Hi.
  assert (HE0 := E_pos (rb i) (s i t) (rho i t)).
  assert (HE1 := E_le_1 (rb i) (s i t) (rho i t) (Hrb i Hi)).
  assert (Hv := Hsector i (s i t) Hi). assert (HH := HH1 i Hi).
  assert (0 <= s i t ^ 2) by apply pow2_ge_0.
  assert ((1 - E (rb i) (s i t) (rho i t)) * (s i t * v i (s i t)) <= 0) by nra.
  assert (0 <= E (rb i) (s i t) (rho i t) * H1 i * s i t ^ 2).
  { apply Rmult_le_pos; [apply Rmult_le_pos|]; lra. }
  lra.
Qed.

(* obligation: L4.exponential *)
(* (18) with c explicit, and its consequence: U' <= -c h |s|^2, so
   U(t) <= U(t0) e^{-2ch(t - t0)/lambda_M} and
   |s(t)| <= sqrt(2U(t0)/lambda_m) e^{-ch(t - t0)/lambda_M}
          <= sqrt(lambda_M/lambda_m) |s(t0)| e^{-ch(t - t0)/lambda_M},
   uniformly in t0 and in rho(.). *)
Lemma L4_exponential :
  let c := window_floor rb (lM / lm * norm2 s n t0) n in
  (forall t, t0 <= t -> dU t <= - (c * h) * norm2 s n t) /\
  forall t, t0 <= t ->
    U t <= U t0 * exp (- (2 * (c * h) / lM) * (t - t0)) /\
    sqrt (norm2 s n t) <= sqrt (2 * U t0 / lm) * exp (- (c * h / lM) * (t - t0)) /\
    sqrt (2 * U t0 / lm) <= sqrt (lM / lm) * sqrt (norm2 s n t0).
Proof.
  intros c.
  destruct (L4_uniform_c L4_decrease_nonpos) as [Hc0 Hc].
  fold c in Hc0, Hc.
  assert (H18 : forall t, t0 <= t -> dU t <= - (c * h) * norm2 s n t).
  { intros t Ht. rewrite (H17 t Ht). unfold norm2.
    rewrite <- sumj_scal. apply sumj_le. intros i Hi.
    assert (HE := Hc t Ht i Hi (rho i t)).
    assert (HE1 := E_le_1 (rb i) (s i t) (rho i t) (Hrb i Hi)).
    assert (Hv := Hsector i (s i t) Hi). assert (HH := HH1 i Hi).
    assert (Hs2 : 0 <= s i t ^ 2) by apply pow2_ge_0.
    assert ((1 - E (rb i) (s i t) (rho i t)) * (s i t * v i (s i t)) <= 0) by nra.
    assert (c * h * s i t ^ 2 <= E (rb i) (s i t) (rho i t) * H1 i * s i t ^ 2).
    { apply Rmult_le_compat_r; [exact Hs2|]. apply Rmult_le_compat; lra. }
    lra. }
  split; [exact H18|]. intros t Ht.
  assert (HlM : 0 < lM) by lra.
  assert (Hch : 0 <= c * h) by (apply Rmult_le_pos; lra).
  destruct (storage_decay U dU (norm2 s n) t0 lm lM (c * h) Hlm HlM Hch
                    (norm2_nonneg s n) HU H18 H16 t Ht)
    as [HU' Hs'].
  split; [exact HU'|]. split; [exact Hs'|].
  destruct (H16 t0 (Rle_refl t0)) as [_ H2].
  rewrite <- sqrt_mult_alt by (apply Rmult_le_pos; [lra | apply Rlt_le, Rinv_0_lt_compat; lra]).
  apply sqrt_le_1_alt. apply (Rmult_le_reg_l lm); [exact Hlm|].
  replace (lm * (2 * U t0 / lm)) with (2 * U t0) by (field; lra).
  replace (lm * (lM / lm * norm2 s n t0)) with (lM * norm2 s n t0) by (field; lra). lra.
Qed.

End Lemma4.

(* The integral of a continuous g with 0 <= g(t) <= A e^{-mu (t - t0)} over [t0, T] is at
   most A/mu. *)
Lemma integral_exp_bound (g : R -> R) (A mu t0 T : R) :
  0 < mu -> t0 <= T ->
  (forall t, continuous g t) ->
  (forall t, t0 <= t -> g t <= A * exp (- mu * (t - t0))) ->
  0 <= A ->
  RInt g t0 T <= A / mu.
Proof.
  intros Hmu HT Hg Hle HA.
  set (F := fun t => - (A / mu) * exp (- mu * (t - t0))).
  assert (HF : forall t, is_derive F t (A * exp (- mu * (t - t0)))).
  { intros t. unfold F. auto_derive; [exact I|]. unfold Rminus. field. lra. }
  assert (Hcont : forall t, continuous (fun t => A * exp (- mu * (t - t0))) t).
  { intros t.
    apply (is_derive_continuous _ t (- mu * (A * exp (- mu * (t - t0))))).
    auto_derive; [exact I|]. unfold Rminus. ring. }
  assert (Hint : is_RInt (fun t => A * exp (- mu * (t - t0))) t0 T (F T - F t0)).
  { apply (is_RInt_derive F). - intros x _. apply HF. - intros x _. apply Hcont. }
  apply Rle_trans with (F T - F t0).
  - apply (is_RInt_le g (fun t => A * exp (- mu * (t - t0))) t0 T (RInt g t0 T) (F T - F t0) HT).
    + apply (@RInt_correct R_CompleteNormedModule).
      apply (@ex_RInt_continuous R_CompleteNormedModule). intros z _. apply Hg.
    + exact Hint.
    + intros x Hx. apply Hle. lra.
  - unfold F. replace (t0 - t0) with 0 by ring. rewrite Rmult_0_r, exp_0.
    assert (0 <= A / mu * exp (- mu * (T - t0))).
    { apply Rmult_le_pos; [apply Rmult_le_pos; [exact HA | apply Rlt_le, Rinv_0_lt_compat, Hmu]|].
      apply Rlt_le, exp_pos. }
    lra.
Qed.

(* obligation: L4.integrable *)
(* Under Lemma 4's hypotheses and with each s_i continuous, the integral of |s| over
   [t0, T] is at most L = sqrt(lambda_M/lambda_m) |s(t0)| lambda_M / (c h), for every T:
   the downstream's input is integrable, uniformly (L depends on |s(t0)| only). *)
Lemma L4_integrable (n : nat) (lm lM t0 : R) (U dU : R -> R) (s : nat -> R -> R)
    (rb : nat -> R) (rho v : nat -> R -> R) (H1 : nat -> R) (h : R) :
  0 < lm -> lm <= lM ->
  (forall t, t0 <= t -> is_derive U t (dU t)) ->
  (forall t, t0 <= t -> lm * norm2 s n t <= 2 * U t /\ 2 * U t <= lM * norm2 s n t) ->
  (forall i, (i < n)%nat -> 0 < rb i) ->
  0 < h -> (forall i, (i < n)%nat -> h <= H1 i) ->
  (forall i y, (i < n)%nat -> y * v i y <= 0) ->
  (forall t, t0 <= t ->
    dU t = sumj (fun i => (1 - E (rb i) (s i t) (rho i t)) * (s i t * v i (s i t))
                          - E (rb i) (s i t) (rho i t) * H1 i * s i t ^ 2) n) ->
  (forall i t, (i < n)%nat -> continuous (s i) t) ->
  forall T, t0 <= T ->
    RInt (fun t => sqrt (norm2 s n t)) t0 T
    <= sqrt (lM / lm) * sqrt (norm2 s n t0) * lM
       / (window_floor rb (lM / lm * norm2 s n t0) n * h).
Proof.
  intros Hlm HlmM HU H16 Hrb Hh HH1 Hsec H17 Hcont T HT.
  assert (HE := L4_exponential n lm lM t0 Hlm HlmM U dU s HU H16 rb Hrb rho v H1 h Hh HH1 Hsec H17).
  cbv zeta in HE. destruct HE as [_ HE].
  set (c := window_floor rb (lM / lm * norm2 s n t0) n) in *.
  assert (Hc : 0 < c) by apply window_floor_pos.
  set (A := sqrt (lM / lm) * sqrt (norm2 s n t0)).
  replace (A * lM / (c * h)) with (A / (c * h / lM)) by (field; repeat split; lra).
  apply integral_exp_bound.
  - apply Rdiv_lt_0_compat; [apply Rmult_lt_0_compat|]; lra.
  - exact HT.
  - intros t. apply (continuous_comp (fun t => norm2 s n t) sqrt).
    + unfold norm2. apply (sumj_continuous (fun i u => s i u ^ 2)). intros i Hi.
      apply (continuous_mult (s i) (fun u => s i u ^ 1)); [apply Hcont, Hi|].
      apply (continuous_mult (s i) (fun _ => 1)); [apply Hcont, Hi | apply continuous_const].
    + apply continuous_sqrt.
  - intros t Ht. destruct (HE t Ht) as [_ [H1' H2']].
    apply Rle_trans with (1 := H1').
    replace (- (c * h / lM) * (t - t0)) with (- (c * h / lM) * (t - t0)) by ring.
    apply Rmult_le_compat_r; [apply Rlt_le, exp_pos | exact H2'].
  - unfold A. apply Rmult_le_pos; apply sqrt_pos.
Qed.
