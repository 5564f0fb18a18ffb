"""The page's server: Starlette routes over gui/actions.py, one robot job at a time, SSE.

    app = make_app(settings, token=None, hosts=guard.allowed_hosts("127.0.0.1", 8765))
    uvicorn.Server(uvicorn.Config(app, ...)).run(sockets=[sock])     (command_line/commands/gui_cmds.py)

Routes (JSON in and out; the page is static/index.html):

    GET  /                      the page
    GET  /api/catalog | memory | stm | surprise   what the page lists
    GET  /api/items/NAME.png    a catalog object's picture
    GET  /api/events            server-sent events: job, frame, detections, room, step, progress, table
    POST /api/teach             {"name", "items"}
    POST /api/bring             {"name"}             (empty or missing: the least eaten)
    POST /api/surprise          {}                   propose one
    POST /api/surprise/bring    {}                   the robot sets the pending one up
    POST /api/surprise/accept   {"name"}             (optional)
    POST /api/surprise/reject   {}
    POST /api/forget            {"name", "confirm": true}

An action's error is its one-line message with status 400 (409 while the robot is busy),
shown in the page; an unexpected fault is one line too (500) and its traceback goes to the
server's stderr only.  Every action, refused or not, is a line of the study log.
"""

from __future__ import annotations

import contextlib
import html
import sys
import traceback
from pathlib import Path

import anyio
from starlette.applications import Starlette
from starlette.requests import ClientDisconnect, Request
from starlette.responses import HTMLResponse, JSONResponse, Response, StreamingResponse
from starlette.routing import Mount, Route
from starlette.staticfiles import StaticFiles

from breakfast_cli.base.errors import BreakfastError
from breakfast_cli.gui import actions
from breakfast_cli.gui.desk import Busy, Desk
from breakfast_cli.gui.guard import MAX_BODY, Guard, parse_body
from breakfast_cli.gui.live import Channel, LiveView, tap_detections
from breakfast_cli.gui.study_log import StudyLog, now

STATIC = Path(__file__).with_name("static")


class BadRequest(BreakfastError):
    pass


async def read_inputs(request: Request) -> dict:
    body = b""
    try:
        async for chunk in request.stream():
            body += chunk
            if len(body) > MAX_BODY:
                raise BadRequest(f"request body over {MAX_BODY} bytes")
    except ClientDisconnect:  # the client went away mid-body: a 400 in the log, no traceback
        raise BadRequest("the client disconnected before its request body arrived") from None
    return parse_body(body)


def summary(action: str, doc: dict) -> dict:
    """What the study log keeps of an action's result (no pictures)."""
    if action == "teach":
        keep = ("name", "items", "placed", "seen", "learning_error")
    elif action in ("bring", "surprise-bring"):
        out = {k: doc[k] for k in ("breakfast", "items", "reason", "day", "correct") if k in doc}
        if "objects" in doc:
            out["objects"] = [{k: o.get(k) for k in ("item", "delivered", "pe", "me", "ge", "user_fetch", "note")}
                              for o in doc["objects"]]
        return out
    else:
        keep = ("name", "items", "added", "rejected", "day")
    return {k: doc[k] for k in keep if k in doc}


def make_app(settings: actions.Settings, token: str | None, hosts, pictures=None) -> Guard:
    channel = Channel()
    desk = Desk(channel)
    log = StudyLog(settings.home if settings.home is not None else settings.state(sim=False).home)
    page = (STATIC / "index.html").read_text(encoding="utf-8")

    def view_for(items):
        return LiveView(channel, items)

    def tap(detect):
        return tap_detections(detect, channel)

    async def act(request: Request, action: str, work, robot: bool = False) -> JSONResponse:
        """Run one action: read and check its inputs, claim the robot, log what happened."""
        started = now()
        inputs: dict = {}
        try:
            inputs = await read_inputs(request)
            doc = await work(inputs)
            status, outcome = 200, {"ok": True, "status": 200, **summary(action, doc)}
        except Busy as exc:
            status, doc = 409, {"error": str(exc), "busy": True}
        except BreakfastError as exc:
            status, doc = 400, {"error": str(exc)}
        except Exception as exc:  # noqa: BLE001 - one line to the page, the traceback to the operator
            traceback.print_exc(file=sys.stderr)
            status, doc = 500, {"error": f"internal error: {type(exc).__name__}: {str(exc).splitlines()[0] if str(exc) else ''}"}
        if status != 200:
            outcome = {"ok": False, "status": status, "error": doc["error"]}
        logged = {k: v for k, v in inputs.items() if k in ("name", "items", "confirm")}
        await anyio.to_thread.run_sync(log.append, action, logged, outcome, started)
        return JSONResponse(doc, status)

    async def claimed(action: str, inputs: dict, check, run, live: bool):
        """check(inputs) in a thread, then run(checked) as the robot's one job."""
        job = desk.claim(action, {k: inputs.get(k) for k in ("name", "items") if k in inputs})
        try:
            checked = await anyio.to_thread.run_sync(check, inputs)
        except BaseException:
            desk.release(job)
            raise
        if live:
            return await desk.run(job, lambda: run(checked))
        try:
            return await anyio.to_thread.run_sync(run, checked)
        finally:
            desk.release(job)

    # -- the page ----------------------------------------------------------------------------------
    async def index(request: Request) -> Response:
        text = page.replace("{{TOKEN}}", html.escape(token or "", quote=True))
        return HTMLResponse(text, headers={"cache-control": "no-store"})

    async def get_json(fn) -> JSONResponse:
        try:
            return JSONResponse(await anyio.to_thread.run_sync(fn, settings))
        except BreakfastError as exc:
            return JSONResponse({"error": str(exc)}, 400)

    def reader(fn):
        async def route(request):
            return await get_json(fn)
        return route

    async def status(request):
        job = desk.current
        return JSONResponse({"busy": job is not None, "job": None if job is None else
                             {"id": job.id, "action": job.action, "inputs": job.inputs}})

    async def item_picture(request: Request) -> Response:
        png = None if pictures is None else await anyio.to_thread.run_sync(pictures.get, request.path_params["name"])
        if png is None:
            return JSONResponse({"error": "no picture"}, 404)
        return Response(png, media_type="image/png", headers={"cache-control": "max-age=3600"})

    async def events(request: Request) -> Response:
        return StreamingResponse(channel.subscribe(), media_type="text/event-stream",
                                 headers={"cache-control": "no-store", "x-accel-buffering": "no"})

    # -- the actions -------------------------------------------------------------------------------
    async def teach(request):
        return await act(request, "teach", lambda i: claimed("teach", i, lambda x: actions.check_teach(settings, x),
                                                             actions.teach, live=False))

    async def bring(request):
        return await act(request, "bring", lambda i: claimed(
            "bring", i, lambda x: actions.check_bring(settings, x),
            lambda c: actions.bring(settings, c, view_for, tap), live=settings.sim))

    async def surprise(request):
        return await act(request, "surprise", lambda i: claimed("surprise", i, lambda x: x,
                                                                lambda x: actions.surprise(settings, x), live=False))

    async def surprise_bring(request):
        return await act(request, "surprise-bring", lambda i: claimed(
            "surprise-bring", i, lambda x: actions.check_surprise_bring(settings),
            lambda c: actions.surprise_bring(settings, c, view_for, tap), live=settings.sim))

    def simple(action, fn):
        async def route(request):
            return await act(request, action, lambda i: claimed(action, i, lambda x: x,
                                                                lambda x: fn(settings, x), live=False))
        return route

    @contextlib.asynccontextmanager
    async def lifespan(app):
        import asyncio

        channel.bind(asyncio.get_running_loop())
        if pictures is not None:
            pictures.start()
        yield

    routes = [
        Route("/", index),
        Route("/api/catalog", reader(actions.catalog_doc)),
        Route("/api/memory", reader(actions.memory_doc)),
        Route("/api/stm", reader(actions.stm_doc)),
        Route("/api/surprise", reader(actions.pending_doc)),
        Route("/api/status", status),
        Route("/api/items/{name}.png", item_picture),
        Route("/api/events", events),
        Route("/api/teach", teach, methods=["POST"]),
        Route("/api/bring", bring, methods=["POST"]),
        Route("/api/surprise", surprise, methods=["POST"]),
        Route("/api/surprise/bring", surprise_bring, methods=["POST"]),
        Route("/api/surprise/accept", simple("accept", actions.accept), methods=["POST"]),
        Route("/api/surprise/reject", simple("reject", actions.reject), methods=["POST"]),
        Route("/api/forget", simple("forget", actions.forget), methods=["POST"]),
        Mount("/static", StaticFiles(directory=STATIC), name="static"),
    ]
    app = Starlette(routes=routes, lifespan=lifespan)
    app.state.channel, app.state.desk, app.state.log = channel, desk, log
    return Guard(app, token, hosts)
