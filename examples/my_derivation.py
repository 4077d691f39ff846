"""A 2-DOF derivation in sympy, in its author's own names, for `urdfdyn check --formula`.

    urdfdyn check urdf/planar_2dof.urdf --formula examples/my_derivation.py

SYMBOLS maps these names to urdfdyn's (q1, dq1, m1, l1, r1, I1, g). One slip is left in:
link 1's own inertia term is written into M_22 instead of M_11.
"""

import sympy as sp

th1, th2, w1, w2 = sp.symbols("theta1 theta2 omega1 omega2")
m1, m2, a1, a2, c1, c2, J1, J2, g = sp.symbols("m1 m2 a1 a2 c1 c2 J1 J2 g")
SYMBOLS = {"theta1": "q1", "theta2": "q2", "omega1": "dq1", "omega2": "dq2",
           "a1": "l1", "a2": "l2", "c1": "r1", "c2": "r2", "J1": "I1", "J2": "I2"}

h = m2 * a1 * c2 * sp.cos(th2)
M = sp.Matrix([[J1 + J2 + m2 * (a1**2 + c2**2) + 2 * h, J2 + m2 * c2**2 + h],
               [J2 + m2 * c2**2 + h, J2 + m2 * c2**2 + m1 * c1**2]])
Cdq = m2 * a1 * c2 * sp.sin(th2) * sp.Matrix([-2 * w1 * w2 - w2**2, w1**2])
G = g * sp.Matrix([(m1 * c1 + m2 * a1) * sp.cos(th1) + m2 * c2 * sp.cos(th1 + th2),
                   m2 * c2 * sp.cos(th1 + th2)])
