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
    pub(crate) from: Vec<u64>,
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
        };
        #[cfg(target_arch = "x86_64")]
        if self.wide {
            // SAFETY: `wide` is set only where the processor reports AVX2 (`wide_available`).
            unsafe { step_avx2::<SLEW, TRACK>(&rows, &mut self.best, &mut self.from) };
            return;
        }
        step_lanes::<SLEW, TRACK>(&rows, &mut self.best, &mut self.from);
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
fn step_avx2<const SLEW: bool, const TRACK: bool>(
    rows: &Rows<'_>,
    best: &mut [f64],
    from: &mut [u64],
) {
    let groups = rows.padded / LANES;
    let mut first = 0;
    while first < groups {
        let at = first * LANES;
        let (best, from) = (&mut best[at..], &mut from[at..]);
        first += match groups - first {
            1 => avx2_block::<SLEW, TRACK, 1>(rows, at, best, from),
            2 => avx2_block::<SLEW, TRACK, 2>(rows, at, best, from),
            3 => avx2_block::<SLEW, TRACK, 3>(rows, at, best, from),
            4 => avx2_block::<SLEW, TRACK, 4>(rows, at, best, from),
            _ => avx2_block::<SLEW, TRACK, BLOCK>(rows, at, best, from),
        };
    }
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
    rows: &Rows<'_>,
    at: usize,
    best: &mut [f64],
    from: &mut [u64],
) -> usize {
    use std::arch::x86_64::{
        __m256d, _CMP_GT_OQ, _mm256_andnot_pd, _mm256_blendv_pd, _mm256_cmp_pd, _mm256_loadu_pd,
        _mm256_max_pd, _mm256_mul_pd, _mm256_set1_pd, _mm256_setzero_pd, _mm256_storeu_pd,
        _mm256_sub_pd,
    };
    const _: () = assert!(LANES == 4, "one AVX2 vector of f64 per group");
    let width = G * LANES;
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
    let predecessors = rows.prev.iter().zip(rows.speed_prev).zip(fill_prev);
    for (i, (((&p, &v_i), &b_i), cd_row)) in
        predecessors.zip(rows.change_from_kw.chunks_exact(rows.padded)).enumerate()
    {
        if p == f64::NEG_INFINITY {
            continue; // not reached: no candidate from here
        }
        let cd_row = &cd_row[at..at + width];
        let (p, v_i, b_i, index) =
            (_mm256_set1_pd(p), _mm256_set1_pd(v_i), _mm256_set1_pd(b_i), _mm256_set1_pd(i as f64));
        for g in 0..G {
            let cd = load(&cd_row[g * LANES..]);
            let rise = _mm256_max_pd(_mm256_sub_pd(v[g], v_i), zero);
            let mut candidate = _mm256_sub_pd(_mm256_sub_pd(p, _mm256_mul_pd(hd, rise)), cd);
            if SLEW {
                let change = _mm256_andnot_pd(sign, _mm256_sub_pd(b[g], b_i));
                let beyond = _mm256_cmp_pd::<_CMP_GT_OQ>(change, limit);
                candidate = _mm256_blendv_pd(candidate, nothing, beyond);
            }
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
            let mut index = [0.0; LANES];
            // SAFETY: see above; `index` has LANES entries.
            unsafe { _mm256_storeu_pd(index.as_mut_ptr(), arg[g]) };
            for (f, &a) in from[lanes].iter_mut().zip(&index) {
                *f = a as u64;
            }
        }
    }
    G
}

/// The step, four destinations at a time, each group's best in registers over all
/// predecessors. The predecessor is carried as an f64 (exact for any depth index), so that it
/// is selected with the same mask as the value.
#[inline(always)]
fn step_lanes<const SLEW: bool, const TRACK: bool>(
    rows: &Rows<'_>,
    best: &mut [f64],
    from: &mut [u64],
) {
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
        let predecessors = rows.prev.iter().zip(rows.speed_prev).zip(fill_prev);
        for (i, (((&p, &v_i), &b_i), cd_row)) in
            predecessors.zip(rows.change_from_kw.chunks_exact(rows.padded)).enumerate()
        {
            if p == f64::NEG_INFINITY {
                continue; // not reached: no candidate from here
            }
            let cd = &cd_row[at..at + LANES];
            let index = i as f64;
            for l in 0..LANES {
                let rise = v[l] - v_i;
                let mut candidate = p - hd * if rise > 0.0 { rise } else { 0.0 } - cd[l];
                if SLEW && (b[l] - b_i).abs() > rows.slew_limit {
                    candidate = f64::NEG_INFINITY;
                }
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
                *f = a as u64;
            }
        }
    }
}
