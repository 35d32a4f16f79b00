"""What every command-line tool shares: bad input becomes one line on stderr and exit status 2."""

from __future__ import annotations

import functools
import os
import sys
from collections.abc import Callable
from typing import Any

from gri_data.errors import GriDataError

#: Errors that mean "the user asked for something we cannot do", never a bug of ours.
USER_ERRORS = (GriDataError, ValueError, FileNotFoundError, PermissionError, IsADirectoryError)


def user_errors_exit_2[F: Callable[..., Any]](function: F) -> F:
    """Turn user errors into ``error: <message>`` and exit status 2, without a traceback.

    Set ``GRI_DATA_TRACEBACK=1`` to see the traceback anyway.
    """

    @functools.wraps(function)
    def wrapper(*args: Any, **kwargs: Any) -> Any:
        try:
            return function(*args, **kwargs)
        except USER_ERRORS as exc:
            if os.environ.get("GRI_DATA_TRACEBACK"):
                raise
            message = " ".join(str(exc).split()) or type(exc).__name__
            print(f"error: {message}", file=sys.stderr)
            raise SystemExit(2) from None

    return wrapper  # type: ignore[return-value]


def quiet_third_party_logs() -> None:
    """Keep lerobot's and datasets' per-episode logs and bars out of our progress output."""
    import logging
    import warnings

    os.environ.setdefault("HF_HUB_OFFLINE", "1")
    logging.getLogger("lerobot").setLevel(logging.WARNING)
    warnings.filterwarnings("ignore", category=DeprecationWarning)
    try:
        import datasets

        datasets.disable_progress_bars()
        datasets.logging.set_verbosity_error()
    except ImportError:  # pragma: no cover - datasets ships with lerobot[dataset]
        pass
