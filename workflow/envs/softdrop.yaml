# Software of every rule: the softdrop package of this repository with its pinned dependencies
# (pyproject.toml: DOLFINx 0.11 via dolfinx-solver-real, gmsh, numpy, scipy, xarray, netCDF4,
# matplotlib). Used only with `snakemake --use-conda`; the tested set-up on these machines is
# the project's venv (README: `make venv`), where the rules find `softdrop` next to the Python
# that runs Snakemake. --use-conda has not been tried here (no conda on these machines).
channels:
  - conda-forge
dependencies:
  - python=3.12
  - pip
  - pip:
      - -e ../..
