//! Progress of a running `cargo bench`: classifies the lines criterion and cargo print and
//! keeps a one-line indicator (count done / total, elapsed, current benchmark) on stderr.

use std::io::{IsTerminal, Write};
use std::time::{Duration, Instant};

use crate::workspace::format_duration;

/// What a line on the bench run's stderr means.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Event {
    /// Criterion started (or moved to a new phase of) the benchmark with this id.
    Started(String),
    /// Criterion finished measuring this benchmark.
    Finished(String),
    /// Criterion could not fit the samples into the target time (it extends the measurement).
    SlowWarning,
    /// Cargo started a bench binary (`Running benches/linalg.rs (...)`).
    Target(String),
    /// Cargo's own status noise (`Finished`, `Compiling`, ...) and criterion's plotting notice.
    CargoStatus,
    /// Anything else: shown to the user as is.
    Other,
}

/// Classifies one stderr line of `cargo bench` with a criterion harness.
pub fn classify(line: &str) -> Event {
    let trimmed = line.trim();
    if let Some(rest) = trimmed.strip_prefix("Benchmarking ") {
        let (id, phase) = match rest.rfind(": ") {
            Some(i) => (&rest[..i], &rest[i + 2..]),
            None => (rest, ""),
        };
        return if phase.starts_with("Analyzing") || phase.starts_with("Complete") {
            Event::Finished(id.to_owned())
        } else {
            Event::Started(id.to_owned())
        };
    }
    if trimmed.starts_with("Warning: Unable to complete") {
        return Event::SlowWarning;
    }
    if let Some(rest) = trimmed.strip_prefix("Running ") {
        let target = rest.split_whitespace().next().unwrap_or(rest);
        return Event::Target(target.to_owned());
    }
    let first = trimmed.split_whitespace().next().unwrap_or("");
    if matches!(
        first,
        "Finished" | "Compiling" | "Blocking" | "Fresh" | "Executable"
    ) || trimmed.starts_with("Gnuplot not found")
    {
        return Event::CargoStatus;
    }
    Event::Other
}

/// The progress indicator.
pub struct Progress {
    start: Instant,
    total: Option<usize>,
    done: usize,
    current: String,
    tty: bool,
    drawn: bool,
}

impl Progress {
    /// A new indicator; `total` is the number of benchmarks if known.
    pub fn new(total: Option<usize>) -> Progress {
        Progress {
            start: Instant::now(),
            total,
            done: 0,
            current: String::new(),
            tty: std::io::stderr().is_terminal(),
            drawn: false,
        }
    }

    /// Benchmarks finished so far.
    pub fn done(&self) -> usize {
        self.done
    }

    /// Time since the start.
    pub fn elapsed(&self) -> Duration {
        self.start.elapsed()
    }

    /// Records a new current benchmark (prints a line per benchmark when not on a terminal).
    pub fn start(&mut self, id: &str) {
        if self.current == id {
            return;
        }
        self.current = id.to_owned();
        if self.tty {
            self.draw();
        } else {
            eprintln!("{}", self.line());
        }
    }

    /// Records one finished benchmark.
    pub fn finish_one(&mut self) {
        self.done += 1;
        if self.tty {
            self.draw();
        }
    }

    /// Prints a message above the indicator.
    pub fn message(&mut self, text: &str) {
        self.clear();
        eprintln!("{text}");
        if self.tty && !self.current.is_empty() {
            self.draw();
        }
    }

    /// Prints a line of the benchmark's own output (stdout) above the indicator.
    pub fn output(&mut self, text: &str) {
        self.clear();
        println!("{text}");
        if self.tty && !self.current.is_empty() {
            self.draw();
        }
    }

    /// Removes the indicator from the terminal.
    pub fn clear(&mut self) {
        if self.tty && self.drawn {
            eprint!("\r\x1b[2K");
            std::io::stderr().flush().ok();
            self.drawn = false;
        }
    }

    fn draw(&mut self) {
        eprint!("\r\x1b[2K{}", self.line());
        std::io::stderr().flush().ok();
        self.drawn = true;
    }

    fn line(&self) -> String {
        render(self.done, self.total, self.start.elapsed(), &self.current)
    }
}

/// The indicator text: `[#####-----] 12/40  1m23s  eta 2m10s  group/id`.
pub fn render(done: usize, total: Option<usize>, elapsed: Duration, current: &str) -> String {
    const WIDTH: usize = 20;
    let Some(total) = total.filter(|&t| t > 0) else {
        return format!("[{done} done] {}  {current}", format_duration(elapsed));
    };
    let filled = (done.min(total) * WIDTH) / total;
    let bar: String = "#".repeat(filled) + &"-".repeat(WIDTH - filled);
    let eta = if done > 0 && done < total {
        let per = elapsed.as_secs_f64() / done as f64;
        format!(
            "  eta {}",
            format_duration(Duration::from_secs_f64(per * (total - done) as f64))
        )
    } else {
        String::new()
    };
    format!(
        "[{bar}] {done}/{total}  {}{eta}  {current}",
        format_duration(elapsed)
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn classifies_criterion_and_cargo_lines() {
        assert_eq!(
            classify("Benchmarking symmetric_eigen/faer/er-500: Warming up for 200.00 ms"),
            Event::Started("symmetric_eigen/faer/er-500".into())
        );
        assert_eq!(
            classify("Benchmarking symmetric_eigen/faer/er-500"),
            Event::Started("symmetric_eigen/faer/er-500".into())
        );
        assert_eq!(
            classify("Benchmarking null_space/nalgebra/100: Analyzing"),
            Event::Finished("null_space/nalgebra/100".into())
        );
        assert_eq!(
            classify("Warning: Unable to complete 10 samples in 500.0ms. You may wish to ..."),
            Event::SlowWarning
        );
        assert_eq!(
            classify("     Running benches/linalg.rs (target/release/deps/linalg-0123)"),
            Event::Target("benches/linalg.rs".into())
        );
        assert_eq!(classify("    Finished `bench` profile"), Event::CargoStatus);
        assert_eq!(
            classify("Gnuplot not found, using plotters backend"),
            Event::CargoStatus
        );
        assert_eq!(classify("thread 'main' panicked at ..."), Event::Other);
    }

    #[test]
    fn renders_bar_count_and_eta() {
        let line = render(5, Some(20), Duration::from_secs(10), "g/f/1");
        assert_eq!(line, "[#####---------------] 5/20  10.0s  eta 30.0s  g/f/1");
        assert_eq!(
            render(3, None, Duration::from_secs(2), "x"),
            "[3 done] 2.0s  x"
        );
        assert!(
            render(20, Some(20), Duration::from_secs(1), "")
                .starts_with("[####################] 20/20")
        );
    }
}
