//! A streaming pass over URDF text before urdf-rs parses it.
//!
//! urdf-rs builds a recursive DOM (so absurdly deep XML overflows the stack), drops number
//! tokens it cannot parse (`xyz="0.1 m 0.2 0.3"` reads as three numbers), and fills an absent
//! `<limit>` with zeros that cannot be told from an explicit `velocity="0"`. This pass, which
//! allocates only for what it reports, catches all of that first, and detects unexpanded xacro
//! from the document itself — never from comments, where xacro-generated files keep their
//! `${...}` expressions.

use std::collections::HashSet;

use quick_xml::NsReader;
use quick_xml::events::{BytesStart, Event};
use quick_xml::name::ResolveResult;

use crate::error::Error;

/// Largest URDF text accepted, in bytes. Vendor URDFs are well under a megabyte (meshes live in
/// separate files); this bounds parse time and memory.
pub const MAX_URDF_BYTES: usize = 32 << 20;

/// Deepest element nesting accepted. URDF needs 5 levels (`robot/link/visual/geometry/mesh`);
/// `<gazebo>` plugin blocks add a few more.
pub const MAX_URDF_DEPTH: usize = 64;

/// Attributes that hold a fixed number of numbers: (element, attribute, count).
const NUMBER_LISTS: [(&[u8], &[u8], usize); 6] = [
    (b"origin", b"xyz", 3),
    (b"origin", b"rpy", 3),
    (b"axis", b"xyz", 3),
    (b"box", b"size", 3),
    (b"mesh", b"scale", 3),
    (b"color", b"rgba", 4),
];

/// What the pass learned that urdf-rs does not keep.
#[derive(Debug, Clone, Default)]
pub(crate) struct Scan {
    /// Names of the `<robot>`'s joints that have a `<limit>` element.
    pub joints_with_limit: HashSet<String>,
}

/// Checks size, depth, xacro leftovers and number lists; collects which joints have a limit.
pub(crate) fn scan(text: &str) -> Result<Scan, Error> {
    if text.len() > MAX_URDF_BYTES {
        return Err(Error::TooLarge {
            bytes: text.len(),
            limit: MAX_URDF_BYTES,
        });
    }
    let mut reader = NsReader::from_str(text);
    let mut out = Scan::default();
    let mut depth = 0usize;
    // The `<robot>`'s joint we are inside, if any (depth 2 is its direct child).
    let mut joint: Option<String> = None;
    loop {
        let pos = reader.buffer_position();
        let line = || line_at(text, pos);
        let (ns, event) = match reader.read_resolved_event() {
            Ok(r) => r,
            Err(e) => {
                let message = e.to_string();
                return Err(Error::Parse {
                    message: format!("line {}: {message}", line_at(text, reader.error_position())),
                });
            }
        };
        let (element, opens) = match &event {
            Event::Start(e) => (e, true),
            Event::Empty(e) => (e, false),
            Event::End(_) => {
                if depth == 2 {
                    joint = None;
                }
                depth = depth.saturating_sub(1);
                continue;
            }
            Event::Eof => break,
            _ => continue,
        };
        if depth + 1 > MAX_URDF_DEPTH {
            return Err(Error::TooDeep {
                line: line(),
                limit: MAX_URDF_DEPTH,
            });
        }
        let in_xacro = match &ns {
            ResolveResult::Bound(n) => contains(n.as_ref(), b"xacro"),
            ResolveResult::Unknown(p) => p.as_slice() == b"xacro",
            ResolveResult::Unbound => false,
        };
        let name = element.name();
        let local = name.local_name();
        if in_xacro {
            return Err(Error::UnexpandedXacro {
                line: line(),
                found: format!("element <{}>", lossy(name.as_ref())),
            });
        }
        check_attributes(element, local.as_ref(), line)?;
        match (depth, local.as_ref()) {
            (1, b"joint") if opens => joint = attribute(element, b"name"),
            (2, b"limit") => {
                if let Some(j) = &joint {
                    out.joints_with_limit.insert(j.clone());
                }
            }
            _ => {}
        }
        if opens {
            depth += 1;
        }
    }
    Ok(out)
}

/// Rejects xacro substitutions in attribute values and number lists that do not hold exactly
/// their count of numbers.
fn check_attributes(
    element: &BytesStart,
    local: &[u8],
    line: impl Fn() -> usize,
) -> Result<(), Error> {
    for a in element.attributes().with_checks(false) {
        let a = a.map_err(|e| Error::Parse {
            message: format!("line {}: {e}", line()),
        })?;
        let value = a.value.as_ref();
        let key = a.key.as_ref();
        if contains(value, b"${") || contains(value, b"$(") || key.starts_with(b"xacro:") {
            return Err(Error::UnexpandedXacro {
                line: line(),
                found: format!("attribute {}=\"{}\"", lossy(key), lossy(value)),
            });
        }
        for &(el, attr, count) in &NUMBER_LISTS {
            if el == local && attr == key && !holds_numbers(value, count) {
                return Err(Error::MalformedNumbers {
                    line: line(),
                    element: lossy(el),
                    attribute: lossy(attr),
                    value: lossy(value),
                    expected: count,
                });
            }
        }
    }
    Ok(())
}

/// Whether `value` is exactly `count` whitespace-separated numbers.
fn holds_numbers(value: &[u8], count: usize) -> bool {
    let Ok(s) = std::str::from_utf8(value) else {
        return false;
    };
    let mut n = 0;
    for token in s.split_whitespace() {
        if token.parse::<f64>().is_err() {
            return false;
        }
        n += 1;
    }
    n == count
}

fn attribute(element: &BytesStart, key: &[u8]) -> Option<String> {
    element
        .attributes()
        .with_checks(false)
        .flatten()
        .find(|a| a.key.as_ref() == key)
        .map(|a| lossy(&a.value))
}

fn contains(haystack: &[u8], needle: &[u8]) -> bool {
    haystack.windows(needle.len()).any(|w| w == needle)
}

fn lossy(bytes: &[u8]) -> String {
    String::from_utf8_lossy(bytes).into_owned()
}

/// The 1-based line of a byte offset.
fn line_at(text: &str, pos: u64) -> usize {
    let end = usize::try_from(pos).unwrap_or(usize::MAX).min(text.len());
    1 + text.as_bytes()[..end]
        .iter()
        .filter(|&&b| b == b'\n')
        .count()
}
