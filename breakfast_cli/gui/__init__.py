"""`breakfast gui`: the paper's graphical interface, a local web page over the store.
May import sessions, synthetic, world, robot and everything below; never command_line.

    breakfast gui [--sim] [--host 127.0.0.1] [--port 8765] [--token T] [--participant ID] [--condition C]
                  [--record DIR] [--strings FILE]
    breakfast study report LOG... --out DIR

Parts, one job each:

    server.py      the Starlette app: routes, the page, server-sent events
    board.py       the one state every open page shows (last outcome, last run, job, memory, STM)
    guard.py       who may ask: host check, token, same-origin for changes, body size limit
    actions.py     what each button does, through the same library calls as the CLI commands
    desk.py        one robot at a time: a job runs in a worker thread, a second is refused (409)
    live.py        the world-side observer that streams the robot's frames, step and progress
    study_log.py   gui_log.jsonl: every interaction in request order, with the session's fields
    study_report.py  study report: the logs of a study as CSV, summaries, plots and report.md
    strings.py     the page's words, one table (static/strings.en.json), a translation over it
    thumbnails.py  a small picture of each catalog object, rendered once in PyBullet
    static/        the page, its script and its style sheet (nothing comes from the internet)

Starlette, uvicorn and matplotlib are the `gui` extra; without them `breakfast gui` says so in one line.
"""
