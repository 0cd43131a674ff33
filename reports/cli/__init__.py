"""The ``hydroverify`` command line.

One module per command (``run``, ``list``/``exact``, ``elliptic``, ``report``,
``converge``/``work-precision``, ``contact``, ``score``, ``stability``), each exposing
``register(subparsers)``, which adds its sub-command and sets ``func``
(``args -> int`` exit status). Shared argument parsing lives in :mod:`.args`.
Bad input (``ValueError`` from the API, or an argparse error) prints one line
and exits with status 2; it never shows a traceback.
"""

from __future__ import annotations

import argparse
import os
import sys
import warnings
from typing import NoReturn

EXIT_USAGE = 2


class _Parser(argparse.ArgumentParser):
    """An ArgumentParser whose errors are one line and exit status 2."""

    def error(self, message: str) -> NoReturn:  # argparse API
        sys.stderr.write(f"hydroverify: error: {message}\n")
        raise SystemExit(EXIT_USAGE)


def build_parser() -> argparse.ArgumentParser:
    """Build the top-level parser with every command family registered."""
    from reports.cli import catalogue, contact, elliptic, report, run, score, stability, studies

    parser = _Parser(
        prog="hydroverify",
        description="Verification and benchmark suite for SPH and elliptic solvers.",
    )
    sub = parser.add_subparsers(dest="command", parser_class=_Parser)
    for module in (run, catalogue, elliptic, report, studies, contact, score, stability):
        module.register(sub)
    return parser


def _show_warning(message, category, filename, lineno, file=None, line=None) -> None:
    """Our warnings as one ``hydroverify: warning:`` line; others as Python shows them."""
    from reports import HydroverifyWarning

    if issubclass(category, HydroverifyWarning):
        sys.stderr.write(f"hydroverify: warning: {message}\n")
    else:
        _default_showwarning(message, category, filename, lineno, file, line)


_default_showwarning = warnings.showwarning


def main(argv: list[str] | None = None) -> int:
    """Entry point of the console script; returns the exit status."""
    warnings.showwarning = _show_warning
    parser = build_parser()
    args = parser.parse_args(argv)
    if not getattr(args, "func", None):
        parser.print_help()
        return EXIT_USAGE
    try:
        return int(args.func(args) or 0)
    except ValueError as exc:
        sys.stderr.write(f"hydroverify: error: {exc}\n")
        return EXIT_USAGE
    except RuntimeError as exc:
        from reports.store.sweep import SweepAborted

        if not isinstance(exc, SweepAborted):
            return _internal(exc)
        sys.stderr.write(f"hydroverify: error: {exc}\n")
        return EXIT_USAGE
    except KeyboardInterrupt:
        sys.stderr.write("hydroverify: interrupted (finished cases are kept in the store; "
                         "run the same command again to resume)\n")
        return 130
    except MemoryError:
        sys.stderr.write("hydroverify: error: out of memory (try a smaller --resolution or "
                         "fewer --workers)\n")
        return EXIT_USAGE
    except OSError as exc:  # disk full, permissions: the environment, not a bug
        where = f" ({exc.filename})" if getattr(exc, "filename", None) else ""
        sys.stderr.write(f"hydroverify: error: {exc.strerror or exc}{where}\n")
        return EXIT_USAGE
    except Exception as exc:  # an internal error: still one line, unless debugging
        return _internal(exc)


def _internal(exc: Exception) -> int:
    """An internal error: one line and exit 1 (the traceback with HYDROVERIFY_DEBUG=1)."""
    if os.environ.get("HYDROVERIFY_DEBUG"):
        raise exc
    sys.stderr.write(f"hydroverify: internal error: {type(exc).__name__}: {exc} "
                     "(set HYDROVERIFY_DEBUG=1 for the traceback)\n")
    return 1


if __name__ == "__main__":  # pragma: no cover
    raise SystemExit(main())
