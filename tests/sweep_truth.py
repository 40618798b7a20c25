"""What a sweep point must equal: its own gt.simulate (shared by the sweep tests)."""

import gravturn as gt


def sweep_message(tr):
    """simulate's message of a point as a sweep carries it: the stop message (none at
    burn-out), then the warnings, each as ``warning: ...``."""
    message = "" if tr.status is gt.Status.BURNOUT else tr.message
    if tr.warnings:
        w = "; ".join(f"warning: {x}" for x in tr.warnings)
        message = f"{message}; {w}" if message else w
    return message
