# The software environment of every rule, for `snakemake --use-conda` users and
# for the linter. Python packages come from pyproject.toml (pinned there, once);
# the engine is built by the `engine` rule; Open MPI and the stock LIGGGHTS come
# from the system (setup.sh installs them with apt-get).
channels:
  - conda-forge
dependencies:
  - python=3.11
  - pip
  - pip:
      - -e ..
