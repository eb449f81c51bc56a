"""Studies over bodies: body maps over a grid of bodies, their Zarr store, junction paths.

Owns the morphology sweep and body maps (:mod:`.morphology`:
:func:`~quadgait.maps.morphology.body_map`) and what a map keeps per body
and the store it is written to (:mod:`.store`: :func:`~quadgait.open_map`).

May import: :mod:`quadgait.atlas` and everything below it (not the
figures: :mod:`quadgait.figures.mapplots` draws maps).
"""
