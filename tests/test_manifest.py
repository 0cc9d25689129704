"""The manifest of generated files: versions, model hash, operation counts; byte-deterministic."""

from __future__ import annotations

import json

import sympy as sp

import symdyn
from codegen_helpers import derived
from symdyn.export import context
from symdyn.export.manifest import manifest, model_hash


def test_manifest_content():
    dynamics = derived("planar2r")
    text = manifest(dynamics)
    data = json.loads(text)
    assert data["symdyn"] == symdyn.__version__ and data["sympy"] == sp.__version__
    assert data["parameters"] == ["l1", "l2", "m1", "m2", "g"] and data["dof"] == 2
    assert set(data["operations"]) == set(context.TREE_FUNCTIONS) and data["functions"] == list(context.TREE_FUNCTIONS)
    assert data["operations"]["mass_matrix"] == dynamics.programs["mass_matrix"].operations()
    assert text == json.dumps(data, sort_keys=True, indent=2) + "\n"


def test_manifest_is_deterministic_and_hash_follows_the_model():
    robot = symdyn.load("planar2r")
    assert manifest(symdyn.derive(robot)) == manifest(derived("planar2r"))
    heavier = robot.substitute({"m2": 2.5})
    assert model_hash(heavier) != model_hash(robot)
    assert model_hash(symdyn.load("planar2r")) == model_hash(robot)
