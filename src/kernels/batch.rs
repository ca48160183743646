//! The kernels over joint arrays: slices of any length, and fixed lanes of 4.
//!
//! Each is the scalar kernel applied element by element: the scalar kernels are branch-free
//! (selects only) and inlined, so every lane gives exactly the bits of the scalar call
//! (`tests/kernels.rs` checks this). The `_slice` forms and `exp_in_place` take the slices in
//! whole chunks of four ([`super::chunks`], the last one overlapping where the length is not a
//! multiple of four), so that each chunk is straight-line vector code; `tanh_in_place` and
//! `tanh_sech2_in_place` are plain loops that the compiler vectorizes. Nothing allocates. The
//! tanh forms check once per chunk (the in-place ones once per call) whether every argument is
//! below the branch point (near the desired trajectory they all are) and then run the rational
//! branch alone: the same bits, about a third of the work.

use super::chunks::{WIDE, chunks, map_chunks, map_in_place};
use super::exp::exp;
use super::tanh::{BRANCH, tanh, tanh_sech2, tanh_sech2_small};

/// Whether every |x| is below tanh's branch point: then the batched tanh forms run the
/// rational branch alone (the same bits, at a fraction of the cost). This is the one branch of
/// the batched forms, taken once per chunk (or once for a slice shorter than a chunk),
/// outside the lane arithmetic; NaN is not small.
#[inline(always)]
fn all_small(x: &[f64]) -> bool {
    x.iter().fold(true, |all, v| all & (v.abs() < BRANCH))
}

/// [`tanh`] over one chunk, through the rational branch alone where the chunk allows it.
#[inline(always)]
pub(crate) fn tanh_chunk<const W: usize>(x: &[f64; W]) -> [f64; W] {
    let mut t = [0.0; W];
    if all_small(x) {
        for l in 0..W {
            t[l] = tanh_sech2_small(x[l]).0;
        }
    } else {
        for l in 0..W {
            t[l] = tanh(x[l]);
        }
    }
    t
}

/// [`tanh_sech2`] over one chunk, through the rational branch alone where the chunk allows it.
#[inline(always)]
pub(crate) fn tanh_sech2_chunk<const W: usize>(x: &[f64; W]) -> ([f64; W], [f64; W]) {
    let (mut t, mut s) = ([0.0; W], [0.0; W]);
    if all_small(x) {
        for l in 0..W {
            (t[l], s[l]) = tanh_sech2_small(x[l]);
        }
    } else {
        for l in 0..W {
            (t[l], s[l]) = tanh_sech2(x[l]);
        }
    }
    (t, s)
}

/// `out[i] = exp(x[i])` in chunks of W (element by element below W): [`exp_slice`], and the
/// control step's passes in the width of its form.
#[inline(always)]
pub(crate) fn exp_chunks<const W: usize>(x: &[f64], out: &mut [f64]) {
    map_chunks::<W>(x, out, exp);
}

/// `out[i] = exp(x[i])`; see [`exp`] for the certified accuracy.
///
/// # Panics
/// If `out` and `x` differ in length (as `copy_from_slice`).
pub fn exp_slice(x: &[f64], out: &mut [f64]) {
    exp_chunks::<WIDE>(x, out);
}

/// `out[i] = tanh(x[i])`; see [`tanh`] for the certified accuracy.
///
/// # Panics
/// If `out` and `x` differ in length.
pub fn tanh_slice(x: &[f64], out: &mut [f64]) {
    assert_eq!(x.len(), out.len(), "tanh_slice: lengths differ");
    let n = x.len();
    if n < WIDE {
        let small = all_small(x);
        for (o, &x) in out.iter_mut().zip(x) {
            *o = if small {
                tanh_sech2_small(x).0
            } else {
                tanh(x)
            };
        }
        return;
    }
    for c in chunks::<WIDE>(n) {
        c.put(out, tanh_chunk(&c.get(x)));
    }
}

/// `(value[i], slope[i]) = tanh_sech2(x[i])`: tanh and sech² = 1 − tanh² per joint.
///
/// # Panics
/// If `value`, `slope` and `x` differ in length.
pub fn tanh_sech2_slice(x: &[f64], value: &mut [f64], slope: &mut [f64]) {
    assert_eq!(x.len(), value.len(), "tanh_sech2_slice: lengths differ");
    assert_eq!(x.len(), slope.len(), "tanh_sech2_slice: lengths differ");
    let n = x.len();
    if n < WIDE {
        let small = all_small(x);
        for ((v, s), &x) in value.iter_mut().zip(slope.iter_mut()).zip(x) {
            (*v, *s) = if small {
                tanh_sech2_small(x)
            } else {
                tanh_sech2(x)
            };
        }
        return;
    }
    for c in chunks::<WIDE>(n) {
        let (t, s) = tanh_sech2_chunk(&c.get(x));
        c.put(value, t);
        c.put(slope, s);
    }
}

/// `(value[i], slope[i]) = tanh_sech2(value[i])`: the arguments in `value`, overwritten by
/// tanh, and sech² into `slope` (the same bits as [`tanh_sech2_slice`]).
///
/// # Panics
/// If `value` and `slope` differ in length.
pub fn tanh_sech2_in_place(value: &mut [f64], slope: &mut [f64]) {
    assert_eq!(
        value.len(),
        slope.len(),
        "tanh_sech2_in_place: lengths differ"
    );
    if all_small(value) {
        for (v, s) in value.iter_mut().zip(slope.iter_mut()) {
            (*v, *s) = tanh_sech2_small(*v);
        }
    } else {
        for (v, s) in value.iter_mut().zip(slope.iter_mut()) {
            (*v, *s) = tanh_sech2(*v);
        }
    }
}

/// `x[i] = exp(x[i])` in place (the same bits as [`exp_slice`]).
pub fn exp_in_place(x: &mut [f64]) {
    map_in_place::<WIDE>(x, exp);
}

/// `x[i] = tanh(x[i])` in place (the same bits as [`tanh_slice`]).
pub fn tanh_in_place(x: &mut [f64]) {
    if all_small(x) {
        for v in x {
            *v = tanh_sech2_small(*v).0;
        }
    } else {
        for v in x {
            *v = tanh(*v);
        }
    }
}

/// [`exp`] on 4 lanes.
#[inline]
pub fn exp4(x: [f64; 4]) -> [f64; 4] {
    x.map(exp)
}

/// [`tanh`] on 4 lanes.
#[inline]
pub fn tanh4(x: [f64; 4]) -> [f64; 4] {
    x.map(tanh)
}

/// [`tanh_sech2`] on 4 lanes: (values, slopes).
#[inline]
pub fn tanh_sech24(x: [f64; 4]) -> ([f64; 4], [f64; 4]) {
    let mut t = [0.0; 4];
    let mut s = [0.0; 4];
    for i in 0..4 {
        (t[i], s[i]) = tanh_sech2(x[i]);
    }
    (t, s)
}
