//! The results folder's own README.md, written with the tables and figures: what each file
//! holds.

/// What the results folder holds (its README.md, written with the rest).
pub(super) const FOLDER_README: &str = "# results

Written whole by `octcd reproduce --out DIR` (docs/cli.md, `reproduce`); a new run swaps in
its own set, removing only the files `.octcd-manifest.json` lists (docs/cli.md, \"Output
files\"). The numbers are the exact planner's (docs/model.md §8); P/m_t is in kW/kg (and W/kg),
the annual energy is scaled from the record's mean (docs/model.md §8.2).

| file | what it holds |
|---|---|
| `summary.md` | the cases, the Table II layout with the energy metrics, what was calibrated and what was found, the sensitivity, the single-variable co-designs, the methods compared on Cases III and IV, the certificates |
| `summary.json` | everything above, and every run's convergence history and the certificate's |
| `cases.csv` | one row per case: design, masses, power, P/m_t in kW/kg and W/kg, AEP, capacity factor, the planning gain over holding 50 m |
| `runs.csv` | one row per optimizer run: method, surrogate, design, exact values, inner solves, wall time |
| `history.csv` | one row per history point of every run: inner solves, wall time, best exact P/m_t |
| `sensitivity.csv` | the ±10% sweep of each variable, with the change of P/m_t against the base |
| `sensitivity.png`, `.svg` | that sweep's ends as a tornado on one axis, the largest change on top |
| `resource.png`, `.svg` | the current speed's 5–95% percentiles and mean at each depth, the operating band |
| `power_to_weight_hourly.png`, `.svg` | P/m_t per step of Case I, its speed, and what each later case changes |
| `depth_path.png`, `.svg` | the cases' depth paths over the current speed, identical ones in one panel |
| `convergence.png`, `.svg` | each method's gap to the best exact P/m_t against inner solves and wall time |
| `power_breakdown.png`, `.svg` | every case's mean generated power against its Pg and its two mean pumping terms, as bars, and the share of steps at Pg |
| `certify.png`, `.svg` | Case III's branch and bound: the gap against boxes (log) to its tolerance, the leaf boxes in (d, nu), and a zoom around the best design on each pair of its variables |
| `certify_case_iv.png`, `.svg` | the same for Case IV, the cable free: six pairs |
";
