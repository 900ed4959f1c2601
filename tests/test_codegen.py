"""The compiled DAE: CasADi's generated C code, its disk cache, and the fall-back without a compiler.

Every test compiles into a private cache folder; the models are small ones (the rigid rotor, the
generator on the grid) so that the module stays fast; the 10 s case of the whole turbine is
slow-marked (compiling it takes about a minute).
"""
from __future__ import annotations

import dataclasses
import shutil
import warnings

import casadi as ca
import numpy as np
import pytest

from wecs_ocp.cache import CACHE_ENV, COMPILER_FLAGS, CompileFailure, CompilerWarning, codegen_key, compile_functions
from wecs_ocp.integrator import CODEGEN_ENV, DIFFERENTIATED, dae_integrator, dae_parts
from wecs_ocp.linear.bench import dq_to_abc, steady_state
from wecs_ocp.model.assembly import Link, assemble
from wecs_ocp.model.component import Signal
from wecs_ocp.model.drivetrain.testbench import generator_on_grid, rotor_inertia
from wecs_ocp.model.structure.reduced import rigid_rotor_inertia
from wecs_ocp.simulate import SimulationOptions, simulate


@pytest.fixture(scope="module")
def cache(tmp_path_factory):
    """The compiled functions' folder in a private cache folder for the module (and a C compiler from the PATH)."""
    folder = tmp_path_factory.mktemp("codegen")
    with pytest.MonkeyPatch.context() as mp:
        mp.setenv(CACHE_ENV, str(folder))
        mp.delenv("CC", raising=False)
        mp.delenv(CODEGEN_ENV, raising=False)
        yield folder / "codegen"


def rigid_rotor(turbine):
    return assemble("rotor_ramp", [rotor_inertia(turbine)],
                    links=[Link("input:torque", "rotor.torque_aero"), Link("input:shaft", "rotor.torque_shaft")],
                    inputs=[Signal("torque", "N*m"), Signal("shaft", "N*m")])


def test_compiled_rotor_matches_the_analytic_ramp_response(turbine, cache):
    """J w' = T0 + c t - D w, compiled: the exact solution to the integrator's tolerance."""
    rotor = rigid_rotor(turbine)
    grid = np.array([0.5, 5.0, 50.0, 400.0])
    T0, c, w0 = 2.0e5, 300.0, 1.0
    F = dae_integrator(rotor, grid, lambda tau, p: ca.vertcat(p[0] + p[1] * tau, 0.0), 2, rtol=1e-10, atol=1e-10,
                       compiled=True)
    w = np.array(F(x0=w0, p=[T0, c])["xf"]).ravel()
    J, D = rigid_rotor_inertia(turbine), turbine.hub.damping
    a = (T0 - c * J / D) / D
    np.testing.assert_allclose(w, a + c * grid / D + (w0 - a) * np.exp(-D * grid / J), rtol=1e-7)
    assert len(list(cache.glob("wecs_*.so"))) >= 1


def test_compiled_and_interpreted_simulations_agree(turbine, cache):
    """The abc generator on the grid, a torque step from the steady state, 0.2 s of 50 Hz currents:
    the same run within the integrator's tolerance, and the counters in the metadata."""
    dq = generator_on_grid(turbine, "dq")
    x0, u0 = steady_state(dq, turbine, -0.0004, "generator.torque_shaft")
    abc = generator_on_grid(turbine, "abc")
    x = dq_to_abc(dq.state_names, abc.state_names, x0, turbine, phase=0.3, theta_m=1.1)
    inputs = dict(zip(dq.input_names, u0, strict=True)) | {"generator.torque_shaft": 2400.0}
    runs = {c: simulate(abc, 0.2, x, inputs, dt=5e-4, options=SimulationOptions(rtol=1e-8, atol=1e-8, compiled=c))
            for c in (False, True)}
    assert runs[True].meta["compiled"] and not runs[False].meta["compiled"]
    a, b = runs[True].data, runs[False].data
    scale = np.max(np.abs(b), axis=0) + 1e-8
    assert np.max(np.abs(a - b) / scale) < 1e-6
    for r in runs.values():
        assert r.meta["integrator_steps"] > 100 and r.meta["jacobian_evaluations"] >= 1
        assert r.meta["residual_evaluations"] >= r.meta["integrator_steps"]
        assert r.meta["quadrature_evaluations"] >= r.meta["integrator_steps"]


def test_the_key_follows_the_model(turbine, cache):
    """The same model built twice shares an entry; one parameter changed, it does not."""
    same = [codegen_key(dae_parts(rigid_rotor(turbine)), "cc", ("-O1",)) for _ in range(2)]
    assert same[0] == same[1]
    other = dataclasses.replace(turbine, hub=dataclasses.replace(turbine.hub, damping=2 * turbine.hub.damping))
    assert codegen_key(dae_parts(rigid_rotor(other)), "cc", ("-O1",)) != same[0]
    assert codegen_key(dae_parts(rigid_rotor(turbine)), "cc", ("-O2",)) != same[0]


def test_an_entry_is_built_once_and_rebuilt_when_corrupt(turbine, cache):
    parts = dae_parts(rigid_rotor(turbine))
    first = compile_functions(parts, DIFFERENTIATED)
    libs = sorted(cache.glob("wecs_*.so"))
    stamp = {p: p.stat().st_mtime_ns for p in libs}
    again = compile_functions(parts, DIFFERENTIATED)
    assert sorted(cache.glob("wecs_*.so")) == libs and all(p.stat().st_mtime_ns == stamp[p] for p in libs)
    x = [0.0, 1.3, [], [2.0e5, 0.0]]
    assert float(again["wecs_res"](*x)[0]) == float(first["wecs_res"](*x)[0])
    # an entry not loaded yet in this process (another model), found truncated: compiled again
    other = dataclasses.replace(turbine, hub=dataclasses.replace(turbine.hub, damping=3 * turbine.hub.damping))
    parts = dae_parts(rigid_rotor(other))
    key = codegen_key(parts, shutil.which("cc"), (*COMPILER_FLAGS, "jac:", *DIFFERENTIATED))
    lib = cache / f"wecs_{key[:32]}.so"
    lib.write_bytes(b"not a shared library")
    rebuilt = compile_functions(parts, DIFFERENTIATED)
    assert lib.stat().st_size > 1000
    D = 3 * turbine.hub.damping
    assert float(rebuilt["wecs_res"](*x)[0]) == pytest.approx((2.0e5 - D * 1.3) / rigid_rotor_inertia(turbine), rel=1e-12)


def test_no_compiler_falls_back_with_a_warning(turbine, cache, monkeypatch):
    monkeypatch.setenv("CC", "no-such-compiler-wecs")
    rotor = rigid_rotor(turbine)
    with pytest.raises(CompileFailure, match="no C compiler: 'no-such-compiler-wecs'"):
        compile_functions(dae_parts(rotor), DIFFERENTIATED)
    with pytest.warns(CompilerWarning, match="runs interpreted") as caught:
        F = dae_integrator(rotor, [10.0], lambda tau, p: ca.vertcat(1.0e5, 0.0), 0, rtol=1e-8, atol=1e-8, compiled=True)
    assert len(caught) == 1
    with warnings.catch_warnings():
        warnings.simplefilter("error")   # once per model: the next integrator is silent
        G = dae_integrator(rotor, [10.0], lambda tau, p: ca.vertcat(1.0e5, 0.0), 0, rtol=1e-8, atol=1e-8)
    reference = dae_integrator(rotor, [10.0], lambda tau, p: ca.vertcat(1.0e5, 0.0), 0, rtol=1e-8, atol=1e-8,
                               compiled=False)
    assert float(F(x0=1.0)["xf"]) == float(G(x0=1.0)["xf"]) == float(reference(x0=1.0)["xf"])


def test_a_failing_compiler_is_reported(turbine, cache, monkeypatch):
    monkeypatch.setenv("CC", "false")
    with pytest.raises(CompileFailure, match="the C compiler .* failed"):
        compile_functions(dae_parts(rigid_rotor(turbine)), DIFFERENTIATED)


def test_the_environment_switches_compiling_off(turbine, cache, monkeypatch):
    monkeypatch.setenv(CODEGEN_ENV, "0")
    monkeypatch.setenv("CC", "no-such-compiler-wecs")   # would warn if it were tried
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        F = dae_integrator(rigid_rotor(turbine), [1.0], lambda tau, p: ca.vertcat(0.0, 0.0), 0, rtol=1e-8, atol=1e-8)
    assert float(F(x0=1.0)["xf"]) < 1.0


@pytest.mark.slow
def test_dq_turbine_10_s_compiled_equals_interpreted(turbine, cache):
    """The paper's turbine (dq preset), 10 s of the ramp from 5 m/s: compiled and interpreted runs agree."""
    from wecs_ocp.scenarios import run, scenario_wind
    runs = {c: run(turbine, scenario_wind("paper-constant", turbine), preset="dq", t_end=10.0,
                   options=SimulationOptions(compiled=c)) for c in (False, True)}
    names = ["hub.omega", "generator.omega_m", "tower.fa.v4", "blade1.flap.v3", "derived.electrical_power"]
    for n in names:
        a, b = runs[True].series[n], runs[False].series[n]
        assert np.max(np.abs(a - b)) <= 1e-4 * (np.max(np.abs(b)) + 1e-6), n


def test_large_models_are_compiled_only_when_asked(monkeypatch):
    """Unset, a DAE of at most AUTO_COMPILE_MAX_STATES states and algebraic variables is compiled (the
    paper turbine's dq: 173), a larger one not (the 16-section NREL 5 MW); "1" and "0" decide for every size."""
    from types import SimpleNamespace

    from wecs_ocp.integrator import AUTO_COMPILE_MAX_STATES, codegen_default

    small, large = SimpleNamespace(n_x=164, n_z=9), SimpleNamespace(n_x=AUTO_COMPILE_MAX_STATES, n_z=1)
    monkeypatch.delenv(CODEGEN_ENV, raising=False)
    assert codegen_default(small) and not codegen_default(large)
    monkeypatch.setenv(CODEGEN_ENV, "1")
    assert codegen_default(small) and codegen_default(large)
    monkeypatch.setenv(CODEGEN_ENV, "0")
    assert not codegen_default(small) and not codegen_default(large)
