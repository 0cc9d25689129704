"""`symdyn check`: the derived terms against Pinocchio on the same model (`oracles` builds it) and
against their structural properties.
"""
