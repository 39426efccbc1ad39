#!/usr/bin/env python3
"""The coefficients of engine/sincos.cpp's polynomials: weighted minimax approximations by a
Remez exchange in 60-digit arithmetic (needs python3-mpmath; about 30 s).

sin r = r + r z P(z) and cos r = 1 - z/2 + z^2 Q(z) with z = r^2 on |r| <= pi/4 (a hair more,
for the rounding of the reduction). The error to minimise is that of sin and cos relative to
their value: z (P - f) r / sin r and z^2 (Q - g) / cos r, with f, g the exact quotients.
Prints each coefficient as a C hexadecimal double and the largest relative error.
"""
import mpmath as mp

mp.mp.dps = 60
R = mp.pi / 4 * (1 + mp.mpf("1e-6"))
Z = R * R


def remez(f, w, n, a, b, iterations=30, grid=4000):
    """Coefficients c_0..c_{n-1} minimising max |w(z) (sum c_j z^j - f(z))| on [a, b]."""
    m = n + 1
    points = [(a + b) / 2 - (b - a) / 2 * mp.cos(mp.pi * i / (m - 1)) for i in range(m)]
    for _ in range(iterations):
        A = mp.matrix(m, m)
        y = mp.matrix(m, 1)
        for i, z in enumerate(points):
            for j in range(n):
                A[i, j] = z**j
            A[i, n] = (-1) ** i / w(z)
            y[i] = f(z)
        sol = mp.lu_solve(A, y)
        c = [sol[j] for j in range(n)]

        def err(z):
            return w(z) * (sum(c[j] * z**j for j in range(n)) - f(z))

        zs = [a + (b - a) * i / grid for i in range(grid + 1)]
        vals = [err(z) for z in zs]
        turns = [0] + [i for i in range(1, grid)
                       if (vals[i] - vals[i - 1]) * (vals[i + 1] - vals[i]) <= 0] + [grid]
        alternating = []
        for i in turns:  # one extremum per run of equal sign: the largest
            if alternating and mp.sign(alternating[-1][1]) == mp.sign(vals[i]):
                if abs(vals[i]) > abs(alternating[-1][1]):
                    alternating[-1] = (zs[i], vals[i])
            else:
                alternating.append((zs[i], vals[i]))
        while len(alternating) > m:
            alternating.pop(0 if abs(alternating[0][1]) < abs(alternating[-1][1]) else -1)
        if len(alternating) < m:
            break
        points = [z for z, _ in alternating]
        largest = max(abs(v) for v in vals)
    return c, largest


def sin_quotient(z):
    r = mp.sqrt(z)
    return (mp.sin(r) - r) / r**3


def sin_weight(z):
    r = mp.sqrt(z)
    return z * r / mp.sin(r)


def cos_quotient(z):
    r = mp.sqrt(z)
    return (mp.cos(r) - 1 + z / 2) / (z * z)


def cos_weight(z):
    return z * z / mp.cos(mp.sqrt(z))


if __name__ == "__main__":
    low = Z * mp.mpf("1e-6")  # the weights vanish at 0, and so does the error
    for name, f, w in (("P (sin)", sin_quotient, sin_weight), ("Q (cos)", cos_quotient, cos_weight)):
        c, largest = remez(f, w, 6, low, Z)
        print(f"{name}: relative error {mp.nstr(largest, 3)}")
        for x in c:
            print("  ", float(x).hex())
