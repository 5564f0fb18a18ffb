"""Recordings of simulated runs: MCAP files for Foxglove (extra breakfast-cli[record]) and video files.
May import memory, body, port, house, base; never world, robot or above (the world's observers feed it).

    files.py     checking --record paths, names, the extra, the atomic rename
    messages.py  plain poses, frames, scans and detections as Foxglove SDK messages
    recorder.py  McapRecorder: the world-side observer that writes a run (sessions/episode.py feeds it)
    video.py     --video files of a run (GIF, MP4) and their checks
    reader.py    what a recording holds, read back with the mcap package (`breakfast record info`)
"""
