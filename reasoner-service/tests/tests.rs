//! Integration tests of the reasoner service: the LLM client against a scripted
//! OpenAI-compatible server, and the service loop over an in-process Zenoh session.

mod fleet;
mod llm_client;
mod service;
mod util;
