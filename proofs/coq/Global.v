(* The built-in global controllers (src/global.rs), over the reals:
     TanhSaturation  v(x) = - b tanh(k x / b),  b > 0 the bound, k > 0 the slope at 0
                     (errata E2: without the printed stray factor tau);
                     slope v'(x) = - k (1 - tanh^2(k x / b))  (value_and_slope);
     LinearGain      v(x) = - k x,              slope - k.
   tanh is Coq's (Rtrigo_def: sinh/cosh). The code evaluates tanh by stable_tanh: for
   |x| >= 0.625 the formula (1 - e^{-2|x|})/(1 + e^{-2|x|}) odd-extended, which is exact over
   the reals (tanh_large_branch below); for |x| < 0.625 a minimax rational approximation,
   whose error is a floating-point matter (issue 12 section 3, Gappa), not proved here. *)

From Coq Require Import Reals Psatz.
From Coquelicot Require Import Coquelicot.
From AVA Require Import Comparison.
Open Scope R_scope.

Definition tanh_sat (b k x : R) : R := - b * tanh (k * x / b).
Definition tanh_slope (b k x : R) : R := - k * (1 - tanh (k * x / b) ^ 2).
Definition linear_gain (k x : R) : R := - k * x.

(* tanh through u = e^{2x}. *)
Lemma tanh_exp (x : R) : tanh x = (exp (2 * x) - 1) / (exp (2 * x) + 1).
Proof.
  unfold tanh, sinh, cosh.
  assert (He : exp (2 * x) = exp x * exp x) by (rewrite <- exp_plus; f_equal; ring).
  assert (Hm : exp (- x) = / exp x) by apply exp_Ropp.
  assert (Hx : 0 < exp x) by apply exp_pos.
  rewrite He, Hm. field. split; [|lra].
  assert (0 < exp x * exp x) by nra. lra.
Qed.

Lemma tanh_abs_lt_1 (x : R) : Rabs (tanh x) < 1.
Proof.
  rewrite tanh_exp. assert (Hu : 0 < exp (2 * x)) by apply exp_pos.
  apply Rabs_def1.
  - apply (Rmult_lt_reg_r (exp (2 * x) + 1)); [lra|]. unfold Rdiv.
    rewrite Rmult_assoc, Rinv_l by lra. lra.
  - apply (Rmult_lt_reg_r (exp (2 * x) + 1)); [lra|]. unfold Rdiv.
    rewrite Rmult_assoc, Rinv_l by lra. lra.
Qed.

(* tanh has the sign of its argument: x tanh x >= 0. *)
Lemma tanh_sign (x : R) : 0 <= x * tanh x.
Proof.
  rewrite tanh_exp. assert (Hu : 0 < exp (2 * x)) by apply exp_pos.
  destruct (Rle_lt_dec 0 x) as [Hx|Hx].
  - assert (1 <= exp (2 * x)) by (rewrite <- exp_0; apply exp_mono; lra).
    apply Rmult_le_pos; [exact Hx|]. apply Rmult_le_pos; [lra|].
    apply Rlt_le, Rinv_0_lt_compat. lra.
  - assert (exp (2 * x) <= 1) by (rewrite <- exp_0; apply exp_mono; lra).
    replace (x * ((exp (2 * x) - 1) / (exp (2 * x) + 1)))
      with ((- x) * ((1 - exp (2 * x)) / (exp (2 * x) + 1))) by (field; lra).
    apply Rmult_le_pos; [lra|]. apply Rmult_le_pos; [lra|].
    apply Rlt_le, Rinv_0_lt_compat. lra.
Qed.

Lemma tanh_odd (x : R) : tanh (- x) = - tanh x.
Proof.
  rewrite !tanh_exp.
  assert (He : exp (2 * - x) = / exp (2 * x)) by (rewrite <- exp_Ropp; f_equal; ring).
  rewrite He. assert (Hu : 0 < exp (2 * x)) by apply exp_pos. field. lra.
Qed.

(* stable_tanh's large-argument branch is exact over the reals: for a >= 0,
   tanh a = (1 - e^{-2a})/(1 + e^{-2a}), and tanh(-a) = -tanh a extends it to a < 0. *)
Lemma tanh_large_branch (a : R) : tanh a = (1 - exp (-2 * a)) / (1 + exp (-2 * a)).
Proof.
  rewrite tanh_exp.
  assert (He : exp (-2 * a) = / exp (2 * a)) by (rewrite <- exp_Ropp; f_equal; ring).
  rewrite He. assert (Hu : 0 < exp (2 * a)) by apply exp_pos. field. lra.
Qed.

Lemma tanh_derive (x : R) : is_derive tanh x (1 - tanh x ^ 2).
Proof.
  apply (is_derive_ext (fun x => (exp (2 * x) - 1) / (exp (2 * x) + 1))).
  - intros t. symmetry. apply tanh_exp.
  - assert (Hu : 0 < exp (2 * x)) by apply exp_pos.
    auto_derive; [lra|]. rewrite tanh_exp. field. lra.
Qed.

Lemma tanh_0 : tanh 0 = 0.
Proof. rewrite tanh_exp. rewrite Rmult_0_r, exp_0. field. Qed.

(* 4 y u <= u^2 - 1 for y >= 0, u = e^{2y}: i.e. y <= sinh y cosh y = (e^{2y} - e^{-2y})/4.
   (psi(y) = (e^{2y} - e^{-2y})/4 - y has psi(0) = 0 and psi' = (e^{2y} + e^{-2y})/2 - 1 >= 0.) *)
Lemma sinh_cosh_ge (y : R) : 0 <= y -> 4 * y * exp (2 * y) <= exp (2 * y) ^ 2 - 1.
Proof.
  intros Hy.
  set (psi := fun y => (exp (2 * y) - exp (- (2 * y))) / 4 - y).
  assert (Hpsi : psi 0 <= psi y).
  { apply (nondecreasing_on psi (fun y => (exp (2 * y) + exp (- (2 * y))) / 2 - 1) 0 y Hy).
    - intros t _. unfold psi. auto_derive; [repeat split|]. field.
    - intros t _.
      assert (He1 : exp (2 * t) = exp t ^ 2)
        by (simpl; rewrite Rmult_1_r, <- exp_plus; f_equal; ring).
      assert (He2 : exp (- (2 * t)) = exp (- t) ^ 2)
        by (simpl; rewrite Rmult_1_r, <- exp_plus; f_equal; ring).
      assert (He3 : exp t * exp (- t) = 1)
        by (rewrite <- exp_plus; replace (t + - t) with 0 by ring; apply exp_0).
      assert (0 <= (exp t - exp (- t)) ^ 2) by apply pow2_ge_0.
      rewrite He1, He2. nra. }
  unfold psi in Hpsi. rewrite Rmult_0_r, Ropp_0, exp_0 in Hpsi.
  assert (Hu : 0 < exp (2 * y)) by apply exp_pos.
  rewrite exp_Ropp in Hpsi.
  apply (Rmult_le_compat_r (4 * exp (2 * y))) in Hpsi; [|lra].
  replace ((1 - 1) / 4 - 0) with 0 in Hpsi by field.
  replace (((exp (2 * y) - / exp (2 * y)) / 4 - y) * (4 * exp (2 * y)))
    with (exp (2 * y) ^ 2 - 1 - 4 * y * exp (2 * y)) in Hpsi by (field; lra).
  lra.
Qed.

(* y (1 - tanh^2 y) <= tanh y for y >= 0. *)
Lemma tanh_chord (y : R) : 0 <= y -> y * (1 - tanh y ^ 2) <= tanh y.
Proof.
  intros Hy. assert (Hk := sinh_cosh_ge y Hy). rewrite tanh_exp.
  set (u := exp (2 * y)) in *. assert (Hu : 0 < u) by apply exp_pos.
  replace (y * (1 - ((u - 1) / (u + 1)) ^ 2)) with (4 * y * u / (u + 1) ^ 2) by (field; lra).
  replace ((u - 1) / (u + 1)) with ((u ^ 2 - 1) / (u + 1) ^ 2) by (field; lra).
  unfold Rdiv. apply Rmult_le_compat_r; [|exact Hk].
  apply Rlt_le, Rinv_0_lt_compat. nra.
Qed.

(* The sector floor of tanh: tanh(y)/y is nonincreasing on y > 0. *)
Lemma tanh_ratio_nonincreasing (y Y : R) : 0 < y -> y <= Y -> tanh Y / Y <= tanh y / y.
Proof.
  intros Hy HyY.
  apply (nonincreasing_on (fun y => tanh y / y)
           (fun y => ((1 - tanh y ^ 2) * y - tanh y) / y ^ 2) y Y HyY).
  - intros t Ht. assert (Hd := tanh_derive t).
    auto_derive.
    + split; [eexists; exact Hd|]. split; [lra | exact I].
    + derive_subst Hd. field. lra.
  - intros t Ht. assert (Hc := tanh_chord t ltac:(lra)).
    assert (0 < / t ^ 2) by (apply Rinv_0_lt_compat; apply pow_lt; lra).
    assert (((1 - tanh t ^ 2) * t - tanh t) <= 0) by lra. nra.
Qed.

Section Saturation.

Variables b k : R.
Hypothesis Hb : 0 < b.
Hypothesis Hk : 0 < k.

(* |v(x)| < b: the bound is b itself, with no stray factor. *)
Lemma tanh_sat_bound (x : R) : Rabs (tanh_sat b k x) < b.
Proof.
  unfold tanh_sat. rewrite Rabs_mult, Rabs_Ropp, Rabs_pos_eq by lra.
  assert (H := tanh_abs_lt_1 (k * x / b)). nra.
Qed.

(* ... and b is the least such bound: |v(x)| exceeds b (1 - eps) for some x, any eps in (0,1). *)
Lemma tanh_sat_bound_sharp (eps : R) :
  0 < eps < 1 -> exists x, b * (1 - eps) < Rabs (tanh_sat b k x).
Proof.
  intros He.
  (* tanh y > 1 - eps once e^{2y} > 2/eps - 1. *)
  set (y := Rmax 0 (ln (2 / eps) / 2)).
  exists (y * b / k).
  unfold tanh_sat. replace (k * (y * b / k) / b) with y by (field; lra).
  assert (Hy0 : 0 <= y) by apply Rmax_l.
  assert (Hy1 : ln (2 / eps) / 2 <= y) by apply Rmax_r.
  assert (Hu : 2 / eps <= exp (2 * y)).
  { rewrite <- (exp_ln (2 / eps)) by (apply Rdiv_lt_0_compat; lra). apply exp_mono. lra. }
  assert (Ht : 1 - eps < tanh y).
  { rewrite tanh_exp. set (u := exp (2 * y)) in *. assert (0 < u) by apply exp_pos.
    apply (Rmult_lt_reg_r (u + 1)); [lra|]. unfold Rdiv. rewrite Rmult_assoc, Rinv_l by lra.
    rewrite Rmult_1_r.
    assert (Hue : 2 <= u * eps).
    { apply (Rmult_le_compat_r eps) in Hu; [|lra].
      replace (2 / eps * eps) with 2 in Hu by (field; lra). lra. }
    nra. }
  assert (Ht0 : 0 <= tanh y) by lra.
  rewrite Rabs_mult, Rabs_Ropp, !Rabs_pos_eq by lra. nra.
Qed.

(* The sector condition: x v(x) <= 0. *)
Lemma tanh_sat_sector (x : R) : x * tanh_sat b k x <= 0.
Proof.
  unfold tanh_sat. assert (H := tanh_sign (k * x / b)).
  replace (x * (- b * tanh (k * x / b))) with (- (b * b / k) * ((k * x / b) * tanh (k * x / b)))
    by (field; lra).
  assert (0 < b * b / k) by (apply Rdiv_lt_0_compat; nra). nra.
Qed.

(* The slope the code reports is the derivative: v'(x) = -k (1 - tanh^2(k x / b)). *)
Lemma tanh_sat_derive (x : R) : is_derive (tanh_sat b k) x (tanh_slope b k x).
Proof.
  unfold tanh_sat, tanh_slope.
  assert (Hd := tanh_derive (k * x / b)).
  auto_derive.
  - repeat split; try exact I; try lra. eexists; exact Hd.
  - derive_subst Hd. field. lra.
Qed.

Lemma tanh_sat_slope_0 : tanh_slope b k 0 = - k.
Proof. unfold tanh_slope. rewrite Rmult_0_r. unfold Rdiv. rewrite Rmult_0_l, tanh_0. ring. Qed.

(* The sector floor on the ball |x| <= r (r > 0): |v(x)| >= beta(r) |x| with
   beta(r) = b tanh(k r / b) / r = k (tanh(X)/X), X = k r / b (the code's form); as a sector
   bound, x v(x) <= - beta(r) x^2. *)
Lemma tanh_sat_floor (r x : R) :
  0 < r -> Rabs x <= r ->
  b * tanh (k * r / b) / r = k * (tanh (k * r / b) / (k * r / b)) /\
  b * tanh (k * r / b) / r * Rabs x <= Rabs (tanh_sat b k x) /\
  x * tanh_sat b k x <= - (b * tanh (k * r / b) / r) * x ^ 2.
Proof.
  intros Hr Hx.
  assert (Hform : b * tanh (k * r / b) / r = k * (tanh (k * r / b) / (k * r / b)))
    by (field; repeat split; lra).
  split; [exact Hform|].
  set (beta := b * tanh (k * r / b) / r).
  (* For x = 0 both sides vanish; otherwise use the monotone ratio at y = k|x|/b <= k r/b. *)
  assert (Hmain : beta * Rabs x <= Rabs (tanh_sat b k x)).
  { destruct (Req_dec x 0) as [->|Hx0].
    - rewrite Rabs_R0, Rmult_0_r. apply Rabs_pos.
    - assert (Hax : 0 < Rabs x) by (apply Rabs_pos_lt, Hx0).
      set (y := k * Rabs x / b).
      assert (Hy : 0 < y) by (unfold y; apply Rdiv_lt_0_compat; nra).
      assert (HyY : y <= k * r / b).
      { unfold y, Rdiv. apply Rmult_le_compat_r; [apply Rlt_le, Rinv_0_lt_compat, Hb|].
        apply Rmult_le_compat_l; lra. }
      assert (Hrat := tanh_ratio_nonincreasing y (k * r / b) Hy HyY).
      (* |v(x)| = b tanh(k|x|/b) = b y (tanh y / y) and beta |x| = b y (tanh Y / Y). *)
      assert (Hv : Rabs (tanh_sat b k x) = b * tanh y).
      { unfold tanh_sat, y. rewrite Rabs_mult, Rabs_Ropp, (Rabs_pos_eq b) by lra.
        f_equal. unfold Rabs at 2. destruct (Rcase_abs x) as [Hn|Hp].
        - rewrite <- (Ropp_involutive (k * x / b)), tanh_odd, Rabs_Ropp.
          replace (- (k * x / b)) with (k * - x / b) by (field; lra).
          rewrite Rabs_pos_eq; [reflexivity|].
          assert (H := tanh_sign (k * - x / b)).
          assert (0 < k * - x / b) by (apply Rdiv_lt_0_compat; nra). nra.
        - rewrite Rabs_pos_eq; [reflexivity|].
          assert (H := tanh_sign (k * x / b)).
          destruct (Req_dec x 0) as [He|He]; [contradiction|].
          assert (0 < k * x / b) by (apply Rdiv_lt_0_compat; [nra | lra]). nra. }
      rewrite Hv.
      replace (beta * Rabs x) with (b * y * (tanh (k * r / b) / (k * r / b)))
        by (unfold beta, y; field; repeat split; lra).
      replace (b * tanh y) with (b * y * (tanh y / y)) by (field; lra).
      apply Rmult_le_compat_l; [nra | exact Hrat]. }
  split; [exact Hmain|].
  (* x v(x) = - |x| |v(x)| by the sector condition. *)
  assert (Hsec := tanh_sat_sector x).
  assert (Hxv : x * tanh_sat b k x = - (Rabs x * Rabs (tanh_sat b k x))).
  { rewrite <- Rabs_mult. rewrite Rabs_left1 by exact Hsec. ring. }
  rewrite Hxv, <- (abs_sq x).
  assert (0 <= Rabs x) by apply Rabs_pos. nra.
Qed.

End Saturation.

(* The linear low gain: sector condition, slope, and sector floor k on every ball. *)
Lemma linear_gain_props (k : R) :
  0 < k ->
  (forall x, x * linear_gain k x <= 0) /\
  (forall x, is_derive (linear_gain k) x (- k)) /\
  (forall x, x * linear_gain k x <= - k * x ^ 2).
Proof.
  intros Hk. unfold linear_gain. split; [intros x; nra|]. split.
  - intros x. auto_derive; [exact I | ring].
  - intros x. lra.
Qed.
