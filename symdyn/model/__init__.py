"""The robot description as data: Robot, Link, Frame, joint models, inertia, parameters, spatial
algebra and the DH / modified DH / PoE builders; imports only the programs layer (the recording hook, Matrix).
"""
