"""Inner-loop control laws of both tails (dissertation section 7.3)."""
