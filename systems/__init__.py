"""The shipped system files (installed as orchestrator.systems)."""
