"""The "did you mean" of an unknown key: the known keys closest to a
misspelled one (:mod:`difflib`), for the messages of scenario, sweep-spec and
vary errors."""

from __future__ import annotations

import difflib
from collections.abc import Iterable

__all__ = ["did_you_mean"]

#: How close (difflib's ratio, 0..1, ignoring case) a known key must be to be
#: suggested; for keys of up to 3 characters, where one wrong character
#: already halves the ratio ("r3" against "r1"), :data:`SHORT_CUTOFF`.
CUTOFF, SHORT_CUTOFF = 0.6, 0.5


def did_you_mean(key: str, known: Iterable[str], prefix: str = "") -> str:
    """``"; did you mean 'observer.r1'?"`` for the known keys closest to
    ``key`` (at most three, each written after ``prefix``, e.g.
    ``"observer."``), or ``""`` when none is close.

    Parameters
    ----------
    key : str
        What was written.
    known : iterable of str
        What could have been meant.
    prefix : str, optional
        Written before each suggestion.

    Returns
    -------
    str
        The suggestion, to append to an error message.
    """
    by_folded: dict[str, str] = {}
    for k in map(str, known):
        by_folded.setdefault(k.casefold(), k)
    word = str(key).casefold()
    cutoff = SHORT_CUTOFF if len(word) <= 3 else CUTOFF
    close = difflib.get_close_matches(word, list(by_folded), n=3, cutoff=cutoff)
    if not close:
        return ""
    names = [f"'{prefix}{by_folded[k]}'" for k in close]
    listed = names[0] if len(names) == 1 else f"{', '.join(names[:-1])} or {names[-1]}"
    return f"; did you mean {listed}?"
