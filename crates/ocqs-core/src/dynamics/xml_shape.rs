//! A look at the shape of URDF text before the XML parser sees it.
//!
//! The XML parsers under `urdf-rs` recurse once per nesting level, so a hostile file with 10⁵
//! nested elements overflows the thread's stack — an abort no caller can catch. URDF itself is
//! shallow (robot › link › visual › geometry › mesh is five levels; vendor extensions such as
//! `<gazebo>` plugins add a few more), so this scan refuses nesting deeper than
//! [`MAX_XML_DEPTH`] with a [`Error::Task`], without recursing itself. It also names what a
//! truncated file or one without elements lacks, which the parser's own messages do not.

use crate::error::{Error, Location, Result};

/// Deepest element nesting accepted in a URDF. Far above any real robot description, far below
/// what overflows a 2 MiB thread stack in the parser (between 10³ and 3·10³ levels, measured).
pub const MAX_XML_DEPTH: usize = 256;

/// How many of the innermost unclosed elements a truncation message names.
const SHOWN_OPEN: usize = 5;

fn err(source: &str, msg: impl std::fmt::Display) -> Error {
    Error::task(
        Location::field("urdf"),
        format!("{source}: malformed URDF: {msg}"),
    )
}

/// Byte offset just past the first `end` at or after `from`, or `None`.
fn skip_past(text: &[u8], from: usize, end: &[u8]) -> Option<usize> {
    text.get(from..)?
        .windows(end.len())
        .position(|w| w == end)
        .map(|p| from + p + end.len())
}

/// The end of a tag that starts at `from` (just after `<`): the offset of its `>`, honouring
/// quoted attribute values (which may hold `>`).
fn tag_end(text: &[u8], from: usize) -> Option<usize> {
    let mut quote: Option<u8> = None;
    for (k, &c) in text.get(from..)?.iter().enumerate() {
        match (quote, c) {
            (Some(q), _) if c == q => quote = None,
            (Some(_), _) => {}
            (None, b'"' | b'\'') => quote = Some(c),
            (None, b'>') => return Some(from + k),
            _ => {}
        }
    }
    None
}

/// The element name of a start or end tag body (`name attr="…"` → `name`).
fn tag_name(body: &[u8]) -> String {
    let end = body
        .iter()
        .position(|c| c.is_ascii_whitespace() || *c == b'/' || *c == b'>')
        .unwrap_or(body.len());
    String::from_utf8_lossy(&body[..end]).into_owned()
}

/// Check that `xml` has at least one element, nests no deeper than [`MAX_XML_DEPTH`] and closes
/// every element it opens. Anything finer (mismatched names, bad attributes) is left to the
/// parser, whose messages then name it.
pub fn check_shape(xml: &str, source: &str) -> Result<()> {
    let text = xml.as_bytes();
    let mut open: Vec<String> = Vec::new();
    let mut elements = 0usize;
    let mut at = 0;
    while let Some(p) = text[at..].iter().position(|&c| c == b'<') {
        let start = at + p + 1;
        let rest = &text[start..];
        let (next, closes_as) = if rest.starts_with(b"!--") {
            (skip_past(text, start + 3, b"-->"), "a comment <!-- … -->")
        } else if rest.starts_with(b"![CDATA[") {
            (
                skip_past(text, start + 8, b"]]>"),
                "a <![CDATA[ … ]]> section",
            )
        } else if rest.starts_with(b"?") {
            (skip_past(text, start + 1, b"?>"), "a <? … ?> declaration")
        } else if rest.starts_with(b"!") {
            (tag_end(text, start).map(|e| e + 1), "a <! … > declaration")
        } else {
            let Some(end) = tag_end(text, start) else {
                let name = tag_name(rest);
                return Err(err(
                    source,
                    format!("the text ends inside the tag <{name} (truncated?)"),
                ));
            };
            let body = &text[start..end];
            if let Some(closing) = body.strip_prefix(b"/") {
                if open.pop().is_none() {
                    return Err(err(
                        source,
                        format!(
                            "</{}> closes an element that was never opened",
                            tag_name(closing)
                        ),
                    ));
                }
            } else if body.last() != Some(&b'/') {
                open.push(tag_name(body));
                elements += 1;
                if open.len() > MAX_XML_DEPTH {
                    return Err(err(
                        source,
                        format!(
                            "elements nest deeper than {MAX_XML_DEPTH} levels (at <{}>); no robot description needs that",
                            open[open.len() - 1]
                        ),
                    ));
                }
            } else {
                elements += 1;
            }
            (Some(end + 1), "")
        };
        match next {
            Some(n) => at = n,
            None => {
                return Err(err(
                    source,
                    format!("the text ends inside {closes_as} (truncated?)"),
                ))
            }
        }
    }
    if let Some(name) = open.last() {
        let shown = &open[open.len().saturating_sub(SHOWN_OPEN)..];
        let mut chain: Vec<String> = shown.iter().map(|n| format!("<{n}>")).collect();
        if shown.len() < open.len() {
            chain.insert(0, "…".to_string());
        }
        return Err(err(
            source,
            format!(
                "the text ends before <{name}> is closed (still open: {}; truncated?)",
                chain.join(" › ")
            ),
        ));
    }
    if elements == 0 {
        return Err(err(
            source,
            "no XML element at all (expected <robot name=\"…\"> … </robot>)",
        ));
    }
    Ok(())
}
