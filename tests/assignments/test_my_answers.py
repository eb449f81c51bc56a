"""Run your answers to the course assignments (chapter 11) through the checkers.

Create ``tests/assignments/answers.py`` defining any of ``T_hop``,
``t_stance``, ``E_pronk``, ``classify``, ``duty_BG``, ``fold_speed``,
``junction_A``, ``clearance_8``, ``n_secant``, ``kr_balanced``; each one that exists is checked.
Without an answers file the tests are skipped.
"""

import importlib.util
from pathlib import Path

import pytest

import quadgait.assignments as qa

ANSWERS = Path(__file__).with_name("answers.py")
CHECKS = {
    "T_hop": qa.check_hopping_period,
    "t_stance": qa.check_stance_time,
    "E_pronk": qa.check_pronking_energy,
    "classify": qa.check_classifier,
    "duty_BG": qa.check_duty_factor,
    "fold_speed": qa.check_fold_speed,
    "junction_A": qa.check_junction_a,
    "clearance_8": qa.check_clearance,
    "n_secant": qa.check_secant_points,
    "kr_balanced": qa.check_balanced_kr,
}


def _answers():
    if not ANSWERS.exists():
        return None
    spec = importlib.util.spec_from_file_location("answers", ANSWERS)
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


@pytest.mark.parametrize("name", sorted(CHECKS))
def test_answer(name):
    mod = _answers()
    if mod is None:
        pytest.skip(f"no {ANSWERS.name}: write your answers there (see chapter 11)")
    if not hasattr(mod, name):
        pytest.skip(f"{name} not answered yet")
    print(CHECKS[name](getattr(mod, name)))
