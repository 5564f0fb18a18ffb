import gymnasium

import breakfast_cli.env  # noqa: F401  (the import registers breakfast/SetTable-v0)
from breakfast_cli.env import PlannerAgent, RandomAgent

# render_mode="rgb_array": env.render() returns the head camera's last image (H x W x 3, uint8).
env = gymnasium.make("breakfast/SetTable-v0", recovery=False, max_steps=15, render_mode="rgb_array")

# A random agent: RandomAgent draws meaningful actions (a table, a requested object, a detection,
# a slot); most of env.action_space.sample()'s are out of range for their verb and change nothing.
obs, info = env.reset(seed=3)  # a seeded random request
agent, done, steps, total = RandomAgent(env, seed=0), False, 0, 0.0
while not done:
    obs, reward, terminated, truncated, info = env.step(agent.act(obs, info))
    steps, total, done = steps + 1, total + reward, terminated or truncated
print("random agent:", "correct" if info["evaluation"]["correct"] else "not correct", f"after {steps} steps,",
      "reward", total, "; env.render():", env.render().shape)

# The planner agent replays the task planner's steps: the outcome of
# `breakfast serve milk-and-banana --sim --seed 3 --no-recovery`.
env = gymnasium.make("breakfast/SetTable-v0", recovery=False)
obs, info = env.reset(seed=3, options={"breakfast": ["milk", "cup", "banana"]})
agent, done = PlannerAgent(env), False
while not done:
    obs, reward, terminated, truncated, info = env.step(agent.act(obs, info))
    done = terminated or truncated
print("planner agent:", "correct" if info["evaluation"]["correct"] else "not correct",
      {o["item"]: "fetched by the user" if o["user_fetch"] else "delivered" if o["delivered"] else "failed"
       for o in info["outcome"]["objects"]})
env.close()
