//! Messages for people on stdout and stderr that never panic: `println!` panics when stdout is
//! full or closed (`grains scene > /dev/full`), which turned a full disk into exit 101 (issue 9,
//! B1). [`say!`](crate::say) and [`warn!`](crate::warn) write the line and drop a failed write: the
//! message is lost, the run and its exit status are not.

/// Like `println!`, but a failed write to stdout is ignored instead of panicking.
#[macro_export]
macro_rules! say {
    ($($arg:tt)*) => {{
        use ::std::io::Write as _;
        let _ = ::std::writeln!(::std::io::stdout(), $($arg)*);
    }};
}

/// Like `eprintln!`, but a failed write to stderr is ignored instead of panicking.
#[macro_export]
macro_rules! warn {
    ($($arg:tt)*) => {{
        use ::std::io::Write as _;
        let _ = ::std::writeln!(::std::io::stderr(), $($arg)*);
    }};
}

/// Write `text` to stdout as it is; a failed write is ignored.
pub fn say_raw(text: &str) {
    use std::io::Write;
    let mut out = std::io::stdout().lock();
    let _ = out.write_all(text.as_bytes()).and_then(|_| out.flush());
}
