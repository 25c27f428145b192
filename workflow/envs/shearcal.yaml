# Conda environment equivalent to `make setup` (for --use-conda / --sdm conda on clusters).
# The pins live in pyproject.toml; pip installs the project with them.
channels: [conda-forge]
dependencies:
  - python=3.11
  - pip
  - pip:
      - --editable ../..
