"""Where the robot believes its base is: Monte Carlo localisation on the floor map (as AMCL does).

Robot side: this module sees only the scene file (its map), its own laser's datasheet, its
odometry and its laser ranges.  It never imports the simulator.

    loc = Localiser(scene, FETCH_LASER, rng, start_pose)   # start_pose: where it was told it starts
    loc.on_odometry(odom_pose)     # every control tick: the belief follows the odometry
    if loc.wants_scan():           # ask once per laser scan: moved 0.1 m / 0.25 rad since the last
                                   # update, or standing still and not yet settled
        loc.on_scan(ranges)        # predict from the odometry, weigh by the scan, resample; only
                                   # the beams loc.scan_beams() names are read (others may be NaN)
    x, y, yaw = loc.pose()
    loc.snapshot()                 # {"pose", "odom", "particles"}: plain copies, for a recording

The parts, usable on their own:

    field = LikelihoodField.from_scene(scene, spec, resolution=0.025)
    pf = ParticleFilter(field, spec, rng, pose0, sigma0, n)
    pf.predict(odom_prev, odom_now, alphas)   # Thrun et al., Probabilistic Robotics, Table 5.6
    pf.correct(ranges)                        # likelihood field (Table 6.3), low-variance resampling
    pf.estimate() -> (x, y, yaw); pf.spread() -> (sx, sy, syaw)
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from breakfast_cli.body.sensors import FETCH_LASER, LaserSpec, beam_angles
from breakfast_cli.house.floor_map import floor_grid
from breakfast_cli.house.scene import Scene

# The estimator's beliefs, from Fetch's own navigation stack (fetch_ros, fetch_navigation/
# config/amcl.yaml, odom_model_type "diff-corrected"): odometry noise alpha1..alpha4 = rotation
# per rotation, rotation per translation, translation per translation, translation per rotation.
# They are deliberately generous beliefs, not a model of this robot's true slip.
FETCH_ODOM_ALPHAS = (0.15, 0.5, 0.5, 0.15)
# Laser model, same file: likelihood field, laser_z_hit 0.95, laser_z_rand 0.05,
# laser_likelihood_max_dist 2.0 m, laser_max_beams 30.
Z_HIT, Z_RAND, LIKELIHOOD_MAX_DIST, MAX_BEAMS = 0.95, 0.05, 2.0, 30
# sigma_hit: Fetch's file says 0.2 m, a belief wide enough for a SLAM map of a real building.
# Ours is the laser's own error as its datasheet bounds it (body/sensors.py, SICK TiM571): the
# 20 mm statistical error and the +-60 mm systematic bound taken as a rectangular spread
# (60 / sqrt 3 = 35 mm, the GUM's 4.3.7), together 40 mm.  The map the robot localises on is
# its own mapping run's (sim_scenes/sites), whose errors are the same laser's.  With 0.2 m the
# belief's spread stays at 2-3 cm, wider than its actual error, so it never knows it has
# settled and keeps asking for no-motion scans (bench/bench_localisation.py --sigma-hit 0.2).
SIGMA_HIT = math.sqrt(FETCH_LASER.range_sigma ** 2 + (FETCH_LASER.range_systematic / math.sqrt(3.0)) ** 2)
# Filter updates (same file): after 0.1 m or 0.25 rad of odometry; 500 particles (its min_particles).
UPDATE_MIN_D, UPDATE_MIN_A, PARTICLES = 0.1, 0.25, 500
# Initial spread when the start pose is given by hand: the ROS amcl defaults
# initial_cov_xx = initial_cov_yy = 0.5 * 0.5 m^2, initial_cov_aa = (pi/12)^2 rad^2.
INITIAL_SIGMA = (0.5, 0.5, math.pi / 12)
# No-motion updates (what amcl's request_nomotion_update service does on demand): while the
# robot stands still (odometry moved less than STILL_D m and STILL_A rad since the previous
# wants_scan()) and the belief's spread in x or y is wider than SETTLED_SPREAD (m), a robot
# standing at a table keeps refining where it stands.
SETTLED_SPREAD, STILL_D, STILL_A = 0.01, 0.002, 0.005
MAX_STAGES = 8  # tempered stages per scan (progressive correction, ParticleFilter.correct)
# The tempering search (ParticleFilter._temper): done when the ESS is within 1 % above n/2
# (log 1.01), or after this many evaluations of it at most.
TEMPER_TOLERANCE, TEMPER_EVALUATIONS = math.log(1.01), 16


def _ess(w: np.ndarray) -> float:
    """Effective sample size of (unnormalised) weights (Doucet et al.)."""
    return float(w.sum()) ** 2 / float(np.dot(w, w))


def _normalise(log_w: np.ndarray) -> np.ndarray:
    m = log_w.max()
    return log_w - (m + math.log(float(np.exp(log_w - m).sum())))


def _wrap(a):
    return (np.asarray(a) + np.pi) % (2 * np.pi) - np.pi


def _wrap1(a: float) -> float:
    """_wrap of one float in plain Python (the same IEEE remainder as numpy's, without its call)."""
    return (a + math.pi) % (2 * math.pi) - math.pi


def _compose(a, b):
    """Pose a (+) b: b given in a's frame."""
    c, s = math.cos(a[2]), math.sin(a[2])
    return (a[0] + c * b[0] - s * b[1], a[1] + s * b[0] + c * b[1], _wrap1(float(a[2] + b[2])))


def _relative(a, b):
    """The pose of b in a's frame (a^-1 (+) b)."""
    c, s = math.cos(a[2]), math.sin(a[2])
    dx, dy = b[0] - a[0], b[1] - a[1]
    return (c * dx + s * dy, -s * dx + c * dy, _wrap1(float(b[2] - a[2])))


def _edt(free: np.ndarray) -> np.ndarray:
    """Exact Euclidean distance (in cells) from each cell to the nearest occupied cell.

    OpenCV's precise L2 distance transform (Felzenszwalb & Huttenlocher's exact algorithm);
    opencv is already a dependency of the robot's perception.
    """
    import cv2

    return cv2.distanceTransform(free.astype(np.uint8), cv2.DIST_L2, cv2.DIST_MASK_PRECISE).astype(np.float32)


@dataclass
class LikelihoodField:
    """Thrun's likelihood-field range model, precomputed as log p(hit at cell) on a grid."""

    log_p: np.ndarray  # float32 [nx, ny]: log(z_hit * exp(-d^2 / 2 sigma^2) + z_rand / z_max)
    origin: tuple[float, float]
    resolution: float

    @classmethod
    def from_occupancy(cls, occupancy: np.ndarray, origin, resolution: float, spec: LaserSpec, z_hit=Z_HIT,
                       z_rand=Z_RAND, sigma_hit=SIGMA_HIT, max_dist=LIKELIHOOD_MAX_DIST) -> LikelihoodField:
        # distance from each cell centre to the nearest obstacle *surface*, from outside (free
        # cells: to the nearest occupied cell) and from inside (occupied cells: to the nearest
        # free cell), less half a cell.  A map of surfaces, as SLAM draws it: an endpoint deep
        # inside a thick wall is as wrong as one in free space, or a pose pushed into the wall
        # would score as well as the true one.
        d = np.maximum((_edt(~occupancy) + _edt(occupancy)) * resolution - resolution / 2, 0.0)
        d = np.minimum(d, max_dist)
        floor = z_rand / spec.max_range
        log_p = np.log(z_hit * np.exp(-d * d / (2 * sigma_hit ** 2)) + floor).astype(np.float32)
        return cls(log_p, (float(origin[0]), float(origin[1])), resolution)

    @classmethod
    def from_scene(cls, scene: Scene, spec: LaserSpec, resolution: float = 0.025, **model) -> LikelihoodField:
        occ, origin = floor_grid(scene, resolution, height=spec.mount_z)
        return cls.from_occupancy(occ, origin, resolution, spec, **model)

    def score(self, poses: np.ndarray, ranges: np.ndarray, angles: np.ndarray, mount_x: float) -> np.ndarray:
        """Sum over beams of log p for each pose [N, 3]: a [N] array (all particles x beams at once).
        Endpoints off the grid read its border cells, which lie deep in the solid beyond the
        walls (map_bounds leaves a margin), so they score as a miss."""
        c, s = np.cos(poses[:, 2:3]), np.sin(poses[:, 2:3])
        lx = mount_x + ranges * np.cos(angles)  # beam endpoints in the base frame [K]
        ly = ranges * np.sin(angles)
        inv = 1.0 / self.resolution
        nx, ny = self.log_p.shape
        i = ((poses[:, 0:1] - self.origin[0] + c * lx - s * ly) * inv).astype(np.int64)
        j = ((poses[:, 1:2] - self.origin[1] + s * lx + c * ly) * inv).astype(np.int64)
        # clip in place with the bare ufuncs (np.clip's Python wrapper costs more than the work)
        np.minimum(np.maximum(i, 0, out=i), nx - 1, out=i)
        np.minimum(np.maximum(j, 0, out=j), ny - 1, out=j)
        return np.take(self.log_p, i * ny + j).sum(axis=1, dtype=np.float64)


class ParticleFilter:
    def __init__(self, field: LikelihoodField, spec: LaserSpec, rng: np.random.Generator, pose0, sigma0,
                 n: int = PARTICLES, max_beams: int = MAX_BEAMS):
        self.field, self.spec, self.rng, self.n, self.max_beams = field, spec, rng, n, max_beams
        self.angles = beam_angles(spec)
        sig = np.asarray(sigma0, float)
        self.particles = np.asarray(pose0, float) + rng.normal(0.0, 1.0, (n, 3)) * sig
        self.particles[:, 2] = _wrap(self.particles[:, 2])
        self.log_w = np.full(n, -math.log(n))
        self.corrections = 0
        self.stages = 0  # stages the last correction took
        self.ess_evaluations = 0  # effective-sample-size evaluations of the tempering search (for benches)

    # -- motion ------------------------------------------------------------------------
    def predict(self, odom_prev, odom_now, alphas=FETCH_ODOM_ALPHAS) -> None:
        """sample_motion_model_odometry (Probabilistic Robotics, Table 5.6), as amcl's
        "diff-corrected" model: the odometry's rot1-trans-rot2 decomposition, each part
        perturbed with a variance from the alphas.  A backward move counts as turning by
        rot1 - pi, not by pi (amcl's handling, so that docking in reverse is not a half turn)."""
        a1, a2, a3, a4 = alphas
        dx, dy = odom_now[0] - odom_prev[0], odom_now[1] - odom_prev[1]
        trans = math.hypot(dx, dy)
        rot1 = 0.0 if trans < 0.01 else _wrap1(math.atan2(dy, dx) - odom_prev[2])
        rot2 = _wrap1(odom_now[2] - odom_prev[2] - rot1)
        if trans == 0.0 and rot2 == 0.0:
            return
        r1n = min(abs(rot1), abs(_wrap1(rot1 - math.pi)))
        r2n = min(abs(rot2), abs(_wrap1(rot2 - math.pi)))
        e = self.rng.normal(0.0, 1.0, (self.n, 3))
        rot1_h = rot1 - e[:, 0] * math.sqrt(a1 * r1n ** 2 + a2 * trans ** 2)
        trans_h = trans - e[:, 1] * math.sqrt(a3 * trans ** 2 + a4 * (r1n ** 2 + r2n ** 2))
        rot2_h = rot2 - e[:, 2] * math.sqrt(a1 * r2n ** 2 + a2 * trans ** 2)
        p = self.particles
        heading = p[:, 2] + rot1_h
        p[:, 0] += trans_h * np.cos(heading)
        p[:, 1] += trans_h * np.sin(heading)
        p[:, 2] = _wrap(heading + rot2_h)

    # -- measurement -----------------------------------------------------------------------
    def read_beams(self) -> np.ndarray:
        """The beams the filter reads: max_beams evenly spread over the whole scan, as amcl's
        laser model steps through it (laser_max_beams); the laser need cast no others."""
        n = len(self.angles)
        if n <= self.max_beams:
            return np.arange(n)
        return np.linspace(0, n - 1, self.max_beams).round().astype(int)

    def beams(self, ranges) -> np.ndarray:
        """Indices of the valid readings among read_beams() (as amcl, a beam that returned
        nothing, or was not measured, is skipped).  In a closed room every beam returns, and
        these are the same beams as max_beams spread evenly over the valid readings."""
        k = self.read_beams()
        r = np.asarray(ranges, float)[k]
        return k[(r >= self.spec.min_range) & (r < self.spec.max_range) & np.isfinite(r)]

    def correct(self, ranges) -> bool:
        """Weigh the particles by the scan; resample when the weights have degenerated.

        Progressive correction (Oudjane & Musso 2000, for regularised particle filters): when
        the whole scan would leave fewer than n/2 effective particles (a sharp likelihood on a
        wide cloud), it is applied in tempered stages, likelihood^beta, each as large as keeps
        n/2 effective, with a resampling and jitter in between, so the cloud closes in on the
        likelihood's peak rather than collapsing onto the few particles that happened to be
        nearest.  At most MAX_STAGES stages per scan; what is left of the scan is dropped (a
        more cautious update; the next scan goes on from there).
        A scan with no valid reading (nothing within range) changes nothing: returns False."""
        r = np.asarray(ranges, float)
        if len(r) != len(self.angles):
            raise ValueError(f"a scan of {len(r)} ranges for a {len(self.angles)}-beam laser")
        k = self.beams(r)
        if not len(k):
            return False
        rk, ak = r[k], self.angles[k]
        remaining = 1.0
        self.stages = 0
        for stage in range(MAX_STAGES):
            ll = self.field.score(self.particles, rk, ak, self.spec.mount_x)
            beta = self._temper(ll, remaining)
            self.log_w = _normalise(self.log_w + beta * ll)
            remaining -= beta
            self.stages += 1
            if remaining <= 1e-9 or stage == MAX_STAGES - 1:
                break
            self._resample(np.exp(self.log_w))
        self.corrections += 1
        w = np.exp(self.log_w)
        if _ess(w) < self.n / 2:
            self._resample(w)
        return True

    def _temper(self, ll: np.ndarray, remaining: float) -> float:
        """The largest beta <= remaining that leaves n/2 effective particles, within 1 % of n/2.

        A safeguarded Newton search on log ESS(beta), whose derivative is closed-form:
        d/dbeta log ESS = 2 (E_p[ll] - E_q[ll]), p the tempered weights, q their squares
        normalised.  It starts where a Gaussian log-likelihood would put the answer
        (log ESS(beta) = log ESS(0) - beta^2 var_p(ll) for Gaussian ll, exactly), since at
        beta = 0 the slope is nil for equal weights.  The bracket [lo, hi] always holds
        ess(lo) >= n/2 > ess(hi); a Newton step outside it falls back to the midpoint.  About
        four evaluations instead of the fourteen of a bisection to the same resolution."""
        target = math.log(self.n / 2)
        ll = ll - ll.max()  # a constant shift of the log-likelihood leaves the ESS unchanged
        base = self.log_w - self.log_w.max()

        def f(beta):  # log ESS(beta) - log(n/2), and its derivative in beta
            lw = base + beta * ll
            w = np.exp(lw - lw.max())
            w2 = w * w
            s1, s2 = float(w.sum()), float(w2.sum())
            self.ess_evaluations += 1
            return 2 * math.log(s1) - math.log(s2) - target, 2 * (float(w @ ll) / s1 - float(w2 @ ll) / s2)

        fr, _ = f(remaining)
        if fr >= 0.0:
            return remaining
        goal = TEMPER_TOLERANCE / 2  # aim at the middle of the accepted band, so either side may land in it
        w0 = np.exp(base)
        s0 = float(w0.sum())
        f0 = 2 * math.log(s0) - math.log(float(w0 @ w0)) - target
        self.ess_evaluations += 1
        mean = float(w0 @ ll) / s0
        var = float(w0 @ (ll - mean) ** 2) / s0
        lo, hi = 0.0, remaining
        if f0 < TEMPER_TOLERANCE or var <= 0.0:  # nothing (more) can be taken at n/2
            return max(lo, remaining * 1e-6)
        beta = min(math.sqrt((f0 - goal) / var), remaining / 2)
        fb, db = f(beta)
        for _ in range(TEMPER_EVALUATIONS):
            if fb >= 0.0:
                lo = beta
                if fb < TEMPER_TOLERANCE:
                    break
            else:
                hi = beta
            if hi - lo <= remaining * 2.0 ** -14:  # the bisection's resolution: as close as it came
                break
            step = beta - (fb - goal) / db if db < 0.0 else hi
            beta = step if lo < step < hi else (lo + hi) / 2
            fb, db = f(beta)
        return max(lo, remaining * 1e-6)

    def _resample(self, w: np.ndarray) -> None:
        """Low-variance resampling (Probabilistic Robotics, Table 4.4), then a regularisation
        jitter (Musso, Oudjane & Le Gland 2001: a Gaussian kernel of bandwidth h times the
        particles' spread, h = (4 / (n (d + 2)))^(1 / (d + 4))) so that a robot standing still,
        which adds no motion noise, does not collapse its particles onto a few poses."""
        spread = np.array(self.spread())
        cum = np.cumsum(w)
        cum[-1] = 1.0
        picks = np.searchsorted(cum, (self.rng.uniform(0.0, 1.0 / self.n) + np.arange(self.n) / self.n))
        p = self.particles[picks]
        h = (4.0 / (self.n * 5.0)) ** (1.0 / 7.0)
        p += self.rng.normal(0.0, 1.0, p.shape) * (h * spread)
        p[:, 2] = _wrap(p[:, 2])
        self.particles = p
        self.log_w = np.full(self.n, -math.log(self.n))

    # -- belief ------------------------------------------------------------------------------
    def estimate(self) -> tuple[float, float, float]:
        w = np.exp(self.log_w)
        p = self.particles
        yaw = math.atan2(float(w @ np.sin(p[:, 2])), float(w @ np.cos(p[:, 2])))
        return (float(w @ p[:, 0]), float(w @ p[:, 1]), yaw)

    def spread(self) -> tuple[float, float, float]:
        """Weighted standard deviations of x, y (m) and yaw (rad, circular)."""
        w = np.exp(self.log_w)
        p = self.particles
        mx, my = w @ p[:, 0], w @ p[:, 1]
        sx = math.sqrt(max(float(w @ (p[:, 0] - mx) ** 2), 0.0))
        sy = math.sqrt(max(float(w @ (p[:, 1] - my) ** 2), 0.0))
        rbar = math.hypot(float(w @ np.cos(p[:, 2])), float(w @ np.sin(p[:, 2])))
        syaw = math.sqrt(max(-2.0 * math.log(max(rbar, 1e-12)), 0.0))
        return (sx, sy, syaw)


class Localiser:
    """The robot's pose belief: odometry between filter updates, the particle filter at them."""

    def __init__(self, scene: Scene, spec: LaserSpec, rng: np.random.Generator, start_pose,
                 sigma0=INITIAL_SIGMA, n: int = PARTICLES, alphas=FETCH_ODOM_ALPHAS, update_min_d=UPDATE_MIN_D,
                 update_min_a=UPDATE_MIN_A, resolution: float = 0.025, sigma_hit: float = SIGMA_HIT, grid=None):
        # grid: (occupied [i along x, j along y], origin, resolution), a site's map
        # (breakfast_cli.house.site); without it, the scene's floor plan
        if grid is not None:
            self.field = LikelihoodField.from_occupancy(grid[0], grid[1], grid[2], spec, sigma_hit=sigma_hit)
        else:
            self.field = LikelihoodField.from_scene(scene, spec, resolution, sigma_hit=sigma_hit)
        self.pf = ParticleFilter(self.field, spec, rng, start_pose, sigma0, n)
        self.alphas, self.update_min_d, self.update_min_a = alphas, update_min_d, update_min_a
        self._odom_at_update = None  # odometry at the last filter update (None: none yet)
        self._odom = None
        self._odom_at_query = None  # odometry when wants_scan() was last asked
        self._estimate = tuple(float(v) for v in start_pose)
        self._belief = self._estimate
        self.updates = 0

    def on_odometry(self, odom_pose) -> None:
        odom_pose = tuple(float(v) for v in odom_pose)
        if self._odom_at_update is None:
            self._odom_at_update = odom_pose
        self._odom = odom_pose
        self._belief = _compose(self._estimate, _relative(self._odom_at_update, odom_pose))

    def wants_scan(self) -> bool:
        """Whether to hand over the next scan; ask once per scan the laser delivers."""
        if self._odom is None:
            return False
        last, self._odom_at_query = self._odom_at_query, self._odom
        if self.updates == 0:
            return True
        dx, dy, da = _relative(self._odom_at_update, self._odom)
        if math.hypot(dx, dy) >= self.update_min_d or abs(da) >= self.update_min_a:
            return True
        sx, sy, sa = _relative(last, self._odom) if last is not None else (1.0, 1.0, 1.0)
        still = math.hypot(sx, sy) < STILL_D and abs(sa) < STILL_A
        return still and max(self.pf.spread()[:2]) > SETTLED_SPREAD

    def scan_beams(self) -> np.ndarray:
        """The beam indices on_scan reads (ask the laser for these alone)."""
        return self.pf.read_beams()

    def on_scan(self, ranges) -> None:
        if self._odom is None:
            raise RuntimeError("on_scan before any odometry")
        if len(ranges) != len(self.pf.angles):  # before predicting: a refused scan consumes no motion
            raise ValueError(f"a scan of {len(ranges)} ranges for a {len(self.pf.angles)}-beam laser")
        self.pf.predict(self._odom_at_update, self._odom, self.alphas)
        self.pf.correct(ranges)  # a scan with nothing in range leaves the predicted particles
        self._estimate = self.pf.estimate()
        self._odom_at_update = self._odom
        self._belief = self._estimate
        self.updates += 1

    def pose(self) -> tuple[float, float, float]:
        return self._belief

    def map_to_odom(self) -> tuple[float, float, float]:
        """Where the odometry frame's origin is in the map, as amcl publishes map->odom: the
        correction that puts the odometry's base on the belief (identity before any odometry)."""
        if self._odom_at_update is None:
            return (0.0, 0.0, 0.0)
        return _compose(self._estimate, _relative(self._odom_at_update, (0.0, 0.0, 0.0)))

    def snapshot(self) -> dict:
        """The belief as plain data (copies), for a recording: the pose, the odometry at the
        last update (what the filter corrected), map->odom and the particles (n x 3: x, y, yaw)."""
        return {"pose": tuple(self._belief), "odom": tuple(self._odom_at_update or self._belief),
                "map_to_odom": self.map_to_odom(), "particles": self.pf.particles.copy()}
