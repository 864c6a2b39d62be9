# The same dependencies as pyproject.toml, for conda users:
#   conda env create -f environment.yml && conda activate ehlib && pip install -e . --no-deps
name: ehlib
channels:
  - conda-forge
dependencies:
  - python>=3.10
  - numpy>=1.24
  - scipy>=1.10
  - control>=0.10.1
  - slycot>=0.6
  - matplotlib>=3.7
  - pandas>=2.0
  - numba>=0.58
  - dask>=2024.1
  - distributed>=2024.1
  - tqdm>=4.60
  - jupyter>=1.0
  - ipykernel>=6.0
  - jupyter-book>=1.0.4,<2
  - pytest>=7.0
  - nbclient>=0.10
  - beautifulsoup4>=4.10
  - hypothesis>=6.0
  - playwright>=1.40
  - import-linter>=2.0
  - pip
