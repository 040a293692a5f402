//! The step of the forward recursion that the exact DP, the MPC and the certificate's bounding
//! DP share: for every destination depth j of step k, the best over predecessors i of
//! value_i - P_HD(i, j) - P_CD(i, j), and for the exact planners which i gives it.
//!
//! Written for the machine (README "Speed"): the destinations are taken four at a time
//! (`LANES`), each group's best values and predecessors held in registers while the loop runs
//! over the predecessors, so that the compiler turns the four candidates into vector
//! operations with no store in the loop. The move costs are transposed to `[from][to]` and
//! padded to whole groups once per grid. On x86-64 the same method is also written in AVX2
//! vectors of four destinations and in AVX-512 vectors of eight ([`avx512`]), the widest the
//! processor has chosen at run time.
//!
//! Every candidate is the expression of a plain scalar recursion, and a strictly greater one
//! replaces the best while i rises, so the values and the tie rule (the shallowest of equal
//! predecessors, docs/model.md §7) are exactly the scalar loop's.
//!
//! Most predecessors cannot give any destination its best, and are left out before their
//! candidates are formed (docs/model.md §7): a move never gains (its costs are at least 0),
//! so no candidate exceeds its predecessor's value, while every destination's best is at least
//! its candidate from the best predecessor, the leader. A block of destinations first forms
//! the leader's candidates; their smallest is the block's threshold, and a predecessor of a
//! lower value is skipped: it could neither win nor tie, so the values and predecessors are
//! unchanged. In AVX2 and AVX-512 the leader's candidates are the bests the others are compared
//! with (deeper predecessors first, rising, then shallower ones, falling, so that ties still go
//! to the shallowest, see `avx2_block`), so a deeper predecessor at the threshold is skipped too
//! (it would have to exceed a best; [`kept_around`]): after steps out of the envelope the
//! values can all be the same, and then no other predecessor is compared where each of the
//! leader's candidates is that value. The exact planners' step values and back-pointers
//! are written from the registers ([`Finish`]); where the slew limit cannot bind, the exact DP
//! runs its steps in one call ([`StepKernel::steps_into`]).

#[cfg(target_arch = "x86_64")]
#[macro_use]
mod survivors;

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
    /// Scratch: the predecessors other than the leader that a block of destinations does not
    /// skip, a bit each (bit i % 64 of word i / 64).
    survivors: Vec<u64>,
    /// Whether every P_CD is at least 0, which the skipping of predecessors needs (with P_HD
    /// per speed rise at least 0, checked per step).
    change_nonnegative: bool,
    /// The build this processor runs.
    build: Build,
}

/// The builds of the step: the baseline's, and on x86-64 those for AVX2 and AVX-512.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
#[cfg_attr(not(target_arch = "x86_64"), allow(dead_code))]
enum Build {
    #[default]
    Lanes,
    Avx2,
    Avx512,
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
        self.survivors.resize(depths.div_ceil(64), 0);
        self.change_nonnegative = change_pump_kw.iter().all(|&cd| cd >= 0.0);
        self.build = *builds().last().expect("the baseline runs everywhere");
    }

    /// The step into destinations of speeds `speed` and fill fractions `fill` from
    /// predecessors of values `prev`, speeds `speed_prev` and fill fractions `fill_prev`, with
    /// P_HD = `hold_kw_per_m_s` x the speed rise: fills `best` (the first `depths` entries; `from`
    /// is left as it was). With `SLEW`, moves whose fill changes by more than `slew_limit` are
    /// left out.
    #[inline]
    pub(crate) fn step<const SLEW: bool>(
        &mut self,
        prev: &[f64],
        before: (&[f64], &[f64]),
        now: (&[f64], &[f64]),
        hold_kw_per_m_s: f64,
        slew_limit: f64,
    ) {
        self.run::<SLEW, false>(prev, before, now, (hold_kw_per_m_s, slew_limit), None);
    }

    /// [`StepKernel::step`] for the exact planners, which keep the best predecessors: writes
    /// the step's values and back-pointers as [`Finish`] describes, and returns whether some
    /// cell of the step was reached (an allowed cell of value above -inf).
    #[inline]
    pub(crate) fn step_into<const SLEW: bool>(
        &mut self,
        prev: &[f64],
        before: (&[f64], &[f64]),
        now: (&[f64], &[f64]),
        (hold_kw_per_m_s, slew_limit): (f64, f64),
        finish: Finish<'_>,
    ) -> bool {
        self.run::<SLEW, true>(prev, before, now, (hold_kw_per_m_s, slew_limit), Some(finish))
    }

    /// [`StepKernel::step_into`] without the slew check, over consecutive steps, in one call
    /// (the exact DP where the slew limit cannot bind, docs/model.md §7): from the values `prev`
    /// of the step before the first, for the `back.len() / depths` steps whose P_HD speeds are
    /// the rows of `speed` after its first (the step before's), `allowed` and `p_oct_kw` their
    /// rows and `back` their back-pointer rows. The values go to `cur` and `prev` in turn: the
    /// last step's are in `cur` after an odd count of steps, in `prev` after an even one.
    pub(crate) fn steps_into(
        &mut self,
        (prev, cur): (&mut [f64], &mut [f64]),
        speed: &[f64],
        (allowed, p_oct_kw): (&[bool], &[f64]),
        back: &mut [u32],
        hold_kw_per_m_s: f64,
    ) {
        let rows = (prev, cur, speed, (allowed, p_oct_kw), back, hold_kw_per_m_s);
        match self.build {
            // SAFETY: `build` is one of `builds()`, which the processor runs.
            #[cfg(target_arch = "x86_64")]
            Build::Avx512 => unsafe { self.steps_avx512(rows) },
            #[cfg(target_arch = "x86_64")]
            Build::Avx2 => unsafe { self.steps_avx2(rows) },
            _ => self.steps(rows),
        }
    }

    /// [`StepKernel::steps_into`] in AVX-512.
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx512f,avx512vl")]
    fn steps_avx512(&mut self, rows: StepRows<'_>) {
        self.steps(rows);
    }

    /// [`StepKernel::steps_into`] in AVX2, the steps inlined into one loop.
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    fn steps_avx2(&mut self, rows: StepRows<'_>) {
        self.steps(rows);
    }

    /// The loop of [`StepKernel::steps_into`].
    #[inline(always)]
    fn steps(&mut self, (prev, cur, speed, (allowed, p_oct_kw), back, hd): StepRows<'_>) {
        let n = self.depths;
        let (mut prev, mut cur) = (prev, cur);
        for (s, back) in back.chunks_exact_mut(n).enumerate() {
            let (before, now) = (s * n..(s + 1) * n, (s + 1) * n..(s + 2) * n);
            let finish = Finish {
                allowed: &allowed[before.clone()],
                p_oct_kw: &p_oct_kw[before.clone()],
                values: cur,
                back,
            };
            self.run::<false, true>(
                prev,
                (&speed[before], &[]),
                (&speed[now], &[]),
                (hd, 0.0),
                Some(finish),
            );
            std::mem::swap(&mut prev, &mut cur);
        }
    }

    /// The step, with `TRACK` (and `finish`) or without.
    #[inline(always)]
    fn run<const SLEW: bool, const TRACK: bool>(
        &mut self,
        prev: &[f64],
        (speed_prev, fill_prev): (&[f64], &[f64]),
        (speed, fill): (&[f64], &[f64]),
        (hold_kw_per_m_s, slew_limit): (f64, f64),
        finish: Option<Finish<'_>>,
    ) -> bool {
        let n = self.depths;
        let fill = if SLEW { &fill[..n] } else { &speed[..n] };
        let rows = Rows {
            prev: &prev[..n],
            speed_prev: &speed_prev[..n],
            fill_prev: if SLEW { &fill_prev[..n] } else { &[] },
            speed: Lanes::new(&speed[..n], 0.0),
            fill: Lanes::new(fill, 0.0),
            change_from_kw: &self.change_from_kw,
            padded: self.padded,
            hold_kw_per_m_s,
            slew_limit,
            skips: self.change_nonnegative && hold_kw_per_m_s >= 0.0,
            ceiling: &self.ceiling,
        };
        let out =
            Out { best: &mut self.best, from: &mut self.from, survivors: &mut self.survivors };
        match self.build {
            // SAFETY: `build` is one of `builds()`, which the processor runs.
            #[cfg(target_arch = "x86_64")]
            Build::Avx512 => {
                return unsafe { avx512::step_avx512::<SLEW, TRACK>(&rows, out, finish) };
            }
            #[cfg(target_arch = "x86_64")]
            Build::Avx2 => return unsafe { step_avx2::<SLEW, TRACK>(&rows, out, finish) },
            _ => {}
        }
        step_lanes::<SLEW, TRACK>(&rows, &mut *out.best, &mut *out.from);
        finish.is_some_and(|finish| finish.scalar(&self.best, &self.from))
    }
}

/// The arguments of [`StepKernel::steps_into`].
type StepRows<'a> =
    (&'a mut [f64], &'a mut [f64], &'a [f64], (&'a [bool], &'a [f64]), &'a mut [u32], f64);

/// What the exact planners make of a step's bests (docs/model.md §7): the value of cell j,
/// best_j + g_j where the envelope rule allows the cell and -inf elsewhere, and its
/// back-pointer, the best predecessor where the cell is reached and 0 elsewhere. Rows of the
/// step's depths.
pub(crate) struct Finish<'a> {
    /// Whether the envelope rule allows each cell.
    pub(crate) allowed: &'a [bool],
    /// g_kj, kW.
    pub(crate) p_oct_kw: &'a [f64],
    /// The result: the cells' values.
    pub(crate) values: &'a mut [f64],
    /// The result: the cells' back-pointers.
    pub(crate) back: &'a mut [u32],
}

impl Finish<'_> {
    /// The values and back-pointers from the bests `best` and their predecessors `from`;
    /// whether some cell was reached.
    fn scalar(self, best: &[f64], from: &[u32]) -> bool {
        let mut reached = false;
        let cells = self.values.iter_mut().zip(self.back.iter_mut());
        let given = self.allowed.iter().zip(self.p_oct_kw).zip(best.iter().zip(from));
        for ((value, back), ((&allowed, &g), (&best, &from))) in cells.zip(given) {
            *value = if allowed { best + g } else { f64::NEG_INFINITY };
            let here = *value > f64::NEG_INFINITY;
            *back = if here { from } else { 0 };
            reached |= here;
        }
        reached
    }
}

/// A row of the destinations' values, read a group of [`LANES`] at a time: from the row, or
/// for a last group past its end, from `tail` (padded).
struct Lanes<'a, T> {
    row: &'a [T],
    tail: [T; LANES],
}

impl<'a, T: Copy> Lanes<'a, T> {
    /// The lanes of `row`, its last group padded with `pad`.
    #[inline(always)]
    fn new(row: &'a [T], pad: T) -> Lanes<'a, T> {
        let full = row.len() / LANES * LANES;
        Lanes { row, tail: std::array::from_fn(|l| row.get(full + l).copied().unwrap_or(pad)) }
    }

    /// The group of lanes from destination `at` (a multiple of [`LANES`]).
    #[inline(always)]
    fn at(&self, at: usize) -> &[T] {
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
    speed: Lanes<'a, f64>,
    fill: Lanes<'a, f64>,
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
    survivors: &'a mut [u64],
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

/// The builds of the kernel this processor runs, the fastest last.
fn builds() -> Vec<Build> {
    #[cfg(target_arch = "x86_64")]
    use std::arch::is_x86_feature_detected as has;
    #[cfg(target_arch = "x86_64")]
    let wide = [(has!("avx2"), Build::Avx2), (has!("avx512f") && has!("avx512vl"), Build::Avx512)];
    #[cfg(not(target_arch = "x86_64"))]
    let wide: [(bool, Build); 0] = [];
    std::iter::once(Build::Lanes).chain(wide.into_iter().filter(|w| w.0).map(|w| w.1)).collect()
}

/// The predecessors other than `leader` that a block of destinations compares, in word `w`
/// of their bits, from those at or above the threshold (`at_least`) and those above it
/// (`above`): a shallower one may tie a best and win it, a deeper one must exceed it (it is
/// compared after the leader, replacing only when strictly greater), so at the threshold it
/// can change nothing.
#[inline(always)]
fn kept_around(w: usize, leader: usize, at_least: u64, above: u64) -> u64 {
    let (word, bit) = (leader / 64, leader % 64);
    // Shallower: all of a word before the leader's, those below its bit in its word, none after.
    let shallower =
        [u64::MAX, (1u64 << bit) - 1, 0][usize::from(w >= word) + usize::from(w > word)];
    let deeper = !shallower & !(u64::from(w == word) << bit);
    (at_least & shallower) | (above & deeper)
}

/// [`step_lanes`] in AVX2 vectors, one group of four destinations per vector: the same
/// operations lane by lane (MAXPD(rise, 0) is `if rise > 0 { rise } else { 0 }`, a blend on a
/// strictly-greater mask is the scalar select), so the same values and predecessors. Up to
/// [`BLOCK`] groups run side by side over the predecessors, so that their chains of compare and
/// blend overlap instead of waiting on each other. With `finish` (and `TRACK`), the values
/// and back-pointers are written from the registers; returns whether a cell was reached.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
#[inline]
fn step_avx2<const SLEW: bool, const TRACK: bool>(
    rows: &Rows<'_>,
    out: Out<'_>,
    mut finish: Option<Finish<'_>>,
) -> bool {
    let groups = rows.padded / LANES;
    let leader = avx2_shallowest_best(rows.prev);
    let mut first = 0;
    let mut reached = false;
    while first < groups {
        let at = first * LANES;
        let block = Block { at, leader, best: &mut out.best[at..], finish: finish.as_mut() };
        let (done, any) = match groups - first {
            1 => avx2_block::<SLEW, TRACK, 1>(rows, block, out.survivors),
            2 => avx2_block::<SLEW, TRACK, 2>(rows, block, out.survivors),
            3 => avx2_block::<SLEW, TRACK, 3>(rows, block, out.survivors),
            4 => avx2_block::<SLEW, TRACK, 4>(rows, block, out.survivors),
            _ => avx2_block::<SLEW, TRACK, BLOCK>(rows, block, out.survivors),
        };
        first += done;
        reached |= any;
    }
    reached
}

/// One block of [`step_avx2`] (and of [`avx512`]'s step): its first destination, the step's leader (the shallowest
/// best predecessor, `None` when none is reached), and where its result goes: `best` from
/// destination `at` (without `finish`), or `finish`.
#[cfg(target_arch = "x86_64")]
struct Block<'a, 'f> {
    at: usize,
    leader: Option<usize>,
    best: &'a mut [f64],
    finish: Option<&'a mut Finish<'f>>,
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

/// `G` groups of [`step_avx2`] from destination `block.at`; returns `G` and whether a cell
/// of the block was reached (with `finish`; else false).
///
/// Each group's best starts as the leader's candidates (with the leader as predecessor), and
/// the other predecessors left after the threshold are then compared with it: the deeper ones
/// in rising order, replacing the best when strictly greater, then the shallower ones in
/// falling order, replacing it when greater or equal. Each of the three passes leaves the
/// shallowest of its best predecessors, so the result is the plain recursion's, with the
/// shallowest of equal predecessors. On the synthetic Florida Current the leader is most
/// often the only predecessor left, and then the best is its candidates alone.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
fn avx2_block<const SLEW: bool, const TRACK: bool, const G: usize>(
    rows: &Rows<'_>,
    block: Block<'_, '_>,
    survivors: &mut [u64],
) -> (usize, bool) {
    use std::arch::x86_64::{
        __m256d, _CMP_GE_OQ, _CMP_GT_OQ, _CMP_NEQ_OQ, _mm_cvtsi32_si128, _mm_loadu_si32,
        _mm_min_pd, _mm_min_sd, _mm_storeu_si128, _mm_unpackhi_pd, _mm256_add_pd, _mm256_and_pd,
        _mm256_andnot_pd, _mm256_blendv_pd, _mm256_castpd256_pd128, _mm256_castsi256_pd,
        _mm256_cmp_pd, _mm256_cvtepu8_epi64, _mm256_cvttpd_epi32, _mm256_extractf128_pd,
        _mm256_loadu_pd, _mm256_max_pd, _mm256_min_pd, _mm256_movemask_pd, _mm256_mul_pd,
        _mm256_or_pd, _mm256_set1_pd, _mm256_setzero_pd, _mm256_slli_epi64, _mm256_storeu_pd,
        _mm256_sub_pd,
    };
    const _: () = assert!(LANES == 4, "one AVX2 vector of f64 per group");
    let Block { at, leader, best, finish } = block;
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
    // The leader's candidates start the bests; where moves never gain, their smallest is the
    // threshold (the padding lanes lifted to +inf by the ceiling).
    let (mut top, mut arg, threshold) = match leader {
        Some(i) => {
            let p = _mm256_set1_pd(rows.prev[i]);
            let top: [__m256d; G] = std::array::from_fn(|g| candidates(g, i, p));
            let mut low = _mm256_set1_pd(f64::INFINITY);
            for (g, &top) in top.iter().enumerate() {
                let ceiling = load(&rows.ceiling[at + g * LANES..]);
                low = _mm256_min_pd(low, _mm256_max_pd(top, ceiling));
            }
            let half = _mm_min_pd(_mm256_castpd256_pd128(low), _mm256_extractf128_pd::<1>(low));
            let low =
                std::arch::x86_64::_mm_cvtsd_f64(_mm_min_sd(half, _mm_unpackhi_pd(half, half)));
            let threshold = if rows.skips { low } else { f64::NEG_INFINITY };
            (top, [_mm256_set1_pd(i as f64); G], threshold)
        }
        None => ([nothing; G], [zero; G], f64::NEG_INFINITY),
    };
    // The other predecessors left, a bit each ([`kept_around`]), gathered four at a time by
    // vector compares (the bound lifted to the lowest finite value drops the unreached).
    let leader = leader.unwrap_or(0);
    let low = threshold.max(f64::MIN);
    let mut left = 0;
    for (w, (word, values)) in survivors.iter_mut().zip(rows.prev.chunks(64)).enumerate() {
        let groups = values.chunks_exact(LANES);
        let full = values.len() - groups.remainder().len();
        let (mut at_least, mut above) = (0u64, 0u64);
        for (l, &p) in (full..).zip(groups.remainder()) {
            at_least |= u64::from(p >= low) << l;
            above |= u64::from(p > threshold) << l;
        }
        for (first, lanes) in groups.enumerate() {
            let (p, shift) = (load(lanes), first * LANES);
            let kept = _mm256_cmp_pd::<_CMP_GE_OQ>(p, _mm256_set1_pd(low));
            at_least |= u64::from(_mm256_movemask_pd(kept) as u32) << shift;
            let kept = _mm256_cmp_pd::<_CMP_GT_OQ>(p, _mm256_set1_pd(threshold));
            above |= u64::from(_mm256_movemask_pd(kept) as u32) << shift;
        }
        *word = kept_around(w, leader, at_least, above);
        left |= *word;
    }
    // Predecessor i against the bests, replacing them where `$better` (a compare) holds: a
    // macro, so that the compare is a constant and the bests stay in registers.
    macro_rules! consider {
        ($i:expr, $better:ident) => {{
            let i = $i as usize;
            let (p, index) = (_mm256_set1_pd(rows.prev[i]), _mm256_set1_pd(i as f64));
            for g in 0..G {
                let candidate = candidates(g, i, p);
                let better = _mm256_cmp_pd::<$better>(candidate, top[g]);
                top[g] = _mm256_blendv_pd(top[g], candidate, better);
                if TRACK {
                    arg[g] = _mm256_blendv_pd(arg[g], index, better);
                }
            }
        }};
    }
    if left != 0 {
        visit_survivors!(&survivors[..], leader, consider);
    }
    let Some(finish) = finish.filter(|_| TRACK) else {
        for (g, &top) in top.iter().enumerate() {
            // SAFETY: see above; `best` holds the block's G * LANES entries (it is padded).
            unsafe { _mm256_storeu_pd(best[g * LANES..(g + 1) * LANES].as_mut_ptr(), top) };
        }
        return (G, false);
    };
    // The block's destinations: its whole groups of LANES, then the part of one past them.
    let end = finish.values.len().min(at + G * LANES);
    let (values, back) = (&mut finish.values[at..end], &mut finish.back[at..end]);
    let (allowed, p_oct) = (&finish.allowed[at..end], &finish.p_oct_kw[at..end]);
    let whole = values.len() / LANES;
    // The values and back-pointers of the bests `top` of predecessors `arg` into cells of
    // allowed flags `flags` (bytes 0 or 1) and g_kj `g_kj`; and whether they are reached.
    let finished = |top, arg, flags, g_kj| {
        // The flags in the lanes' top bits, the bits a blend reads.
        let allowed = _mm256_castsi256_pd(_mm256_slli_epi64::<63>(_mm256_cvtepu8_epi64(flags)));
        let value = _mm256_blendv_pd(nothing, _mm256_add_pd(top, g_kj), allowed);
        let here = _mm256_cmp_pd::<_CMP_NEQ_OQ>(value, nothing);
        // The indices are exact in f64 and below 2^31 (a depth); 0 where no cell is reached.
        (value, _mm256_cvttpd_epi32(_mm256_and_pd(arg, here)), here)
    };
    let mut reached = zero;
    for g in 0..whole.min(G) {
        let lanes = g * LANES..(g + 1) * LANES;
        // SAFETY: the four bytes of the four flags; see above.
        let flags = unsafe { _mm_loadu_si32(allowed[lanes.clone()].as_ptr().cast()) };
        let (value, from, here) = finished(top[g], arg[g], flags, load(&p_oct[lanes.clone()]));
        reached = _mm256_or_pd(reached, here);
        // SAFETY: see above; the four 32-bit integers fill the LANES entries of `back`.
        unsafe {
            _mm256_storeu_pd(values[lanes.clone()].as_mut_ptr(), value);
            _mm_storeu_si128(back[lanes].as_mut_ptr().cast(), from);
        }
    }
    if whole < G && values.len() > whole * LANES {
        let j = whole * LANES;
        let pick =
            |best: &[__m256d; G]| (0..G).fold(best[0], |v, g| if g == whole { best[g] } else { v });
        let (top, arg) = (pick(&top), pick(&arg));
        let flags = allowed[j..].iter().rev().fold(0, |bits, &a| bits << 8 | i32::from(a));
        let g_kj: [f64; LANES] = std::array::from_fn(|l| p_oct.get(j + l).copied().unwrap_or(0.0));
        let (value, from, here) = finished(top, arg, _mm_cvtsi32_si128(flags), load(&g_kj));
        reached = _mm256_or_pd(reached, here);
        let (mut four, mut froms) = ([0.0; LANES], [0u32; LANES]);
        // SAFETY: see above; the arrays hold LANES entries, which the four 32-bit integers fill.
        unsafe {
            _mm256_storeu_pd(four.as_mut_ptr(), value);
            _mm_storeu_si128(froms.as_mut_ptr().cast(), from);
        }
        let cells = values[j..].iter_mut().zip(&mut back[j..]);
        for ((value, back), (&v, &b)) in cells.zip(four.iter().zip(&froms)) {
            (*value, *back) = (v, b);
        }
    }
    (G, _mm256_movemask_pd(reached) != 0)
}

/// The step, four destinations at a time, each group's best in registers over all
/// predecessors. The predecessor is carried as an f64 (exact for any depth index), so that it
/// is selected with the same mask as the value.
#[inline(always)]
fn step_lanes<const SLEW: bool, const TRACK: bool>(
    rows: &Rows<'_>,
    best: &mut [f64],
    from: &mut [u32],
) {
    let leader = if rows.skips { Some(shallowest_best(rows.prev)) } else { None };
    let leader = leader.filter(|&i| rows.prev[i] > f64::NEG_INFINITY);
    let hd = rows.hold_kw_per_m_s;
    // Without the slew check the fill fractions are not read: any row of the right length
    // stands in for them.
    let fill_prev = if SLEW { rows.fill_prev } else { rows.speed_prev };
    let groups = best.chunks_exact_mut(LANES).zip(from.chunks_exact_mut(LANES));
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

#[cfg(target_arch = "x86_64")]
mod avx512;
#[cfg(test)]
mod tests;
