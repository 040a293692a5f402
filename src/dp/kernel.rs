//! The step of the forward recursion that the exact DP, the MPC and the certificate's bounding
//! DP share: for every destination depth j of step k, the best over predecessors i of
//! value_i - P_HD(i, j) - P_CD(i, j), and for the exact planners which i gives it.
//!
//! Written for the machine (README "Speed"): the destinations are taken four at a time
//! (`LANES`), each group's best values and predecessors held in registers while the loop runs
//! over the predecessors, so that the compiler turns the four candidates into vector
//! operations with no store in the loop. The move costs are transposed to `[from][to]` and
//! padded to whole groups once per grid. On x86-64 the same code is also compiled for AVX2 and
//! chosen at run time when the processor has it (twice the lanes of the baseline's SSE2).
//!
//! Every candidate is the expression of a plain scalar recursion, and a strictly greater one
//! replaces the best while i rises, so the values and the tie rule (the shallowest of equal
//! predecessors, docs/model.md §7) are exactly the scalar loop's.
//!
//! Most predecessors cannot give any destination its best, and are left out before their
//! candidates are formed (docs/model.md §7): a move never gains (its costs are at least 0),
//! so no candidate exceeds its predecessor's value, while every destination's best is at least
//! its candidate from the best predecessor. A group of destinations first forms those
//! candidates; their smallest is the group's threshold, and a predecessor of a lower value
//! is skipped: it could neither win nor tie, so the values and predecessors are unchanged.

/// Destinations taken together.
const LANES: usize = 4;

/// The kernel's per-grid data and its scratch rows, reused between steps and solves.
#[derive(Debug, Clone, Default)]
pub(crate) struct StepKernel {
    /// Depths n_z.
    depths: usize,
    /// n_z rounded up to whole groups of [`LANES`].
    padded: usize,
    /// P_CD of each move, kW, `[from * padded + to]`, 0 in the padding.
    change_from_kw: Vec<f64>,
    /// The result: per destination, the best candidate (-inf if none) and its predecessor.
    pub(crate) best: Vec<f64>,
    pub(crate) from: Vec<u32>,
    /// Per destination lane, -inf for a depth and +inf in the padding: what a group's threshold
    /// is taken over.
    ceiling: Vec<f64>,
    /// Scratch: the predecessors a group of destinations does not skip.
    survivors: Vec<u32>,
    /// Whether every P_CD is at least 0, which the skipping of predecessors needs (with P_HD
    /// per speed rise at least 0, checked per step).
    change_nonnegative: bool,
    /// Whether this processor runs the AVX2 build.
    wide: bool,
}

impl StepKernel {
    /// Sizes the kernel for `depths` depths with move costs `change_pump_kw`, indexed
    /// `[to * depths + from]` as [`crate::cells::Cells::change_pump_kw`].
    pub(crate) fn prepare(&mut self, depths: usize, change_pump_kw: &[f64]) {
        let padded = depths.div_ceil(LANES) * LANES;
        self.depths = depths;
        self.padded = padded;
        self.change_from_kw.clear();
        self.change_from_kw.resize(depths * padded, 0.0);
        for to in 0..depths {
            for from in 0..depths {
                self.change_from_kw[from * padded + to] = change_pump_kw[to * depths + from];
            }
        }
        self.best.clear();
        self.best.resize(padded, 0.0);
        self.from.clear();
        self.from.resize(padded, 0);
        self.ceiling.clear();
        self.ceiling.extend((0..padded).map(|j| match j < depths {
            true => f64::NEG_INFINITY,
            false => f64::INFINITY,
        }));
        self.survivors.clear();
        self.survivors.resize(depths, 0);
        self.change_nonnegative = change_pump_kw.iter().all(|&cd| cd >= 0.0);
        self.wide = wide_available();
    }

    /// The step into destinations of speeds `speed` and fill fractions `fill` from
    /// predecessors of values `prev`, speeds `speed_prev` and fill fractions `fill_prev`, with
    /// P_HD = `hold_kw_per_m_s` x the speed rise: fills `best` and `from` (the first
    /// `depths` entries). With `SLEW`, moves whose fill changes by more than `slew_limit` are
    /// left out. `TRACK` keeps the predecessors (the exact planners); without it `from` is
    /// left as it was.
    #[inline]
    pub(crate) fn step<const SLEW: bool, const TRACK: bool>(
        &mut self,
        prev: &[f64],
        (speed_prev, fill_prev): (&[f64], &[f64]),
        (speed, fill): (&[f64], &[f64]),
        hold_kw_per_m_s: f64,
        slew_limit: f64,
    ) {
        let n = self.depths;
        // The last group's lanes past the depths, padded (a copy of the whole row cost a call).
        let full = n / LANES * LANES;
        let tail = |row: &[f64]| -> [f64; LANES] {
            std::array::from_fn(|l| if full + l < n { row[full + l] } else { 0.0 })
        };
        let fill = if SLEW { &fill[..n] } else { &speed[..n] };
        let rows = Rows {
            prev: &prev[..n],
            speed_prev: &speed_prev[..n],
            fill_prev: if SLEW { &fill_prev[..n] } else { &[] },
            speed: Lanes { row: &speed[..n], tail: tail(speed) },
            fill: Lanes { row: fill, tail: tail(fill) },
            change_from_kw: &self.change_from_kw,
            padded: self.padded,
            hold_kw_per_m_s,
            slew_limit,
            skips: self.change_nonnegative && hold_kw_per_m_s >= 0.0,
            ceiling: &self.ceiling,
        };
        let out =
            Out { best: &mut self.best, from: &mut self.from, survivors: &mut self.survivors };
        #[cfg(target_arch = "x86_64")]
        if self.wide {
            // SAFETY: `wide` is set only where the processor reports AVX2 (`wide_available`).
            unsafe { step_avx2::<SLEW, TRACK>(&rows, out) };
            return;
        }
        step_lanes::<SLEW, TRACK>(&rows, out);
    }
}

/// A row of the destinations' values, read a group of [`LANES`] at a time: from the row, or
/// for a last group past its end, from `tail` (padded with 0).
struct Lanes<'a> {
    row: &'a [f64],
    tail: [f64; LANES],
}

impl Lanes<'_> {
    /// The group of lanes from destination `at` (a multiple of [`LANES`]).
    #[inline(always)]
    fn at(&self, at: usize) -> &[f64] {
        match self.row.get(at..at + LANES) {
            Some(lanes) => lanes,
            None => &self.tail,
        }
    }
}

/// What one step reads.
struct Rows<'a> {
    prev: &'a [f64],
    speed_prev: &'a [f64],
    fill_prev: &'a [f64],
    speed: Lanes<'a>,
    fill: Lanes<'a>,
    change_from_kw: &'a [f64],
    padded: usize,
    hold_kw_per_m_s: f64,
    slew_limit: f64,
    /// Whether predecessors may be skipped: no move gains (every P_CD and the P_HD per speed
    /// rise at least 0).
    skips: bool,
    /// [`StepKernel::ceiling`].
    ceiling: &'a [f64],
}

/// What one step writes: [`StepKernel::best`], [`StepKernel::from`] and the scratch.
struct Out<'a> {
    best: &'a mut [f64],
    from: &'a mut [u32],
    survivors: &'a mut [u32],
}

/// Index of the first (shallowest) maximum of `values`.
#[inline]
pub(crate) fn shallowest_best(values: &[f64]) -> usize {
    let mut arg = 0;
    for (j, &v) in values.iter().enumerate() {
        if v > values[arg] {
            arg = j;
        }
    }
    arg
}

/// Whether the AVX2 build of the kernel can run here.
fn wide_available() -> bool {
    #[cfg(target_arch = "x86_64")]
    {
        std::arch::is_x86_feature_detected!("avx2")
    }
    #[cfg(not(target_arch = "x86_64"))]
    {
        false
    }
}

/// [`step_lanes`] in AVX2 vectors, one group of four destinations per vector: the same
/// operations lane by lane (MAXPD(rise, 0) is `if rise > 0 { rise } else { 0 }`, a blend on a
/// strictly-greater mask is the scalar select), so the same values and predecessors. Up to
/// [`BLOCK`] groups run side by side over the predecessors, so that their chains of compare and
/// blend overlap instead of waiting on each other.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
fn step_avx2<const SLEW: bool, const TRACK: bool>(rows: &Rows<'_>, out: Out<'_>) {
    let groups = rows.padded / LANES;
    let leader = if rows.skips { avx2_shallowest_best(rows.prev) } else { None };
    let mut first = 0;
    while first < groups {
        let at = first * LANES;
        let (best, from) = (&mut out.best[at..], &mut out.from[at..]);
        let (rows, survivors) = ((rows, leader), &mut *out.survivors);
        first += match groups - first {
            1 => avx2_block::<SLEW, TRACK, 1>(rows, at, best, from, survivors),
            2 => avx2_block::<SLEW, TRACK, 2>(rows, at, best, from, survivors),
            3 => avx2_block::<SLEW, TRACK, 3>(rows, at, best, from, survivors),
            4 => avx2_block::<SLEW, TRACK, 4>(rows, at, best, from, survivors),
            _ => avx2_block::<SLEW, TRACK, BLOCK>(rows, at, best, from, survivors),
        };
    }
}

/// [`shallowest_best`] of `values` in AVX2 vectors (their largest, then the first lane that
/// holds it), or `None` when every value is -inf (no cell reached). No value is NaN.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
fn avx2_shallowest_best(values: &[f64]) -> Option<usize> {
    use std::arch::x86_64::{
        _CMP_EQ_OQ, _mm_max_pd, _mm_max_sd, _mm_unpackhi_pd, _mm256_castpd256_pd128, _mm256_cmp_pd,
        _mm256_extractf128_pd, _mm256_loadu_pd, _mm256_max_pd, _mm256_movemask_pd, _mm256_set1_pd,
    };
    let groups = values.chunks_exact(LANES);
    let tail = groups.remainder();
    // SAFETY (the loads): each reads the LANES = 4 f64 of a chunk.
    let load = |lanes: &[f64]| unsafe { _mm256_loadu_pd(lanes.as_ptr()) };
    let mut top = _mm256_set1_pd(f64::NEG_INFINITY);
    for lanes in groups.clone() {
        top = _mm256_max_pd(top, load(lanes));
    }
    let half = _mm_max_pd(_mm256_castpd256_pd128(top), _mm256_extractf128_pd::<1>(top));
    let top = tail.iter().fold(
        std::arch::x86_64::_mm_cvtsd_f64(_mm_max_sd(half, _mm_unpackhi_pd(half, half))),
        |a, &b| if b > a { b } else { a },
    );
    if top == f64::NEG_INFINITY {
        return None;
    }
    let wanted = _mm256_set1_pd(top);
    for (g, lanes) in groups.enumerate() {
        let mask = _mm256_movemask_pd(_mm256_cmp_pd::<_CMP_EQ_OQ>(load(lanes), wanted));
        if mask != 0 {
            return Some(g * LANES + mask.trailing_zeros() as usize);
        }
    }
    let full = values.len() - tail.len();
    tail.iter().position(|&v| v == top).map(|l| full + l)
}

/// Groups of four destinations that [`step_avx2`] runs side by side: five cover the paper's
/// 17 depths in one pass, and with their best values and predecessors they fit the 16 vector
/// registers.
#[cfg(target_arch = "x86_64")]
const BLOCK: usize = 5;

/// `G` groups of [`step_avx2`] from destination `at`, results into the first `G * LANES` of
/// `best` and `from`; returns `G`.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
fn avx2_block<const SLEW: bool, const TRACK: bool, const G: usize>(
    (rows, leader): (&Rows<'_>, Option<usize>),
    at: usize,
    best: &mut [f64],
    from: &mut [u32],
    survivors: &mut [u32],
) -> usize {
    use std::arch::x86_64::{
        __m256d, _CMP_GE_OQ, _CMP_GT_OQ, _CMP_NEQ_OQ, _mm_min_pd, _mm_min_sd, _mm_storeu_si128,
        _mm_unpackhi_pd, _mm256_and_pd, _mm256_andnot_pd, _mm256_blendv_pd, _mm256_castpd256_pd128,
        _mm256_cmp_pd, _mm256_cvttpd_epi32, _mm256_extractf128_pd, _mm256_loadu_pd, _mm256_max_pd,
        _mm256_min_pd, _mm256_movemask_pd, _mm256_mul_pd, _mm256_set1_pd, _mm256_setzero_pd,
        _mm256_storeu_pd, _mm256_sub_pd,
    };
    const _: () = assert!(LANES == 4, "one AVX2 vector of f64 per group");
    // SAFETY (every load and store below): each reads or writes exactly LANES = 4 f64 through
    // the pointer of a slice that holds them.
    let load = |lanes: &[f64]| unsafe { _mm256_loadu_pd(lanes[..LANES].as_ptr()) };
    let hd = _mm256_set1_pd(rows.hold_kw_per_m_s);
    let zero = _mm256_setzero_pd();
    let nothing = _mm256_set1_pd(f64::NEG_INFINITY);
    let limit = _mm256_set1_pd(rows.slew_limit);
    let sign = _mm256_set1_pd(-0.0);
    let v: [__m256d; G] = std::array::from_fn(|g| load(rows.speed.at(at + g * LANES)));
    let b: [__m256d; G] = std::array::from_fn(|g| load(rows.fill.at(at + g * LANES)));
    let mut top = [nothing; G];
    let mut arg = [zero; G];
    let fill_prev = if SLEW { rows.fill_prev } else { rows.speed_prev };
    // The candidates of group g from predecessor i of value p.
    let candidates = |g: usize, i: usize, p: __m256d| {
        let (v_i, b_i) = (_mm256_set1_pd(rows.speed_prev[i]), _mm256_set1_pd(fill_prev[i]));
        let cd = load(&rows.change_from_kw[i * rows.padded + at + g * LANES..]);
        let rise = _mm256_max_pd(_mm256_sub_pd(v[g], v_i), zero);
        let candidate = _mm256_sub_pd(_mm256_sub_pd(p, _mm256_mul_pd(hd, rise)), cd);
        if SLEW {
            let change = _mm256_andnot_pd(sign, _mm256_sub_pd(b[g], b_i));
            let beyond = _mm256_cmp_pd::<_CMP_GT_OQ>(change, limit);
            _mm256_blendv_pd(candidate, nothing, beyond)
        } else {
            candidate
        }
    };
    // The group's threshold: the smallest candidate of the best predecessor into its
    // destinations (the padding lanes lifted to +inf by the ceiling).
    let threshold = match leader {
        Some(i) => {
            let p = _mm256_set1_pd(rows.prev[i]);
            let mut low = _mm256_set1_pd(f64::INFINITY);
            for g in 0..G {
                let ceiling = load(&rows.ceiling[at + g * LANES..]);
                low = _mm256_min_pd(low, _mm256_max_pd(candidates(g, i, p), ceiling));
            }
            let half = _mm_min_pd(_mm256_castpd256_pd128(low), _mm256_extractf128_pd::<1>(low));
            std::arch::x86_64::_mm_cvtsd_f64(_mm_min_sd(half, _mm_unpackhi_pd(half, half)))
        }
        None => f64::NEG_INFINITY,
    };
    // The predecessors left, gathered four at a time by a vector compare.
    let (low, unreached) = (_mm256_set1_pd(threshold), nothing);
    let mut count = 0;
    let groups = rows.prev.chunks_exact(LANES);
    let tail = groups.remainder();
    for (first, lanes) in groups.enumerate() {
        let p = load(lanes);
        let kept = _mm256_and_pd(
            _mm256_cmp_pd::<_CMP_GE_OQ>(p, low),
            _mm256_cmp_pd::<_CMP_NEQ_OQ>(p, unreached),
        );
        let mut mask = _mm256_movemask_pd(kept) as u32;
        while mask != 0 {
            survivors[count] = (first * LANES) as u32 + mask.trailing_zeros();
            count += 1;
            mask &= mask - 1;
        }
    }
    let full = rows.prev.len() - tail.len();
    for (l, &p) in tail.iter().enumerate() {
        survivors[count] = (full + l) as u32;
        count += usize::from(p != f64::NEG_INFINITY && p >= threshold);
    }
    for &i in &survivors[..count] {
        let i = i as usize;
        let (p, index) = (_mm256_set1_pd(rows.prev[i]), _mm256_set1_pd(i as f64));
        for g in 0..G {
            let candidate = candidates(g, i, p);
            let better = _mm256_cmp_pd::<_CMP_GT_OQ>(candidate, top[g]);
            top[g] = _mm256_blendv_pd(top[g], candidate, better);
            if TRACK {
                arg[g] = _mm256_blendv_pd(arg[g], index, better);
            }
        }
    }
    for g in 0..G {
        let lanes = g * LANES..(g + 1) * LANES;
        // SAFETY: see above; the range holds LANES entries of `best`.
        unsafe { _mm256_storeu_pd(best[lanes.clone()].as_mut_ptr(), top[g]) };
        if TRACK {
            // SAFETY: see above; the range holds LANES entries of `from`, which the four
            // 32-bit integers fill. The indices are exact in f64 and below 2^31 (a depth).
            unsafe {
                _mm_storeu_si128(from[lanes].as_mut_ptr().cast(), _mm256_cvttpd_epi32(arg[g]))
            };
        }
    }
    G
}

/// The step, four destinations at a time, each group's best in registers over all
/// predecessors. The predecessor is carried as an f64 (exact for any depth index), so that it
/// is selected with the same mask as the value.
#[inline(always)]
fn step_lanes<const SLEW: bool, const TRACK: bool>(rows: &Rows<'_>, out: Out<'_>) {
    let leader = if rows.skips { Some(shallowest_best(rows.prev)) } else { None };
    let leader = leader.filter(|&i| rows.prev[i] > f64::NEG_INFINITY);
    let hd = rows.hold_kw_per_m_s;
    // Without the slew check the fill fractions are not read: any row of the right length
    // stands in for them.
    let fill_prev = if SLEW { rows.fill_prev } else { rows.speed_prev };
    let groups = out.best.chunks_exact_mut(LANES).zip(out.from.chunks_exact_mut(LANES));
    for (g, (best_g, from_g)) in groups.enumerate() {
        let at = g * LANES;
        let (v, b) = (rows.speed.at(at), rows.fill.at(at));
        let mut top = [f64::NEG_INFINITY; LANES];
        let mut arg = [0.0; LANES];
        // The candidate into lane l from predecessor i of value p, its P_CD row `cd`.
        let candidate = |l: usize, i: usize, p: f64, cd: &[f64]| {
            let rise = v[l] - rows.speed_prev[i];
            let candidate = p - hd * if rise > 0.0 { rise } else { 0.0 } - cd[l];
            match SLEW && (b[l] - fill_prev[i]).abs() > rows.slew_limit {
                true => f64::NEG_INFINITY,
                false => candidate,
            }
        };
        let cd_of = |i: usize| &rows.change_from_kw[i * rows.padded + at..][..LANES];
        // The group's threshold (see `step_avx2`).
        let real = LANES.min(rows.prev.len() - at);
        let threshold = match leader {
            Some(i) => (0..real)
                .map(|l| candidate(l, i, rows.prev[i], cd_of(i)))
                .fold(f64::INFINITY, f64::min),
            _ => f64::NEG_INFINITY,
        };
        for (i, &p) in rows.prev.iter().enumerate() {
            if p == f64::NEG_INFINITY || p < threshold {
                continue; // not reached, or below every best of the group: no best from here
            }
            let (cd, index) = (cd_of(i), i as f64);
            for l in 0..LANES {
                let candidate = candidate(l, i, p, cd);
                let better = candidate > top[l];
                top[l] = if better { candidate } else { top[l] };
                if TRACK {
                    arg[l] = if better { index } else { arg[l] };
                }
            }
        }
        best_g.copy_from_slice(&top);
        if TRACK {
            for (f, &a) in from_g.iter_mut().zip(&arg) {
                *f = a as u32;
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    /// The plain recursion every kernel must equal bit for bit: all predecessors, none
    /// skipped, a strictly greater candidate replacing the best while i rises.
    fn plain(
        prev: &[f64],
        (speed_prev, fill_prev): (&[f64], &[f64]),
        (speed, fill): (&[f64], &[f64]),
        change_pump_kw: &[f64],
        (hd, slew): (f64, Option<f64>),
    ) -> (Vec<f64>, Vec<u32>) {
        let n = prev.len();
        let mut best = vec![f64::NEG_INFINITY; n];
        let mut from = vec![0; n];
        for j in 0..n {
            for i in 0..n {
                if prev[i] == f64::NEG_INFINITY {
                    continue;
                }
                let rise = speed[j] - speed_prev[i];
                let mut c =
                    prev[i] - hd * if rise > 0.0 { rise } else { 0.0 } - change_pump_kw[j * n + i];
                if slew.is_some_and(|limit| (fill[j] - fill_prev[i]).abs() > limit) {
                    c = f64::NEG_INFINITY;
                }
                if c > best[j] {
                    best[j] = c;
                    from[j] = i as u32;
                }
            }
        }
        (best, from)
    }

    /// A step's inputs: values (some unreached, some tied), speeds, fills, P_CD (sometimes all
    /// 0: every move free, ties everywhere), P_HD per rise (sometimes 0, sometimes a gain) and
    /// a slew limit, on 1 to 45 depths (several blocks of groups, every tail length).
    fn step_inputs() -> impl Strategy<Value = (Vec<[f64; 5]>, Vec<f64>, f64, f64)> {
        (1usize..46).prop_flat_map(|n| {
            (
                prop::collection::vec(
                    (
                        prop_oneof![
                            3 => -50.0..50.0f64,
                            1 => Just(f64::NEG_INFINITY),
                            1 => Just(10.0),
                        ],
                        0.0..2.5f64,
                        0.0..1.0f64,
                        0.0..2.5f64,
                        0.0..1.0f64,
                    )
                        .prop_map(|(p, a, b, c, d)| [p, a, b, c, d]),
                    n,
                ),
                prop_oneof![
                    3 => prop::collection::vec(prop_oneof![1 => Just(0.0), 3 => 0.0..20.0f64], n * n),
                    1 => Just(vec![0.0; n * n]),
                ],
                prop_oneof![2 => 0.0..40.0f64, 1 => Just(0.0), 1 => -5.0..0.0f64],
                0.05..1.0f64,
            )
        })
    }

    proptest! {
        /// The kernels that skip predecessors below a group's threshold, with AVX2 and
        /// without, give the plain recursion's values and predecessors exactly, with the slew
        /// check and without, where moves may gain (nothing skipped) and where they cannot.
        #[test]
        fn skipping_kernels_equal_the_plain_recursion((rows, cd, hd, limit) in step_inputs()) {
            let column = |c: usize| rows.iter().map(|r| r[c]).collect::<Vec<f64>>();
            let (prev, speed_prev, fill_prev, speed, fill) =
                (column(0), column(1), column(2), column(3), column(4));
            let n = prev.len();
            for wide in [false, wide_available()] {
                let mut kernel = StepKernel::default();
                kernel.prepare(n, &cd);
                kernel.wide = wide;
                for slew in [None, Some(limit)] {
                    let want = plain(
                        &prev, (&speed_prev, &fill_prev), (&speed, &fill), &cd, (hd, slew),
                    );
                    let (before, now) = ((&speed_prev[..], &fill_prev[..]), (&speed[..], &fill[..]));
                    match slew {
                        None => kernel.step::<false, true>(&prev, before, now, hd, limit),
                        Some(_) => kernel.step::<true, true>(&prev, before, now, hd, limit),
                    }
                    let best: Vec<u64> = kernel.best[..n].iter().map(|b| b.to_bits()).collect();
                    prop_assert_eq!(best, want.0.iter().map(|b| b.to_bits()).collect::<Vec<_>>());
                    for j in 0..n {
                        if want.0[j] > f64::NEG_INFINITY {
                            prop_assert_eq!(kernel.from[j], want.1[j], "destination {}", j);
                        }
                    }
                }
            }
        }
    }
}
