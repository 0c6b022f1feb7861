//! Shared helpers of the text readers and writers: whole-file reading, exact decimal
//! number parsing and formatting with a power-of-ten unit shift, and atomic writes.
//!
//! Unit conversion between millimetres/centimetres and metres is done on the *decimal text*
//! (the exponent of the number is shifted), never by multiplying binary floats. Parsing
//! `"469.8"` mm therefore yields exactly the double nearest to 0.4698 m, and writing that
//! double back in mm gives `"469.8"` again, so read → write → read is bit-exact in any unit.

use crate::error::{MocapError, Result};
use std::fmt::Write as _;
use std::io::Write as _;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicUsize, Ordering};

/// Reads a whole file as text (invalid UTF-8 is replaced, which then fails as a malformed
/// number wherever it matters).
pub(crate) fn read_text(path: &Path) -> Result<String> {
    let bytes = std::fs::read(path)
        .map_err(|e| MocapError::file(path, format!("cannot read the file: {e}")))?;
    Ok(match String::from_utf8(bytes) {
        Ok(s) => s,
        Err(e) => String::from_utf8_lossy(e.as_bytes()).into_owned(),
    })
}

/// Why a token is not an acceptable number.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum NumError {
    /// Not a number at all.
    Malformed,
    /// `inf`, `infinity` or a value overflowing f64.
    Infinite,
}

impl NumError {
    /// Message fragment for an error: what was expected, and what was found.
    pub(crate) fn describe(self, token: &str) -> String {
        match self {
            NumError::Malformed => format!("expected a number, found '{}'", shorten(token)),
            NumError::Infinite => {
                format!(
                    "expected a finite number (or NaN for missing), found '{}'",
                    shorten(token)
                )
            }
        }
    }
}

/// Truncates long tokens for error messages.
pub(crate) fn shorten(s: &str) -> String {
    if s.chars().count() > 40 {
        let t: String = s.chars().take(40).collect();
        format!("{t}...")
    } else {
        s.to_string()
    }
}

/// True for the spellings of a missing value that lab software writes.
pub(crate) fn is_nan_token(s: &str) -> bool {
    let t = s.trim_start_matches(['+', '-']);
    t.eq_ignore_ascii_case("nan")
        || t.eq_ignore_ascii_case("1.#QNAN")
        || t.eq_ignore_ascii_case("1.#IND")
        || t.eq_ignore_ascii_case("nan(ind)")
}

/// Parses a decimal number and multiplies it by `10^exp10` exactly (on the decimal text),
/// returning the correctly rounded double. NaN spellings give NaN. Infinite values are
/// refused. `token` must already be trimmed.
pub(crate) fn parse_scaled(token: &str, exp10: i32) -> std::result::Result<f64, NumError> {
    if token.is_empty() {
        return Err(NumError::Malformed);
    }
    if is_nan_token(token) {
        return Ok(f64::NAN);
    }
    // Only digits, sign, point and exponent are accepted (this refuses "inf", "0x10", ...).
    let bytes = token.as_bytes();
    let mut epos = None;
    let mut seen_digit = false;
    for (i, &b) in bytes.iter().enumerate() {
        match b {
            b'0'..=b'9' => seen_digit = true,
            b'.' | b'+' | b'-' => {}
            b'e' | b'E' if epos.is_none() => epos = Some(i),
            _ => {
                let t = token.trim_start_matches(['+', '-']);
                if t.eq_ignore_ascii_case("inf") || t.eq_ignore_ascii_case("infinity") {
                    return Err(NumError::Infinite);
                }
                return Err(NumError::Malformed);
            }
        }
    }
    if !seen_digit {
        return Err(NumError::Malformed);
    }
    let v = if exp10 == 0 {
        token.parse::<f64>().map_err(|_| NumError::Malformed)?
    } else {
        let (mant, exp) = match epos {
            Some(p) => {
                let e: i64 = token[p + 1..].parse().map_err(|_| NumError::Malformed)?;
                (&token[..p], e)
            }
            None => (token, 0i64),
        };
        if mant.bytes().any(|b| b == b'e' || b == b'E') {
            return Err(NumError::Malformed);
        }
        let e = exp.saturating_add(exp10 as i64).clamp(-100_000, 100_000);
        // Small stack buffer: "<mantissa>e<exp>" without a heap allocation.
        let mut buf = [0u8; 96];
        if mant.len() + 12 > buf.len() {
            let s = format!("{mant}e{e}");
            s.parse::<f64>().map_err(|_| NumError::Malformed)?
        } else {
            buf[..mant.len()].copy_from_slice(mant.as_bytes());
            let mut n = mant.len();
            buf[n] = b'e';
            n += 1;
            let mut cur = std::io::Cursor::new(&mut buf[n..]);
            write!(cur, "{e}").map_err(|_| NumError::Malformed)?;
            n += cur.position() as usize;
            let s = std::str::from_utf8(&buf[..n]).map_err(|_| NumError::Malformed)?;
            s.parse::<f64>().map_err(|_| NumError::Malformed)?
        }
    };
    if v.is_infinite() {
        return Err(NumError::Infinite);
    }
    Ok(v)
}

/// Appends `x * 10^exp10` to `out` in the shortest decimal form that reads back (with
/// [`parse_scaled`] and `-exp10`) to exactly `x`. NaN is written as `NaN`. Plain decimal
/// notation is used for decimal exponents in `-7..17`, scientific (`1.5e-9`) otherwise.
/// `scratch` is a reusable buffer (no allocation once it has grown).
pub(crate) fn push_scaled(out: &mut String, scratch: &mut String, x: f64, exp10: i32) {
    if x.is_nan() {
        out.push_str("NaN");
        return;
    }
    if x.is_infinite() {
        // Never produced by the readers; written so that a reader refuses it loudly.
        out.push_str(if x > 0.0 { "inf" } else { "-inf" });
        return;
    }
    scratch.clear();
    let _ = write!(scratch, "{x:e}");
    let (mant, exp) = scratch
        .split_once('e')
        .expect("LowerExp always writes an exponent");
    let exp: i64 = exp.parse().expect("LowerExp exponent is an integer");
    let (neg, mant) = match mant.strip_prefix('-') {
        Some(m) => (true, m),
        None => (false, mant),
    };
    if neg {
        out.push('-');
    }
    // digits d1 d2 ... dn, value = d1.d2...dn * 10^e
    let e = exp + exp10 as i64;
    let mut digits = [0u8; 32];
    let mut nd = 0;
    for b in mant.bytes() {
        if b != b'.' {
            digits[nd] = b;
            nd += 1;
        }
    }
    let digits = &digits[..nd];
    if digits == b"0" {
        out.push('0');
        return;
    }
    if (0..17).contains(&e) {
        let int_len = e as usize + 1;
        for i in 0..int_len {
            out.push(digits.get(i).map_or('0', |&d| d as char));
        }
        if nd > int_len {
            out.push('.');
            for &d in &digits[int_len..] {
                out.push(d as char);
            }
        }
    } else if (-7..0).contains(&e) {
        out.push_str("0.");
        for _ in 0..(-e - 1) {
            out.push('0');
        }
        for &d in digits {
            out.push(d as char);
        }
    } else {
        out.push(digits[0] as char);
        if nd > 1 {
            out.push('.');
            for &d in &digits[1..] {
                out.push(d as char);
            }
        }
        let _ = write!(out, "e{e}");
    }
}

/// Shortest round-trip decimal text of `x` (no unit shift).
pub(crate) fn fmt_f64(x: f64) -> String {
    let mut out = String::new();
    let mut scratch = String::new();
    push_scaled(&mut out, &mut scratch, x, 0);
    out
}

static TMP_COUNTER: AtomicUsize = AtomicUsize::new(0);

/// Writes `contents` to `path` atomically: the bytes go to a temporary file in the same
/// directory, which is flushed, synced and renamed over `path`. On any failure the temporary
/// file is removed and `path` is untouched, so an output is either complete or absent.
pub(crate) fn write_atomic(path: &Path, contents: &[u8]) -> Result<()> {
    let dir = match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d.to_path_buf(),
        _ => PathBuf::from("."),
    };
    let name = path
        .file_name()
        .ok_or_else(|| MocapError::file(path, "the output path has no file name"))?;
    let tmp = dir.join(format!(
        ".{}.{}.{}.tmp",
        name.to_string_lossy(),
        std::process::id(),
        TMP_COUNTER.fetch_add(1, Ordering::Relaxed)
    ));
    let result = (|| -> std::io::Result<()> {
        let mut f = std::fs::File::create(&tmp)?;
        f.write_all(contents)?;
        f.flush()?;
        f.sync_all()?;
        drop(f);
        std::fs::rename(&tmp, path)
    })();
    result.map_err(|e| {
        let _ = std::fs::remove_file(&tmp);
        MocapError::file(path, format!("cannot write the file: {e}"))
    })
}

/// Splits a data line into fields: on tabs when the line has any, else on runs of
/// whitespace. Fields are trimmed.
pub(crate) fn split_fields(line: &str) -> FieldIter<'_> {
    if line.contains('\t') {
        FieldIter::Tab(line.split('\t'))
    } else {
        FieldIter::Ws(line.split_whitespace())
    }
}

/// Iterator of [`split_fields`].
pub(crate) enum FieldIter<'a> {
    Tab(std::str::Split<'a, char>),
    Ws(std::str::SplitWhitespace<'a>),
}

impl<'a> Iterator for FieldIter<'a> {
    type Item = &'a str;
    fn next(&mut self) -> Option<&'a str> {
        match self {
            FieldIter::Tab(s) => s.next().map(str::trim),
            FieldIter::Ws(s) => s.next(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn scaled_round_trip_is_exact() {
        let mut out = String::new();
        let mut scratch = String::new();
        let mut state = 0x1234_5678_9abc_def0u64;
        for i in 0..20000 {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            let x = match i % 4 {
                0 => f64::from_bits(state),
                1 => (state % 2_000_000) as f64 / 1000.0 - 1000.0,
                2 => (state as f64 / u64::MAX as f64 - 0.5) * 3.0,
                _ => (state % 100_000) as f64 * 1e-7,
            };
            if !x.is_finite() {
                continue;
            }
            for exp10 in [0, 2, 3, -3] {
                out.clear();
                push_scaled(&mut out, &mut scratch, x, exp10);
                let back = parse_scaled(&out, -exp10).unwrap();
                assert_eq!(
                    back.to_bits(),
                    x.to_bits(),
                    "{x:e} via '{out}' shift {exp10}"
                );
            }
        }
    }

    #[test]
    fn parse_scaled_examples() {
        assert_eq!(parse_scaled("469.8", -3).unwrap(), 0.4698);
        assert_eq!(parse_scaled("1.5e2", -2).unwrap(), 1.5);
        assert_eq!(parse_scaled("-12", -2).unwrap(), -0.12);
        assert!(parse_scaled("NaN", -3).unwrap().is_nan());
        assert_eq!(parse_scaled("inf", 0), Err(NumError::Infinite));
        assert_eq!(parse_scaled("1e400", 0), Err(NumError::Infinite));
        assert_eq!(parse_scaled("abc", 0), Err(NumError::Malformed));
        assert_eq!(parse_scaled("1.2.3", -3), Err(NumError::Malformed));
        assert_eq!(parse_scaled("e5", -3), Err(NumError::Malformed));
        assert_eq!(parse_scaled("", 0), Err(NumError::Malformed));
        assert_eq!(fmt_f64(0.4698), "0.4698");
        assert_eq!(fmt_f64(-0.5e-9), "-5e-10");
        assert_eq!(fmt_f64(1e20), "1e20");
        assert_eq!(fmt_f64(120.0), "120");
        let mut out = String::new();
        push_scaled(&mut out, &mut String::new(), 0.4698, 3);
        assert_eq!(out, "469.8");
    }
}
