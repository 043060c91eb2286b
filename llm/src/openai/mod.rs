//! OpenAI-compatible chat-completions client: vLLM, llama.cpp's `llama-server`, Ollama
//! (its `/v1`), or any server that answers `POST {base_url}/chat/completions`.
//!
//! # Asking for one tool call
//!
//! [`RequestStyle::ToolCalls`] sends the tool set as function definitions (JSON schemas
//! built from the [`ToolSpec`](crate::ToolSpec)s, every argument required, nothing else
//! allowed) with `tool_choice: "required"`, and reads
//! `choices[0].message.tool_calls[0].function`. [`RequestStyle::JsonSchema`] sends
//! `response_format: {type: "json_schema", json_schema: {name, strict: true, schema}}`,
//! the schema being that of the normalised answer, and reads `choices[0].message.content`.
//! The schema's root is one object whose `tool` is one of the set and whose `args` are
//! those of one of the tools (OpenAI's strict mode refuses an `anyOf` at the root), so a
//! grammar-constrained server cannot tie the arguments to the tool; the agent's parser
//! does. Text arguments carry `maxLength`, which llama.cpp and vLLM enforce; OpenAI's
//! strict mode may refuse that keyword, so prefer the tool-call style there.
//!
//! # The answer
//!
//! Whatever the style, [`Completion::text`](crate::Completion::text) is in the normalised
//! form of [`crate::tools`]: a tool call becomes `{"tool", "args", "reason"}` (`args` the
//! parsed arguments in the tool's argument order, `reason` the message's content or `""`);
//! a server that ignores the tools and writes JSON into the content (bare, in a Markdown
//! code fence, or amid prose) has that object passed on as written; anything else is passed
//! on unchanged, for the agent's parser to reject and log. Nothing is invented.
//!
//! # Failures and retries
//!
//! Refused or reset connections are [`LlmError::Connect`], no answer within
//! [`OpenAiConfig::timeout_s`] (per attempt: connect, send and read together) is
//! [`LlmError::Timeout`], an HTTP status of 400 or more is [`LlmError::Status`] (the body's
//! first 200 characters), and a body that is not a chat completion is
//! [`LlmError::Protocol`]. Connect errors, time-outs, 429 and 5xx are tried again up to
//! [`OpenAiConfig::retries`] times, after 0.25 s, then 0.5 s, doubling up to 4 s; other
//! statuses and protocol errors are returned at once. A request thus takes at most
//! `(retries + 1) × timeout_s` plus the pauses.
//!
//! # The HTTP client
//!
//! A hand-written HTTP/1.1 client on tokio's `TcpStream` (the private `http` module): one
//! request per connection, `Content-Length`, chunked and read-to-close bodies. It costs
//! tokio (`net`, `time`, `io-util`, `rt`: the runtime the turn loop runs on anyway) and
//! base64 for images, about ten small crates, where reqwest 0.13 even without default
//! features brings hyper, hyper-util, http, http-body, tower and their kin (some thirty
//! more to compile). Plain `http://` only: the servers this project talks to run on
//! localhost or the lab's network, and TLS would bring rustls with a C-built crypto
//! crate (ring or aws-lc). For an `https://` server, put a TLS-terminating proxy on
//! localhost in front of it; an `https://` base URL is refused with that advice.
//!
//! The client needs a tokio runtime with its time and I/O drivers enabled
//! (`Builder::enable_all`, or `#[tokio::main]`).

mod answer;
mod http;
mod json;
mod schema;
mod wire;

use std::fmt;
use std::time::Duration;

use serde::{Deserialize, Serialize};

use crate::chat::{ChatRequest, LanguageModel, ModelInfo, Reply};
use crate::error::LlmError;
use http::{Endpoint, Method, Response};

/// How a request asks for the answer.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum RequestStyle {
    /// Function definitions and `tool_choice: "required"`; the answer is a tool call.
    #[default]
    ToolCalls,
    /// A strict `response_format` JSON schema of the normalised answer; the answer is the
    /// message's content.
    JsonSchema,
}

/// Where the server is and how to ask it. In TOML:
///
/// ```toml
/// base_url = "http://127.0.0.1:8000/v1"
/// model = "Qwen/Qwen2.5-7B-Instruct"
/// # api_key_env = "OPENAI_API_KEY"   # "" for none
/// # timeout_s = 60.0
/// # retries = 2
/// # style = "tool_calls"             # or "json_schema"
/// # temperature = 0.0
/// ```
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct OpenAiConfig {
    /// The API's base URL, up to and including the version (`http://127.0.0.1:8000/v1`);
    /// requests go to `{base_url}/chat/completions`. Plain `http://` only.
    pub base_url: String,
    /// The model's name on the server.
    pub model: String,
    /// The name of the environment variable holding the API key (default
    /// `OPENAI_API_KEY`), read when the client is made. A variable that is not set, an
    /// empty name, or `None`, means no `Authorization` header.
    #[serde(default = "default_api_key_env")]
    pub api_key_env: Option<String>,
    /// How long one attempt may take, seconds (default 60).
    #[serde(default = "default_timeout_s")]
    pub timeout_s: f64,
    /// How many times a failed attempt is tried again (default 2: three attempts at most).
    #[serde(default = "default_retries")]
    pub retries: u32,
    /// How the answer is asked for (default [`RequestStyle::ToolCalls`]).
    #[serde(default)]
    pub style: RequestStyle,
    /// The sampling temperature (default 0: greedy, for reproducible runs).
    #[serde(default)]
    pub temperature: f64,
}

fn default_api_key_env() -> Option<String> {
    Some(DEFAULT_API_KEY_ENV.to_owned())
}

fn default_timeout_s() -> f64 {
    60.0
}

fn default_retries() -> u32 {
    2
}

/// The environment variable the API key is read from by default.
pub const DEFAULT_API_KEY_ENV: &str = "OPENAI_API_KEY";

/// The pause before the first retry; it doubles for each further one.
const FIRST_BACKOFF: Duration = Duration::from_millis(250);
/// The longest pause between attempts.
const MAX_BACKOFF: Duration = Duration::from_secs(4);

impl OpenAiConfig {
    /// A configuration with the defaults for everything but the server and model.
    pub fn new(base_url: impl Into<String>, model: impl Into<String>) -> Self {
        Self {
            base_url: base_url.into(),
            model: model.into(),
            api_key_env: default_api_key_env(),
            timeout_s: default_timeout_s(),
            retries: default_retries(),
            style: RequestStyle::default(),
            temperature: 0.0,
        }
    }
}

/// An OpenAI-compatible chat-completions backend.
pub struct OpenAi {
    config: OpenAiConfig,
    endpoint: Endpoint,
    api_key: Option<String>,
    timeout: Duration,
}

impl fmt::Debug for OpenAi {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("OpenAi")
            .field("endpoint", &self.endpoint)
            .field("model", &self.config.model)
            .field("style", &self.config.style)
            .field("api_key", &self.api_key.as_ref().map(|_| "<set>"))
            .finish_non_exhaustive()
    }
}

impl OpenAi {
    /// A client for `config`, its API key read from the environment now. Fails with
    /// [`LlmError::Unsupported`] on a base URL that is not `http://host[:port][/path]`
    /// (an `https://` one included, see the module docs), an empty model name, a time-out
    /// that is not a positive number of seconds, a temperature that is not finite and
    /// non-negative, or a key with a line break. Connects to nothing: see
    /// [`OpenAi::list_models`] for a connection check.
    pub fn new(config: OpenAiConfig) -> Result<Self, LlmError> {
        let endpoint = Endpoint::parse(&config.base_url).map_err(LlmError::Unsupported)?;
        if config.model.trim().is_empty() {
            return Err(LlmError::Unsupported("the model name is empty".into()));
        }
        let timeout = Duration::try_from_secs_f64(config.timeout_s)
            .ok()
            .filter(|t| !t.is_zero())
            .ok_or_else(|| {
                LlmError::Unsupported(format!(
                    "timeout_s = {} is not a positive number of seconds",
                    config.timeout_s
                ))
            })?;
        if !(config.temperature.is_finite() && config.temperature >= 0.0) {
            return Err(LlmError::Unsupported(format!(
                "temperature = {} is not a non-negative number",
                config.temperature
            )));
        }
        let api_key = match config.api_key_env.as_deref().map(str::trim) {
            None | Some("") => None,
            Some(name) => std::env::var(name)
                .ok()
                .filter(|key| !key.trim().is_empty()),
        };
        if let (Some(key), Some(name)) = (&api_key, &config.api_key_env) {
            if key.contains(['\r', '\n']) {
                return Err(LlmError::Unsupported(format!(
                    "the API key in ${name} holds a line break"
                )));
            }
        }
        Ok(Self {
            config,
            endpoint,
            api_key: api_key.map(|key| key.trim().to_owned()),
            timeout,
        })
    }

    /// The configuration it was made with.
    pub fn config(&self) -> &OpenAiConfig {
        &self.config
    }

    /// Whether an API key was found (and is sent as `Authorization: Bearer`).
    pub fn has_api_key(&self) -> bool {
        self.api_key.is_some()
    }

    /// The model ids the server offers (`GET {base_url}/models`), in its order: a
    /// connection check before a mission. Retried like [`LanguageModel::complete`].
    pub async fn list_models(&self) -> Result<Vec<String>, LlmError> {
        let response = self.send(Method::Get, "/models", &[]).await?;
        wire::parse_models(&response.body)
    }

    /// One request with retries; an answer with a status of 400 or more is an error.
    async fn send(&self, method: Method, path: &str, body: &[u8]) -> Result<Response, LlmError> {
        let mut backoff = FIRST_BACKOFF;
        let mut attempt: u32 = 0;
        loop {
            let result = self.attempt(method, path, body).await;
            match result {
                Ok(response) => return Ok(response),
                Err(error) if attempt < self.config.retries && is_retried(&error) => {
                    attempt += 1;
                    log::warn!(
                        "{}: {error}; attempt {} of {} in {:.2} s",
                        self.endpoint.url(path),
                        attempt + 1,
                        self.config.retries + 1,
                        backoff.as_secs_f64()
                    );
                    tokio::time::sleep(backoff).await;
                    backoff = (backoff * 2).min(MAX_BACKOFF);
                }
                Err(error) => return Err(error),
            }
        }
    }

    /// One attempt, bounded by the time-out.
    async fn attempt(&self, method: Method, path: &str, body: &[u8]) -> Result<Response, LlmError> {
        let exchange = http::exchange(&self.endpoint, method, path, self.api_key.as_deref(), body);
        let response = tokio::time::timeout(self.timeout, exchange)
            .await
            .map_err(|_| LlmError::Timeout {
                seconds: self.timeout.as_secs_f32(),
            })??;
        if response.status >= 400 {
            return Err(LlmError::Status {
                status: response.status,
                body: http::cut(String::from_utf8_lossy(&response.body).trim(), 200),
            });
        }
        Ok(response)
    }
}

/// Whether a failed attempt is worth another: the server may be starting, busy or slow.
fn is_retried(error: &LlmError) -> bool {
    match error {
        LlmError::Connect { .. } | LlmError::Timeout { .. } => true,
        LlmError::Status { status, .. } => *status == 429 || *status >= 500,
        _ => false,
    }
}

impl LanguageModel for OpenAi {
    fn info(&self) -> ModelInfo {
        ModelInfo {
            backend: "openai".into(),
            model: self.config.model.clone(),
        }
    }

    fn complete<'a>(&'a self, request: &'a ChatRequest) -> Reply<'a> {
        Box::pin(async move {
            let settings = wire::RequestSettings {
                model: &self.config.model,
                style: self.config.style,
                temperature: self.config.temperature,
            };
            let body = wire::request_body(&settings, request)?.to_text();
            let response = self
                .send(Method::Post, "/chat/completions", body.as_bytes())
                .await?;
            let completion = wire::parse_completion(&response.body, request)?;
            log::debug!(
                "{}: {} + {} tokens: {}",
                self.config.model,
                completion.prompt_tokens,
                completion.completion_tokens,
                completion.text
            );
            Ok(completion)
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn config_defaults_from_toml_like_json() {
        let config: OpenAiConfig = serde_json::from_str(
            r#"{"base_url": "http://localhost:11434/v1", "model": "qwen2.5"}"#,
        )
        .unwrap_or_else(|e| panic!("{e}"));
        assert_eq!(
            config,
            OpenAiConfig::new("http://localhost:11434/v1", "qwen2.5")
        );
        assert_eq!(config.api_key_env.as_deref(), Some("OPENAI_API_KEY"));
        assert_eq!(
            (config.timeout_s, config.retries, config.style),
            (60.0, 2, RequestStyle::ToolCalls)
        );
        let styled: OpenAiConfig = serde_json::from_str(
            r#"{"base_url": "http://h/v1", "model": "m", "style": "json_schema"}"#,
        )
        .unwrap_or_else(|e| panic!("{e}"));
        assert_eq!(styled.style, RequestStyle::JsonSchema);
        assert!(serde_json::from_str::<OpenAiConfig>(
            r#"{"base_url": "http://h", "model": "m", "retry": 1}"#
        )
        .is_err());
    }

    #[test]
    fn bad_configs_are_refused_clearly() {
        let bad = |edit: fn(&mut OpenAiConfig)| {
            let mut config = OpenAiConfig::new("http://127.0.0.1:8000/v1", "m");
            edit(&mut config);
            match OpenAi::new(config) {
                Err(LlmError::Unsupported(message)) => message,
                other => panic!("{other:?}"),
            }
        };
        assert!(bad(|c| c.base_url = "ftp://x/v1".into()).contains("not an http:// URL"));
        assert!(bad(|c| c.base_url = "https://api.openai.com/v1".into()).contains("https"));
        assert!(bad(|c| c.model = " ".into()).contains("model"));
        assert!(bad(|c| c.timeout_s = 0.0).contains("timeout_s"));
        assert!(bad(|c| c.timeout_s = f64::NAN).contains("timeout_s"));
        assert!(bad(|c| c.timeout_s = -1.0).contains("timeout_s"));
        assert!(bad(|c| c.temperature = -0.5).contains("temperature"));
    }

    #[test]
    fn info_names_backend_and_model() {
        let client = OpenAi::new(OpenAiConfig::new("http://127.0.0.1:8000/v1", "llama3"))
            .unwrap_or_else(|e| panic!("{e}"));
        assert_eq!(
            client.info(),
            ModelInfo {
                backend: "openai".into(),
                model: "llama3".into()
            }
        );
    }

    #[test]
    fn what_is_retried() {
        let status = |status| LlmError::Status {
            status,
            body: String::new(),
        };
        assert!(is_retried(&LlmError::Timeout { seconds: 1.0 }));
        assert!(is_retried(&LlmError::Connect {
            url: String::new(),
            reason: String::new()
        }));
        assert!(is_retried(&status(429)) && is_retried(&status(500)) && is_retried(&status(503)));
        assert!(!is_retried(&status(400)) && !is_retried(&status(404)));
        assert!(!is_retried(&LlmError::Protocol(String::new())));
    }
}
