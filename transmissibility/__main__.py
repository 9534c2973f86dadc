"""``python -m transmissibility``: the command line."""

from .cli import console

console()
