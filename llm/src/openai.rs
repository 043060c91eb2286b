//! OpenAI-compatible chat-completions client (helper B).
