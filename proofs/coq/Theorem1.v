(* Theorem 1 (Section II; proofs/theorem-1.md): the scalar AVA, machine-checked whole.

   The argument is carried out once for the downstream subsystem of one joint without input,
     xi'    = - k1 E xi + (1 - E) v(xi)          (10c) with s = 0
     sigma' = (k3 - k2 E) sigma                  (10d) = (2b)
     E      = exp (- xi^2 / (2 (sb^2 + sigma^2)))  (3)
   for any global controller v with the sector condition y v(y) <= 0 (T2.sector-g1). With
   v = 0 it is Theorem 1's closed loop (1)-(3); with a sector-abiding v it is Lemma 2's
   (Lemma2.v). Hypotheses: k1 > 0, k2 > k3 > 0, sb > 0, and (xi, sigma) differentiable at
   every t >= 0 with the derivatives above (a solution on [0, oo); the lemmas hold for every
   such solution). Existence and uniqueness of solutions (Picard-Lindelöf) is not proved
   here. *)

From Coq Require Import Reals Psatz.
From Coquelicot Require Import Coquelicot.
From AVA Require Import Comparison Window.
Open Scope R_scope.

Section Downstream.

Variables k1 k2 k3 sb : R.
Hypothesis Hk1 : 0 < k1.
Hypothesis Hk3 : 0 < k3.
Hypothesis Hk32 : k3 < k2.
Hypothesis Hsb : 0 < sb.
Variable v : R -> R.
Hypothesis Hv : forall y, y * v y <= 0.
Variables xi sigma : R -> R.
Hypothesis Hxi : forall t, 0 <= t ->
  is_derive xi t (- k1 * E sb (xi t) (sigma t) * xi t + (1 - E sb (xi t) (sigma t)) * v (xi t)).
Hypothesis Hsig : forall t, 0 <= t ->
  is_derive sigma t ((k3 - k2 * E sb (xi t) (sigma t)) * sigma t).

Let dW (t : R) :=
  2 * xi t * (- k1 * E sb (xi t) (sigma t) * xi t + (1 - E sb (xi t) (sigma t)) * v (xi t)).

Lemma ds_W_derive (t : R) : 0 <= t -> is_derive (fun u => xi u ^ 2) t (dW t).
Proof. intros Ht. apply sq_derive, Hxi, Ht. Qed.

(* (xi^2)' <= -2 k1 E xi^2: the sector condition and E <= 1. *)
Lemma ds_W_rate (t : R) : dW t <= - 2 * k1 * E sb (xi t) (sigma t) * xi t ^ 2.
Proof.
  unfold dW. assert (HE : E sb (xi t) (sigma t) <= 1) by (apply E_le_1, Hsb).
  assert (Hs := Hv (xi t)).
  assert (Hp : (1 - E sb (xi t) (sigma t)) * (xi t * v (xi t)) <= 0) by nra.
  replace (2 * xi t * (- k1 * E sb (xi t) (sigma t) * xi t
                       + (1 - E sb (xi t) (sigma t)) * v (xi t)))
    with (- 2 * k1 * E sb (xi t) (sigma t) * xi t ^ 2
          + 2 * ((1 - E sb (xi t) (sigma t)) * (xi t * v (xi t)))) by ring.
  lra.
Qed.

Lemma ds_error_monotone (s t : R) : 0 <= s -> s <= t -> Rabs (xi t) <= Rabs (xi s).
Proof.
  intros Hs Hst.
  assert (H : xi t ^ 2 <= xi s ^ 2).
  { apply (nonincreasing_on (fun u => xi u ^ 2) dW s t Hst).
    - intros u Hu. apply ds_W_derive. lra.
    - intros u Hu. assert (H := ds_W_rate u). assert (0 < E sb (xi u) (sigma u)) by apply E_pos.
      assert (0 <= xi u ^ 2) by apply pow2_ge_0.
      assert (0 <= k1 * E sb (xi u) (sigma u) * xi u ^ 2).
      { apply Rmult_le_pos; [apply Rmult_le_pos|]; lra. }
      lra. }
  apply abs_le_of_sq; [apply Rabs_pos|]. rewrite abs_sq. exact H.
Qed.

Lemma ds_sigma_bound (t : R) :
  0 <= t -> Rabs (sigma t) <= Rmax (Rabs (sigma 0)) (ceiling k2 k3 sb (xi 0)).
Proof.
  intros Ht. rewrite <- ceiling_abs.
  apply (window_ceiling_bound k2 k3 sb 0 Hk3 Hk32 Hsb xi sigma Hsig t (Rabs (xi 0)) Ht).
  intros u Hu. apply ds_error_monotone; lra.
Qed.

(* The floor of the window along the motion: E >= c0 = exp(-xi(0)^2/(2 sb^2)). *)
Lemma ds_window_floor (t : R) :
  0 <= t -> exp (- (xi 0 ^ 2 / (2 * sb ^ 2))) <= E sb (xi t) (sigma t).
Proof.
  intros Ht. apply E_floor; [exact Hsb|].
  assert (H := sq_le_of_abs _ _ (ds_error_monotone 0 t (Rle_refl 0) Ht)).
  rewrite abs_sq in H. exact H.
Qed.

(* Stability with an explicit delta = min(eps, sb sqrt(2 theta)), the same for every
   solution. *)
Lemma ds_stability (eps : R) :
  0 < eps ->
  Rabs (xi 0) < Rmin eps (sb * sqrt (2 * theta k2 k3)) ->
  Rabs (sigma 0) < Rmin eps (sb * sqrt (2 * theta k2 k3)) ->
  ceiling k2 k3 sb (xi 0) = 0 /\
  forall t, 0 <= t -> Rabs (xi t) < eps /\ Rabs (sigma t) < eps.
Proof.
  intros Heps Hx Hs.
  assert (Hm1 := Rmin_l eps (sb * sqrt (2 * theta k2 k3))).
  assert (Hm2 := Rmin_r eps (sb * sqrt (2 * theta k2 k3))).
  assert (Hc : ceiling k2 k3 sb (xi 0) = 0) by (apply ceiling_zero_iff; lra).
  split; [exact Hc|]. intros t Ht. split.
  - assert (H := ds_error_monotone 0 t (Rle_refl 0) Ht). lra.
  - assert (H := ds_sigma_bound t Ht). rewrite Hc in H.
    rewrite Rmax_left in H by apply Rabs_pos. lra.
Qed.

(* The error decays: |xi(t)| <= |xi(0)| exp(-k1 c0 t), c0 = exp(-xi(0)^2/(2 sb^2)). *)
Lemma ds_error_decay (t : R) :
  0 <= t -> Rabs (xi t) <= Rabs (xi 0) * exp (- (k1 * exp (- (xi 0 ^ 2 / (2 * sb ^ 2)))) * t).
Proof.
  intros Ht.
  set (c0 := exp (- (xi 0 ^ 2 / (2 * sb ^ 2)))).
  apply abs_exp_of_sq.
  replace (2 * (- (k1 * c0) * t)) with (- 2 * (k1 * c0) * (t - 0)) by ring.
  apply (gronwall (fun u => xi u ^ 2) dW (- 2 * (k1 * c0)) 0); [| |exact Ht].
  - exact ds_W_derive.
  - intros u Hu. assert (H1 := ds_W_rate u). assert (H2 := ds_window_floor u Hu).
    fold c0 in H2. assert (0 <= xi u ^ 2) by apply pow2_ge_0.
    assert (k1 * c0 * xi u ^ 2 <= k1 * E sb (xi u) (sigma u) * xi u ^ 2).
    { apply Rmult_le_compat_r; [lra|]. apply Rmult_le_compat_l; lra. }
    lra.
Qed.

(* T1 (d)'s constant: e_bar = (1 + k3/k2)/2 lies strictly between k3/k2 and 1, and the
   rate where E >= e_bar is k3 - k2 e_bar = -(k2 - k3)/2. *)
Lemma ds_e_bar :
  k3 / k2 < (1 + k3 / k2) / 2 /\ (1 + k3 / k2) / 2 < 1 /\
  k3 - k2 * ((1 + k3 / k2) / 2) = - ((k2 - k3) / 2).
Proof.
  assert (Hr : k3 / k2 < 1).
  { apply (Rmult_lt_reg_r k2); [lra|]. unfold Rdiv. rewrite Rmult_assoc, Rinv_l; lra. }
  split; [lra|]. split; [lra|]. field. lra.
Qed.

(* The window closes: from some time T on, E >= e_bar and
   |sigma(t)| <= |sigma(T)| exp(-(k2 - k3)(t - T)/2). *)
Lemma ds_sigma_decay :
  exists T, 0 <= T /\ forall t, T <= t ->
    (1 + k3 / k2) / 2 <= E sb (xi t) (sigma t) /\
    Rabs (sigma t) <= Rabs (sigma T) * exp (- ((k2 - k3) / 2) * (t - T)).
Proof.
  destruct ds_e_bar as [He1 [He2 He3]].
  set (eb := (1 + k3 / k2) / 2) in *.
  assert (Heb0 : 0 < eb).
  { assert (0 < k3 / k2) by (apply Rdiv_lt_0_compat; lra). lra. }
  set (m := - ln eb).
  assert (Hm : 0 < m).
  { unfold m. assert (ln eb < 0); [|lra]. rewrite <- ln_1. apply ln_increasing; lra. }
  set (c0 := exp (- (xi 0 ^ 2 / (2 * sb ^ 2)))).
  assert (Hc0 : 0 < c0) by apply exp_pos.
  destruct (exp_eventually_below (xi 0 ^ 2) (2 * (k1 * c0)) 0 (2 * sb ^ 2 * m))
    as [T [HT HTb]].
  - apply pow2_ge_0.
  - apply Rmult_lt_0_compat; [lra|]. apply Rmult_lt_0_compat; lra.
  - apply Rmult_lt_0_compat; [nra|lra].
  - (* E >= e_bar from T on. *)
    assert (HE : forall t, T <= t -> eb <= E sb (xi t) (sigma t)).
    { intros t Ht.
      assert (Hx := ds_error_decay t (Rle_trans _ _ _ HT Ht)). fold c0 in Hx.
      apply sq_le_of_abs in Hx.
      replace ((Rabs (xi 0) * exp (- (k1 * c0) * t)) ^ 2)
        with (xi 0 ^ 2 * exp (- (2 * (k1 * c0)) * (t - 0))) in Hx.
      2: { rewrite <- (abs_sq (xi 0)). replace (- (2 * (k1 * c0)) * (t - 0))
             with (- (k1 * c0) * t + - (k1 * c0) * t) by ring. rewrite exp_plus. ring. }
      assert (Hq : xi t ^ 2 <= sqrt (2 * sb ^ 2 * m) ^ 2).
      { rewrite pow2_sqrt by nra. specialize (HTb t Ht). lra. }
      assert (HF := E_floor sb (xi t) (sigma t) _ Hsb Hq).
      rewrite pow2_sqrt in HF by nra.
      replace (- (2 * sb ^ 2 * m / (2 * sb ^ 2))) with (ln eb) in HF by (unfold m; field; nra).
      rewrite exp_ln in HF by exact Heb0. exact HF. }
    exists T. split; [exact HT|]. intros t Ht. split; [apply HE, Ht|].
    apply abs_exp_of_sq.
    replace (2 * (- ((k2 - k3) / 2) * (t - T))) with (- (k2 - k3) * (t - T)) by field.
    apply (gronwall (fun u => sigma u ^ 2)
             (fun u => 2 * (k3 - k2 * E sb (xi u) (sigma u)) * sigma u ^ 2) (- (k2 - k3)) T);
      [| |exact Ht].
    + intros u Hu. apply (window_sq_derive k2 k3 sb 0 xi sigma Hsig u). lra.
    + intros u Hu. specialize (HE u Hu).
      assert (0 <= sigma u ^ 2) by apply pow2_ge_0.
      assert (k3 - k2 * E sb (xi u) (sigma u) <= - ((k2 - k3) / 2)).
      { rewrite <- He3. assert (k2 * eb <= k2 * E sb (xi u) (sigma u)) by
          (apply Rmult_le_compat_l; lra). lra. }
      nra.
Qed.

(* Both converge: for every eps > 0, eventually |xi| < eps and |sigma| < eps. *)
Lemma ds_converges (eps : R) :
  0 < eps -> exists T, 0 <= T /\ forall t, T <= t -> Rabs (xi t) < eps /\ Rabs (sigma t) < eps.
Proof.
  intros Heps.
  set (c0 := exp (- (xi 0 ^ 2 / (2 * sb ^ 2)))).
  assert (Hc0 : 0 < c0) by apply exp_pos.
  destruct (exp_eventually_below (Rabs (xi 0)) (k1 * c0) 0 (eps / 2)) as [T1 [HT1 HT1b]].
  - apply Rabs_pos.
  - apply Rmult_lt_0_compat; lra.
  - lra.
  - destruct ds_sigma_decay as [T2 [HT2 HT2b]].
    destruct (exp_eventually_below (Rabs (sigma T2)) ((k2 - k3) / 2) T2 (eps / 2))
      as [T3 [HT3 HT3b]].
    + apply Rabs_pos.
    + lra.
    + lra.
    + exists (Rmax T1 T3). split; [apply Rle_trans with T1; [exact HT1 | apply Rmax_l]|].
      intros t Ht.
      assert (H1 := Rmax_l T1 T3). assert (H3 := Rmax_r T1 T3).
      split.
      * assert (Hx := ds_error_decay t ltac:(lra)). fold c0 in Hx.
        specialize (HT1b t ltac:(lra)). replace (t - 0) with t in HT1b by ring.
        replace (- (k1 * c0) * t) with (- (k1 * c0) * t) in Hx by ring. lra.
      * destruct (HT2b t ltac:(lra)) as [_ Hs].
        specialize (HT3b t ltac:(lra)). lra.
Qed.

End Downstream.

(* ---- Theorem 1 proper: v = 0. ---------------------------------------------------------- *)

Section Theorem1.

Variables k1 k2 k3 sb : R.
Hypothesis Hk1 : 0 < k1.
Hypothesis Hk3 : 0 < k3.
Hypothesis Hk32 : k3 < k2.
Hypothesis Hsb : 0 < sb.
Variables xi sigma : R -> R.
(* (1) with (2a): xi' = - k1 e^{-V} xi;  (2b): sigma' = (k3 - k2 e^{-V}) sigma;  V as (3). *)
Hypothesis Hxi : forall t, 0 <= t ->
  is_derive xi t (- k1 * exp (- (xi t ^ 2 / (2 * (sb ^ 2 + sigma t ^ 2)))) * xi t).
Hypothesis Hsig : forall t, 0 <= t ->
  is_derive sigma t ((k3 - k2 * exp (- (xi t ^ 2 / (2 * (sb ^ 2 + sigma t ^ 2))))) * sigma t).

Let zero := fun _ : R => 0.

Let Hv : forall y, y * zero y <= 0.
Proof. intros y. unfold zero. lra. Qed.

Let Hxi' : forall t, 0 <= t ->
  is_derive xi t (- k1 * E sb (xi t) (sigma t) * xi t + (1 - E sb (xi t) (sigma t)) * zero (xi t)).
Proof.
  intros t Ht. unfold zero. rewrite Rmult_0_r, Rplus_0_r. apply Hxi, Ht.
Qed.

Let Hsig' : forall t, 0 <= t ->
  is_derive sigma t ((k3 - k2 * E sb (xi t) (sigma t)) * sigma t).
Proof. exact Hsig. Qed.

(* obligation: T1.error-monotone *)
(* |xi| is nonincreasing along (1)-(3): for 0 <= s <= t, |xi(t)| <= |xi(s)|. *)
Lemma T1_error_monotone (s t : R) : 0 <= s -> s <= t -> Rabs (xi t) <= Rabs (xi s).
Proof. exact (ds_error_monotone k1 sb Hk1 Hsb zero Hv xi sigma Hxi' s t). Qed.

(* obligation: T1.sigma-bound *)
(* |sigma(t)| <= max(|sigma(0)|, sigma*(xi(0))),
   sigma*(x) = sqrt(max(0, x^2/(2 ln(k2/k3)) - sb^2)). *)
Lemma T1_sigma_bound (t : R) :
  0 <= t ->
  Rabs (sigma t) <= Rmax (Rabs (sigma 0))
                         (sqrt (Rmax 0 (xi 0 ^ 2 / (2 * ln (k2 / k3)) - sb ^ 2))).
Proof. exact (ds_sigma_bound k1 k2 k3 sb Hk1 Hk3 Hk32 Hsb zero Hv xi sigma Hxi' Hsig' t). Qed.

(* obligation: T1.stability *)
(* From |xi(0)| < sb sqrt(2 ln(k2/k3)) the ceiling is 0; and Lyapunov stability with the
   explicit delta = min(eps, sb sqrt(2 ln(k2/k3))), uniform over solutions:
   |xi(0)|, |sigma(0)| < delta implies |xi(t)|, |sigma(t)| < eps for all t >= 0. *)
Lemma T1_stability :
  (Rabs (xi 0) < sb * sqrt (2 * ln (k2 / k3)) ->
   sqrt (Rmax 0 (xi 0 ^ 2 / (2 * ln (k2 / k3)) - sb ^ 2)) = 0 /\
   forall t, 0 <= t -> Rabs (xi t) <= Rabs (xi 0) /\ Rabs (sigma t) <= Rabs (sigma 0)) /\
  (forall eps, 0 < eps ->
   Rabs (xi 0) < Rmin eps (sb * sqrt (2 * ln (k2 / k3))) ->
   Rabs (sigma 0) < Rmin eps (sb * sqrt (2 * ln (k2 / k3))) ->
   forall t, 0 <= t -> Rabs (xi t) < eps /\ Rabs (sigma t) < eps).
Proof.
  split.
  - intros Hx.
    assert (Hc : ceiling k2 k3 sb (xi 0) = 0) by (apply ceiling_zero_iff; auto; unfold theta; lra).
    split; [exact Hc|]. intros t Ht. split.
    + apply T1_error_monotone; lra.
    + assert (H := T1_sigma_bound t Ht). fold (theta k2 k3) in H.
      fold (ceiling k2 k3 sb (xi 0)) in H. rewrite Hc in H.
      rewrite Rmax_left in H by apply Rabs_pos. exact H.
  - intros eps Heps Hx Hs t Ht.
    exact (proj2 (ds_stability k1 k2 k3 sb Hk1 Hk3 Hk32 Hsb zero Hv xi sigma Hxi' Hsig'
                   eps Heps Hx Hs) t Ht).
Qed.

(* obligation: T1.gas *)
(* Attractivity, with T1 (d)'s constants:
   (i)  |xi(t)| <= |xi(0)| exp(-k1 c0 t), c0 = exp(-xi(0)^2/(2 sb^2));
   (ii) e_bar = (1 + k3/k2)/2 satisfies k3/k2 < e_bar < 1 and k3 - k2 e_bar = -(k2 - k3)/2;
   (iii) from some T on, E >= e_bar and |sigma(t)| <= |sigma(T)| exp(-(k2 - k3)(t - T)/2);
   (iv) both converge: for every eps > 0, eventually |xi| < eps and |sigma| < eps.
   With T1.stability this is GAS of the origin of (1)-(3). *)
Lemma T1_gas :
  (forall t, 0 <= t ->
     Rabs (xi t) <= Rabs (xi 0) * exp (- (k1 * exp (- (xi 0 ^ 2 / (2 * sb ^ 2)))) * t)) /\
  (k3 / k2 < (1 + k3 / k2) / 2 /\ (1 + k3 / k2) / 2 < 1 /\
   k3 - k2 * ((1 + k3 / k2) / 2) = - ((k2 - k3) / 2)) /\
  (exists T, 0 <= T /\ forall t, T <= t ->
     (1 + k3 / k2) / 2 <= exp (- (xi t ^ 2 / (2 * (sb ^ 2 + sigma t ^ 2)))) /\
     Rabs (sigma t) <= Rabs (sigma T) * exp (- ((k2 - k3) / 2) * (t - T))) /\
  (forall eps, 0 < eps -> exists T, 0 <= T /\ forall t, T <= t ->
     Rabs (xi t) < eps /\ Rabs (sigma t) < eps).
Proof.
  split; [exact (ds_error_decay k1 sb Hk1 Hsb zero Hv xi sigma Hxi')|].
  split; [exact (ds_e_bar k2 k3 Hk3 Hk32)|].
  split; [exact (ds_sigma_decay k1 k2 k3 sb Hk1 Hk3 Hk32 Hsb zero Hv xi sigma Hxi' Hsig')|].
  exact (ds_converges k1 k2 k3 sb Hk1 Hk3 Hk32 Hsb zero Hv xi sigma Hxi' Hsig').
Qed.

End Theorem1.

(* obligation: T1.necessity *)
(* With k3 >= k2 (> 0) the window never contracts, whatever xi does: |sigma| is
   nondecreasing and |sigma(t)| >= |sigma(0)| e^{(k3 - k2) t}; so no sigma(0) <> 0 is
   attracted to 0. *)
Lemma T1_necessity (k2 k3 sb : R) (xi sigma : R -> R) :
  0 < k2 -> k2 <= k3 -> 0 < sb ->
  (forall t, 0 <= t ->
     is_derive sigma t ((k3 - k2 * exp (- (xi t ^ 2 / (2 * (sb ^ 2 + sigma t ^ 2))))) * sigma t)) ->
  (forall s t, 0 <= s -> s <= t -> Rabs (sigma s) <= Rabs (sigma t)) /\
  (forall t, 0 <= t -> Rabs (sigma 0) * exp ((k3 - k2) * t) <= Rabs (sigma t)) /\
  (sigma 0 <> 0 -> ~ (forall eps, 0 < eps -> exists T, forall t, T <= t -> Rabs (sigma t) < eps)).
Proof.
  intros Hk2 Hk23 Hsb Hsig.
  destruct (window_necessity k2 k3 sb 0 xi sigma Hk2 Hk23 Hsb Hsig) as [Hmono Hexp].
  split; [exact Hmono|]. split.
  - intros t Ht. specialize (Hexp t Ht). replace (t - 0) with t in Hexp by ring. exact Hexp.
  - intros H0 Hconv.
    assert (Hp : 0 < Rabs (sigma 0)) by (apply Rabs_pos_lt, H0).
    destruct (Hconv (Rabs (sigma 0)) Hp) as [T HT].
    specialize (HT (Rmax 0 T) (Rmax_r 0 T)).
    specialize (Hmono 0 (Rmax 0 T) (Rle_refl 0) (Rmax_l 0 T)). lra.
Qed.

(* obligation: W.zero-equilibrium *)
(* sigma = 0 is an equilibrium of (2b): sigma(0) = 0 gives sigma(t) = 0 for all t >= 0,
   whatever xi does (the same holds for rho in (10b), with s as the error). *)
Lemma W_zero_equilibrium (k2 k3 sb : R) (xi sigma : R -> R) :
  0 < k2 -> 0 < sb ->
  (forall t, 0 <= t ->
     is_derive sigma t ((k3 - k2 * exp (- (xi t ^ 2 / (2 * (sb ^ 2 + sigma t ^ 2))))) * sigma t)) ->
  sigma 0 = 0 -> forall t, 0 <= t -> sigma t = 0.
Proof. intros Hk2 Hsb Hsig H0. exact (window_zero k2 k3 sb 0 xi sigma Hk2 Hsb Hsig H0). Qed.
