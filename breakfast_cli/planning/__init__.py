"""Task planning (breakfast -> task plan), motion planning on plain callables, serving one breakfast.
May import memory, body, port, house, base; no physics, never world, robot or above.
"""
