"""The calibration card's print: a checkerboard texture, generated and put on the robot's card.

    print_card(client_id, body_id, link_index)   # once per RobotBody (world side)

The card (calibration_plate_link in sim_scenes/robot/fetch_like.urdf) is a visual-only quad
on the back of the gripper whose UVs cover the texture (u along the card's x, v along its
y).  The pattern comes from the robot's design (breakfast_cli.robot.spec BOARD_*): the same
numbers the robot's calibration uses for the corners' positions, as a real robot's
calibration is told the target it holds.  Squares are drawn by their geometric extent, so
a corner lies exactly where board_corners() says, up to a texel (0.3 mm).
"""

from __future__ import annotations

import numpy as np

from breakfast_cli.robot.spec import BOARD_CARD, BOARD_SQUARE, BOARD_SQUARES

TEXELS_PER_M = 3200  # 0.31 mm texels: far finer than a camera pixel on the card (~1 mm at 0.5 m)
INK, PAPER = 25, 235  # printed black and white (not the renderer's pure extremes)


def card_texture() -> np.ndarray:
    """The card's print as an H x W x 3 uint8 image (row 0 at the card's +y edge, column 0 at -x)."""
    w = int(round(BOARD_CARD[0] * TEXELS_PER_M))
    h = int(round(BOARD_CARD[1] * TEXELS_PER_M))
    x = -BOARD_CARD[0] / 2 + BOARD_CARD[0] * (np.arange(w) + 0.5) / w
    y = BOARD_CARD[1] / 2 - BOARD_CARD[1] * (np.arange(h) + 0.5) / h
    a = np.floor((x + BOARD_SQUARES[0] * BOARD_SQUARE / 2) / BOARD_SQUARE)
    b = np.floor((y + BOARD_SQUARES[1] * BOARD_SQUARE / 2) / BOARD_SQUARE)
    inside = ((a >= 0) & (a < BOARD_SQUARES[0]))[None, :] & ((b >= 0) & (b < BOARD_SQUARES[1]))[:, None]
    dark = inside & (((a[None, :] + b[:, None]) % 2) == 0)
    img = np.where(dark, INK, PAPER).astype(np.uint8)
    return np.dstack([img, img, img])


def print_card(client_id: int, body_id: int, link_index: int) -> None:
    """Load the checker texture into this client and put it on the card's printed face."""
    import hashlib

    import pybullet as p

    from breakfast_cli.world.textures import cached_png

    image = card_texture()
    digest = hashlib.sha256(image.tobytes() + str(image.shape).encode()).hexdigest()[:12]
    path = cached_png(f"calibration-card-{digest}.png", lambda: image, "the calibration card's texture")
    tex = p.loadTexture(str(path), physicsClientId=client_id)
    # shape 0 is the printed quad; the card's edge (shape 1) keeps its plain colour
    p.changeVisualShape(body_id, link_index, shapeIndex=0, textureUniqueId=tex, rgbaColor=[1, 1, 1, 1],
                        physicsClientId=client_id)
