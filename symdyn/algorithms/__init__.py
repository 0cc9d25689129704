"""One algorithm per module: the joint-transform kinematics, the recursions `rnea` (Newton-Euler) and
`crba` (composite rigid bodies), and each term's builder, a function of a `Derivation` giving its program.

As Pinocchio keeps one header per algorithm and spatial_v2 one verb per file: the recursions over
the links, `rnea` (inverse dynamics, Newton-Euler: Craig 6.5, Lynch & Park 8.3.2) and `crba` (the
mass matrix, composite rigid bodies: Featherstone 6.2), take the joint frames from `kinematics`,
the joint types from `symdyn.model.joints` and the bodies from `symdyn.model.inertia`; each term
module exposes the builder `symdyn.dynamics.registry` names, a function of a
`symdyn.dynamics.terms.Derivation` returning the term's straight-line program.
"""
