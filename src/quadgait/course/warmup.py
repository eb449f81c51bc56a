"""What fills a grading sandbox's caches: ``python -m quadgait.course.warmup`` (run by :func:`.sandbox.warm_caches`).

It compiles the kernels every assignment uses into numba's cache, builds
the default atlas and those of the bodies in ``$QUADGAIT_WARM_BODIES`` (a
JSON list of ``Params`` fields) into the atlas cache, and has matplotlib
write its font list, each where the environment says (``NUMBA_CACHE_DIR``,
``QUADGAIT_CACHE``, ``MPLCONFIGDIR``).
"""

from __future__ import annotations

import importlib
import io
import json
import os


def main() -> None:
    import quadgait as qg  # start-up: everything below is what the warm-up is for
    from quadgait.engine.corrector import correct  # start-up: as above
    from quadgait.gaits.problems import GaitProblem  # start-up: as above

    plt = importlib.import_module("matplotlib.pyplot")  # its font list (the figures' module is imported by name)
    plt.figure()
    plt.plot([0, 1])
    plt.savefig(io.BytesIO())
    plt.close("all")
    qg.cached_atlas()
    z = qg.find_pronking(2.0)
    qg.residual_and_jacobian(z)
    qg.jacobian(z)
    qg.floquet(z)
    qg.clearance(z)
    qg.hopping_in_place(1.3)
    qg.simulate(z)
    qg.simulate(z, samples=800)
    qg.replay(z)
    prob = GaitProblem(symmetry="both")
    u0 = prob.reduce(z)
    qg.continuation(prob, u0, prob.forward_tangent(u0), qg.ContinuationOptions(p_max=3.0))
    correct(prob.evaluate, u0, prob.forward_tangent(u0))
    qg.build_atlas(qg.Params(lb=0.45, kr=qg.balanced_kr(0.45)), progress=False)
    for body in json.loads(os.environ.get("QUADGAIT_WARM_BODIES", "[]")):  # atlases the assignments hand out
        qg.cached_atlas(qg.Params(**body))


if __name__ == "__main__":
    main()
