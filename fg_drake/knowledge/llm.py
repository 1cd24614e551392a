"""OpenAI-compatible chat-completions client (vLLM, llama.cpp server, Ollama, hosted APIs) on stdlib urllib.

Why its own client: the knowledge layer needs only one endpoint, and it must retry politely, rate-limit,
cache every raw answer on disk (so a rerun or a resumed build costs nothing) and keep the API key out of
every message, log line and file. The key is read from an environment variable whose name is configured.
"""

from __future__ import annotations

import hashlib
import json
import logging
import os
import threading
import time
import urllib.error
import urllib.parse
import urllib.request
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

from fg_drake.errors import FgDrakeError
from fg_drake.paths import user_cache_dir

log = logging.getLogger(__name__)

DEFAULT_API_KEY_ENV = "FG_DRAKE_LLM_API_KEY"
_RETRY_STATUSES = frozenset({408, 409, 425, 429, 500, 502, 503, 504})


@dataclass(frozen=True)
class LLMConfig:
    """Where and how to ask. `base_url` may end in /v1 or not ("http://127.0.0.1:11434" for Ollama)."""

    base_url: str
    model: str
    api_key_env: str = DEFAULT_API_KEY_ENV
    temperature: float = 1.0
    max_tokens: int = 400
    timeout_s: float = 60.0
    max_retries: int = 4
    backoff_s: float = 1.0
    max_backoff_s: float = 30.0
    requests_per_second: float = 2.0
    seed: int | None = None  # sent as seed + sample index where servers support it (vLLM, llama.cpp)
    system_prompt: str | None = None
    cache_dir: Path | None = field(default_factory=lambda: user_cache_dir() / "llm")

    @property
    def endpoint(self) -> str:
        base = self.base_url.rstrip("/")
        return f"{base}/chat/completions" if base.endswith("/v1") else f"{base}/v1/chat/completions"


def _safe_url(url: str) -> str:
    """The URL without any user:password@ part, for messages."""
    parts = urllib.parse.urlsplit(url)
    host = parts.hostname or ""
    netloc = f"{host}:{parts.port}" if parts.port else host
    return urllib.parse.urlunsplit((parts.scheme, netloc, parts.path, "", ""))


class ChatClient:
    """Asks one prompt and returns the answer text; answer `sample_index` of a prompt is cached on disk."""

    def __init__(self, config: LLMConfig, *, sleep: Callable[[float], None] = time.sleep) -> None:
        if not config.base_url.startswith(("http://", "https://")):
            raise FgDrakeError(f"LLM base URL must start with http:// or https:// (got '{config.base_url}')")
        if not config.model:
            raise FgDrakeError("LLM model name is empty")
        if config.requests_per_second <= 0:
            raise FgDrakeError(f"requests_per_second must be > 0 (got {config.requests_per_second})")
        self.config = config
        self._api_key = os.environ.get(config.api_key_env) or None
        self._sleep = sleep
        self._lock = threading.Lock()
        self._next_request_at = 0.0

    def __repr__(self) -> str:
        return f"ChatClient(url={_safe_url(self.config.endpoint)!r}, model={self.config.model!r})"

    def _redact(self, text: str) -> str:
        return text.replace(self._api_key, "***") if self._api_key else text

    def cache_key(self, prompt: str, sample_index: int) -> str:
        """sha256 of (prompt, system prompt, model, sample index): never of the key or the URL."""
        payload = json.dumps([prompt, self.config.system_prompt, self.config.model, sample_index])
        return hashlib.sha256(payload.encode()).hexdigest()

    def _cache_path(self, key: str) -> Path | None:
        return None if self.config.cache_dir is None else self.config.cache_dir / key[:2] / f"{key}.json"

    def complete(self, prompt: str, sample_index: int = 0) -> str:
        """Answer `sample_index` (0, 1, …: independent samples) to `prompt`, from the cache when present."""
        key = self.cache_key(prompt, sample_index)
        path = self._cache_path(key)
        if path is not None and path.is_file():
            try:
                return json.loads(path.read_text(encoding="utf-8"))["answer"]
            except (ValueError, KeyError):
                log.warning("ignoring unreadable LLM cache file %s", path)
        answer = self._request(prompt, sample_index)
        if path is not None:
            path.parent.mkdir(parents=True, exist_ok=True)
            record = {"prompt": prompt, "system_prompt": self.config.system_prompt, "model": self.config.model,
                      "sample_index": sample_index, "answer": answer}
            tmp = path.with_suffix(f".tmp{os.getpid()}")
            tmp.write_text(json.dumps(record, ensure_ascii=False, indent=2), encoding="utf-8")
            tmp.replace(path)
        return answer

    def sample(self, prompt: str, n: int) -> list[str]:
        """`n` independent answers to one prompt (N_a in the paper)."""
        return [self.complete(prompt, i) for i in range(n)]

    def _wait_for_rate_limit(self) -> None:
        with self._lock:
            now = time.monotonic()
            wait = self._next_request_at - now
            self._next_request_at = max(now, self._next_request_at) + 1.0 / self.config.requests_per_second
        if wait > 0:
            self._sleep(wait)

    def _body(self, prompt: str, sample_index: int) -> bytes:
        messages = [{"role": "user", "content": prompt}]
        if self.config.system_prompt:
            messages.insert(0, {"role": "system", "content": self.config.system_prompt})
        body: dict[str, object] = {"model": self.config.model, "messages": messages,
                                   "temperature": self.config.temperature, "max_tokens": self.config.max_tokens}
        if self.config.seed is not None:
            body["seed"] = self.config.seed + sample_index
        return json.dumps(body).encode()

    def _request(self, prompt: str, sample_index: int) -> str:
        url = self.config.endpoint
        shown = _safe_url(url)
        headers = {"Content-Type": "application/json", "Accept": "application/json"}
        if self._api_key:
            headers["Authorization"] = f"Bearer {self._api_key}"
        data = self._body(prompt, sample_index)
        for attempt in range(self.config.max_retries + 1):
            self._wait_for_rate_limit()
            delay = min(self.config.max_backoff_s, self.config.backoff_s * 2**attempt)
            try:
                with urllib.request.urlopen(
                    urllib.request.Request(url, data=data, headers=headers, method="POST"),
                    timeout=self.config.timeout_s,
                ) as response:
                    raw = response.read()
                return self._answer(raw, shown)
            except urllib.error.HTTPError as error:
                detail = self._redact(error.read(300).decode("utf-8", "replace").strip())
                if error.code not in _RETRY_STATUSES or attempt == self.config.max_retries:
                    raise FgDrakeError(f"LLM request to {shown} failed with HTTP {error.code}: {detail}") from None
                retry_after = error.headers.get("Retry-After", "")
                if retry_after.replace(".", "", 1).isdigit():
                    delay = min(self.config.max_backoff_s, float(retry_after))
                problem = f"HTTP {error.code}"
            except (TimeoutError, urllib.error.URLError, ConnectionError) as error:
                reason = getattr(error, "reason", error)
                problem = "timeout" if isinstance(reason, TimeoutError) else str(reason)
                if attempt == self.config.max_retries:
                    raise FgDrakeError(f"LLM request to {shown} failed after {attempt + 1} attempts: "
                                       f"{self._redact(problem)}") from None
            log.warning("LLM request to %s: %s; retry %d/%d in %.1f s", shown, self._redact(problem),
                        attempt + 1, self.config.max_retries, delay)
            self._sleep(delay)
        raise AssertionError("unreachable: the loop returns or raises")

    def _answer(self, raw: bytes, shown: str) -> str:
        try:
            content = json.loads(raw)["choices"][0]["message"]["content"]
        except (ValueError, KeyError, IndexError, TypeError):
            snippet = self._redact(raw[:200].decode("utf-8", "replace"))
            raise FgDrakeError(f"LLM response from {shown} is not a chat completion: {snippet!r}") from None
        if not isinstance(content, str) or not content.strip():
            raise FgDrakeError(f"LLM response from {shown} has an empty message content")
        return content.strip()
