"""Signal transmissibility in marginally jammed disk packings: the application layer.

The toolkit has three layers, each importing only the ones below it:
:mod:`packings` (packings, contacts, counting, C), :mod:`transfer` (the cut, free
modes, the pessimistic basis, the strip product) and :mod:`theory` (the
projection function, the elastic reference, signal capacity). This package uses
all three: the ``transmissibility`` command line (:mod:`transmissibility.cli`),
the end-to-end demo (:mod:`transmissibility.demo`) and ensemble studies on
dask.distributed (:mod:`transmissibility.study`).
"""

from importlib.metadata import PackageNotFoundError, version

try:
    __version__ = version("transmissibility")
except PackageNotFoundError:  # running from a source tree that was never installed
    __version__ = "0+unknown"

__all__ = ["__version__"]
