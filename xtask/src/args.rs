//! A tiny command-line reader: flags, `--name VALUE` / `--name=VALUE` options and `--help`.

use crate::{Error, Result};

/// The remaining arguments of one xtask command.
pub struct Args {
    items: Vec<String>,
    command: &'static str,
}

impl Args {
    /// Wraps the arguments after the command name.
    pub fn new(command: &'static str, items: &[String]) -> Args {
        Args {
            items: items.to_vec(),
            command,
        }
    }

    /// Whether `-h`/`--help` was given (before any `--`).
    pub fn wants_help(&self) -> bool {
        self.items
            .iter()
            .take_while(|a| *a != "--")
            .any(|a| a == "-h" || a == "--help")
    }

    /// Removes the flag `name` and reports whether it was present.
    pub fn flag(&mut self, name: &str) -> bool {
        let before = self.items.len();
        self.items.retain(|a| a != name);
        before != self.items.len()
    }

    /// Removes `name VALUE` or `name=VALUE` and returns the value (the last one wins).
    pub fn value(&mut self, name: &str) -> Result<Option<String>> {
        let mut found = None;
        let mut i = 0;
        while i < self.items.len() {
            let item = &self.items[i];
            if item == name {
                let Some(value) = self.items.get(i + 1).cloned() else {
                    return Err(Error::new(format!("`{name}` needs a value"))
                        .hint(format!("see `cargo xtask {} --help`", self.command)));
                };
                found = Some(value);
                self.items.drain(i..i + 2);
            } else if let Some(value) = item.strip_prefix(name).and_then(|r| r.strip_prefix('=')) {
                found = Some(value.to_owned());
                self.items.remove(i);
            } else {
                i += 1;
            }
        }
        Ok(found)
    }

    /// Removes everything after a literal `--` and returns it.
    pub fn passthrough(&mut self) -> Vec<String> {
        match self.items.iter().position(|a| a == "--") {
            Some(i) => {
                let rest = self.items.split_off(i);
                rest[1..].to_vec()
            }
            None => Vec::new(),
        }
    }

    /// Fails if anything is left unrecognised.
    pub fn finish(self) -> Result<()> {
        match self.items.first() {
            None => Ok(()),
            Some(extra) => Err(Error::new(format!(
                "unexpected argument `{extra}` for `cargo xtask {}`",
                self.command
            ))
            .hint(format!("see `cargo xtask {} --help`", self.command))),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn args(items: &[&str]) -> Args {
        let v: Vec<String> = items.iter().map(|s| s.to_string()).collect();
        Args::new("bench", &v)
    }

    #[test]
    fn reads_flags_values_and_passthrough() {
        let mut a = args(&["--quick", "--sizes", "10,20", "--out=res", "--", "--list"]);
        assert_eq!(a.passthrough(), vec!["--list".to_string()]);
        assert!(a.flag("--quick"));
        assert!(!a.flag("--quick"));
        assert_eq!(a.value("--sizes").unwrap().as_deref(), Some("10,20"));
        assert_eq!(a.value("--out").unwrap().as_deref(), Some("res"));
        assert_eq!(a.value("--family").unwrap(), None);
        assert!(a.finish().is_ok());
        assert!(args(&["--quick", "-h"]).wants_help());
        assert!(!args(&["--", "--help"]).wants_help());
    }

    #[test]
    fn missing_value_and_leftovers_are_errors() {
        assert!(args(&["--sizes"]).value("--sizes").is_err());
        let e = args(&["--fast"]).finish().unwrap_err();
        assert!(e.to_string().contains("--fast"));
    }
}
