"""Aerodynamics of the rotor: NACA 4415 polar, blade-element momentum (BEM) per section, rotor performance.

Paper section 2.3, eqs. 24-41. Start with :func:`load_polar`, :func:`section_bem` (the CasADi
Function the assembly calls) and :func:`rotor_performance` (Cp, Ct versus tip-speed ratio).
"""
