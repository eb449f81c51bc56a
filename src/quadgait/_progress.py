"""Progress bars (tqdm) for long builds, or nothing."""

from __future__ import annotations

import functools


class BranchProgress:
    """One tqdm bar per continued branch, showing points and apex speed; does nothing if not ``enabled``.

    It is the ``progress(label, n, p)`` callback of :mod:`.primaries` (called after each accepted point of a
    branch on family ``label``, with its ``n`` points so far and the apex speed ``p``): a new bar opens when the
    label changes or a new run starts (``n`` does not grow); :meth:`done` closes it.
    """

    def __init__(self, enabled: bool):
        self.enabled = enabled
        self.bar = None
        self.label, self.n = None, 0

    def __call__(self, label: str, n: int, p: float):
        if not self.enabled:
            return
        if self.bar is None or label != self.label or n <= self.n:
            self.done()
            from tqdm.auto import tqdm  # imported here: tqdm costs start-up time and is only needed with a bar

            self.bar = tqdm(desc=f"branch from {label}", unit="pt", leave=False)
        self.label, self.n = label, n
        self.bar.update(1)
        self.bar.set_postfix(dx=f"{p:.3f}")

    def tick(self, label: str):
        """The engine's ``progress(n, p)`` callback for a branch on family ``label`` (``None`` if not enabled)."""
        return functools.partial(self, label) if self.enabled else None

    def done(self):
        """Close the current bar."""
        if self.bar is not None:
            self.bar.close()
            self.bar = None
        self.label, self.n = None, 0


def iterate(items, enabled: bool, **kw):
    """``items`` wrapped in a tqdm bar when ``enabled`` (``kw`` go to tqdm), else unchanged."""
    if not enabled:
        return items
    from tqdm.auto import tqdm  # imported here: tqdm costs start-up time and is only needed with a bar

    return tqdm(items, **kw)


def counter(enabled: bool, **kw):
    """A tqdm bar to ``update(n)`` by hand when ``enabled`` (``kw`` go to tqdm), else one that does nothing."""
    if not enabled:
        return _NoBar()
    from tqdm.auto import tqdm  # imported here: tqdm costs start-up time and is only needed with a bar

    return tqdm(**kw)


class _NoBar:
    def update(self, n=1):
        pass

    def set_postfix_str(self, s):
        pass

    def close(self):
        pass


__all__ = ["BranchProgress", "counter", "iterate"]
