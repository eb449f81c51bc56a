"""Figures: the quadruped drawn, branch diagrams, footfalls, body-map plots, the interactive atlas.

Owns the drawing and animation of the quadruped (:mod:`.drawing`), the
book's figures and colours (:mod:`.plotting`), where a figure's words go
so that they cover no data (:mod:`.layout`), figures of body maps
(:mod:`.mapplots`) and the interactive atlas (:mod:`.explorer`). Needs the
``figures`` extra (matplotlib).

May import: :mod:`quadgait.gaits`, :mod:`quadgait.stride`,
:mod:`quadgait.model` and the package's helpers (a figure is drawn from
what it is given: an atlas, a map).
"""
