"""The exact cylinder-in-strain solution is checked against the Stokes equations by finite
differences, so that neither solver is verified against a wrong formula."""
import numpy as np

from fdm import exact


def fd_check(eps=0.5, a=0.05, eta=1.0, h=1e-4):
    rng = np.random.default_rng(1)
    r = rng.uniform(1.5 * a, 6 * a, 20)
    th = rng.uniform(0, 2 * np.pi, 20)
    x, y = r * np.cos(th), r * np.sin(th)

    def U(x, y):
        return np.array(exact.velocity(x, y, eps, a))

    lap = (U(x + h, y) + U(x - h, y) + U(x, y + h) + U(x, y - h) - 4 * U(x, y)) / h**2
    gp = np.array([(exact.pressure(x + h, y, eps, a, eta) - exact.pressure(x - h, y, eps, a, eta)) / (2 * h),
                   (exact.pressure(x, y + h, eps, a, eta) - exact.pressure(x, y - h, eps, a, eta)) / (2 * h)])
    div = ((U(x + h, y)[0] - U(x - h, y)[0]) + (U(x, y + h)[1] - U(x, y - h)[1])) / (2 * h)
    return eta * lap - gp, div


def test_exact_solution_satisfies_stokes():
    mom, div = fd_check()
    scale = 0.5 / 0.05  # eps / a: size of second derivatives near the cylinder
    assert np.abs(mom).max() < 1e-4 * scale
    assert np.abs(div).max() < 1e-6


def test_exact_solution_boundary_values():
    th = np.linspace(0, 2 * np.pi, 50)
    u, v = exact.velocity(0.05 * np.cos(th), 0.05 * np.sin(th))
    assert np.abs(u).max() < 1e-14 and np.abs(v).max() < 1e-14
    u, v = exact.velocity(np.array([1e3]), np.array([2e3]))  # far field u -> eps x, v -> -eps y
    assert abs(u[0] - 500) < 1e-3 and abs(v[0] + 1000) < 1e-3


def test_stresslet_from_traction_integral():
    """S = int t x ds with t = sigma.n of the exact solution, by quadrature on a circle."""
    a, eps, eta, h = 0.05, 0.5, 1.0, 1e-7
    th = np.linspace(0, 2 * np.pi, 400, endpoint=False)
    rr = a * (1 + 1e-9)
    x, y = rr * np.cos(th), rr * np.sin(th)
    n = np.stack([np.cos(th), np.sin(th)])

    def grad(x, y):
        g = np.empty((2, 2, x.size))
        for j, (dx, dy) in enumerate([(h, 0), (0, h)]):
            up = np.array(exact.velocity(x + dx, y + dy, eps, a))
            um = np.array(exact.velocity(x - dx, y - dy, eps, a))
            g[:, j] = (up - um) / (2 * h)
        return g

    G = grad(x + 1e-6 * n[0], y + 1e-6 * n[1])
    D = 0.5 * (G + G.transpose(1, 0, 2))
    p = exact.pressure(x, y, eps, a, eta)
    sig = -p * np.eye(2)[:, :, None] + 2 * eta * D
    t = np.einsum("ijk,jk->ik", sig, n)
    S = np.einsum("ik,jk->ij", t, np.stack([x, y])) * (2 * np.pi * a / th.size)
    assert np.allclose(S, exact.stresslet(eps, a, eta), rtol=1e-3, atol=1e-7)
