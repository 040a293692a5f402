//! The records of a CSV text, as the csv crate's reader with `Trim::All` and `flexible` reads
//! them (RFC 4180 quoting, `\n`, `\r\n` or `\r` ends a record, blank lines skipped), but fast:
//! a line without a quote or a lone `\r` (nearly every line of a long CSV) is split on `,`
//! where it lies, and only a record that has one goes through the `csv-core` parser. Either
//! way a record is bounded before it is held: at most `limit` bytes
//! ([`crate::currents::MAX_RECORD_BYTES`]) and [`MAX_COLUMNS`] fields.
//!
//! Faster still, [`Records::plain_row`] reads a row of plain numbers where it lies, without
//! splitting it first; any row it does not take is the splitter's, so that both read a row
//! alike and only the splitter names what is wrong.

use super::values::{finite_number, plain_decimal_at};
use crate::currents::{CurrentsError, Location, MAX_COLUMNS};

/// One record: its 1-based line, and its fields, each trimmed of ASCII white space.
#[derive(Debug)]
pub(super) struct Record<'r> {
    /// The line its first byte is on.
    pub line: u64,
    /// The bytes the field ranges index: the text itself, or the parser's unquoted copy.
    source: &'r [u8],
    /// Byte ranges of the fields in `source`.
    fields: &'r [(usize, usize)],
}

impl<'r> Record<'r> {
    /// Number of fields.
    pub fn len(&self) -> usize {
        self.fields.len()
    }

    /// Field `i`, trimmed; empty past the last field.
    pub fn get(&self, i: usize) -> &'r [u8] {
        self.fields.get(i).map_or(&[], |&(a, b)| &self.source[a..b])
    }

    /// The fields in order.
    pub fn iter(&self) -> impl Iterator<Item = &'r [u8]> + '_ {
        (0..self.len()).map(|i| self.get(i))
    }
}

/// The `csv-core` parser and its buffers, for records with quotes (made on first need).
struct Quoted {
    parser: csv_core::Reader,
    out: Vec<u8>,
    ends: Vec<usize>,
}

/// Fields a quoted record's parser is given room for before the row is known to be too wide.
const ENDS_ROOM: usize = MAX_COLUMNS + 1;

impl Quoted {
    fn new() -> Quoted {
        let mut parser = csv_core::Reader::new();
        // A first call, so that the parser never takes a byte order mark in the middle of the
        // text for the text's own (the caller strips that one): it strips one only on its
        // first call. A lone `\n` at the start of a record is skipped as a blank line.
        let _ = parser.read_record(b"\n", &mut [0u8; 1], &mut [0usize; 1]);
        Quoted { parser, out: vec![0; 1024], ends: vec![0; 64] }
    }
}

/// The records of a text, from a byte position on.
pub(super) struct Records<'a> {
    name: &'a str,
    text: &'a [u8],
    pos: usize,
    /// The line of `pos`, 1-based.
    line: u64,
    /// Longest record, bytes (its terminator not counted).
    limit: usize,
    fields: Vec<(usize, usize)>,
    quoted: Option<Box<Quoted>>,
}

/// The bytes that end an unquoted field or line, or send it to the parser.
static SPECIAL: [bool; 256] = {
    let mut table = [false; 256];
    table[b',' as usize] = true;
    table[b'\n' as usize] = true;
    table[b'\r' as usize] = true;
    table[b'"' as usize] = true;
    table
};

/// The first byte of `text[i..end]` that is [`SPECIAL`], or `end`.
#[inline(always)]
fn skip_plain(text: &[u8], mut i: usize, end: usize) -> usize {
    while i < end && !SPECIAL[usize::from(text[i])] {
        i += 1;
    }
    i
}

/// `bytes[a..b]` trimmed of ASCII white space, as a range.
fn trimmed(bytes: &[u8], mut a: usize, mut b: usize) -> (usize, usize) {
    while a < b && bytes[a].is_ascii_whitespace() {
        a += 1;
    }
    while b > a && bytes[b - 1].is_ascii_whitespace() {
        b -= 1;
    }
    (a, b)
}

/// What [`Records::plain_row`] does with a field.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) enum Role {
    /// Passes it.
    Other,
    /// Keeps its text.
    Time,
    /// Reads it as number 0, 1 or 2.
    Number(usize),
}

/// A row [`Records::plain_row`] read: its line, the time's text and the numbers.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct PlainRow<'a> {
    pub line: u64,
    pub time: &'a [u8],
    /// Whether the time is `last_time`, byte for byte.
    pub same_time: bool,
    pub numbers: [f64; 3],
}

/// Whether `text[at..]` starts with `prefix`, compared a word at a time: the prefix is a time
/// stamp of a few tens of bytes, too short for a call to `memcmp` to pay.
#[inline(always)]
fn starts_with_at(text: &[u8], at: usize, prefix: &[u8]) -> bool {
    let Some(head) = text.get(at..at + prefix.len()) else {
        return false;
    };
    let word = |bytes: &[u8], i: usize| {
        bytes.get(i..i + 8).and_then(|w| <[u8; 8]>::try_from(w).ok()).map(u64::from_le_bytes)
    };
    let n = prefix.len();
    if n < 8 {
        return head == prefix;
    }
    // Whole words, then the last word (overlapping the one before).
    let mut i = 0;
    while i + 8 <= n {
        if word(head, i) != word(prefix, i) {
            return false;
        }
        i += 8;
    }
    word(head, n - 8) == word(prefix, n - 8)
}

impl<'a> Records<'a> {
    /// The records of `text` (named `name` in errors) from its start, each at most `limit`
    /// bytes.
    pub fn new(name: &'a str, text: &'a [u8], limit: usize) -> Records<'a> {
        Records { name, text, pos: 0, line: 1, limit, fields: Vec::new(), quoted: None }
    }

    /// Where the next record starts: byte and line, to read again from there with
    /// [`Records::starting_at`].
    pub fn position(&self) -> (usize, u64) {
        (self.pos, self.line)
    }

    /// The records of the same text from `position` on (from [`Records::position`]).
    pub fn starting_at(&self, position: (usize, u64)) -> Records<'a> {
        let (pos, line) = position;
        Records { pos, line, ..Records::new(self.name, self.text, self.limit) }
    }

    /// Moves to `position` (from [`Records::plain_row`]).
    pub fn set_position(&mut self, position: (usize, u64)) {
        (self.pos, self.line) = position;
    }

    /// The row at the current position if it is plain, and the position after it (where
    /// [`Records::set_position`] moves, once the caller takes it): no quote, no lone `\r`, no
    /// white space around the fields it reads, not blank, at most `limit` bytes and
    /// [`MAX_COLUMNS`] fields, each [`Role::Number`] field a finite number (a plain decimal,
    /// [`plain_decimal_at`], read where it lies).
    /// `roles` says what each field of the header is: a row with fewer fields is not plain,
    /// one with more is. `last_time`, the time of the plain row before (most rows' own), is
    /// compared rather than searched.
    #[inline(always)]
    pub fn plain_row(
        &self,
        roles: &[Role],
        last_time: &[u8],
    ) -> Option<(PlainRow<'a>, (usize, u64))> {
        let text = self.text;
        let (start, end_of_text) = (self.pos, self.text.len());
        let ends_field = |b: Option<&u8>| matches!(b, None | Some(b',' | b'\n' | b'\r'));
        let mut p = start;
        let mut numbers = [0.0; 3];
        let mut time: &'a [u8] = &[];
        let mut same_time = false;
        for (k, &role) in roles.iter().enumerate() {
            if k > 0 {
                if text.get(p) != Some(&b',') {
                    return None;
                }
                p += 1;
            }
            let field_start = p;
            match role {
                Role::Time => {
                    let n = last_time.len();
                    same_time =
                        n > 0 && starts_with_at(text, p, last_time) && ends_field(text.get(p + n));
                    p = if same_time { p + n } else { skip_plain(text, p, end_of_text) };
                    time = &text[field_start..p];
                    match (time.first(), time.last()) {
                        (Some(a), Some(b))
                            if !a.is_ascii_whitespace() && !b.is_ascii_whitespace() => {}
                        _ => return None,
                    }
                }
                Role::Number(i) => {
                    let (x, end) = match plain_decimal_at(text, p) {
                        Some((x, end)) if ends_field(text.get(end)) => (x, end),
                        _ => {
                            // Another form (17 digits, an exponent): std's number of the field,
                            // as the splitter reads it; a missing value is the splitter's.
                            let end = skip_plain(text, p, end_of_text);
                            let field = &text[p..end];
                            match (field.first(), field.last()) {
                                (Some(a), Some(b))
                                    if !a.is_ascii_whitespace() && !b.is_ascii_whitespace() => {}
                                _ => return None,
                            }
                            (finite_number(field)?, end)
                        }
                    };
                    // Adding 0 turns -0 into 0, as the splitter's numbers.
                    numbers[i] = x + 0.0;
                    p = end;
                }
                Role::Other => p = skip_plain(text, p, end_of_text),
            }
        }
        // Fields past the header's, passed; then the line's end.
        let mut fields = roles.len();
        while text.get(p) == Some(&b',') {
            fields += 1;
            if fields > MAX_COLUMNS {
                return None;
            }
            p = skip_plain(text, p + 1, end_of_text);
        }
        let (next, line_end) = match text.get(p) {
            None => (p, false),
            Some(b'\n') => (p + 1, true),
            Some(b'\r') if text.get(p + 1) == Some(&b'\n') => (p + 2, true),
            Some(b'\r') if p + 1 == end_of_text => (p + 1, false),
            _ => return None, // a quote, a lone `\r`, a field that is not plain
        };
        if p - start > self.limit {
            return None;
        }
        let row = PlainRow { line: self.line, time, same_time, numbers };
        Some((row, (next, self.line + u64::from(line_end))))
    }

    /// The error of a record longer than the limit, at `line`.
    #[cold]
    #[inline(never)]
    fn long_row(&self, line: u64) -> CurrentsError {
        let at = Location { file: self.name.to_string(), line: Some(line), column: None };
        CurrentsError::LongRow(at, self.limit)
    }

    /// The error of a quote that `record` (the text of a record of file `name` from its start
    /// at `line`) leaves open, if it does: read as `csv-core` reads quotes (one opens a field only as its
    /// first byte; `""` inside is a quote).
    #[cold]
    #[inline(never)]
    fn open_quote(name: &str, record: &[u8], line: u64) -> Option<CurrentsError> {
        #[derive(Clone, Copy)]
        enum State {
            FieldStart,
            InField,
            /// In a quoted field that opened at this byte, in this field (0-based).
            Quoted(usize, usize),
            /// A quote inside it: the field's end, or the first of `""`.
            QuoteInQuoted(usize, usize),
        }
        let mut field = 0;
        let mut state = State::FieldStart;
        for (i, &b) in record.iter().enumerate() {
            state = match (state, b) {
                (State::FieldStart, b'"') => State::Quoted(i, field),
                (State::Quoted(at, k), b'"') => State::QuoteInQuoted(at, k),
                (State::Quoted(at, k), _) | (State::QuoteInQuoted(at, k), b'"') => {
                    State::Quoted(at, k)
                }
                (_, b',') => {
                    field += 1;
                    State::FieldStart
                }
                (_, b'\n' | b'\r') => {
                    field = 0;
                    State::FieldStart
                }
                _ => State::InField,
            };
        }
        let State::Quoted(at, k) = state else {
            return None;
        };
        let line = line + memchr::memchr_iter(b'\n', &record[..at]).count() as u64;
        let at = Location { file: name.to_string(), line: Some(line), column: None };
        Some(CurrentsError::UnterminatedQuote { at, column: k + 1 })
    }

    /// The error of a record of more than [`MAX_COLUMNS`] fields, at `line`.
    #[cold]
    #[inline(never)]
    fn too_wide(&self, line: u64) -> CurrentsError {
        let at = Location { file: self.name.to_string(), line: Some(line), column: None };
        CurrentsError::TooManyColumns(at, MAX_COLUMNS)
    }

    /// The next record that is not blank (no field, or one field of white space), or `None`
    /// at the end of the text.
    #[inline(always)]
    pub fn next_record(&mut self) -> Result<Option<Record<'_>>, CurrentsError> {
        let Some((line, in_text)) = self.advance()? else {
            return Ok(None);
        };
        let source: &[u8] = if in_text {
            self.text
        } else {
            self.quoted.as_ref().map_or(&[], |q| q.out.as_slice())
        };
        Ok(Some(Record { line, source, fields: &self.fields }))
    }

    /// Moves past the next record that is not blank, its fields in `fields`: its line, and
    /// whether they index the text (else the parser's buffer).
    #[inline(always)]
    fn advance(&mut self) -> Result<Option<(u64, bool)>, CurrentsError> {
        loop {
            // Line ends at the start of a record are blank lines, as the csv parser skips them.
            while let Some(&b) = self.text.get(self.pos) {
                match b {
                    b'\n' => self.line += 1,
                    b'\r' => {}
                    _ => break,
                }
                self.pos += 1;
            }
            if self.pos >= self.text.len() {
                return Ok(None);
            }
            let line = self.line;
            let in_text = self.split_line(line)?;
            if !in_text {
                self.parse_quoted(line)?;
            }
            let blank = match self.fields.as_slice() {
                [] => true,
                [(a, b)] => a == b,
                _ => false,
            };
            if !blank {
                return Ok(Some((line, in_text)));
            }
        }
    }

    /// Splits the line at `pos` into fields if it has no quote and no lone `\r`, and moves
    /// past it; returns whether it did (else the record is for the parser). One pass over the
    /// line's bytes, which finds its end and its commas.
    #[inline(always)]
    fn split_line(&mut self, line: u64) -> Result<bool, CurrentsError> {
        let text = self.text;
        let start = self.pos;
        // One byte past the limit tells a row at the limit from a longer one.
        let window_end = text.len().min(start.saturating_add(self.limit).saturating_add(1));
        self.fields.clear();
        let mut field_start = start;
        let mut i = start;
        // Past MAX_COLUMNS fields the row is refused, once its end is found (a row too long
        // is refused as such first).
        let mut too_wide = false;
        let end = loop {
            i = skip_plain(text, i, window_end);
            if i == window_end {
                if window_end == text.len() && window_end - start <= self.limit {
                    break window_end; // the last line, without a line end
                }
                return Err(self.long_row(line));
            }
            match text[i] {
                b',' => {
                    if self.fields.len() + 1 >= MAX_COLUMNS {
                        too_wide = true;
                    } else {
                        self.fields.push(trimmed(text, field_start, i));
                    }
                    field_start = i + 1;
                    i += 1;
                }
                b'\n' => break i,
                // CRLF (or a `\r` ending the text): the `\n` is skipped as the next record
                // starts.
                b'\r' if matches!(text.get(i + 1), None | Some(b'\n')) => break i,
                _ => return Ok(false), // a quote or a lone `\r`
            }
        };
        if too_wide {
            return Err(self.too_wide(line));
        }
        self.fields.push(trimmed(text, field_start, end));
        if text.get(end) == Some(&b'\n') {
            self.line += 1;
        }
        self.pos = (end + 1).min(text.len());
        Ok(true)
    }

    /// Parses the record at `pos` with `csv-core` (quotes, lone `\r`), its fields into the
    /// parser's buffer, and moves past it.
    #[inline(never)]
    fn parse_quoted(&mut self, line: u64) -> Result<(), CurrentsError> {
        let start = self.pos;
        let window_end = self.text.len().min(start.saturating_add(self.limit).saturating_add(1));
        let quoted = self.quoted.get_or_insert_with(|| Box::new(Quoted::new()));
        let Quoted { parser, out, ends } = &mut **quoted;
        let mut input = &self.text[start..window_end];
        let (mut nout, mut nends) = (0, 0);
        // Past ENDS_ROOM fields the row is refused, once its end (or the length limit) is
        // found: the ends of the further fields go to a scratch slot.
        let mut too_wide = false;
        let mut scratch = [0usize; 64];
        let mut at_end = false;
        loop {
            let ends_room: &mut [usize] = if too_wide { &mut scratch } else { &mut ends[nends..] };
            let (result, n_in, n_out, n_ends) =
                parser.read_record(input, &mut out[nout..], ends_room);
            input = &input[n_in..];
            nout += n_out;
            if !too_wide {
                nends += n_ends;
            }
            match result {
                csv_core::ReadRecordResult::Record | csv_core::ReadRecordResult::End => break,
                csv_core::ReadRecordResult::InputEmpty => {
                    // The window holds one byte past the limit; the record has no end within it
                    // (or is that long when the text ends); a quote open in it that no quote
                    // after it closes is the quote's error.
                    if window_end - start > self.limit {
                        let closes = memchr::memchr(b'"', &self.text[window_end..]).is_some();
                        let window = &self.text[start..window_end];
                        let open = (!closes).then(|| Self::open_quote(self.name, window, line));
                        return Err(open.flatten().unwrap_or_else(|| self.long_row(line)));
                    }
                    if at_end {
                        break;
                    }
                    // The end of the text ends the record: the next call, with the input
                    // empty, tells the parser so.
                    at_end = true;
                }
                csv_core::ReadRecordResult::OutputFull => {
                    let len = out.len();
                    out.resize(len.saturating_mul(2), 0);
                }
                csv_core::ReadRecordResult::OutputEndsFull => {
                    if ends.len() >= ENDS_ROOM {
                        too_wide = true;
                    } else {
                        let len = ends.len();
                        ends.resize(len.saturating_mul(2).min(ENDS_ROOM), 0);
                    }
                }
            }
        }
        let consumed = (window_end - start) - input.len();
        let piece = &self.text[start..start + consumed];
        // Ended by the end of the text: inside a quote, if one was left open.
        if at_end && let Some(e) = Self::open_quote(self.name, piece, line) {
            return Err(e);
        }
        self.line += memchr::memchr_iter(b'\n', piece).count() as u64;
        self.pos = start + consumed;
        if too_wide || nends > MAX_COLUMNS {
            return Err(self.too_wide(line));
        }
        self.fields.clear();
        let mut a = 0;
        for &b in &ends[..nends] {
            self.fields.push(trimmed(out, a, b));
            a = b;
        }
        Ok(())
    }
}
