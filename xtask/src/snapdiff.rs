//! Line diff summaries of snapshot contents: lines added and removed (by a longest common
//! subsequence) and the first differing lines, for the snapshot review listing.

/// A short summary of how a new snapshot differs from the accepted one.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct DiffSummary {
    /// Lines only in the new contents.
    pub added: usize,
    /// Lines only in the old contents.
    pub removed: usize,
    /// The first difference, if any.
    pub first: Option<FirstDifference>,
    /// Whether the counts are upper bounds (inputs too large for an exact diff).
    pub approximate: bool,
}

/// The first place where old and new contents differ.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct FirstDifference {
    /// 1-based line number in both files (lines before it are equal).
    pub line: usize,
    /// The old line there (`None` past the end of the old contents).
    pub old: Option<String>,
    /// The new line there (`None` past the end of the new contents).
    pub new: Option<String>,
}

/// Above this many cells (old × new lines after trimming common ends) the counts fall back to
/// an upper bound instead of an exact LCS.
const MAX_LCS_CELLS: usize = 4_000_000;

/// Splits an insta `.snap` file into its metadata header and its body (the snapshot contents).
/// A text without a header is all body.
pub fn split_snapshot(text: &str) -> (&str, &str) {
    let Some(after_open) = text.strip_prefix("---\n") else {
        return ("", text);
    };
    match after_open.find("\n---\n") {
        Some(end) => (&after_open[..end], &after_open[end + 5..]),
        None => ("", text),
    }
}

/// Summarises the line difference between `old` and `new` (line endings normalised, a
/// trailing newline ignored).
pub fn diff_lines(old: &str, new: &str) -> DiffSummary {
    let old = normalise(old);
    let new = normalise(new);
    let a: Vec<&str> = lines(&old);
    let b: Vec<&str> = lines(&new);
    let prefix = a.iter().zip(&b).take_while(|(x, y)| x == y).count();
    let suffix = a[prefix..]
        .iter()
        .rev()
        .zip(b[prefix..].iter().rev())
        .take_while(|(x, y)| x == y)
        .count();
    let mid_a = &a[prefix..a.len() - suffix];
    let mid_b = &b[prefix..b.len() - suffix];
    let first = (!mid_a.is_empty() || !mid_b.is_empty()).then(|| FirstDifference {
        line: prefix + 1,
        old: mid_a.first().map(|s| s.to_string()),
        new: mid_b.first().map(|s| s.to_string()),
    });
    let (common, approximate) = if mid_a.len().saturating_mul(mid_b.len()) <= MAX_LCS_CELLS {
        (lcs_len(mid_a, mid_b), false)
    } else {
        (0, true)
    };
    DiffSummary {
        added: mid_b.len() - common,
        removed: mid_a.len() - common,
        first,
        approximate,
    }
}

fn normalise(s: &str) -> String {
    s.replace("\r\n", "\n")
}

fn lines(s: &str) -> Vec<&str> {
    let s = s.strip_suffix('\n').unwrap_or(s);
    if s.is_empty() {
        Vec::new()
    } else {
        s.split('\n').collect()
    }
}

/// Length of the longest common subsequence, in O(len(a)·len(b)) time and O(len(b)) memory.
fn lcs_len(a: &[&str], b: &[&str]) -> usize {
    let mut row = vec![0usize; b.len() + 1];
    for x in a {
        let mut diagonal = 0;
        for (j, y) in b.iter().enumerate() {
            let above = row[j + 1];
            row[j + 1] = if x == y {
                diagonal + 1
            } else {
                above.max(row[j])
            };
            diagonal = above;
        }
    }
    row[b.len()]
}

impl DiffSummary {
    /// One line: `+3 -1 lines, first at line 7`.
    pub fn headline(&self) -> String {
        let bound = if self.approximate { "at most " } else { "" };
        match &self.first {
            None => "contents unchanged (metadata only)".to_owned(),
            Some(first) => format!(
                "{bound}+{} -{} lines, first difference at line {}",
                self.added, self.removed, first.line
            ),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn splits_header_from_body() {
        let text = "---\nsource: src/a.rs\nexpression: x\n---\nline 1\nline 2\n";
        let (header, body) = split_snapshot(text);
        assert_eq!(header, "source: src/a.rs\nexpression: x");
        assert_eq!(body, "line 1\nline 2\n");
        assert_eq!(split_snapshot("plain"), ("", "plain"));
    }

    #[test]
    fn counts_a_changed_and_an_inserted_line() {
        let old = "a\nb\nc\nd\n";
        let new = "a\nB\nc\nx\nd\n";
        let d = diff_lines(old, new);
        assert_eq!((d.added, d.removed), (2, 1));
        let first = d.first.unwrap();
        assert_eq!(first.line, 2);
        assert_eq!(first.old.as_deref(), Some("b"));
        assert_eq!(first.new.as_deref(), Some("B"));
        assert!(!d.approximate);
    }

    #[test]
    fn appended_lines_start_past_the_old_end() {
        let d = diff_lines("a\n", "a\nb\nc");
        assert_eq!((d.added, d.removed), (2, 0));
        let first = d.first.unwrap();
        assert_eq!(
            (first.line, first.old, first.new.as_deref()),
            (2, None, Some("b"))
        );
    }

    #[test]
    fn equal_up_to_line_endings_is_no_difference() {
        let d = diff_lines("a\r\nb\r\n", "a\nb");
        assert_eq!((d.added, d.removed, d.first.clone()), (0, 0, None));
        assert_eq!(d.headline(), "contents unchanged (metadata only)");
    }

    #[test]
    fn moved_block_is_found_by_lcs() {
        // Moving one line costs one removal and one addition, not a rewrite of the middle.
        let d = diff_lines("1\n2\n3\n4\n5\n", "2\n3\n4\n5\n1\n");
        assert_eq!((d.added, d.removed), (1, 1));
        assert_eq!(d.headline(), "+1 -1 lines, first difference at line 1");
    }
}
