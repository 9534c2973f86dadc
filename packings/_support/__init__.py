"""Private utilities every layer of the toolkit shares: not part of the public API.

``lazy`` (lazy package namespaces), ``progress`` (the one progress bar), ``style``
(the house style of every figure) and ``validation`` (the checks every file reader
makes, worded once).
"""
