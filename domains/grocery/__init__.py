"""The grocery-packing domain, in one package: its PDDL domain and item catalogue (package
data), the actions' semantics, the PDDL problem writer, feasibility of a hypothesis, and the
POMDP model the belief-space baselines search (``pomdp``, imported on its own).

A second domain is a copy of this folder.
"""

from importlib.resources import files
from pathlib import Path

from lesample.domains.grocery.feasibility import (feasible, hypothesis_feasible,
                                                  most_probable_feasible, plan_length_bound,
                                                  sample_feasible)
from lesample.domains.grocery.pddl import HYPOTHESIS_TAG, NAME, problem_pddl, read_hypothesis
from lesample.domains.grocery.semantics import (ARITY, PICKS, PLACES, Action, apply,
                                                arrangement_errors, goal_reached, slot_name,
                                                slot_number, violation)

DOMAIN_PDDL = Path(str(files(__name__) / "domain.pddl"))
CATALOGUE_YAML = Path(str(files(__name__) / "catalogue.yaml"))

__all__ = ["ARITY", "CATALOGUE_YAML", "DOMAIN_PDDL", "HYPOTHESIS_TAG", "NAME", "PICKS", "PLACES",
           "Action", "apply", "arrangement_errors", "feasible", "goal_reached",
           "hypothesis_feasible", "most_probable_feasible", "problem_pddl", "read_hypothesis",
           "plan_length_bound", "sample_feasible",
           "slot_name", "slot_number", "violation"]
