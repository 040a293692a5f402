//! The step in AVX-512 vectors, eight destinations each, where the processor has AVX-512F and
//! AVX-512VL: the method of [`super::step_avx2`] (the leader's candidates start
//! the bests, the others left after the threshold are compared with them, deeper ones rising,
//! then shallower ones falling), with the lanes past the last depth masked off instead of
//! padded, so the same values and predecessors. On the paper's 17 depths a step is three vectors
//! of destinations instead of AVX2's five groups of four.

use std::arch::x86_64::{
    __m512d, __mmask8, _CMP_EQ_OQ, _CMP_GE_OQ, _CMP_GT_OQ, _CMP_NEQ_OQ, _mm256_mask_storeu_epi32,
    _mm512_abs_pd, _mm512_add_pd, _mm512_cmp_pd_mask, _mm512_loadu_pd, _mm512_mask_blend_pd,
    _mm512_mask_cmp_pd_mask, _mm512_mask_loadu_pd, _mm512_mask_mov_pd, _mm512_maskz_cvttpd_epi32,
    _mm512_max_pd, _mm512_min_pd, _mm512_mul_pd, _mm512_reduce_max_pd, _mm512_reduce_min_pd,
    _mm512_set1_pd, _mm512_setzero_pd, _mm512_storeu_pd, _mm512_sub_pd,
};

use super::{Block, Finish, Out, Rows, kept_around};

/// Destinations in one vector.
const LANES: usize = 8;

/// Vectors of destinations run side by side over the predecessors: three cover the paper's 17
/// depths in one pass, and with their best values, predecessors, speeds and fill fractions four
/// fit the 32 vector registers.
const BLOCK: usize = 4;

/// The lanes of a row of `len` entries from entry `at`: those before its end, the low bits.
#[inline(always)]
fn lanes(len: usize, at: usize) -> __mmask8 {
    let count = len.saturating_sub(at).min(LANES);
    ((1u16 << count) - 1) as __mmask8
}

/// The entries of `row` from `at` in the lanes `mask` (from [`lanes`]), `pad` in the others.
/// A whole vector is read with a plain load, which a plain store of it forwards to (as the
/// step's values are written, [`block_avx512`]).
#[inline]
#[target_feature(enable = "avx512f")]
fn load(row: &[f64], at: usize, mask: __mmask8, pad: __m512d) -> __m512d {
    let row = &row[at..at + mask.count_ones() as usize];
    if mask == __mmask8::MAX {
        // SAFETY: `row` holds the LANES entries read.
        return unsafe { _mm512_loadu_pd(row.as_ptr()) };
    }
    // SAFETY: the lanes of `mask` are the low `row.len()` lanes, and only they are read.
    unsafe { _mm512_mask_loadu_pd(pad, mask, row.as_ptr()) }
}

/// The largest of `top` and `values`, the fewer than [`LANES`] entries past a row's whole
/// vectors, read one by one (as [`store`] writes them).
#[inline(always)]
fn tail_max(values: &[f64], top: f64) -> f64 {
    values.iter().fold(top, |a, &b| if b > a { b } else { a })
}

/// [`super::step_avx2`] in AVX-512: the same blocks, of up to [`BLOCK`] vectors. Inlined
/// into its callers, which are built for AVX-512 (the steps in one call, [`super::StepKernel`]).
///
/// # Safety
/// The processor has AVX-512F and AVX-512VL.
#[inline(always)]
pub(super) unsafe fn step_avx512<const SLEW: bool, const TRACK: bool>(
    rows: &Rows<'_>,
    out: Out<'_>,
    mut finish: Option<Finish<'_>>,
) -> bool {
    let n = rows.prev.len();
    let groups = n.div_ceil(LANES);
    // SAFETY (the calls): the processor has AVX-512F and AVX-512VL (the caller's promise).
    let leader = unsafe { shallowest_best(rows.prev) };
    let mut first = 0;
    let mut reached = false;
    while first < groups {
        let at = first * LANES;
        let block = Block { at, leader, best: &mut out.best[at..], finish: finish.as_mut() };
        let (done, any) = match groups - first {
            1 => unsafe { block_avx512::<SLEW, TRACK, 1>(rows, block, out.survivors) },
            2 => unsafe { block_avx512::<SLEW, TRACK, 2>(rows, block, out.survivors) },
            3 => unsafe { block_avx512::<SLEW, TRACK, 3>(rows, block, out.survivors) },
            _ => unsafe { block_avx512::<SLEW, TRACK, BLOCK>(rows, block, out.survivors) },
        };
        first += done;
        reached |= any;
    }
    reached
}

/// [`super::shallowest_best`] of `values` in AVX-512 vectors, or `None` when every value is
/// -inf (no cell reached). No value is NaN.
#[target_feature(enable = "avx512f")]
fn shallowest_best(values: &[f64]) -> Option<usize> {
    let whole = values.len() / LANES * LANES;
    let nothing = _mm512_set1_pd(f64::NEG_INFINITY);
    let mut top = nothing;
    for at in (0..whole).step_by(LANES) {
        top = _mm512_max_pd(top, load(values, at, __mmask8::MAX, nothing));
    }
    let top = tail_max(&values[whole..], _mm512_reduce_max_pd(top));
    if top == f64::NEG_INFINITY {
        return None;
    }
    let wanted = _mm512_set1_pd(top);
    for at in (0..whole).step_by(LANES) {
        let equal =
            _mm512_cmp_pd_mask::<_CMP_EQ_OQ>(load(values, at, __mmask8::MAX, nothing), wanted);
        if equal != 0 {
            return Some(at + equal.trailing_zeros() as usize);
        }
    }
    values[whole..].iter().position(|&v| v == top).map(|l| whole + l)
}

/// `G` vectors of [`step_avx512`] from destination `block.at`, as [`super::avx2_block`]: returns
/// `G` and whether a cell of the block was reached (with `finish`; else false).
#[target_feature(enable = "avx512f,avx512vl")]
fn block_avx512<const SLEW: bool, const TRACK: bool, const G: usize>(
    rows: &Rows<'_>,
    block: Block<'_, '_>,
    survivors: &mut [u64],
) -> (usize, bool) {
    let Block { at, leader, best, finish } = block;
    let n = rows.prev.len();
    let hd = _mm512_set1_pd(rows.hold_kw_per_m_s);
    let zero = _mm512_setzero_pd();
    let nothing = _mm512_set1_pd(f64::NEG_INFINITY);
    let limit = _mm512_set1_pd(rows.slew_limit);
    // The lanes of vector g: all, but those past the row's end in the last.
    let last = lanes(n, at + (G - 1) * LANES);
    let real = |g: usize| if g + 1 < G { __mmask8::MAX } else { last };
    let row = |row: &[f64], g: usize| load(row, at + g * LANES, real(g), zero);
    let v: [__m512d; G] = std::array::from_fn(|g| row(rows.speed.row, g));
    let b: [__m512d; G] = std::array::from_fn(|g| if SLEW { row(rows.fill.row, g) } else { zero });
    // The candidates of vector g from predecessor i of value p.
    let candidates = |g: usize, i: usize, p: __m512d| {
        let v_i = _mm512_set1_pd(rows.speed_prev[i]);
        let cd = row(&rows.change_from_kw[i * rows.padded..], g);
        let rise = _mm512_max_pd(_mm512_sub_pd(v[g], v_i), zero);
        let candidate = _mm512_sub_pd(_mm512_sub_pd(p, _mm512_mul_pd(hd, rise)), cd);
        if SLEW {
            let change = _mm512_abs_pd(_mm512_sub_pd(b[g], _mm512_set1_pd(rows.fill_prev[i])));
            let beyond = _mm512_cmp_pd_mask::<_CMP_GT_OQ>(change, limit);
            _mm512_mask_mov_pd(candidate, beyond, nothing)
        } else {
            candidate
        }
    };
    // The leader's candidates start the bests; where moves never gain, their smallest over
    // the block's depths is the threshold.
    let (mut top, mut arg, threshold) = match leader {
        Some(i) => {
            let p = _mm512_set1_pd(rows.prev[i]);
            let top: [__m512d; G] = std::array::from_fn(|g| candidates(g, i, p));
            let ceiling = _mm512_set1_pd(f64::INFINITY);
            let low = (0..G).fold(ceiling, |low, g| {
                _mm512_min_pd(low, _mm512_mask_mov_pd(ceiling, real(g), top[g]))
            });
            let low = _mm512_reduce_min_pd(low);
            let threshold = if rows.skips { low } else { f64::NEG_INFINITY };
            (top, [_mm512_set1_pd(i as f64); G], threshold)
        }
        None => ([nothing; G], [zero; G], f64::NEG_INFINITY),
    };
    // The other predecessors left, a bit each ([`kept_around`]).
    let leader = leader.unwrap_or(0);
    let (low, above) = (_mm512_set1_pd(threshold.max(f64::MIN)), _mm512_set1_pd(threshold));
    let mut left = 0;
    for (w, (word, values)) in survivors.iter_mut().zip(rows.prev.chunks(64)).enumerate() {
        let whole = values.len() / LANES * LANES;
        let (mut at_least, mut over) = (0u64, 0u64);
        for (l, &p) in (whole..).zip(&values[whole..]) {
            at_least |= u64::from(p >= threshold.max(f64::MIN)) << l;
            over |= u64::from(p > threshold) << l;
        }
        for at in (0..whole).step_by(LANES) {
            let p = load(values, at, __mmask8::MAX, nothing);
            at_least |= u64::from(_mm512_cmp_pd_mask::<_CMP_GE_OQ>(p, low)) << at;
            over |= u64::from(_mm512_cmp_pd_mask::<_CMP_GT_OQ>(p, above)) << at;
        }
        *word = kept_around(w, leader, at_least, over);
        left |= *word;
    }
    macro_rules! consider {
        ($i:expr, $better:ident) => {{
            let i = $i as usize;
            let (p, index) = (_mm512_set1_pd(rows.prev[i]), _mm512_set1_pd(i as f64));
            for g in 0..G {
                let candidate = candidates(g, i, p);
                let better = _mm512_cmp_pd_mask::<$better>(candidate, top[g]);
                top[g] = _mm512_mask_blend_pd(better, top[g], candidate);
                if TRACK {
                    arg[g] = _mm512_mask_blend_pd(better, arg[g], index);
                }
            }
        }};
    }
    if left != 0 {
        visit_survivors!(&survivors[..], leader, consider);
    }
    let Some(finish) = finish.filter(|_| TRACK) else {
        for (g, &top) in top.iter().enumerate() {
            store(&mut best[g * LANES..], real(g), top);
        }
        return (G, false);
    };
    let mut reached = false;
    for g in 0..G {
        let (from, count) = (at + g * LANES, real(g).count_ones() as usize);
        // The allowed flags, bytes 0 or 1, as the bits of a mask (a product gathers the low
        // bit of each byte into the top byte).
        let flags = &finish.allowed[from..][..count];
        let bytes = match flags.len() == LANES {
            // SAFETY: a bool is one byte, 0 or 1; `flags` holds the LANES read.
            true => unsafe { flags.as_ptr().cast::<u64>().read_unaligned() },
            false => (flags.iter().rev()).fold(0, |bytes, &a| bytes << 8 | u64::from(a)),
        };
        let allowed = (bytes.wrapping_mul(0x0102_0408_1020_4080) >> 56) as __mmask8;
        let g_kj = row(finish.p_oct_kw, g);
        let value = _mm512_mask_mov_pd(nothing, allowed, _mm512_add_pd(top[g], g_kj));
        let here = _mm512_mask_cmp_pd_mask::<_CMP_NEQ_OQ>(real(g), value, nothing);
        // The indices are exact in f64 and below 2^31 (a depth); 0 where no cell is reached.
        let back = _mm512_maskz_cvttpd_epi32(here, arg[g]);
        reached |= here != 0;
        store(&mut finish.values[from..], real(g), value);
        let backs = &mut finish.back[from..][..count];
        // SAFETY: the lanes of `real(g)` are the low `count` lanes, and only they are written.
        unsafe { _mm256_mask_storeu_epi32(backs.as_mut_ptr().cast(), real(g), back) };
    }
    (G, reached)
}

/// Writes the lanes `mask` (from [`lanes`]) of `lanes` to `row`'s first entries: a whole
/// vector with a plain store, fewer one by one (so that the next step's reads of them, plain
/// loads of the whole vectors and single entries, are forwarded from the stores).
#[inline]
#[target_feature(enable = "avx512f")]
fn store(row: &mut [f64], mask: __mmask8, lanes: __m512d) {
    let row = &mut row[..mask.count_ones() as usize];
    if mask == __mmask8::MAX {
        // SAFETY: `row` holds the LANES entries written.
        unsafe { _mm512_storeu_pd(row.as_mut_ptr(), lanes) };
        return;
    }
    let mut all = [0.0; LANES];
    // SAFETY: `all` holds the LANES entries written.
    unsafe { _mm512_storeu_pd(all.as_mut_ptr(), lanes) };
    row.copy_from_slice(&all[..row.len()]);
}
