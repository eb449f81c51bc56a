"""Numeric kernels of the quadruped model. DO NOT EDIT: generated code.

Generator: python -m quadgait.codegen (src/quadgait/codegen.py)
SymPy version: 1.14.0
Derivation hash (sha256 of derive.py, codegen.py, params.py): d585b73131c27355a7b1ebbbbc06ae93a984004810f5eefd09e81bdb88f95dd5
"""

import math

SYMPY_VERSION = '1.14.0'
DERIVATION_HASH = 'd585b73131c27355a7b1ebbbbc06ae93a984004810f5eefd09e81bdb88f95dd5'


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
    _t1 = sth**2/cth**2
    _t2 = _t0*_t1
    _t3 = ddphi*y
    _t4 = 2*dy
    _t5 = _t4*dalpha
    _t6 = _t4*dphi
    _t7 = dphi**2
    _t8 = cphi*d
    _t9 = _t7*_t8
    _t10 = 1/cth
    _t11 = _t10*sth
    _t12 = 2*_t8*dalpha*dphi
    _t13 = 2*(dalpha + dphi)**2
    _t14 = _t13*y
    _t15 = sth**3/cth**3
    return (-_t0*_t11*_t13 - _t0*_t13*_t15 - _t1*_t12 - _t1*_t3 - _t1*_t5 - _t1*_t6 - 2*_t1*_t9 + _t10*_t7*d*sphi*sth - _t11*_t14 - _t11*_t8*ddphi - _t11*ddy - _t12 - _t14*_t15 - _t2*ddphi - _t3 - _t5 - _t6 - _t9 - ddx)/(_t0 + _t1*y + _t2 + y)


def stance_acc_d(dx, y, dy, sphi, cphi, sth, cth, dphi, dalpha, ddx, ddy, ddphi, d):
    """Outputs of stance_acc, then d(output)/d(dx, y, dy, phi, dphi, alpha, dalpha, ddx, ddy, ddphi) for each output in turn."""
    _t0 = d*sphi
    _t1 = cth**(-2)
    _t2 = sth**2
    _t3 = _t1*_t2
    _t4 = _t3*y
    _t5 = _t0*_t3 + _t4 + y
    _t6 = _t0 + _t5
    _t7 = 1/_t6
    _t8 = ddphi*y
    _t9 = 2*dalpha
    _t10 = _t9*dy
    _t11 = 2*dphi
    _t12 = _t11*dy
    _t13 = dphi**2
    _t14 = cphi*d
    _t15 = _t13*_t14
    _t16 = 1/cth
    _t17 = _t16*sth
    _t18 = _t14*_t9
    _t19 = _t18*dphi
    _t20 = _t14*ddphi
    _t21 = _t3*ddphi
    _t22 = (dalpha + dphi)**2
    _t23 = 2*_t22
    _t24 = _t17*_t23
    _t25 = _t3*_t9
    _t26 = _t14*_t25
    _t27 = 2*_t3
    _t28 = sth**3/cth**3
    _t29 = _t23*_t28
    _t30 = -_t0*_t21 - _t0*_t24 - _t0*_t29 - _t10*_t3 - _t10 - _t12*_t3 - _t12 + _t13*_t16*d*sphi*sth - _t15*_t27 - _t15 - _t17*_t20 - _t17*ddy - _t19 - _t24*y - _t26*dphi - _t29*y - _t3*_t8 - _t8 - ddx
    _t31 = _t3 + 1
    _t32 = _t30/_t6**2
    _t33 = _t11*_t3
    _t34 = _t11 + _t9
    _t35 = _t14*_t3
    _t36 = _t17*(_t27 + 2)
    _t37 = _t0*_t36 + _t36*y
    _t38 = _t23*_t31
    _t39 = 3*_t3 + 3
    _t40 = _t0*_t22*_t27*_t39 + _t0*_t36*ddphi + _t0*_t38 + _t10*_t36 + _t12*_t36 - _t13*_t31*d*sphi + 2*_t15*_t36 + _t19*_t36 + _t20*_t31 + _t23*_t39*_t4 + _t31*ddy + _t36*_t8 + _t38*y
    _t41 = 2*dy
    _t42 = 2*_t34
    _t43 = _t42*y
    _t44 = _t0*_t42
    _t45 = _t11*_t14 + _t17*_t43 + _t17*_t44 + _t28*_t43 + _t28*_t44 + _t3*_t41 + _t41
    return (
        _t30*_t7,
        0,
        -_t31*_t32 + _t7*(-_t21 - _t24 - _t29 - ddphi),
        _t7*(-_t25 - _t33 - _t34),
        _t32*(-_t14 - _t35 - _t37) + _t7*(2*_t1*_t13*_t2*d*sphi + 2*_t1*_t2*d*dalpha*dphi*sphi + _t13*_t16*cphi*d*sth + _t13*d*sphi - _t14*_t21 - _t14*_t24 - _t14*_t29 + _t16*d*ddphi*sphi*sth - _t40 + 2*d*dalpha*dphi*sphi),
        _t7*(2*_t16*d*dphi*sphi*sth - _t18 - _t26 - 4*_t35*dphi - _t45),
        -_t32*_t37 - _t40*_t7,
        _t7*(-_t14*_t33 - _t45),
        -_t7,
        -_t17*_t7,
        _t7*(-_t14*_t17 - _t5),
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
