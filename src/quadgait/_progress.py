"""Progress bars (tqdm) for long builds, or nothing."""

from __future__ import annotations


class BranchProgress:
    """One tqdm bar per continued branch, showing points and apex speed; does nothing if not ``enabled``."""

    def __init__(self, enabled: bool):
        self.enabled = enabled
        self.bar = None

    def tick(self, label: str):
        """Open a bar for a branch starting on family ``label``; returns the engine's ``progress`` callback."""
        if not self.enabled:
            return None
        from tqdm.auto import tqdm  # imported here: tqdm costs start-up time and is only needed with a bar

        self.bar = tqdm(desc=f"branch from {label}", unit="pt", leave=False)

        def update(n, p):
            self.bar.update(1)
            self.bar.set_postfix(dx=f"{p:.3f}")

        return update

    def done(self):
        """Close the current bar."""
        if self.bar is not None:
            self.bar.close()
            self.bar = None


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
