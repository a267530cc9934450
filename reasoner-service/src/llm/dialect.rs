//! Request and response shapes per server family. One shape (`/v1/chat/completions` with
//! `response_format` `json_schema`) serves vLLM, SGLang, llama.cpp's `llama-server` and
//! Ollama's `/v1`; llama-cpp-python's server and Ollama's native API differ.

use crate::error::LlmError;
use serde_json::{Value, json};
use std::str::FromStr;

/// A server family's request and response shape (`--dialect`, `llm.dialect`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum Dialect {
    /// OpenAI chat completions with `response_format: {type: "json_schema", json_schema:
    /// {name, schema, strict}}` and `chat_template_kwargs.enable_thinking = false` (vLLM,
    /// SGLang, llama-server, Ollama `/v1`).
    #[value(name = "openai")]
    OpenAi,
    /// llama-cpp-python's server: `response_format: {type: "json_object", schema}` (it
    /// answers `json_schema` with HTTP 500); thinking is a server setting there.
    LlamaCppPython,
    /// Ollama's native `/api/chat`: `format: schema`, `think: false`, `options.num_predict`.
    Ollama,
}

impl FromStr for Dialect {
    type Err = String;
    /// The `--dialect` names (as `clap` parses them), for the config file's `llm.dialect`.
    fn from_str(s: &str) -> Result<Self, String> {
        <Self as clap::ValueEnum>::from_str(s, false)
            .map_err(|_| format!("must be openai, llama-cpp-python or ollama, got {s:?}"))
    }
}

/// What a response says, in every dialect's terms.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct RawAnswer {
    /// The message content (may still hold `<think>` blocks and prose).
    pub content: String,
    /// Whether generation stopped at the token limit.
    pub truncated: bool,
    /// Prompt tokens, when the server says.
    pub prompt_tokens: Option<u64>,
    /// Completion tokens, when the server says.
    pub completion_tokens: Option<u64>,
}

impl Dialect {
    /// The endpoint for `base` (with or without a trailing `/v1` or `/`).
    pub fn endpoint(self, base: &str) -> String {
        let b = base.trim_end_matches('/');
        let b = b.strip_suffix("/v1").unwrap_or(b);
        match self {
            Self::Ollama => format!("{b}/api/chat"),
            _ => format!("{b}/v1/chat/completions"),
        }
    }

    /// The request body.
    pub fn body(
        self,
        model: &str,
        messages: &[(String, String)],
        name: &str,
        schema: &Value,
        max_tokens: u32,
        temperature: f64,
    ) -> Value {
        let messages: Vec<Value> = messages
            .iter()
            .map(|(role, content)| json!({"role": role, "content": content}))
            .collect();
        match self {
            Self::OpenAi => json!({
                "model": model,
                "messages": messages,
                "max_tokens": max_tokens,
                "temperature": temperature,
                "stream": false,
                "response_format": {
                    "type": "json_schema",
                    "json_schema": {"name": name, "schema": schema, "strict": true}
                },
                "chat_template_kwargs": {"enable_thinking": false}
            }),
            Self::LlamaCppPython => json!({
                "model": model,
                "messages": messages,
                "max_tokens": max_tokens,
                "temperature": temperature,
                "stream": false,
                "response_format": {"type": "json_object", "schema": schema}
            }),
            Self::Ollama => json!({
                "model": model,
                "messages": messages,
                "stream": false,
                "format": schema,
                "think": false,
                "options": {"num_predict": max_tokens, "temperature": temperature}
            }),
        }
    }

    /// Reads a response body.
    ///
    /// # Errors
    /// [`LlmError::BadResponse`] when the body is not this dialect's shape.
    pub fn parse(self, body: &Value) -> Result<RawAnswer, LlmError> {
        let bad = |what: &str| LlmError::BadResponse(format!("{what} missing"));
        let count = |v: &Value| v.as_u64();
        match self {
            Self::Ollama => {
                let msg = body.get("message").ok_or_else(|| bad("message"))?;
                Ok(RawAnswer {
                    content: msg.get("content").and_then(Value::as_str).unwrap_or("").to_string(),
                    truncated: body.get("done_reason").and_then(Value::as_str) == Some("length"),
                    prompt_tokens: body.get("prompt_eval_count").and_then(count),
                    completion_tokens: body.get("eval_count").and_then(count),
                })
            }
            _ => {
                let choice =
                    body.get("choices").and_then(|c| c.get(0)).ok_or_else(|| bad("choices[0]"))?;
                let msg = choice.get("message").ok_or_else(|| bad("choices[0].message"))?;
                let usage = body.get("usage");
                Ok(RawAnswer {
                    // `content` may be null (e.g. everything went to `reasoning_content`).
                    content: msg.get("content").and_then(Value::as_str).unwrap_or("").to_string(),
                    truncated: choice.get("finish_reason").and_then(Value::as_str)
                        == Some("length"),
                    prompt_tokens: usage.and_then(|u| u.get("prompt_tokens")).and_then(count),
                    completion_tokens: usage
                        .and_then(|u| u.get("completion_tokens"))
                        .and_then(count),
                })
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn each_dialect_has_its_endpoint_and_structured_output_field() {
        assert_eq!(
            Dialect::OpenAi.endpoint("http://h:8000/v1/"),
            "http://h:8000/v1/chat/completions"
        );
        assert_eq!(Dialect::Ollama.endpoint("http://h:11434"), "http://h:11434/api/chat");
        let m = [("user".to_string(), "hi".to_string())];
        let s = json!({"type": "object"});
        let o = Dialect::OpenAi.body("q", &m, "n", &s, 99, 0.2);
        assert_eq!(o["response_format"]["type"], "json_schema");
        assert_eq!(o["response_format"]["json_schema"]["schema"], s);
        assert_eq!(o["chat_template_kwargs"]["enable_thinking"], false);
        assert_eq!(o["max_tokens"], 99);
        let l = Dialect::LlamaCppPython.body("q", &m, "n", &s, 99, 0.2);
        assert_eq!(l["response_format"], json!({"type": "json_object", "schema": s}));
        let n = Dialect::Ollama.body("q", &m, "n", &s, 99, 0.2);
        assert_eq!((n["format"].clone(), n["think"].clone()), (s, json!(false)));
        assert_eq!(n["options"]["num_predict"], 99);
        assert!("vllm".parse::<Dialect>().unwrap_err().contains("openai"));
    }

    #[test]
    fn responses_are_read_and_length_is_truncation() {
        let b = json!({"choices": [{"message": {"content": null}, "finish_reason": "length"}],
                       "usage": {"prompt_tokens": 5, "completion_tokens": 7}});
        let a = Dialect::OpenAi.parse(&b).unwrap();
        assert!(a.truncated && a.content.is_empty());
        assert_eq!((a.prompt_tokens, a.completion_tokens), (Some(5), Some(7)));
        let n = json!({"message": {"content": "{}"}, "done_reason": "stop", "eval_count": 3});
        let a = Dialect::Ollama.parse(&n).unwrap();
        assert_eq!((a.content.as_str(), a.truncated, a.completion_tokens), ("{}", false, Some(3)));
        assert!(matches!(Dialect::OpenAi.parse(&json!({"x": 1})), Err(LlmError::BadResponse(_))));
    }
}
