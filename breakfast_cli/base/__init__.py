"""What every layer uses: errors, caps, the one limited reader, atomic outputs, wording, a PyBullet client.
Imports nothing of breakfast_cli outside base.
"""
