"""Straight-line programs (Recorder, Program, Merger, AD over their assignments), `ir` (their value-numbered
representation) and `matrix` (the small matrix of any scalars); the lowest layer, nothing of robots.
"""
