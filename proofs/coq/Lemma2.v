(* Lemma 2 (proofs/lemma-2.md): the downstream (12b) without input, s = 0, is GAS, with any
   global controller v_g1 satisfying the sector condition y v(y) <= 0. Per joint (the joints
   decouple when s = 0; the product of GAS systems is GAS):
     xi'    = - K1 E xi + (1 - E) v(xi)
     sigma' = (K3 - K2 E) sigma
   The argument is Theorem 1's, carried out with v in Theorem1.v (section Downstream). *)

From Coq Require Import Reals Psatz.
From Coquelicot Require Import Coquelicot.
From AVA Require Import Comparison Window Theorem1.
Open Scope R_scope.

(* obligation: L2.zero-gas *)
(* For K1 > 0, K2 > K3 > 0, sb > 0 and a sector-abiding v: |xi| is nonincreasing;
   |sigma(t)| <= max(|sigma(0)|, sigma*(xi(0))); stability with the explicit
   delta = min(eps, sb sqrt(2 ln(K2/K3))); and both converge to 0. *)
Lemma L2_zero_gas (K1 K2 K3 sb : R) (v : R -> R) (xi sigma : R -> R) :
  0 < K1 -> 0 < K3 -> K3 < K2 -> 0 < sb ->
  (forall y, y * v y <= 0) ->
  (forall t, 0 <= t -> is_derive xi t
     (- K1 * E sb (xi t) (sigma t) * xi t + (1 - E sb (xi t) (sigma t)) * v (xi t))) ->
  (forall t, 0 <= t -> is_derive sigma t ((K3 - K2 * E sb (xi t) (sigma t)) * sigma t)) ->
  (forall s t, 0 <= s -> s <= t -> Rabs (xi t) <= Rabs (xi s)) /\
  (forall t, 0 <= t -> Rabs (sigma t) <= Rmax (Rabs (sigma 0)) (ceiling K2 K3 sb (xi 0))) /\
  (forall eps, 0 < eps ->
     Rabs (xi 0) < Rmin eps (sb * sqrt (2 * theta K2 K3)) ->
     Rabs (sigma 0) < Rmin eps (sb * sqrt (2 * theta K2 K3)) ->
     forall t, 0 <= t -> Rabs (xi t) < eps /\ Rabs (sigma t) < eps) /\
  (forall eps, 0 < eps -> exists T, 0 <= T /\ forall t, T <= t ->
     Rabs (xi t) < eps /\ Rabs (sigma t) < eps).
Proof.
  intros HK1 HK3 HK32 Hsb Hv Hxi Hsig.
  split; [exact (ds_error_monotone K1 sb HK1 Hsb v Hv xi sigma Hxi)|].
  split; [exact (ds_sigma_bound K1 K2 K3 sb HK1 HK3 HK32 Hsb v Hv xi sigma Hxi Hsig)|].
  split.
  - intros eps Heps Hx Hs.
    exact (proj2 (ds_stability K1 K2 K3 sb HK1 HK3 HK32 Hsb v Hv xi sigma Hxi Hsig
                   eps Heps Hx Hs)).
  - exact (ds_converges K1 K2 K3 sb HK1 HK3 HK32 Hsb v Hv xi sigma Hxi Hsig).
Qed.
