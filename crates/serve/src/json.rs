//! The service's JSON output: exactly the CLI's (pretty, a trailing newline), optionally
//! refused past a size limit while it is written, so that a result too large to keep is never
//! held whole in memory.

use std::io::Write;

/// The JSON text of `v` as the CLI prints it.
pub fn pretty<T: serde::Serialize>(v: &T) -> Result<String, serde_json::Error> {
    let mut s = serde_json::to_string_pretty(v)?;
    s.push('\n');
    Ok(s)
}

/// Why [`pretty_within`] gave no text.
#[derive(Debug)]
pub enum Refused {
    /// The text would be longer than the limit (bytes).
    TooLarge(usize),
    /// The value does not serialise.
    Json(serde_json::Error),
}

/// A writer that fails once more than `limit` bytes are written.
struct Bounded {
    buf: Vec<u8>,
    limit: usize,
}

impl Write for Bounded {
    fn write(&mut self, b: &[u8]) -> std::io::Result<usize> {
        if self.buf.len() + b.len() > self.limit {
            return Err(std::io::Error::other("over the limit"));
        }
        self.buf.extend_from_slice(b);
        Ok(b.len())
    }

    fn flush(&mut self) -> std::io::Result<()> {
        Ok(())
    }
}

/// [`pretty`], refused as soon as the text passes `limit` bytes (its newline included).
pub fn pretty_within<T: serde::Serialize>(v: &T, limit: usize) -> Result<String, Refused> {
    let mut w = Bounded {
        buf: Vec::new(),
        limit: limit.saturating_sub(1),
    };
    match serde_json::to_writer_pretty(&mut w, v) {
        Ok(()) => {}
        Err(e) if e.is_io() => return Err(Refused::TooLarge(limit)),
        Err(e) => return Err(Refused::Json(e)),
    }
    w.buf.push(b'\n');
    String::from_utf8(w.buf)
        .map_err(|e| Refused::Json(serde_json::Error::io(std::io::Error::other(e.to_string()))))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn within_the_limit_is_the_pretty_text_and_past_it_refused() {
        let v = serde_json::json!({"a": [1, 2, 3], "b": "x"});
        let text = pretty(&v).unwrap_or_default();
        assert!(text.ends_with("}\n"));
        assert_eq!(pretty_within(&v, text.len()).ok(), Some(text.clone()));
        assert!(matches!(
            pretty_within(&v, text.len() - 1),
            Err(Refused::TooLarge(n)) if n == text.len() - 1
        ));
    }
}
