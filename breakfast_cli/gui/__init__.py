"""`breakfast gui`: the paper's graphical interface, a local web page over the store.
May import sessions, synthetic, world, robot and everything below; never command_line.

    breakfast gui [--sim] [--host 127.0.0.1] [--port 8765] [--token T]

Parts, one job each:

    server.py      the Starlette app: routes, the page, server-sent events
    guard.py       who may ask: host check, token, same-origin for changes, body size limit
    actions.py     what each button does, through the same library calls as the CLI commands
    desk.py        one robot at a time: a job runs in a worker thread, a second is refused (409)
    live.py        the world-side observer that streams the robot's frames, step and progress
    study_log.py   gui_log.jsonl: every interaction, appended atomically
    thumbnails.py  a small picture of each catalog object, rendered once in PyBullet
    static/        the page, its script and its style sheet (nothing comes from the internet)

Starlette and uvicorn are the `gui` extra; without them `breakfast gui` says so in one line.
"""
