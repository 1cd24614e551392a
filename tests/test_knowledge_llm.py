"""The chat-completions client against a real HTTP server on 127.0.0.1: retries, timeouts, cache, secrecy."""

from __future__ import annotations

import json
import logging
import time

import pytest
from chat_server import ChatServer, Reply, completion

from fg_drake.errors import FgDrakeError
from fg_drake.knowledge.llm import ChatClient, LLMConfig

SECRET = "sk-test-SECRET-value-123"


@pytest.fixture
def server():
    with ChatServer() as s:
        yield s


@pytest.fixture
def secret_env(monkeypatch):
    monkeypatch.setenv("MY_LLM_KEY", SECRET)
    return "MY_LLM_KEY"


def make_client(server, tmp_path, sleeps=None, **kwargs):
    config = LLMConfig(base_url=kwargs.pop("base_url", server.url), model="test-model",
                       cache_dir=tmp_path / "cache", backoff_s=0.5, requests_per_second=1000, **kwargs)
    return ChatClient(config, sleep=(sleeps.append if sleeps is not None else lambda s: None))


def test_answer_request_and_key_header(server, tmp_path, secret_env):
    client = make_client(server, tmp_path, api_key_env=secret_env, temperature=0.7, seed=10)
    answer = client.complete("What is a mug?", sample_index=2)
    assert answer.startswith("Answer 12 to: What is a mug?")
    request = server.requests[0]
    assert request["path"] == "/v1/chat/completions"
    assert request["headers"]["Authorization"] == f"Bearer {SECRET}"
    assert request["body"]["model"] == "test-model"
    assert request["body"]["temperature"] == 0.7 and request["body"]["seed"] == 12
    assert request["body"]["messages"] == [{"role": "user", "content": "What is a mug?"}]


def test_base_url_with_v1_and_no_key(server, tmp_path, monkeypatch):
    monkeypatch.delenv("FG_DRAKE_LLM_API_KEY", raising=False)
    client = make_client(server, tmp_path, base_url=server.url + "/v1/")
    client.complete("hi")
    assert server.requests[0]["path"] == "/v1/chat/completions"
    assert "Authorization" not in server.requests[0]["headers"]
    assert "seed" not in server.requests[0]["body"]


def test_retries_500_and_429_then_success(server, tmp_path):
    server.script = [Reply(500, b"boom"), Reply(429, b"slow down"), Reply(503, b"busy", headers={"Retry-After": "3"})]
    sleeps: list[float] = []
    assert make_client(server, tmp_path, sleeps).complete("q").startswith("Answer")
    assert len(server.requests) == 4
    backoffs = [s for s in sleeps if s > 0.01]  # the rest are the rate limiter's sub-millisecond waits
    assert backoffs == [0.5, 1.0, 3.0]  # exponential backoff, then the server's Retry-After


def test_gives_up_after_retries_with_url_and_status(server, tmp_path, secret_env, caplog):
    server.script = [Reply(500, f"internal error, got Bearer {SECRET}".encode())] * 3
    client = make_client(server, tmp_path, api_key_env=secret_env, max_retries=2)
    with caplog.at_level(logging.DEBUG), pytest.raises(FgDrakeError) as error:
        client.complete("q")
    message = str(error.value)
    assert "HTTP 500" in message and f"{server.url}/v1/chat/completions" in message
    assert SECRET not in message and "***" in message
    assert len(server.requests) == 3
    assert caplog.records and all(SECRET not in r.getMessage() for r in caplog.records)
    assert SECRET not in repr(client)


def test_client_error_is_not_retried(server, tmp_path):
    server.script = [Reply(404, b'{"error": "model not found"}')]
    with pytest.raises(FgDrakeError, match="HTTP 404.*model not found"):
        make_client(server, tmp_path).complete("q")
    assert len(server.requests) == 1


def test_timeout_retried_then_reported(server, tmp_path):
    server.script = [Reply(delay_s=1.0), Reply()]
    assert make_client(server, tmp_path, timeout_s=0.2).complete("q").startswith("Answer")
    server.script = [Reply(delay_s=1.0), Reply(delay_s=1.0)]
    with pytest.raises(FgDrakeError, match="after 2 attempts: timeout"):
        make_client(server, tmp_path, timeout_s=0.2, max_retries=1).complete("other prompt")


def test_connection_refused_names_url_without_credentials(tmp_path):
    config = LLMConfig(base_url="http://user:pw@127.0.0.1:9/v1", model="m", cache_dir=None, max_retries=1,
                       backoff_s=0.0)
    with pytest.raises(FgDrakeError) as error:
        ChatClient(config, sleep=lambda s: None).complete("q")
    assert "http://127.0.0.1:9/v1/chat/completions" in str(error.value)
    assert "pw" not in str(error.value)


@pytest.mark.parametrize("body", [b"not json at all", b'{"choices": []}', b'{"choices": [{"message": {}}]}',
                                  completion("   ")])
def test_malformed_response(server, tmp_path, body):
    server.script = [Reply(200, body)]
    with pytest.raises(FgDrakeError, match="chat completion|empty message"):
        make_client(server, tmp_path).complete("q")
    assert len(server.requests) == 1


def test_cache_hits_and_files_hold_no_key(server, tmp_path, secret_env):
    client = make_client(server, tmp_path, api_key_env=secret_env)
    first = client.sample("Describe a mug.", 3)
    assert len(server.requests) == 3 and len(set(first)) == 3
    again = make_client(server, tmp_path, api_key_env=secret_env).sample("Describe a mug.", 3)
    assert again == first and len(server.requests) == 3  # a new client reads the disk cache
    files = list((tmp_path / "cache").rglob("*.json"))
    assert len(files) == 3
    for path in files:
        text = path.read_text()
        assert SECRET not in text and "MY_LLM_KEY" not in text and server.url not in text
        assert json.loads(text)["model"] == "test-model"
    other_model = ChatClient(LLMConfig(base_url=server.url, model="other", cache_dir=tmp_path / "cache"))
    other_model.complete("Describe a mug.")
    assert len(server.requests) == 4  # the model is part of the key


def test_cache_key_does_not_depend_on_key(server, tmp_path, monkeypatch):
    monkeypatch.setenv("FG_DRAKE_LLM_API_KEY", "one")
    key_one = make_client(server, tmp_path).cache_key("p", 0)
    monkeypatch.setenv("FG_DRAKE_LLM_API_KEY", "two")
    assert make_client(server, tmp_path).cache_key("p", 0) == key_one != make_client(server, tmp_path).cache_key("p", 1)


def test_rate_limit_spaces_requests(server, tmp_path):
    config = LLMConfig(base_url=server.url, model="m", cache_dir=None, requests_per_second=10)
    client = ChatClient(config)
    start = time.monotonic()
    for i in range(4):
        client.complete("q", i)
    assert time.monotonic() - start >= 0.3 - 1e-3  # 4 requests at 10/s: 3 gaps of 0.1 s


@pytest.mark.parametrize("kwargs, match", [({"base_url": "127.0.0.1:8000"}, "http"), ({"model": ""}, "model"),
                                           ({"requests_per_second": 0}, "requests_per_second")])
def test_bad_config(kwargs, match):
    config = {"base_url": "http://127.0.0.1:8000", "model": "m"} | kwargs
    with pytest.raises(FgDrakeError, match=match):
        ChatClient(LLMConfig(**config))
