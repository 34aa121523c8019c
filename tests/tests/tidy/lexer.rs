//! A small Rust lexer for the tidy checks: enough to tell code from comments and strings.

#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) enum Kind {
    Ident,
    /// An integer literal and its value (`None` if it does not fit).
    Int(Option<u128>),
    Float,
    Punct,
    Lifetime,
    /// A string or character literal; `text` is its content.
    Str,
}

#[derive(Debug, Clone)]
pub(super) struct Token {
    pub(super) kind: Kind,
    pub(super) text: String,
    pub(super) line: usize,
}

impl Token {
    /// The token as code: its text, or nothing for a literal string.
    pub(super) fn code(&self) -> &str {
        if self.kind == Kind::Str {
            ""
        } else {
            &self.text
        }
    }

    pub(super) fn is(&self, code: &str) -> bool {
        self.kind != Kind::Str && self.text == code
    }

    pub(super) fn ident(&self) -> Option<&str> {
        (self.kind == Kind::Ident).then_some(self.text.as_str())
    }

    pub(super) fn is_ident(&self, name: &str) -> bool {
        self.ident() == Some(name)
    }
}

/// The index of the bracket closing the one at `toks[open]` (the last token if unbalanced).
pub(super) fn matching(toks: &[Token], open: usize) -> usize {
    let mut depth = 0usize;
    for (j, t) in toks.iter().enumerate().skip(open) {
        match t.code() {
            "(" | "[" | "{" => depth += 1,
            ")" | "]" | "}" => {
                depth -= 1;
                if depth == 0 {
                    return j;
                }
            }
            _ => {}
        }
    }
    toks.len().saturating_sub(1)
}

const PUNCTS: &[&str] = &[
    "<<=", ">>=", "...", "..=", "::", "..", "->", "=>", "==", "!=", "<=", ">=", "&&", "||", "+=",
    "-=", "*=", "/=", "%=", "^=", "&=", "|=", "<<", ">>",
];

const INT_SUFFIXES: &[&str] = &[
    "u128", "i128", "usize", "isize", "u16", "u32", "u64", "i16", "i32", "i64", "u8", "i8",
];

pub(super) fn tokenize(src: &str) -> Vec<Token> {
    let c: Vec<char> = src.chars().collect();
    let at = |k: usize| c.get(k).copied().unwrap_or('\0');
    let word = |ch: char| ch.is_alphanumeric() || ch == '_';
    let mut out = Vec::new();
    let (mut i, mut line) = (0, 1);
    while i < c.len() {
        let ch = c[i];
        let start_line = line;
        let mut push = |kind: Kind, text: String| {
            out.push(Token {
                kind,
                text,
                line: start_line,
            })
        };
        if ch == '\n' {
            line += 1;
            i += 1;
        } else if ch.is_whitespace() {
            i += 1;
        } else if ch == '/' && at(i + 1) == '/' {
            while i < c.len() && c[i] != '\n' {
                i += 1;
            }
        } else if ch == '/' && at(i + 1) == '*' {
            let mut depth = 0;
            while i < c.len() {
                if c[i] == '/' && at(i + 1) == '*' {
                    depth += 1;
                    i += 2;
                } else if c[i] == '*' && at(i + 1) == '/' {
                    depth -= 1;
                    i += 2;
                    if depth == 0 {
                        break;
                    }
                } else {
                    line += usize::from(c[i] == '\n');
                    i += 1;
                }
            }
        } else if let Some((quote, hashes)) = raw_string_start(&c, i) {
            let mut j = quote + 1;
            while j < c.len() && !(c[j] == '"' && (1..=hashes).all(|h| at(j + h) == '#')) {
                line += usize::from(c[j] == '\n');
                j += 1;
            }
            push(Kind::Str, chars(&c, quote + 1, j));
            i = j + 1 + hashes;
        } else if ch == '"' || (matches!(ch, 'b' | 'c') && at(i + 1) == '"') {
            let quote = if ch == '"' { i } else { i + 1 };
            let mut j = quote + 1;
            while j < c.len() && c[j] != '"' {
                if c[j] == '\\' {
                    j += 1;
                }
                line += usize::from(at(j) == '\n');
                j += 1;
            }
            push(Kind::Str, chars(&c, quote + 1, j));
            i = j + 1;
        } else if ch == '\'' || (ch == 'b' && at(i + 1) == '\'') {
            let q = if ch == '\'' { i } else { i + 1 };
            if at(q + 1) == '\\' {
                let mut j = q + 3;
                while j < c.len() && c[j] != '\'' {
                    j += 1;
                }
                push(Kind::Str, chars(&c, q + 1, j));
                i = j + 1;
            } else if at(q + 2) == '\'' {
                push(Kind::Str, at(q + 1).to_string());
                i = q + 3;
            } else {
                let mut j = q + 1;
                while j < c.len() && word(c[j]) {
                    j += 1;
                }
                push(Kind::Lifetime, c[q..j].iter().collect());
                i = j;
            }
        } else if ch.is_ascii_digit() {
            let mut j = i;
            while j < c.len() && word(c[j]) {
                j += 1;
            }
            let hex = at(i + 1) == 'x' && ch == '0';
            if !hex && at(j) == '.' && at(j + 1).is_ascii_digit() {
                j += 1;
                while j < c.len() && word(c[j]) {
                    j += 1;
                }
            }
            if !hex && matches!(at(j - 1), 'e' | 'E') && matches!(at(j), '+' | '-') {
                j += 1;
                while j < c.len() && word(c[j]) {
                    j += 1;
                }
            }
            let text: String = c[i..j].iter().collect();
            push(number_kind(&text), text);
            i = j;
        } else if word(ch) {
            let mut j = i;
            if ch == 'r' && at(i + 1) == '#' && word(at(i + 2)) {
                j += 2;
                i += 2;
            }
            while j < c.len() && word(c[j]) {
                j += 1;
            }
            push(Kind::Ident, c[i..j].iter().collect());
            i = j;
        } else {
            let rest: String = c[i..(i + 3).min(c.len())].iter().collect();
            let p = PUNCTS
                .iter()
                .find(|p| rest.starts_with(**p))
                .map_or(1, |p| p.len());
            push(Kind::Punct, c[i..i + p].iter().collect());
            i += p;
        }
    }
    out
}

/// `c[a..b]` as a string, empty where the range runs off the end (an unterminated literal).
fn chars(c: &[char], a: usize, b: usize) -> String {
    c.get(a..b.min(c.len()))
        .map_or_else(String::new, |s| s.iter().collect())
}

/// `r"`, `r#"`, `br"`, `cr#"` ... at `c[i]`: the index of the opening quote and the `#` count.
fn raw_string_start(c: &[char], i: usize) -> Option<(usize, usize)> {
    if i > 0 && (c[i - 1].is_alphanumeric() || c[i - 1] == '_') {
        return None;
    }
    let mut j = i + usize::from(matches!(c[i], 'b' | 'c'));
    if c.get(j) != Some(&'r') {
        return None;
    }
    j += 1;
    let hashes = c[j..].iter().take_while(|&&h| h == '#').count();
    (c.get(j + hashes) == Some(&'"')).then_some((j + hashes, hashes))
}

fn number_kind(text: &str) -> Kind {
    let clean: String = text.chars().filter(|&ch| ch != '_').collect();
    let (radix, digits) = match clean.get(..2) {
        Some("0x") => (16, &clean[2..]),
        Some("0o") => (8, &clean[2..]),
        Some("0b") => (2, &clean[2..]),
        _ => (10, clean.as_str()),
    };
    let suffix = INT_SUFFIXES.iter().find(|s| digits.ends_with(**s));
    let digits = suffix.map_or(digits, |s| &digits[..digits.len() - s.len()]);
    let float = suffix.is_none()
        && (digits.ends_with("f32")
            || digits.ends_with("f64")
            || (radix == 10 && digits.contains(['.', 'e', 'E'])));
    if float {
        Kind::Float
    } else {
        Kind::Int(u128::from_str_radix(digits, radix).ok())
    }
}
