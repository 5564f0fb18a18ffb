"""Synthetic data from the world: labelled captures, decoys, detector training, export, `capture`.
May import world, perception and everything below; never robot, sessions or above.
"""
