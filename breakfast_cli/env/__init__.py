"""The breakfast robot as a Gymnasium environment: ``breakfast/SetTable-v0``.
May import sessions, world, robot and everything below; never orchestration or the layers above.

    import gymnasium
    import breakfast_cli.env                      # registers breakfast/SetTable-v0
    env = gymnasium.make("breakfast/SetTable-v0", robot="realistic", recovery=False)
    obs, info = env.reset(seed=3, options={"breakfast": ["milk", "cup", "banana"]})
    obs, reward, terminated, truncated, info = env.step(env.action_space.sample())

    # or without the import: gymnasium.make("breakfast_cli.env:breakfast/SetTable-v0")

    from breakfast_cli.env import BreakfastEnv, PlannerAgent, RandomAgent, Layout

gymnasium is the optional extra ``breakfast-cli[env]``; the rest of the CLI never imports it.
The environment (set_table.py), its action and observation encodings (layout.py) and a
policy that replays the task planner's steps (agents.py) are documented where they live.
"""

from __future__ import annotations

MISSING = "breakfast_cli.env needs gymnasium: pip install 'breakfast-cli[env]'"
ENV_ID = "breakfast/SetTable-v0"

try:
    import gymnasium
except ModuleNotFoundError:
    raise ModuleNotFoundError(MISSING) from None

from breakfast_cli.env.agents import PlannerAgent, RandomAgent  # noqa: E402
from breakfast_cli.env.layout import VERBS, Layout  # noqa: E402
from breakfast_cli.env.set_table import BreakfastEnv  # noqa: E402

if ENV_ID not in gymnasium.registry:
    gymnasium.register(id=ENV_ID, entry_point="breakfast_cli.env.set_table:BreakfastEnv")

__all__ = ["BreakfastEnv", "ENV_ID", "Layout", "PlannerAgent", "RandomAgent", "VERBS"]
