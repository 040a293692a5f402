//! `summary.md` of a sweep: what was run, what became of the sites, the best sites, and how much
//! the optimal design varies across the region.

use std::fmt::Write;

use super::info::SweepInfo;
use super::record::{NOT_RUN, SiteRecord, SiteStatus};
use crate::codesign::VarSet;

/// The `n` co-designed sites of net power with the highest P/m_t, best first (ties in site
/// order).
pub fn best_sites(records: &[SiteRecord], n: usize) -> Vec<&SiteRecord> {
    let mut computed: Vec<&SiteRecord> =
        records.iter().filter(|r| r.status == SiteStatus::Computed).collect();
    computed.sort_by(|a, b| {
        let key = |r: &SiteRecord| r.power_to_weight_w_per_kg.unwrap_or(f64::NEG_INFINITY);
        key(b).total_cmp(&key(a)).then(a.site.cmp(&b.site))
    });
    computed.truncate(n);
    computed
}

/// The `p`-quantile (0 to 1) of sorted `values`, linear between order statistics.
fn quantile(sorted: &[f64], p: f64) -> f64 {
    let x = p * (sorted.len() - 1) as f64;
    let (i, f) = (x.floor() as usize, x - x.floor());
    let next = sorted.get(i + 1).copied().unwrap_or(sorted[i]);
    sorted[i] + f * (next - sorted[i])
}

/// A value as the tables show it: 4 significant digits.
fn shown(v: f64) -> String {
    if v == 0.0 || !v.is_finite() {
        return format!("{v}");
    }
    let digits = (3 - v.abs().log10().floor() as i32).max(0) as usize;
    format!("{v:.digits$}")
}

/// A latitude and longitude with their hemispheres.
pub fn place(lat_deg: f64, lon_deg: f64) -> String {
    let lon = (lon_deg + 180.0).rem_euclid(360.0) - 180.0;
    format!(
        "{:.2}°{} {:.2}°{}",
        lat_deg.abs(),
        if lat_deg < 0.0 { "S" } else { "N" },
        lon.abs(),
        if lon < 0.0 { "W" } else { "E" }
    )
}

/// The whole summary.
pub fn markdown(info: &SweepInfo, records: &[SiteRecord]) -> String {
    let mut s = String::new();
    let id = &info.identity;
    let _ = writeln!(s, "# octcd sweep\n");
    let _ = writeln!(s, "- data: {}", id.data);
    let _ = writeln!(
        s,
        "- grid: {} latitudes × {} longitudes",
        info.lats_deg.len(),
        info.lons_deg.len()
    );
    for (key, value) in &id.settings {
        let _ = writeln!(s, "- {key}: {value}");
    }
    let shards: Vec<String> = info.shards.iter().map(|s| s.to_string()).collect();
    let _ = writeln!(s, "- shards in this set: {}", shards.join(", "));
    let _ = writeln!(s, "- octcd {}", id.octcd_version);
    let solves: usize = records.iter().filter_map(|r| r.inner_solves).sum();
    let site_s: f64 = records.iter().map(|r| r.wall_s).sum();
    // A merge ran no site: its wall time is the shards' sum, on their own threads.
    let run = match info.threads {
        0 => format!("the shards' wall times sum to {:.1} s (a merge of their sets)", info.wall_s),
        threads => format!("this run's wall time {:.1} s on {threads} threads", info.wall_s),
    };
    let _ = writeln!(
        s,
        "- {} sites, {solves} inner solves, {:.1} s of site time; {run}{}\n",
        records.len(),
        site_s,
        match info.resumed_sites {
            0 => String::new(),
            n => format!(" ({n} sites read back from the journal)"),
        }
    );

    let _ = writeln!(s, "## The sites\n\n| status | sites |\n|---|---:|");
    for status in SiteStatus::ALL {
        let n = records.iter().filter(|r| r.status == status).count();
        let _ = writeln!(s, "| {} | {n} |", status.label());
    }
    let cells = info.lats_deg.len() * info.lons_deg.len();
    if records.len() < cells {
        let _ = writeln!(s, "| {} | {} |", NOT_RUN, cells - records.len());
    }
    let _ = writeln!(s);

    let free: VarSet = info.vars.parse().unwrap_or_else(|_| VarSet::paper());
    let best = best_sites(records, 10);
    if best.is_empty() {
        let _ = writeln!(s, "No site of this set was co-designed to a net power.");
        return s;
    }
    let _ = writeln!(s, "## The best sites, by P/m_t of the optimal design\n");
    let mut header = "| rank | site | P/m_t (W/kg) | gain over baseline (%) | planning gain (%) | speed at z_min (m/s) |".to_string();
    let mut rule = "|---:|---|---:|---:|---:|---:|".to_string();
    for var in free.vars() {
        header += &format!(" {} ({}) |", var.symbol(), var.unit());
        rule += "---:|";
    }
    let _ = writeln!(s, "{header}\n{rule}");
    let opt = |v: Option<f64>| v.map_or("–".to_string(), shown);
    for (k, r) in best.iter().enumerate() {
        let mut row = format!(
            "| {} | {} | {} | {} | {} | {} |",
            k + 1,
            place(r.lat_deg, r.lon_deg),
            opt(r.power_to_weight_w_per_kg),
            opt(r.gain_over_base_percent),
            opt(r.planning_gain_percent),
            opt(r.mean_speed_z_min_m_s)
        );
        for &var in free.vars() {
            row += &format!(" {} |", opt(r.design_value(var)));
        }
        let _ = writeln!(s, "{row}");
    }
    let _ = writeln!(s);

    let computed: Vec<&SiteRecord> =
        records.iter().filter(|r| r.status == SiteStatus::Computed).collect();
    let _ = writeln!(
        s,
        "## How much the optimal design varies across the {} co-designed sites of net power\n",
        computed.len()
    );
    let _ = writeln!(
        s,
        "| quantity | min | 5% | median | 95% | max | spread (95% − 5%) / median |\n|---|---:|---:|---:|---:|---:|---:|"
    );
    let column = |value: &dyn Fn(&SiteRecord) -> Option<f64>| -> Vec<f64> {
        computed.iter().filter_map(|r| value(r)).filter(|x| x.is_finite()).collect()
    };
    let mut rows: Vec<(String, Vec<f64>)> = vec![
        ("P/m_t (W/kg)".into(), column(&|r| r.power_to_weight_w_per_kg)),
        ("baseline P/m_t (W/kg)".into(), column(&|r| r.base_power_to_weight_w_per_kg)),
        ("gain over baseline (%)".into(), column(&|r| r.gain_over_base_percent)),
        ("planning gain (%)".into(), column(&|r| r.planning_gain_percent)),
    ];
    for &var in free.vars() {
        rows.push((var.label_with_unit(), column(&|r| r.design_value(var))));
    }
    if computed.iter().any(|r| r.certified_gap_percent.is_some()) {
        rows.push(("certified gap (%)".into(), column(&|r| r.certified_gap_percent)));
    }
    for (label, mut v) in rows {
        if v.is_empty() {
            continue;
        }
        v.sort_by(f64::total_cmp);
        let (q05, q50, q95) = (quantile(&v, 0.05), quantile(&v, 0.5), quantile(&v, 0.95));
        let spread = if q50 != 0.0 {
            format!("{:.1}%", 100.0 * (q95 - q05) / q50.abs())
        } else {
            "–".into()
        };
        let _ = writeln!(
            s,
            "| {label} | {} | {} | {} | {} | {} | {spread} |",
            shown(v[0]),
            shown(q05),
            shown(q50),
            shown(q95),
            shown(v[v.len() - 1])
        );
    }
    if let Some(converged) =
        computed.iter().filter_map(|r| r.certificate_converged).reduce(|a, b| a && b)
    {
        let stopped = computed.iter().filter(|r| r.certificate_converged == Some(false)).count();
        let _ = writeln!(
            s,
            "\nCertificates: {}.",
            if converged {
                "every one met its tolerance".to_string()
            } else {
                format!("{stopped} stopped by the box limit before their tolerance")
            }
        );
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sites_of_no_net_power_are_counted_but_not_ranked() {
        use crate::sweep::identity::{DataIdentity, Shard, SweepIdentity};
        let site = |k: usize, w_per_kg: f64, status: SiteStatus| {
            let mut r = SiteRecord::at(k, 0, k, 26.0, -79.9 + 0.04 * k as f64);
            r.status = status;
            r.power_to_weight_w_per_kg = Some(w_per_kg);
            let base = crate::model::Constants::default().base_design();
            r.design = Some(base.with(crate::model::DesignVar::GeneratorRating, 500.0 + k as f64));
            r
        };
        let records = [
            site(0, 0.5, SiteStatus::Computed),
            site(1, 0.4, SiteStatus::Computed),
            site(2, -0.001, SiteStatus::NoNetPower),
        ];
        let info = SweepInfo {
            identity: SweepIdentity {
                octcd_version: "0.1.0".into(),
                data: DataIdentity {
                    file: "r.nc".into(),
                    bytes: 1,
                    crc32: "0".into(),
                    velocity: "speed".into(),
                    grid: (1, 3),
                },
                settings: Default::default(),
                shard: Shard::WHOLE,
            },
            vars: "d,pg,nu".into(),
            lats_deg: vec![26.0],
            lons_deg: vec![-79.9, -79.86, -79.82],
            shards: vec![Shard::WHOLE],
            sites: 3,
            counts: Default::default(),
            wall_s: 1.0,
            threads: 2,
            resumed_sites: 0,
        };
        let text = markdown(&info, &records);
        assert!(text.contains("| no net power at the optimum | 1 |"), "{text}");
        assert!(text.contains("across the 2 co-designed sites of net power"), "{text}");
        assert!(text.contains("| P/m_t (W/kg) | 0.4000 |"), "{text}");
        assert!(!text.contains("-0.001"), "{text}");
        assert_eq!(best_sites(&records, 5).len(), 2);
        assert!(text.contains("this run's wall time 1.0 s on 2 threads"), "{text}");

        // Issue 31, item 11: a merged summary said "on 0 threads"; issue 30: it called the
        // other shards' sites "not in this set (other shards)" while the maps say "not in this
        // shard".
        let merged = SweepInfo { threads: 0, ..info.clone() };
        let text = markdown(&merged, &records);
        assert!(text.contains("the shards' wall times sum to 1.0 s (a merge"), "{text}");
        assert!(!text.contains("0 threads"), "{text}");
        let shard = SweepInfo { lons_deg: vec![-79.9, -79.86, -79.82, -79.78], ..info };
        let text = markdown(&shard, &records);
        assert!(text.contains("| not in this shard | 1 |"), "{text}");
    }

    #[test]
    fn quantiles_and_places() {
        let v = [1.0, 2.0, 3.0, 4.0, 5.0];
        assert_eq!(quantile(&v, 0.0), 1.0);
        assert_eq!(quantile(&v, 0.5), 3.0);
        assert_eq!(quantile(&v, 1.0), 5.0);
        assert!((quantile(&v, 0.05) - 1.2).abs() < 1e-12);
        assert_eq!(quantile(&[7.0], 0.95), 7.0);
        assert_eq!(place(26.09, -79.8), "26.09°N 79.80°W");
        assert_eq!(place(-3.5, 280.2), "3.50°S 79.80°W");
    }
}
