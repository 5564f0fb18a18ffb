"""The knowledge store and what it remembers: episodic memory, the STM, surprises, encoding, calibration.
May import body, port, house, base only.
"""
