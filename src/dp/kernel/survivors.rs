//! The order in which a step compares the predecessors left after its threshold, shared by
//! the AVX2 and the AVX-512 step ([`super::step_avx2`]).

/// Runs `$consider!(i, compare)` on each predecessor i whose bit is set in `$survivors`, in the
/// step's order: the leader's word from the leader on and the deeper words, each rising, with
/// `_CMP_GT_OQ` (a deeper predecessor must beat the best), then the shallower ones falling with
/// `_CMP_GE_OQ` (a tie goes to the shallower). One traversal for the AVX2 and the AVX-512 step; a
/// macro, as `consider!` is, so the compares stay constants and the bests in registers.
macro_rules! visit_survivors {
    ($survivors:expr, $leader:expr, $consider:ident) => {{
        let (survivors, leader): (&[u64], usize) = ($survivors, $leader);
        let (word, shallower) = (leader / 64, (1u64 << (leader % 64)) - 1);
        for (w, &bits) in survivors.iter().enumerate().skip(word) {
            let mut bits = if w == word { bits & !shallower } else { bits };
            while bits != 0 {
                $consider!(w * 64 + bits.trailing_zeros() as usize, _CMP_GT_OQ);
                bits &= bits - 1;
            }
        }
        for (w, &bits) in survivors[..=word].iter().enumerate().rev() {
            let mut bits = if w == word { bits & shallower } else { bits };
            while bits != 0 {
                let last = 63 - bits.leading_zeros();
                $consider!(w * 64 + last as usize, _CMP_GE_OQ);
                bits &= !(1u64 << last);
            }
        }
    }};
}
