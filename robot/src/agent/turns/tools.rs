//! The tool set as the planner is told it (paper, Sec. "Control Loop Architecture": direct
//! move, next frontier, coverage waypoint, gimbal sweep, scan area, report finding,
//! broadcast, strategize), one [`ToolDoc`] per [`Tool`](crate::agent::Tool).

/// One argument of a tool.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct ArgDoc {
    /// Its key.
    pub name: &'static str,
    /// `None`: a number (metres); `Some(n)`: text of at most n characters.
    pub max_chars: Option<usize>,
    /// What it means.
    pub description: &'static str,
}

/// One tool.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct ToolDoc {
    /// Its name.
    pub name: &'static str,
    /// What it does.
    pub description: &'static str,
    /// Its arguments, in order.
    pub args: &'static [ArgDoc],
}

const X: ArgDoc = ArgDoc {
    name: "x",
    max_chars: None,
    description: "world x, metres (east)",
};
const Y: ArgDoc = ArgDoc {
    name: "y",
    max_chars: None,
    description: "world y, metres (north)",
};

/// The eight tools, in the paper's order.
pub const TOOLS: [ToolDoc; 8] = [
    ToolDoc {
        name: "direct_move",
        description: "go to a point on the search disk",
        args: &[X, Y],
    },
    ToolDoc {
        name: "next_frontier",
        description: "go to the best frontier of the area you have not yet seen",
        args: &[],
    },
    ToolDoc {
        name: "coverage_waypoint",
        description: "carry on with the coverage sweep (drop any target of yours)",
        args: &[],
    },
    ToolDoc {
        name: "gimbal_sweep",
        description:
            "sweep the camera to look farther out (UAV: raise the gimbal; UGV: pan left and right)",
        args: &[],
    },
    ToolDoc {
        name: "scan_area",
        description: "stop and turn a full circle to look all round",
        args: &[],
    },
    ToolDoc {
        name: "report_finding",
        description: "tell the partner about a site worth checking (sent as a [LEAD])",
        args: &[
            X,
            Y,
            ArgDoc {
                name: "label",
                max_chars: Some(40),
                description: "what is there",
            },
        ],
    },
    ToolDoc {
        name: "broadcast",
        description: "say something to the partner (sent with your [POSITION])",
        args: &[ArgDoc {
            name: "text",
            max_chars: Some(160),
            description: "the message",
        }],
    },
    ToolDoc {
        name: "strategize",
        description: "think aloud: record your reasoning, no action",
        args: &[ArgDoc {
            name: "text",
            max_chars: Some(200),
            description: "the reasoning",
        }],
    },
];
