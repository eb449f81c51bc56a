"""Numeric kernels of the quadruped model. DO NOT EDIT: generated code.

Generator: python -m quadgait.model.codegen (src/quadgait/model/codegen.py)
SymPy version: 1.14.0
Derivation hash (sha256 of the code of derive.py and codegen.py, and LEGS): 2c4dd1707f318c9125e99b03482b5494440af002e850ed3de60d317f0d8ddd62
"""

import math

SYMPY_VERSION = '1.14.0'
DERIVATION_HASH = '2c4dd1707f318c9125e99b03482b5494440af002e850ed3de60d317f0d8ddd62'


def stance_force(y, sphi, cphi, sth, cth, d, k_leg, l0):
    """Stance leg: length l, spring force F, and its force (fx, fy) and torque tau on the torso."""
    _t0 = 1/cth
    _t1 = d*sphi + y
    _t2 = _t0*_t1
    _t3 = k_leg*(-_t2 + l0)
    return (
        _t2,
        _t3,
        -_t3*sth,
        _t3*cth,
        _t0*d*k_leg*(-_t1 + cth*l0)*(cphi*cth + sphi*sth),
    )


def stance_force_d(y, sphi, cphi, sth, cth, d, k_leg, l0):
    """Outputs of stance_force, then d(output)/d(y, phi, alpha) for each output in turn."""
    _t0 = 1/cth
    _t1 = d*sphi + y
    _t2 = _t0*_t1
    _t3 = k_leg*(-_t2 + l0)
    _t4 = _t3*sth
    _t5 = -_t4
    _t6 = _t3*cth
    _t7 = -_t1 + cth*l0
    _t8 = cphi*cth + sphi*sth
    _t9 = _t0*k_leg
    _t10 = _t9*d
    _t11 = _t10*_t8
    _t12 = cphi*d
    _t13 = cth**(-2)
    _t14 = _t1*_t13*sth
    _t15 = _t0*_t12 + _t14
    _t16 = -_t15*k_leg
    _t17 = k_leg*sth
    _t18 = l0*sth
    return (
        _t2,
        _t3,
        _t5,
        _t6,
        _t11*_t7,
        _t0,
        _t15,
        _t14,
        -_t9,
        _t16,
        -_t14*k_leg,
        _t9*sth,
        -_t16*sth - _t6,
        _t1*_t13*k_leg*sth**2 - _t6,
        -k_leg,
        _t16*cth + _t5,
        -_t17*_t2 - _t4,
        -_t11,
        _t11*(-_t12 - _t18) + _t13*_t17*_t7*_t8*d,
        -_t10*_t7*(cphi*sth - cth*sphi) - _t11*_t18 + _t13*_t7*_t8*d*k_leg*sth,
    )


def swing_acc(sphi, cphi, sth, cth, alpha, dphi, ddx, ddy, ddphi, d, omega2, l0):
    """Swing leg angular acceleration (m -> 0 limit) given the torso accelerations."""
    return (-alpha*l0*omega2 - cth*ddx - d*ddphi*(cphi*sth - cth*sphi) + d*dphi**2*(cphi*cth + sphi*sth) - ddphi*l0 - ddy*sth - sth)/l0


def swing_acc_d(sphi, cphi, sth, cth, alpha, dphi, ddx, ddy, ddphi, d, omega2, l0):
    """Outputs of swing_acc, then d(output)/d(phi, alpha, dphi, ddx, ddy, ddphi) for each output in turn."""
    _t0 = 1/l0
    _t1 = l0*omega2
    _t2 = d*(cphi*sth - cth*sphi)
    _t3 = dphi**2
    _t4 = cphi*cth + sphi*sth
    _t5 = cth*ddy + cth - ddx*sth
    _t6 = _t4*d
    return (
        _t0*(-_t1*alpha - _t2*ddphi + _t3*_t4*d - cth*ddx - ddphi*l0 - ddy*sth - sth),
        -_t0*_t5,
        _t0*(-_t1 - _t2*_t3 - _t5 - _t6*ddphi),
        2*_t0*_t6*dphi,
        -_t0*cth,
        -_t0*sth,
        _t0*(-_t2 - l0),
    )


def stance_acc(dx, y, dy, sphi, cphi, sth, cth, dphi, dalpha, ddx, ddy, ddphi, d):
    """Stance leg angular acceleration from the second derivative of the foot-fixed constraint."""
    _t0 = d*sphi
    _t1 = _t0 + y
    _t2 = cphi*d
    _t3 = dphi**2
    return -ddphi + (-cth*(cth*(-_t0*ddphi - _t2*_t3 + ddx) + sth*(-_t0*_t3 + _t2*ddphi + ddy)) - (2*dalpha + 2*dphi)*(_t1*sth*(dalpha + dphi)/cth + _t2*dphi + dy))/_t1


def stance_acc_d(dx, y, dy, sphi, cphi, sth, cth, dphi, dalpha, ddx, ddy, ddphi, d):
    """Outputs of stance_acc, then d(output)/d(dx, y, dy, phi, dphi, alpha, dalpha, ddx, ddy, ddphi) for each output in turn."""
    _t0 = d*sphi
    _t1 = _t0 + y
    _t2 = 1/_t1
    _t3 = 2*dphi
    _t4 = _t3 + 2*dalpha
    _t5 = cphi*d
    _t6 = dalpha + dphi
    _t7 = _t1*_t6
    _t8 = sth/cth
    _t9 = _t7*_t8
    _t10 = dphi**2
    _t11 = -_t0*_t10 + _t5*ddphi
    _t12 = _t11 + ddy
    _t13 = _t0*ddphi + _t10*_t5
    _t14 = -_t13 + ddx
    _t15 = _t12*sth + _t14*cth
    _t16 = -_t15*cth - _t4*(_t5*dphi + _t9 + dy)
    _t17 = _t6*_t8
    _t18 = _t16/_t1**2
    _t19 = -_t15*sth
    _t20 = cth**2
    _t21 = _t7*(1 + sth**2/_t20)
    _t22 = _t12*cth - _t14*sth
    _t23 = _t3*_t5
    _t24 = _t1*_t8
    _t25 = _t23 + 2*_t9 + 2*dy
    _t26 = _t2*cth
    return (
        _t16*_t2 - ddphi,
        0,
        -_t17*_t2*_t4 - _t18,
        -_t2*_t4,
        -_t18*_t5 + _t2*(-_t19 - _t4*(-_t0*dphi + _t17*_t5 + _t21) - cth*(-_t11*cth - _t13*sth + _t22)),
        _t2*(-_t25 - _t4*(_t24 + _t5) - cth*(-_t0*_t3*sth - _t23*cth)),
        _t2*(-_t19 - _t21*_t4 - _t22*cth),
        _t2*(-_t24*_t4 - _t25),
        -_t2*_t20,
        -_t26*sth,
        -_t26*(-_t0*cth + _t5*sth) - 1,
    )


def touchdown_rate(dx, y, dy, sphi, cphi, sth, cth, dphi, d):
    """Leg rate just after touchdown: the rate at which the foot is at rest."""
    _t0 = d*sphi
    _t1 = sth**2/cth**2
    _t2 = _t0*_t1
    _t3 = dphi*y
    _t4 = sth/cth
    return (-_t1*_t3 - _t2*dphi - _t3 - _t4*cphi*d*dphi - _t4*dy - dx)/(_t0 + _t1*y + _t2 + y)


def touchdown_rate_d(dx, y, dy, sphi, cphi, sth, cth, dphi, d):
    """Outputs of touchdown_rate, then d(output)/d(dx, y, dy, phi, dphi, alpha) for each output in turn."""
    _t0 = d*sphi
    _t1 = sth**2/cth**2
    _t2 = _t0*_t1 + _t1*y + y
    _t3 = _t0 + _t2
    _t4 = 1/_t3
    _t5 = dphi*y
    _t6 = 1/cth
    _t7 = _t6*sth
    _t8 = cphi*d
    _t9 = _t8*dphi
    _t10 = _t1*dphi
    _t11 = -_t0*_t10 - _t1*_t5 - _t5 - _t7*_t9 - _t7*dy - dx
    _t12 = _t1 + 1
    _t13 = _t11/_t3**2
    _t14 = _t7*(2*_t1 + 2)
    _t15 = _t0*_t14*dphi + _t12*_t9 + _t12*dy + _t14*_t5
    _t16 = _t0*_t14 + _t14*y
    return (
        _t11*_t4,
        -_t4,
        -_t12*_t13 + _t4*(-_t10 - dphi),
        -_t4*_t7,
        _t13*(-_t1*_t8 - _t16 - _t8) + _t4*(-_t10*_t8 - _t15 + _t6*d*dphi*sphi*sth),
        _t4*(-_t2 - _t7*_t8),
        -_t13*_t16 - _t15*_t4,
    )


def foot_height(y, sphi, cphi, sth, cth, d, l0):
    """Height of the foot of a leg at rest length (event condition)."""
    return -cth*l0 + d*sphi + y


def foot_height_d(y, sphi, cphi, sth, cth, d, l0):
    """Outputs of foot_height, then d(output)/d(y, phi, alpha) for each output in turn."""
    _t0 = l0*sth
    return (
        -cth*l0 + d*sphi + y,
        1,
        _t0 + cphi*d,
        _t0,
    )


def torso_energy(dx, dy, dphi, y, J):
    """Kinetic plus gravitational energy of the torso."""
    return (1/2)*J*dphi**2 + (1/2)*dx**2 + (1/2)*dy**2 + y
