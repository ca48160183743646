(* Theorem 2 (proofs/theorem-2.md): what of the derivation of the closed loop is a statement
   about one joint's real functions. The matrix steps (C.closed-loop: subtracting (8) from
   (4); L4.decrease: U' = s^T v with M' = C + C^T) are not formalized here.

   The drift of (10c), per joint (every matrix in (10c)-(10d) is diagonal):
     w(x, sigma) = - E K1 x + (1 - E) v(x),   E = exp(-x^2/(2(sb^2 + sigma^2)))
   (cascade::blend), and the reference velocity v_r = v_d + w (errata E3). *)

From Coq Require Import Reals Psatz.
From Coquelicot Require Import Coquelicot.
From AVA Require Import Comparison Window.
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
