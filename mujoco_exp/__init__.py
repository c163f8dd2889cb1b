"""MaxEntIRL and f-IRL with expert bootstrapping (ERB, EQB) on gymnasium MuJoCo v5.

Command line: ``python -m mujoco_exp train-expert|demos|irl|sweep|report`` (see README.md in
this folder). The ERB batch and the EQB target come from ``toytree.recipes``.
"""
