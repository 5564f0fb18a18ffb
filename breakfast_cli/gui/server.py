"""The page's server: Starlette routes over gui/actions.py, one robot job at a time, SSE.

    app = make_app(settings, token=None, hosts=guard.allowed_hosts("127.0.0.1", 8765))
    uvicorn.Server(uvicorn.Config(app, ...)).run(sockets=[sock])     (command_line/commands/gui_cmds.py)

Routes (JSON in and out; the page is static/index.html):

    GET  /                      the page
    GET  /api/catalog | memory | stm | surprise   what the page lists
    GET  /api/items/NAME.png    a catalog object's picture
    GET  /api/state             what every page shows: last outcome, last run, job, memory, STM, surprise
    GET  /api/events            server-sent events: state, job, frame, detections, room, step, progress, table
    POST /api/teach             {"name", "items"}
    POST /api/bring             {"name"}             (empty or missing: the least eaten)
    POST /api/surprise          {}                   propose one
    POST /api/surprise/bring    {}                   the robot sets the pending one up
    POST /api/surprise/accept   {"name"}             (optional)
    POST /api/surprise/reject   {}
    POST /api/forget            {"name", "confirm": true}

An action's error is its one-line message with status 400 (409 while the robot is busy),
shown in the page; an unexpected fault is one line too (500) and its traceback goes to the
server's stderr only.  Every action, refused or not, is a line of the study log (in the order
the requests came), and its outcome is pushed to every open page as a ``state`` event
(gui/board.py), so a second tab, or one opened later, shows what the participant's tab shows.
"""

from __future__ import annotations

import contextlib
import html
import sys
import threading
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
from breakfast_cli.gui.board import Board
from breakfast_cli.gui.desk import Busy, Desk
from breakfast_cli.gui.guard import MAX_BODY, Guard, parse_body
from breakfast_cli.gui.live import Channel, LiveView, show_view, tap_detections
from breakfast_cli.gui.strings import fill_page, load_strings
from breakfast_cli.gui.study_log import Session, StudyLog, now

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
        out = {k: doc[k] for k in ("breakfast", "items", "reason", "day", "correct", "record") if k in doc}
        if "objects" in doc:
            out["objects"] = [{k: o.get(k) for k in ("item", "delivered", "pe", "me", "ge", "user_fetch", "note")}
                              for o in doc["objects"]]
        return out
    else:
        keep = ("name", "items", "added", "rejected", "day")
    return {k: doc[k] for k in keep if k in doc}


def make_app(settings: actions.Settings, token: str | None, hosts,
             pictures=None, session: Session | None = None, record: Path | None = None,
             strings: dict | None = None) -> Guard:
    """``session``: who the study log says is at the page; ``record``: a directory for one MCAP
    replay per robot run (gui --record); ``strings``: the page's words (gui/strings.py)."""
    channel = Channel()
    desk = Desk(channel)
    board = Board()
    log = StudyLog(settings.home if settings.home is not None else settings.state(sim=False).home, session)
    page = fill_page((STATIC / "index.html").read_text(encoding="utf-8"), strings or load_strings())
    pages = {"count": 0}
    pages_lock = threading.Lock()

    def view_for(items):
        return LiveView(channel, items)

    def tap(detect):
        return tap_detections(detect, channel)

    def snapshot() -> dict:
        job = desk.current
        return board.snapshot(None if job is None else job.to_json(), actions.memory_doc(settings),
                              actions.stm_doc(settings), actions.pending_doc(settings), desk.claimed)

    async def push() -> None:
        """Every open page gets the state as it is now."""
        try:
            channel.publish("state", await anyio.to_thread.run_sync(snapshot))
        except BreakfastError as exc:  # the store unreadable: the pages keep what they have
            print(f"breakfast gui: {exc}", file=sys.stderr)

    def replay_for(seq: int, action: str) -> Path | None:
        if record is None or not settings.sim:
            return None
        who = log.session.participant or "anonymous"
        return record / f"{who}_{log.session.session}_{seq:03d}-{action}.mcap"

    async def act(request: Request, action: str, work, robot: bool = False) -> JSONResponse:
        """Run one action: read and check its inputs, claim the robot, log what happened, tell every page."""
        started = now()
        seq = log.ticket(action)
        inputs: dict = {}
        try:
            inputs = await read_inputs(request)
            doc = await work(inputs, seq)
            status, outcome = 200, {"ok": True, "status": 200, **summary(action, doc)}
        except Busy as exc:
            status, doc = 409, {"error": str(exc), "busy": True}
        except BreakfastError as exc:
            status, doc = 400, {"error": str(exc)}
        except Exception as exc:  # noqa: BLE001 - one line to the page, the traceback to the operator
            traceback.print_exc(file=sys.stderr)
            status, doc = 500, {"error": f"internal error: {type(exc).__name__}: {str(exc).splitlines()[0] if str(exc) else ''}"}
        except BaseException:  # cancelled (the server stopping): the log still gets the line, in its place
            log.finish(seq, action, {}, {"ok": False, "status": 503, "error": "cancelled"}, started)
            raise
        if status != 200:
            outcome = {"ok": False, "status": status, "error": doc["error"]}
        logged = {k: v for k, v in inputs.items() if k in ("name", "items", "confirm")}
        page_no = page_of(request)
        await anyio.to_thread.run_sync(lambda: log.finish(seq, action, logged, outcome, started, page_no))
        board.told(seq, action, logged, status, doc)
        if status != 409:  # a refused request changed nothing
            await push()
        return JSONResponse(doc, status, headers={"x-breakfast-seq": str(seq)})

    def page_of(request: Request) -> int | None:
        value = request.headers.get("x-breakfast-page", "")  # the page's own number, from its HTML
        return int(value) if value.isdigit() and len(value) < 10 and int(value) <= pages["count"] else None

    async def claimed(action: str, inputs: dict, check, run, robot: bool):
        """check(inputs) in a thread, then run(checked, job) as the robot's one job (every page told)."""
        job = desk.claim(action, {k: inputs.get(k) for k in ("name", "items") if k in inputs})
        try:
            checked = await anyio.to_thread.run_sync(check, inputs)
        except BaseException:
            desk.release(job)
            raise
        return await desk.run(job, lambda: run(checked, job), robot=robot)

    def announcer(job):
        return lambda name, items, reason: desk.announce(job, name, items, reason)

    # -- the page ----------------------------------------------------------------------------------
    async def index(request: Request) -> Response:
        def count_and_log():
            with pages_lock:
                pages["count"] += 1
                n = pages["count"]
            log.event("page-load", {"page": n}, page=n)
            return n

        n = await anyio.to_thread.run_sync(count_and_log)
        text = page.replace("{{TOKEN}}", html.escape(token or "", quote=True)).replace("{{PAGE}}", str(n))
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
        return JSONResponse({"busy": job is not None, "job": None if job is None else job.to_json()})

    async def state(request):
        try:
            return JSONResponse(await anyio.to_thread.run_sync(snapshot))
        except BreakfastError as exc:
            return JSONResponse({"error": str(exc)}, 400)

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
        def run(checked, job):
            views = [0]

            def show(rgb, dets):
                views[0] += 1
                show_view(channel, rgb, dets, views[0])

            return actions.teach(checked, show if settings.sim else None)

        return await act(request, "teach", lambda i, seq: claimed(
            "teach", i, lambda x: actions.check_teach(settings, x), run, robot=settings.sim))

    async def bring(request):
        return await act(request, "bring", lambda i, seq: claimed(
            "bring", i, lambda x: actions.check_bring(settings, x),
            lambda c, job: actions.bring(settings, c, view_for, tap, announcer(job), replay_for(seq, "bring")),
            robot=settings.sim))

    async def surprise(request):
        return await act(request, "surprise", lambda i, seq: claimed(
            "surprise", i, lambda x: x, lambda x, job: actions.surprise(settings, x), robot=False))

    async def surprise_bring(request):
        return await act(request, "surprise-bring", lambda i, seq: claimed(
            "surprise-bring", i, lambda x: actions.check_surprise_bring(settings),
            lambda c, job: actions.surprise_bring(settings, c, view_for, tap, announcer(job),
                                                  replay_for(seq, "surprise-bring")), robot=settings.sim))

    def simple(action, fn):
        async def route(request):
            return await act(request, action, lambda i, seq: claimed(
                action, i, lambda x: x, lambda x, job: fn(settings, x), robot=False))
        return route

    @contextlib.asynccontextmanager
    async def lifespan(app):
        import asyncio

        channel.bind(asyncio.get_running_loop())
        if pictures is not None:
            pictures.start()
        await anyio.to_thread.run_sync(lambda: log.start({"record": None if record is None else str(record)}))
        await push()
        try:
            yield
        finally:
            await anyio.to_thread.run_sync(log.close)

    routes = [
        Route("/", index),
        Route("/api/catalog", reader(actions.catalog_doc)),
        Route("/api/memory", reader(actions.memory_doc)),
        Route("/api/stm", reader(actions.stm_doc)),
        Route("/api/surprise", reader(actions.pending_doc)),
        Route("/api/status", status),
        Route("/api/state", state),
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
    app.state.channel, app.state.desk, app.state.log, app.state.board = channel, desk, log, board
    return Guard(app, token, hosts)
