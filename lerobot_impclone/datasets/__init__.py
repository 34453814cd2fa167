"""Dataset tools: the EP-action transform and the demonstration writer (import LeRobot lazily)."""
