"""gui: the paper's graphical interface as a local web page (breakfast_cli/gui)."""

from __future__ import annotations

import ipaddress
from typing import Optional

import typer

from breakfast_cli.base.errors import BreakfastError
from breakfast_cli.command_line.support import HOUSEHOLD_OPTION, ROBOT_OPTION, ROBOT_SEED_OPTION, command, get_state

TOKEN_CHARS = set("ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789-_.~")
MIN_TOKEN = 16


def check_host(host: str) -> str:
    if host == "localhost":
        return "127.0.0.1"
    try:
        return str(ipaddress.ip_address(host))
    except ValueError:
        raise BreakfastError(f"--host must be an IP address such as 127.0.0.1 (got '{host[:40]}')") from None


def check_port(port: int) -> int:
    if not 0 <= port <= 65535:
        raise BreakfastError(f"--port must be from 0 (any free port) to 65535 (got {port})")
    return port


def check_token(token: str | None) -> str | None:
    if token is None:
        return None
    if len(token) < MIN_TOKEN or len(token) > 256 or not set(token) <= TOKEN_CHARS:
        raise BreakfastError(f"--token must be {MIN_TOKEN} to 256 characters of letters, digits and - _ . ~")
    return token


def require_gui_extra() -> None:
    try:
        import starlette  # noqa: F401
        import uvicorn  # noqa: F401
    except ImportError:
        raise BreakfastError("breakfast gui needs the gui extra: pip install 'breakfast-cli[gui]'") from None


def register(app: typer.Typer, reproduce_app: typer.Typer) -> None:
    @command(app, "gui")
    def gui(
        ctx: typer.Context,
        sim: bool = typer.Option(False, "--sim/--no-sim", help="Teach and Bring with the simulated robot (its camera "
                                 "live in the page); --no-sim: teach the chosen items, show the task plan."),
        host: str = typer.Option("127.0.0.1", "--host", help="Address to listen on; any but loopback needs a token."),
        port: int = typer.Option(8765, "--port", help="Port to listen on (0: any free port; the URL says which)."),
        token: Optional[str] = typer.Option(None, "--token", help="Every request must carry this token (default: "
                                            "none on 127.0.0.1, one generated and printed for any other address)."),
        seed: Optional[int] = typer.Option(None, "--seed", help="Seed of ties, surprises and the simulated household "
                                           "(default: fresh surprises and ties, household seed 0), as serve/surprise."),
        json_out: bool = typer.Option(False, "--json", help="Print where it listens as one JSON line "
                                      "({\"url\", \"host\", \"port\", \"home\", \"sim\"}) for a script."),
        robot: str = ROBOT_OPTION,
        household: Optional[str] = HOUSEHOLD_OPTION,
        robot_seed: int = ROBOT_SEED_OPTION,
    ) -> None:
        """The study's page: Teach, Bring and Surprise me in a browser, the robot's camera beside them."""
        import secrets
        import socket

        from breakfast_cli.gui.actions import Settings

        require_gui_extra()
        bind = check_host(host)
        check_port(port)
        token = check_token(token)
        loopback = ipaddress.ip_address(bind).is_loopback
        generated = False
        if token is None and not loopback:
            token, generated = secrets.token_urlsafe(24), True
        state = get_state(ctx)
        settings = Settings(state.home_option, state.catalog_path, state.scene_path, household, sim, robot, robot_seed, seed)
        first = settings.state()  # every option and the store checked now, not at the first click
        first.memory()
        first.scene
        if sim:
            first.detector()
        if settings.home is None:
            settings.home = first.home
        family = socket.AF_INET6 if ":" in bind else socket.AF_INET
        sock = socket.socket(family, socket.SOCK_STREAM)
        sock.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
        try:
            sock.bind((bind, port))
        except OSError as exc:
            sock.close()
            raise BreakfastError(f"cannot listen on {bind}:{port}: {exc.strerror or exc}") from None
        sock.listen(64)
        run_server(settings, sock, bind, token, generated, loopback, json_out)


def run_server(settings, sock, bind: str, token: str | None, generated: bool, loopback: bool,
               json_out: bool = False) -> None:
    import uvicorn

    from breakfast_cli.gui.guard import allowed_hosts
    from breakfast_cli.gui.server import make_app
    from breakfast_cli.gui.thumbnails import Thumbnails

    port = sock.getsockname()[1]
    shown = f"[{bind}]" if ":" in bind else bind
    url = f"http://{shown}:{port}/" + (f"?token={token}" if token else "")
    pictures = Thumbnails(settings.state(sim=False).catalog)
    app = make_app(settings, token, allowed_hosts(bind, port), pictures)  # a Host allow-list on every address
    if json_out:
        import json

        typer.echo(json.dumps({"url": url, "host": bind, "port": port, "home": str(settings.home), "sim": settings.sim}))
    else:
        typer.echo(f"breakfast gui on {settings.home} ({'simulated robot' if settings.sim else 'no simulation'}): {url}")
    if generated:
        typer.echo("the token above was generated for this run; it is not shown again", err=True)
    import sys

    sys.stdout.flush()
    config = uvicorn.Config(app, log_level="warning", access_log=False, lifespan="on", timeout_graceful_shutdown=3)
    uvicorn.Server(config).run(sockets=[sock])
