//! Progress lines on stderr for long runs: what the eigensolvers, bordered solves and the
//! integrator report through `obsblock_graph::progress`, with the seconds since the start: every
//! new stage (the text before the first `:`), and at most one line a second within a stage. On when stderr is a terminal; `OBSBLOCK_PROGRESS=1` turns it on
//! elsewhere (logs, tests), `OBSBLOCK_PROGRESS=0` off. Stdout (the report, the JSON) is never
//! touched.

use std::cell::Cell;
use std::io::{IsTerminal, Write};
use std::time::{Duration, Instant};

/// The environment variable that overrides the terminal test.
pub const ENV: &str = "OBSBLOCK_PROGRESS";

/// Whether progress lines are printed.
fn enabled() -> bool {
    match std::env::var(ENV).as_deref() {
        Ok("1") => true,
        Ok("0") => false,
        _ => std::io::stderr().is_terminal(),
    }
}

/// Run `work`, printing its progress reports when [`enabled`].
pub fn shown<R>(work: impl FnOnce() -> R) -> R {
    if !enabled() {
        return work();
    }
    let start = Instant::now();
    let last = Cell::new(None::<Instant>);
    let stage = std::cell::RefCell::new(String::new());
    let sink = move |message: &str| {
        let now = Instant::now();
        let this = message.split(':').next().unwrap_or(message);
        let same = *stage.borrow() == this;
        if same
            && last
                .get()
                .is_some_and(|t| now.duration_since(t) < Duration::from_secs(1))
        {
            return;
        }
        last.set(Some(now));
        if !same {
            *stage.borrow_mut() = this.to_string();
        }
        let seconds = now.duration_since(start).as_secs_f64();
        // A closed stderr is no reason to stop the work (eprintln! would panic).
        let _ = writeln!(
            std::io::stderr().lock(),
            "obsblock: {seconds:6.1} s  {message}"
        );
    };
    obsblock_graph::progress::listen(sink, work)
}
