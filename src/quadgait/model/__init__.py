"""The model: what the quadruped is and the equations of its motion.

Owns the body's parameters (:mod:`.params`), where everything sits in ``Z``
and in the state (:mod:`.layout`), the SymPy derivation (:mod:`.derive`),
the code generated from it (:mod:`.codegen` writes ``_generated.py``), the
compiled right-hand sides, reset and energy (:mod:`.dynamics`) and where
the joints and feet are (:mod:`.kinematics`).

May import: the package's helpers (``quadgait._checks``, ``_files``,
``_kernel_cache``) only. Everything else of the package builds on it.
"""
