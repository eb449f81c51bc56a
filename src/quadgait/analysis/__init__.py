"""What the gaits are like: Floquet stability, admissibility, ground clearance, the causes of special points.

Owns the Floquet multipliers and located stability changes
(:mod:`.stability`) and those of period-two gaits (:mod:`.period_two`), how
physical a family is (:mod:`.admissible`), where the swinging feet go
(:mod:`.ground`) and the explanation of every special point of the
branches (:mod:`.special`).

May import: :mod:`quadgait.gaits`, :mod:`quadgait.stride`,
:mod:`quadgait.engine`, :mod:`quadgait.model` and the package's helpers.
"""
