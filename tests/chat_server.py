"""A real OpenAI-compatible chat-completions server on 127.0.0.1 for the knowledge tests.

Each test scripts the replies it wants (status, body, delay) in order; unscripted requests get a
deterministic answer (bullet lines for geometric prompts, prose otherwise). Every request is recorded.
"""

from __future__ import annotations

import json
import threading
import time
from dataclasses import dataclass, field
from http.server import BaseHTTPRequestHandler, ThreadingHTTPServer
from typing import Self


@dataclass
class Reply:
    status: int = 200
    body: bytes | None = None  # None: a well-formed completion
    delay_s: float = 0.0
    headers: dict[str, str] = field(default_factory=dict)


def completion(content: str) -> bytes:
    return json.dumps({"id": "x", "object": "chat.completion",
                       "choices": [{"index": 0, "message": {"role": "assistant", "content": content},
                                    "finish_reason": "stop"}]}).encode()


def default_answer(prompt: str, seed: object) -> str:
    if "bullet list" in prompt:
        return f"Here you go:\n1. part one: a cylinder ({seed})\n2. part two: a flat box\n* part three: a loop"
    return f"Answer {seed} to: {prompt[:40]}. It has a second sentence."


class ChatServer:
    """Context manager: `with ChatServer() as server: server.url` is the base URL (no /v1)."""

    def __init__(self) -> None:
        self.script: list[Reply] = []
        self.requests: list[dict] = []
        outer = self

        class Handler(BaseHTTPRequestHandler):
            def log_message(self, *args: object) -> None:  # keep test output quiet
                pass

            def do_POST(self) -> None:
                body = json.loads(self.rfile.read(int(self.headers["Content-Length"])))
                outer.requests.append({"path": self.path, "headers": dict(self.headers), "body": body})
                reply = outer.script.pop(0) if outer.script else Reply()
                time.sleep(reply.delay_s)
                seed = body.get("seed", len(outer.requests))
                payload = reply.body if reply.body is not None else completion(
                    default_answer(body["messages"][-1]["content"], seed))
                try:
                    self.send_response(reply.status)
                    for key, value in reply.headers.items():
                        self.send_header(key, value)
                    self.send_header("Content-Type", "application/json")
                    self.send_header("Content-Length", str(len(payload)))
                    self.end_headers()
                    self.wfile.write(payload)
                except (BrokenPipeError, ConnectionResetError):  # the client gave up (timeout test)
                    pass

        self._server = ThreadingHTTPServer(("127.0.0.1", 0), Handler)
        self._server.daemon_threads = True
        self.url = f"http://127.0.0.1:{self._server.server_address[1]}"
        self._thread = threading.Thread(target=self._server.serve_forever, daemon=True)

    def __enter__(self) -> Self:
        self._thread.start()
        return self

    def __exit__(self, *exc: object) -> None:
        self._server.shutdown()
        self._server.server_close()
