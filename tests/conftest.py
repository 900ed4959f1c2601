import os

# One BLAS thread per test process, set before numpy loads OpenBLAS: the parallel run has a process
# per core, and OpenBLAS's own threads beside them contend (scipy.linalg.eig of a 480 x 480 matrix
# took 0.19 s on one thread and 14.5 s on two, with the other core busy).
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

from pathlib import Path

import numpy as np
import pytest
from scipy.optimize import brentq

from wecs_ocp import load_turbine
from wecs_ocp.cache import Cache
from wecs_ocp.linear.surface import preset_model
from wecs_ocp.model.assembly import Bond, Link, assemble
from wecs_ocp.model.component import Signal
from wecs_ocp.model.structure.blade import blade_component, blade_structure
from wecs_ocp.model.structure.hub import hub_component
from wecs_ocp.model.structure.tower import tower_component, tower_structure

# The suite runs the interpreted CasADi graph: compiling a model costs about a minute, once per
# model and machine, and the suite builds dozens of variants. tests/test_codegen.py runs the
# compiled path itself (compiled and interpreted agree to the last bit on the cases measured).
os.environ.setdefault("WECS_OCP_CODEGEN", "0")

#: Test files that share a session fixture's costly build (a model and the trim problems cached on it):
#: one work unit of the parallel run, so that one worker builds it once.
SHARED_BUILDS = {
    "nrel5mw dq": ("tests/cli/test_nrel5mw_cli.py", "tests/linear/test_trim_nrel5mw.py", "tests/model/test_turbine.py",
                   "tests/linear/test_reduced_nrel5mw.py"),
}
_UNIT_OF = {path: unit for unit, paths in SHARED_BUILDS.items() for path in paths}

#: The longest work units (by --durations, single worker), handed out first: the two workers then end
#: together instead of one waiting on a long file picked up last. Units not named follow by test count.
LONGEST_FIRST = ("nrel5mw dq", "tests/mpc/test_nmpc.py", "tests/test_studies.py", "tests/batch/test_dask.py",
                 "tests/linear/test_campbell_nrel5mw.py", "tests/cli/test_simulate_cli.py", "tests/mpc/test_model.py",
                 "tests/linear/test_reduce.py", "tests/test_consistent_turbine.py", "tests/linear/test_structural_campbell.py",
                 "tests/io/test_pybmodes_reference.py", "tests/linear/test_periodic.py", "tests/linear/test_modal.py",
                 "tests/test_aero_damping_study.py", "tests/test_simulate.py", "tests/linear/test_roles.py")

try:
    from xdist.scheduler import LoadFileScheduling
except ImportError:   # pytest-xdist not installed: a single process, nothing to schedule
    LoadFileScheduling = None

if LoadFileScheduling is not None:
    class SharedBuildScheduling(LoadFileScheduling):
        """``--dist loadfile`` with the files of SHARED_BUILDS as one unit, LONGEST_FIRST first."""

        def _split_scope(self, nodeid: str) -> str:
            path = nodeid.split("::", 1)[0]
            return _UNIT_OF.get(path, path)

        def _assign_work_unit(self, node) -> None:
            waiting = [unit for unit in LONGEST_FIRST if unit in self.workqueue]
            if waiting:
                self.workqueue.move_to_end(waiting[0], last=False)
            super()._assign_work_unit(node)

    @pytest.hookimpl(tryfirst=True, optionalhook=True)   # optional: a run with -p no:xdist has no such hook
    def pytest_xdist_make_scheduler(config, log):
        return SharedBuildScheduling(config, log) if config.getvalue("dist") == "loadfile" else None


@pytest.fixture(scope="session")
def turbine():
    return load_turbine()


_MODELS: Cache = Cache(8)


def shared_model(turbine, preset, **options):
    """``preset_model(turbine, preset, **options)``, built once in a test process for equal arguments
    (turbine by value). A built model is immutable, and the library's caches of trim problems,
    Jacobians and surfaces are keyed by the model object: the tests (and the in-process CLI runs of
    tests/cli) that ask for the same model share what those caches hold instead of rebuilding it."""
    return _MODELS.get((turbine, preset, options), lambda: preset_model(turbine, preset, **options))


@pytest.fixture(scope="session", name="shared_model")
def shared_model_fixture():
    """The function shared_model(turbine, preset, **options) (see above)."""
    return shared_model


@pytest.fixture(scope="session")
def nrel5mw_dq():
    """The NREL 5 MW's dq model as ``wecs-ocp trim/linearize/campbell/power-curve --turbine nrel5mw`` build it."""
    return shared_model(load_turbine("nrel5mw"), "dq", sections=None, pitch_input="angle")


@pytest.fixture
def rng():
    return np.random.default_rng(12345)


def balance_error(component, rng, n=5, scale_x=1.0, scale_u=100.0):
    """Largest relative power-balance error dH/dt - (ports + modulation - dissipation)."""
    worst = 0.0
    for _ in range(n):
        x = scale_x * rng.normal(size=component.x.shape[0])
        z = rng.normal(size=component.z.shape[0])
        u = scale_u * rng.normal(size=component.u.shape[0])
        ud = rng.normal(size=component.u.shape[0])
        dhdt, ports, mod, diss = (float(v) for v in component.balance_function(x, z, u, ud))
        ref = max(abs(dhdt), abs(ports), abs(mod), abs(diss), 1e-300)
        worst = max(worst, abs(dhdt - (ports + mod - diss)) / ref)
    return worst


@pytest.fixture
def power_balance_error():
    """The function balance_error(component, rng, ...) (see above)."""
    return balance_error


REQUIRE_REFERENCES = "WECS_OCP_REQUIRE_REFERENCES"
"""Set (or CI set, as the CI runner does) to make a missing independent reference a failure, not a skip."""


def references_required() -> bool:
    return any(os.environ.get(v, "").strip().lower() not in ("", "0", "false", "no") for v in (REQUIRE_REFERENCES, "CI"))


@pytest.fixture
def reference_missing():
    """``reference_missing(reason)``: skip the test saying why, or fail it in CI (see REQUIRE_REFERENCES)."""
    def missing(reason: str) -> None:
        if references_required():
            pytest.fail(f"{reason}; CI requires the independent references (CI or {REQUIRE_REFERENCES} is set)")
        pytest.skip(f"{reason} (in CI this fails)")
    return missing


def induction_machine(turbine, slip: float) -> tuple[float, float, float]:
    """Steady state of the generator's per-phase equivalent circuit (referred to the stator, with the
    magnetising branch) on the grid's voltage, at ``slip`` (motor convention: negative when generating).

    Returns the air-gap torque (N m, motor sign), the electrical power into the stator terminals (W)
    and the copper loss 3 (|I_s|^2 R_s + |I_r|^2 R_r) (W).
    """
    g, w = turbine.generator, 2 * np.pi * turbine.grid.frequency
    v = turbine.grid.voltage / np.sqrt(3)
    z_r, z_m = g.R_r / slip + 1j * w * g.L_lr, 1j * w * g.L_m
    i_s = v / (g.R_s + 1j * w * g.L_ls + z_m * z_r / (z_m + z_r))
    i_r = i_s * z_m / (z_m + z_r)
    torque = 3 * g.pole_pairs * abs(i_r) ** 2 * g.R_r / (slip * w)
    return torque, 3 * float(np.real(v * np.conj(i_s))), 3 * (abs(i_s) ** 2 * g.R_s + abs(i_r) ** 2 * g.R_r)


def generating_slip(turbine, torque: float) -> float:
    """The slip on the stable generating branch (between the pull-out slip and 0) at which the
    equivalent circuit's torque has magnitude ``torque`` (N m)."""
    g, w = turbine.generator, 2 * np.pi * turbine.grid.frequency
    z_s, z_m = turbine.generator.R_s + 1j * w * g.L_ls, 1j * w * g.L_m
    z_th = z_s * z_m / (z_s + z_m)
    pull_out = -g.R_r / np.hypot(z_th.real, z_th.imag + w * g.L_lr)   # Thevenin: maximum generating torque
    return brentq(lambda s: abs(induction_machine(turbine, s)[0]) - abs(torque), pull_out, -1e-12, xtol=1e-15)


@pytest.fixture
def generator_circuit():
    """``(induction_machine, generating_slip)``: the equivalent circuit of the turbine's generator (see above)."""
    return induction_machine, generating_slip


def structural_rotor(turbine, drop_bond=None):
    """Three flexible blades on the hub on the tower; aerodynamic loads, pitch rates and the
    shaft torque as external inputs."""
    blades = [blade_component(blade_structure(turbine.blade), f"blade{b}") for b in (1, 2, 3)]
    tower = tower_component(tower_structure(turbine.tower, turbine.nacelle.mass + turbine.hub.mass,
                                            turbine.nacelle.tilt_inertia))
    bonds, links, ins = [], [Link("input:lss_torque", "hub.lss.torque")], [Signal("lss_torque", "N*m")]
    for b in (1, 2, 3):
        bonds += [Bond(f"hub.b{b}_{k}_{e}", f"blade{b}.root_{k}_{e}") for k in ("flap", "edge") for e in ("force", "moment")]
        links += [Link("hub.omega", f"blade{b}.omega"), Link(f"input:pitch_rate{b}", f"blade{b}.root_tors.w")]
        ins.append(Signal(f"pitch_rate{b}", "rad/s"))
        for i in (1, 2, 3):
            for q in ("f_axial", "f_tangential", "m_pitch"):
                ins.append(Signal(f"blade{b}.s{i}.{q}", "N"))
                links.append(Link(f"input:blade{b}.s{i}.{q}", f"blade{b}.s{i}.{q}"))
    bonds += [Bond(f"hub.tower_{d}_{k}", f"tower.top_{d}_{k}") for d in ("fa", "ss") for k in ("force", "moment")]
    bonds = [b for b in bonds if b != drop_bond]
    return assemble("rotor", [*blades, hub_component(turbine), tower], bonds, links, ins)


@pytest.fixture(scope="session", name="structural_rotor")
def structural_rotor_fixture():
    """The function structural_rotor(turbine, drop_bond=None) (see above)."""
    return structural_rotor


@pytest.fixture
def discon(reference_missing) -> Path:
    """ROSCO's DISCON.IN of the NREL 5 MW deck in shared/ beside the project (read there, never copied)."""
    deck = Path("shared") / "reference" / "nrel5mw" / "DISCON.IN"
    for folder in Path(__file__).resolve().parents:
        if (folder / deck).is_file():
            return folder / deck
    reference_missing(f"the NREL 5 MW deck ({deck}) is not beside the project")
