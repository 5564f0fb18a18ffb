"""gui: the paper's graphical interface as a local web page (breakfast_cli/gui)."""

from __future__ import annotations

import ipaddress
from pathlib import Path
from typing import Optional

import typer

from breakfast_cli.base.errors import BreakfastError
from breakfast_cli.command_line.support import HOUSEHOLD_OPTION, ROBOT_OPTION, ROBOT_SEED_OPTION, command, get_state

TOKEN_CHARS = set("ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789-_.~")
MIN_TOKEN = 16
LABEL_CHARS = set("ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789-_.")
MAX_LABEL = 64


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


def check_label(value: str | None, name: str) -> str | None:
    """A participant or condition: letters, digits and - _ . (it names replay files), at most 64."""
    if value is None:
        return None
    if not value or len(value) > MAX_LABEL or not set(value) <= LABEL_CHARS or value[0] in "-.":
        raise BreakfastError(f"{name} must be 1 to {MAX_LABEL} letters, digits and - _ . "
                             f"(not starting with - or .; got '{value[:40]}')")
    return value


def lan_addresses() -> list[str]:
    """This machine's addresses another device on its network can reach (for --host 0.0.0.0).
    The routing table is asked which source address it would use (a UDP 'connect' sends no
    packet), then the host name's addresses; loopback ones are left out."""
    import socket

    found: list[str] = []
    probe = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    try:
        probe.connect(("192.0.2.1", 9))  # TEST-NET-1 (RFC 5737): nothing is sent, only a route looked up
        found.append(probe.getsockname()[0])
    except OSError:
        pass
    finally:
        probe.close()
    try:
        for info in socket.getaddrinfo(socket.gethostname(), None, socket.AF_INET):
            found.append(info[4][0])
    except OSError:
        pass
    out = []
    for a in found:
        if not ipaddress.ip_address(a).is_loopback and not ipaddress.ip_address(a).is_unspecified and a not in out:
            out.append(a)
    return out


def page_urls(bind: str, port: int, token: str | None) -> list[str]:
    """Where the page can be opened: bound to every address (0.0.0.0, ::), this machine's
    addresses on its network first (a tablet cannot open 0.0.0.0), then its own loopback."""
    query = f"?token={token}" if token else ""
    hosts = [bind]
    if ipaddress.ip_address(bind).is_unspecified:
        hosts = [*lan_addresses(), "127.0.0.1"]
    return [f"http://{f'[{h}]' if ':' in h else h}:{port}/{query}" for h in hosts]


def require_gui_extra() -> None:
    try:
        import starlette  # noqa: F401
        import uvicorn  # noqa: F401
    except ImportError:
        raise BreakfastError("breakfast gui needs the gui extra: pip install 'breakfast-cli[gui]'") from None


def register(app: typer.Typer, reproduce_app: typer.Typer) -> None:
    @command(app, "gui", outputs={"record": "record-dir"})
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
        participant: Optional[str] = typer.Option(None, "--participant", help="Who is at the page: every line of the "
                                                  "study log names them and this session (`breakfast study report`)."),
        condition: Optional[str] = typer.Option(None, "--condition", help="The study condition this session runs "
                                                "under (logged on every line; for counterbalancing)."),
        record: Optional[Path] = typer.Option(None, "--record", help="With --sim: a directory for one .mcap replay "
                                              "per Bring or Surprise (needs breakfast-cli[record]); the log line links it."),
        strings: Optional[Path] = typer.Option(None, "--strings", help="The page's words in another language: a JSON "
                                               "table of the keys of breakfast_cli/gui/static/strings.en.json (and its lang)."),
        robot: str = ROBOT_OPTION,
        household: Optional[str] = HOUSEHOLD_OPTION,
        robot_seed: int = ROBOT_SEED_OPTION,
    ) -> None:
        """The study's page: Teach, Bring and Surprise me in a browser, the robot's camera beside them."""
        import secrets
        import socket

        from breakfast_cli import __version__
        from breakfast_cli.gui.actions import Settings
        from breakfast_cli.gui.study_log import Session, session_id

        require_gui_extra()
        bind = check_host(host)
        check_port(port)
        token = check_token(token)
        participant = check_label(participant, "--participant")
        condition = check_label(condition, "--condition")
        if record is not None and not sim:
            raise BreakfastError("--record needs --sim (a replay is of the simulated robot's run)")
        from breakfast_cli.gui.strings import load_strings

        table = load_strings(strings)
        loopback = ipaddress.ip_address(bind).is_loopback
        generated = False
        if token is None and not loopback:
            token, generated = secrets.token_urlsafe(24), True
        state = get_state(ctx)
        settings = Settings(state.home_option, state.catalog_path, state.scene_path, household, sim, robot, robot_seed, seed)
        first = settings.state()  # every option and the store checked now, not at the first click
        first.memory()
        first.plan_house()  # the household's site (its scene file only when it has none)
        if sim:
            first.detector()
        if settings.home is None:
            settings.home = first.home
        session = Session(participant, session_id(participant), condition, seed, robot_seed, robot,
                          household, sim, __version__)
        family = socket.AF_INET6 if ":" in bind else socket.AF_INET
        sock = socket.socket(family, socket.SOCK_STREAM)
        sock.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
        try:
            sock.bind((bind, port))
        except OSError as exc:
            sock.close()
            raise BreakfastError(f"cannot listen on {bind}:{port}: {exc.strerror or exc}") from None
        sock.listen(64)
        if record is not None:
            try:
                record.mkdir(parents=True, exist_ok=True)
            except OSError as exc:
                sock.close()
                raise BreakfastError(f"--record {record}: {exc.strerror or exc}") from None
        run_server(settings, sock, bind, token, generated, loopback, json_out, session, record, table)


def run_server(settings, sock, bind: str, token: str | None, generated: bool, loopback: bool,
               json_out: bool = False, session=None, record: Path | None = None, strings=None) -> None:
    import uvicorn

    from breakfast_cli.gui.guard import allowed_hosts
    from breakfast_cli.gui.server import make_app
    from breakfast_cli.gui.thumbnails import Thumbnails

    port = sock.getsockname()[1]
    urls = page_urls(bind, port, token)
    url = urls[0]
    pictures = Thumbnails(settings.state(sim=False).catalog)
    app = make_app(settings, token, allowed_hosts(bind, port), pictures, session, record,
                   strings)  # a Host allow-list on every address
    who = "" if session is None or session.participant is None else f", participant {session.participant}"
    if json_out:
        import json

        doc = {"url": url, "host": bind, "port": port, "home": str(settings.home), "sim": settings.sim, "urls": urls}
        if session is not None:
            doc.update(participant=session.participant, session=session.session, condition=session.condition)
        typer.echo(json.dumps(doc))
    else:
        typer.echo(f"breakfast gui on {settings.home} ({'simulated robot' if settings.sim else 'no simulation'}"
                   f"{who}): {url}")
        for other in urls[1:]:
            typer.echo(f"  also: {other}")
    if generated:
        typer.echo("the token above was generated for this run; it is not shown again", err=True)
    import sys

    sys.stdout.flush()
    config = uvicorn.Config(app, log_level="warning", access_log=False, lifespan="on", timeout_graceful_shutdown=3)
    uvicorn.Server(config).run(sockets=[sock])
