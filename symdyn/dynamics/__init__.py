"""What `derive` returns: the term registry (one `Term` per term, the single place a term is named),
`derive`, `Derivation` and `Dynamics`, and the mimic map that carries programs to the coordinates.
"""
