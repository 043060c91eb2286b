//! The tool set the agents send, for tests.

use crate::tools::{ArgKind, ArgSpec, ToolSpec};

fn arg(name: &str, kind: ArgKind, description: &str) -> ArgSpec {
    ArgSpec {
        name: name.into(),
        kind,
        description: description.into(),
    }
}

fn tool(name: &str, description: &str, args: Vec<ArgSpec>) -> ToolSpec {
    ToolSpec {
        name: name.into(),
        description: description.into(),
        args,
    }
}

/// The agents' eight tools.
pub(crate) fn heroic_tools() -> Vec<ToolSpec> {
    let x = || arg("x", ArgKind::Number, "east, metres");
    let y = || arg("y", ArgKind::Number, "north, metres");
    let text = |n| arg("text", ArgKind::Text { max_chars: n }, "the message");
    vec![
        tool("direct_move", "fly straight to a point", vec![x(), y()]),
        tool(
            "next_frontier",
            "go to the nearest unexplored frontier",
            vec![],
        ),
        tool(
            "coverage_waypoint",
            "go to the next lawnmower waypoint",
            vec![],
        ),
        tool("gimbal_sweep", "sweep the camera around", vec![]),
        tool("scan_area", "scan the area below", vec![]),
        tool(
            "report_finding",
            "report a found person",
            vec![
                x(),
                y(),
                arg("label", ArgKind::Text { max_chars: 40 }, "what"),
            ],
        ),
        tool("broadcast", "tell the other robots", vec![text(160)]),
        tool("strategize", "write down a plan", vec![text(200)]),
    ]
}
