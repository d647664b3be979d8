//! Matrix-vector and dot products rounded exactly as nalgebra rounds them, faster, and a
//! product that resumes from the partial sums of its last one.

use nalgebra::{SMatrix, SVector};

/// `m v`, rounded exactly as nalgebra's `m * v` rounds it (each row summed column by column,
/// `m[(i, j)] * v[j] + sum`), in a loop over fixed-size columns that the compiler vectorizes
/// across rows; nalgebra's generic product runs scalar.
#[allow(clippy::needless_range_loop)]
#[inline(always)]
pub(crate) fn mat_vec<const R: usize, const C: usize>(
    m: &SMatrix<f64, R, C>,
    v: &SVector<f64, C>,
) -> SVector<f64, R> {
    let columns = &m.data.0;
    let v = &v.data.0[0];
    let mut y = [0.0; R];
    for i in 0..R {
        y[i] = columns[0][i] * v[0];
    }
    for j in 1..C {
        for i in 0..R {
            y[i] += columns[j][i] * v[j];
        }
    }
    SVector::from(y)
}

/// `a . b`, rounded exactly as nalgebra's `a.dot(&b)` rounds it (its special cases for 2, 3 and
/// 4 elements, else eight running sums over chunks of eight and a sequential tail), with the
/// products formed first: they then pair up in registers the way the vectors are stored, which
/// spares the processor reloading halves of a vector just written (a store-forwarding stall
/// that the library's loop order provokes here).
#[allow(clippy::needless_range_loop)]
#[inline(always)]
pub(crate) fn dot<const N: usize>(a: &SVector<f64, N>, b: &SVector<f64, N>) -> f64 {
    let (a, b) = (&a.data.0[0], &b.data.0[0]);
    let mut p = [0.0; N];
    for i in 0..N {
        p[i] = a[i] * b[i];
    }
    match N {
        2 => p[0] + p[1],
        3 => p[0] + p[1] + p[2],
        4 => (p[0] + p[2]) + (p[1] + p[3]),
        _ => {
            let mut acc = [0.0; 8];
            let mut i = 0;
            while N - i >= 8 {
                for k in 0..8 {
                    acc[k] += p[i + k];
                }
                i += 8;
            }
            let mut res = 0.0;
            res += acc[0] + acc[4];
            res += acc[1] + acc[5];
            res += acc[2] + acc[6];
            res += acc[3] + acc[7];
            for k in i..N {
                res += p[k];
            }
            res
        }
    }
}

/// `m v` for one fixed `m` (an input matrix), remembering the partial sums of its last product:
/// a `v` that agrees with the last one bit for bit in its first components (the loads, which
/// change seldom) resumes from their partial sum. The same sums in the same order as
/// [`mat_vec`], so the same bits.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Response<const N: usize, const K: usize> {
    /// The last `v`, as bits; `None` before the first product.
    pub(crate) v: Option<[u64; K]>,
    /// `partial[j]`: the sum over columns `0..=j`.
    pub(crate) partial: [[f64; N]; K],
}

impl<const N: usize, const K: usize> Response<N, K> {
    pub(crate) const NONE: Self = Response {
        v: None,
        partial: [[0.0; N]; K],
    };

    #[allow(clippy::needless_range_loop)]
    #[inline(always)]
    pub(crate) fn product(
        &mut self,
        m: &SMatrix<f64, N, K>,
        v: &SVector<f64, K>,
    ) -> SVector<f64, N> {
        let columns = &m.data.0;
        let v = &v.data.0[0];
        let bits = v.map(f64::to_bits);
        let known = match &self.v {
            Some(last) if *last == bits => return SVector::from(self.partial[K - 1]),
            Some(last) => last.iter().zip(&bits).take_while(|(a, b)| a == b).count(),
            None => 0,
        };
        let mut y = if known == 0 {
            let mut y = [0.0; N];
            for i in 0..N {
                y[i] = columns[0][i] * v[0];
            }
            self.partial[0] = y;
            y
        } else {
            self.partial[known - 1]
        };
        for j in known.max(1)..K {
            for i in 0..N {
                y[i] += columns[j][i] * v[j];
            }
            self.partial[j] = y;
        }
        self.v = Some(bits);
        // The sum from registers: reading it back from `partial` so soon would stall.
        SVector::from(y)
    }
}

/// Bit-for-bit equality of two vectors.
pub(crate) fn same_bits<const N: usize>(a: &SVector<f64, N>, b: &SVector<f64, N>) -> bool {
    a.iter()
        .zip(b.iter())
        .all(|(p, q)| p.to_bits() == q.to_bits())
}
