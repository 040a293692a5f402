//! Messages on stderr that never decide a run's outcome (docs/cli.md, "Exit status"): a full
//! disk, a closed pipe or a closed stderr loses the message, never the work. Every message and
//! progress line of the binary goes through [`line()`] (or the [`diag!`](crate::diag!) macro);
//! indicatif's bar, the other writer, ignores its own write errors too.

use std::fmt;
use std::io::Write;

/// Writes one line to stderr, ignoring a failed write.
pub fn line(text: fmt::Arguments<'_>) {
    let mut err = std::io::stderr().lock();
    let _ = err.write_fmt(format_args!("{text}\n"));
    let _ = err.flush();
}

/// `eprintln!` that ignores a failed write ([`line()`]).
#[macro_export]
macro_rules! diag {
    ($($arg:tt)*) => {
        $crate::diag::line(format_args!($($arg)*))
    };
}
