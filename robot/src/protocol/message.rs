//! Tags, messages and their text form: `[LEAD] (12.0, -30.5) person-like shape under a slab`.
//! Coordinates are written `(x, y)` in metres, world frame; [GUIDE] carries its waypoints
//! as `(x, y) -> (x, y) -> ...`.

use glam::Vec2;
use serde::{Deserialize, Serialize};

/// The largest body accepted, bytes.
pub const MAX_BODY_BYTES: usize = 2048;

/// Who sends a message.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Sender {
    /// The aerial robot.
    Uav,
    /// The ground robot.
    Ugv,
    /// The human operator at the console.
    Operator,
}

impl Sender {
    /// Lower-case name.
    pub fn name(self) -> &'static str {
        match self {
            Sender::Uav => "uav",
            Sender::Ugv => "ugv",
            Sender::Operator => "operator",
        }
    }
}

impl std::fmt::Display for Sender {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            Sender::Uav => "UAV",
            Sender::Ugv => "UGV",
            Sender::Operator => "operator",
        })
    }
}

/// The eight tags of the paper's protocol, and the two the baselines add ([CLAIM] for
/// frontier exploration, [GRAPH] for SemGraph-LLM's shared object graph; HEROIC never
/// sends either and ignores them).
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Tag {
    /// Heartbeat with the sender's position, every 8 s.
    Position,
    /// A triangulated or triaged site.
    Lead,
    /// A verified arrival: come here.
    Converge,
    /// A vetoed site.
    NotFound,
    /// A site the sender could not reach (not blacklisted).
    Unreached,
    /// A route request.
    Help,
    /// A route answer, with waypoints.
    Guide,
    /// The mission is done.
    MissionComplete,
    /// The frontier the sender is making for (frontier-based baselines only).
    Claim,
    /// Object-graph nodes: `node <label> at (x, y); ...` (SemGraph-LLM only).
    Graph,
}

impl Tag {
    /// Every tag.
    pub const ALL: [Tag; 10] = [
        Tag::Position,
        Tag::Lead,
        Tag::Converge,
        Tag::NotFound,
        Tag::Unreached,
        Tag::Help,
        Tag::Guide,
        Tag::MissionComplete,
        Tag::Claim,
        Tag::Graph,
    ];

    /// The tag as written, without brackets.
    pub fn text(self) -> &'static str {
        match self {
            Tag::Position => "POSITION",
            Tag::Lead => "LEAD",
            Tag::Converge => "CONVERGE",
            Tag::NotFound => "NOT FOUND",
            Tag::Unreached => "UNREACHED",
            Tag::Help => "HELP",
            Tag::Guide => "GUIDE",
            Tag::MissionComplete => "MISSION COMPLETE",
            Tag::Claim => "CLAIM",
            Tag::Graph => "GRAPH",
        }
    }

    /// Whether the tag must carry a coordinate.
    pub fn needs_point(self) -> bool {
        matches!(
            self,
            Tag::Position
                | Tag::Lead
                | Tag::Converge
                | Tag::NotFound
                | Tag::Unreached
                | Tag::Help
                | Tag::Claim
                | Tag::Graph
        )
    }

    /// Whether every coordinate of the text is kept, in order ([`Message::waypoints_m`]):
    /// a [GUIDE]'s waypoints, a [GRAPH]'s nodes.
    pub fn keeps_every_point(self) -> bool {
        matches!(self, Tag::Guide | Tag::Graph)
    }
}

/// A parsed message.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Message {
    /// Who sent it.
    pub sender: Sender,
    /// Its tag; operator text may have none.
    pub tag: Option<Tag>,
    /// The free text after the tag (coordinates included, as written).
    pub body: String,
    /// The first coordinate, if any.
    pub point_m: Option<Vec2>,
    /// For [GUIDE] and [GRAPH]: every coordinate, in order.
    pub waypoints_m: Vec<Vec2>,
    /// Send time, seconds (set from the envelope).
    pub sent_at_s: f32,
    /// Sender's sequence number (set from the envelope).
    pub seq: u32,
}

impl Message {
    /// A message with a tag, a body and an optional point.
    pub fn new(sender: Sender, tag: Tag, point_m: Option<Vec2>, body: impl Into<String>) -> Self {
        Self {
            sender,
            tag: Some(tag),
            body: body.into(),
            point_m,
            waypoints_m: Vec::new(),
            sent_at_s: 0.0,
            seq: 0,
        }
    }
}

/// Why a text is not a message.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub enum ParseError {
    /// The text is longer than [`MAX_BODY_BYTES`].
    #[error("message of {0} bytes is over the {MAX_BODY_BYTES}-byte limit")]
    TooLong(usize),
    /// A robot message must open with a known tag.
    #[error("unknown or missing tag in {0:?}")]
    BadTag(String),
    /// The tag needs a coordinate and none parsed.
    #[error("[{0}] needs a coordinate (x, y)")]
    MissingPoint(&'static str),
    /// A coordinate is not a finite number.
    #[error("coordinate {0:?} is not a pair of finite numbers")]
    BadCoordinate(String),
}

/// The text form of a message: `[TAG] (x, y) body` (GUIDE: `[GUIDE] (x, y) -> ... body`;
/// GRAPH: `[GRAPH] body`, its coordinates in the body, [`graph_body`]).
pub fn format(message: &Message) -> String {
    let mut s = String::new();
    if let Some(tag) = message.tag {
        s.push('[');
        s.push_str(tag.text());
        s.push_str("] ");
    }
    if message.tag == Some(Tag::Guide) && !message.waypoints_m.is_empty() {
        let pts: Vec<String> = message.waypoints_m.iter().map(|p| coord(*p)).collect();
        s.push_str(&pts.join(" -> "));
        s.push(' ');
    } else if message.tag == Some(Tag::Graph) {
        // The nodes' coordinates are in the body.
    } else if let Some(p) = message.point_m {
        s.push_str(&coord(p));
        s.push(' ');
    }
    s.push_str(message.body.trim());
    s.trim_end().to_string()
}

fn coord(p: Vec2) -> String {
    format!("({:.1}, {:.1})", p.x, p.y)
}

/// Parses a message's text. Robot messages must open with a tag; the operator's may be
/// plain text. Tags are matched case-insensitively, spaces inside the brackets ignored.
pub fn parse(sender: Sender, text: &str) -> Result<Message, ParseError> {
    if text.len() > MAX_BODY_BYTES {
        return Err(ParseError::TooLong(text.len()));
    }
    let trimmed = text.trim();
    let (tag, rest) = match split_tag(trimmed) {
        Some((tag, rest)) => (Some(tag), rest),
        None if sender == Sender::Operator => (None, trimmed),
        None => {
            let head: String = trimmed.chars().take(40).collect();
            return Err(ParseError::BadTag(head));
        }
    };
    let coords = coordinates(rest)?;
    if let Some(t) = tag {
        if t.needs_point() && coords.is_empty() {
            return Err(ParseError::MissingPoint(t.text()));
        }
    }
    Ok(Message {
        sender,
        tag,
        body: rest.trim().to_string(),
        point_m: coords.first().copied(),
        waypoints_m: if tag.is_some_and(Tag::keeps_every_point) {
            coords
        } else {
            Vec::new()
        },
        sent_at_s: 0.0,
        seq: 0,
    })
}

/// One node of SemGraph-LLM's shared object graph: what the detector called an object and
/// where it was seen (world x and y, metres).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct GraphNode {
    /// The detector's label.
    pub label: String,
    /// Where it was seen.
    pub position_m: Vec2,
}

/// A [GRAPH] body for `nodes`: `node <label> at (x, y); node ...`. Characters that would
/// break the form (`;`, parentheses) are dropped from labels.
pub fn graph_body(nodes: &[GraphNode]) -> String {
    let parts: Vec<String> = nodes
        .iter()
        .map(|n| {
            let label: String = n
                .label
                .chars()
                .filter(|c| !matches!(c, ';' | '(' | ')'))
                .collect();
            format!("node {} at {}", label.trim(), coord(n.position_m))
        })
        .collect();
    parts.join("; ")
}

/// The nodes of a [GRAPH] body: every `node <label> at (x, y)` part (separated by `;`)
/// whose label is not empty and whose coordinate parses; other parts are skipped.
pub fn graph_nodes(body: &str) -> Vec<GraphNode> {
    body.split(';')
        .filter_map(|part| {
            let rest = part.trim().strip_prefix("node")?;
            let (label, at) = rest.rsplit_once(" at ")?;
            let label = label.trim();
            let position_m = *coordinates(at).ok()?.first()?;
            (!label.is_empty()).then(|| GraphNode {
                label: label.to_string(),
                position_m,
            })
        })
        .collect()
}

/// A leading `[TAG]`, if the text opens with a known one.
fn split_tag(text: &str) -> Option<(Tag, &str)> {
    let inner_end = text.strip_prefix('[')?.find(']')? + 1;
    let inner: String = text[1..inner_end]
        .chars()
        .filter(|c| !c.is_whitespace() && *c != '_')
        .collect::<String>()
        .to_uppercase();
    let tag = Tag::ALL
        .into_iter()
        .find(|t| t.text().replace(' ', "") == inner)?;
    Some((tag, &text[inner_end + 1..]))
}

/// Every `(x, y)` pair in the text. A parenthesis holding two comma-separated numbers is a
/// coordinate; one holding something else is left as text; non-finite numbers are errors.
fn coordinates(text: &str) -> Result<Vec<Vec2>, ParseError> {
    let mut out = Vec::new();
    let mut rest = text;
    while let Some(open) = rest.find('(') {
        let after = &rest[open + 1..];
        let Some(close) = after.find(')') else { break };
        let inner = &after[..close];
        let parts: Vec<&str> = inner.split(',').map(str::trim).collect();
        if parts.len() == 2 {
            let nums: Vec<Option<f32>> = parts.iter().map(|p| p.parse::<f32>().ok()).collect();
            if let [Some(x), Some(y)] = nums[..] {
                if !(x.is_finite() && y.is_finite()) {
                    return Err(ParseError::BadCoordinate(inner.to_string()));
                }
                out.push(Vec2::new(x, y));
            } else if parts.iter().any(|p| {
                let l = p.to_lowercase();
                l == "nan" || l.contains("inf")
            }) {
                return Err(ParseError::BadCoordinate(inner.to_string()));
            }
        }
        rest = &after[close + 1..];
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_tag_round_trips() {
        for tag in Tag::ALL {
            let mut m = Message::new(
                Sender::Uav,
                tag,
                Some(Vec2::new(12.0, -30.5)),
                "person-like shape, conf 0.42",
            );
            if tag == Tag::Guide {
                m.waypoints_m = vec![
                    Vec2::new(1.0, 2.0),
                    Vec2::new(3.5, 4.0),
                    Vec2::new(5.0, 6.0),
                ];
                m.point_m = Some(Vec2::new(1.0, 2.0));
            }
            if tag == Tag::Graph {
                let node = GraphNode {
                    label: "rubble".into(),
                    position_m: Vec2::new(12.0, -30.5),
                };
                m.body = graph_body(&[node]);
                m.waypoints_m = vec![Vec2::new(12.0, -30.5)];
            }
            let text = format(&m);
            let back = parse(Sender::Uav, &text).unwrap();
            assert_eq!(back.tag, Some(tag), "{text}");
            assert_eq!(back.point_m, m.point_m, "{text}");
            assert_eq!(back.waypoints_m, m.waypoints_m, "{text}");
        }
    }

    #[test]
    fn claim_and_graph_round_trip() {
        let claim = Message::new(
            Sender::Ugv,
            Tag::Claim,
            Some(Vec2::new(-4.0, 17.5)),
            "exploring frontier at (-4.0, 17.5)",
        );
        let text = format(&claim);
        assert_eq!(
            text,
            "[CLAIM] (-4.0, 17.5) exploring frontier at (-4.0, 17.5)"
        );
        let back = parse(Sender::Ugv, &text).unwrap();
        assert_eq!(back.tag, Some(Tag::Claim));
        assert_eq!(back.point_m, Some(Vec2::new(-4.0, 17.5)));

        let nodes = vec![
            GraphNode {
                label: "collapsed house".into(),
                position_m: Vec2::new(3.0, -6.5),
            },
            GraphNode {
                label: "car (red)".into(),
                position_m: Vec2::new(-20.0, 1.0),
            },
        ];
        let graph = Message::new(
            Sender::Uav,
            Tag::Graph,
            Some(Vec2::new(3.0, -6.5)),
            graph_body(&nodes),
        );
        let text = format(&graph);
        assert_eq!(
            text,
            "[GRAPH] node collapsed house at (3.0, -6.5); node car red at (-20.0, 1.0)"
        );
        let back = parse(Sender::Uav, &text).unwrap();
        assert_eq!(back.tag, Some(Tag::Graph));
        assert_eq!(back.point_m, Some(Vec2::new(3.0, -6.5)));
        assert_eq!(
            back.waypoints_m,
            vec![Vec2::new(3.0, -6.5), Vec2::new(-20.0, 1.0)]
        );
        let parsed = graph_nodes(&back.body);
        assert_eq!(parsed.len(), 2);
        assert_eq!(parsed[0], nodes[0]);
        assert_eq!(parsed[1].label, "car red");
        // Broken parts are skipped, not fatal; a graph with no coordinate is no message.
        let odd = graph_nodes("node  at (1, 2); node rock at (x, y); hello; node log at (5, 6)");
        assert_eq!(odd.len(), 1);
        assert_eq!(odd[0].label, "log");
        assert!(matches!(
            parse(Sender::Uav, "[GRAPH] node rock"),
            Err(ParseError::MissingPoint("GRAPH"))
        ));
        assert!(matches!(
            parse(Sender::Uav, "[CLAIM] frontier"),
            Err(ParseError::MissingPoint("CLAIM"))
        ));
    }

    #[test]
    fn parsing_is_forgiving_about_case_and_spacing() {
        let m = parse(
            Sender::Ugv,
            "  [not_found] ( 3 , -4.5 ) nothing here after two looks",
        )
        .unwrap();
        assert_eq!(m.tag, Some(Tag::NotFound));
        assert_eq!(m.point_m, Some(Vec2::new(3.0, -4.5)));
        let m = parse(Sender::Uav, "[Mission Complete] both on station").unwrap();
        assert_eq!(m.tag, Some(Tag::MissionComplete));
        // Parentheses that are not coordinates stay text.
        let m = parse(
            Sender::Uav,
            "[LEAD] (20, 5) rubble (big pile) near the door",
        )
        .unwrap();
        assert_eq!(m.point_m, Some(Vec2::new(20.0, 5.0)));
    }

    #[test]
    fn malformed_messages_are_errors() {
        assert!(matches!(
            parse(Sender::Uav, "[LAED] (1, 2)"),
            Err(ParseError::BadTag(_))
        ));
        assert!(matches!(
            parse(Sender::Uav, "hello"),
            Err(ParseError::BadTag(_))
        ));
        assert!(matches!(
            parse(Sender::Uav, "[LEAD] somewhere"),
            Err(ParseError::MissingPoint(_))
        ));
        assert!(matches!(
            parse(Sender::Uav, "[LEAD] (NaN, 2)"),
            Err(ParseError::BadCoordinate(_))
        ));
        assert!(matches!(
            parse(Sender::Uav, "[LEAD] (inf, 2)"),
            Err(ParseError::BadCoordinate(_))
        ));
        let big = format!("[LEAD] (1, 2) {}", "x".repeat(1 << 20));
        assert!(matches!(
            parse(Sender::Uav, &big),
            Err(ParseError::TooLong(_))
        ));
        // Operator text may be untagged.
        let m = parse(Sender::Operator, "search the barn first").unwrap();
        assert_eq!(m.tag, None);
    }
}
