//! The soft DP's inner sums over one cell's moves (module docs of [`super`], "Numerics"): the
//! factored kernel's [`dot_min`] and the expected rises' [`rise`], each with four partial sums
//! so that it vectorizes, and an AVX2 build of each with the same operations lane by lane, so
//! the same values bit for bit. The passes pick the AVX2 build where [`wide_available`].

/// Whether the AVX2 builds of the passes can run here.
pub(super) fn wide_available() -> bool {
    #[cfg(target_arch = "x86_64")]
    {
        std::arch::is_x86_feature_detected!("avx2")
    }
    #[cfg(not(target_arch = "x86_64"))]
    {
        false
    }
}

/// One destination cell j of a factored transition, for [`rise`]: its row D_j. of the change
/// factors, E_j, what it holds (backward value times own weight) and its speed.
pub(super) struct RiseInto<'r> {
    pub(super) change: &'r [f64],
    pub(super) factor: f64,
    pub(super) weight: f64,
    pub(super) speed_m_s: f64,
}

/// [`rise`], in AVX2 where `WIDE` (the passes' AVX2 builds).
#[inline(always)]
pub(super) fn rise_in<const WIDE: bool>(
    into: &RiseInto<'_>,
    from: &[f64],
    from_factor: &[f64],
    from_speed_m_s: &[f64],
) -> (f64, f64) {
    #[cfg(target_arch = "x86_64")]
    if WIDE {
        // SAFETY: `WIDE` is set only by the passes' AVX2 builds, which run only where the
        // processor reports AVX2.
        return unsafe { rise_avx2(into, from, from_factor, from_speed_m_s) };
    }
    rise(into, from, from_factor, from_speed_m_s)
}

/// The pair weights p_i = a_i b D_ji min(1, E_j F_i) of the moves into one cell j of a factored
/// transition, from cells holding a_i with factors F_i and speeds v_i: their sum and the sum of
/// p_i max(v_j - v_i, 0). Four partial sums of each, so the loop vectorizes.
#[inline]
fn rise(
    into: &RiseInto<'_>,
    from: &[f64],
    from_factor: &[f64],
    from_speed_m_s: &[f64],
) -> (f64, f64) {
    let (mut mass, mut rise) = ([0.0; 4], [0.0; 4]);
    let chunks = into
        .change
        .chunks_exact(4)
        .zip(from.chunks_exact(4))
        .zip(from_factor.chunks_exact(4).zip(from_speed_m_s.chunks_exact(4)));
    for ((d, a), (f, v)) in chunks {
        for l in 0..4 {
            let (p, r) = rise_term(into, d[l], a[l], f[l], v[l]);
            mass[l] += p;
            rise[l] += r;
        }
    }
    rise_finish((mass, rise), into, from, from_factor, from_speed_m_s)
}

/// One move's pair weight in [`rise`], p = a b D min(1, E F), and p max(v_j - v, 0).
#[inline(always)]
fn rise_term(into: &RiseInto<'_>, d: f64, a: f64, f: f64, v: f64) -> (f64, f64) {
    let scale = into.factor * f;
    let p = a * into.weight * d * if scale < 1.0 { scale } else { 1.0 };
    let up = into.speed_m_s - v;
    (p, p * if up > 0.0 { up } else { 0.0 })
}

/// [`rise`]'s four partial sums of each kind added in their fixed order, then the moves past
/// the last whole group of four: one ending for the portable and the AVX2 build.
#[inline(always)]
fn rise_finish(
    (mass, rise): ([f64; 4], [f64; 4]),
    into: &RiseInto<'_>,
    from: &[f64],
    from_factor: &[f64],
    from_speed_m_s: &[f64],
) -> (f64, f64) {
    let tail = from.len() / 4 * 4;
    let mut total =
        ((mass[0] + mass[1]) + (mass[2] + mass[3]), (rise[0] + rise[1]) + (rise[2] + rise[3]));
    for i in tail..from.len() {
        let (p, r) = rise_term(into, into.change[i], from[i], from_factor[i], from_speed_m_s[i]);
        total.0 += p;
        total.1 += r;
    }
    total
}

/// [`rise`] with its partial sums in AVX2 vectors: the same operations in the same order lane by
/// lane (MINPD(x, 1) is `if x < 1 { x } else { 1 }`, MAXPD(x, 0) `if x > 0 { x } else { 0 }`,
/// no FMA), so the same sums.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
#[inline]
fn rise_avx2(
    into: &RiseInto<'_>,
    from: &[f64],
    from_factor: &[f64],
    from_speed_m_s: &[f64],
) -> (f64, f64) {
    use std::arch::x86_64::*;
    let (e, b, v_j) =
        (_mm256_set1_pd(into.factor), _mm256_set1_pd(into.weight), _mm256_set1_pd(into.speed_m_s));
    let (one, zero) = (_mm256_set1_pd(1.0), _mm256_setzero_pd());
    let (mut mass, mut rise) = (zero, zero);
    let chunks = into
        .change
        .chunks_exact(4)
        .zip(from.chunks_exact(4))
        .zip(from_factor.chunks_exact(4).zip(from_speed_m_s.chunks_exact(4)));
    for ((d, a), (f, v)) in chunks {
        // SAFETY: each chunk holds exactly four f64; unaligned loads.
        let (d, a, f, v) = unsafe {
            (
                _mm256_loadu_pd(d.as_ptr()),
                _mm256_loadu_pd(a.as_ptr()),
                _mm256_loadu_pd(f.as_ptr()),
                _mm256_loadu_pd(v.as_ptr()),
            )
        };
        let scale = _mm256_min_pd(_mm256_mul_pd(e, f), one);
        let p = _mm256_mul_pd(_mm256_mul_pd(_mm256_mul_pd(a, b), d), scale);
        let up = _mm256_max_pd(_mm256_sub_pd(v_j, v), zero);
        mass = _mm256_add_pd(mass, p);
        rise = _mm256_add_pd(rise, _mm256_mul_pd(p, up));
    }
    let (mut m, mut r) = ([0.0; 4], [0.0; 4]);
    // SAFETY: `m` and `r` hold four f64 each.
    unsafe {
        _mm256_storeu_pd(m.as_mut_ptr(), mass);
        _mm256_storeu_pd(r.as_mut_ptr(), rise);
    }
    rise_finish((m, r), into, from, from_factor, from_speed_m_s)
}

/// [`dot_min`], in AVX2 where `WIDE` (the passes' AVX2 builds).
#[inline(always)]
pub(super) fn dot_min_in<const WIDE: bool>(
    weights: &[f64],
    factor: f64,
    scaled: &[f64],
    plain: &[f64],
) -> f64 {
    #[cfg(target_arch = "x86_64")]
    if WIDE {
        // SAFETY: `WIDE` is set only by the passes' AVX2 builds, which run only where the
        // processor reports AVX2.
        return unsafe { dot_min_avx2(weights, factor, scaled, plain) };
    }
    dot_min(weights, factor, scaled, plain)
}

/// [`dot_min`] with its four partial sums in one AVX2 vector: the same operations in the same
/// order lane by lane (MINPD(a, b) is `if a < b { a } else { b }`, no FMA), so the same value.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
#[inline]
fn dot_min_avx2(weights: &[f64], factor: f64, scaled: &[f64], plain: &[f64]) -> f64 {
    use std::arch::x86_64::*;
    let f = _mm256_set1_pd(factor);
    let mut sums = _mm256_setzero_pd();
    let chunks = weights.chunks_exact(4).zip(scaled.chunks_exact(4)).zip(plain.chunks_exact(4));
    for ((w, s), p) in chunks {
        // SAFETY: each chunk holds exactly four f64; unaligned loads.
        let (w, s, p) = unsafe {
            (_mm256_loadu_pd(w.as_ptr()), _mm256_loadu_pd(s.as_ptr()), _mm256_loadu_pd(p.as_ptr()))
        };
        sums = _mm256_add_pd(sums, _mm256_mul_pd(w, _mm256_min_pd(_mm256_mul_pd(f, s), p)));
    }
    let mut lanes = [0.0; 4];
    // SAFETY: `lanes` holds four f64.
    unsafe { _mm256_storeu_pd(lanes.as_mut_ptr(), sums) };
    dot_min_finish(lanes, weights, factor, scaled, plain)
}

/// sum_i weights_i min(factor scaled_i, plain_i): the factored kernel's sum over one cell's
/// moves (module docs), with scaled_i = plain_i F_i, so min(factor scaled_i, plain_i) =
/// plain_i min(1, E F_i). Four partial sums, so the loop vectorizes.
#[inline]
fn dot_min(weights: &[f64], factor: f64, scaled: &[f64], plain: &[f64]) -> f64 {
    let mut sums = [0.0; 4];
    let chunks = weights.chunks_exact(4).zip(scaled.chunks_exact(4)).zip(plain.chunks_exact(4));
    for ((w, s), p) in chunks {
        for l in 0..4 {
            sums[l] += dot_term(w[l], factor, s[l], p[l]);
        }
    }
    dot_min_finish(sums, weights, factor, scaled, plain)
}

/// One move's term in [`dot_min`]: w min(factor s, p).
#[inline(always)]
fn dot_term(w: f64, factor: f64, s: f64, p: f64) -> f64 {
    let hd = factor * s;
    w * if hd < p { hd } else { p }
}

/// [`dot_min`]'s four partial sums added in their fixed order, then the moves past the last
/// whole group of four: one ending for the portable and the AVX2 build.
#[inline(always)]
fn dot_min_finish(
    sums: [f64; 4],
    weights: &[f64],
    factor: f64,
    scaled: &[f64],
    plain: &[f64],
) -> f64 {
    let tail = weights.len() / 4 * 4;
    let mut total = (sums[0] + sums[1]) + (sums[2] + sums[3]);
    for ((&w, &s), &p) in weights[tail..].iter().zip(&scaled[tail..]).zip(&plain[tail..]) {
        total += dot_term(w, factor, s, p);
    }
    total
}
