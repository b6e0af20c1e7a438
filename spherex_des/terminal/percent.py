"""A fraction as a percentage that never rounds to a whole or to nothing it is not (pure)."""

from __future__ import annotations

#: The most decimals a percentage is given before it is left as rounded.
MAX_DIGITS = 6


def percent_text(fraction: float, digits: int = 1) -> str:
    """``fraction`` (0..1) as a percentage with ``digits`` decimals, more where they would hide a gap.

    A fraction short of 1 is never printed as ``100.0`` (nor one above 0 as ``0.0``): the decimals grow, up to
    :data:`MAX_DIGITS` (or ``digits`` if more), until the figure differs from the whole, so 0.99998 reads
    ``99.998`` and a run that stopped with 2 cells unmapped does not claim it mapped all of them.  No ``%`` sign
    (callers add it).

    Parameters
    ----------
    fraction : float
        The fraction, 1 for all of it.
    digits : int
        Decimals of the percentage when they do not hide a gap.
    """
    pct = 100.0 * fraction
    d = digits
    text = f"{pct:.{d}f}"
    while d < MAX_DIGITS and ((float(text) == 100.0 and fraction < 1.0) or (float(text) == 0.0 and fraction > 0.0)):
        d += 1
        text = f"{pct:.{d}f}"
    return text
