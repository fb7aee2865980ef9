"""Exit codes and the one exception hierarchy that carries them.

Library code raises; only the CLI layer (``lesample.cli``) turns an exception into a
one-line message and an exit code.  The codes are grouped by tens, as Fast Downward's
``driver/returncodes.py`` groups its own: success, then outcomes where no plan or no goal was
reached, then resource limits, then input errors, then a missing or broken planner.
"""

from __future__ import annotations

SUCCESS = 0
INTERNAL_ERROR = 1  # a bug in lesample: LESAMPLE_DEBUG=1 shows the traceback
USAGE = 2  # click's own code for a bad command line

UNSOLVABLE = 10  # the planner proved that no plan exists
NO_PLAN_FOUND = 11  # the search ended without a plan and without a proof
VALIDATION_FAILED = 12  # execute stopped: an observation contradicted the hypothesis
ACTION_FAILED = 13  # execute stopped: an action could not be carried out in the world
GOAL_NOT_REACHED = 14  # loop ended (timeout) without reaching the goal in the world

TIME_LIMIT = 20
MEMORY_LIMIT = 21

FILE_ERROR = 30  # missing or unreadable file
FORMAT_ERROR = 31  # bad YAML/JSON, or a schema violation
PDDL_ERROR = 32  # the planner rejected the PDDL

PLANNER_NOT_FOUND = 40
PLANNER_ERROR = 41  # the planner crashed or said something we do not understand
MISSING_DEPENDENCY = 42  # an optional package a command needs is not installed
NO_DISPLAY = 43  # --gui asked for a window, and there is no display to open it on

INTERRUPTED = 130  # Ctrl-C, as a shell reports SIGINT

EXIT_CODES: dict[int, str] = {
    SUCCESS: "success: the plan was found / executed / the goal reached",
    INTERNAL_ERROR: "internal error: a bug, please report it (LESAMPLE_DEBUG=1 shows the traceback)",
    USAGE: "bad command line (unknown option, missing argument)",
    UNSOLVABLE: "the planner proved the problem unsolvable",
    NO_PLAN_FOUND: "the search ended without a plan (incomplete search)",
    VALIDATION_FAILED: "execute: an observation contradicted the sampled hypothesis",
    ACTION_FAILED: "execute: an action's preconditions failed in the true world",
    GOAL_NOT_REACHED: "loop: the episode ended without reaching the goal",
    TIME_LIMIT: "a time limit was reached",
    MEMORY_LIMIT: "a memory limit was reached",
    FILE_ERROR: "a file is missing or cannot be read or written",
    FORMAT_ERROR: "a file is not valid YAML/JSON/image or breaks its schema",
    PDDL_ERROR: "the planner rejected the PDDL input",
    PLANNER_NOT_FOUND: "Fast Downward was not found",
    PLANNER_ERROR: "the planner failed in an unexpected way",
    MISSING_DEPENDENCY: "an optional package the command needs is not installed",
    NO_DISPLAY: "--gui needs a display, and none is available (use --record for a video)",
    INTERRUPTED: "interrupted (Ctrl-C)",
}


def one_line(text: str) -> str:
    """``text`` as one printable line: control characters (a newline in a file name, a
    planner's multi-line log) are escaped, never passed through."""
    return "".join(c if c.isprintable() or c == " " else ascii(c)[1:-1] for c in str(text))


class LesampleError(Exception):
    """Base of every error a user can cause; ``str(err)`` is the one line shown to them."""

    exit_code = PLANNER_ERROR
    kind = "error"  # what the one line says after "lesample: "

    def __init__(self, message: str, *, source: str | None = None):
        self.source = source
        super().__init__(one_line(f"{source}: {message}" if source else message))


class Outcome(LesampleError):
    """Not a mistake: the command ran and reports how it ended (exit 12, 13, 14)."""

    kind = "stopped"


class ValidationFailed(Outcome):
    exit_code = VALIDATION_FAILED


class ActionFailed(Outcome):
    exit_code = ACTION_FAILED


class GoalNotReached(Outcome):
    exit_code = GOAL_NOT_REACHED


class FileError(LesampleError):
    exit_code = FILE_ERROR


class FormatError(LesampleError):
    exit_code = FORMAT_ERROR


class PDDLError(LesampleError):
    exit_code = PDDL_ERROR


class UnsolvableError(LesampleError):
    exit_code = UNSOLVABLE


class NoPlanError(LesampleError):
    exit_code = NO_PLAN_FOUND


class PlannerTimeout(LesampleError):
    exit_code = TIME_LIMIT


class PlannerOutOfMemory(LesampleError):
    exit_code = MEMORY_LIMIT


class PlannerNotFound(LesampleError):
    exit_code = PLANNER_NOT_FOUND


class PlannerError(LesampleError):
    exit_code = PLANNER_ERROR


class MissingDependency(LesampleError):
    exit_code = MISSING_DEPENDENCY


class BadArgument(LesampleError):
    """A command-line value out of its range, reported as one line (click's own usage errors
    print the usage too)."""

    exit_code = USAGE


class WorkerDied(LesampleError):
    """A bench worker process died under the bench (killed from outside)."""

    exit_code = INTERRUPTED
class NoDisplay(LesampleError):
    exit_code = NO_DISPLAY
