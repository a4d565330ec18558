"""The ``railstab`` command line: argument parsing and output only, no physics.

Each command group lives in its own module of this package and registers its
sub-commands through ``register(subparsers)``; :func:`build_parser` lists them in
the order ``railstab --help`` shows them.  User input errors
(:class:`railstab.RailstabInputError`) are printed as one line and exit with
status 2, never with a traceback.
"""

from __future__ import annotations

import _thread
import argparse
import contextlib
import signal
import sys
import threading

from railstab import __version__
from railstab.cli import bifurcation, config_cmds, creep, curving, linear, nonlinear, profile, report, sweep
from railstab.errors import RailstabInputError

EXIT_OK = 0
EXIT_INPUT_ERROR = 2
EXIT_INTERRUPTED = 130


def build_parser() -> argparse.ArgumentParser:
    """The full argument parser with every registered sub-command."""
    from railstab.cli.common import RailstabParser, add_quiet_argument  # one-line errors, "did you mean"

    parser = RailstabParser(
        prog="railstab",
        description="Lateral stability (hunting) of railway wheelsets, bogies and vehicles: linear "
        "critical speed by Lyapunov's first method, modes, time responses, nonlinear contact and "
        "multibody models on real profiles, curving and track assessment.",
        epilog="Units are SI (m, kg, s, N, rad); x forward, y left, z up. "
        "CONFIG is a TOML file or a preset name (see `railstab presets`).",
    )
    parser.add_argument("--version", action="version", version=f"railstab {__version__}")
    subparsers = parser.add_subparsers(dest="command", metavar="COMMAND")
    # the command modules, in the order ``railstab --help`` shows them
    for module in (linear, config_cmds, report, creep, sweep, profile, bifurcation, nonlinear, curving):
        module.register(subparsers)
    for _, command in commands(parser):  # one meaning of --quiet, in every command
        add_quiet_argument(command)
    return parser


def commands(parser: argparse.ArgumentParser, words: tuple = ()):
    """Yield (command words, parser) of every runnable command below ``parser``, e.g. (("simulate", "linear"), ...)."""
    groups = [action for action in parser._actions if isinstance(action, argparse._SubParsersAction)]
    if not groups:
        yield words, parser
    for group in groups:
        for name, sub in group.choices.items():
            yield from commands(sub, (*words, name))


def main(argv: list[str] | None = None) -> int:
    """Entry point of the ``railstab`` console script; returns the exit status."""
    parser = build_parser()
    try:
        args = parser.parse_args(argv)
    except SystemExit as done:  # --help, --version, or a bad option (printed by the parser)
        return done.code if isinstance(done.code, int) else EXIT_INPUT_ERROR
    if not getattr(args, "func", None):
        parser.print_help()
        return EXIT_INPUT_ERROR if args.command is None and argv else EXIT_OK
    with _noting_interrupts() as interrupted:
        try:
            return int(args.func(args) or EXIT_OK)
        except RailstabInputError as exc:
            print(f"railstab: error: {exc}", file=sys.stderr)
            return EXIT_INPUT_ERROR
        except KeyboardInterrupt:
            interrupted.settle()
            print("railstab: interrupted", file=sys.stderr)
            return EXIT_INTERRUPTED
        except BrokenPipeError:  # `railstab eigen ... | head`: the reader left, not an error
            sys.stderr.close()
            return EXIT_OK
        except Exception:
            # Ctrl-C while numba compiles: its compiler swallows the KeyboardInterrupt (raised in
            # a ctypes callback) and fails with an error of its own; the user pressed Ctrl-C
            if interrupted:
                interrupted.settle()
                print("railstab: interrupted", file=sys.stderr)
                return EXIT_INTERRUPTED
            raise


@contextlib.contextmanager
def _noting_interrupts():
    """SIGINT raises KeyboardInterrupt as Python's default handler does, and is also noted in the
    yielded list; a KeyboardInterrupt a library could not raise (numba's compiler gets it in a
    ctypes callback, where Python can only report it as "Exception ignored ..." and the library
    goes on) is noted instead of printed with its traceback, and raised again at the next
    chance.  Main thread only (elsewhere the list stays empty).  ``settle()`` on the yielded list
    says the command is ending: a KeyboardInterrupt still to be raised again is dropped."""
    noted = _Interrupts()
    if threading.current_thread() is not threading.main_thread() \
            or signal.getsignal(signal.SIGINT) is not signal.default_int_handler:
        yield noted
        return
    unraisable = sys.unraisablehook
    timers: list = []
    closing = False

    def settle():
        nonlocal closing
        closing = True
        for timer in timers:
            timer.cancel()
            timer.join()

    def note(signum, frame):
        if closing:  # a repeat of one already raised, arriving as the command ends
            return
        noted.append(signum)
        if _inside(frame, swallowed.__code__):
            # swallowed()'s own interrupt_main(), handled while the hook still runs: an exception
            # raised in the hook is printed as "Exception ignored in sys.unraisablehook" with a
            # traceback, so raise it again shortly, from another thread, once the hook is left
            timer = threading.Timer(0.01, _thread.interrupt_main)
            timer.daemon = True
            timers.append(timer)
            timer.start()
            return
        raise KeyboardInterrupt

    def swallowed(report):
        if isinstance(report.exc_value, KeyboardInterrupt):
            noted.append(report)
            _thread.interrupt_main()  # raise it again where it can be raised: the command ends
        else:
            unraisable(report)

    noted.settle = settle
    signal.signal(signal.SIGINT, note)
    sys.unraisablehook = swallowed
    try:
        yield noted
    finally:
        settle()
        # signal.signal() runs a pending handler first: a timer's late signal goes to note(), not
        # to the default handler (a KeyboardInterrupt after the command has ended)
        signal.signal(signal.SIGINT, signal.default_int_handler)
        sys.unraisablehook = unraisable


class _Interrupts(list):
    """The interrupts noted (empty: none), and ``settle()``: the command ends, raise none again."""

    @staticmethod
    def settle() -> None:
        return None


def _inside(frame, code) -> bool:
    """True where ``frame`` or one of its callers runs ``code``."""
    while frame is not None:
        if frame.f_code is code:
            return True
        frame = frame.f_back
    return False


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
