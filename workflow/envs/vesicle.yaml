# Software of every rule for `--software-deployment-method conda` (optional: by default the rules
# run in the environment that runs Snakemake, e.g. the project's venv with `pip install -e ".[workflow]"`).
# The dependencies mirror pyproject.toml; the post-deploy script installs the project itself.
channels:
  - conda-forge
  - nodefaults
dependencies:
  - python =3.12
  - pip
  - numpy >=1.26,<3
  - scipy >=1.11,<2
  - numba >=0.59,<1
  - pyfftw >=0.13,<1
  - xarray >=2024.1
  - netcdf4 >=1.6,<2
  - h5netcdf >=1.3
  - dask >=2024.1
  - pandas >=2.1
  - matplotlib-base >=3.8,<4
  - scikit-image >=0.22,<1
  - pyevtk >=1.6,<2
  - pyyaml >=6,<7
