"""What railstab accepts at its edge: structure, sizes, time steps and input files.

Every user input passes through here before any work starts, so that a bad value
is one :class:`~railstab.errors.RailstabInputError` naming the input and what is
allowed, never a ``RecursionError``, an ``OverflowError``, a ``MemoryError`` after
a long wait or a read that never ends.  The limits are far beyond any real study
and far below what exhausts a workstation.
"""

from __future__ import annotations

import math
import os
import stat
from pathlib import Path

from railstab.errors import RailstabInputError

#: Deepest nesting of tables and arrays in a config or a ``--set`` value (a
#: config needs 3: table, field, list).
MAX_DEPTH = 16
#: Most values (table entries and array elements, all levels) in one config or value.
MAX_ITEMS = 100_000
#: Largest array railstab allocates for one input [bytes].
MEMORY_BUDGET = 2 * 2**30
#: Most integration steps of one time simulation (about an hour of the 3D kernel).
MAX_TIME_STEPS = 10**8
#: Most output samples of one time simulation: each is a row of up to ~100 values
#: in memory and in the CSV files.
MAX_OUTPUT_SAMPLES = 10**6
#: Largest input file (config TOML, profile CSV, design table CSV) [bytes].
MAX_INPUT_BYTES = 10 * 2**20


def _bytes_text(size: float) -> str:
    if not math.isfinite(size):
        return "more than any memory"
    for unit, scale in (("GiB", 2**30), ("MiB", 2**20), ("KiB", 2**10)):
        if size >= scale:
            return f"{size / scale:.3g} {unit}"
    return f"{size:.0f} B"


def check_structure(data, field: str, max_depth: int = MAX_DEPTH, max_items: int = MAX_ITEMS) -> None:
    """Refuse nested tables/arrays deeper than ``max_depth`` or with more than ``max_items`` values.

    Walks the structure without recursion, so any depth is measured safely.

    Raises
    ------
    RailstabInputError
        Naming ``field``, the depth or count found and the limit.
    """
    stack, items = [(data, 1)], 0
    while stack:
        node, depth = stack.pop()
        children = node.values() if isinstance(node, dict) else node if isinstance(node, list) else ()
        for child in children:
            items += 1
            if items > max_items:
                raise RailstabInputError(field, f"<more than {max_items} values>",
                                         f"at most {max_items} values in tables and arrays")
            if isinstance(child, (dict, list)):
                if depth + 1 > max_depth:
                    raise RailstabInputError(field, f"<tables/arrays nested deeper than {max_depth}>",
                                             f"tables and arrays nested at most {max_depth} deep")
                stack.append((child, depth + 1))


def toml_nesting_depth(text: str) -> int:
    """Deepest nesting of ``[`` and ``{`` in TOML text, outside strings and comments.

    A cheap scan before parsing: Python's TOML parser recurses once per level and
    runs out of stack (``RecursionError``) somewhere near a thousand levels, at a
    depth that depends on how deep the caller already is, so the depth is measured
    on the text instead.  A table header ``[a]`` or ``[[a]]`` counts as its
    brackets; that is at most 2 and never the culprit.
    """
    depth = deepest = 0
    i, n = 0, len(text)
    while i < n:
        char = text[i]
        if char in "\"'":
            quote = text[i:i + 3] if text[i:i + 3] in ('"""', "'''") else char
            i += len(quote)
            while i < n and not text.startswith(quote, i):
                i += 2 if (text[i] == "\\" and quote[0] == '"') else 1
            i += len(quote)
            continue
        if char == "#":
            end = text.find("\n", i)
            i = n if end < 0 else end
            continue
        if char in "[{":
            depth += 1
            deepest = max(deepest, depth)
        elif char in "]}":
            depth = max(depth - 1, 0)
        i += 1
    return deepest


def check_toml_text(text: str, field: str, shown: str, max_depth: int = MAX_DEPTH) -> None:
    """Refuse TOML text nested deeper than ``max_depth`` before it is parsed."""
    depth = toml_nesting_depth(text)
    if depth > max_depth:
        raise RailstabInputError(field, shown, f"tables and arrays nested at most {max_depth} deep "
                                               f"(this is {depth} deep)")


def check_memory(field: str, value, count: float, item_bytes: float, what: str,
                 budget: int = MEMORY_BUDGET) -> int:
    """Refuse an input that needs an array larger than ``budget`` bytes; return ``int(count)``.

    Parameters
    ----------
    field, value : str, object
        The input that sets the size, as the user wrote it.
    count : float
        Number of items the input asks for (may be astronomically large).
    item_bytes : float
        Bytes per item [B].
    what : str
        What an item is, in the plural ("designs", "speeds").
    budget : int
        The limit [B].
    """
    try:
        count = float(count)  # a product of grid sizes may be an integer beyond any float
    except OverflowError:
        count = math.inf
    need = count * float(item_bytes)
    if not need <= budget:
        raise RailstabInputError(field, value, f"at most {_bytes_text(budget)} of memory: {count:.3g} "
                                 f"{what} x {item_bytes:g} B = {_bytes_text(need)}")
    return int(count)


def check_time_steps(field: str, value, duration: float, step: float, what: str = "time steps",
                     limit: int = MAX_TIME_STEPS) -> int:
    """Refuse ``duration / step`` above ``limit``; return the number of steps (rounded up).

    Raises
    ------
    RailstabInputError
        Naming ``field`` (the step or the duration that makes the count too large).
    """
    count = duration / step
    if not count <= limit:
        raise RailstabInputError(field, value, f"at most {limit:.0e} {what}: duration {duration:g} s / "
                                 f"step {step:g} s = {count:.3g}")
    return max(1, math.ceil(count))


def read_input_bytes(path: str | os.PathLike, field: str, limit: int = MAX_INPUT_BYTES) -> bytes:
    """The bytes of an input file: a regular file of at most ``limit`` bytes.

    A device (``/dev/zero``), a FIFO or a folder is refused before anything is
    read, so no input can make railstab read forever.

    Raises
    ------
    RailstabInputError
        Naming ``field`` and the path: missing, unreadable, not a regular file, too large.
    """
    where = str(path)
    try:
        # Non-blocking, so that opening a FIFO with no writer returns at once.
        handle = os.open(Path(path), os.O_RDONLY | getattr(os, "O_NONBLOCK", 0))
    except (OSError, ValueError) as exc:
        reason = exc.strerror if isinstance(exc, OSError) and exc.strerror else exc.__class__.__name__
        raise RailstabInputError(field, where, f"a readable file ({reason})") from None
    info = os.fstat(handle)
    if not stat.S_ISREG(info.st_mode) or info.st_size > limit:
        os.close(handle)
        if not stat.S_ISREG(info.st_mode):
            raise RailstabInputError(field, where, "a regular file (not a folder, device or pipe)")
        raise RailstabInputError(field, where, f"a file of at most {_bytes_text(limit)} "
                                 f"(this one has {_bytes_text(info.st_size)})")
    with os.fdopen(handle, "rb") as stream:
        try:
            data = stream.read(limit + 1)
        except OSError as exc:
            raise RailstabInputError(field, where, f"a readable file ({exc.strerror})") from None
    if len(data) > limit:
        raise RailstabInputError(field, where, f"a file of at most {_bytes_text(limit)}")
    return data


def read_input_text(path: str | os.PathLike, field: str, limit: int = MAX_INPUT_BYTES) -> str:
    """The UTF-8 text of an input file (see :func:`read_input_bytes`)."""
    try:
        return read_input_bytes(path, field, limit).decode("utf-8")
    except UnicodeDecodeError:
        raise RailstabInputError(field, str(path), "a UTF-8 text file") from None
