"""A griffe extension for the API pages: Sphinx roles in docstrings become code spans.

gravturn's numpydoc docstrings cite other objects with Sphinx roles (:class:`Case`,
:func:`gravturn.simulate`, ...).  mkdocstrings does not interpret them and would print the role
names literally; this turns each into a plain code span, `Case`.
"""

from __future__ import annotations

import re
from typing import Any

from griffe import Extension

_ROLE = re.compile(r":(?:py:)?(?:func|class|meth|mod|data|attr|exc|obj|const):`~?([^`]+)`")


class SphinxRoles(Extension):
    """Replace ``:role:`target``` by ```target``` in every docstring."""

    def on_instance(self, *, obj: Any, **kwargs: Any) -> None:
        doc = getattr(obj, "docstring", None)
        if doc is not None and doc.value:
            doc.value = _ROLE.sub(r"`\1`", doc.value)
