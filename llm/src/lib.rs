//! Language-model backends for the agents' turn loop (paper, Sec. "Control Loop
//! Architecture": "a slower LLM turn loop handles strategy and language").
//!
//! A backend is a [`LanguageModel`]: a [`ChatRequest`] (chat messages and the tool set the
//! answer must call) in, a [`Completion`] out, asynchronously. Every backend answers in one
//! normalised form, a JSON tool call (see [`tools`]), which the agent's own parser
//! validates; nothing here knows about robots.
//!
//! - [`openai`]: an OpenAI-compatible chat-completions client (vLLM, llama.cpp's server,
//!   Ollama).
//! - [`smollm2`]: SmolLM2-135M-Instruct (GGUF, Q4_1) run in-process with candle, greedy,
//!   its decoding constrained to the tool set.

pub mod chat;
pub mod error;
pub mod openai;
pub mod smollm2;
pub mod tools;

pub use chat::{ChatMessage, ChatRequest, Completion, LanguageModel, ModelInfo, Reply, Role};
pub use error::LlmError;
pub use tools::{ArgKind, ArgSpec, ToolSpec};
