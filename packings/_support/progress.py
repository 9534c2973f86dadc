"""The toolkit's one progress bar: tqdm on stderr, shown only where someone watches."""

from __future__ import annotations

import sys


def progress_bar(*, progress: bool | None = None, leave: bool = False, **kwargs):
    """A tqdm bar on stderr, shown when ``progress`` (None: when stderr is a terminal).

    The plain text bar (``tqdm.std``), never the notebook widget that ``tqdm.auto``
    picks inside a kernel, which warns where ipywidgets is missing. Transient by default
    (``leave=False``): the commands print their own one-line result.

    Parameters
    ----------
    progress : bool, optional
        Show the bar; None shows it when stderr is a terminal.
    leave : bool
        Keep the finished bar on screen.
    **kwargs
        Passed to :class:`tqdm.std.tqdm` (``total``, ``desc``, ``unit``, ...).
    """
    from tqdm.std import tqdm

    if progress is None:
        progress = sys.stderr.isatty()
    return tqdm(disable=not progress, leave=leave, **kwargs)
