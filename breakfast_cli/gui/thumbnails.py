"""A small picture of each catalog object for the page's picker, rendered in PyBullet.

    pictures = Thumbnails(catalog); pictures.start()   # renders in a background thread
    png = pictures.get("milk")                         # bytes (waits until rendered)

Each object is built from its catalog entry exactly as the household builds it (its shape,
colour and printed label), alone on a white ground, seen from above at 40 degrees by a
camera fitted to its size.  A whole catalog takes about a second, once per server.
"""

from __future__ import annotations

import math
import threading

import numpy as np

SIZE = 96


class Thumbnails:
    def __init__(self, catalog):
        self.catalog = catalog
        self._pictures: dict[str, bytes] = {}
        self._ready = threading.Event()
        self.error: Exception | None = None

    def start(self) -> None:
        threading.Thread(target=self._render_all, name="breakfast-gui-thumbnails", daemon=True).start()

    def get(self, name: str, timeout: float = 30.0) -> bytes | None:
        self._ready.wait(timeout)
        return self._pictures.get(name)

    def _render_all(self) -> None:
        import pybullet as p

        client = p.connect(p.DIRECT)
        try:
            for name in self.catalog.names:
                self._pictures[name] = render_object(self.catalog.get(name), client)
        except Exception as exc:  # noqa: BLE001 - the picker shows names without pictures
            self.error = exc
        finally:
            p.disconnect(client)
            self._ready.set()


def render_object(obj, client: int) -> bytes:
    import cv2
    import pybullet as p

    from breakfast_cli.body.camera import CameraPose, Intrinsics
    from breakfast_cli.world.camera import projection_matrix, view_matrix
    from breakfast_cli.world.objects import create_object_body

    body = create_object_body(obj, client, (0.0, 0.0, obj.size[2] / 2), yaw=0.5)
    try:
        radius = 0.5 * math.sqrt(sum(s * s for s in obj.size))
        intr = Intrinsics(SIZE, SIZE, fx=SIZE * 1.2, fy=SIZE * 1.2)
        dist = radius / math.tan(math.atan(SIZE / 2 / intr.fy)) * 1.15
        el, az = math.radians(40), math.radians(-60)
        target = np.array([0.0, 0.0, obj.size[2] / 2])
        eye = target + dist * np.array([math.cos(el) * math.cos(az), math.cos(el) * math.sin(az), math.sin(el)])
        pose = CameraPose.from_eye_forward_up(eye, target - eye, (0.0, 0.0, 1.0))
        _, _, rgba, _, seg = p.getCameraImage(
            SIZE, SIZE, view_matrix(pose), projection_matrix(intr), lightDirection=[0.4, -0.5, 1.0],
            lightColor=[1, 1, 1], lightDistance=5.0, shadow=0, lightAmbientCoeff=0.6, lightDiffuseCoeff=0.5,
            lightSpecularCoeff=0.1, renderer=p.ER_TINY_RENDERER, physicsClientId=client)
        rgb = np.asarray(rgba, np.uint8).reshape(SIZE, SIZE, 4)[:, :, :3].copy()
        mask = np.asarray(seg, np.int64).reshape(SIZE, SIZE) == body
        rgb[~mask] = 255  # the object alone, on white
        ok, buf = cv2.imencode(".png", rgb[:, :, ::-1])
        return buf.tobytes()
    finally:
        p.removeBody(body, physicsClientId=client)
