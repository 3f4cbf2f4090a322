"""Errors as application/problem+json (RFC 9457): the ApiError routes raise, the response
every handler returns, and the request-body limit."""

from __future__ import annotations

from typing import Any

from fastapi.responses import JSONResponse
from starlette.exceptions import HTTPException
from starlette.types import ASGIApp, Message, Receive, Scope, Send

from schemas.api import Problem

PROBLEM = "application/problem+json"


class ApiError(HTTPException):
    def __init__(
        self,
        status: int,
        title: str,
        detail: str | None = None,
        errors: list[tuple[str, str]] | None = None,
        headers: dict[str, str] | None = None,
    ) -> None:
        super().__init__(status_code=status, detail=detail, headers=headers)
        self.title = title
        self.errors = errors or []


def problem(
    status: int,
    title: str,
    detail: str | None = None,
    errors: list[tuple[str, str]] | None = None,
    headers: dict[str, str] | None = None,
) -> JSONResponse:
    body = Problem(
        title=title,
        status=status,
        detail=detail,
        errors=[{"field": f, "rule": r} for f, r in errors or []],
    )  # type: ignore[misc]
    return JSONResponse(body.model_dump(), status_code=status, media_type=PROBLEM, headers=headers)


class HostCheck:
    """400 problem+json for a Host header that names none of the allowed hosts (only
    installed where no token guards the API: a page elsewhere could otherwise reach a
    loopback service through a DNS name it points at 127.0.0.1)."""

    def __init__(self, app: ASGIApp, allowed: set[str]) -> None:
        self.app, self.allowed = app, allowed

    async def __call__(self, scope: Scope, receive: Receive, send: Send) -> None:
        if scope["type"] in ("http", "websocket"):
            host = dict(scope.get("headers", [])).get(b"host", b"").decode("latin-1")
            name = host.rsplit(":", 1)[0] if not host.endswith("]") else host
            if name.strip("[]") not in self.allowed:
                r = problem(400, "host not allowed", f"Host '{host[:100]}' is not served here")
                await r(scope, receive, send)
                return
        await self.app(scope, receive, send)


class BodyLimit:
    """413 for a request body over the limit, whether announced or streamed."""

    def __init__(self, app: ASGIApp, limit: int) -> None:
        self.app, self.limit = app, limit

    async def __call__(self, scope: Scope, receive: Receive, send: Send) -> None:
        if scope["type"] != "http":
            await self.app(scope, receive, send)
            return
        for k, v in scope.get("headers", []):
            if k == b"content-length" and v.isdigit() and int(v) > self.limit:
                await self._refuse(scope, receive, send)
                return
        seen = 0

        async def limited() -> Message:
            nonlocal seen
            msg = await receive()
            if msg["type"] == "http.request":
                seen += len(msg.get("body", b""))
                if seen > self.limit:
                    raise ApiError(
                        413, "request body too large", f"the limit is {self.limit} bytes"
                    )
            return msg

        await self.app(scope, limited, send)

    async def _refuse(self, scope: Scope, receive: Receive, send: Send) -> None:
        r = problem(413, "request body too large", f"the limit is {self.limit} bytes")
        await r(scope, receive, send)


def busy(title: str, detail: str) -> ApiError:
    """A 503 that asks the client to come back (Retry-After, seconds)."""
    return ApiError(503, title, detail, headers={"Retry-After": "5"})


def disk_full(exc: BaseException) -> bool:
    """Whether an error is the data directory running out of space (the OS's ENOSPC, or
    SQLite's 'database or disk is full', as SQLAlchemy wraps it)."""
    import errno
    import sqlite3

    import sqlalchemy.exc

    if isinstance(exc, sqlalchemy.exc.DBAPIError) and exc.orig is not None:
        exc = exc.orig
    if isinstance(exc, OSError) and exc.errno in (errno.ENOSPC, errno.EDQUOT):
        return True
    return isinstance(exc, sqlite3.OperationalError) and "disk is full" in str(exc)


_TITLES = {
    400: "Bad request",
    401: "Unauthorized: a bearer token is needed",
    404: "No such job or probe",
    409: "The job is not in a state that allows this",
    413: "Request body too large",
    416: "Range not satisfiable",
    422: "A field breaks a rule",
    503: "Busy: retry after the Retry-After header's seconds",
    507: "The data directory is full",
}


def problems(*codes: int) -> dict[int | str, dict[str, Any]]:
    """The error responses a route documents, each a problem+json Problem."""
    return {c: {"model": Problem, "description": _TITLES[c]} for c in codes}


def problem_media_types(schema: dict[str, Any]) -> dict[str, Any]:
    """Errors documented as application/problem+json, the type they are sent with (FastAPI
    writes application/json for every documented model)."""
    for ops in schema.get("paths", {}).values():
        for op in ops.values():
            for code, resp in op.get("responses", {}).items():
                content = resp.get("content", {})
                if str(code)[0] in "45" and "application/json" in content:
                    resp["content"] = {PROBLEM: content.pop("application/json")}
    return schema
