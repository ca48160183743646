(* Lemma 1, as replaced by the crate (proofs/lemma-1.md, errata E7): explicit bounds of the
   downstream subsystem of one joint driven by s,
     xi'    = - K1 E xi + (1 - E) v(xi) + s(t)     (10c)
     sigma' = (K3 - K2 E) sigma                    (10d)
   for any v with y v(y) <= 0 (T2.sector-g1) and any continuous input s.

   Hypotheses: K1 > 0, K2 > K3 > 0, sb > 0; (xi, sigma) differentiable at every t >= 0 with
   the derivatives above; s continuous on R. (The bounds only read s on [0, t]; a continuous
   s on [0, oo) extends continuously to R by s(max 0 t), so this is no restriction.) *)

From Coq Require Import Reals Psatz.
From Coquelicot Require Import Coquelicot.
From AVA Require Import Comparison Window.
Open Scope R_scope.

(* The running integral of |s| is differentiable with derivative |s|, and nondecreasing. *)
Section Integral.

Variable s : R -> R.
Hypothesis Hs : forall t, continuous s t.

Definition integral_abs (t : R) : R := RInt (fun u => Rabs (s u)) 0 t.

Lemma abs_s_continuous (t : R) : continuous (fun u => Rabs (s u)) t.
Proof. apply continuous_Rabs_comp, Hs. Qed.

Lemma integral_abs_derive (t : R) : is_derive integral_abs t (Rabs (s t)).
Proof.
  apply (is_derive_RInt (fun u => Rabs (s u)) integral_abs 0 t).
  - apply filter_forall. intros b. unfold integral_abs.
    apply (@RInt_correct R_CompleteNormedModule).
    apply (@ex_RInt_continuous R_CompleteNormedModule).
    intros z _. apply abs_s_continuous.
  - apply abs_s_continuous.
Qed.

Lemma integral_abs_0 : integral_abs 0 = 0.
Proof. unfold integral_abs. apply (@RInt_point R_CompleteNormedModule). Qed.

Lemma integral_abs_mono (u t : R) : u <= t -> integral_abs u <= integral_abs t.
Proof.
  intros Hut. apply (nondecreasing_on integral_abs (fun t => Rabs (s t)) u t Hut).
  - intros x _. apply integral_abs_derive.
  - intros x _. apply Rabs_pos.
Qed.

Lemma integral_abs_nonneg (t : R) : 0 <= t -> 0 <= integral_abs t.
Proof. intros Ht. rewrite <- integral_abs_0. apply integral_abs_mono, Ht. Qed.

End Integral.

Section Lemma1.

Variables K1 K2 K3 sb : R.
Hypothesis HK1 : 0 < K1.
Hypothesis HK3 : 0 < K3.
Hypothesis HK32 : K3 < K2.
Hypothesis Hsb : 0 < sb.
Variable v : R -> R.
Hypothesis Hv : forall y, y * v y <= 0.
Variable s : R -> R.
Hypothesis Hs : forall t, continuous s t.
Variables xi sigma : R -> R.
Hypothesis Hxi : forall t, 0 <= t ->
  is_derive xi t (- K1 * E sb (xi t) (sigma t) * xi t
                  + (1 - E sb (xi t) (sigma t)) * v (xi t) + s t).
Hypothesis Hsig : forall t, 0 <= t ->
  is_derive sigma t ((K3 - K2 * E sb (xi t) (sigma t)) * sigma t).

(* obligation: L1.error-bound *)
(* |xi_tilde(t)| <= |xi_tilde(0)| + int_0^t |s|, for every t >= 0. *)
Lemma L1_error_bound (t : R) :
  0 <= t -> Rabs (xi t) <= Rabs (xi 0) + RInt (fun u => Rabs (s u)) 0 t.
Proof.
  intros Ht.
  set (R0 := fun u => Rabs (xi 0) + integral_abs s u).
  set (f := fun u => Rabs (xi u) - R0 u).
  assert (HR : forall u, is_derive R0 u (Rabs (s u))).
  { intros u. unfold R0. assert (Hi := integral_abs_derive s Hs u).
    auto_derive.
    - eexists; exact Hi.
    - derive_subst Hi. ring. }
  assert (Hf : f t <= 0).
  { apply (barrier f 0 t 0 Ht).
    - intros u Hu. unfold f.
      apply (continuous_minus (fun u => Rabs (xi u)) R0).
      + apply continuous_Rabs_comp. apply (is_derive_continuous xi u _ (Hxi u (proj1 Hu))).
      + apply (is_derive_continuous R0 u _ (HR u)).
    - unfold f, R0. rewrite integral_abs_0. lra.
    - intros u Hu Hpos.
      assert (Hu0 : 0 <= u) by lra.
      assert (HR0 : 0 <= R0 u) by (unfold R0; assert (0 <= integral_abs s u) by
                                   (apply integral_abs_nonneg; auto); assert (0 <= Rabs (xi 0))
                                   by apply Rabs_pos; lra).
      assert (Hne : xi u <> 0).
      { intros H0. unfold f in Hpos. rewrite H0, Rabs_R0 in Hpos. lra. }
      set (e := E sb (xi u) (sigma u)).
      set (d := - K1 * e * xi u + (1 - e) * v (xi u) + s u).
      assert (Hd : is_derive f u (sign (xi u) * d - Rabs (s u))).
      { unfold f.
        apply (is_derive_ext (fun u => minus (Rabs (xi u)) (R0 u))); [reflexivity|].
        apply (@is_derive_minus R_AbsRing R_NormedModule).
        - apply abs_derive; [apply Hxi, Hu0 | exact Hne].
        - apply HR. }
      split; [eexists; exact Hd|]. derive_subst Hd.
      (* sign(xi) d = - K1 e |xi| + (1 - e) sign(xi) v(xi) + sign(xi) s <= |s|. *)
      assert (He0 : 0 < e) by apply E_pos.
      assert (He1 : e <= 1) by (apply E_le_1, Hsb).
      assert (H1 := sign_mul_self (xi u)).
      assert (H2 := sign_mul_le (xi u) (v (xi u)) Hne (Hv (xi u))).
      assert (H3 := sign_mul_abs (xi u) (s u)).
      assert (H4 : 0 <= Rabs (xi u)) by apply Rabs_pos.
      replace (sign (xi u) * d)
        with (- K1 * e * (sign (xi u) * xi u) + (1 - e) * (sign (xi u) * v (xi u))
              + sign (xi u) * s u) by (unfold d; ring).
      rewrite H1.
      assert (0 <= K1 * e * Rabs (xi u)) by (apply Rmult_le_pos; [nra | exact H4]).
      assert ((1 - e) * (sign (xi u) * v (xi u)) <= 0) by nra.
      lra. }
  unfold f, R0, integral_abs in Hf. lra.
Qed.

(* obligation: L1.sigma-ceiling *)
(* |sigma(t)| <= max(|sigma(0)|, sigma*(|xi_tilde(0)| + int_0^t |s|)),
   sigma*(x) = sqrt(max(0, x^2/(2 ln(K2/K3)) - sb^2)). *)
Lemma L1_sigma_ceiling (t : R) :
  0 <= t ->
  Rabs (sigma t) <= Rmax (Rabs (sigma 0))
    (sqrt (Rmax 0 ((Rabs (xi 0) + RInt (fun u => Rabs (s u)) 0 t) ^ 2 / (2 * ln (K2 / K3))
                   - sb ^ 2))).
Proof.
  intros Ht.
  apply (window_ceiling_bound K2 K3 sb 0 HK3 HK32 Hsb xi sigma Hsig t
           (Rabs (xi 0) + RInt (fun u => Rabs (s u)) 0 t) Ht).
  intros u Hu.
  apply Rle_trans with (Rabs (xi 0) + RInt (fun u => Rabs (s u)) 0 u).
  - apply L1_error_bound, Hu.
  - assert (H := integral_abs_mono s Hs u t (proj2 Hu)). unfold integral_abs in H. lra.
Qed.

End Lemma1.
