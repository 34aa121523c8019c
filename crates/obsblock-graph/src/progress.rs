//! Progress of long computations: the eigensolvers, the bordered solves and the adaptive
//! integrator of the crates above report how far they are with [`report`]; whoever wants to
//! see it (the `obsblock` program prints it on stderr) runs the work inside [`listen`].
//!
//! The listener is per thread and scoped, like a logging dispatcher: nothing is reported when
//! nobody listens (one thread-local check, and the message is never formatted), and a library
//! caller that does not listen sees no output. The loops that report run on the calling thread
//! (their kernels fan out to rayon's pool and return), so their reports reach the listener.
//!
//! ```
//! use std::cell::RefCell;
//! use std::rc::Rc;
//!
//! let seen = Rc::new(RefCell::new(Vec::new()));
//! let sink = Rc::clone(&seen);
//! let answer = obsblock_graph::progress::listen(
//!     move |m: &str| sink.borrow_mut().push(m.to_string()),
//!     || {
//!         obsblock_graph::progress::report(|| "half way".to_string());
//!         42
//!     },
//! );
//! assert_eq!(answer, 42);
//! assert_eq!(*seen.borrow(), ["half way"]);
//! // Outside `listen`, reports go nowhere.
//! obsblock_graph::progress::report(|| unreachable!("not formatted"));
//! ```

use std::cell::RefCell;
use std::rc::Rc;

type Sink = Rc<dyn Fn(&str)>;

thread_local! {
    static LISTENER: RefCell<Option<Sink>> = const { RefCell::new(None) };
}

/// Restores the previous listener when the work ends, also by a panic.
struct Restore(Option<Sink>);

impl Drop for Restore {
    fn drop(&mut self) {
        let previous = self.0.take();
        LISTENER.with(|l| *l.borrow_mut() = previous);
    }
}

/// Run `work` with `sink` receiving every [`report`] made on this thread meanwhile (an
/// enclosing listener is restored afterwards).
pub fn listen<R>(sink: impl Fn(&str) + 'static, work: impl FnOnce() -> R) -> R {
    let previous = LISTENER.with(|l| l.borrow_mut().replace(Rc::new(sink)));
    let _restore = Restore(previous);
    work()
}

/// Whether anyone listens on this thread (to skip work done only for a report).
pub fn is_listening() -> bool {
    LISTENER.with(|l| l.borrow().is_some())
}

/// Report progress: `message` is formatted and passed to the listener, if there is one.
pub fn report(message: impl FnOnce() -> String) {
    let sink = LISTENER.with(|l| l.borrow().clone());
    if let Some(sink) = sink {
        sink(&message());
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn listeners_nest_and_are_restored_after_a_panic() {
        let seen = Rc::new(RefCell::new(Vec::<String>::new()));
        let (outer, inner) = (Rc::clone(&seen), Rc::clone(&seen));
        listen(
            move |m: &str| outer.borrow_mut().push(format!("outer {m}")),
            || {
                report(|| "a".into());
                let caught = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
                    listen(
                        move |m: &str| inner.borrow_mut().push(format!("inner {m}")),
                        || {
                            report(|| "b".into());
                            panic!("work failed");
                        },
                    )
                }));
                assert!(caught.is_err());
                report(|| "c".into());
            },
        );
        assert!(!is_listening());
        assert_eq!(*seen.borrow(), ["outer a", "inner b", "outer c"]);
    }
}
