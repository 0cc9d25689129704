"""Straight-line programs: the Recorder that names every intermediate, Program, Merger, and automatic
differentiation over a program's assignments; the lowest layer, it knows nothing of robots.
"""
