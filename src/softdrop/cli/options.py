"""Command-line options read from :mod:`softdrop.core.registry`.

One option ``--<name>`` per case parameter (``softdrop relax``, ``mesh``, ``record-failure``)
and the mesh options of a resolution preset, so that a parameter declared in the registry is an
option of every command without further code.
"""

from __future__ import annotations

import argparse

from softdrop.core import registry

#: how units are shown in help texts
SHOWN_UNITS = {"um": "µm", "um3": "µm³", "degree": "deg", "1": "1", "": "NAME"}


def add_parameters(parser: argparse.ArgumentParser, parameters=registry.PARAMETERS, *, required: bool = True):
    """One option per parameter; ``required``: the registry's required ones without default must be
    given (and the help names the defaults); else every option is optional and left out when not given."""
    group = parser.add_argument_group("case parameters (softdrop.core.registry)")
    for p in parameters:
        default = p.default_text() if required else ""
        group.add_argument(
            p.flag,
            dest=p.name,
            type=float if p.numeric else str,
            required=required and p.required and p.default is None,
            metavar=SHOWN_UNITS.get(p.units, p.units),
            help=p.long_name + (f" (default: {default})" if default else ""),
        )


def add_mesh_options(parser: argparse.ArgumentParser) -> None:
    """The reference liquid shape, the resolution preset and its single-size overrides."""
    group = parser.add_argument_group("mesh")
    group.add_argument("--initial-shape", choices=registry.INITIAL_SHAPES, default=registry.INITIAL_SHAPES[0],
                       help="reference liquid: rigid spherical cap of the same (V, r_x), or the paper's half ellipse")
    group.add_argument("--resolution", choices=registry.RESOLUTIONS, default="default",
                       help="mesh preset (default: default)")
    for name, (units, text) in registry.MESH_SIZES.items():
        group.add_argument(registry.flag(name), type=float, metavar=SHOWN_UNITS.get(units, units),
                           help=f"override: {text}")


def add_orientation_barrier(parser: argparse.ArgumentParser) -> None:
    """``--orientation-barrier`` / ``--no-orientation-barrier`` (Settings.orientation_barrier, on by default)."""
    parser.add_argument("--orientation-barrier", action=argparse.BooleanOptionalAction, default=True,
                        help="a barrier against substrate cells folding between their quadrature points, on by "
                        "default (docs/numerics.md, \"The orientation barrier\"): the soft thin-layer corner "
                        "converges with it; --no-orientation-barrier relaxes without it")


def parameter_values(args: argparse.Namespace, parameters=registry.PARAMETERS) -> dict:
    """The parameters given on the command line (None = not given, left out)."""
    return {p.name: getattr(args, p.name) for p in parameters if getattr(args, p.name) is not None}


def case_spec(args: argparse.Namespace, parameters=registry.PARAMETERS, **extra):
    """The validated :class:`softdrop.solver.case.CaseSpec` of the options (raises ValueError)."""
    from softdrop.solver.case import CaseSpec

    mesh = {name: getattr(args, name) for name in ("initial_shape", "resolution", *registry.MESH_SIZES)}
    return CaseSpec.create(**parameter_values(args, parameters), **mesh, **extra)
