//! Passes over the joints in chunks of W consecutive joints, with no scalar remainder.
//!
//! A loop over n joints that the compiler vectorizes runs its vector body ⌊n/w⌋ times and the
//! rest one joint at a time: at 6 to 9 joints and w = 4 (AVX2) that rest is a third of the
//! work, and at w = 8 all of it. Here every chunk is a full one: the starts are 0, W, 2W, … and,
//! where n is not a multiple of W, n − W last, a chunk that overlaps the one before it. The
//! joints of the overlap are computed twice, from the same inputs to the same bits, so a pass
//! whose outputs overlap none of its inputs gives what a joint-by-joint loop gives. The body of
//! each chunk is a loop of W iterations over fixed-size arrays, which the compiler turns into
//! straight-line vector code.
//!
//! Two widths: [`WIDE`] = 4 for the AVX2 form of the control step (one instruction per
//! operation and chunk), [`BASELINE`] = 2 for the baseline form (SSE2, or NEON: two lanes).

/// The chunk width of the control step's AVX2 form.
pub(crate) const WIDE: usize = 4;

/// The chunk width of the control step's baseline form.
pub(crate) const BASELINE: usize = 2;

/// `$body` with the const `$w` the chunk width of a pass over `$n` joints: [`WIDE`] from four
/// joints on, and below four one chunk of all of them (3, 2 or 1). The AVX2
/// form of the control step and the batched saturations dispatch through it; each arm is a
/// copy of `$body` for its width.
///
/// With a third name `$len`, the body also gets the joint count `$n` under that name, a literal
/// below four joints. A pass that takes its count from it runs its one chunk with no loop; a
/// count read at run time leaves the loop over chunks in place (and at a width of one the
/// compiler's vector form of that loop, with its overlap checks).
macro_rules! by_chunk_width {
    ($n:expr, $w:ident => $body:expr) => {
        $crate::kernels::chunks::by_chunk_width!($n, $w, _joints => $body)
    };
    ($n:expr, $w:ident, $len:ident => $body:expr) => {
        match $n {
            $len if $len >= $crate::kernels::chunks::WIDE => {
                const $w: usize = $crate::kernels::chunks::WIDE;
                $body
            }
            3 => {
                const $w: usize = 3;
                let $len = 3;
                $body
            }
            2 => {
                const $w: usize = 2;
                let $len = 2;
                $body
            }
            1 => {
                const $w: usize = 1;
                let $len = 1;
                $body
            }
            _ => {
                // No joints: the passes run no chunk.
                const $w: usize = 1;
                let $len = 0;
                $body
            }
        }
    };
}
pub(crate) use by_chunk_width;

/// One chunk of W joints, `start..start + W`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Chunk<const W: usize> {
    start: usize,
}

impl<const W: usize> Chunk<W> {
    /// The first joint of the chunk.
    #[cfg(test)]
    pub(crate) fn start(self) -> usize {
        self.start
    }

    /// The chunk of `x`, copied: a pass reads each chunk of its inputs whole before it writes
    /// any output, so that the compiler need not prove that they do not overlap (it cannot
    /// once the pass is inlined) to vectorize the chunk.
    #[inline(always)]
    pub(crate) fn get(self, x: &[f64]) -> [f64; W] {
        *self.items(x)
    }

    /// The chunk of a slice of any items, borrowed.
    #[inline(always)]
    pub(crate) fn items<T>(self, x: &[T]) -> &[T; W] {
        x[self.start..self.start + W]
            .try_into()
            .expect("a chunk is W long")
    }

    /// The chunk of a slice of any items, borrowed mutably.
    #[inline(always)]
    pub(crate) fn items_mut<T>(self, x: &mut [T]) -> &mut [T; W] {
        (&mut x[self.start..self.start + W])
            .try_into()
            .expect("a chunk is W long")
    }

    /// Writes the chunk of `x`.
    #[inline(always)]
    pub(crate) fn put(self, x: &mut [f64], chunk: [f64; W]) {
        *self.items_mut(x) = chunk;
    }
}

/// The chunks `start..start + W` that cover `0..n`: 0, W, 2W, … while a whole chunk fits
/// below n − W, then n − W (an overlap where n is not a multiple of W). None for n = 0. An
/// iterator rather than a function taking the body, so that the body stays in the caller's
/// loop (a closure would be compiled apart, without the caller's target features).
///
/// # Panics
/// If 0 < n < W (the callers take the joint-by-joint path there).
#[inline(always)]
pub(crate) fn chunks<const W: usize>(n: usize) -> impl Iterator<Item = Chunk<W>> {
    assert!(
        n == 0 || n >= W,
        "chunks: {n} joints, fewer than a chunk of {W}"
    );
    (0..n.div_ceil(W)).map(move |c| Chunk {
        start: (c * W).min(n - W),
    })
}

/// `out[i] = f(x[i])` for every i, in chunks of W (element by element for n < W).
///
/// # Panics
/// If `out` and `x` differ in length.
#[inline(always)]
pub(crate) fn map_chunks<const W: usize>(x: &[f64], out: &mut [f64], f: impl Fn(f64) -> f64) {
    assert_eq!(x.len(), out.len(), "map_chunks: lengths differ");
    let n = x.len();
    if n < W {
        for (o, &x) in out.iter_mut().zip(x) {
            *o = f(x);
        }
        return;
    }
    for c in chunks::<W>(n) {
        let x = c.get(x);
        let mut o = [0.0; W];
        for l in 0..W {
            o[l] = f(x[l]);
        }
        c.put(out, o);
    }
}

/// `out[i] = f(x[i], y[i])` for every i, in chunks of W (element by element for n < W).
///
/// # Panics
/// If `out`, `x` and `y` differ in length.
#[inline(always)]
pub(crate) fn zip_chunks<const W: usize>(
    x: &[f64],
    y: &[f64],
    out: &mut [f64],
    f: impl Fn(f64, f64) -> f64,
) {
    assert!(
        x.len() == out.len() && y.len() == out.len(),
        "zip_chunks: lengths differ"
    );
    let n = out.len();
    if n < W {
        for i in 0..n {
            out[i] = f(x[i], y[i]);
        }
        return;
    }
    for c in chunks::<W>(n) {
        let (x, y) = (c.get(x), c.get(y));
        let mut o = [0.0; W];
        for l in 0..W {
            o[l] = f(x[l], y[l]);
        }
        c.put(out, o);
    }
}

/// `x[i] = f(x[i])` for every i, in chunks of W: the last chunk's inputs are read before any
/// chunk is written, so the overlap is computed from the inputs, not from outputs. For n < W
/// element by element.
#[inline(always)]
pub(crate) fn map_in_place<const W: usize>(x: &mut [f64], f: impl Fn(f64) -> f64) {
    let n = x.len();
    if n < W {
        for v in x {
            *v = f(*v);
        }
        return;
    }
    let last = Chunk::<W> { start: n - W };
    let mut tail = last.get(x);
    let mut start = 0;
    while start + W < n {
        let c = Chunk::<W> { start };
        let mut chunk = c.get(x);
        for v in &mut chunk {
            *v = f(*v);
        }
        c.put(x, chunk);
        start += W;
    }
    for v in &mut tail {
        *v = f(*v);
    }
    last.put(x, tail);
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every joint is covered, every chunk is whole and inside 0..n, and only the last one
    /// overlaps the one before it (by W − n mod W joints where n is not a multiple of W); for
    /// both widths.
    fn check_cover<const W: usize>() {
        for n in W..40 {
            let mut seen = vec![0u32; n];
            let mut starts = Vec::new();
            for c in chunks::<W>(n) {
                starts.push(c.start());
                for s in &mut seen[c.start()..c.start() + W] {
                    *s += 1;
                }
            }
            assert!(seen.iter().all(|&c| c >= 1), "{n}: {seen:?}");
            let twice = seen.iter().filter(|&&c| c == 2).count();
            assert_eq!(twice, (W - n % W) % W, "{n}");
            assert_eq!(starts.len(), n.div_ceil(W), "{n}");
            assert_eq!(*starts.last().unwrap(), n - W);
        }
        assert_eq!(chunks::<W>(0).count(), 0);
    }

    #[test]
    fn the_chunks_cover_every_joint_once_but_the_overlap() {
        check_cover::<WIDE>();
        check_cover::<BASELINE>();
    }

    #[test]
    #[should_panic(expected = "fewer than a chunk")]
    fn fewer_joints_than_a_chunk_are_refused() {
        let _ = chunks::<WIDE>(3);
    }

    /// `zip_chunks` is the element-wise map at every length, in both widths.
    #[test]
    fn zip_chunks_maps_each_pair() {
        for n in 0..20u32 {
            let (x, y): (Vec<f64>, Vec<f64>) =
                (0..n).map(|i| (f64::from(i), f64::from(3 * i))).unzip();
            let want: Vec<f64> = (0..n)
                .map(|i| f64::from(i) - f64::from(3 * i) / 2.0)
                .collect();
            for width in [WIDE, BASELINE] {
                let mut out = vec![f64::NAN; n as usize];
                let f = |a: f64, b: f64| a - b / 2.0;
                if width == WIDE {
                    zip_chunks::<WIDE>(&x, &y, &mut out, f);
                } else {
                    zip_chunks::<BASELINE>(&x, &y, &mut out, f);
                }
                assert_eq!(out, want, "{n}, W = {width}");
            }
        }
    }

    /// In place, the overlap is computed from the inputs: a map that is not idempotent (x + 1)
    /// adds exactly one to every element, at every length and both widths.
    #[test]
    fn map_in_place_maps_each_element_once() {
        for n in 0..20u32 {
            let want: Vec<f64> = (1..=n).map(f64::from).collect();
            let mut x: Vec<f64> = (0..n).map(f64::from).collect();
            map_in_place::<WIDE>(&mut x, |v| v + 1.0);
            assert_eq!(x, want, "{n}");
            let mut x: Vec<f64> = (0..n).map(f64::from).collect();
            map_in_place::<BASELINE>(&mut x, |v| v + 1.0);
            assert_eq!(x, want, "{n}");
        }
    }
}
