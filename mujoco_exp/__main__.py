from mujoco_exp.cli import main

raise SystemExit(main())
