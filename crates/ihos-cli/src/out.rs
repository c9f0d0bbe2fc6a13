//! Standard output that a closed pipe ends quietly: `ihos info … | head` stops ihos as it
//! stops other command-line tools, where `println!` would panic.

/// `print!` through [`write`].
macro_rules! out {
    ($($arg:tt)*) => {
        $crate::out::write(format_args!($($arg)*))
    };
}

/// `println!` through [`write`].
macro_rules! outln {
    ($($arg:tt)*) => {
        $crate::out::write(format_args!("{}\n", format_args!($($arg)*)))
    };
}

/// Writes `args` to standard output. When nobody reads it any more (a closed pipe) the
/// process ends with status 0, as `grep` or `ripgrep` do; any other error ends it with one line
/// on standard error and status 1.
pub fn write(args: std::fmt::Arguments) {
    use std::io::Write;
    if let Err(e) = std::io::stdout().lock().write_fmt(args) {
        if e.kind() == std::io::ErrorKind::BrokenPipe {
            std::process::exit(0);
        }
        eprintln!("error: writing to standard output: {e}");
        std::process::exit(1);
    }
}
