"""Recordings of simulated runs as MCAP files for Foxglove (the optional extra breakfast-cli[record]).

    files.py     checking --record paths, names, the extra, the atomic rename
    messages.py  plain poses, frames, scans and detections as Foxglove SDK messages
    recorder.py  McapRecorder: the world-side observer that writes a run (episode.py feeds it)
    reader.py    what a recording holds, read back with the mcap package (`breakfast record info`)
"""
