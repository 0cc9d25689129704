"""Straight-line programs: the Recorder, Program, Merger, AD over a program's assignments, and `ir`,
the programs' own value-numbered representation; the lowest layer, it knows nothing of robots.
"""
