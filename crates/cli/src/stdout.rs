//! Standard output that a closed pipe cannot crash.

use std::io::{ErrorKind, Write};

/// Writes `args` to stdout. A reader that went away (`| head`) ends the
/// command quietly with exit 0: what it wanted has been written. Any other
/// write error is reported on stderr and ends the command with exit 1.
pub fn write(args: std::fmt::Arguments) {
    if let Err(e) = std::io::stdout().lock().write_fmt(args) {
        if e.kind() == ErrorKind::BrokenPipe {
            std::process::exit(0);
        }
        eprintln!("error: writing to standard output: {e}");
        std::process::exit(1);
    }
}

/// Writes `text` to stdout (stderr with `to_stderr`) for a caller that
/// must go on whatever happens to it (`mend run`'s timeline: printing must
/// never end a run). Returns whether the stream still takes writes.
pub fn try_write(text: &str, to_stderr: bool) -> bool {
    let bytes = text.as_bytes();
    if to_stderr {
        let mut err = std::io::stderr().lock();
        err.write_all(bytes).and_then(|()| err.flush()).is_ok()
    } else {
        let mut out = std::io::stdout().lock();
        out.write_all(bytes).and_then(|()| out.flush()).is_ok()
    }
}
