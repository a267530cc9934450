//! Graph reasoning against the scripted server: every failure case ends in either a checked
//! path or an error, never an invalid path.

use crate::util::{Reply, Server, graph, path};
use fare_reasoner::error::LlmError;
use fare_reasoner::heuristic::Memory;
use fare_reasoner::llm::{Dialect, LlmClient, LlmConfig, ask_path, generate};
use fare_reasoner::strategy::Origin;
use std::time::{Duration, Instant};

fn client(url: &str, f: impl FnOnce(&mut LlmConfig)) -> LlmClient {
    let mut cfg = LlmConfig {
        url: url.into(),
        model: "scripted".into(),
        timeout: Duration::from_millis(800),
        ..LlmConfig::default()
    };
    f(&mut cfg);
    LlmClient::new(cfg).unwrap()
}

async fn ask(
    script: Vec<Reply>,
    f: impl FnOnce(&mut LlmConfig),
) -> (fare_reasoner::llm::PathAnswer, Server) {
    let server = Server::start(script).await;
    let c = client(&server.url, f);
    let a = ask_path(&c, &graph(7), &Memory::default(), None).await;
    (a, server)
}

fn reasons(a: &fare_reasoner::llm::PathAnswer) -> Vec<&'static str> {
    a.calls.iter().filter_map(|(_, e)| e.as_ref().map(LlmError::reason)).collect()
}

#[tokio::test]
async fn a_valid_answer_is_one_call() {
    let (a, s) = ask(vec![Reply::Content(path(&[0, 1, 2]), "stop")], |_| {}).await;
    assert_eq!(a.result.unwrap().nodes, vec![0, 1, 2]);
    assert_eq!((a.calls.len(), s.requests()), (1, 1));
    let body = &s.seen.lock().unwrap().bodies[0];
    assert_eq!(body["response_format"]["type"], "json_schema");
    assert_eq!(body["chat_template_kwargs"]["enable_thinking"], false);
    assert_eq!(body["max_tokens"], 160);
    let ids =
        &body["response_format"]["json_schema"]["schema"]["properties"]["path"]["items"]["enum"];
    assert_eq!(ids, &serde_json::json!([0, 1, 2, 3, 4, 5]));
    assert!(body["messages"][1]["content"].as_str().unwrap().ends_with("/no_think"));
    assert_eq!(a.calls[0].0.answer.as_ref().unwrap().prompt_tokens, Some(321));
}

#[tokio::test]
async fn prose_and_think_blocks_around_the_json_are_ignored() {
    let prose =
        format!("Sure! The best path is:\n```json\n{}\n```\nGood luck.", path(&[0, 1, 2, 3]));
    let (a, _) = ask(vec![Reply::Content(prose, "stop")], |_| {}).await;
    assert_eq!(a.result.unwrap().nodes, vec![0, 1, 2, 3]);
    let think = format!("<think>node 4 {{maybe}} is far</think>\n{}", path(&[0, 1, 2]));
    let (a, _) = ask(vec![Reply::Content(think, "stop")], |_| {}).await;
    assert_eq!(a.result.unwrap().nodes, vec![0, 1, 2]);
}

#[tokio::test]
async fn a_wrong_id_is_retried_with_the_error_then_accepted() {
    let (a, s) = ask(
        vec![Reply::Content(path(&[0, 1, 99]), "stop"), Reply::Content(path(&[0, 1, 2]), "stop")],
        |_| {},
    )
    .await;
    assert_eq!(reasons(&a), vec!["unknown_id"]);
    assert!(a.retried());
    assert_eq!(a.result.unwrap().nodes, vec![0, 1, 2]);
    let retry = &s.seen.lock().unwrap().bodies[1];
    let msgs = retry["messages"].as_array().unwrap();
    assert_eq!(msgs.len(), 4, "system, user, the refused answer, the correction");
    assert!(msgs[3]["content"].as_str().unwrap().contains("node 99 is not a node of the graph"));
}

#[tokio::test]
async fn two_bad_answers_give_up_after_one_retry() {
    for (bad, reason) in [
        (path(&[0, 1, 99]), "unknown_id"),
        (r#"{"path": ["n1"]}"#.to_string(), "unknown_id"),
        (path(&[2, 3]), "wrong_start"),
        (path(&[0, 1, 5]), "explored_target"),
        (r#"{"route": [0, 1]}"#.to_string(), "schema"),
        ("I cannot help with that.".to_string(), "no_json"),
        ("<think>hmm</think>".to_string(), "empty"),
    ] {
        let (a, s) = ask(vec![Reply::Content(bad.clone(), "stop")], |_| {}).await;
        assert!(a.result.is_err(), "{bad} was accepted");
        assert_eq!(reasons(&a), vec![reason, reason], "{bad}");
        assert_eq!(s.requests(), 2, "{bad}: one retry only");
    }
}

#[tokio::test]
async fn non_adjacent_hops_are_joined_or_refused() {
    let (a, _) = ask(vec![Reply::Content(path(&[0, 3]), "stop")], |_| {}).await;
    let p = a.result.unwrap();
    assert_eq!((p.nodes, p.joined_hops), (vec![0, 1, 2, 3], 1));
    let (a, _) = ask(vec![Reply::Content(path(&[0, 3]), "stop")], |c| c.join_hops = false).await;
    assert_eq!(a.result, Err(LlmError::NotAdjacent { from: 0, to: 3 }));
    assert_eq!(reasons(&a), vec!["not_adjacent", "not_adjacent"]);
}

#[tokio::test]
async fn truncated_output_is_a_failure_and_retried() {
    let cut = r#"{"path": [0, 1, "#.to_string();
    let (a, s) =
        ask(vec![Reply::Content(cut, "length"), Reply::Content(path(&[0, 1, 2]), "stop")], |_| {})
            .await;
    assert_eq!(reasons(&a), vec!["truncated"]);
    assert_eq!(a.result.unwrap().nodes, vec![0, 1, 2]);
    assert_eq!(s.requests(), 2);
}

#[tokio::test]
async fn http_500_is_not_retried() {
    let (a, s) = ask(vec![Reply::Status(500, "literal_error".into())], |_| {}).await;
    assert!(matches!(a.result, Err(LlmError::Http { status: 500, .. })));
    assert_eq!(s.requests(), 1);
}

#[tokio::test]
async fn a_server_that_never_answers_times_out() {
    let t0 = Instant::now();
    let (a, s) =
        ask(vec![Reply::Hang(Duration::from_secs(30))], |c| c.timeout = Duration::from_millis(300))
            .await;
    assert!(matches!(a.result, Err(LlmError::Timeout { timeout_ms: 300 })), "{:?}", a.result);
    assert!(t0.elapsed() < Duration::from_secs(3), "{:?}", t0.elapsed());
    assert_eq!(s.requests(), 1);
}

#[tokio::test]
async fn a_closed_port_is_a_transport_error() {
    let port = std::net::TcpListener::bind("127.0.0.1:0").unwrap().local_addr().unwrap().port();
    let c = client(&format!("http://127.0.0.1:{port}"), |_| {});
    let a = ask_path(&c, &graph(1), &Memory::default(), None).await;
    assert!(matches!(a.result, Err(LlmError::Transport(_))), "{:?}", a.result);
}

#[tokio::test]
async fn the_llama_cpp_python_and_ollama_dialects_send_their_shapes() {
    let (a, s) = ask(vec![Reply::Content(path(&[0, 1, 2]), "stop")], |c| {
        c.dialect = Dialect::LlamaCppPython
    })
    .await;
    assert!(a.result.is_ok());
    let body = s.seen.lock().unwrap().bodies[0].clone();
    assert_eq!(body["response_format"]["type"], "json_object");
    assert!(body["response_format"]["schema"]["properties"]["path"].is_object());
    let (a, s) = ask(vec![Reply::Ollama(path(&[0, 1, 2]))], |c| c.dialect = Dialect::Ollama).await;
    assert_eq!(a.result.unwrap().nodes, vec![0, 1, 2]);
    let seen = s.seen.lock().unwrap();
    assert_eq!(seen.paths[0], "/api/chat");
    assert_eq!(
        (seen.bodies[0]["think"].clone(), seen.bodies[0]["stream"].clone()),
        (false.into(), false.into())
    );
    assert_eq!(a.calls[0].0.answer.as_ref().unwrap().completion_tokens, Some(9));
}

#[tokio::test]
async fn requests_to_one_endpoint_are_bounded_and_carry_the_api_key() {
    let s = Server::start(vec![Reply::Content(path(&[0, 1, 2]), "stop")]).await;
    // HOME is set in every test environment; it stands in for an API key variable.
    let c = client(&s.url, |c| {
        c.max_concurrent = 2;
        c.api_key_env = "HOME".into();
    });
    let mut set = tokio::task::JoinSet::new();
    for _ in 0..6 {
        let c = c.clone();
        set.spawn(async move { ask_path(&c, &graph(3), &Memory::default(), None).await });
    }
    while let Some(a) = set.join_next().await {
        assert!(a.unwrap().result.is_ok());
    }
    let seen = s.seen.lock().unwrap();
    assert_eq!(seen.bodies.len(), 6);
    assert!(seen.max_in_flight <= 2 && seen.max_in_flight >= 1, "{}", seen.max_in_flight);
    let home = std::env::var("HOME").unwrap();
    assert_eq!(seen.auth[0].as_deref(), Some(format!("Bearer {home}").as_str()));
}

/// A caller that stops waiting (its robot left, a newer graph came) does not free the slot
/// while its request is still open at the server: the next request waits for it.
#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_cancelled_request_keeps_its_slot_until_the_server_is_done() {
    let s = Server::start(vec![Reply::Hang(Duration::from_millis(400))]).await;
    let c = client(&s.url, |c| c.max_concurrent = 1);
    let first = {
        let c = c.clone();
        tokio::spawn(async move { ask_path(&c, &graph(3), &Memory::default(), None).await })
    };
    let t0 = Instant::now();
    while s.requests() < 1 {
        assert!(t0.elapsed() < Duration::from_secs(5), "no request");
        tokio::time::sleep(Duration::from_millis(10)).await;
    }
    first.abort();
    let _ = first.await;
    let second = ask_path(&c, &graph(3), &Memory::default(), None).await;
    assert!(second.result.is_err(), "the scripted hang answers an empty path");
    let seen = s.seen.lock().unwrap();
    assert_eq!(seen.max_in_flight, 1, "the cancelled request and the next one overlapped");
    assert!(seen.bodies.len() >= 2);
}

#[tokio::test]
async fn strategy_generation_uses_the_llm_and_falls_back_per_call() {
    let c = fare_reasoner::strategy::keywords::characterise("dense forest");
    let s = fare_reasoner::strategy::rules::balanced();
    let server = Server::start(vec![
        Reply::Content(serde_json::to_string(&c).unwrap(), "stop"),
        Reply::Content(format!("<think>ok</think>{}", serde_json::to_string(&s).unwrap()), "stop"),
    ])
    .await;
    let cl = client(&server.url, |_| {});
    let (g, errors) = generate(Some(&cl), "dense forest").await;
    assert!(errors.is_empty(), "{errors:?}");
    assert_eq!((g.characterisation_source, g.strategy_source), (Origin::Llm, Origin::Llm));
    assert_eq!(g.strategy, s);
    // A strategy with an unknown value is refused: the rule table is used, and says so.
    let bad = serde_json::to_string(&s)
        .unwrap()
        .replace("boundary_first", "zigzag")
        .replace("systematic", "zigzag");
    let server = Server::start(vec![
        Reply::Content(serde_json::to_string(&c).unwrap(), "stop"),
        Reply::Content(bad, "stop"),
    ])
    .await;
    let (g, errors) = generate(Some(&client(&server.url, |_| {})), "dense forest").await;
    assert_eq!((g.characterisation_source, g.strategy_source), (Origin::Llm, Origin::Rules));
    assert_eq!(errors.iter().map(LlmError::reason).collect::<Vec<_>>(), vec!["schema"]);
    let (g, errors) = generate(None, "dense forest").await;
    assert_eq!(
        (g.characterisation_source, g.strategy_source, errors.len()),
        (Origin::Keywords, Origin::Rules, 0)
    );
}

/// a server that accepts and never answers costs one deadline for the whole
/// characterisation + strategy exchange, not one timeout per call (it used to take two).
#[tokio::test]
async fn characterize_is_bounded_by_one_deadline() {
    let server = Server::start(vec![Reply::Hang(Duration::from_secs(30))]).await;
    let cl = client(&server.url, |c| {
        c.timeout = Duration::from_millis(700);
        c.deadline = Duration::from_millis(700);
    });
    let t0 = Instant::now();
    let (g, errors) = generate(Some(&cl), "dense forest").await;
    let took = t0.elapsed();
    assert_eq!((g.characterisation_source, g.strategy_source), (Origin::Keywords, Origin::Rules));
    assert_eq!(errors.iter().map(LlmError::reason).collect::<Vec<_>>(), vec!["timeout"; 2]);
    assert_eq!(server.requests(), 1, "no time was left for the strategy request");
    assert!(took < Duration::from_millis(1400), "two timeouts' worth: {took:?}");
}

/// The retry of a path question shares the first call's deadline.
#[tokio::test]
async fn a_retry_gets_only_what_is_left_of_the_deadline() {
    let slow_wrong = Reply::Hang(Duration::from_millis(500));
    let (a, server) = ask(vec![slow_wrong, Reply::Hang(Duration::from_secs(30))], |c| {
        c.timeout = Duration::from_secs(5);
        c.deadline = Duration::from_millis(900);
    })
    .await;
    assert_eq!(server.requests(), 2, "{:?}", a.calls);
    assert!(
        matches!(a.result, Err(LlmError::Timeout { timeout_ms }) if timeout_ms < 500),
        "{:?}",
        a.result
    );
}
