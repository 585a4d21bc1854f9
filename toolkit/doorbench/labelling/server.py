"""The labelling app's HTTP side (Starlette, served by uvicorn): routes only.

Safety. No path from a request reaches the file system: frames are addressed by an integer
index (Starlette's ``int`` converter, then checked against the recording), and the page's
files are a fixed allow-list read from the package once at start. Every answer is JSON or
one of those files; the page puts labels' text into the DOM with ``textContent`` only, and a
Content-Security-Policy allows scripts from this app alone. Requests must name this server
as their Host (no DNS rebinding) and saves must be JSON (a plain form from another site
cannot post one).
"""

from __future__ import annotations

import json
from importlib.resources import files
from typing import Any

from starlette.applications import Starlette
from starlette.concurrency import run_in_threadpool
from starlette.exceptions import HTTPException
from starlette.middleware import Middleware
from starlette.middleware.trustedhost import TrustedHostMiddleware
from starlette.requests import Request
from starlette.responses import JSONResponse, Response
from starlette.routing import Route
from starlette.types import ASGIApp, Message, Receive, Scope, Send

from doorbench.errors import DoorbenchError
from doorbench.labelling.session import BadRequest, NotFound, Session
from doorbench.labelling.store import StaleRevision

# the page's files: name -> media type (nothing else is ever served from the package)
STATIC = {
    "index.html": "text/html; charset=utf-8",
    "app.js": "text/javascript; charset=utf-8",
    "app.css": "text/css; charset=utf-8",
}
HEADERS = {
    "content-security-policy": "default-src 'none'; script-src 'self'; style-src 'self'; "
    "img-src 'self'; connect-src 'self'; frame-ancestors 'none'; base-uri 'none'",
    "x-content-type-options": "nosniff",
    "referrer-policy": "no-referrer",
    "cache-control": "no-store",
}


class _SecurityHeaders:
    def __init__(self, app: ASGIApp) -> None:
        self.app = app

    async def __call__(self, scope: Scope, receive: Receive, send: Send) -> None:
        async def send_with(message: Message) -> None:
            if message["type"] == "http.response.start":
                message.setdefault("headers", [])
                message["headers"] = list(message["headers"]) + [
                    (k.encode(), v.encode()) for k, v in HEADERS.items()
                ]
            await send(message)

        await self.app(scope, receive, send_with)


def _static() -> dict[str, bytes]:
    root = files("doorbench.labelling") / "static"
    return {name: (root / name).read_bytes() for name in STATIC}


def create_app(session: Session, allowed_hosts: list[str] | None = None) -> Starlette:
    """The app serving ``session`` (``allowed_hosts``: the names the page may use)."""
    pages = _static()

    def page(name: str) -> Response:
        return Response(pages[name], media_type=STATIC[name])

    async def index(request: Request) -> Response:
        return page("index.html")

    async def static(request: Request) -> Response:
        name = request.path_params["name"]
        if name not in STATIC or name == "index.html":
            raise HTTPException(404, "no such file")
        return page(name)

    async def summary(request: Request) -> Response:
        return JSONResponse(session.summary())

    async def frame(request: Request) -> Response:
        return JSONResponse(await run_in_threadpool(session.frame, request.path_params["index"]))

    async def image(request: Request) -> Response:
        png = await run_in_threadpool(session.image_png, request.path_params["index"])
        return Response(png, media_type="image/png")

    async def save(request: Request) -> Response:
        if request.headers.get("content-type", "").split(";")[0].strip() != "application/json":
            raise HTTPException(415, "labels must be sent as application/json")
        try:
            body: Any = json.loads(await request.body())
        except (json.JSONDecodeError, UnicodeDecodeError) as exc:
            raise BadRequest(f"not JSON ({exc})") from exc
        return JSONResponse(
            await run_in_threadpool(session.save, request.path_params["index"], body)
        )

    async def errors(request: Request) -> Response:
        return JSONResponse(await run_in_threadpool(session.errors))

    def answer(status: int) -> Any:
        async def handler(request: Request, exc: Exception) -> Response:
            detail = exc.detail if isinstance(exc, HTTPException) else str(exc)
            code = exc.status_code if isinstance(exc, HTTPException) else status
            return JSONResponse({"error": detail}, status_code=code)

        return handler

    return Starlette(
        routes=[
            Route("/", index),
            Route("/favicon.ico", lambda request: Response(status_code=204)),
            Route("/static/{name}", static),
            Route("/api/session", summary),
            Route("/api/frames/{index:int}", frame),
            Route("/api/frames/{index:int}/image.png", image),
            Route("/api/frames/{index:int}/labels", save, methods=["PUT"]),
            Route("/api/errors", errors),
        ],
        middleware=[
            Middleware(_SecurityHeaders),
            Middleware(TrustedHostMiddleware, allowed_hosts=allowed_hosts or ["*"]),
        ],
        exception_handlers={
            HTTPException: answer(500),
            NotFound: answer(404),
            BadRequest: answer(400),
            StaleRevision: answer(409),
            DoorbenchError: answer(409),
        },
    )
