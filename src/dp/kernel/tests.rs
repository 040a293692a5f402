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

/// Every build of the kernel on one step's inputs against the plain recursion: the bests, and
/// the exact planners' values, back-pointers and "reached" flag, with the slew check and
/// without. `rows` holds per depth the value, speed and fill before, speed and fill now.
fn builds_equal_the_plain_recursion(
    rows: &[[f64; 5]],
    cd: &[f64],
    (hd, limit): (f64, f64),
    cells: &[(bool, f64)],
) -> Result<(), TestCaseError> {
    let column = |c: usize| rows.iter().map(|r| r[c]).collect::<Vec<f64>>();
    let (prev, speed_prev, fill_prev, speed, fill) =
        (column(0), column(1), column(2), column(3), column(4));
    let n = prev.len();
    let allowed: Vec<bool> = cells[..n].iter().map(|c| c.0).collect();
    let p_oct: Vec<f64> = cells[..n].iter().map(|c| c.1).collect();
    let bits = |x: &[f64]| x.iter().map(|b| b.to_bits()).collect::<Vec<u64>>();
    for build in builds() {
        let mut kernel = StepKernel::default();
        kernel.prepare(n, cd);
        kernel.build = build;
        for slew in [None, Some(limit)] {
            let want = plain(&prev, (&speed_prev, &fill_prev), (&speed, &fill), cd, (hd, slew));
            let (before, now) = ((&speed_prev[..], &fill_prev[..]), (&speed[..], &fill[..]));
            match slew {
                None => kernel.step::<false>(&prev, before, now, hd, limit),
                Some(_) => kernel.step::<true>(&prev, before, now, hd, limit),
            }
            prop_assert_eq!(bits(&kernel.best[..n]), bits(&want.0), "{:?}", build);
            let (mut values, mut back) = (vec![0.0; n], vec![7; n]);
            let finish = Finish {
                allowed: &allowed,
                p_oct_kw: &p_oct,
                values: &mut values,
                back: &mut back,
            };
            let reached = match slew {
                None => kernel.step_into::<false>(&prev, before, now, (hd, limit), finish),
                Some(_) => kernel.step_into::<true>(&prev, before, now, (hd, limit), finish),
            };
            let (mut want_values, mut want_back) = (vec![0.0; n], vec![7; n]);
            let want_reached = Finish {
                allowed: &allowed,
                p_oct_kw: &p_oct,
                values: &mut want_values,
                back: &mut want_back,
            }
            .scalar(&want.0, &want.1);
            prop_assert_eq!(bits(&values), bits(&want_values), "{:?}", build);
            prop_assert_eq!(&back, &want_back, "{:?}", build);
            prop_assert_eq!(reached, want_reached, "{:?}", build);
        }
    }
    Ok(())
}

proptest! {
    /// The kernels that skip predecessors below a group's threshold, in every build this
    /// processor runs (the baseline's, AVX2, AVX-512), give the plain recursion's values and
    /// predecessors exactly, with the slew check and without, where moves may gain (nothing
    /// skipped) and where they cannot; and the exact planners' values and back-pointers are
    /// those of the plain bests.
    #[test]
    fn skipping_kernels_equal_the_plain_recursion(
        (rows, cd, hd, limit) in step_inputs(),
        cells in prop::collection::vec((any::<bool>(), 0.0..30.0f64), 45),
    ) {
        builds_equal_the_plain_recursion(&rows, &cd, (hd, limit), &cells)?;
    }

    /// Bug guard for the deeper predecessors skipped at the threshold (`kept_around`): where
    /// every predecessor has the same value, as after steps out of the envelope (nothing
    /// harvested), and sometimes the speeds stay the same (so that holding and going deeper
    /// cost exactly 0 and the leader's candidates tie the others' everywhere), every build
    /// still gives the plain recursion's values and predecessors.
    #[test]
    fn flat_rows_of_values_give_the_plain_recursion(
        (mut rows, cd, hd, limit) in step_inputs(),
        value in prop_oneof![Just(0.0), -50.0..50.0f64, Just(1e6)],
        still in any::<bool>(),
        cells in prop::collection::vec((any::<bool>(), 0.0..30.0f64), 45),
    ) {
        for row in &mut rows {
            row[0] = value;
            if still {
                (row[3], row[4]) = (row[1], row[2]);
            }
        }
        builds_equal_the_plain_recursion(&rows, &cd, (hd, limit), &cells)?;
    }
}
