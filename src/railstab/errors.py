"""The one exception type for bad user input, and the status of a numerical run.

User input errors raise :class:`RailstabInputError` with a message that names the
field, the value and what is allowed; the CLI prints the message and exits with
status 2, without a traceback.  Numerical trouble inside a long run (no contact
solution, derailment, NaN) is *not* an exception: it ends the run with a
:class:`RunStatus` and the results computed so far are kept.
"""

from __future__ import annotations

import enum


class RailstabInputError(ValueError):
    """Invalid user input (a config field, a CLI option, an input file).

    Parameters
    ----------
    field : str
        Name of the offending field or option, as the user wrote it.
    value : object
        The value that was given.
    allowed : str
        What would have been accepted, in words ("a finite number > 0").
    """

    def __init__(self, field: str, value: object, allowed: str):
        self.field = field
        self.value = value
        self.allowed = allowed
        super().__init__(f"{field} = {value!r} is not valid: expected {allowed}")


class RunStatus(str, enum.Enum):
    """How a time simulation or a continuation run ended."""

    COMPLETED = "completed"
    NO_CONTACT_SOLUTION = "no_contact_solution"
    LOSS_OF_CONTACT = "loss_of_contact"
    FLANGE_CONTACT = "flange_contact"
    DERAILMENT = "derailment"
    NON_FINITE_STATE = "non_finite_state"
    SOLVER_FAILURE = "solver_failure"
