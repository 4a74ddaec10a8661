"""The full-scale ships' parameters are their sources' tables: each value typed here again, as the
source prints it and apart from the variable tables, is compared with the FMU's default.

The FMUs and the references in tests/reference/ both read their coefficients from
modelDescription/<Model>.toml, so their agreement cannot show a mistyped coefficient; this test can.

- Mariner: Chislett and Strom-Tejsen (1965), as Fossen's Handbook of Marine Craft Hydrodynamics and
  Motion Control (2011, 2021) and his Marine Systems Simulator (MSS, CRAFT/SHIP/models/mariner.m)
  print it: the hydrodynamic coefficients times 1e-5, the steering gear of mariner.m.
- Container ship: Son and Nomoto (1982) as MSS carries it in CRAFT/SHIP/models/container.m (the
  same table as CRAFT/SHIP/models/shipModels/dataContainer.m), under the names used there.
"""

from __future__ import annotations

import math

import pytest

from vesselfmu.variables import parameter_defaults

DEG = math.pi / 180.0
RPM = 2.0 * math.pi / 60.0

# The Mariner's table, times 1e-5, in the order of its three columns.
MARINER_TIMES_1E5 = {
    "m": 798, "Iz": 39.2,
    "Xudot": -42, "Xu": -184, "Xuu": -110, "Xuuu": -215, "Xvv": -899, "Xrr": 18, "Xdd": -95, "Xudd": -190,
    "Xrv": 798, "Xvd": 93, "Xuvd": 93,
    "Yvdot": -748, "Yrdot": -9.354, "Yv": -1160, "Yr": -499, "Yvvv": -8078, "Yvvr": 15356, "Yvu": -1160,
    "Yru": -499, "Yd": 278, "Yddd": -90, "Yud": 556, "Yuud": 278, "Yvdd": -4, "Yvvd": 1190, "Y0": -4, "Y0u": -8,
    "Y0uu": -4,
    "Nvdot": 4.646, "Nrdot": -43.8, "Nv": -264, "Nr": -166, "Nvvv": 1636, "Nvvr": -5483, "Nvu": -264,
    "Nru": -166, "Nd": -139, "Nddd": 45, "Nud": -278, "Nuud": -139, "Nvdd": 13, "Nvvd": -489, "N0": 3,
    "N0u": 6, "N0uu": 3,
}
MARINER_PLAIN = {
    "xG": -0.023, "L": 160.93, "U0": 7.7175,  # m, m/s (15 kn)
    "delta_max": 40 * DEG, "delta_rate_max": 5 * DEG, "T_delta": 1.0,  # delta_dot = delta_c - delta: 1 s
}
MARINER_CHOSEN = {"rho": "the sea water in which the external loads tauE_* are taken into the prime system",
                  "U_min": "the step's lower speed bound, U0 / 2"}

# container.m, as it names its values.
CONTAINER_SOURCE = {
    "m": 0.00792, "mx": 0.000238, "my": 0.007049, "Ix": 0.0000176, "alphay": 0.05, "lx": 0.0313,
    "ly": 0.0313, "Iz": 0.000456, "Jx": 0.0000034, "Jz": 0.000419,
    "L": 175, "g": 9.81, "nabla": 21222, "AR": 33.0376, "Delta": 1.8219, "D": 6.533, "rho": 1025,
    "GM": 0.3,  # m: container.m writes GM = 0.3/L, the prime value
    "t": 0.175,
    "Xuu": -0.0004226, "Xvr": -0.00311, "Xrr": 0.00020, "Xphiphi": -0.00020, "Xvv": -0.00386,
    "Kv": 0.0003026, "Kr": -0.000063, "Kp": -0.0000075, "Kphi": -0.000021, "Kvvv": 0.002843, "Krrr": -0.0000462,
    "Kvvr": -0.000588, "Kvrr": 0.0010565, "Kvvphi": -0.0012012, "Kvphiphi": -0.0000793, "Krrphi": -0.000243,
    "Krphiphi": 0.00003569,
    "Yv": -0.0116, "Yr": 0.00242, "Yp": 0, "Yphi": -0.000063, "Yvvv": -0.109, "Yrrr": 0.00177, "Yvvr": 0.0214,
    "Yvrr": -0.0405, "Yvvphi": 0.04605, "Yvphiphi": 0.00304, "Yrrphi": 0.009325, "Yrphiphi": -0.001368,
    "Nv": -0.0038545, "Nr": -0.00222, "Np": 0.000213, "Nphi": -0.0001424, "Nvvv": 0.001492, "Nrrr": -0.00229,
    "Nvvr": -0.0424, "Nvrr": 0.00156, "Nvvphi": -0.019058, "Nvphiphi": -0.0053766, "Nrrphi": -0.0038592,
    "Nrphiphi": 0.0024195,
    "kk": 0.631, "epsilon": 0.921, "xR": -0.5, "wp": 0.184, "tau": 1.09, "xp": -0.526, "cpv": 0.0, "cpr": 0.0,
    "ga": 0.088, "cRr": -0.156, "cRrrr": -0.275, "cRrrv": 1.96, "cRX": 0.71, "aH": 0.237, "zR": 0.033,
    "xH": -0.48,
    # KT = 0.527 - 0.455*J; the limits; the shaft's Tm = 5.65/n above 0.3 rev/s, the steering gear's 1 s
    "KT0": 0.527, "KTJ": -0.455, "delta_max": 10 * DEG, "Ddelta_max": 5 * DEG, "n_max": 160 * RPM,
    "Tm_revolutions": 5.65, "Tm_n_low": 0.3 * 2.0 * math.pi, "T_delta": 1.0,
}
CONTAINER_NAMES = {"Delta": "Lambda", "D": "D_P", "t": "t_P", "kk": "kappa", "ga": "gamma",
                   "Ddelta_max": "delta_rate_max", "Tm_revolutions": "shaft_revolutions", "Tm_n_low": "n_low"}
CONTAINER_CHOSEN = {"U_min": "the step's lower speed bound, half the 7 m/s of the published runs"}


def differences(source: dict[str, float], fmu: dict[str, float]) -> list[str]:
    return [f"{name}: source {value!r}, FMU {fmu.get(name)!r}" for name, value in source.items()
            if name not in fmu or fmu[name] != pytest.approx(value, rel=1e-12, abs=0.0)]


def test_the_mariners_defaults_are_the_published_table():
    fmu = parameter_defaults("MarinerShip")
    source = {**{name: value * 1e-5 for name, value in MARINER_TIMES_1E5.items()}, **MARINER_PLAIN}
    assert differences(source, fmu) == []
    assert sorted(set(fmu) - set(source)) == sorted(MARINER_CHOSEN)


def test_the_container_ships_defaults_are_the_published_table():
    fmu = parameter_defaults("ContainerShip")
    source = {CONTAINER_NAMES.get(name, name): value for name, value in CONTAINER_SOURCE.items()}
    assert differences(source, fmu) == []
    assert sorted(set(fmu) - set(source)) == sorted(CONTAINER_CHOSEN)


def test_a_mistyped_coefficient_is_found():
    fmu = {**parameter_defaults("ContainerShip"), "Nvvr": -0.0442}
    source = {CONTAINER_NAMES.get(name, name): value for name, value in CONTAINER_SOURCE.items()}
    assert differences(source, fmu) == ["Nvvr: source -0.0424, FMU -0.0442"]
