"""Environment helpers for evaluating generated agents at batch speed."""
