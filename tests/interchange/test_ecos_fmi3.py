"""ecos runs FMI 3.0 Co-Simulation: a heading and speed loop of CyberShip II written as an SSP archive, with
every FMU swapped for the model's FMI 3.0 FMU, gives in ecospy the FMI 2.0 harness run's results, bitwise.

The archive is written by vesselfmu.ssp from a harness System, as in tests/interchange/test_ssp.py; only the files
under resources/ change. Both standards' FMUs run the same core on the same inputs and steps, so ecos, a Jacobi
master that agrees bitwise with the harness on FMI 2.0 archives, must agree on this one too. The loop has scalar
start values only: SSP 1.0 parameter sets name FMI 2.0 scalars (wp_x[1]), which an FMI 3.0 FMU has as one array
(wp_x), and ecos passes over a name it does not find without a word; the test checks that every name it is given
is a variable of the FMI 3.0 FMU.
"""

from __future__ import annotations

import zipfile
from pathlib import Path

import fmpy
import numpy as np
import pytest
from cosimulation_masters import ecos_run
from lxml import etree

from vesselfmu import ssp
from vesselfmu.harness import System

pytestmark = pytest.mark.external

SSD = "http://ssp-standard.org/SSP1/SystemStructureDescription"
SSV = "http://ssp-standard.org/SSP1/SystemStructureParameterValues"

STOP = 60.0  # s: the turn to 0.5 rad and the speed-up to 0.4 m/s


def with_fmi3_fmus(archive: Path, fmi3_fmus: dict[str, Path], into: Path) -> list[str]:
    """A copy of the archive whose resources/<Model>.fmu are the FMI 3.0 FMUs; the models swapped."""
    swapped = []
    with zipfile.ZipFile(archive) as source, zipfile.ZipFile(into, "w", zipfile.ZIP_DEFLATED) as target:
        for item in source.infolist():
            model = Path(item.filename).stem
            if item.filename.startswith("resources/") and item.filename.endswith(".fmu"):
                target.writestr(item.filename, fmi3_fmus[model].read_bytes())
                swapped.append(model)
            else:
                target.writestr(item, source.read(item))
    return swapped


def heading_and_speed_loop(fmus: dict[str, Path]) -> System:
    system = System(step_size=0.05, method="jacobi")
    system.add("ship", fmus["Ship3DOF"], start_values={"current_x": 0.02})
    system.add("autopilot", fmus["HeadingAutopilot"], start_values={"psi_ref": 0.5})
    system.add("speed", fmus["SpeedController"], start_values={"u_ref": 0.4})
    system.connect_all_by_name()
    return system


def test_ecos_runs_a_loop_of_fmi3_fmus_with_bitwise_the_fmi2_harness_results(fmus, fmi3_fmus, tmp_path):
    with heading_and_speed_loop(fmus) as system:
        archive = ssp.write_ssp(system, tmp_path / "loop.ssp")
    with System.from_ssd(archive) as again:
        expected = again.run(STOP)
    fmi3_archive = tmp_path / "loop_fmi3.ssp"
    swapped = with_fmi3_fmus(archive, fmi3_fmus, fmi3_archive)
    assert sorted(swapped) == ["HeadingAutopilot", "Ship3DOF", "SpeedController"]
    ssd = etree.fromstring(zipfile.ZipFile(fmi3_archive).read("SystemStructure.ssd"))
    for component in ssd.iter(f"{{{SSD}}}Component"):
        model = Path(component.get("source")).stem
        variables = {v.name for v in fmpy.read_model_description(str(fmi3_fmus[model])).modelVariables}
        given = {p.get("name") for p in component.iter(f"{{{SSV}}}Parameter")}
        assert given and given <= variables, (model, given - variables)
    names = [n for n in expected.dtype.names if n != "time"]
    result = ecos_run(fmi3_archive, names, len(expected), ssp.PARAMETER_SET)
    for j, name in enumerate(names):
        assert np.array_equal(result[:, j], expected[name]), name
    assert abs(expected["ship.psi"][-1] - 0.5) < 0.05 and expected["ship.u"][-1] > 0.3, "the loop did not act"
