__version__ = "0.2.0"

#: The version of what the package computes. Cached atlases, junction paths, sweep stores and the shipped body
#: map are stamped with it (:func:`quadgait.atlas.core.build_id`) and go stale only when it changes. Bump it by hand,
#: in the commit that changes a computed value, and rewrite the golden atlas (``make golden``); the test
#: ``tests/test_golden.py`` fails when the default atlas differs from the golden one and this number does not.
#: A change that computes the same values (a rename, a refactoring, documentation) leaves it alone, and so
#: needs no ``make map``.
ALGORITHM = 3
