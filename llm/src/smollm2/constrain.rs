//! The answer's grammar: an automaton over bytes that accepts exactly the prefixes of the
//! normalised tool call of [`crate::tools`], in its canonical spacing:
//!
//! ```text
//! {"tool": "NAME", "args": {"a": 1.5, "b": "text"}, "reason": "text"}
//! ```
//!
//! - The spacing is forced: `": "` after a key, `", "` between members, nothing else. The
//!   model chooses only the tool, the values and the reason; every other byte is fixed.
//! - `NAME` is one of the request's tools; `args` holds exactly that tool's [`ArgSpec`]s,
//!   in order (`{}` for none).
//! - A number is `-?(0|[1-9][0-9]{0,3})(\.[0-9]{1,2})?`: at most 4 integer digits and 2
//!   decimals, no exponent (±9999.99 m covers any mission disk).
//! - A string (a text argument, at most its `max_chars` characters; the reason, at most
//!   [`REASON_MAX_CHARS`]) is valid UTF-8 without control characters; the only escapes are
//!   `\"`, `\\` and `\/`, each one character.
//!
//! [`Matcher`] is the incremental automaton (`Copy`, so a decoder tries a token on a copy);
//! [`ToolGrammar::accepts_prefix`] and [`ToolGrammar::is_complete`] wrap it for whole
//! strings.

use crate::error::LlmError;
use crate::tools::{ArgKind, ArgSpec, ToolSpec};

/// The most characters of the answer's `reason`.
pub const REASON_MAX_CHARS: usize = 200;

/// The most integer digits of a number argument.
pub const NUMBER_MAX_INT_DIGITS: u8 = 4;

/// The most decimals of a number argument.
pub const NUMBER_MAX_DECIMALS: u8 = 2;

/// The answer's fixed start, up to the tool's name.
const HEAD: &[u8] = b"{\"tool\": \"";

/// One piece of a tool's answer after its name.
#[derive(Clone, Debug, PartialEq, Eq)]
enum Segment {
    /// Fixed bytes.
    Literal(Vec<u8>),
    /// A number (ended by the next literal's first byte).
    Number,
    /// A string's contents and its closing quote.
    Text {
        /// The most characters.
        max_chars: usize,
    },
}

/// One tool's name (as it appears between the quotes) and what follows it.
#[derive(Clone, Debug)]
struct ToolPlan {
    name: Vec<u8>,
    segments: Vec<Segment>,
}

/// The grammar of one request's answer: its tool set, compiled.
#[derive(Clone, Debug)]
pub struct ToolGrammar {
    tools: Vec<ToolPlan>,
}

/// A JSON string literal's inside (what goes between the quotes).
fn json_inside(text: &str) -> Vec<u8> {
    let quoted = serde_json::Value::String(text.to_owned()).to_string();
    let bytes = quoted.into_bytes();
    bytes
        .get(1..bytes.len().saturating_sub(1))
        .map(<[u8]>::to_vec)
        .unwrap_or_default()
}

impl ToolGrammar {
    /// Compiles a tool set; fails on an empty one.
    pub fn new(tools: &[ToolSpec]) -> Result<Self, LlmError> {
        if tools.is_empty() {
            return Err(LlmError::Unsupported(
                "a request with no tools: the answer must call one".into(),
            ));
        }
        let tools = tools
            .iter()
            .map(|tool| ToolPlan {
                name: json_inside(&tool.name),
                segments: plan(&tool.args),
            })
            .collect();
        Ok(Self { tools })
    }

    /// A matcher at the start of the answer.
    pub fn matcher(&self) -> Matcher<'_> {
        Matcher {
            grammar: self,
            pos: Pos::Head(0),
        }
    }

    /// Whether `text` can be continued into a complete answer.
    pub fn accepts_prefix(&self, text: &str) -> bool {
        let mut m = self.matcher();
        m.push_bytes(text.as_bytes())
    }

    /// Whether `text` is a complete answer.
    pub fn is_complete(&self, text: &str) -> bool {
        let mut m = self.matcher();
        m.push_bytes(text.as_bytes()) && m.is_complete()
    }

    fn segment(&self, tool: usize, seg: usize) -> Option<&Segment> {
        self.tools.get(tool).and_then(|t| t.segments.get(seg))
    }

    fn name(&self, tool: usize) -> &[u8] {
        self.tools.get(tool).map_or(&[], |t| t.name.as_slice())
    }

    /// The first tool whose name starts with `prefix` and goes on with `byte`.
    fn extend_name(&self, prefix: &[u8], byte: u8) -> Option<usize> {
        self.tools
            .iter()
            .position(|t| t.name.starts_with(prefix) && t.name.get(prefix.len()) == Some(&byte))
    }

    /// The first tool whose name is exactly `prefix`.
    fn exact_name(&self, prefix: &[u8]) -> Option<usize> {
        self.tools.iter().position(|t| t.name == prefix)
    }
}

/// The segments after a tool's name: `", "args": {`, its arguments, `}, "reason": "`, the
/// reason and the closing `}`; adjacent literals joined.
fn plan(args: &[ArgSpec]) -> Vec<Segment> {
    let mut segments = Vec::new();
    let mut literal: Vec<u8> = b"\", \"args\": {".to_vec();
    for (k, arg) in args.iter().enumerate() {
        if k > 0 {
            literal.extend_from_slice(b", ");
        }
        literal.push(b'"');
        literal.extend(json_inside(&arg.name));
        literal.extend_from_slice(b"\": ");
        match arg.kind {
            ArgKind::Number => {
                segments.push(Segment::Literal(std::mem::take(&mut literal)));
                segments.push(Segment::Number);
            }
            ArgKind::Text { max_chars } => {
                literal.push(b'"');
                segments.push(Segment::Literal(std::mem::take(&mut literal)));
                segments.push(Segment::Text { max_chars });
            }
        }
    }
    literal.extend_from_slice(b"}, \"reason\": \"");
    segments.push(Segment::Literal(literal));
    segments.push(Segment::Text {
        max_chars: REASON_MAX_CHARS,
    });
    segments.push(Segment::Literal(b"}".to_vec()));
    segments
}

/// Where a number is.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Num {
    Start,
    Minus,
    Zero,
    Int(u8),
    Dot,
    Frac(u8),
}

impl Num {
    fn step(self, b: u8) -> Option<Self> {
        let digit = b.is_ascii_digit();
        match (self, b) {
            (Self::Start, b'-') => Some(Self::Minus),
            (Self::Start | Self::Minus, b'0') => Some(Self::Zero),
            (Self::Start | Self::Minus, _) if digit => Some(Self::Int(1)),
            (Self::Zero | Self::Int(_), b'.') => Some(Self::Dot),
            (Self::Int(n), _) if digit && n < NUMBER_MAX_INT_DIGITS => Some(Self::Int(n + 1)),
            (Self::Dot, _) if digit => Some(Self::Frac(1)),
            (Self::Frac(n), _) if digit && n < NUMBER_MAX_DECIMALS => Some(Self::Frac(n + 1)),
            _ => None,
        }
    }

    fn is_complete(self) -> bool {
        matches!(self, Self::Zero | Self::Int(_) | Self::Frac(_))
    }
}

/// Where a string is.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
struct Text {
    /// Characters so far (an escape or a multi-byte character counts from its first byte).
    chars: usize,
    /// The most characters.
    max_chars: usize,
    /// After a backslash.
    escape: bool,
    /// The bytes of a multi-byte character begun.
    partial: [u8; 4],
    /// How many of them.
    partial_len: u8,
}

/// What a string does with a byte.
enum TextStep {
    Stay(Text),
    Close,
}

impl Text {
    fn new(max_chars: usize) -> Self {
        Self {
            chars: 0,
            max_chars,
            escape: false,
            partial: [0; 4],
            partial_len: 0,
        }
    }

    fn step(mut self, b: u8) -> Option<TextStep> {
        if self.escape {
            self.escape = false;
            return matches!(b, b'"' | b'\\' | b'/').then_some(TextStep::Stay(self));
        }
        if self.partial_len > 0 {
            let len = usize::from(self.partial_len);
            *self.partial.get_mut(len)? = b;
            let bytes = self.partial.get(..=len)?;
            return match std::str::from_utf8(bytes) {
                Ok(s) if s.chars().any(char::is_control) => None,
                Ok(_) => {
                    self.partial_len = 0;
                    Some(TextStep::Stay(self))
                }
                Err(e) if e.error_len().is_none() => {
                    self.partial_len += 1;
                    Some(TextStep::Stay(self))
                }
                Err(_) => None,
            };
        }
        match b {
            b'"' => Some(TextStep::Close),
            _ if b < 0x20 || b == 0x7f => None,
            _ if self.chars >= self.max_chars => None,
            b'\\' => {
                self.chars += 1;
                self.escape = true;
                Some(TextStep::Stay(self))
            }
            0x00..=0x7f => {
                self.chars += 1;
                Some(TextStep::Stay(self))
            }
            _ => {
                // A valid lead byte is an incomplete sequence; a stray continuation or an
                // invalid lead is an error of its own.
                match std::str::from_utf8(&[b]) {
                    Err(e) if e.error_len().is_none() => {
                        self.chars += 1;
                        self.partial = [b, 0, 0, 0];
                        self.partial_len = 1;
                        Some(TextStep::Stay(self))
                    }
                    _ => None,
                }
            }
        }
    }

    /// The one byte a string accepts now, if only one.
    fn only_next(self) -> Option<u8> {
        (!self.escape && self.partial_len == 0 && self.chars >= self.max_chars).then_some(b'"')
    }
}

/// Where the matcher is.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Pos {
    /// In the fixed start, at this byte.
    Head(usize),
    /// In the tool's name: the first `len` bytes of tool `like`'s name so far.
    Name { like: usize, len: usize },
    /// In segment `seg` of tool `tool`'s plan.
    Seg { tool: usize, seg: usize, sub: Sub },
    /// The answer is complete.
    Done,
}

/// Where the matcher is inside a segment.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Sub {
    Literal(usize),
    Number(Num),
    Text(Text),
}

/// The incremental automaton over one request's grammar. `Copy`: try a token on a copy.
#[derive(Clone, Copy, Debug)]
pub struct Matcher<'g> {
    grammar: &'g ToolGrammar,
    pos: Pos,
}

impl Matcher<'_> {
    /// Whether the answer is complete (no byte may follow).
    pub fn is_complete(&self) -> bool {
        self.pos == Pos::Done
    }

    /// The chosen tool's index in the request's tool set, once its name is complete.
    pub fn tool(&self) -> Option<usize> {
        match self.pos {
            Pos::Seg { tool, .. } => Some(tool),
            _ => None,
        }
    }

    /// Feeds bytes; `false` (and the matcher left anywhere) at the first refused one.
    pub fn push_bytes(&mut self, bytes: &[u8]) -> bool {
        bytes.iter().all(|&b| self.push(b))
    }

    /// Feeds one byte; `false` (and the matcher unchanged) if the grammar refuses it.
    pub fn push(&mut self, b: u8) -> bool {
        match self.next_pos(b) {
            Some(pos) => {
                self.pos = pos;
                true
            }
            None => false,
        }
    }

    /// The position at the start of segment `seg` of `tool` (or the end).
    fn enter(&self, tool: usize, seg: usize) -> Pos {
        match self.grammar.segment(tool, seg) {
            None => Pos::Done,
            Some(Segment::Literal(_)) => Pos::Seg {
                tool,
                seg,
                sub: Sub::Literal(0),
            },
            Some(Segment::Number) => Pos::Seg {
                tool,
                seg,
                sub: Sub::Number(Num::Start),
            },
            Some(Segment::Text { max_chars }) => Pos::Seg {
                tool,
                seg,
                sub: Sub::Text(Text::new(*max_chars)),
            },
        }
    }

    fn next_pos(&self, b: u8) -> Option<Pos> {
        let g = self.grammar;
        match self.pos {
            Pos::Head(i) => {
                if HEAD.get(i) != Some(&b) {
                    None
                } else if i + 1 == HEAD.len() {
                    Some(Pos::Name { like: 0, len: 0 })
                } else {
                    Some(Pos::Head(i + 1))
                }
            }
            Pos::Name { like, len } => {
                let prefix = g.name(like).get(..len)?;
                if let Some(tool) = g.extend_name(prefix, b) {
                    return Some(Pos::Name {
                        like: tool,
                        len: len + 1,
                    });
                }
                let tool = g.exact_name(prefix)?;
                Matcher {
                    grammar: g,
                    pos: self.enter(tool, 0),
                }
                .next_pos(b)
            }
            Pos::Seg { tool, seg, sub } => match (sub, g.segment(tool, seg)?) {
                (Sub::Literal(i), Segment::Literal(bytes)) => {
                    if bytes.get(i) != Some(&b) {
                        None
                    } else if i + 1 == bytes.len() {
                        Some(self.enter(tool, seg + 1))
                    } else {
                        Some(Pos::Seg {
                            tool,
                            seg,
                            sub: Sub::Literal(i + 1),
                        })
                    }
                }
                (Sub::Number(num), Segment::Number) => match num.step(b) {
                    Some(num) => Some(Pos::Seg {
                        tool,
                        seg,
                        sub: Sub::Number(num),
                    }),
                    None if num.is_complete() => Matcher {
                        grammar: g,
                        pos: self.enter(tool, seg + 1),
                    }
                    .next_pos(b),
                    None => None,
                },
                (Sub::Text(text), Segment::Text { .. }) => match text.step(b)? {
                    TextStep::Stay(text) => Some(Pos::Seg {
                        tool,
                        seg,
                        sub: Sub::Text(text),
                    }),
                    TextStep::Close => Some(self.enter(tool, seg + 1)),
                },
                _ => None,
            },
            Pos::Done => None,
        }
    }

    /// The one byte the grammar accepts now, if exactly one.
    pub fn only_next(&self) -> Option<u8> {
        let g = self.grammar;
        match self.pos {
            Pos::Head(i) => HEAD.get(i).copied(),
            Pos::Name { like, len } => {
                let prefix = g.name(like).get(..len)?;
                let mut next = g
                    .tools
                    .iter()
                    .filter(|t| t.name.starts_with(prefix))
                    .map(|t| t.name.get(len).copied().unwrap_or(b'"'));
                let first = next.next()?;
                next.all(|b| b == first).then_some(first)
            }
            Pos::Seg { tool, seg, sub } => match (sub, g.segment(tool, seg)?) {
                (Sub::Literal(i), Segment::Literal(bytes)) => bytes.get(i).copied(),
                (Sub::Text(text), _) => text.only_next(),
                _ => None,
            },
            Pos::Done => None,
        }
    }

    /// The bytes the grammar forces from here (every one the only one accepted).
    pub fn forced(&self) -> Vec<u8> {
        let mut m = *self;
        let mut bytes = Vec::new();
        while let Some(b) = m.only_next() {
            if !m.push(b) {
                break;
            }
            bytes.push(b);
        }
        bytes
    }

    /// The shortest bytes that complete the answer from here: forced bytes, the first
    /// tool that fits, `0` for a number begun, an escape closed with `\`, a multi-byte
    /// character with its smallest continuation, strings closed at once.
    pub fn shortest_completion(&self) -> Vec<u8> {
        let mut m = *self;
        let mut bytes = Vec::new();
        // Each step moves on; the bound only guards against a bug looping forever.
        for _ in 0..100_000 {
            if m.is_complete() {
                break;
            }
            let Some(b) = m.shortest_next() else {
                break;
            };
            if !m.push(b) {
                break;
            }
            bytes.push(b);
        }
        bytes
    }

    fn shortest_next(&self) -> Option<u8> {
        if let Some(b) = self.only_next() {
            return Some(b);
        }
        let g = self.grammar;
        match self.pos {
            Pos::Name { like, len } => {
                let prefix = g.name(like).get(..len)?;
                if g.exact_name(prefix).is_some() {
                    Some(b'"')
                } else {
                    g.name(like).get(len).copied()
                }
            }
            Pos::Seg { tool, seg, sub } => match sub {
                Sub::Number(num) if num.is_complete() => match g.segment(tool, seg + 1) {
                    Some(Segment::Literal(bytes)) => bytes.first().copied(),
                    _ => None,
                },
                Sub::Number(_) => Some(b'0'),
                Sub::Text(text) if text.escape => Some(b'\\'),
                Sub::Text(text) if text.partial_len > 0 => {
                    (0x80..=0xbf).find(|&b| text.step(b).is_some())
                }
                Sub::Text(_) => Some(b'"'),
                Sub::Literal(_) => None,
            },
            Pos::Head(_) | Pos::Done => None,
        }
    }
}

#[cfg(test)]
#[path = "constrain_tests.rs"]
pub(crate) mod tests;
