//! A small HTTP/1.1 client on tokio's `TcpStream`: one request per connection
//! (`Connection: close`), answers with `Content-Length`, chunked or read-to-close bodies.
//! Plain `http://` only (see the module docs of [`super`] for why).

use std::fmt;

use tokio::io::{AsyncBufRead, AsyncBufReadExt, AsyncReadExt, AsyncWriteExt, BufReader};
use tokio::net::TcpStream;

use crate::error::LlmError;

/// The longest status or header line accepted, bytes.
const MAX_LINE_BYTES: u64 = 16 * 1024;
/// The most header lines accepted.
const MAX_HEADERS: usize = 128;
/// The largest body accepted, bytes (a chat completion is a few kilobytes).
const MAX_BODY_BYTES: usize = 16 * 1024 * 1024;

/// Where the server is: a parsed `http://host[:port][/path]` base URL.
#[derive(Clone, PartialEq, Eq)]
pub(crate) struct Endpoint {
    /// The host to connect to (an IPv6 address without its brackets).
    host: String,
    /// The port (80 if the URL names none).
    port: u16,
    /// The `Host` header: the URL's authority as written.
    authority: String,
    /// The path prefix without a trailing `/` (`/v1`), or empty.
    path_prefix: String,
}

impl fmt::Debug for Endpoint {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "http://{}{}", self.authority, self.path_prefix)
    }
}

impl Endpoint {
    /// Parses a base URL; the error says what is wrong with it.
    pub(crate) fn parse(base_url: &str) -> Result<Self, String> {
        let url = base_url.trim();
        let Some((scheme, rest)) = url.split_once("://") else {
            return Err(format!("base_url {url:?} is not an http:// URL"));
        };
        match scheme.to_ascii_lowercase().as_str() {
            "http" => {}
            "https" => {
                return Err(format!(
                    "base_url {url:?}: https is not built in (plain http only, for local \
                     servers); put a TLS-terminating proxy on localhost in front of the server"
                ))
            }
            _ => return Err(format!("base_url {url:?} is not an http:// URL")),
        }
        if rest.contains(['?', '#', '@'])
            || rest.chars().any(|c| c.is_whitespace() || c.is_control())
        {
            return Err(format!(
                "base_url {url:?}: no query, fragment, user name or white space allowed"
            ));
        }
        let (authority, path) = match rest.find('/') {
            Some(i) => (rest.get(..i).unwrap_or(""), rest.get(i..).unwrap_or("")),
            None => (rest, ""),
        };
        let (host, port_text) = if let Some(bracketed) = authority.strip_prefix('[') {
            let Some((host, after)) = bracketed.split_once(']') else {
                return Err(format!("base_url {url:?}: unclosed '[' in the host"));
            };
            match after {
                "" => (host, None),
                _ => match after.strip_prefix(':') {
                    Some(port) => (host, Some(port)),
                    None => return Err(format!("base_url {url:?}: junk after the host")),
                },
            }
        } else {
            match authority.rsplit_once(':') {
                Some((host, port)) => (host, Some(port)),
                None => (authority, None),
            }
        };
        if host.is_empty() {
            return Err(format!("base_url {url:?} has no host"));
        }
        let port = match port_text {
            None => 80,
            Some(text) => text
                .parse::<u16>()
                .ok()
                .filter(|p| *p != 0)
                .ok_or_else(|| format!("base_url {url:?}: bad port {text:?}"))?,
        };
        Ok(Self {
            host: host.to_owned(),
            port,
            authority: authority.to_owned(),
            path_prefix: path.trim_end_matches('/').to_owned(),
        })
    }

    /// The full URL of `path` (which starts with `/`), for messages.
    pub(crate) fn url(&self, path: &str) -> String {
        format!("http://{}{}{path}", self.authority, self.path_prefix)
    }
}

/// The request method.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Method {
    /// `GET`, no body.
    Get,
    /// `POST` with a JSON body.
    Post,
}

/// A server's answer.
#[derive(Clone, Debug, PartialEq, Eq)]
pub(crate) struct Response {
    /// The HTTP status.
    pub(crate) status: u16,
    /// The body, de-chunked.
    pub(crate) body: Vec<u8>,
}

/// Sends one request to `endpoint`'s `path` (after the prefix) and reads the answer.
/// No time-out here: the caller bounds the whole exchange.
pub(crate) async fn exchange(
    endpoint: &Endpoint,
    method: Method,
    path: &str,
    bearer: Option<&str>,
    body: &[u8],
) -> Result<Response, LlmError> {
    let url = endpoint.url(path);
    let connect_error = |reason: String| LlmError::Connect {
        url: url.clone(),
        reason,
    };
    let mut stream = TcpStream::connect((endpoint.host.as_str(), endpoint.port))
        .await
        .map_err(|e| connect_error(e.to_string()))?;
    // One small write per request: no Nagle delay.
    let _ = stream.set_nodelay(true);
    let head = request_head(endpoint, method, path, bearer, body.len());
    let mut request = head.into_bytes();
    request.extend_from_slice(body);
    stream
        .write_all(&request)
        .await
        .map_err(|e| connect_error(format!("sending the request: {e}")))?;
    stream
        .flush()
        .await
        .map_err(|e| connect_error(format!("sending the request: {e}")))?;
    let mut reader = BufReader::new(stream);
    read_response(&mut reader, &url).await
}

/// The request line and headers.
fn request_head(
    endpoint: &Endpoint,
    method: Method,
    path: &str,
    bearer: Option<&str>,
    body_len: usize,
) -> String {
    let verb = match method {
        Method::Get => "GET",
        Method::Post => "POST",
    };
    let mut head = format!(
        "{verb} {}{path} HTTP/1.1\r\nHost: {}\r\nUser-Agent: heroic-llm/{}\r\n\
         Accept: application/json\r\nConnection: close\r\n",
        endpoint.path_prefix,
        endpoint.authority,
        env!("CARGO_PKG_VERSION"),
    );
    if method == Method::Post {
        head.push_str(&format!(
            "Content-Type: application/json\r\nContent-Length: {body_len}\r\n"
        ));
    }
    if let Some(key) = bearer {
        head.push_str(&format!("Authorization: Bearer {key}\r\n"));
    }
    head.push_str("\r\n");
    head
}

/// Reads one answer (skipping interim `1xx` answers).
pub(crate) async fn read_response<R: AsyncBufRead + Unpin>(
    reader: &mut R,
    url: &str,
) -> Result<Response, LlmError> {
    loop {
        let status_line = read_line(reader, url)
            .await?
            .ok_or_else(|| LlmError::Connect {
                url: url.to_owned(),
                reason: "the server closed the connection without answering".into(),
            })?;
        let status = parse_status_line(&status_line)?;
        let headers = read_headers(reader, url).await?;
        if (100..200).contains(&status) {
            continue;
        }
        let body = if status == 204 || status == 304 {
            Vec::new()
        } else {
            read_body(reader, &headers, url).await?
        };
        return Ok(Response { status, body });
    }
}

/// One line without its `\r\n`; `None` at the end of the stream.
async fn read_line<R: AsyncBufRead + Unpin>(
    reader: &mut R,
    url: &str,
) -> Result<Option<String>, LlmError> {
    let mut line = Vec::new();
    let n = (&mut *reader)
        .take(MAX_LINE_BYTES)
        .read_until(b'\n', &mut line)
        .await
        .map_err(|e| io_error(url, &e))?;
    if n == 0 {
        return Ok(None);
    }
    if line.last() != Some(&b'\n') {
        return Err(if n as u64 >= MAX_LINE_BYTES {
            LlmError::Protocol("an HTTP header line is too long".into())
        } else {
            LlmError::Connect {
                url: url.to_owned(),
                reason: "the connection closed in the middle of the answer's head".into(),
            }
        });
    }
    while matches!(line.last(), Some(b'\n' | b'\r')) {
        line.pop();
    }
    String::from_utf8(line)
        .map(Some)
        .map_err(|_| LlmError::Protocol("an HTTP header line is not UTF-8".into()))
}

/// The status of `HTTP/1.x NNN reason`.
fn parse_status_line(line: &str) -> Result<u16, LlmError> {
    let mut parts = line.splitn(3, ' ');
    let version = parts.next().unwrap_or("");
    let code = parts.next().unwrap_or("");
    if !version.starts_with("HTTP/1.") || code.len() != 3 {
        return Err(LlmError::Protocol(format!(
            "not an HTTP/1.x answer: {:?}",
            cut(line, 80)
        )));
    }
    code.parse::<u16>()
        .ok()
        .filter(|c| (100..600).contains(c))
        .ok_or_else(|| LlmError::Protocol(format!("bad HTTP status {code:?}")))
}

/// The header lines up to the blank line, names in lower case.
async fn read_headers<R: AsyncBufRead + Unpin>(
    reader: &mut R,
    url: &str,
) -> Result<Vec<(String, String)>, LlmError> {
    let mut headers = Vec::new();
    loop {
        let line = read_line(reader, url)
            .await?
            .ok_or_else(|| LlmError::Connect {
                url: url.to_owned(),
                reason: "the connection closed in the middle of the answer's headers".into(),
            })?;
        if line.is_empty() {
            return Ok(headers);
        }
        if headers.len() >= MAX_HEADERS {
            return Err(LlmError::Protocol("too many HTTP headers".into()));
        }
        let Some((name, value)) = line.split_once(':') else {
            return Err(LlmError::Protocol(format!(
                "bad HTTP header line {:?}",
                cut(&line, 80)
            )));
        };
        headers.push((name.trim().to_ascii_lowercase(), value.trim().to_owned()));
    }
}

fn header<'h>(headers: &'h [(String, String)], name: &str) -> Option<&'h str> {
    headers
        .iter()
        .find(|(n, _)| n == name)
        .map(|(_, v)| v.as_str())
}

/// The body as the headers describe it: chunked, `Content-Length` bytes, or up to the close.
async fn read_body<R: AsyncBufRead + Unpin>(
    reader: &mut R,
    headers: &[(String, String)],
    url: &str,
) -> Result<Vec<u8>, LlmError> {
    let chunked = header(headers, "transfer-encoding").is_some_and(|te| {
        te.to_ascii_lowercase()
            .split(',')
            .any(|t| t.trim() == "chunked")
    });
    if chunked {
        return read_chunked(reader, url).await;
    }
    if let Some(length) = header(headers, "content-length") {
        let length: usize = length
            .parse()
            .map_err(|_| LlmError::Protocol(format!("bad Content-Length {length:?}")))?;
        if length > MAX_BODY_BYTES {
            return Err(LlmError::Protocol(format!(
                "an answer of {length} bytes is too large"
            )));
        }
        let mut body = vec![0; length];
        reader
            .read_exact(&mut body)
            .await
            .map_err(|e| io_error(url, &e))?;
        return Ok(body);
    }
    let mut body = Vec::new();
    (&mut *reader)
        .take(MAX_BODY_BYTES as u64 + 1)
        .read_to_end(&mut body)
        .await
        .map_err(|e| io_error(url, &e))?;
    if body.len() > MAX_BODY_BYTES {
        return Err(LlmError::Protocol("the answer is too large".into()));
    }
    Ok(body)
}

/// A `Transfer-Encoding: chunked` body (chunk extensions and trailers ignored).
async fn read_chunked<R: AsyncBufRead + Unpin>(
    reader: &mut R,
    url: &str,
) -> Result<Vec<u8>, LlmError> {
    let closed = || LlmError::Connect {
        url: url.to_owned(),
        reason: "the connection closed in the middle of a chunked answer".into(),
    };
    let mut body = Vec::new();
    loop {
        let line = read_line(reader, url).await?.ok_or_else(closed)?;
        let size_text = line.split(';').next().unwrap_or("").trim();
        let size = usize::from_str_radix(size_text, 16)
            .map_err(|_| LlmError::Protocol(format!("bad chunk size {:?}", cut(&line, 40))))?;
        if size == 0 {
            // Trailers, up to the blank line (or the close).
            while let Some(trailer) = read_line(reader, url).await? {
                if trailer.is_empty() {
                    break;
                }
            }
            return Ok(body);
        }
        if body.len().saturating_add(size) > MAX_BODY_BYTES {
            return Err(LlmError::Protocol("the answer is too large".into()));
        }
        let start = body.len();
        body.resize(start + size, 0);
        let chunk = body.get_mut(start..).unwrap_or_default();
        reader
            .read_exact(chunk)
            .await
            .map_err(|e| io_error(url, &e))?;
        let end = read_line(reader, url).await?.ok_or_else(closed)?;
        if !end.is_empty() {
            return Err(LlmError::Protocol(
                "a chunk does not end where its size says".into(),
            ));
        }
    }
}

fn io_error(url: &str, error: &std::io::Error) -> LlmError {
    let reason = if error.kind() == std::io::ErrorKind::UnexpectedEof {
        "the connection closed in the middle of the answer".to_owned()
    } else {
        error.to_string()
    };
    LlmError::Connect {
        url: url.to_owned(),
        reason,
    }
}

/// The first `max_chars` characters of `text`, with `…` if it was longer.
pub(crate) fn cut(text: &str, max_chars: usize) -> String {
    match text.char_indices().nth(max_chars) {
        Some((i, _)) => format!("{}…", text.get(..i).unwrap_or(text)),
        None => text.to_owned(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn block_on<F: std::future::Future>(future: F) -> F::Output {
        #[allow(clippy::expect_used)]
        let runtime = tokio::runtime::Builder::new_current_thread()
            .build()
            .expect("a current-thread runtime");
        runtime.block_on(future)
    }

    fn read(raw: &[u8]) -> Result<Response, LlmError> {
        let mut reader = raw;
        block_on(read_response(&mut reader, "http://test/"))
    }

    #[test]
    fn parses_base_urls() {
        let e = Endpoint::parse("http://127.0.0.1:8000/v1/").unwrap_or_else(|e| panic!("{e}"));
        assert_eq!(
            (e.host.as_str(), e.port, e.path_prefix.as_str()),
            ("127.0.0.1", 8000, "/v1")
        );
        assert_eq!(e.url("/models"), "http://127.0.0.1:8000/v1/models");
        let e = Endpoint::parse("HTTP://localhost").unwrap_or_else(|e| panic!("{e}"));
        assert_eq!(
            (e.host.as_str(), e.port, e.path_prefix.as_str()),
            ("localhost", 80, "")
        );
        let e = Endpoint::parse("http://[::1]:11434/v1").unwrap_or_else(|e| panic!("{e}"));
        assert_eq!(
            (e.host.as_str(), e.port, e.authority.as_str()),
            ("::1", 11434, "[::1]:11434")
        );
    }

    #[test]
    fn refuses_other_urls_clearly() {
        for (url, says) in [
            ("ftp://host/v1", "not an http:// URL"),
            ("localhost:8000/v1", "not an http:// URL"),
            ("https://api.openai.com/v1", "https is not built in"),
            ("http://:8000/v1", "no host"),
            ("http://host:99999/v1", "bad port"),
            ("http://host:/v1", "bad port"),
            ("http://host/v1?x=1", "no query"),
            ("http://[::1/v1", "unclosed"),
        ] {
            match Endpoint::parse(url) {
                Ok(e) => panic!("{url} parsed as {e:?}"),
                Err(message) => assert!(message.contains(says), "{url}: {message}"),
            }
        }
    }

    #[test]
    fn request_head_has_host_length_and_bearer() {
        let e = Endpoint::parse("http://localhost:8000/v1").unwrap_or_else(|e| panic!("{e}"));
        let head = request_head(&e, Method::Post, "/chat/completions", Some("sk-1"), 42);
        assert!(head.starts_with("POST /v1/chat/completions HTTP/1.1\r\nHost: localhost:8000\r\n"));
        assert!(head.contains("Content-Length: 42\r\n"));
        assert!(head.contains("Authorization: Bearer sk-1\r\n"));
        assert!(head.ends_with("\r\n\r\n"));
        let head = request_head(&e, Method::Get, "/models", None, 0);
        assert!(head.starts_with("GET /v1/models HTTP/1.1\r\n"));
        assert!(!head.contains("Authorization") && !head.contains("Content-Length"));
    }

    #[test]
    fn reads_content_length_chunked_and_close_delimited_bodies() {
        let r = read(b"HTTP/1.1 200 OK\r\nContent-Length: 5\r\n\r\nhelloEXTRA")
            .unwrap_or_else(|e| panic!("{e}"));
        assert_eq!((r.status, r.body.as_slice()), (200, b"hello".as_slice()));
        let r = read(b"HTTP/1.1 200 OK\r\nTransfer-Encoding: chunked\r\n\r\n5;x=y\r\nhello\r\n6\r\n world\r\n0\r\nX-T: 1\r\n\r\n")
            .unwrap_or_else(|e| panic!("{e}"));
        assert_eq!(r.body, b"hello world");
        let r = read(b"HTTP/1.0 503 Busy\r\nServer: x\r\n\r\nnot now")
            .unwrap_or_else(|e| panic!("{e}"));
        assert_eq!((r.status, r.body.as_slice()), (503, b"not now".as_slice()));
        let r = read(b"HTTP/1.1 100 Continue\r\n\r\nHTTP/1.1 204 No Content\r\n\r\n")
            .unwrap_or_else(|e| panic!("{e}"));
        assert_eq!((r.status, r.body.len()), (204, 0));
    }

    #[test]
    fn truncated_answers_are_connect_errors_and_garbage_is_protocol() {
        assert!(matches!(read(b""), Err(LlmError::Connect { .. })));
        assert!(matches!(
            read(b"HTTP/1.1 200 OK\r\nContent-Length: 10\r\n\r\nshort"),
            Err(LlmError::Connect { .. })
        ));
        assert!(matches!(
            read(b"HTTP/1.1 200 OK\r\nContent-"),
            Err(LlmError::Connect { .. })
        ));
        assert!(matches!(
            read(b"<html>hello</html>\r\n"),
            Err(LlmError::Protocol(_))
        ));
        assert!(matches!(
            read(b"HTTP/1.1 200 OK\r\nno colon\r\n\r\n"),
            Err(LlmError::Protocol(_))
        ));
        assert!(matches!(
            read(b"HTTP/1.1 200 OK\r\nTransfer-Encoding: chunked\r\n\r\nzz\r\n"),
            Err(LlmError::Protocol(_))
        ));
    }

    #[test]
    fn cut_respects_characters() {
        assert_eq!(cut("héllo", 2), "hé…");
        assert_eq!(cut("hé", 2), "hé");
    }
}
