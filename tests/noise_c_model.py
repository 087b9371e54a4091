"""An independent model of Perlin's noise.c (1985) as it computes: float32 with the +4096 offset.

Used only by the tests, as a second oracle beside :mod:`pyperlin_cl.reference`: noise.c adds
N = 4096 to each coordinate and truncates with (int), all in float32, so its fractions are
quantised to float32 steps near 4096 (about 5e-4); the reference uses floor() in float64.
"""

from __future__ import annotations

import numpy as np

f32 = np.float32
N = f32(4096)
BM = 255


def _setup(value: float):
    t = f32(value) + N
    b0 = int(t) & BM
    b1 = (b0 + 1) & BM
    r0 = f32(t - f32(int(t)))
    r1 = f32(r0 - f32(1.0))
    return b0, b1, r0, r1


def _s_curve(t):
    return f32(t * t * (f32(3.0) - f32(2.0) * t))


def _lerp(t, a, b):
    return f32(a + t * (b - a))


def noise1(tables, x: float) -> float:
    p = tables.perm + tables.perm
    g1 = [f32(v) for v in tables.g1 + tables.g1]
    bx0, bx1, rx0, rx1 = _setup(x)
    sx = _s_curve(rx0)
    return float(_lerp(sx, f32(rx0 * g1[p[bx0]]), f32(rx1 * g1[p[bx1]])))


def noise2(tables, x: float, y: float) -> float:
    p = tables.perm + tables.perm
    g2 = [tuple(f32(c) for c in v) for v in tables.g2 + tables.g2]
    bx0, bx1, rx0, rx1 = _setup(x)
    by0, by1, ry0, ry1 = _setup(y)
    i, j = p[bx0], p[bx1]
    b00, b10, b01, b11 = p[i + by0], p[j + by0], p[i + by1], p[j + by1]
    sx, sy = _s_curve(rx0), _s_curve(ry0)

    def at2(q, rx, ry):
        return f32(rx * q[0] + ry * q[1])

    a = _lerp(sx, at2(g2[b00], rx0, ry0), at2(g2[b10], rx1, ry0))
    b = _lerp(sx, at2(g2[b01], rx0, ry1), at2(g2[b11], rx1, ry1))
    return float(_lerp(sy, a, b))


def noise3(tables, x: float, y: float, z: float) -> float:
    p = tables.perm + tables.perm
    g3 = [tuple(f32(c) for c in v) for v in tables.g3 + tables.g3]
    bx0, bx1, rx0, rx1 = _setup(x)
    by0, by1, ry0, ry1 = _setup(y)
    bz0, bz1, rz0, rz1 = _setup(z)
    i, j = p[bx0], p[bx1]
    b00, b10, b01, b11 = p[i + by0], p[j + by0], p[i + by1], p[j + by1]
    t, sy, sz = _s_curve(rx0), _s_curve(ry0), _s_curve(rz0)

    def at3(q, rx, ry, rz):
        return f32(rx * q[0] + ry * q[1] + rz * q[2])

    a = _lerp(t, at3(g3[b00 + bz0], rx0, ry0, rz0), at3(g3[b10 + bz0], rx1, ry0, rz0))
    b = _lerp(t, at3(g3[b01 + bz0], rx0, ry1, rz0), at3(g3[b11 + bz0], rx1, ry1, rz0))
    c = _lerp(sy, a, b)
    a = _lerp(t, at3(g3[b00 + bz1], rx0, ry0, rz1), at3(g3[b10 + bz1], rx1, ry0, rz1))
    b = _lerp(t, at3(g3[b01 + bz1], rx0, ry1, rz1), at3(g3[b11 + bz1], rx1, ry1, rz1))
    d = _lerp(sy, a, b)
    return float(_lerp(sz, c, d))
