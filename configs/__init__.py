"""Data, not code: hand specs, glove layouts, CAN database, MuJoCo scenes and tasks, installed as handio.configs."""
