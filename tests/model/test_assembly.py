"""Assembly of components into one DAE: energy bookkeeping and connection errors."""
import numpy as np
import pytest

from wecs_ocp.errors import PortError
from wecs_ocp.model.assembly import Bond, Link, assemble
from wecs_ocp.model.component import Signal
from wecs_ocp.model.structure.blade import blade_component, blade_structure
from wecs_ocp.model.structure.hub import hub_component
from wecs_ocp.model.structure.tower import tower_component, tower_structure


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


def test_energy_balance_of_the_assembly(turbine, rng):
    dae = structural_rotor(turbine)
    assert dae.n_x == 3 * 30 + 2 + 32
    for _ in range(5):
        x, u = rng.normal(size=dae.n_x), 100 * rng.normal(size=dae.n_u)
        H, diss, ext, dhdt, mod = (float(v) for v in dae.energy_function(0.0, x, [], u, []))
        assert dhdt == pytest.approx(ext + mod - diss, rel=1e-9, abs=1e-9 * abs(ext))


def test_bonded_power_cancels(turbine):
    """At rest with only the shaft torque, the external power is that torque times the speed."""
    dae = structural_rotor(turbine)
    x = np.zeros(dae.n_x)
    x[dae.index("x", "hub.omega")] = 2.0
    u = np.zeros(dae.n_u)
    u[dae.index("u", "lss_torque")] = -1000.0
    ext = float(dae.energy_function(0.0, x, [], u, [])[2])
    # blades at rest in the rotating frame move with the hub: only the shaft does work here
    assert ext == pytest.approx(-2000.0, rel=1e-12)


def test_unconnected_port_is_named(turbine):
    with pytest.raises(PortError, match=r"unconnected input\(s\): .*hub.b2_edge.force"):
        structural_rotor(turbine, drop_bond=Bond("hub.b2_edge_force", "blade2.root_edge_force"))


def test_causality_conflict_and_double_feed(turbine):
    b1, b2 = (blade_component(blade_structure(turbine.blade), f"blade{b}") for b in (1, 2))
    with pytest.raises(PortError, match="both ports take the flow"):
        assemble("bad", [b1, b2], [Bond("blade1.root_tors", "blade2.root_tors")])
    with pytest.raises(PortError, match="fed twice"):
        assemble("bad", [b1], [], [Link("input:w", "blade1.omega"), Link("input:w", "blade1.omega")],
                 [Signal("w", "rad/s")])
