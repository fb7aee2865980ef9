"""The Fast Downward adapter: find the planner, run it on PDDL files, read its plan."""

from lesample.fd_wrapper.inprocess import plan_inprocess, search_sas, without_operators
from lesample.fd_wrapper.planner import DEFAULT_SEARCH, PlanResult, find_driver, plan, read_plan

__all__ = ["DEFAULT_SEARCH", "PlanResult", "find_driver", "plan", "plan_inprocess", "read_plan",
           "search_sas", "without_operators"]
