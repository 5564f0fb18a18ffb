"""The arm's collision check, one query per body, decides exactly as one query per link did."""

from __future__ import annotations

import math
from types import SimpleNamespace

import numpy as np
import pytest

import pybullet  # noqa: E402,F401 - a dependency: imported, never skipped

from breakfast_cli.house.catalog import load_catalog  # noqa: E402
from breakfast_cli.robot.grasping import (
    ARM_LINK_NAMES,
    COLLISION_MARGIN,
    HELD_MARGIN,
    SELF_PAIRS_BODY,
    PlanningScene,
    _near,
    arm_collision_fn,
    held_proxy,
)
from breakfast_cli.body.spec import ARM_JOINTS, WORK_TORSO  # noqa: E402
from breakfast_cli.house.scene import load_scene  # noqa: E402
from breakfast_cli.robot.grasp_plan import plan_grasp
from breakfast_cli.robot.model import KinematicModel  # noqa: E402
from breakfast_cli.robot.navigation import Navigator  # noqa: E402


def per_link_collision_fn(robot, ps, held=None, ignore=(), margin=COLLISION_MARGIN, held_margin=HELD_MARGIN):
    """The check as it was: one getClosestPoints call per (arm link, body) pair (the reference)."""
    import pybullet as p

    c, body = robot.client, robot.body
    arm_links = [robot.links[n] for n in ARM_LINK_NAMES]
    far_links = arm_links[3:]
    body_links = [robot.links[n] for n in SELF_PAIRS_BODY]
    bx, by, _ = robot.base_pose()
    static = [b for b in ps.static if _near(c, b, bx, by)]
    proxies = [pr for pr in ps.proxies.values() if pr.label not in ignore
               and math.hypot(pr.pos[0] - bx, pr.pos[1] - by) < 1.6]

    def collides(q) -> bool:
        robot.set_arm_conf(q)
        for b in static:
            for ln in arm_links:
                if p.getClosestPoints(body, b, margin, linkIndexA=ln, physicsClientId=c):
                    return True
        for pr in proxies:
            for ln in arm_links:
                if p.getClosestPoints(body, -1, margin, linkIndexA=ln, collisionShapeB=pr.shape,
                                      collisionShapePositionB=pr.pos, collisionShapeOrientationB=pr.quat,
                                      physicsClientId=c):
                    return True
        for ln in far_links:
            for bl in body_links:
                if p.getClosestPoints(body, body, 0.0, linkIndexA=ln, linkIndexB=bl, physicsClientId=c):
                    return True
        if held is not None:
            shape, hp, hq = held
            tp, tq = robot.tcp_pose()
            wp, wq = p.multiplyTransforms(tp, tq, hp, hq)
            if wp[2] < 0.05:
                return True
            for b in static:
                if p.getClosestPoints(b, -1, held_margin, collisionShapeB=shape, collisionShapePositionB=wp,
                                      collisionShapeOrientationB=wq, physicsClientId=c):
                    return True
            for ln in body_links:
                if p.getClosestPoints(body, -1, margin, linkIndexA=ln, collisionShapeB=shape,
                                      collisionShapePositionB=wp, collisionShapeOrientationB=wq,
                                      physicsClientId=c):
                    return True
            for pr in proxies:
                if p.getClosestPoints(-1, -1, held_margin, collisionShapeA=pr.shape, collisionShapePositionA=pr.pos,
                                      collisionShapeOrientationA=pr.quat, collisionShapeB=shape,
                                      collisionShapePositionB=wp, collisionShapeOrientationB=wq,
                                      physicsClientId=c):
                    return True
        return False

    return collides


def docked_model(scene, catalog, table_name: str):
    """The robot's own model docked at a table, with every object the scene puts there as a
    perceived proxy; a stand-in Robot exposing what arm_collision_fn uses."""
    model = KinematicModel(scene)
    table = scene.tables[table_name]
    work, _ = Navigator(scene).work_pose(table, table.center)
    model.sync(work, {"torso_lift": WORK_TORSO})
    ps = PlanningScene(model.client, model.static)
    for name, place in scene.objects.items():
        if place.table == table_name:
            obj = catalog.get(name)
            x, y = table.to_world(place.at)
            ps.add(name, obj, (x, y, table.size[2] + obj.size[2] / 2))
    robot = SimpleNamespace(client=model.client, body=model.body, links=model.links, base_pose=lambda: work,
                            set_arm_conf=model.set_arm_conf, tcp_pose=model.tcp_pose)
    return model, robot, ps, work


@pytest.mark.slow
@pytest.mark.parametrize("table_name", ["kitchen-1", "dining"])
def test_batched_checks_decide_as_per_link_checks(table_name):
    catalog = load_catalog()
    scene = load_scene(catalog=catalog)
    model, robot, ps, work = docked_model(scene, catalog, table_name)
    try:
        mug = catalog.get("mug")
        g = plan_grasp(mug, (work[0] + 0.6, work[1], 0.8), None, 0.75, work[2])
        held = held_proxy(ps, mug, g)
        lows = np.array([model.limits[n][0] for n in ARM_JOINTS])
        highs = np.array([model.limits[n][1] for n in ARM_JOINTS])
        rng = np.random.default_rng(7)
        outcomes, borders = [], 0
        for h in (None, held):
            new = arm_collision_fn(robot, ps, held=h, ignore=("milk",))
            old = per_link_collision_fn(robot, ps, held=h, ignore=("milk",))

            def same(q):
                a = new(q)
                assert a == old(q), (table_name, h is not None, q)
                return a

            free = hit = None
            for _ in range(600):
                q = rng.uniform(lows, highs)
                a = same(tuple(q))
                outcomes.append(a)
                if a:
                    hit = q
                else:
                    free = q
                if free is not None and hit is not None:
                    # and close to the boundary between a free and a colliding pose, where a
                    # margin or a missed link pair would show
                    lo, hi = free, hit
                    for _ in range(8):
                        mid = (lo + hi) / 2
                        lo, hi = (lo, mid) if same(tuple(mid)) else (mid, hi)
                    borders += 1
                    free = hit = None
        # both answers are well represented, so agreement is not a matter of all-True
        assert 0.15 < np.mean(outcomes) < 0.95 and borders > 60
    finally:
        model.close()
