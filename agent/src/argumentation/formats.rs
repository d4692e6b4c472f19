//! Argumentation framework files: ICCMA 2023 (`p af N`), ASPARTIX apx (`arg/att`, and
//! `val/valpref` for VAFs) and the contract's `.vaf` (`p vaf N`, `v ARG VALUE`, `pref V1 V2`).
//! Parsers take the whole file as bytes and hand-parse it; VAFs come back already simplified,
//! so every format yields a Dung [`Af`] whose grounded extension is the answer.

use crate::argumentation::af::{Af, Label};
use crate::argumentation::vaf::Audience;
use std::collections::HashMap;
use std::path::Path;

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Format {
    Iccma,
    Apx,
    Vaf,
}

impl Format {
    /// From the extension (`.af`/`.tgf`-less ICCMA, `.apx`, `.vaf`), else from the first
    /// meaningful line (`p af`, `p vaf`, otherwise apx).
    pub fn detect(path: &Path, bytes: &[u8]) -> Format {
        match path.extension().and_then(|e| e.to_str()) {
            Some("af" | "i23") => return Format::Iccma,
            Some("apx") => return Format::Apx,
            Some("vaf") => return Format::Vaf,
            _ => {}
        }
        let first = Lines::new(bytes)
            .map(|(_, l)| trim(l))
            .find(|l| !l.is_empty() && l[0] != b'#' && l[0] != b'%');
        match first {
            Some(l) if l.starts_with(b"p vaf") => Format::Vaf,
            Some(l) if l.starts_with(b"p af") => Format::Iccma,
            _ => Format::Apx,
        }
    }
}

/// What is wrong with a file, and on which 1-based line.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("line {line}: {reason}")]
pub struct ParseError {
    pub line: usize,
    pub reason: String,
}

fn err<T>(line: usize, reason: impl Into<String>) -> Result<T, ParseError> {
    Err(ParseError {
        line,
        reason: reason.into(),
    })
}

/// A parsed (and, for VAFs, simplified) framework with its argument names.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Framework {
    pub af: Af,
    /// apx names in declaration order; `None` for the numbered formats (`1..=N`).
    names: Option<Vec<String>>,
}

impl Framework {
    pub fn parse(format: Format, bytes: &[u8]) -> Result<Framework, ParseError> {
        match format {
            Format::Iccma => parse_numbered(bytes, false),
            Format::Vaf => parse_numbered(bytes, true),
            Format::Apx => parse_apx(bytes),
        }
    }

    /// The index of an argument given as the file names it (`3`, or `a3` for apx).
    pub fn find(&self, name: &str) -> Option<usize> {
        match &self.names {
            Some(names) => names.iter().position(|n| n == name),
            None => name
                .parse::<usize>()
                .ok()
                .filter(|&i| (1..=self.af.len()).contains(&i))
                .map(|i| i - 1),
        }
    }

    /// Appends the name of argument `a`.
    pub fn write_name(&self, a: usize, out: &mut Vec<u8>) {
        match &self.names {
            Some(names) => out.extend_from_slice(names[a].as_bytes()),
            None => {
                let mut buf = [0u8; 20];
                let mut n = a + 1;
                let mut i = buf.len();
                loop {
                    i -= 1;
                    buf[i] = b'0' + (n % 10) as u8;
                    n /= 10;
                    if n == 0 {
                        break;
                    }
                }
                out.extend_from_slice(&buf[i..]);
            }
        }
    }

    /// The ICCMA answer line `w a b c` listing the IN arguments in file order.
    pub fn extension_line(&self, labels: &[Label]) -> Vec<u8> {
        let mut out = Vec::with_capacity(2 + labels.len() * 4);
        out.push(b'w');
        for (a, _) in labels.iter().enumerate().filter(|(_, l)| **l == Label::In) {
            out.push(b' ');
            self.write_name(a, &mut out);
        }
        out.push(b'\n');
        out
    }
}

/// Lines without their terminator (`\n` or `\r\n`), numbered from 1.
struct Lines<'a> {
    rest: &'a [u8],
    number: usize,
}

impl<'a> Lines<'a> {
    fn new(bytes: &'a [u8]) -> Lines<'a> {
        Lines {
            rest: bytes,
            number: 0,
        }
    }
}

impl<'a> Iterator for Lines<'a> {
    type Item = (usize, &'a [u8]);
    fn next(&mut self) -> Option<Self::Item> {
        if self.rest.is_empty() {
            return None;
        }
        self.number += 1;
        let (line, rest) = match self.rest.iter().position(|&b| b == b'\n') {
            Some(i) => (&self.rest[..i], &self.rest[i + 1..]),
            None => (self.rest, &self.rest[self.rest.len()..]),
        };
        self.rest = rest;
        Some((self.number, line.strip_suffix(b"\r").unwrap_or(line)))
    }
}

fn trim(l: &[u8]) -> &[u8] {
    l.trim_ascii()
}

/// Whitespace-separated tokens of a line.
fn tokens(l: &[u8]) -> impl Iterator<Item = &[u8]> {
    l.split(|b| b.is_ascii_whitespace())
        .filter(|t| !t.is_empty())
}

fn shown(t: &[u8]) -> String {
    String::from_utf8_lossy(t).into_owned()
}

/// A decimal number without sign; `None` if not all digits or too large for u32.
fn number(t: &[u8]) -> Option<u32> {
    if t.is_empty() || t.len() > 10 {
        return None;
    }
    let mut v: u64 = 0;
    for &b in t {
        if !b.is_ascii_digit() {
            return None;
        }
        v = v * 10 + u64::from(b - b'0');
    }
    u32::try_from(v).ok()
}

/// `a b` of two decimal numbers separated by blanks, on a trimmed line.
fn attack_line(l: &[u8]) -> Option<(u32, u32)> {
    let mut i = 0;
    let num = |i: &mut usize| {
        let start = *i;
        let mut v: u64 = 0;
        while *i < l.len() && l[*i].is_ascii_digit() && *i - start < 10 {
            v = v * 10 + u64::from(l[*i] - b'0');
            *i += 1;
        }
        if *i == start {
            None
        } else {
            u32::try_from(v).ok()
        }
    };
    let a = num(&mut i)?;
    let gap = i;
    while i < l.len() && (l[i] == b' ' || l[i] == b'\t') {
        i += 1;
    }
    if i == gap {
        return None;
    }
    let b = num(&mut i)?;
    (i == l.len()).then_some((a, b))
}

/// Value ids by name, in order of first mention, plus the preference pairs with their lines.
#[derive(Default)]
struct Values {
    ids: HashMap<Vec<u8>, usize>,
    names: Vec<String>,
    prefs: Vec<(usize, usize)>,
    pref_lines: Vec<usize>,
}

impl Values {
    fn id(&mut self, name: &[u8]) -> usize {
        if let Some(&i) = self.ids.get(name) {
            return i;
        }
        self.names.push(shown(name));
        self.ids.insert(name.to_vec(), self.names.len() - 1);
        self.names.len() - 1
    }

    fn prefer(&mut self, a: &[u8], b: &[u8], line: usize) {
        let pair = (self.id(a), self.id(b));
        self.prefs.push(pair);
        self.pref_lines.push(line);
    }

    /// Drops the attacks that fail against the audience.
    fn simplify(
        &self,
        of_arg: &[Option<usize>],
        from: &mut Vec<u32>,
        to: &mut Vec<u32>,
    ) -> Result<(), ParseError> {
        let audience = Audience::from_pairs(self.names.len(), &self.prefs).map_err(|e| {
            let (a, b) = self.prefs[e.pair];
            ParseError {
                line: self.pref_lines[e.pair],
                reason: format!(
                    "preference cycle: {} is preferred to {}, and {} to {}",
                    self.names[a], self.names[b], self.names[b], self.names[a]
                ),
            }
        })?;
        let mut k = 0;
        for i in 0..from.len() {
            let (a, b) = (from[i], to[i]);
            if audience.keeps_attack(of_arg[a as usize], of_arg[b as usize]) {
                from[k] = a;
                to[k] = b;
                k += 1;
            }
        }
        from.truncate(k);
        to.truncate(k);
        Ok(())
    }
}

/// The most arguments a numbered framework may declare: the solvers keep a few words per
/// argument, so a header beyond this (a typo, a fuzzed file) is refused with a clear error
/// rather than an allocation the machine cannot make. Four times the largest ICCMA 2023
/// instances.
pub const MAX_ARGUMENTS: u32 = 1 << 24;

/// ICCMA 2023 (`vaf = false`) or the contract's `.vaf`.
fn parse_numbered(bytes: &[u8], vaf: bool) -> Result<Framework, ParseError> {
    let kind: &[u8] = if vaf { b"vaf" } else { b"af" };
    let header = if vaf { "p vaf N" } else { "p af N" };
    let mut n: Option<u32> = None;
    let mut from = Vec::new();
    let mut to = Vec::new();
    let mut values = Values::default();
    let mut of_arg: Vec<Option<usize>> = Vec::new();
    let mut value_lines: Vec<usize> = Vec::new();
    let mut last = 0;
    for (line, raw) in Lines::new(bytes) {
        last = line;
        let l = trim(raw);
        if l.is_empty() || l[0] == b'#' {
            continue;
        }
        let Some(len) = n else {
            let t: Vec<&[u8]> = tokens(l).collect();
            match t.as_slice() {
                [b"p", k, count] if *k == kind => match number(count) {
                    Some(c) if c > MAX_ARGUMENTS => {
                        return err(
                            line,
                            format!(
                                "header: {c} arguments is more than this tool handles (at most \
                                 {MAX_ARGUMENTS})"
                            ),
                        );
                    }
                    Some(c) => {
                        n = Some(c);
                        if c > 0 {
                            // Typical files have several attacks per argument; an attack line
                            // takes at least 4 bytes, which bounds what a small file can need.
                            let guess = (c as usize * 4).min(bytes.len() / 4 + 1);
                            from.reserve(guess);
                            to.reserve(guess);
                        }
                        of_arg = vec![None; if vaf { c as usize } else { 0 }];
                        value_lines = vec![0; of_arg.len()];
                    }
                    None => {
                        return err(
                            line,
                            format!("header: {:?} is not a number of arguments", shown(count)),
                        );
                    }
                },
                _ => {
                    return err(
                        line,
                        format!("expected the header `{header}` before anything else"),
                    );
                }
            }
            continue;
        };
        let arg = |t: &[u8]| -> Result<u32, ParseError> {
            match number(t) {
                Some(a) if a >= 1 && a <= len => Ok(a - 1),
                Some(a) => err(
                    line,
                    format!("argument {a} does not exist: the header declares 1..{len}"),
                ),
                None => err(line, format!("{:?} is not an argument number", shown(t))),
            }
        };
        if l[0].is_ascii_digit() {
            // The hot loop for large files: `a b` with nothing else.
            if let Some((a, b)) = attack_line(l)
                && a >= 1
                && a <= len
                && b >= 1
                && b <= len
            {
                from.push(a - 1);
                to.push(b - 1);
                continue;
            }
            // Slow path, for the message.
            let mut t = tokens(l);
            if let (Some(a), Some(b), None) = (t.next(), t.next(), t.next()) {
                arg(a)?;
                arg(b)?;
            }
            return err(line, "an attack is two argument numbers `a b`");
        }
        let t: Vec<&[u8]> = tokens(l).collect();
        match t.as_slice() {
            [b"p", ..] => return err(line, "a second header"),
            [b"v", a, v] if vaf => {
                let a = arg(a)? as usize;
                if of_arg[a].is_some() {
                    return err(
                        line,
                        format!(
                            "argument {} already has a value (line {})",
                            a + 1,
                            value_lines[a]
                        ),
                    );
                }
                of_arg[a] = Some(values.id(v));
                value_lines[a] = line;
            }
            [b"v", ..] if vaf => return err(line, "a value line is `v ARG VALUE`"),
            [b"pref", a, b] if vaf => values.prefer(a, b, line),
            [b"pref", ..] if vaf => {
                return err(
                    line,
                    "a preference line is `pref V1 V2` (V1 preferred to V2)",
                );
            }
            _ => {
                let expected = if vaf {
                    "an attack `a b`, `v ARG VALUE` or `pref V1 V2`"
                } else {
                    "an attack `a b`"
                };
                return err(line, format!("expected {expected}, found {:?}", shown(l)));
            }
        }
    }
    let Some(len) = n else {
        return err(last.max(1), format!("no header `{header}`"));
    };
    if vaf {
        values.simplify(&of_arg, &mut from, &mut to)?;
    }
    let af = Af::from_edges(len as usize, &from, &to).map_err(|e| ParseError {
        line: 1,
        reason: e.to_string(),
    })?;
    Ok(Framework { af, names: None })
}

/// One `pred(t1, t2).` statement of an apx file.
struct Statement<'a> {
    line: usize,
    predicate: &'a [u8],
    terms: Vec<&'a [u8]>,
}

/// Splits an apx file into statements; `%` starts a comment to the end of the line.
fn apx_statements(bytes: &[u8]) -> Result<Vec<Statement<'_>>, ParseError> {
    let mut out = Vec::new();
    let mut i = 0;
    let mut line = 1;
    let skip = |i: &mut usize, line: &mut usize| {
        while *i < bytes.len() {
            match bytes[*i] {
                b'\n' => *line += 1,
                b'%' => {
                    while *i < bytes.len() && bytes[*i] != b'\n' {
                        *i += 1;
                    }
                    continue;
                }
                b if b.is_ascii_whitespace() => {}
                _ => return,
            }
            *i += 1;
        }
    };
    // The line of what is at `i`, or of the last thing before it at a line end or the end
    // of the file, where the statement that went wrong is.
    let at = |i: usize| {
        let mut j = i.min(bytes.len());
        if j == bytes.len() || bytes[j].is_ascii_whitespace() {
            while j > 0 && bytes[j - 1].is_ascii_whitespace() {
                j -= 1;
            }
        }
        aarl_protocol::line_of(bytes, j)
    };
    let word = |i: &mut usize| {
        let start = *i;
        while *i < bytes.len() && !bytes[*i].is_ascii_whitespace() && !b"(),.%".contains(&bytes[*i])
        {
            *i += 1;
        }
        &bytes[start..*i]
    };
    loop {
        skip(&mut i, &mut line);
        if i >= bytes.len() {
            return Ok(out);
        }
        let start_line = line;
        let predicate = word(&mut i);
        if predicate.is_empty() {
            return err(
                at(i),
                format!(
                    "expected a statement such as arg(a). or att(a,b)., found {:?}",
                    bytes[i] as char
                ),
            );
        }
        skip(&mut i, &mut line);
        if bytes.get(i) != Some(&b'(') {
            return err(at(i), format!("expected ( after {}", shown(predicate)));
        }
        i += 1;
        let mut terms = Vec::new();
        loop {
            skip(&mut i, &mut line);
            let t = word(&mut i);
            if t.is_empty() {
                return err(
                    at(i),
                    format!("expected a name in {}(...)", shown(predicate)),
                );
            }
            terms.push(t);
            skip(&mut i, &mut line);
            match bytes.get(i) {
                Some(b',') => i += 1,
                Some(b')') => {
                    i += 1;
                    break;
                }
                _ => {
                    return err(
                        at(i),
                        format!("expected , or ) in {}(...)", shown(predicate)),
                    );
                }
            }
        }
        skip(&mut i, &mut line);
        if bytes.get(i) != Some(&b'.') {
            return err(at(i), format!("expected . after {}(...)", shown(predicate)));
        }
        i += 1;
        out.push(Statement {
            line: start_line,
            predicate,
            terms,
        });
    }
}

fn parse_apx(bytes: &[u8]) -> Result<Framework, ParseError> {
    let statements = apx_statements(bytes)?;
    let mut ids: HashMap<&[u8], u32> = HashMap::new();
    let mut names = Vec::new();
    for s in &statements {
        if s.predicate == b"arg" {
            let [a] = s.terms.as_slice() else {
                return err(s.line, "arg takes one name: arg(a).");
            };
            ids.entry(a).or_insert_with(|| {
                names.push(shown(a));
                names.len() as u32 - 1
            });
        }
    }
    let id = |t: &[u8], line: usize| match ids.get(t) {
        Some(&i) => Ok(i),
        None => err(
            line,
            format!(
                "argument {} is not declared with arg({}).",
                shown(t),
                shown(t)
            ),
        ),
    };
    let (mut from, mut to) = (Vec::new(), Vec::new());
    let mut values = Values::default();
    let mut of_arg: Vec<Option<usize>> = vec![None; names.len()];
    let mut value_lines = vec![0; names.len()];
    let mut is_vaf = false;
    for s in &statements {
        match (s.predicate, s.terms.as_slice()) {
            (b"arg", _) => {}
            (b"att", [a, b]) => {
                from.push(id(a, s.line)?);
                to.push(id(b, s.line)?);
            }
            (b"val", [a, v]) => {
                is_vaf = true;
                let a = id(a, s.line)? as usize;
                if of_arg[a].is_some() {
                    return err(
                        s.line,
                        format!(
                            "argument {} already has a value (line {})",
                            names[a], value_lines[a]
                        ),
                    );
                }
                of_arg[a] = Some(values.id(v));
                value_lines[a] = s.line;
            }
            (b"valpref", [a, b]) => {
                is_vaf = true;
                values.prefer(a, b, s.line);
            }
            (b"att" | b"val" | b"valpref", _) => {
                return err(
                    s.line,
                    format!(
                        "{} takes two names: {}(x,y).",
                        shown(s.predicate),
                        shown(s.predicate)
                    ),
                );
            }
            (p, _) => {
                return err(
                    s.line,
                    format!(
                        "unknown predicate {}; apx has arg, att, val, valpref",
                        shown(p)
                    ),
                );
            }
        }
    }
    if is_vaf {
        values.simplify(&of_arg, &mut from, &mut to)?;
    }
    let af = Af::from_edges(names.len(), &from, &to).map_err(|e| ParseError {
        line: 1,
        reason: e.to_string(),
    })?;
    Ok(Framework {
        af,
        names: Some(names),
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::argumentation::af::Grounded;

    fn answer(format: Format, text: &str) -> String {
        let fw = Framework::parse(format, text.as_bytes()).unwrap();
        String::from_utf8(fw.extension_line(Grounded::new().solve(&fw.af))).unwrap()
    }

    fn failure(format: Format, text: &str) -> (usize, String) {
        let e = Framework::parse(format, text.as_bytes()).unwrap_err();
        (e.line, e.reason)
    }

    #[test]
    fn iccma() {
        assert_eq!(
            answer(Format::Iccma, "p af 4\n1 2\n# comment\n\n2 3\r\n3 4\n"),
            "w 1 3\n"
        );
        assert_eq!(answer(Format::Iccma, "# lead\np af 2\n1 2\n2 1\n"), "w\n");
        assert_eq!(answer(Format::Iccma, "p af 3"), "w 1 2 3\n");
        assert_eq!(answer(Format::Iccma, "p af 0\n"), "w\n");
        assert_eq!(
            answer(Format::Iccma, "p  af 12\n  11   12  \n"),
            "w 1 2 3 4 5 6 7 8 9 10 11\n"
        );
    }

    #[test]
    fn iccma_errors() {
        let cases: &[(&str, usize, &str)] = &[
            ("", 1, "no header `p af N`"),
            ("# only\n", 1, "no header"),
            ("1 2\n", 1, "expected the header `p af N`"),
            ("p af x\n", 1, "not a number"),
            ("p vaf 3\n", 1, "expected the header `p af N`"),
            (
                "p af 3\n1 2\n1 4\n",
                3,
                "argument 4 does not exist: the header declares 1..3",
            ),
            ("p af 3\n0 1\n", 2, "argument 0 does not exist"),
            ("p af 3\n1\n", 2, "two argument numbers"),
            ("p af 3\n1 2 3\n", 2, "two argument numbers"),
            ("p af 3\n1 b\n", 2, "\"b\" is not an argument number"),
            ("p af 3\np af 3\n", 2, "a second header"),
            ("p af 3\nv 1 x\n", 2, "expected an attack"),
            ("p af 3\n1 99999999999\n", 2, "not an argument number"),
        ];
        for (text, line, reason) in cases {
            let (l, r) = failure(Format::Iccma, text);
            assert!(l == *line && r.contains(reason), "{text:?}: got {l}: {r}");
        }
    }

    #[test]
    fn vaf_simplifies() {
        // The paper's dinner example: a (cheap) <-> b (time-saving), cheap > time.
        let text = "p vaf 2\n1 2\n2 1\nv 1 cheap\nv 2 time\npref cheap time\n";
        assert_eq!(answer(Format::Vaf, text), "w 1\n");
        // Without the preference the mutual attack stays; an argument without a value keeps
        // its attack.
        assert_eq!(
            answer(Format::Vaf, "p vaf 2\n1 2\n2 1\nv 1 cheap\nv 2 time\n"),
            "w\n"
        );
        assert_eq!(
            answer(
                Format::Vaf,
                "p vaf 2\n1 2\n2 1\nv 1 cheap\npref cheap time\n"
            ),
            "w\n"
        );
        // Transitive closure: a > b > c makes 3's attack on 1 fail.
        let text = "p vaf 3\n3 1\nv 1 a\nv 3 c\npref a b\npref b c\n";
        assert_eq!(answer(Format::Vaf, text), "w 1 2 3\n");
    }

    #[test]
    fn vaf_errors() {
        let cases: &[(&str, usize, &str)] = &[
            ("p af 2\n", 1, "expected the header `p vaf N`"),
            ("p vaf 2\nv 3 x\n", 2, "argument 3 does not exist"),
            ("p vaf 2\nv 1\n", 2, "`v ARG VALUE`"),
            (
                "p vaf 2\nv 1 x\nv 1 y\n",
                3,
                "argument 1 already has a value (line 2)",
            ),
            ("p vaf 2\npref a\n", 2, "`pref V1 V2`"),
            (
                "p vaf 2\npref a b\npref b c\npref c a\n",
                2,
                "preference cycle",
            ),
            ("p vaf 2\npref a a\n", 2, "preference cycle"),
            ("p vaf 2\nq 1 2\n", 2, "`v ARG VALUE` or `pref V1 V2`"),
        ];
        for (text, line, reason) in cases {
            let (l, r) = failure(Format::Vaf, text);
            assert!(l == *line && r.contains(reason), "{text:?}: got {l}: {r}");
        }
    }

    #[test]
    fn apx() {
        let text = "% a comment\narg(a1). arg(a2).\narg(a3).\natt(a1,a2).\natt( a2 , a3 ).\n";
        assert_eq!(answer(Format::Apx, text), "w a1 a3\n");
        let vaf = "arg(a).\narg(b).\natt(a,b).\natt(b,a).\nval(a,cheap).\nval(b,time).\nvalpref(cheap,time).\n";
        assert_eq!(answer(Format::Apx, vaf), "w a\n");
        // Attacks may come before declarations.
        assert_eq!(
            answer(Format::Apx, "att(x,y).\narg(y).\narg(x).\n"),
            "w x\n"
        );
        let fw = Framework::parse(Format::Apx, b"arg(a).\narg(b).\n").unwrap();
        assert_eq!(fw.find("b"), Some(1));
        assert_eq!(fw.find("c"), None);
    }

    #[test]
    fn apx_errors() {
        let cases: &[(&str, usize, &str)] = &[
            (
                "arg(a).\natt(a,b).\n",
                2,
                "argument b is not declared with arg(b).",
            ),
            ("arg(a)\n", 1, "expected . after arg"),
            ("arg(a).\n\narg a.\n", 3, "expected ( after arg"),
            ("arg(a,b).\n", 1, "arg takes one name"),
            ("arg(a).\natt(a).\n", 2, "att takes two names"),
            ("arg(a).\nfoo(a).\n", 2, "unknown predicate foo"),
            ("arg(a).\n(a).\n", 2, "expected a statement"),
            ("arg().\n", 1, "expected a name"),
            ("arg(a;\n", 1, "expected , or )"),
            (
                "arg(a).\nval(a,x).\nval(a,y).\n",
                3,
                "already has a value (line 2)",
            ),
            (
                "arg(a).\nvalpref(x,y).\nvalpref(y,x).\n",
                2,
                "preference cycle",
            ),
        ];
        for (text, line, reason) in cases {
            let (l, r) = failure(Format::Apx, text);
            assert!(l == *line && r.contains(reason), "{text:?}: got {l}: {r}");
        }
    }

    #[test]
    fn detection_and_names() {
        assert_eq!(Format::detect(Path::new("x.af"), b""), Format::Iccma);
        assert_eq!(Format::detect(Path::new("x.vaf"), b""), Format::Vaf);
        assert_eq!(Format::detect(Path::new("x.apx"), b""), Format::Apx);
        assert_eq!(
            Format::detect(Path::new("x"), b"# c\np vaf 2\n"),
            Format::Vaf
        );
        assert_eq!(
            Format::detect(Path::new("x.txt"), b"p af 2\n"),
            Format::Iccma
        );
        assert_eq!(Format::detect(Path::new("x"), b"arg(a).\n"), Format::Apx);
        let fw = Framework::parse(Format::Iccma, b"p af 3\n").unwrap();
        assert_eq!(
            (fw.find("3"), fw.find("0"), fw.find("4"), fw.find("x")),
            (Some(2), None, None, None)
        );
    }
}
