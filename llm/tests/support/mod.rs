//! A loopback HTTP/1.1 server that speaks just enough of the chat-completions protocol to
//! test the real client against it: it listens on 127.0.0.1 (a free port), gives the n-th
//! connection the n-th scripted answer (the last one again once the script runs out) and
//! records every request it read, before answering.

use std::future::Future;
use std::sync::{Arc, Mutex};
use std::time::Duration;

use heroic_llm::{ArgKind, ArgSpec, ToolSpec};
use serde_json::Value;
use tokio::io::{AsyncBufReadExt, AsyncReadExt, AsyncWriteExt, BufReader};
use tokio::net::{TcpListener, TcpStream};
use tokio::task::JoinHandle;

/// What a test returns.
pub type TestResult = Result<(), Box<dyn std::error::Error>>;

/// Runs a test's body on a fresh current-thread runtime (time and I/O enabled).
pub fn run<F: Future<Output = TestResult>>(test: F) -> TestResult {
    let runtime = tokio::runtime::Builder::new_current_thread()
        .enable_all()
        .build()?;
    runtime.block_on(test)
}

/// One request as the server read it.
#[derive(Clone, Debug)]
pub struct Recorded {
    /// `GET`, `POST`.
    pub method: String,
    /// The request target (`/v1/chat/completions`).
    pub path: String,
    /// The headers, names in lower case, in order.
    pub headers: Vec<(String, String)>,
    /// The body.
    pub body: Vec<u8>,
}

impl Recorded {
    /// The first header of that (lower-case) name.
    pub fn header(&self, name: &str) -> Option<&str> {
        self.headers
            .iter()
            .find(|(n, _)| n == name)
            .map(|(_, v)| v.as_str())
    }

    /// The body as JSON (`null` if it is not).
    pub fn json(&self) -> Value {
        serde_json::from_slice(&self.body).unwrap_or(Value::Null)
    }
}

/// One scripted answer.
#[derive(Clone, Debug)]
pub enum Answer {
    /// A status and a body, with `Content-Length`.
    Body {
        /// The HTTP status.
        status: u16,
        /// The `Content-Type`.
        content_type: &'static str,
        /// The body.
        body: String,
    },
    /// A `200` JSON body sent `Transfer-Encoding: chunked`, in pieces of this many bytes.
    Chunked {
        /// The body.
        body: String,
        /// Bytes per chunk.
        chunk_bytes: usize,
    },
    /// Wait, then answer.
    Slow(Duration, Box<Answer>),
    /// Close the connection without answering.
    Hangup,
}

impl Answer {
    /// A `200` JSON answer.
    pub fn ok(body: impl Into<String>) -> Self {
        Self::status(200, body)
    }

    /// A JSON answer with this status.
    pub fn status(status: u16, body: impl Into<String>) -> Self {
        Self::Body {
            status,
            content_type: "application/json",
            body: body.into(),
        }
    }
}

/// The running server; it stops when dropped.
pub struct Server {
    /// `http://127.0.0.1:PORT/v1`.
    pub base_url: String,
    requests: Arc<Mutex<Vec<Recorded>>>,
    task: JoinHandle<()>,
}

impl Server {
    /// Starts a server with this script (at least one answer). Call it inside a runtime.
    pub async fn start(script: Vec<Answer>) -> std::io::Result<Self> {
        let listener = TcpListener::bind("127.0.0.1:0").await?;
        let base_url = format!("http://{}/v1", listener.local_addr()?);
        let requests = Arc::new(Mutex::new(Vec::new()));
        let recorded = Arc::clone(&requests);
        let task = tokio::spawn(async move {
            let mut served = 0;
            while let Ok((stream, _)) = listener.accept().await {
                let answer = script
                    .get(served)
                    .or(script.last())
                    .cloned()
                    .unwrap_or(Answer::Hangup);
                served += 1;
                tokio::spawn(serve(stream, answer, Arc::clone(&recorded)));
            }
        });
        Ok(Self {
            base_url,
            requests,
            task,
        })
    }

    /// The requests read so far, in order.
    pub fn requests(&self) -> Vec<Recorded> {
        self.requests.lock().map(|r| r.clone()).unwrap_or_default()
    }

    /// How many requests were read.
    pub fn count(&self) -> usize {
        self.requests.lock().map(|r| r.len()).unwrap_or_default()
    }
}

impl Drop for Server {
    fn drop(&mut self) {
        self.task.abort();
    }
}

/// Reads one request, records it, answers it.
async fn serve(stream: TcpStream, answer: Answer, requests: Arc<Mutex<Vec<Recorded>>>) {
    let mut reader = BufReader::new(stream);
    let Some(request) = read_request(&mut reader).await else {
        return;
    };
    if let Ok(mut requests) = requests.lock() {
        requests.push(request);
    }
    let mut stream = reader.into_inner();
    let mut answer = answer;
    while let Answer::Slow(pause, then) = answer {
        tokio::time::sleep(pause).await;
        answer = *then;
    }
    let bytes = match answer {
        Answer::Body {
            status,
            content_type,
            body,
        } => format!(
            "HTTP/1.1 {status} {}\r\nContent-Type: {content_type}\r\nContent-Length: {}\r\nConnection: close\r\n\r\n{body}",
            reason(status),
            body.len()
        )
        .into_bytes(),
        Answer::Chunked { body, chunk_bytes } => {
            let mut bytes =
                b"HTTP/1.1 200 OK\r\nContent-Type: application/json\r\nTransfer-Encoding: chunked\r\n\r\n"
                    .to_vec();
            for chunk in body.as_bytes().chunks(chunk_bytes.max(1)) {
                bytes.extend_from_slice(format!("{:x}\r\n", chunk.len()).as_bytes());
                bytes.extend_from_slice(chunk);
                bytes.extend_from_slice(b"\r\n");
            }
            bytes.extend_from_slice(b"0\r\n\r\n");
            bytes
        }
        Answer::Hangup | Answer::Slow(..) => return,
    };
    // The client may have given up (a time-out); a failed write is no test failure.
    let _ = stream.write_all(&bytes).await;
    let _ = stream.shutdown().await;
}

async fn read_request(reader: &mut BufReader<TcpStream>) -> Option<Recorded> {
    let mut line = String::new();
    reader.read_line(&mut line).await.ok()?;
    let mut parts = line.split_whitespace();
    let method = parts.next()?.to_owned();
    let path = parts.next()?.to_owned();
    let mut headers = Vec::new();
    loop {
        let mut line = String::new();
        if reader.read_line(&mut line).await.ok()? == 0 {
            return None;
        }
        let line = line.trim_end();
        if line.is_empty() {
            break;
        }
        let (name, value) = line.split_once(':')?;
        headers.push((name.trim().to_ascii_lowercase(), value.trim().to_owned()));
    }
    let length = headers
        .iter()
        .find(|(n, _)| n == "content-length")
        .and_then(|(_, v)| v.parse::<usize>().ok())
        .unwrap_or(0);
    let mut body = vec![0; length];
    reader.read_exact(&mut body).await.ok()?;
    Some(Recorded {
        method,
        path,
        headers,
        body,
    })
}

fn reason(status: u16) -> &'static str {
    match status {
        200 => "OK",
        400 => "Bad Request",
        429 => "Too Many Requests",
        500 => "Internal Server Error",
        503 => "Service Unavailable",
        _ => "Whatever",
    }
}

/// A chat completion whose message calls `name` with `arguments` (the JSON text the
/// server puts in its `arguments` string), with this content.
pub fn tool_call_completion(name: &str, arguments: &str, content: Option<&str>) -> String {
    serde_json::json!({
        "id": "chatcmpl-1",
        "object": "chat.completion",
        "model": "test-model",
        "choices": [{
            "index": 0,
            "finish_reason": "tool_calls",
            "message": {
                "role": "assistant",
                "content": content,
                "tool_calls": [{
                    "id": "call_1",
                    "type": "function",
                    "function": {"name": name, "arguments": arguments}
                }]
            }
        }],
        "usage": {"prompt_tokens": 321, "completion_tokens": 17, "total_tokens": 338}
    })
    .to_string()
}

/// A chat completion whose message is just `content`.
pub fn content_completion(content: &str) -> String {
    serde_json::json!({
        "id": "chatcmpl-2",
        "object": "chat.completion",
        "choices": [{
            "index": 0,
            "finish_reason": "stop",
            "message": {"role": "assistant", "content": content}
        }]
    })
    .to_string()
}

/// The eight tools the agents send.
pub fn agent_tools() -> Vec<ToolSpec> {
    let number = |name: &str, description: &str| ArgSpec {
        name: name.into(),
        kind: ArgKind::Number,
        description: description.into(),
    };
    let text = |name: &str, max_chars, description: &str| ArgSpec {
        name: name.into(),
        kind: ArgKind::Text { max_chars },
        description: description.into(),
    };
    let tool = |name: &str, description: &str, args| ToolSpec {
        name: name.into(),
        description: description.into(),
        args,
    };
    vec![
        tool(
            "direct_move",
            "fly or drive to a point",
            vec![number("x", "east, m"), number("y", "north, m")],
        ),
        tool(
            "next_frontier",
            "go to the nearest unexplored frontier",
            vec![],
        ),
        tool(
            "coverage_waypoint",
            "go to the next coverage waypoint",
            vec![],
        ),
        tool("gimbal_sweep", "sweep the camera gimbal", vec![]),
        tool("scan_area", "scan the area around", vec![]),
        tool(
            "report_finding",
            "report a finding at a point",
            vec![
                number("x", "east, m"),
                number("y", "north, m"),
                text("label", 40, "what it is"),
            ],
        ),
        tool(
            "broadcast",
            "tell the team",
            vec![text("text", 160, "the message")],
        ),
        tool(
            "strategize",
            "note a plan",
            vec![text("text", 200, "the plan")],
        ),
    ]
}
