//! The field path of a position in scenario text (`world.Airships.mission.on_faulty`), for syntax
//! errors: the parser knows only the line and column, and a reader of a 200-line file wants the
//! field too. Written as `idcfd sweep --vary` writes paths: struct fields by name, a struct
//! variant by its name (`Airships`), list items by index (`faults[0]`).

/// One open parenthesis or bracket on the way to the position.
#[derive(Debug)]
struct Frame {
    /// The variant or struct name written before `(` (`Airships`), if any.
    name: Option<String>,
    /// A list (`[`): the index of the current item.
    index: Option<usize>,
    /// A struct: the field whose value the position is in.
    key: Option<String>,
}

/// The field path at 1-based (`line`, `col`) of `text`; empty at the top level or if the text
/// before it does not nest (strings and comments are skipped).
pub(crate) fn field_path_at(text: &str, line: usize, col: usize) -> String {
    let start: usize = text.split('\n').take(line.saturating_sub(1)).map(|l| l.len() + 1).sum();
    let here = text.get(start..).and_then(|t| t.split('\n').next()).unwrap_or("");
    let at = start + here.char_indices().nth(col.saturating_sub(1)).map_or(here.len(), |(b, _)| b);
    let bytes = &text.as_bytes()[..at.min(text.len())];
    let mut stack: Vec<Frame> = Vec::new();
    let mut ident: Option<(usize, usize)> = None;
    let mut i = 0;
    while i < bytes.len() {
        let b = bytes[i];
        match b {
            b'"' => {
                i += 1;
                while i < bytes.len() && bytes[i] != b'"' {
                    i += if bytes[i] == b'\\' { 2 } else { 1 };
                }
                ident = None;
            }
            b'/' if bytes.get(i + 1) == Some(&b'/') => {
                while i < bytes.len() && bytes[i] != b'\n' {
                    i += 1;
                }
            }
            b'/' if bytes.get(i + 1) == Some(&b'*') => {
                i += 2;
                while i + 1 < bytes.len() && !(bytes[i] == b'*' && bytes[i + 1] == b'/') {
                    i += 1;
                }
                i += 1;
            }
            b'(' | b'[' => {
                let name = ident.take().map(|(s, e)| text[s..e].to_owned());
                stack.push(Frame { name, index: (b == b'[').then_some(0), key: None });
            }
            b')' | b']' => {
                stack.pop();
                ident = None;
            }
            b',' => {
                if let Some(f) = stack.last_mut() {
                    f.key = None;
                    if let Some(k) = f.index.as_mut() {
                        *k += 1;
                    }
                }
                ident = None;
            }
            b':' => {
                if let (Some((s, e)), Some(f)) = (ident.take(), stack.last_mut()) {
                    f.key = Some(text[s..e].to_owned());
                }
            }
            _ if b.is_ascii_alphanumeric() || b == b'_' => {
                let s = i;
                while i < bytes.len() && (bytes[i].is_ascii_alphanumeric() || bytes[i] == b'_') {
                    i += 1;
                }
                ident = Some((s, i));
                continue;
            }
            _ => {}
        }
        i += 1;
    }
    let mut path = String::new();
    for f in &stack {
        if let Some(n) = &f.name {
            push(&mut path, n);
        }
        if let Some(k) = f.index {
            path.push_str(&format!("[{k}]"));
        }
        if let Some(k) = &f.key {
            push(&mut path, k);
        }
    }
    path
}

fn push(path: &mut String, part: &str) {
    if !path.is_empty() {
        path.push('.');
    }
    path.push_str(part);
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fields_variants_and_list_items_make_the_path() {
        let text = "(\n  name: \"a, (b)\", // a comment: (\n  world: Airships(\n    faults: [\n      (vehicle: 2),\n      (vehicle: 5, kind: Flaot),\n    ],\n    mission: (on_faulty: Abandon),\n  ),\n)";
        // `Flaot` on line 6, `Abandon` on line 8.
        let col = |line: usize, word: &str| text.split('\n').nth(line - 1).unwrap().find(word).unwrap() + 1;
        assert_eq!(field_path_at(text, 6, col(6, "Flaot")), "world.Airships.faults[1].kind");
        assert_eq!(field_path_at(text, 8, col(8, "Abandon")), "world.Airships.mission.on_faulty");
        assert_eq!(field_path_at(text, 2, col(2, "name")), "");
    }
}
