# Chapters follow the notebooks (jupytext percent-format sources in ../notebooks).
format: jb-book
root: intro
chapters:
  - file: notebooks/01_irl_on_a_tree
  - file: notebooks/02_erb
  - file: notebooks/03_eqb
  - file: notebooks/04_shaky_hands
  - file: notebooks/05_branching
  - file: notebooks/06_mujoco
  - file: notebooks/07_paper_reproduced
  - file: equations
  - file: lecture
  - file: glossary
  - file: references
