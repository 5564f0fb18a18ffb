"""One picture as a page shows it: JPEG, base64 (the GUI's live view, on either side of the pipe)."""

from __future__ import annotations

import base64


def jpeg_b64(rgb, quality: int = 75) -> str:
    import cv2

    ok, buf = cv2.imencode(".jpg", rgb[:, :, ::-1], [cv2.IMWRITE_JPEG_QUALITY, quality])
    if not ok:
        raise RuntimeError("JPEG encoding failed")
    return base64.b64encode(buf.tobytes()).decode("ascii")
