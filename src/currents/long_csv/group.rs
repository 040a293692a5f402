//! The rows of a long CSV grouped into profiles by time: as they come when they are in (time,
//! depth) order, else read again, sorted, refused if a (time, depth) repeats, and grouped; the
//! bins are every depth the file names, NaN where a time lacks one.

use std::collections::HashMap;

use super::at;
use super::rows::{RowReader, RowValues, Times};
use crate::currents::CurrentsError;
use crate::field::MAX_CELLS;
use crate::input::echo;

/// The rows grouped by time and depth.
#[derive(Debug)]
pub(super) struct Grouped {
    pub(super) times_h: Vec<f64>,
    /// One per time, as first written.
    pub(super) labels: Vec<String>,
    /// Every depth of the file, increasing.
    pub(super) bins_m: Vec<f64>,
    /// Row-major `[time * bins + bin]`, NaN where missing.
    pub(super) speed_m_s: Vec<f64>,
    /// Whether the rows came in (time, depth) order.
    pub(super) in_order: bool,
}

/// Pushes `x` onto `v`, growing it by doubling but never past `max` values.
pub(super) fn push_bounded<T>(v: &mut Vec<T>, x: T, max: usize) {
    if v.len() == v.capacity() {
        let extra = v.capacity().max(1024).min(max.saturating_sub(v.len()).max(1));
        v.reserve_exact(extra);
    }
    v.push(x);
}

/// The label of a time as written.
pub(super) fn label(text: &[u8]) -> String {
    std::str::from_utf8(text).unwrap_or("").to_string()
}

/// Reads the rows if they come in (time, depth) order (strictly: a repeated (time, depth) is
/// out of order, for [`read_any_order`] to name), grouping them as they come; `None` at the
/// first row out of order. `text_bytes` sizes the first allocation.
pub(super) fn read_in_order(
    rows: &mut RowReader<'_, '_>,
    times: &mut Times,
    text_bytes: usize,
) -> Result<Option<Grouped>, CurrentsError> {
    let (name, header, max_rows) = (rows.name, rows.header, rows.max_rows);
    // Rows are about 24 bytes or more of text.
    let capacity = (text_bytes / 24).min(max_rows);
    let mut speeds: Vec<f64> = Vec::with_capacity(capacity);
    let (mut times_h, mut labels, mut starts) = (Vec::new(), Vec::new(), Vec::new());
    // The depths of the first time; while every time has exactly these, no depth is kept per
    // row.
    let mut first_bins: Vec<f64> = Vec::new();
    let mut depths: Option<Vec<f64>> = None;
    let mut last_text: Vec<u8> = Vec::new();
    let mut last_depth = f64::NEG_INFINITY;
    // Keeps a depth per row from here on: those before are the first time's.
    let ragged = |first_bins: &[f64], groups: usize, in_last: usize, capacity: usize| {
        let mut d = Vec::with_capacity(capacity);
        for _ in 0..groups {
            d.extend_from_slice(first_bins);
        }
        d.extend_from_slice(&first_bins[..in_last]);
        d
    };
    while let Some(row) = rows.next_row()? {
        let RowValues { line, time, same_time, depth_m, speed_m_s } = row;
        if !same_time && (times_h.is_empty() || time != last_text.as_slice()) {
            let t = times.parse(name, header, line, time)?;
            last_text.clear();
            last_text.extend_from_slice(time);
            match times_h.last() {
                Some(&before) if t == before => {}
                Some(&before) if t < before => return Ok(None),
                _ => {
                    let in_last = speeds.len() - starts.last().copied().unwrap_or(0);
                    if depths.is_none() && times_h.len() >= 2 && in_last != first_bins.len() {
                        let groups = times_h.len() - 1;
                        depths = Some(ragged(&first_bins, groups, in_last, speeds.capacity()));
                    }
                    times_h.push(t);
                    labels.push(label(time));
                    starts.push(speeds.len());
                    last_depth = f64::NEG_INFINITY;
                }
            }
        }
        if depth_m <= last_depth {
            return Ok(None);
        }
        last_depth = depth_m;
        let in_group = speeds.len() - starts.last().copied().unwrap_or(0);
        match &mut depths {
            None if times_h.len() == 1 => first_bins.push(depth_m),
            None if first_bins.get(in_group) == Some(&depth_m) => {}
            None => {
                let groups = times_h.len() - 1;
                let mut d = ragged(&first_bins, groups, in_group, speeds.capacity());
                push_bounded(&mut d, depth_m, max_rows);
                depths = Some(d);
            }
            Some(d) => push_bounded(d, depth_m, max_rows),
        }
        push_bounded(&mut speeds, speed_m_s, max_rows);
    }
    if times_h.is_empty() {
        return Err(CurrentsError::Empty(at(name, None)));
    }
    let in_last = speeds.len() - starts.last().copied().unwrap_or(0);
    if depths.is_none() && times_h.len() >= 2 && in_last != first_bins.len() {
        depths = Some(ragged(&first_bins, times_h.len() - 1, in_last, speeds.len()));
    }
    let grouped = match depths {
        None => Grouped { times_h, labels, bins_m: first_bins, speed_m_s: speeds, in_order: true },
        Some(depths) => {
            let cells = depths.iter().zip(&speeds).map(|(&z, &v)| (z, v));
            let (bins_m, speed_m_s) = spread(name, &starts, cells, depths.clone())?;
            Grouped { times_h, labels, bins_m, speed_m_s, in_order: true }
        }
    };
    Ok(Some(grouped))
}

/// The bins, every depth in `all_depths` once, increasing, and the dense speeds of the groups
/// of `cells` (depth, speed) that start at `starts`, NaN where a group lacks a bin.
pub(super) fn spread(
    name: &str,
    starts: &[usize],
    cells: impl Iterator<Item = (f64, f64)>,
    mut all_depths: Vec<f64>,
) -> Result<(Vec<f64>, Vec<f64>), CurrentsError> {
    all_depths.sort_unstable_by(f64::total_cmp);
    all_depths.dedup();
    let bins = all_depths;
    let times = starts.len();
    if times.checked_mul(bins.len()).is_none_or(|n| n > MAX_CELLS) {
        return Err(CurrentsError::TooManyCells { at: at(name, None), times, bins: bins.len() });
    }
    let mut speeds = vec![f64::NAN; times * bins.len()];
    let mut group = 0;
    for (row, (depth_m, speed_m_s)) in cells.enumerate() {
        while group + 1 < times && starts[group + 1] <= row {
            group += 1;
        }
        if let Ok(b) = bins.binary_search_by(|z| z.total_cmp(&depth_m)) {
            speeds[group * bins.len() + b] = speed_m_s;
        }
    }
    Ok((bins, speeds))
}

/// One data row before grouping. 32 bytes: a record's worth of rows stays within memory.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct Row {
    pub(super) time_h: f64,
    pub(super) depth_m: f64,
    pub(super) speed_m_s: f64,
    /// 1-based line (input is at most [`MAX_INPUT_BYTES`], so it fits).
    pub(super) line: u32,
    /// Index of the time's label.
    pub(super) label: u32,
}

/// Reads the rows in any order, then sorts them by time and depth, refuses a repeated (time,
/// depth) naming both lines, and groups them.
pub(super) fn read_any_order(
    rows: &mut RowReader<'_, '_>,
    times: &mut Times,
    text_bytes: usize,
) -> Result<Grouped, CurrentsError> {
    let (name, header, max_rows) = (rows.name, rows.header, rows.max_rows);
    let capacity = (text_bytes / 24).min(max_rows);
    let mut all: Vec<Row> = Vec::with_capacity(capacity);
    let mut labels: Vec<String> = Vec::new();
    // Times by text, and labels by time, so that shuffled rows parse each stamp once and keep
    // one label per time, not one per row.
    let mut time_of_text: HashMap<Box<[u8]>, (f64, u32)> = HashMap::new();
    let mut label_of_time: HashMap<u64, u32> = HashMap::new();
    let mut last_text: Vec<u8> = Vec::new();
    let mut last: Option<(f64, u32)> = None;
    while let Some(row) = rows.next_row()? {
        let RowValues { line, time, same_time, depth_m, speed_m_s } = row;
        let (time_h, label) = match last {
            Some(known) if same_time || last_text.as_slice() == time => known,
            _ => {
                let known = match time_of_text.get(time) {
                    Some(&known) => known,
                    None => {
                        let t = times.parse(name, header, line, time)?;
                        let label = *label_of_time.entry(t.to_bits()).or_insert_with(|| {
                            labels.push(self::label(time));
                            (labels.len() - 1) as u32
                        });
                        time_of_text.insert(time.into(), (t, label));
                        (t, label)
                    }
                };
                last_text.clear();
                last_text.extend_from_slice(time);
                last = Some(known);
                known
            }
        };
        let line = u32::try_from(line).unwrap_or(u32::MAX);
        push_bounded(&mut all, Row { time_h, depth_m, speed_m_s, line, label }, max_rows);
    }
    drop(label_of_time);
    if all.is_empty() {
        return Err(CurrentsError::Empty(at(name, None)));
    }
    all.sort_unstable_by(|a, b| {
        a.time_h
            .total_cmp(&b.time_h)
            .then(a.depth_m.total_cmp(&b.depth_m))
            .then(a.line.cmp(&b.line))
    });
    for pair in all.windows(2) {
        if pair[0].time_h == pair[1].time_h && pair[0].depth_m == pair[1].depth_m {
            // Two stamps that read as one time (nanoseconds apart): named, not a duplicate.
            let mut texts: Vec<&[u8]> = time_of_text
                .iter()
                .filter(|(_, (t, _))| *t == pair[1].time_h)
                .map(|(text, _)| &**text)
                .collect();
            texts.sort_unstable();
            if let [a, b, ..] = texts[..] {
                let t = pair[1].time_h;
                let resolution_us = (f64::from_bits(t.abs().to_bits() + 1) - t.abs()) * 3.6e9;
                let text = |s: &[u8]| echo(std::str::from_utf8(s).unwrap_or(""));
                return Err(CurrentsError::SameTime {
                    at: at(name, Some(u64::from(pair[1].line))),
                    stamps: Box::new([text(a), text(b)]),
                    resolution_us: format!("{resolution_us:.1e}").parse().unwrap_or(resolution_us),
                });
            }
            return Err(CurrentsError::Duplicate {
                at: at(name, Some(u64::from(pair[1].line))),
                time: echo(&labels[pair[1].label as usize]),
                depth_m: pair[1].depth_m,
                first_line: u64::from(pair[0].line),
            });
        }
    }
    drop(time_of_text);
    let mut starts = Vec::new();
    let mut times_h = Vec::new();
    let mut group_labels = Vec::new();
    for (i, row) in all.iter().enumerate() {
        if times_h.last() != Some(&row.time_h) {
            starts.push(i);
            times_h.push(row.time_h);
            // Moved, not copied: one label per time.
            group_labels.push(std::mem::take(&mut labels[row.label as usize]));
        }
    }
    let depths = all.iter().map(|r| r.depth_m).collect();
    let cells = all.iter().map(|r| (r.depth_m, r.speed_m_s));
    let (bins_m, speed_m_s) = spread(name, &starts, cells, depths)?;
    Ok(Grouped { times_h, labels: group_labels, bins_m, speed_m_s, in_order: false })
}
