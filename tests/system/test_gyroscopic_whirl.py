"""The gyroscopic term of each shaft against the closed-form rotor, on a pair with z1 ≠ z2 and unequal shafts.

A disc spinning at ω_s on an elastic shaft: the gyroscopic moment splits each bending pair of the non-rotating
shaft into a forward whirl, which turns in the sense of the spin and stiffens (its frequency rises with speed),
and a backward whirl, which turns against it and softens (Jeffcott/Stodola; e.g. Genta, Dynamics of Rotating
Systems, ch. 4: ω² I_d − ω ω_s I_p − k_t = 0 for a disc on a tilt spring, so the forward root grows with ω_s).
The wheel spins at −z1/z2 of the pinion (an external pair), so its forward whirl turns the other way. Here the
shafts of the built-in ``example`` case (z 23/57, Ø45/Ø60 bores) are uncoupled (mesh stiffness 0) and spun fast:
in every split pair of each shaft the higher mode must whirl with that shaft's own spin.
"""
import numpy as np
import pytest
import scipy.linalg as sla

from helixdyn.case import load_case
from helixdyn.pipeline import system_model

SPEEDS = (3000.0, 3300.0)  # pinion speeds [rad/s]: a clear split of the bending pairs, and a step up from it


def _modes(M, K, G, speed):
    """Damped-free modes of M q'' + Ω G q' + K q = 0 (first-order form): frequencies [rad/s] > 0, shapes."""
    n = M.shape[0]
    A = np.block([[np.zeros((n, n)), np.eye(n)], [-np.linalg.solve(M, K), -np.linalg.solve(M, speed * G)]])
    lam, vec = sla.eig(A)
    keep = lam.imag > 1.0
    return lam[keep].imag, vec[:n, keep]


@pytest.fixture(scope="module")
def whirl():
    case = load_case("example")
    model = system_model(case)
    model.mesh.element.stiffness = 0.0  # the shafts alone
    mats = model.assemble()
    free = model.free
    M, K, G = (a.toarray()[np.ix_(free, free)] for a in (mats.M, mats.K, mats.G))
    return case, model, free, [_modes(M, K, G, speed) for speed in SPEEDS]


def _shaft_modes(model, free, shapes, shaft):
    """Per mode: the share of the lateral motion on `shaft` and the whirl sense there (+1: counter-clockwise seen
    from +z, i.e. turning from +x to +y)."""
    index = np.flatnonzero(free)
    full = np.zeros((6 * len(model.nodes), shapes.shape[1]), complex)
    full[index] = shapes
    nodes = [nd.index for nd in model.nodes if nd.shaft == shaft]
    x, y = full[[6 * i for i in nodes]], full[[6 * i + 1 for i in nodes]]
    lateral = (abs(full[0::6]) ** 2 + abs(full[1::6]) ** 2).sum(axis=0)
    share = (abs(x) ** 2 + abs(y) ** 2).sum(axis=0) / lateral
    # x = Re(u_x e^{iωt}), y = Re(u_y e^{iωt}): the sense of rotation is the sign of Im(u_x conj(u_y))
    sense = np.sign(np.sum((x * np.conj(y)).imag, axis=0))
    return share, sense


def test_wheel_spins_against_the_pinion_at_the_tooth_ratio(whirl):
    case, model, *_ = whirl
    ratio = {s.name: s.speed_ratio for s in model.shafts}
    assert ratio["shaft1"] == pytest.approx(1.0) and ratio["shaft2"] == pytest.approx(-23 / 57, rel=1e-12)


@pytest.mark.parametrize(("shaft", "spin"), [("shaft1", +1), ("shaft2", -1)])
def test_forward_whirl_turns_with_each_shafts_spin_and_stiffens(whirl, shaft, spin):
    """Every mode of the shaft whose frequency moves with the speed: rising ⇔ whirling with the spin."""
    case, model, free, ((f1, u1), (f2, u2)) = whirl
    share, sense = _shaft_modes(model, free, u1, shaft)
    mac = abs(u1.conj().T @ u2) ** 2 / np.outer((abs(u1) ** 2).sum(0), (abs(u2) ** 2).sum(0))
    checked = 0
    for k in np.flatnonzero(share > 0.99):
        j = int(np.argmax(mac[k]))
        change = (f2[j] - f1[k]) / f1[k]
        if mac[k, j] < 0.9 or abs(change) < 1e-4 or f1[k] > 2 * np.pi * 5000:
            continue
        checked += 1
        assert np.sign(change) == sense[k] * spin, (
            f"{shaft}: the mode at {f1[k] / 2 / np.pi:.0f} Hz whirls {'with' if sense[k] == spin else 'against'} "
            f"the spin but its frequency {'rises' if change > 0 else 'falls'} with the speed")
    assert checked >= 4, f"only {checked} speed-dependent modes below 5 kHz found on {shaft}"
