"""Base navigation: an occupancy grid of the scene's floor map, A*, and driving by the base motors.

The map is what the robot's SLAM would give it: the room's walls and every table's
footprint (from the scene file), nothing about objects.  Obstacles are inflated by the
base radius plus a margin, so any free cell is a collision-free base position.  A planned
path is followed by the base motors with bounded speed and acceleration (turn, drive,
turn), stepping the physics the whole way; a held object rides along by friction only.
A goal that cannot be reached is a reported failure, never a teleport.

    grid = OccupancyGrid.from_scene(scene, resolution=0.05, inflate=BASE_RADIUS + MARGIN)
    path = grid.plan((x0, y0), (x1, y1)) -> list[(x, y)] | None        # A*, 8-connected
    nav = Navigator(scene)
    result = nav.go_to(robot, (x, y, yaw)) -> NavResult(ok, reason, distance, sim_seconds)
    result = nav.dock(robot, target_xy) # straight in to (or out from) a table edge, no turning,
                                        # checked against the map with the bare base radius
    work, stage = nav.work_pose(table, target_xy, reach=0.62)
                                        # work: facing the table with target_xy `reach` ahead (or
                                        # as near as the edge allows); stage: the same line at the
                                        # table's approach distance, where go_to can take the robot
"""

from __future__ import annotations

import heapq
import math
from dataclasses import dataclass

import numpy as np

from breakfast_cli.body.spec import BASE_RADIUS
from breakfast_cli.house.geometry import room_cells
from breakfast_cli.house.scene import Scene, Table

MARGIN = 0.08  # planning clearance beyond the base radius
DOCK_CLEARANCE = 0.025  # closest the base's edge comes to a table edge when docked
MAX_SPEED = 1.0  # m/s (Fetch: 1.0)
MAX_ACCEL = 0.8  # m/s^2
MAX_TURN = 1.5  # rad/s
TURN_ACCEL = 3.0  # rad/s^2
DOCK_SPEED = 0.4  # m/s, straight in and out at a table
CONTROL_STEPS = 2  # physics steps per control tick (1/60 s at 120 Hz)
NAV_TIMEOUT = 60.0  # simulated seconds for one go_to
TURN_TOL = 0.004  # rad: a turn ends this close to its heading (as the robot believes it)
DRIVE_TOL = 0.003  # m: a straight drive ends this close to its goal along the heading
STEER_GAIN = 2.0  # rad/s of turn per rad of bearing error while driving
# Something the map lacks (robot/costmap.py): stop this far short of it; wait this long and look
# again when no way is left, so many times, then give up; plan again at most this often per goal.
STOP_GAP = 0.15  # m
BLOCKED_WAIT, BLOCKED_WAITS, MAX_REPLANS = 3.0, 3, 12


def _wrap(a: float) -> float:
    return (a + math.pi) % (2 * math.pi) - math.pi


def table_corners(t: Table, pad: float = 0.0):
    c, s = math.cos(t.yaw), math.sin(t.yaw)
    hx, hy = t.size[0] / 2 + pad, t.size[1] / 2 + pad
    return [(t.center[0] + c * x - s * y, t.center[1] + s * x + c * y) for x, y in
            ((hx, hy), (-hx, hy), (-hx, -hy), (hx, -hy))]


def _dist_to_table(t: Table, x, y) -> np.ndarray:
    """Distance from points to a table's footprint rectangle (0 inside)."""
    c, s = math.cos(-t.yaw), math.sin(-t.yaw)
    dx, dy = x - t.center[0], y - t.center[1]
    lx, ly = c * dx - s * dy, s * dx + c * dy
    ex = np.maximum(np.abs(lx) - t.size[0] / 2, 0.0)
    ey = np.maximum(np.abs(ly) - t.size[1] / 2, 0.0)
    return np.hypot(ex, ey)


class OccupancyGrid:
    def __init__(self, clearance: np.ndarray, origin, resolution: float, inflate: float):
        self.clearance = clearance  # distance (m) from each cell centre to the nearest obstacle
        self.origin = origin
        self.res = resolution
        self.inflate = inflate
        self.free = clearance > inflate

    @classmethod
    def from_scene(cls, scene: Scene, resolution: float = 0.05, inflate: float = BASE_RADIUS + MARGIN):
        gx, gy, clearance, origin = room_cells(scene.room, resolution)
        for t in scene.tables.values():
            clearance = np.minimum(clearance, _dist_to_table(t, gx, gy))
        return cls(clearance, origin, resolution, inflate)

    @classmethod
    def clearance_at(cls, scene: Scene, x: float, y: float) -> float:
        rx, ry = scene.room
        d = min(x + rx / 2, rx / 2 - x, y + ry / 2, ry / 2 - y)
        for t in scene.tables.values():
            d = min(d, float(_dist_to_table(t, np.array(x), np.array(y))))
        return d

    def cell(self, x, y):
        return (int(math.floor((x - self.origin[0]) / self.res)), int(math.floor((y - self.origin[1]) / self.res)))

    def centre(self, i, j):
        return (self.origin[0] + (i + 0.5) * self.res, self.origin[1] + (j + 0.5) * self.res)

    def inside(self, i, j) -> bool:
        return 0 <= i < self.free.shape[0] and 0 <= j < self.free.shape[1]

    def is_free(self, x, y) -> bool:
        i, j = self.cell(x, y)
        return self.inside(i, j) and bool(self.free[i, j])

    def line_free(self, a, b) -> bool:
        n = max(1, int(math.ceil(math.dist(a, b) / (self.res / 2))))
        return all(self.is_free(a[0] + (b[0] - a[0]) * k / n, a[1] + (b[1] - a[1]) * k / n) for k in range(n + 1))

    def plan(self, start, goal, max_expansions: int = 200000):
        """A* from start to goal (world xy); the smoothed waypoint list, or None."""
        s, g = self.cell(*start), self.cell(*goal)
        if not (self.inside(*s) and self.inside(*g)) or not self.free[g]:
            return None
        if not self.free[s]:
            s = self._nearest_free(s)
            if s is None:
                return None
        moves = [(1, 0, 1.0), (-1, 0, 1.0), (0, 1, 1.0), (0, -1, 1.0),
                 (1, 1, math.sqrt(2)), (1, -1, math.sqrt(2)), (-1, 1, math.sqrt(2)), (-1, -1, math.sqrt(2))]
        h = lambda c: math.hypot(c[0] - g[0], c[1] - g[1])  # noqa: E731
        openq = [(h(s), 0.0, s)]
        came = {s: None}
        cost = {s: 0.0}
        expansions = 0
        while openq and expansions < max_expansions:
            _, gc, cur = heapq.heappop(openq)
            if cur == g:
                break
            if gc > cost.get(cur, math.inf):
                continue
            expansions += 1
            for di, dj, w in moves:
                nb = (cur[0] + di, cur[1] + dj)
                if not self.inside(*nb) or not self.free[nb]:
                    continue
                # prefer cells with room to spare: a mild cost for hugging obstacles
                extra = 0.3 * max(0.0, 0.5 - float(self.clearance[nb])) / 0.5
                nc = gc + w * (1.0 + extra)
                if nc < cost.get(nb, math.inf):
                    cost[nb] = nc
                    came[nb] = cur
                    heapq.heappush(openq, (nc + h(nb), nc, nb))
        if g not in came:
            return None
        cells = []
        c = g
        while c is not None:
            cells.append(c)
            c = came[c]
        pts = [self.centre(*c) for c in reversed(cells)]
        pts[0] = tuple(start) if self.is_free(*start) else pts[0]
        pts[-1] = tuple(goal)
        return self._smooth(pts)

    def _nearest_free(self, c, radius: int = 6):
        best = None
        for di in range(-radius, radius + 1):
            for dj in range(-radius, radius + 1):
                nb = (c[0] + di, c[1] + dj)
                if self.inside(*nb) and self.free[nb]:
                    d = di * di + dj * dj
                    if best is None or d < best[0]:
                        best = (d, nb)
        return None if best is None else best[1]

    def _smooth(self, pts):
        out = [pts[0]]
        i = 0
        while i < len(pts) - 1:
            j = len(pts) - 1
            while j > i + 1 and not self.line_free(pts[i], pts[j]):
                j -= 1
            out.append(pts[j])
            i = j
        return out


@dataclass
class NavResult:
    ok: bool
    reason: str = ""
    distance: float = 0.0
    sim_seconds: float = 0.0
    path: list | None = None


class Navigator:
    def __init__(self, scene: Scene, resolution: float = 0.05):
        self.scene = scene
        self.grid = OccupancyGrid.from_scene(scene, resolution)

    # -- poses ------------------------------------------------------------------------
    def work_pose(self, table: Table, target_xy, reach: float = 0.62, approach=None):
        """Base pose facing `table` (its approach yaw, or that of `approach`: a stage pose on
        another of its sides, robot/views.side_approaches) with target_xy `reach` ahead, or
        nearer the table when the edge stops the base first."""
        approach = table.approach if approach is None else approach
        yaw = approach[2]
        fx, fy = math.cos(yaw), math.sin(yaw)
        tx, ty = target_xy
        # slide along the approach line sideways to face the target, then forward
        ax, ay = approach[0], approach[1]
        lat = (tx - ax) * -fy + (ty - ay) * fx
        along = (tx - ax) * fx + (ty - ay) * fy
        # how far forward the base may go: until its edge is DOCK_CLEARANCE from the table
        x0, y0 = ax - fy * lat, ay + fx * lat
        best = 0.0
        d = 0.0
        while d < along:
            cx, cy = x0 + fx * d, y0 + fy * d
            if OccupancyGrid.clearance_at(self.scene, cx, cy) < BASE_RADIUS + DOCK_CLEARANCE:
                break
            best = d
            d += 0.005
        forward = min(best, max(0.0, along - reach))
        return (x0 + fx * forward, y0 + fy * forward, yaw), (x0, y0, yaw)

    # -- driving ----------------------------------------------------------------------
    def go_to(self, robot, goal, timeout: float = NAV_TIMEOUT) -> NavResult:
        """Plan on the map and drive there; (x, y, yaw) goal.  What the laser shows on the way
        that the map lacks (robot/costmap.py) is driven round: the robot slows for it, stops
        short of it, plans again around it; when no way is left it waits and looks again, and
        after BLOCKED_WAITS looks it gives up with a note of its own."""
        t0 = robot.sim_time
        deadline = t0 + timeout
        layer = self._layer(robot)
        dist, waits, replans = 0.0, 0, 0
        while True:
            x, y, _ = robot.base_pose()
            if math.hypot(goal[0] - x, goal[1] - y) < 0.02:
                ok = self._turn_to(robot, goal[2], deadline)
                return NavResult(ok, "" if ok else "timed out turning", dist, robot.sim_time - t0, [(x, y)])
            grid = self.grid if layer is None else layer.grid(self.grid)
            path = grid.plan((x, y), (goal[0], goal[1]))
            if path is None and layer is not None and layer.cells:
                if waits >= BLOCKED_WAITS or robot.sim_time + BLOCKED_WAIT > deadline:
                    return NavResult(False, f"something not on my map blocks the way to ({goal[0]:.2f}, "
                                     f"{goal[1]:.2f}): I waited {waits * BLOCKED_WAIT:.0f} s and found no way "
                                     "round it", dist, robot.sim_time - t0, None)
                waits += 1  # stand, wait, and look again (a person's feet move on)
                self._stop(robot)
                robot.step(BLOCKED_WAIT)
                layer.clear()
                self._look(robot, layer, now=True)
                continue
            if path is None:
                return NavResult(False, f"no collision-free base path to ({goal[0]:.2f}, {goal[1]:.2f})",
                                 dist, robot.sim_time - t0, None)
            blocked = False
            for a, b in zip(path, path[1:]):
                if math.dist(a, b) < 1e-3:
                    continue
                heading = math.atan2(b[1] - a[1], b[0] - a[0])
                if not self._turn_to(robot, heading, deadline):
                    return NavResult(False, "timed out turning", dist, robot.sim_time - t0, path)
                if layer is not None:
                    self._look(robot, layer)
                    here = robot.base_pose()
                    gap = layer.ahead(here, heading, math.dist(here[:2], b))
                    if gap is not None:  # something new on this stretch: plan again from here
                        blocked = True
                        break
                done = self._drive_straight(robot, b, deadline, self.grid, layer=layer)
                if done == "blocked":
                    blocked = True
                    break
                if not done:
                    return NavResult(False, "timed out or blocked driving", dist, robot.sim_time - t0, path)
                dist += math.dist(a, b)
            if not blocked:
                ok = self._turn_to(robot, goal[2], deadline)
                return NavResult(ok, "" if ok else "timed out turning", dist, robot.sim_time - t0, path)
            replans += 1
            self._look(robot, layer, now=True)  # standing short of it: a fresh look before planning again
            if replans > MAX_REPLANS:
                return NavResult(False, f"something not on my map keeps blocking the way to ({goal[0]:.2f}, "
                                 f"{goal[1]:.2f}): I planned again {MAX_REPLANS} times", dist, robot.sim_time - t0,
                                 path)

    def _layer(self, robot):
        """The local costmap, for a robot whose localiser keeps its laser's whole scans."""
        loc = getattr(robot, "localiser", None)
        if loc is None or not hasattr(loc, "last_scan"):
            return None
        if getattr(self, "_obstacles", None) is None:
            from breakfast_cli.body.sensors import FETCH_LASER
            from breakfast_cli.robot.costmap import ObstacleLayer

            self._obstacles = ObstacleLayer(self.scene, FETCH_LASER, OccupancyGrid.clearance_at)
        return self._obstacles

    def _look(self, robot, layer, now: bool = False) -> None:
        """The newest whole scan into the layer; with `now`, one taken now (waiting, standing:
        the filter's scans come with motion).  A run that meets nothing unexpected takes no scan
        beyond the filter's, so it goes exactly as it did before the costmap."""
        scan = robot.localiser.look_now(robot.hw) if now else robot.localiser.last_scan
        if scan is not None and getattr(self, "_seen", None) is not scan:
            layer.add_scan(scan[0], scan[1])
            self._seen = scan

    def dock(self, robot, target_xy, timeout: float = 15.0) -> NavResult:
        """Drive straight (forward or back, no turning) to target_xy near a table edge."""
        t0 = robot.sim_time
        x, y, yaw = robot.base_pose()
        n = max(1, int(math.dist((x, y), target_xy) / 0.01))
        for k in range(n + 1):
            px = x + (target_xy[0] - x) * k / n
            py = y + (target_xy[1] - y) * k / n
            if OccupancyGrid.clearance_at(self.scene, px, py) < BASE_RADIUS + DOCK_CLEARANCE - 1e-3:
                return NavResult(False, "the dock line runs into a table", 0.0, 0.0)
        ok = self._drive_straight(robot, target_xy, t0 + timeout, None, allow_reverse=True)
        return NavResult(ok, "" if ok else "timed out docking", math.dist((x, y), target_xy), robot.sim_time - t0)

    # -- the base controller: closed loop on the robot's own pose ESTIMATE ------------
    def _stop(self, robot) -> None:
        robot.drive(0.0, 0.0)
        robot.step(steps=CONTROL_STEPS)

    def _turn_to(self, robot, heading, deadline) -> bool:
        dt = CONTROL_STEPS * robot.dt
        w = 0.0
        while True:
            err = _wrap(heading - robot.base_pose()[2])
            if abs(err) < TURN_TOL:
                break
            if robot.sim_time > deadline:
                self._stop(robot)
                return False
            # trapezoidal profile on what is left to turn, never slower than 0.05 rad/s, and
            # no more than what is left in one tick
            speed = max(min(abs(w) + TURN_ACCEL * dt, MAX_TURN, math.sqrt(2 * TURN_ACCEL * abs(err))), 0.05)
            w = math.copysign(min(speed, abs(err) / dt), err)
            robot.drive(0.0, w)
            robot.step(steps=CONTROL_STEPS)
        self._stop(robot)
        return True

    def _drive_straight(self, robot, goal_xy, deadline, grid, allow_reverse=False, layer=None):
        """True there, False timed out; "blocked" when the costmap shows something in the way:
        the base slows so it can stop STOP_GAP short of it, and stops."""
        dt = CONTROL_STEPS * robot.dt
        vmax = MAX_SPEED if grid is not None else DOCK_SPEED
        x0, y0, yaw0 = robot.base_pose()
        backwards = allow_reverse and ((goal_xy[0] - x0) * math.cos(yaw0) + (goal_xy[1] - y0) * math.sin(yaw0)) < 0
        sign = -1.0 if backwards else 1.0
        v = 0.0
        while True:
            x, y, yaw = robot.base_pose()
            dx, dy = goal_xy[0] - x, goal_xy[1] - y
            left = sign * (dx * math.cos(yaw) + dy * math.sin(yaw))  # still to go along the heading
            if left < DRIVE_TOL:
                break
            if robot.sim_time > deadline:
                self._stop(robot)
                return False
            speed = max(min(abs(v) + MAX_ACCEL * dt, vmax, math.sqrt(2 * MAX_ACCEL * left)), 0.03)
            speed = min(speed, left / dt)
            if layer is not None:
                scan = robot.localiser.last_scan
                if scan is not None and scan is not getattr(self, "_seen", None):
                    layer.add_scan(scan[0], scan[1])
                    self._seen = scan
                gap = layer.ahead((x, y, yaw), yaw, left)
                if gap is not None:
                    room = gap - STOP_GAP
                    if room <= abs(v) * dt + 1e-3:  # as near as it goes: stop short
                        self._stop(robot)
                        return "blocked"
                    speed = min(speed, math.sqrt(2 * MAX_ACCEL * room))  # slow down for it
            v = sign * speed
            # steer back onto the line to the goal (pure pursuit of the goal while far from it)
            w = 0.0
            if math.hypot(dx, dy) > 0.05:
                bearing = math.atan2(sign * dy, sign * dx)
                w = max(-0.6, min(0.6, STEER_GAIN * _wrap(bearing - yaw)))
            robot.drive(v, w)
            robot.step(steps=CONTROL_STEPS)
        self._stop(robot)
        return True
