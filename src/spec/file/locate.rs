//! Where a JSON path stands in a game file's text, for the errors found after the file
//! was read whole (a name that is not a state, say): `serde_path_to_error` gives the path
//! and the line only of the errors it meets while reading.

use super::Seg;

/// The 1-based (line, column) where the value at `path` starts in `text`, if the path
/// exists (the text is valid JSON: [`parse`](super::parse) checked it).
pub fn locate(text: &str, path: &[Seg]) -> Option<(usize, usize)> {
    let b = text.as_bytes();
    let mut pos = skip_ws(b, 0);
    for seg in path {
        match (seg, b.get(pos)?) {
            (Seg::Key(k), b'{') => {
                pos = skip_ws(b, pos + 1);
                loop {
                    if b.get(pos)? == &b'}' {
                        return None;
                    }
                    let (name, after) = read_string(b, pos)?;
                    pos = skip_ws(b, skip_ws(b, after) + 1); // past the ':'
                    if &name == k {
                        break;
                    }
                    pos = skip_member(b, pos)?;
                }
            }
            (Seg::Index(i), b'[') => {
                pos = skip_ws(b, pos + 1);
                for _ in 0..*i {
                    if b.get(pos)? == &b']' {
                        return None;
                    }
                    pos = skip_member(b, pos)?;
                }
                if b.get(pos)? == &b']' {
                    return None;
                }
            }
            _ => return None,
        }
    }
    let before = &text[..pos.min(text.len())];
    let line = before.matches('\n').count() + 1;
    let column = before.rsplit('\n').next().map_or(0, |l| l.chars().count()) + 1;
    Some((line, column))
}

fn skip_ws(b: &[u8], pos: usize) -> usize {
    pos + b.iter().skip(pos).take_while(|c| c.is_ascii_whitespace()).count()
}

/// The position of the next member after the value starting at `pos` and its comma.
fn skip_member(b: &[u8], pos: usize) -> Option<usize> {
    let pos = skip_ws(b, skip_value(b, pos)?);
    Some(if b.get(pos)? == &b',' { skip_ws(b, pos + 1) } else { pos })
}

/// A JSON string starting at `pos`: its unescaped text (escapes other than `\"` and `\\`
/// kept as written, enough to compare keys) and the position after it.
fn read_string(b: &[u8], pos: usize) -> Option<(String, usize)> {
    if b.get(pos)? != &b'"' {
        return None;
    }
    let mut out = Vec::new();
    let mut i = pos + 1;
    while i < b.len() {
        match b[i] {
            b'"' => return Some((String::from_utf8(out).ok()?, i + 1)),
            b'\\' => {
                let c = *b.get(i + 1)?;
                if c == b'"' || c == b'\\' || c == b'/' {
                    out.push(c);
                } else {
                    out.extend_from_slice(&[b'\\', c]);
                }
                i += 2;
            }
            c => {
                out.push(c);
                i += 1;
            }
        }
    }
    None
}

/// The position after the JSON value starting at `pos` (no recursion: a depth count).
fn skip_value(b: &[u8], pos: usize) -> Option<usize> {
    match *b.get(pos)? {
        b'"' => Some(read_string(b, pos)?.1),
        b'{' | b'[' => {
            let (mut depth, mut i) = (0usize, pos);
            loop {
                match *b.get(i)? {
                    b'"' => {
                        i = read_string(b, i)?.1;
                        continue;
                    }
                    b'{' | b'[' => depth += 1,
                    b'}' | b']' => {
                        depth = depth.checked_sub(1)?;
                        if depth == 0 {
                            return Some(i + 1);
                        }
                    }
                    _ => {}
                }
                i += 1;
            }
        }
        _ => Some(
            pos + b[pos..]
                .iter()
                .take_while(|&&c| !matches!(c, b',' | b'}' | b']') && !c.is_ascii_whitespace())
                .count(),
        ),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::spec::file::{key, render};

    #[test]
    fn locate_finds_nested_values() {
        let text =
            "{\n  \"a\": 1,\n  \"states\": [\n    {\"name\": \"x\"},\n    {\"name\": \"y\", \"next\": \"z\"}\n  ]\n}";
        let path = [key("states"), Seg::Index(1), key("next")];
        assert_eq!(locate(text, &path), Some((5, 27)));
        assert_eq!(locate(text, &[key("a")]), Some((2, 8)));
        assert_eq!(locate(text, &[key("missing")]), None);
        assert_eq!(locate(text, &[key("states"), Seg::Index(5)]), None);
        assert_eq!(render(&path), "$.states[1].next");
    }
}
