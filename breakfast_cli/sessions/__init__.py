"""The places that hold both sides: an episode, a calibration, a teaching look; one command's state.
May import world, robot and everything below; never synthetic, env, orchestration or above.
"""
