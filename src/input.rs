//! What every input reader shares: reading a file with a size limit, and echoing input text in
//! error messages so that a hostile file cannot flood or rewrite the terminal.
//!
//! The readers ([`crate::currents`], [`crate::scenario`]) put every piece of input they quote in
//! an error through [`echo`] (cut to [`ECHO_MAX_CHARS`], control characters escaped), names of
//! files through [`path`] (escaped, a long one cut in the middle so that the message keeps its
//! reason) and numbers through [`number`] (short form).

use std::io::Read;
use std::path::Path;

/// Whether `path` names a stream, neither a regular file nor a folder (a pipe, a FIFO, a
/// device), told by its metadata before any open (a FIFO's open waits for a writer); `None`
/// when nothing is there. A sweep refuses streams: it reads its inputs again.
pub fn is_stream(path: &Path) -> Option<bool> {
    std::fs::metadata(path).ok().map(|m| !m.is_file() && !m.is_dir())
}

/// Longest echo of input in an error message, in characters, the cut marker included.
pub const ECHO_MAX_CHARS: usize = 80;

/// Longest name of a file in an error message, in characters, the cut marker included: room
/// for any real path, not for a 5000-character one that would crowd out the reason.
pub const PATH_MAX_CHARS: usize = 200;

/// Longest message of a foreign parser (TOML) that we pass on, in characters: room for the list
/// of expected keys of the largest table, not for a quoted megabyte.
pub const MESSAGE_MAX_CHARS: usize = 1000;

/// Characters that are not control characters but can still reorder or hide text on a
/// terminal: bidirectional overrides and isolates, zero-width characters, line and paragraph
/// separators, the byte order mark.
fn is_invisible_format(c: char) -> bool {
    matches!(c, '\u{061C}' | '\u{200B}'..='\u{200F}' | '\u{2028}'..='\u{202E}' | '\u{2060}'..='\u{2069}' | '\u{FEFF}')
}

/// Appends `c` to `out`, escaped when it is a control or invisible formatting character.
fn push_escaped(out: &mut String, c: char) {
    match c {
        '\n' => out.push_str("\\n"),
        '\r' => out.push_str("\\r"),
        '\t' => out.push_str("\\t"),
        '\0' => out.push_str("\\0"),
        c if c.is_control() || is_invisible_format(c) => {
            out.push_str(&format!("\\u{{{:x}}}", u32::from(c)))
        }
        c => out.push(c),
    }
}

/// `text` with control characters (ANSI escapes, newlines, NUL, DEL, C1) and invisible
/// formatting characters written as Rust-style escapes (`\n`, `\u{1b}`), nothing cut. For text
/// that must be kept whole, such as the name of the data in a report.
pub fn escape(text: &str) -> String {
    if !text.chars().any(|c| c.is_control() || is_invisible_format(c)) {
        return text.to_string();
    }
    let mut out = String::with_capacity(text.len() + 8);
    for c in text.chars() {
        push_escaped(&mut out, c);
    }
    out
}

/// `text` as it may appear in an error message: escaped as [`escape`] does and, when longer,
/// cut to at most [`ECHO_MAX_CHARS`] characters ending in `… [N characters]`, N the length of
/// the whole input text.
pub fn echo(text: &str) -> String {
    let escaped = escape_at_most(text, ECHO_MAX_CHARS + 1);
    if escaped.chars().count() <= ECHO_MAX_CHARS {
        return escaped;
    }
    let marker = format!("… [{} characters]", text.chars().count());
    let budget = ECHO_MAX_CHARS.saturating_sub(marker.chars().count());
    let mut out = String::new();
    let mut used = 0;
    let mut piece = String::new();
    for c in text.chars() {
        piece.clear();
        push_escaped(&mut piece, c);
        let len = piece.chars().count();
        if used + len > budget {
            break;
        }
        out.push_str(&piece);
        used += len;
    }
    out.push_str(&marker);
    out
}

/// The name of a file as it may appear in an error message: escaped as [`escape`] does and,
/// when longer than [`PATH_MAX_CHARS`], cut in the middle, keeping its start (where it is) and
/// its end (the file's own name) around `…[N characters]…`, N the characters left out.
pub fn path(name: &str) -> String {
    cut_middle(&escape(name), PATH_MAX_CHARS)
}

/// `text` if it has at most `max_chars` characters, else its start and end around
/// `…[N characters]…` (N the characters left out), `max_chars` long at most. An escape such as
/// `\u{1b}` may be cut; the text is escaped before, so no control character survives.
fn cut_middle(text: &str, max_chars: usize) -> String {
    let total = text.chars().count();
    if total <= max_chars {
        return text.to_string();
    }
    // The marker's count has at most as many digits as the total.
    let marker_chars = format!("…[{total} characters]…").chars().count();
    let kept = max_chars.saturating_sub(marker_chars);
    let (head, tail) = (kept - kept / 2, kept / 2);
    let start: String = text.chars().take(head).collect();
    let end: String = text.chars().skip(total - tail).collect();
    format!("{start}…[{} characters]…{end}", total - head - tail)
}

/// The escaped text up to the first escape that takes it past `max_chars` characters.
fn escape_at_most(text: &str, max_chars: usize) -> String {
    let mut out = String::new();
    let mut used = 0;
    for c in text.chars() {
        let before = out.len();
        push_escaped(&mut out, c);
        used += out[before..].chars().count();
        if used >= max_chars {
            break;
        }
    }
    out
}

/// A message of a foreign parser that may quote the input: control characters escaped, every
/// passage between backticks or double quotes cut as [`echo`] cuts, and the whole cut in the
/// middle to [`MESSAGE_MAX_CHARS`], so that what it names (its start) and the reason (its end)
/// are both kept.
pub fn clean_message(message: &str) -> String {
    let mut text = escape(message);
    for quote in ['`', '"'] {
        if !text.contains(quote) {
            continue;
        }
        let parts: Vec<String> = text
            .split(quote)
            .enumerate()
            .map(|(i, part)| if i % 2 == 1 { echo(part) } else { part.to_string() })
            .collect();
        text = parts.join(&quote.to_string());
    }
    cut_middle(&text, MESSAGE_MAX_CHARS)
}

/// `x` in plain form (`0.415`, `160`, `1000000`) up to 16 characters, else in the shorter of
/// plain and scientific (`1e300`): Rust's plain form of 1e300 has 301 digits.
pub fn number(x: f64) -> String {
    let plain = format!("{x}");
    if plain.len() <= 16 {
        return plain;
    }
    let scientific = format!("{x:e}");
    if plain.len() <= scientific.len() { plain } else { scientific }
}

/// `x` rounded to 12 significant digits, in [`number`]'s form: for values the code computed
/// (`0.1 x 7700` is 770.0000000000001), not for values the user wrote, which are shown as given.
pub fn rounded(x: f64) -> String {
    number(format!("{x:.11e}").parse().unwrap_or(x))
}

/// `x` for people: six significant digits at most, as [`number`] writes the result
/// (`-0.00659876`, `261.451`, `1e-320`), for values a message reports rather than echoes.
pub fn approx(x: f64) -> String {
    number(format!("{x:.5e}").parse().unwrap_or(x))
}

/// Why bytes could not be read.
#[derive(Debug)]
pub enum ReadError {
    /// The operating system's error (missing, unreadable, a directory).
    Io(std::io::Error),
    /// The input has more than `limit_bytes` bytes; nothing beyond the limit was read.
    TooLarge {
        /// The limit, bytes.
        limit_bytes: u64,
    },
}

/// Reads the file at `path` if it has at most `limit_bytes` bytes. A regular file's size is
/// checked before reading; a device or pipe (`/dev/zero`) is read up to one byte past the limit,
/// never more, and the buffer never grows past `limit_bytes + 1`.
pub fn read_file_at_most(path: &Path, limit_bytes: u64) -> Result<Vec<u8>, ReadError> {
    let file = std::fs::File::open(path).map_err(ReadError::Io)?;
    let size_hint = match file.metadata() {
        Ok(m) if m.is_file() => m.len(),
        _ => 0,
    };
    if size_hint > limit_bytes {
        return Err(ReadError::TooLarge { limit_bytes });
    }
    read_at_most(file, limit_bytes, size_hint)
}

/// Reads `reader` to its end if it holds at most `limit_bytes` bytes; `size_hint` (bytes, 0 if
/// unknown) sizes the first allocation.
pub fn read_at_most(
    reader: impl Read,
    limit_bytes: u64,
    size_hint: u64,
) -> Result<Vec<u8>, ReadError> {
    // One byte past the limit tells a file of exactly the limit from a longer one.
    let cap = limit_bytes.saturating_add(1);
    let mut limited = reader.take(cap);
    let mut buf: Vec<u8> = Vec::new();
    let mut room = size_hint.saturating_add(1).max(64 * 1024).min(cap);
    loop {
        let left = cap - buf.len() as u64;
        let want = room.min(left);
        if want == 0 {
            break;
        }
        let want_usize = usize::try_from(want).map_err(|_| ReadError::TooLarge { limit_bytes })?;
        buf.try_reserve_exact(want_usize).map_err(|e| {
            ReadError::Io(std::io::Error::new(std::io::ErrorKind::OutOfMemory, e.to_string()))
        })?;
        // Reading exactly into the reserved room: `read_to_end` stops at the inner limit, so
        // the buffer does not double past it.
        let got = (&mut limited).take(want).read_to_end(&mut buf).map_err(ReadError::Io)?;
        if (got as u64) < want {
            break; // end of input
        }
        room = (buf.len() as u64).max(room);
    }
    if buf.len() as u64 > limit_bytes {
        return Err(ReadError::TooLarge { limit_bytes });
    }
    Ok(buf)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn approximate_numbers_keep_six_significant_digits() {
        assert_eq!(approx(-0.006598761583607907), "-0.00659876");
        assert_eq!(approx(261.45123), "261.451");
        assert_eq!(approx(1e-320), "1e-320");
        assert_eq!(approx(0.0), "0");
        assert_eq!(approx(-1.0000000474974513), "-1");
    }

    #[test]
    fn short_clean_text_is_echoed_as_is() {
        assert_eq!(echo("1.400"), "1.400");
        assert_eq!(echo(""), "");
        assert_eq!(echo(&"x".repeat(ECHO_MAX_CHARS)), "x".repeat(ECHO_MAX_CHARS));
    }

    #[test]
    fn long_text_is_cut_to_the_limit_and_says_how_long_it_was() {
        let text = "9".repeat(1_000_000);
        let e = echo(&text);
        assert!(e.chars().count() <= ECHO_MAX_CHARS, "{e}");
        assert!(e.starts_with("999") && e.ends_with("… [1000000 characters]"), "{e}");
        let e = echo(&"x".repeat(ECHO_MAX_CHARS + 1));
        assert!(e.chars().count() <= ECHO_MAX_CHARS && e.contains("[81 characters]"), "{e}");
    }

    #[test]
    fn control_characters_are_escaped() {
        assert_eq!(echo("a\nb\r\t\0"), "a\\nb\\r\\t\\0");
        assert_eq!(echo("\x1b[31mred"), "\\u{1b}[31mred");
        assert_eq!(echo("\u{7f}\u{9b}"), "\\u{7f}\\u{9b}");
        assert_eq!(echo("evil\u{202e}txt"), "evil\\u{202e}txt");
        assert_eq!(escape("ok ü"), "ok ü");
        // Escapes count towards the limit: a megabyte of ESC stays short.
        let e = echo(&"\x1b".repeat(1_000_000));
        assert!(e.chars().count() <= ECHO_MAX_CHARS && !e.contains('\x1b'), "{e}");
    }

    #[test]
    fn file_names_are_escaped_and_long_ones_cut_in_the_middle() {
        let name = format!("{}\n.csv", "d/".repeat(90));
        let e = path(&name);
        assert_eq!(e.chars().count(), name.chars().count() + 1);
        assert!(!e.contains('\n'));
        let name = format!("/start/{}/end.csv", "x".repeat(5000));
        let e = path(&name);
        assert!(e.chars().count() <= PATH_MAX_CHARS, "{e}");
        assert!(e.starts_with("/start/xxx") && e.ends_with("xxx/end.csv"), "{e}");
        // The marker counts what it replaces: the kept characters and the count make the whole.
        let (start, rest) = e.split_once("…[").unwrap();
        let (count, end) = rest.split_once(" characters]…").unwrap();
        let count: usize = count.parse().unwrap();
        assert_eq!(start.chars().count() + count + end.chars().count(), name.chars().count());
        // The limit itself is not cut.
        let name = "p".repeat(PATH_MAX_CHARS);
        assert_eq!(path(&name), name);
    }

    #[test]
    fn foreign_messages_cut_their_quotes() {
        let key = "k".repeat(100_000);
        let m = clean_message(&format!("unknown field `{key}`, expected `a` or `b`"));
        assert!(m.chars().count() < 150, "{m}");
        assert!(m.starts_with("unknown field `kkk") && m.ends_with("expected `a` or `b`"), "{m}");
        let m =
            clean_message(&format!("invalid type: string \"{}\"\nexpected f64", "\x1b".repeat(50)));
        assert!(!m.contains('\x1b') && !m.contains('\n'), "{m}");
        let m = clean_message(&format!("{}: the reason", "word ".repeat(10_000)));
        assert!(m.chars().count() <= MESSAGE_MAX_CHARS, "{m}");
        assert!(m.starts_with("word word") && m.ends_with("word : the reason"), "{m}");
    }

    #[test]
    fn numbers_take_the_shorter_form() {
        assert_eq!(number(160.0), "160");
        assert_eq!(number(0.415), "0.415");
        assert_eq!(number(1e6), "1000000");
        assert_eq!(number(0.1 + 0.2), "0.30000000000000004");
        assert_eq!(number(1e20), "1e20");
        assert_eq!(number(1e300), "1e300");
        assert_eq!(number(-1e-300), "-1e-300");
        assert_eq!(number(f64::INFINITY), "inf");
        assert_eq!(number(f64::NAN), "NaN");
        assert_eq!(rounded(0.1 * 7700.0), "770");
        assert_eq!(rounded(0.2 * (1.0 - 0.999)), "0.0002");
        assert_eq!(rounded(1e300), "1e300");
        assert_eq!(rounded(f64::INFINITY), "inf");
    }

    #[test]
    fn reads_stop_one_byte_past_the_limit() {
        let zeros = std::io::repeat(0).take(1 << 40);
        match read_at_most(zeros, 1000, 0) {
            Err(ReadError::TooLarge { limit_bytes: 1000 }) => {}
            other => panic!("{other:?}"),
        }
        let exact = read_at_most(&[7u8; 1000][..], 1000, 0).unwrap();
        assert_eq!(exact.len(), 1000);
        // A long input read in growing chunks comes back whole.
        let data: Vec<u8> = (0..300_000u32).map(|i| i as u8).collect();
        assert_eq!(read_at_most(&data[..], 1 << 20, 0).unwrap(), data);
        assert_eq!(read_at_most(&data[..], 1 << 20, 300_000).unwrap(), data);
        assert!(matches!(
            read_at_most(&data[..], 299_999, 0),
            Err(ReadError::TooLarge { limit_bytes: 299_999 })
        ));
    }

    #[test]
    fn dev_zero_is_cut_at_the_limit() {
        let path = Path::new("/dev/zero");
        if !path.exists() {
            return; // not a Unix system
        }
        assert!(matches!(
            read_file_at_most(path, 100_000),
            Err(ReadError::TooLarge { limit_bytes: 100_000 })
        ));
    }
}
