//! The two smoothing kernels shared by the smoothed relaxation and the soft DP (docs/model.md §7): a
//! smooth minimum for the generator cap and a smooth ramp for the upper fill mask. Both are C¹
//! and equal their hard counterparts outside a band of the given width; a width of 0 gives the
//! hard function itself (min and the 0/1 mask), which is how the soft DP's exact limit is tested.

/// Quadratic-blend smooth minimum of `x` and `cap` with width `mu` >= 0, and its partial
/// derivative with respect to `x` (the one with respect to `cap` is 1 minus it).
///
/// Equal to min(x, cap) when |x - cap| >= mu; otherwise min - mu h²/4 with h = 1 - |x - cap|/mu,
/// at most mu/4 below the minimum. C¹: the weight on the smaller argument is 1 - h/2, on the
/// larger h/2, both 1/2 at x = cap. With mu = 0 it is min(x, cap), derivative 1 below the cap
/// and 0 at or above it.
pub fn smooth_min(x: f64, cap: f64, mu: f64) -> (f64, f64) {
    let gap = (x - cap).abs();
    if gap >= mu {
        return if x < cap { (x, 1.0) } else { (cap, 0.0) };
    }
    let h = 1.0 - gap / mu;
    let value = x.min(cap) - mu * h * h / 4.0;
    (value, if x < cap { 1.0 - h / 2.0 } else { h / 2.0 })
}

/// The smooth cell factor of a fill margin `margin` (>= 0 where the cell is feasible) with width
/// `tau` >= 0, and its derivative with respect to the margin.
///
/// 1 for margin >= 0, 0 for margin <= -tau, and the cubic smoothstep 1 - 3t² + 2t³,
/// t = -margin/tau, in between: C¹, nondecreasing, and equal to the hard mask outside the band
/// (-tau, 0), so it converges to it pointwise (including at margin = 0) as tau goes to 0. With
/// tau = 0 it is the hard mask.
pub fn fill_ramp(margin: f64, tau: f64) -> (f64, f64) {
    if margin >= 0.0 {
        return (1.0, 0.0);
    }
    if margin <= -tau {
        return (0.0, 0.0);
    }
    let t = -margin / tau;
    (1.0 - t * t * (3.0 - 2.0 * t), 6.0 * t * (1.0 - t) / tau)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Central differences of the two smoothing kernels against their analytic derivatives,
    /// across the blend bands and at their edges.
    #[test]
    fn kernels_are_c1_with_the_stated_derivatives() {
        let h = 1e-6;
        for x in [-3.0, -1.0, -0.5, -0.1, 0.0, 0.3, 0.99, 1.0, 2.0].map(|t: f64| 100.0 + 4.0 * t) {
            let (_, d) = smooth_min(x, 100.0, 4.0);
            let fd =
                (smooth_min(x + h, 100.0, 4.0).0 - smooth_min(x - h, 100.0, 4.0).0) / (2.0 * h);
            assert!((d - fd).abs() < 1e-6, "smooth_min'({x}) = {d}, fd {fd}");
            let fd_cap =
                (smooth_min(x, 100.0 + h, 4.0).0 - smooth_min(x, 100.0 - h, 4.0).0) / (2.0 * h);
            assert!((1.0 - d - fd_cap).abs() < 1e-6);
            let (v, _) = smooth_min(x, 100.0, 4.0);
            assert!(v <= x.min(100.0) && v >= x.min(100.0) - 1.0, "at most mu/4 below");
        }
        assert_eq!(smooth_min(90.0, 100.0, 4.0), (90.0, 1.0));
        assert_eq!(smooth_min(110.0, 100.0, 4.0), (100.0, 0.0));
        assert_eq!(smooth_min(100.0, 100.0, 4.0), (99.0, 0.5));
        for m in [-0.03, -0.02, -0.015, -0.01, -0.001, 0.0, 0.01] {
            let (_, d) = fill_ramp(m, 0.02);
            let fd =
                (fill_ramp(m + h * 1e-2, 0.02).0 - fill_ramp(m - h * 1e-2, 0.02).0) / (2e-2 * h);
            assert!((d - fd).abs() < 1e-4, "ramp'({m}) = {d}, fd {fd}");
        }
        assert_eq!(fill_ramp(0.0, 0.02), (1.0, 0.0));
        assert_eq!(fill_ramp(-0.02, 0.02), (0.0, 0.0));
        assert!((fill_ramp(-0.01, 0.02).0 - 0.5).abs() < 1e-12);
    }

    #[test]
    fn zero_width_is_the_hard_function() {
        assert_eq!(smooth_min(90.0, 100.0, 0.0), (90.0, 1.0));
        assert_eq!(smooth_min(100.0, 100.0, 0.0), (100.0, 0.0));
        assert_eq!(smooth_min(120.0, 100.0, 0.0), (100.0, 0.0));
        assert_eq!(fill_ramp(0.0, 0.0), (1.0, 0.0));
        assert_eq!(fill_ramp(1e-12, 0.0), (1.0, 0.0));
        assert_eq!(fill_ramp(-1e-12, 0.0), (0.0, 0.0));
    }
}
