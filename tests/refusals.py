"""The one check of a refusal in the tests: a one-line gravturn InputError naming ``field``
(and, where given, saying each of ``phrases``)."""

from __future__ import annotations

import pytest

from gravturn.errors import InputError


def assert_refused(call, field: str, *phrases: str) -> InputError:
    """``call()`` raises a one-line :class:`~gravturn.errors.InputError` naming ``field`` and
    containing every phrase; returns it."""
    with pytest.raises(InputError) as e:
        call()
    text = str(e.value)
    assert e.value.field == field and "\n" not in text, text
    for p in phrases:
        assert p in text, (p, text)
    return e.value
