"""Simulated users for studying the STM window k (beyond the paper: its future work).

A user is a seeded person over the n taught breakfast options.  Every day the
option ``i`` is worth

    u_i(t) = taste_i(t) - satiation * s_i(t),   s_i(t) = sum over past days tau of gamma^(t-1-tau) [ate i on tau]

to them (``s`` is a satiation that grows by 1 each time an option is eaten and
keeps a share ``gamma`` of itself per day, McAlister's dynamic attribute
satiation model of variety seeking, J. Consumer Research 9(2), 1982).

* **Where the choices come from.**  On a day the user asks for a breakfast by
  name, they pick it by a multinomial logit over today's worths,
  P(i) = exp(beta u_i) / sum_j exp(beta u_j) (McFadden's conditional logit,
  1974), drawn with the Gumbel-max trick from the user's own seeded noise.  On a
  robot-chosen day they eat what the robot set out (the paper's protocol).
* **Satisfaction** with the robot's choice j: the score u_j(t) - E_P[u(t)], the
  worth of what the robot served minus the expected worth of what the user
  would have picked themselves that morning.  The user is *satisfied* when the
  score is >= 0: the robot did at least as well as they would on average.  A
  user with no preference (all worths equal) is satisfied by anything.

The four models (parameters in logit units, i.e. 1.0 is the worth gap that
makes one option e = 2.7 times as likely as another; they are illustrative
choices, not fitted to any data, since no data on breakfast choices over
weeks exists for this robot):

* ``habitual``: two favourites drawn from memory (+2.5 over the rest, so about
  83 % of asked-for breakfasts with seven options are one of them), a small
  personal taste (sd 0.3), no satiation.
* ``variety``: variety-seeking: a mild personal taste (sd 0.5) and strong
  satiation (1.5 per breakfast, keeping 75 % a day: half-life 2.4 days), so
  what was eaten in the last few days is avoided.
* ``uniform``: no preference at all: every option equally likely every day
  (what the paper's experimenter did on asked-for days: "we randomly chose").
* ``drifting``: tastes that change over the weeks: each option's taste follows
  an Ornstein-Uhlenbeck process (stationary sd 1.5, time scale 21 days), so the
  favourite of one month is not the favourite of the next; no satiation.

Every stream is seeded by (seed, model name): the same seed gives the same
person (favourites, tastes, drift path and daily noise) for every k swept, so
differences between k are not differences between people.
"""

from __future__ import annotations

import zlib
from dataclasses import dataclass

import numpy as np

from breakfast_cli.base.errors import BreakfastError

CHUNK = 64  # days of noise drawn at a time per person (independent streams, so chunking never changes a result)
SATISFIED_TOL = 1e-9  # equal worths (the uniform user) count as satisfied despite rounding


@dataclass(frozen=True)
class UserModel:
    name: str
    summary: str
    favourites: int = 0  # strong favourites drawn at random from the taught options
    favourite_bonus: float = 0.0  # their extra worth
    taste_sd: float = 0.0  # sd of each option's fixed personal taste
    satiation: float = 0.0  # worth lost per unit of satiation
    retention: float = 0.0  # gamma: share of satiation kept from one day to the next
    drift_days: float = 0.0  # Ornstein-Uhlenbeck time scale of taste; 0: tastes never change
    drift_sd: float = 0.0  # its stationary sd
    beta: float = 1.0  # choice sharpness (logit scale)

    def to_json(self) -> dict:
        return {k: getattr(self, k) for k in self.__dataclass_fields__}


MODELS: dict[str, UserModel] = {
    m.name: m
    for m in (
        UserModel("habitual", "a few strong favourites", favourites=2, favourite_bonus=2.5, taste_sd=0.3),
        UserModel("variety", "avoids what they ate recently", taste_sd=0.5, satiation=1.5, retention=0.75),
        UserModel("uniform", "no preference"),
        UserModel("drifting", "tastes change over the weeks", drift_days=21.0, drift_sd=1.5),
    )
}


def check_users(text: str) -> list[str]:
    """'habitual,variety' -> the model names, in order, each known and given once."""
    names = [p.strip() for p in str(text).split(",")]
    if not names or any(not p for p in names):
        raise BreakfastError(f"--users must be a comma-separated list of user models (got '{text}')")
    for n in names:
        if n not in MODELS:
            raise BreakfastError(f"unknown user model '{n}' (choose from {', '.join(MODELS)})")
    from breakfast_cli.base.errors import twice as doubled_names

    twice = doubled_names(names)
    if twice:
        raise BreakfastError(f"user model(s) given twice: {', '.join(twice)}")
    return names


class Population:
    """One user model instantiated for many seeds at once: arrays of shape (seeds, n_options).

    The STM sweep runs every k against the same people, so the arrays broadcast
    over a leading k axis: worths and choices take (..., seeds, n_options)."""

    def __init__(self, model: UserModel, n_options: int, seeds):
        if n_options < 1:
            raise BreakfastError("the simulated users need at least one taught breakfast")
        self.model, self.n = model, n_options
        tag = zlib.crc32(model.name.encode())
        streams = [np.random.SeedSequence([int(s), tag]).spawn(3) for s in seeds]
        taste_rng = [np.random.default_rng(c[0]) for c in streams]
        self._choice_rng = [np.random.default_rng(c[1]) for c in streams]
        self._drift_rng = [np.random.default_rng(c[2]) for c in streams]
        self.fixed = np.stack([self._fixed_taste(r) for r in taste_rng])
        self.drift = np.zeros_like(self.fixed)
        if model.drift_days:  # start from the drift's stationary spread
            self.drift = np.stack([r.normal(0.0, model.drift_sd, n_options) for r in taste_rng])
        self._day = 0
        self._gumbel = self._innov = None

    @property
    def taste(self) -> np.ndarray:
        return self.fixed + self.drift

    def _fixed_taste(self, rng: np.random.Generator) -> np.ndarray:
        m, taste = self.model, np.zeros(self.n)
        if m.taste_sd:
            taste += rng.normal(0.0, m.taste_sd, self.n)
        if m.favourites:
            taste[rng.choice(self.n, size=min(m.favourites, self.n), replace=False)] += m.favourite_bonus
        return taste

    def start_day(self) -> None:
        """Draw the next CHUNK days of noise when due (every chunk is drawn, used or not,
        so the same seed gives the same days whatever the protocol)."""
        if self._day % CHUNK == 0:
            self._gumbel = self._noise(self._choice_rng, "gumbel")
            if self.model.drift_days:
                self._innov = self._noise(self._drift_rng, "normal")

    def worth(self, satiety: np.ndarray) -> np.ndarray:
        """u(t) for every person (satiety: (..., seeds, n))."""
        return self.taste - self.model.satiation * satiety if self.model.satiation else np.broadcast_to(self.taste, satiety.shape)

    def _noise(self, rngs, kind: str) -> np.ndarray:
        draw = (lambda r: r.gumbel(size=(CHUNK, self.n))) if kind == "gumbel" else (lambda r: r.standard_normal((CHUNK, self.n)))
        return np.stack([draw(r) for r in rngs], axis=1)  # (CHUNK, seeds, n)

    def choose(self, worth: np.ndarray) -> np.ndarray:
        """Today's asked-for breakfast of each person: a logit choice (Gumbel-max), (..., seeds)."""
        return (self.model.beta * worth + self._gumbel[self._day % CHUNK]).argmax(axis=-1)

    def satisfaction(self, worth: np.ndarray, served: np.ndarray) -> np.ndarray:
        """u_served - E_P[u] under the user's own logit choice (>= 0: satisfied)."""
        z = self.model.beta * worth
        p = np.exp(z - z.max(axis=-1, keepdims=True))
        p /= p.sum(axis=-1, keepdims=True)
        got = np.take_along_axis(worth, served[..., None], axis=-1)[..., 0]
        return got - (p * worth).sum(axis=-1)

    def end_of_day(self) -> None:
        """Tastes drift overnight (an AR(1) step of the Ornstein-Uhlenbeck process)."""
        m = self.model
        if m.drift_days:
            rho = np.exp(-1.0 / m.drift_days)
            self.drift = rho * self.drift + m.drift_sd * np.sqrt(1 - rho * rho) * self._innov[self._day % CHUNK]
        self._day += 1
