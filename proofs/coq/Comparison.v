(* Comparison tools for scalar differential inequalities, used by every trajectory lemma.

   Nothing here is specific to AVA: monotonicity from the sign of a derivative (via the mean
   value theorem), a "barrier" lemma (a continuous function that can only decrease while it
   is above B never rises above B), and Grönwall's inequality in both directions.
   Derivatives are Coquelicot's [is_derive]; continuity is Coquelicot's [continuous]. *)

From Coq Require Import Reals Psatz.
From Coquelicot Require Import Coquelicot.
Open Scope R_scope.

(* After [auto_derive] on an expression in an unknown function f, replace the [Derive f x]
   it leaves by the value l of a hypothesis H : is_derive f x l. *)
Ltac derive_subst H :=
  match type of H with
  | is_derive _ ?x ?l =>
    match goal with
    | |- context [Derive ?g ?y] =>
      unify y x;
      replace (Derive g y) with l by (symmetry; apply is_derive_unique; exact H)
    end
  end.

(* The epsilon-delta form of Coquelicot's continuity at a point. *)
Lemma continuous_eps (f : R -> R) (x : R) :
  continuous f x ->
  forall eps, 0 < eps ->
  exists d, 0 < d /\ forall y, Rabs (y - x) < d -> Rabs (f y - f x) < eps.
Proof.
  intros Hc eps Heps.
  apply continuity_pt_filterlim in Hc.
  destruct (Hc eps Heps) as [d [Hd H]].
  exists d. split; [exact Hd|].
  intros y Hy.
  destruct (Req_dec y x) as [->|Hne].
  - unfold Rminus. rewrite Rplus_opp_r, Rabs_R0. exact Heps.
  - apply (H y). split; [split; [exact I| congruence] | exact Hy].
Qed.

Lemma is_derive_continuous (f : R -> R) (x l : R) :
  is_derive f x l -> continuous f x.
Proof.
  intros H. apply (@ex_derive_continuous R_AbsRing R_NormedModule f x). exists l. exact H.
Qed.

(* f' <= 0 on [a, b] implies f b <= f a. *)
Lemma nonincreasing_on (f df : R -> R) (a b : R) :
  a <= b ->
  (forall t, a <= t <= b -> is_derive f t (df t)) ->
  (forall t, a <= t <= b -> df t <= 0) ->
  f b <= f a.
Proof.
  intros Hab Hd Hneg.
  destruct (MVT_gen f a b df) as [c [Hc Heq]].
  - intros x Hx. rewrite Rmin_left, Rmax_right in Hx by lra. apply Hd. lra.
  - intros x Hx. rewrite Rmin_left, Rmax_right in Hx by lra.
    apply continuity_pt_filterlim. apply (is_derive_continuous f x (df x)). apply Hd. lra.
  - rewrite Rmin_left, Rmax_right in Hc by lra.
    specialize (Hneg c Hc). nra.
Qed.

(* f' >= 0 on [a, b] implies f a <= f b. *)
Lemma nondecreasing_on (f df : R -> R) (a b : R) :
  a <= b ->
  (forall t, a <= t <= b -> is_derive f t (df t)) ->
  (forall t, a <= t <= b -> 0 <= df t) ->
  f a <= f b.
Proof.
  intros Hab Hd Hpos.
  assert (H := nonincreasing_on (fun t => - f t) (fun t => - df t) a b Hab).
  cbv beta in H.
  assert (- f b <= - f a); [|lra].
  apply H.
  - intros t Ht. apply (is_derive_opp f t (df t)). apply Hd, Ht.
  - intros t Ht. specialize (Hpos t Ht). lra.
Qed.

(* The barrier lemma. If f is continuous on [a, b], starts at or below B, and wherever it is
   above B (after a) it has a derivative <= 0, then it ends at or below B. This is the
   "last time it was below B" argument of theorem-1.md (b), with the last time taken as a
   least upper bound; no classical axiom beyond the reals' own is used. *)
Lemma barrier (f : R -> R) (a b B : R) :
  a <= b ->
  (forall t, a <= t <= b -> continuous f t) ->
  f a <= B ->
  (forall t, a < t <= b -> B < f t -> ex_derive f t /\ Derive f t <= 0) ->
  f b <= B.
Proof.
  intros Hab Hc Ha Hd.
  destruct (Rle_lt_dec (f b) B) as [Hb|Hb]; [exact Hb|exfalso].
  set (S := fun t => a <= t <= b /\ f t <= B).
  assert (Hbound : bound S) by (exists b; intros t [[_ Ht] _]; exact Ht).
  assert (Hne : exists t, S t) by (exists a; split; [lra | exact Ha]).
  destruct (completeness S Hbound Hne) as [t0 [Hub Hlub]].
  assert (Ht0a : a <= t0) by (apply Hub; split; [lra | exact Ha]).
  assert (Ht0b : t0 <= b) by (apply Hlub; intros t [[_ Ht] _]; exact Ht).
  (* f t0 <= B: otherwise f > B near t0, and t0 - d/2 would be a smaller upper bound. *)
  assert (Hft0 : f t0 <= B).
  { destruct (Rle_lt_dec (f t0) B) as [H|H]; [exact H|exfalso].
    destruct (continuous_eps f t0 (Hc t0 (conj Ht0a Ht0b)) (f t0 - B)) as [d [Hd0 Hdd]];
      [lra|].
    assert (Hup : is_upper_bound S (t0 - d / 2)).
    { intros s [Hs Hfs].
      destruct (Rle_lt_dec s (t0 - d / 2)) as [Hle|Hlt]; [exact Hle|exfalso].
      assert (s <= t0) by (apply Hub; split; assumption).
      assert (Hsd : Rabs (s - t0) < d) by (apply Rabs_def1; lra).
      specialize (Hdd s Hsd). apply Rabs_def2 in Hdd. lra. }
    specialize (Hlub _ Hup). lra. }
  assert (Hlt : t0 < b).
  { destruct (Rle_lt_or_eq_dec t0 b Ht0b) as [H|H]; [exact H|subst; lra]. }
  (* After t0, f stays above B. *)
  assert (Habove : forall t, t0 < t <= b -> B < f t).
  { intros t Ht. destruct (Rle_lt_dec (f t) B) as [H|H]; [|exact H].
    assert (t <= t0) by (apply Hub; split; [lra | exact H]). lra. }
  (* Hence f b <= f x for every x in (t0, b]. *)
  assert (Hdec : forall x, t0 < x <= b -> f b <= f x).
  { intros x Hx.
    apply (nonincreasing_on f (Derive f) x b); [lra | |].
    - intros t Ht. apply Derive_correct. apply (Hd t); [lra | apply Habove; lra].
    - intros t Ht. apply (Hd t); [lra | apply Habove; lra]. }
  (* Letting x -> t0 from the right: f b <= f t0 <= B, a contradiction. *)
  destruct (continuous_eps f t0 (Hc t0 (conj Ht0a Ht0b)) (f b - f t0)) as [d [Hd0 Hdd]];
    [lra|].
  set (x := t0 + Rmin (d / 2) (b - t0)).
  assert (Hx1 : 0 < Rmin (d / 2) (b - t0)) by (apply Rmin_pos; lra).
  assert (Hx2 : Rmin (d / 2) (b - t0) <= d / 2) by apply Rmin_l.
  assert (Hx3 : Rmin (d / 2) (b - t0) <= b - t0) by apply Rmin_r.
  assert (Hxr : t0 < x <= b) by (unfold x; lra).
  assert (Hxd : Rabs (x - t0) < d) by (apply Rabs_def1; unfold x; lra).
  specialize (Hdd x Hxd). apply Rabs_def2 in Hdd.
  specialize (Hdec x Hxr). lra.
Qed.

(* Grönwall: f' <= a f on [t0, oo) implies f t <= f t0 e^{a (t - t0)}. *)
Lemma gronwall (f df : R -> R) (a t0 : R) :
  (forall t, t0 <= t -> is_derive f t (df t)) ->
  (forall t, t0 <= t -> df t <= a * f t) ->
  forall t, t0 <= t -> f t <= f t0 * exp (a * (t - t0)).
Proof.
  intros Hd Hle t Ht.
  set (g := fun u => f u * exp (- a * (u - t0))).
  assert (Hg : g t <= g t0).
  { apply (nonincreasing_on g (fun u => (df u - a * f u) * exp (- a * (u - t0))) t0 t Ht).
    - intros u Hu. unfold g.
      assert (Hf : is_derive f u (df u)) by (apply Hd; lra).
      auto_derive.
      + exists (df u); exact Hf.
      + derive_subst Hf. unfold Rminus. ring.
    - intros u Hu. specialize (Hle u (proj1 Hu)).
      assert (0 < exp (- a * (u - t0))) by apply exp_pos. nra. }
  unfold g in Hg.
  replace (t0 - t0) with 0 in Hg by ring.
  rewrite Rmult_0_r, exp_0, Rmult_1_r in Hg.
  assert (He : exp (- a * (t - t0)) * exp (a * (t - t0)) = 1).
  { rewrite <- exp_plus. replace (- a * (t - t0) + a * (t - t0)) with 0 by ring. apply exp_0. }
  assert (0 < exp (a * (t - t0))) by apply exp_pos.
  replace (f t) with (f t * exp (- a * (t - t0)) * exp (a * (t - t0))).
  - apply Rmult_le_compat_r; lra.
  - rewrite Rmult_assoc, He. ring.
Qed.

(* The reverse Grönwall: f' >= a f on [t0, oo) implies f t >= f t0 e^{a (t - t0)}. *)
Lemma gronwall_lower (f df : R -> R) (a t0 : R) :
  (forall t, t0 <= t -> is_derive f t (df t)) ->
  (forall t, t0 <= t -> a * f t <= df t) ->
  forall t, t0 <= t -> f t0 * exp (a * (t - t0)) <= f t.
Proof.
  intros Hd Hle t Ht.
  assert (H := gronwall (fun u => - f u) (fun u => - df u) a t0).
  cbv beta in H.
  assert (- f t <= - f t0 * exp (a * (t - t0))); [|lra].
  apply H; [| |exact Ht].
  - intros u Hu. apply (is_derive_opp f u (df u)). apply Hd, Hu.
  - intros u Hu. specialize (Hle u Hu). lra.
Qed.

(* Monotonicity of exp, both ways. *)
Lemma exp_mono (x y : R) : x <= y -> exp x <= exp y.
Proof.
  intros H. destruct (Rle_lt_or_eq_dec x y H) as [Hl|Heq].
  - left. apply exp_increasing, Hl.
  - right. rewrite Heq. reflexivity.
Qed.

Lemma exp_mono_inv (x y : R) : exp x <= exp y -> x <= y.
Proof.
  intros H. destruct (Rle_lt_dec x y) as [Hl|Hl]; [exact Hl|].
  apply exp_increasing in Hl. lra.
Qed.

(* C e^{-k (t - t0)} eventually falls below any delta > 0 (k > 0, C >= 0). *)
Lemma exp_eventually_below (C k t0 delta : R) :
  0 <= C -> 0 < k -> 0 < delta ->
  exists T, t0 <= T /\ forall t, T <= t -> C * exp (- k * (t - t0)) <= delta.
Proof.
  intros HC Hk Hdelta.
  destruct (Req_dec C 0) as [->|HC0].
  - exists t0. split; [lra|]. intros t _. rewrite Rmult_0_l. lra.
  - assert (HCp : 0 < C) by lra.
    set (m := Rmax 0 (ln (C / delta) / k)).
    assert (Hm0 : 0 <= m) by apply Rmax_l.
    assert (Hm1 : ln (C / delta) / k <= m) by apply Rmax_r.
    exists (t0 + m). split; [lra|].
    intros t Ht.
    assert (Hm' : ln (C / delta) <= k * (t - t0)).
    { assert (Hkm : ln (C / delta) / k <= t - t0) by lra.
      apply (Rmult_le_compat_l k) in Hkm; [|lra].
      replace (k * (ln (C / delta) / k)) with (ln (C / delta)) in Hkm by (field; lra).
      exact Hkm. }
    assert (He : exp (- k * (t - t0)) <= exp (- ln (C / delta))) by (apply exp_mono; lra).
    rewrite exp_Ropp, exp_ln in He by (apply Rdiv_lt_0_compat; lra).
    replace (/ (C / delta)) with (delta / C) in He by (field; lra).
    apply (Rmult_le_compat_l C) in He; [|lra].
    replace (C * (delta / C)) with delta in He by (field; lra).
    exact He.
Qed.

(* Small facts about squares, absolute values and square roots used throughout. *)
Lemma abs_sq (x : R) : Rabs x ^ 2 = x ^ 2.
Proof. apply pow2_abs. Qed.

Lemma abs_le_of_sq (x m : R) : 0 <= m -> x ^ 2 <= m ^ 2 -> Rabs x <= m.
Proof.
  intros Hm H. rewrite <- abs_sq in H.
  assert (0 <= Rabs x) by apply Rabs_pos. nra.
Qed.

Lemma sq_le_of_abs (x m : R) : Rabs x <= m -> x ^ 2 <= m ^ 2.
Proof.
  intros H. rewrite <- abs_sq. assert (0 <= Rabs x) by apply Rabs_pos. nra.
Qed.

Lemma abs_lt_sqrt_iff (w M : R) : 0 <= M -> (Rabs w < sqrt M <-> w ^ 2 < M).
Proof.
  intros HM.
  assert (Hs : sqrt M * sqrt M = M) by (apply sqrt_sqrt, HM).
  assert (Hs0 : 0 <= sqrt M) by apply sqrt_pos.
  assert (Ha : 0 <= Rabs w) by apply Rabs_pos.
  rewrite <- abs_sq. split; intros H; nra.
Qed.

Lemma sqrt_le_of_sq (a M : R) : 0 <= a -> M <= a ^ 2 -> sqrt M <= a.
Proof.
  intros Ha HM.
  destruct (Rle_lt_dec M 0) as [H0|H0].
  - rewrite (sqrt_neg_0 M H0). exact Ha.
  - rewrite <- (sqrt_pow2 a Ha). apply sqrt_le_1_alt. exact HM.
Qed.

Lemma sq_derive (f : R -> R) (t l : R) :
  is_derive f t l -> is_derive (fun u => f u ^ 2) t (2 * f t * l).
Proof.
  intros H. auto_derive.
  - exists l. exact H.
  - derive_subst H. ring.
Qed.

Lemma abs_derive (f : R -> R) (t l : R) :
  is_derive f t l -> f t <> 0 -> is_derive (fun u => Rabs (f u)) t (sign (f t) * l).
Proof. intros H Hne. apply (is_derive_Rabs f t l H Hne). Qed.

(* sign x * x = |x| and, for x <> 0, x * y <= 0 gives sign x * y <= 0. *)
Lemma sign_mul_self (x : R) : sign x * x = Rabs x.
Proof.
  destruct (Rtotal_order x 0) as [H|[H|H]].
  - rewrite sign_eq_m1, Rabs_left by exact H. ring.
  - subst. rewrite sign_0, Rabs_R0. ring.
  - rewrite sign_eq_1, Rabs_right by lra. ring.
Qed.

Lemma sign_mul_le (x y : R) : x <> 0 -> x * y <= 0 -> sign x * y <= 0.
Proof.
  intros Hx H. destruct (Rtotal_order x 0) as [Hl|[He|Hg]].
  - rewrite sign_eq_m1 by exact Hl. nra.
  - contradiction.
  - rewrite sign_eq_1 by exact Hg. nra.
Qed.

Lemma sign_mul_abs (x y : R) : sign x * y <= Rabs y.
Proof.
  destruct (Rtotal_order x 0) as [H|[H|H]].
  - rewrite sign_eq_m1 by exact H. rewrite <- Rabs_Ropp. replace (-1 * y) with (- y) by ring.
    apply Rle_abs.
  - subst. rewrite sign_0. rewrite Rmult_0_l. apply Rabs_pos.
  - rewrite sign_eq_1 by exact H. rewrite Rmult_1_l. apply Rle_abs.
Qed.

(* sign x * y <= - beta * |x| from the sector floor x y <= - beta x^2. *)
Lemma sign_mul_floor (x y beta : R) :
  x <> 0 -> x * y <= - beta * x ^ 2 -> sign x * y <= - beta * Rabs x.
Proof.
  intros Hx H. destruct (Rtotal_order x 0) as [Hl|[He|Hg]].
  - rewrite sign_eq_m1, Rabs_left by exact Hl. nra.
  - contradiction.
  - rewrite sign_eq_1, Rabs_right by lra. nra.
Qed.

(* y^2 <= y0^2 e^{2a} gives |y| <= |y0| e^a. *)
Lemma abs_exp_of_sq (y y0 a : R) : y ^ 2 <= y0 ^ 2 * exp (2 * a) -> Rabs y <= Rabs y0 * exp a.
Proof.
  intros H. apply abs_le_of_sq.
  - apply Rmult_le_pos; [apply Rabs_pos | apply Rlt_le, exp_pos].
  - replace ((Rabs y0 * exp a) ^ 2) with (y0 ^ 2 * exp (2 * a)); [exact H|].
    rewrite <- (abs_sq y0). replace (2 * a) with (a + a) by ring. rewrite exp_plus. ring.
Qed.

(* Sums over the joints i = 0 .. n-1. *)
Fixpoint sumj (f : nat -> R) (n : nat) : R :=
  match n with
  | O => 0
  | S k => sumj f k + f k
  end.

Lemma sumj_le (f g : nat -> R) (n : nat) :
  (forall i, (i < n)%nat -> f i <= g i) -> sumj f n <= sumj g n.
Proof.
  induction n as [|k IH]; intros H; simpl; [lra|].
  assert (f k <= g k) by (apply H; lia).
  assert (sumj f k <= sumj g k) by (apply IH; intros i Hi; apply H; lia). lra.
Qed.

Lemma sumj_scal (c : R) (f : nat -> R) (n : nat) :
  sumj (fun i => c * f i) n = c * sumj f n.
Proof. induction n as [|k IH]; simpl; [ring|]. rewrite IH. ring. Qed.

Lemma sumj_nonneg (f : nat -> R) (n : nat) :
  (forall i, (i < n)%nat -> 0 <= f i) -> 0 <= sumj f n.
Proof.
  intros H. replace 0 with (sumj (fun _ => 0) n).
  - apply sumj_le, H.
  - induction n as [|k IH]; simpl; [reflexivity|]. rewrite IH; [ring|]. intros i Hi. apply H. lia.
Qed.

Lemma term_le_sumj (f : nat -> R) (n i : nat) :
  (forall j, (j < n)%nat -> 0 <= f j) -> (i < n)%nat -> f i <= sumj f n.
Proof.
  induction n as [|k IH]; intros H Hi; [lia|]. simpl.
  assert (Hk : 0 <= sumj f k) by (apply sumj_nonneg; intros j Hj; apply H; lia).
  destruct (Nat.eq_dec i k) as [->|Hne].
  - lra.
  - assert (f i <= sumj f k) by (apply IH; [intros j Hj; apply H; lia | lia]).
    assert (0 <= f k) by (apply H; lia). lra.
Qed.

Lemma sumj_continuous (f : nat -> R -> R) (n : nat) (t : R) :
  (forall i, (i < n)%nat -> continuous (f i) t) -> continuous (fun u => sumj (fun i => f i u) n) t.
Proof.
  induction n as [|k IH]; intros H; simpl.
  - apply continuous_const.
  - apply (continuous_plus (fun u => sumj (fun i => f i u) k) (f k)).
    + apply IH. intros i Hi. apply H. lia.
    + apply H. lia.
Qed.

Lemma sumj_zero (n : nat) : sumj (fun _ => 0) n = 0.
Proof. induction n as [|k IH]; simpl; [reflexivity|]. rewrite IH. ring. Qed.
