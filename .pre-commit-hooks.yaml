# kinfk check as a pre-commit hook (https://pre-commit.com). In a repository's .pre-commit-config.yaml:
#
#   - repo: https://github.com/OWNER/kinfk   # or wherever kinfk's repository lives
#     rev: v0.1.0
#     hooks:
#       - id: kinfk-check
#         args: [--strict]                     # optional: fail on warnings too
#
# pre-commit passes the staged files by name; --robots-only leaves out the .xacro files that define
# no robot (macros, properties, materials), as `kinfk check DIR` does. Rules are chosen as for any
# run: [tool.kinfk.check] in pyproject.toml or kinfk.toml, and <!-- kinfk: ignore[CODE] --> comments.
- id: kinfk-check
  name: kinfk check
  description: Check URDF and xacro robot descriptions (structure, meaning, meshes) with kinfk.
  entry: kinfk check --robots-only
  language: python
  files: \.(urdf|xacro)$
