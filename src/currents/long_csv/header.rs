//! The header of a long CSV: which columns hold the time, the depth and the speed (or the u
//! and v components), by the names `--columns` gives or the defaults.

use super::at;
use super::records::{Record, Records, Role};
use crate::currents::{Columns, CurrentsError, Location};
use crate::input::{echo, escape};

/// Where the speed is: one column, or the two velocity components.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) enum SpeedColumns {
    /// `speed_m_s`.
    Speed(usize),
    /// `u_m_s` and `v_m_s`; the speed is their hypot.
    Components(usize, usize),
}

/// The columns the reader needs, 0-based, and the header's width.
#[derive(Debug, Clone, PartialEq)]
pub(super) struct Header {
    /// Fields in the header; a row must have at least as many.
    pub(super) fields: usize,
    pub(super) time: usize,
    pub(super) depth: usize,
    pub(super) speed: SpeedColumns,
    /// The used columns' names: (column, as written, echoed for messages).
    pub(super) names: Vec<(usize, String, String)>,
}

/// The default names of the columns: time, depth, speed, u, v.
pub(super) const DEFAULT_NAMES: [&str; 5] = ["time", "depth_m", "speed_m_s", "u_m_s", "v_m_s"];

impl Header {
    /// Reads the first record that is not blank as the header.
    pub(super) fn read(
        name: &str,
        records: &mut Records<'_>,
        columns: Option<&Columns>,
    ) -> Result<Header, CurrentsError> {
        match records.next_record()? {
            Some(record) => Header::parse(name, &record, columns),
            None => Err(CurrentsError::Empty(at(name, None))),
        }
    }

    /// Finds the time, depth and speed (or u and v) columns in a header record, by the names
    /// `columns` gives or the defaults.
    pub(super) fn parse(
        name: &str,
        record: &Record<'_>,
        columns: Option<&Columns>,
    ) -> Result<Header, CurrentsError> {
        let here = || at(name, Some(record.line));
        let none = Columns::default();
        let given = columns.unwrap_or(&none);
        let roles = [&given.time, &given.depth, &given.speed, &given.u, &given.v];
        if roles.iter().any(|r| r.as_deref().is_some_and(|n| n.trim().is_empty())) {
            return Err(CurrentsError::Flag("--columns: a column name is empty".into()));
        }
        let [time, depth, speed, u, v]: [&str; 5] =
            std::array::from_fn(|i| roles[i].as_deref().map_or(DEFAULT_NAMES[i], str::trim));
        if given.speed.is_some() && (given.u.is_some() || given.v.is_some()) {
            return Err(CurrentsError::Flag(
                "--columns: name the speed column or the u and v columns, not both".into(),
            ));
        }
        let find = |column: &str| record.iter().position(|h| h == column.as_bytes());
        // A column the reader may use, given twice: which one holds the data is a guess.
        for column in [time, depth, speed, u, v] {
            let mut places =
                record.iter().enumerate().filter(|(_, h)| *h == column.as_bytes()).map(|(i, _)| i);
            if let (Some(first), Some(second)) = (places.next(), places.next()) {
                return Err(CurrentsError::DuplicateColumn {
                    at: here(),
                    column: echo(column),
                    first: first + 1,
                    second: second + 1,
                });
            }
        }
        let header_text = || {
            let names: Vec<&str> =
                record.iter().map(|h| std::str::from_utf8(h).unwrap_or("")).collect();
            echo(&names.join(","))
        };
        let missing =
            |column: &str| CurrentsError::MissingColumn(here(), echo(column), header_text());
        let time_at = find(time).ok_or_else(|| missing(time))?;
        let depth_at = find(depth).ok_or_else(|| missing(depth))?;
        let components = || match (find(u), find(v)) {
            (Some(u), Some(v)) => Ok(SpeedColumns::Components(u, v)),
            (None, _) => Err(missing(u)),
            (Some(_), None) => Err(missing(v)),
        };
        let speed_at = if given.speed.is_some() {
            SpeedColumns::Speed(find(speed).ok_or_else(|| missing(speed))?)
        } else if given.u.is_some() || given.v.is_some() {
            components()?
        } else {
            match (find(speed), find(u), find(v)) {
                (Some(s), _, _) => SpeedColumns::Speed(s),
                (None, None, None) => return Err(missing(speed)),
                _ => components()?,
            }
        };
        let mut used = vec![("time", time_at), ("depth", depth_at)];
        match speed_at {
            SpeedColumns::Speed(s) => used.push(("speed", s)),
            SpeedColumns::Components(u, v) => used.extend([("u", u), ("v", v)]),
        }
        for (k, &(role, i)) in used.iter().enumerate() {
            if let Some(&(other, _)) = used[..k].iter().find(|(_, j)| *j == i) {
                let column = echo(std::str::from_utf8(record.get(i)).unwrap_or(""));
                return Err(CurrentsError::Flag(format!(
                    "--columns: column `{column}` is named for both {other} and {role}"
                )));
            }
        }
        let names = used
            .iter()
            .map(|&(_, i)| {
                let written = std::str::from_utf8(record.get(i)).unwrap_or("");
                (i, escape(written), echo(written))
            })
            .collect();
        Ok(Header { fields: record.len(), time: time_at, depth: depth_at, speed: speed_at, names })
    }

    /// What each field is, for [`Records::plain_row`].
    pub(super) fn roles(&self) -> Vec<Role> {
        let mut roles = vec![Role::Other; self.fields];
        roles[self.time] = Role::Time;
        roles[self.depth] = Role::Number(0);
        match self.speed {
            SpeedColumns::Speed(s) => roles[s] = Role::Number(1),
            SpeedColumns::Components(u, v) => {
                roles[u] = Role::Number(1);
                roles[v] = Role::Number(2);
            }
        }
        roles
    }

    /// The name of column `i`, one the reader uses, echoed.
    pub(super) fn column_name(&self, i: usize) -> String {
        self.names.iter().find(|(j, ..)| *j == i).map_or_else(String::new, |(_, _, e)| e.clone())
    }

    /// The name of column `i`, one the reader uses, as written (escaped).
    pub(super) fn raw_name(&self, i: usize) -> &str {
        self.names.iter().find(|(j, ..)| *j == i).map_or("", |(_, raw, _)| raw)
    }

    /// The first column that holds the speed.
    pub(super) fn speed_column(&self) -> usize {
        match self.speed {
            SpeedColumns::Speed(s) | SpeedColumns::Components(s, _) => s,
        }
    }

    /// File, line and column `i` (0-based) with its name.
    pub(super) fn locate(&self, name: &str, line: u64, i: usize) -> Location {
        Location {
            file: name.to_string(),
            line: Some(line),
            column: Some((i + 1, self.column_name(i).into())),
        }
    }
}
