//! Integration tests of the reasoner service: the LLM client against a scripted
//! OpenAI-compatible server, the service loop over an in-process Zenoh session, and what an
//! operator asks it over HTTP.

mod fleet;
mod llm_client;
mod monitor;
mod service;
mod util;
